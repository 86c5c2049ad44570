"""On every built-in lesson, `episodes list` counts the teaching effort `lesson run` reports:
a Khepera lesson's learning episodes (per competence), a Robota lesson's demonstrations."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from tests.cli_helpers import cli

ROBOTA = ["robota-sequences", "robota-sentences", "robota-32-keys"]
KHEPERA = ["scared-of-light", "scared-of-light-flat", "tidy-up", "tidy-up-copper"]


def taught(db: Path, lesson: str) -> tuple[dict, dict]:
    run = cli(db, "lesson", "run", lesson, "--json")
    assert run.exit_code == 0, run.stderr
    listed = cli(db, "episodes", "list", lesson, "--json")
    assert listed.exit_code == 0, listed.stderr
    return json.loads(run.stdout), json.loads(listed.stdout)


@pytest.mark.parametrize("lesson", ROBOTA)
def test_a_robota_lesson_has_one_episode_per_demonstration(db_path, lesson) -> None:
    report, listed = taught(db_path, lesson)
    effort = report["effort"]
    assert listed["count"] == effort["demonstrations"] > 0
    items = Counter(e["item"] for e in listed["episodes"])
    assert items == Counter(effort["trials_per_item"])
    assert sum(len(e["keys"]) for e in listed["episodes"]) == effort["key_presses"]
    assert not any(e["in_progress"] or e["retracted"] != "no" for e in listed["episodes"])


@pytest.mark.slow
@pytest.mark.parametrize("lesson", KHEPERA)
def test_a_khepera_lesson_has_one_episode_per_learning_episode(db_path, lesson) -> None:
    report, listed = taught(db_path, lesson)
    assert listed["count"] == report["totals"]["episodes"] > 0
    per_competence = Counter(e["competence"] for e in listed["episodes"])
    assert per_competence == {label: e["episodes"] for label, e in report["effort"].items()}
    moulds = Counter()
    for e in listed["episodes"]:
        moulds[e["competence"]] += e["moulds"] + e["negatives"]
    assert moulds == {label: e["moulding_steps"] for label, e in report["effort"].items()}
    assert sum(e["scaffolds"] for e in listed["episodes"]) == report["totals"]["scaffolds"]


def test_dropping_a_lesson_demonstration_keeps_the_session_sound(db_path) -> None:
    taught(db_path, "robota-sequences")
    assert cli(db_path, "episodes", "drop", "robota-sequences", "3").exit_code == 0
    run = cli(db_path, "run", "robota-sequences", "--trigger", "key:3", "--json")
    assert json.loads(run.stdout)["retrieved"] == [], "key 3's only demonstration is gone"
    evaluation = json.loads(cli(db_path, "evaluate", "robota-sequences", "--json").stdout)
    assert [i["item"] for i in evaluation["items"]] == [f"sequence {n}" for n in
                                                         (1, 2, 4, 5, 6, 7, 8)]
    assert cli(db_path, "replay", "robota-sequences", "--verify").exit_code == 0
    assert cli(db_path, "check").exit_code == 0
