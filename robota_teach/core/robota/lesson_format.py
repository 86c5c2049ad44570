"""Robota lesson files: pure parsing and validation of TOML text (docs/lessons-robota.md).

Every error names the file, the line and the field, e.g.
``robota-sequences.toml line 27: sequence 3: field 'moves': unknown movement 'fly'``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.drama import DEFAULT_PRESET, DramaParams
from robota_teach.core.errors import ValidationError
from robota_teach.core.lesson_lines import field_line
from robota_teach.core.robota.units import (
    DEFAULT_KEYS,
    MODALITIES,
    MOVE_MOTOR,
    check_key,
    check_key_count,
    check_move,
    key_unit,
    ticks_from_seconds,
    trigger_units,
)

MIN_DELAY_S = 0.1
MAX_DELAY_S = 10.0
TEACHING_DEFAULTS: dict[str, Any] = {
    "min_trials": 1, "max_trials": 3, "check": True, "noise": 0.0, "pause": 10.0, "erase": [],
}
_ONCE = "a {what} may appear only once (a DRAMA connection records a single delay)"


@dataclass(frozen=True)
class Item:
    """One thing to teach: a key's action sequence, or a trigger's sentence of words."""

    name: str
    kind: str  # "sequence" | "sentence"
    trigger: str  # retrieval trigger, e.g. "key:3", "touch:foot_left", "show:look-right"
    targets: tuple[str, ...]  # units to retrieve, in order
    delays: tuple[int, ...]  # ticks (see ItemDemonstrated)
    moves: tuple[str, ...] = ()  # sequence: the demonstrator's movements
    press_after: int = 0  # sequence: ticks from the last movement to the key press
    words: tuple[str, ...] = ()  # sentence: the words, in grammatical order


@dataclass(frozen=True)
class Teaching:
    min_trials: int
    max_trials: int
    check: bool
    noise: float
    pause: int  # ticks of quiet after each trial
    erase: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class Lesson:
    name: str
    description: str
    keys: int
    seed: int
    teaching: Teaching
    items: tuple[Item, ...]
    vocabulary: dict[str, int] = field(default_factory=dict)
    drama: dict[str, Any] = field(default_factory=dict)  # preset and parameter overrides

    @property
    def drama_preset(self) -> str:
        return str(self.drama.get("preset", DEFAULT_PRESET))

    @property
    def drama_overrides(self) -> dict[str, Any]:
        return {k: v for k, v in self.drama.items() if k != "preset"}


class _Where:
    """Finds the line of a field in the raw text (tomllib gives values, not positions)."""

    def __init__(self, filename: str, text: str) -> None:
        self.filename = filename
        self.lines = text.splitlines()

    def line(self, table: str | None, index: int, key: str | None) -> int:
        return field_line(self.lines, table, index, key)

    def error(self, table: str | None, index: int, key: str | None, what: str) -> ValidationError:
        label = f"{table} {index + 1}: " if table in ("sequence", "sentence") else ""
        field_part = f"field '{key}': " if key else ""
        line = self.line(table, index, key)
        return ValidationError(f"{self.filename} line {line}: {label}{field_part}{what}")


def parse_lesson(text: str, filename: str = "lesson.toml") -> Lesson:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{filename}: {exc}") from None
    where = _Where(filename, text)
    name = _string(data, "name", where)
    if data.get("robot") != "robota":
        raise where.error(None, 0, "robot", f"expected 'robota', got {data.get('robot')!r}")
    keys = _int(data.get("keys", DEFAULT_KEYS), where, None, 0, "keys", 1)
    try:
        check_key_count(keys)
    except ValidationError as exc:
        raise where.error(None, 0, "keys", str(exc)) from None
    seed = _int(data.get("seed", 0), where, None, 0, "seed", 0)
    teaching = _teaching(data.get("teaching", {}), where)
    vocabulary = _vocabulary(data.get("words", {}), keys, where)
    items = [*_sequences(data, keys, where), *_sentences(data, keys, vocabulary, where)]
    if not items:
        raise where.error(None, 0, None, "a lesson needs at least one [[sequence]] or [[sentence]]")
    unknown = set(data) - {"name", "robot", "description", "keys", "seed", "teaching", "words",
                           "sequence", "sentence", "drama"}
    if unknown:
        key = sorted(unknown)[0]
        raise where.error(None, 0, key, "unknown field")
    drama = data.get("drama", {})
    if not isinstance(drama, dict):
        raise where.error(None, 0, "drama", "must be a table of DRAMA parameters")
    try:
        overrides = {k: v for k, v in drama.items() if k != "preset"}
        DramaParams.preset(drama.get("preset", DEFAULT_PRESET), overrides)
    except ValidationError as exc:
        raise where.error("drama", 0, None, str(exc)) from None
    return Lesson(name, str(data.get("description", "")), keys, seed, teaching, tuple(items),
                  vocabulary, dict(drama))


def _teaching(raw: Any, where: _Where) -> Teaching:
    if not isinstance(raw, dict):
        raise where.error(None, 0, "teaching", "must be a table")
    for key in raw:
        if key not in TEACHING_DEFAULTS:
            raise where.error("teaching", 0, key, "unknown field")
    values = {**TEACHING_DEFAULTS, **raw}
    min_t = _int(values["min_trials"], where, "teaching", 0, "min_trials", 1)
    max_t = _int(values["max_trials"], where, "teaching", 0, "max_trials", min_t)
    if not isinstance(values["check"], bool):
        raise where.error("teaching", 0, "check", "must be true or false")
    noise = _number(values["noise"], where, "teaching", 0, "noise", 0.0, 1.0)
    pause = _number(values["pause"], where, "teaching", 0, "pause", 0.0, 3600.0)
    erase = values["erase"]
    pairs = []
    if not isinstance(erase, list):
        raise where.error("teaching", 0, "erase", "must be a list of [modality, modality] pairs")
    for pair in erase:
        if (not isinstance(pair, list) or len(pair) != 2
                or any(p not in MODALITIES for p in pair)):
            raise where.error("teaching", 0, "erase",
                              f"{pair!r} is not a pair of modalities from {', '.join(MODALITIES)}")
        pairs.append((pair[0], pair[1]))
    return Teaching(min_t, max_t, values["check"], noise, ticks_from_seconds(pause), tuple(pairs))


def _vocabulary(raw: Any, keys: int, where: _Where) -> dict[str, int]:
    if not isinstance(raw, dict):
        raise where.error(None, 0, "words", "must be a table of word = key")
    vocabulary = {}
    for word, key in raw.items():
        number = _int(key, where, "words", 0, word, 1)
        try:
            check_key(number, keys)
        except ValidationError as exc:
            raise where.error("words", 0, word, str(exc)) from None
        vocabulary[word] = number
    if len(set(vocabulary.values())) != len(vocabulary):
        raise where.error("words", 0, None, "two words share one key")
    return vocabulary


def _sequences(data: dict[str, Any], keys: int, where: _Where) -> list[Item]:
    items, seen = [], set()
    for n, raw in enumerate(_tables(data, "sequence", where)):
        _only(raw, {"key", "moves", "delays", "press_after"}, where, "sequence", n)
        key = _int(raw.get("key"), where, "sequence", n, "key", 1)
        try:
            check_key(key, keys)
        except ValidationError as exc:
            raise where.error("sequence", n, "key", str(exc)) from None
        if key in seen:
            raise where.error("sequence", n, "key", f"key {key} is taught twice")
        seen.add(key)
        moves = raw.get("moves")
        if not isinstance(moves, list) or not moves:
            raise where.error("sequence", n, "moves", "must be a non-empty list of movements")
        for move in moves:
            try:
                check_move(str(move))
            except ValidationError as exc:
                raise where.error("sequence", n, "moves", str(exc)) from None
        if len(set(moves)) != len(moves):
            raise where.error("sequence", n, "moves", _ONCE.format(what="movement"))
        delays = _delays(raw.get("delays", []), len(moves) - 1, where, "sequence", n, "delays")
        after = _seconds(raw.get("press_after", 0.5), where, "sequence", n, "press_after")
        items.append(Item(
            f"sequence {key}", "sequence", f"key:{key}",
            tuple(MOVE_MOTOR[m] for m in moves), delays, tuple(moves), after,
        ))
    return items


def _sentences(
    data: dict[str, Any], keys: int, vocabulary: dict[str, int], where: _Where
) -> list[Item]:
    items, seen = [], set()
    for n, raw in enumerate(_tables(data, "sentence", where)):
        _only(raw, {"trigger", "words", "gap"}, where, "sentence", n)
        trigger = raw.get("trigger")
        if not isinstance(trigger, str) or trigger.startswith("key:"):
            raise where.error("sentence", n, "trigger", "must be touch:S, show:M or tilt:P")
        try:
            trigger_units(trigger, keys)
        except ValidationError as exc:
            raise where.error("sentence", n, "trigger", str(exc)) from None
        if trigger in seen:
            raise where.error("sentence", n, "trigger", f"{trigger} is taught twice")
        seen.add(trigger)
        words = raw.get("words")
        if not isinstance(words, list) or not words:
            raise where.error("sentence", n, "words", "must be a non-empty list of words")
        for word in words:
            if word not in vocabulary:
                raise where.error("sentence", n, "words", f"word {word!r} has no key in [words]")
        if len(set(words)) != len(words):
            raise where.error("sentence", n, "words", _ONCE.format(what="word"))
        gap = _seconds(raw.get("gap", 0.5), where, "sentence", n, "gap")
        items.append(Item(
            f"sentence {trigger}", "sentence", trigger,
            tuple(key_unit(vocabulary[w]) for w in words), (gap,) * len(words),
            words=tuple(words),
        ))
    return items


def _tables(data: dict[str, Any], name: str, where: _Where) -> list[dict[str, Any]]:
    raw = data.get(name, [])
    if not isinstance(raw, list) or not all(isinstance(t, dict) for t in raw):
        raise where.error(None, 0, name, f"must be written as [[{name}]] tables")
    return raw


def _only(raw: dict[str, Any], allowed: set[str], where: _Where, table: str, n: int) -> None:
    for key in raw:
        if key not in allowed:
            raise where.error(table, n, key, "unknown field")


def _delays(raw: Any, count: int, where: _Where, table: str, n: int, key: str) -> tuple[int, ...]:
    if not isinstance(raw, list) or len(raw) != count:
        raise where.error(table, n, key, f"needs {count} delays in seconds (one between moves)")
    return tuple(_seconds(v, where, table, n, key) for v in raw)


def _seconds(value: Any, where: _Where, table: str, n: int, key: str) -> int:
    seconds = _number(value, where, table, n, key, MIN_DELAY_S, MAX_DELAY_S)
    return ticks_from_seconds(seconds)


def _number(value: Any, where: _Where, table: str | None, n: int, key: str,
            low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not low <= value <= high:
        raise where.error(table, n, key,
                          f"must be a number from {low:g} to {high:g}, got {value!r}")
    return float(value)


def _int(value: Any, where: _Where, table: str | None, n: int, key: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise where.error(table, n, key, f"must be a whole number >= {low}, got {value!r}")
    return value


def _string(data: dict[str, Any], key: str, where: _Where) -> str:
    value = data.get(key)
    if not isinstance(value, str) or not value:
        raise where.error(None, 0, key, "is missing or not a string")
    return value
