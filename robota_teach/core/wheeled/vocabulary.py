"""The teacher's vocabulary: radio bit-strings, their names, and what each one means.

A word means one thing the learner can sense or do (``means``):

- ``motor:COMMAND``: an action (vocabulary ``actions``);
- ``compass:POINT``: a cardinal point (``compass``);
- ``incline:STATE``: up, down or level (``inclination``);
- ``landmark:KIND``: a box, the lamp or an aluminium (foil) floor area (``landmarks``).

The names are for people; on the air a word is its bit-string. The vocabulary is part of a
session's settings (``vocabulary``: a list of ``{word, bits, means}``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from robota_teach.core.errors import ValidationError
from robota_teach.core.wheeled.units import (
    COMPASS,
    FEATURES,
    INCLINE,
    LANDMARK_KINDS,
    MOTORS,
    radio_unit,
)

VOCABULARIES = ("landmarks", "actions", "compass", "inclination")
_KIND_OF = {"landmark": "landmarks", "motor": "actions", "compass": "compass",
            "incline": "inclination"}
_VALID = {"landmark": LANDMARK_KINDS, "motor": MOTORS[:4], "compass": COMPASS,
          "incline": INCLINE}
MAX_BITS = 16

DEFAULT_WORDS: tuple[tuple[str, str, str], ...] = (
    ("box", "10001", "landmark:box"),
    ("lamp", "10010", "landmark:lamp"),
    ("foil", "10100", "landmark:foil"),
    ("move", "01001", "motor:move"),
    ("turn-left", "01010", "motor:turn_left"),
    ("turn-right", "01100", "motor:turn_right"),
    ("stop", "01111", "motor:stop"),
    ("north", "00011", "compass:N"),
    ("east", "00101", "compass:E"),
    ("south", "00110", "compass:S"),
    ("west", "00111", "compass:W"),
    ("up", "11001", "incline:up"),
    ("down", "11010", "incline:down"),
    ("level", "11100", "incline:level"),
)


@dataclass(frozen=True)
class Word:
    word: str
    bits: str
    means: str

    @property
    def vocabulary(self) -> str:
        return _KIND_OF[self.means.split(":", 1)[0]]

    @property
    def unit(self) -> str:
        return radio_unit(self.word)

    @property
    def percepts(self) -> tuple[str, ...]:
        """The learner's units this word labels (a box is sensed by either bumper)."""
        kind, value = self.means.split(":", 1)
        return FEATURES[value] if kind == "landmark" else (self.means,)


class Vocabulary:
    def __init__(self, words: Iterable[Word]) -> None:
        self.words = tuple(words)
        if not self.words:
            raise ValidationError("a vocabulary needs at least one word")
        self._by_name = _unique({w.word: w for w in self.words}, self.words, "word")
        self._by_bits = _unique({w.bits: w for w in self.words}, self.words, "bit-string")
        _unique({w.means: w for w in self.words}, self.words, "meaning")

    def get(self, name_or_bits: str) -> Word:
        """A word by its name or its bit-string; a ValidationError naming the known words."""
        found = self._by_name.get(name_or_bits) or self._by_bits.get(name_or_bits)
        if found is None:
            raise ValidationError(f"unknown word {name_or_bits!r}: this session's words are "
                                  f"{', '.join(w.word for w in self.words)}")
        return found

    def of(self, vocabulary: str) -> tuple[Word, ...]:
        return tuple(w for w in self.words if w.vocabulary == vocabulary)

    def meaning(self, means: str) -> Word | None:
        return next((w for w in self.words if w.means == means), None)

    def kinds(self) -> tuple[str, ...]:
        """The vocabularies that have words here, in the fixed order."""
        return tuple(v for v in VOCABULARIES if self.of(v))

    def to_list(self) -> list[dict[str, str]]:
        return [{"word": w.word, "bits": w.bits, "means": w.means} for w in self.words]

    @classmethod
    def from_list(cls, raw: Any) -> Vocabulary:
        if not isinstance(raw, list | tuple):
            raise ValidationError("vocabulary must be a list of {word, bits, means}")
        return cls(check_word(entry) for entry in raw)


def default_vocabulary() -> Vocabulary:
    return Vocabulary(Word(*entry) for entry in DEFAULT_WORDS)


def check_word(entry: Any) -> Word:
    if not isinstance(entry, Mapping) or set(entry) != {"word", "bits", "means"}:
        raise ValidationError(f"a vocabulary entry needs exactly word, bits and means: {entry!r}")
    name, bits, means = entry["word"], entry["bits"], entry["means"]
    if (not isinstance(name, str) or not name[:1].isalpha()
            or not name.replace("-", "").isalnum()):
        raise ValidationError(f"word name {name!r} must start with a letter and hold only "
                              "letters, digits and '-'")
    if (not isinstance(bits, str) or not 1 <= len(bits) <= MAX_BITS
            or set(bits) - {"0", "1"} or "1" not in bits):
        raise ValidationError(f"word {name!r}: bits {bits!r} must be a bit-string of 1 to "
                              f"{MAX_BITS} 0s and 1s with at least one 1")
    check_meaning(str(means), name)
    return Word(name, bits, str(means))


def check_meaning(means: str, name: str = "") -> str:
    kind, _, value = means.partition(":")
    if kind not in _VALID or value not in _VALID[kind]:
        options = "; ".join(f"{k}:{'|'.join(v)}" for k, v in _VALID.items())
        raise ValidationError(f"word {name!r}: unknown meaning {means!r} (use {options})")
    return means


def _unique(index: dict[str, Word], words: tuple[Word, ...], what: str) -> dict[str, Word]:
    if len(index) != len(words):
        raise ValidationError(f"two words of the vocabulary share one {what}")
    return index
