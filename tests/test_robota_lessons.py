"""Robota lesson files: the built-in ones parse; errors name the file, the line and the field."""

from __future__ import annotations

from pathlib import Path

import pytest

from robota_teach.core.errors import ValidationError
from robota_teach.core.robota.lesson_format import parse_lesson

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"

GOOD = """name = "mini"
robot = "robota"
description = "two items"
keys = 8

[teaching]
max_trials = 2

[words]
you = 1
touch = 2

[[sequence]]
key = 3
moves = ["hand-left", "look-right"]
delays = [1.0]

[[sentence]]
trigger = "touch:mouth"
words = ["you", "touch"]
"""


def test_builtin_lessons_parse_with_their_sizes():
    sizes = {}
    for path in sorted(LESSONS.glob("robota-*.toml")):
        lesson = parse_lesson(path.read_text(), path.name)
        sizes[lesson.name] = (lesson.keys, len(lesson.items))
    assert sizes == {"robota-sequences": (8, 8), "robota-sentences": (12, 10),
                     "robota-32-keys": (32, 32)}


def test_sentences_share_words_and_have_four_each():
    path = LESSONS / "robota-sentences.toml"
    lesson = parse_lesson(path.read_text(), path.name)
    assert all(len(item.words) == 4 for item in lesson.items)
    words = [w for item in lesson.items for w in item.words]
    assert len(set(words)) < len(words)


def test_a_lesson_turns_seconds_into_ticks_and_moves_into_mirrored_motors():
    lesson = parse_lesson(GOOD, "mini.toml")
    seq, sentence = lesson.items
    assert (seq.trigger, seq.targets, seq.delays, seq.press_after) == (
        "key:3", ("motor:arm_right", "motor:head_right"), (20,), 10)
    assert (sentence.targets, sentence.delays) == (("key:1", "key:2"), (10, 10))
    assert lesson.teaching.max_trials == 2


@pytest.mark.parametrize("old, new, message", [
    ('moves = ["hand-left", "look-right"]', 'moves = ["hand-left", "fly"]',
     "mini.toml line 15: sequence 1: field 'moves': unknown movement 'fly'"),
    ("key = 3", "key = 9", "mini.toml line 14: sequence 1: field 'key': unknown key 9"),
    ("delays = [1.0]", "delays = [1.0, 2.0]", "line 16: sequence 1: field 'delays': needs 1"),
    ("delays = [1.0]", "delays = [20.0]", "line 16: sequence 1: field 'delays': must be a number"),
    ('words = ["you", "touch"]', 'words = ["you", "kiss"]',
     "line 20: sentence 1: field 'words': word 'kiss' has no key"),
    ('trigger = "touch:mouth"', 'trigger = "touch:nose"',
     "line 19: sentence 1: field 'trigger': unknown switch 'nose'"),
    ("max_trials = 2", "max_trials = 0", "line 7: field 'max_trials': must be a whole number"),
    ("touch = 2", "touch = 1", "two words share one key"),
    ('robot = "robota"', 'robot = "khepera"', "line 2: field 'robot': expected 'robota'"),
    ('moves = ["hand-left", "look-right"]', 'moves = ["hand-left", "hand-left"]',
     "field 'moves': a movement may appear only once"),
    ("keys = 8", "keys = 8\ncolour = 1", "line 5: field 'colour': unknown field"),
])
def test_validation_errors_name_the_line_and_the_field(old, new, message):
    assert old in GOOD
    with pytest.raises(ValidationError) as err:
        parse_lesson(GOOD.replace(old, new), "mini.toml")
    assert message in str(err.value)


def test_unparsable_toml_is_a_validation_error():
    with pytest.raises(ValidationError, match="mini.toml"):
        parse_lesson("name = ", "mini.toml")
