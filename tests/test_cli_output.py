"""What commands print for people: counts with the right plural, values listed as words, and
the exact text of the main read commands on a small hand-taught session."""

from __future__ import annotations

from robota_teach.core.wording import count, one_of, unknown


def test_counts_say_one_thing_and_many_things() -> None:
    assert [count(n, "event") for n in (0, 1, 2)] == ["0 events", "1 event", "2 events"]
    assert count(1, "session memory", "session memories") == "1 session memory"
    assert count(3, "session memory", "session memories") == "3 session memories"


def test_values_are_listed_as_a_sentence_lists_them() -> None:
    assert one_of([]) == "" and one_of(["a"]) == "a" and one_of(["a", "b"]) == "a or b"
    assert one_of(["a", "b", "c"]) == "a, b or c"
    assert one_of(("x", "y"), "and") == "x and y"


def test_a_refusal_names_the_valid_values_one_way() -> None:
    assert unknown("robot", "dog", ("khepera", "robota")) == \
        "unknown robot 'dog': valid robots are khepera, robota"
    assert unknown("criterion", "x", ["a"], "criteria") == \
        "unknown criterion 'x': valid criteria are a"
