"""Wheeled-robot lesson files: pure parsing and validation of TOML text (docs/lessons-wheeled.md).

Every error names the file, the line and the field, e.g.
``mine.toml line 9: field 'teaching.vocabularies': unknown vocabulary 'smells'``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.drama import DEFAULT_PRESET, DramaParams
from robota_teach.core.errors import ValidationError
from robota_teach.core.lesson_lines import field_line
from robota_teach.core.wheeled.vocabulary import (
    VOCABULARIES,
    Vocabulary,
    Word,
    check_word,
    default_vocabulary,
)

TOP = {"name", "robot", "description", "seed", "world", "teaching", "words", "drama"}
TEACHING: dict[str, Any] = {
    "vocabularies": list(VOCABULARIES), "rounds": 10, "min_rounds": 3, "check": True,
    "noise": 0.0, "tour": 0, "erase": [],
}
MODALITIES = ("radio", "motor", "beacon", "bumper", "compass", "incline", "light", "floor",
              "dist", "bearing")
MAX_ROUNDS = 200


@dataclass(frozen=True)
class Teaching:
    vocabularies: tuple[str, ...]
    rounds: int  # most rounds per vocabulary
    min_rounds: int  # rounds before the teacher starts checking
    check: bool
    noise: float
    tour: int  # rounds of the landmark tour (travel delays), after the vocabularies
    erase: tuple[tuple[str, str], ...] = ()  # modality pairs the learner may not associate


@dataclass(frozen=True)
class Lesson:
    name: str
    description: str
    seed: int
    world: str  # a built-in arena name or a file path
    teaching: Teaching
    vocabulary: Vocabulary
    drama: dict[str, Any] = field(default_factory=dict)  # preset and parameter overrides

    @property
    def drama_preset(self) -> str:
        return str(self.drama.get("preset", DEFAULT_PRESET))

    @property
    def drama_overrides(self) -> dict[str, Any]:
        return {k: v for k, v in self.drama.items() if k != "preset"}


class _Where:
    def __init__(self, filename: str, text: str) -> None:
        self.filename, self.lines = filename, text.splitlines()

    def error(self, table: str | None, key: str | None, what: str) -> ValidationError:
        name = ".".join(p for p in (table, key) if p)
        label = f"field '{name}': " if name else ""
        return ValidationError(f"{self.filename} line {self._line(table, key)}: {label}{what}")

    def _line(self, table: str | None, key: str | None) -> int:
        return field_line(self.lines, table, 0, key)


def parse_lesson(text: str, filename: str = "lesson.toml") -> Lesson:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{filename}: {exc}") from None
    where = _Where(filename, text)
    for key in data:
        if key not in TOP:
            raise where.error(None, key, "unknown field")
    if data.get("robot") != "wheeled":
        raise where.error(None, "robot", f"expected 'wheeled', got {data.get('robot')!r}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise where.error(None, "name", "is missing or not a string")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise where.error(None, "seed", f"must be a whole number >= 0, got {seed!r}")
    world = data.get("world", "hill-arena")
    if not isinstance(world, str) or not world:
        raise where.error(None, "world", "must be a built-in arena name or a file")
    vocabulary = _vocabulary(data.get("words"), where)
    teaching = _teaching(data.get("teaching", {}), vocabulary, where)
    drama = data.get("drama", {})
    if not isinstance(drama, dict):
        raise where.error(None, "drama", "must be a table of DRAMA parameters")
    try:
        DramaParams.preset(str(drama.get("preset", DEFAULT_PRESET)),
                           {k: v for k, v in drama.items() if k != "preset"})
    except ValidationError as exc:
        raise where.error("drama", None, str(exc)) from None
    return Lesson(name, str(data.get("description", "")), seed, world, teaching, vocabulary,
                  dict(drama))


def _teaching(raw: Any, vocabulary: Vocabulary, where: _Where) -> Teaching:
    if not isinstance(raw, dict):
        raise where.error(None, "teaching", "must be a table")
    for key in raw:
        if key not in TEACHING:
            raise where.error("teaching", key, "unknown field")
    values = {**TEACHING, **raw}
    kinds = values["vocabularies"]
    if not isinstance(kinds, list) or len(set(map(str, kinds))) != len(kinds):
        raise where.error("teaching", "vocabularies", "must be a list of distinct vocabularies")
    for kind in kinds:
        if kind not in VOCABULARIES:
            raise where.error("teaching", "vocabularies",
                              f"unknown vocabulary {kind!r} (use {', '.join(VOCABULARIES)})")
        if not vocabulary.of(kind):
            raise where.error("teaching", "vocabularies", f"no word of [words] is a {kind} word")
    rounds = _count(values, "rounds", 1, where)
    low = _count(values, "min_rounds", 0, where)
    tour = _count(values, "tour", 0, where)
    if low > rounds:
        raise where.error("teaching", "min_rounds", f"must not exceed rounds ({rounds})")
    if not isinstance(values["check"], bool):
        raise where.error("teaching", "check", "must be true or false")
    noise = values["noise"]
    if isinstance(noise, bool) or not isinstance(noise, int | float) or not 0 <= noise <= 1:
        raise where.error("teaching", "noise", f"must be a number from 0 to 1, got {noise!r}")
    if not kinds and not tour:
        raise where.error("teaching", "vocabularies", "nothing to teach (no vocabulary, no tour)")
    return Teaching(tuple(kinds), rounds, low, values["check"], float(noise), tour,
                    _pairs(values["erase"], where))


def _pairs(raw: Any, where: _Where) -> tuple[tuple[str, str], ...]:
    if not isinstance(raw, list):
        raise where.error("teaching", "erase", "must be a list of [modality, modality] pairs")
    pairs = []
    for pair in raw:
        if not isinstance(pair, list) or len(pair) != 2 or any(m not in MODALITIES for m in pair):
            raise where.error("teaching", "erase", f"{pair!r} is not a pair of modalities from "
                              f"{', '.join(MODALITIES)}")
        pairs.append((str(pair[0]), str(pair[1])))
    return tuple(pairs)


def _count(values: dict[str, Any], key: str, low: int, where: _Where) -> int:
    value = values[key]
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= MAX_ROUNDS:
        raise where.error("teaching", key,
                          f"must be a whole number from {low} to {MAX_ROUNDS}, got {value!r}")
    return value


def _vocabulary(raw: Any, where: _Where) -> Vocabulary:
    """``[words]``: word = { bits = "...", means = "..." } for each word; default: the built-in
    vocabulary of docs/wheeled-experiments.md."""
    if raw is None:
        return default_vocabulary()
    if not isinstance(raw, dict) or not raw:
        raise where.error(None, "words", "must be a table of word = { bits, means }")
    words: list[Word] = []
    for name, entry in raw.items():
        if not isinstance(entry, dict):
            raise where.error("words", name, "must be { bits = \"...\", means = \"...\" }")
        try:
            words.append(check_word({"word": name, **entry}))
        except ValidationError as exc:
            raise where.error("words", name, str(exc)) from None
    try:
        return Vocabulary(words)
    except ValidationError as exc:
        raise where.error(None, "words", str(exc)) from None
