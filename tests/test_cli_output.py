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


def test_a_result_reads_as_words_not_as_data() -> None:
    from robota_teach.cli.render import field_text, value_text

    assert field_text("max_delay_error_ticks") == "max delay error ticks"
    assert [value_text(v) for v in (None, True, False, 3, 0.5, "x", [], {})] == \
        ["-", "yes", "no", "3", "0.5", "x", "none", "none"]
    assert value_text({"x": 40.0, "y": 30.0, "heading": 0.7854}) == "x 40.0, y 30.0, heading 0.7854"
    assert value_text([{"tick": 1, "unit": "ir:chest_right"}, {"tick": 2, "unit": "key:2"}]) == \
        "ir:chest_right at tick 1, key:2 at tick 2"
    assert value_text([{"item": "key 2", "expected": ["motor:arm_right"], "ok": True},
                       {"item": "key 3", "expected": [], "ok": False}]) == \
        "item key 2, expected (motor:arm_right), ok yes; item key 3, expected none, ok no"
