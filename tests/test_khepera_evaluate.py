"""Evaluating a Khepera session: criteria chosen per competence, parallel trials identical to
serial ones, continuous execution, limits, and lessons taught once."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from robota_teach.app import khepera
from robota_teach.app.khepera_trials import CONTINUOUS_STEP_FACTOR
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.limits import MAX_TRIALS
from robota_teach.sim.khepera import load_world
from robota_teach.sim.khepera.teachers_light import clearance
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256

# Poses in obstacle-room (80 x 60, boxes at (10,10), (60,8), (15,40), (55,40), (36,48)) close to
# a wall or a box and facing it, where an obstacle-avoidance task has something to do.
NEAR = [(75.0, 30.0, 0.0), (5.0, 30.0, math.pi), (40.0, 5.0, -math.pi / 2),
        (48.0, 56.0, math.pi / 2), (22.0, 14.0, math.pi), (56.0, 14.0, 0.0),
        (30.0, 44.0, math.pi), (50.0, 44.0, 0.0), (70.0, 50.0, 0.3), (8.0, 50.0, 2.8)]
OPEN = [(40.0, 30.0, 0.0), (40.0, 25.0, 1.5), (30.0, 30.0, -2.0)]


def teach_avoid(db: Path, session: str, good: bool) -> None:
    """By hand through the CLI, as a user would: put the robot near something, then (good)
    turn it until its way is clear or (bad) drive it on until it touches, and mark the goal; a
    few goals in open floor. The teacher judges the way ahead from the pose each act prints."""
    spec = load_world("obstacle-room")
    shell(db, "session", "new", session, "--robot", "khepera", "--world", "obstacle-room",
          "--seed", "4")
    for x, y, heading in NEAR + OPEN:
        pose = shell(db, "scaffold", session, "robot-move", "--x", str(x), "--y", str(y),
                     "--heading-deg", repr(math.degrees(heading)), "--json")["pose"]
        shell(db, "learn", session, "start", "--level", "task", "--label", "Avoid", "--k", "1")
        for _ in range(40 if (x, y, heading) in NEAR else 0):
            way = clearance(spec, SimpleNamespace(**pose))
            if (good and way > 8.0) or (not good and way <= 0.0):
                break
            pose = shell(db, "mould", session, "turn_left" if good else "forward",
                         "--json")["pose"]
        shell(db, "goal", session)
        shell(db, "learn", session, "stop")


def shell(db: Path, *args: str) -> dict:
    result = cli(db, *args)
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout) if "--json" in args else {}


CRAMPED = """name = "cramped"
[arena]
width = 30.0
height = 24.0
[robot]
x = 15.0
y = 12.0
[[obstacles]]
x = 4.0
y = 4.0
width = 5.0
height = 5.0
"""


@pytest.fixture(scope="module")
def hand_taught(tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("hand")
    (folder / "cramped.toml").write_text(CRAMPED, encoding="utf-8")
    db = folder / "hand.db"
    teach_avoid(db, "good", good=True)
    teach_avoid(db, "bad", good=False)
    return db


def evaluated(db: Path, session: str, *options: str) -> dict:
    """``evaluate SESSION Avoid --trials 20 --seed 3 OPTIONS --json`` from the shell."""
    return shell(db, "evaluate", session, "Avoid", "--trials", "20", "--seed", "3", *options,
                 "--json")


def test_a_hand_taught_task_is_judged_by_its_goal_and_collisions(hand_taught: Path) -> None:
    cramped = str(hand_taught.parent / "cramped.toml")  # nearly every start faces something
    good = evaluated(hand_taught, "good", "--world", cramped)
    bad = evaluated(hand_taught, "bad", "--world", cramped)
    assert good["criterion"] == bad["criterion"] == "goal-without-collision"
    assert good["successes"] == 20 and good["collisions"] == 0, good["failures"]
    assert bad["successes"] == 5 and bad["collisions"] == 15, bad  # drove on into things
    assert {f["reason"] for f in bad["failures"]} == {"1 collision"}
    asked = evaluated(hand_taught, "good", "--world", cramped, "--criterion",
                      "goal-without-collision")
    assert asked == good
    names = [c["name"] for c in good["criteria"]]
    assert names == ["scared-of-light", "tidy-up", "tidy-up-copper", "goal-without-collision",
                     "no-collision"]


def test_another_criterion_can_be_asked_for(hand_taught: Path) -> None:
    result = evaluated(hand_taught, "good", "--criterion", "no-collision:50")
    assert result["criterion"] == "no-collision:50" and result["steps"] == 50
    assert result["successes"] == 20 and result["collisions"] == 0
    before = sha256(hand_taught)
    refused = cli(hand_taught, "evaluate", "good", "Avoid", "--criterion", "tidy")
    assert refused.exit_code == 1 and refused.stderr.startswith("Error: unknown criterion 'tidy'")
    assert sha256(hand_taught) == before
    with EventStore.open(str(hand_taught)) as store, \
            pytest.raises(ValidationError, match="unknown criterion 'tidy'"):
        khepera.evaluate(store, "good", "Avoid", 5, 3, criterion="tidy")


def test_parallel_trials_give_byte_identical_results(hand_taught: Path) -> None:
    with EventStore.open(str(hand_taught)) as store:
        one = khepera.evaluate(store, "good", "Avoid", 8, 11, jobs=1)
        two = khepera.evaluate(store, "good", "Avoid", 8, 11, jobs=2)
    assert json.dumps(one, sort_keys=True) == json.dumps(two, sort_keys=True)


def test_progress_is_reported_trial_by_trial_in_order(hand_taught: Path) -> None:
    seen: list[tuple[int, int]] = []
    with EventStore.open(str(hand_taught)) as store:
        khepera.evaluate(store, "good", "Avoid", 4, 1, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]


def test_evaluate_draws_a_progress_bar_of_the_trials_on_a_terminal(
        hand_taught: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from rich.console import Console

    from robota_teach.cli import teach_cmds

    screen = io.StringIO()
    monkeypatch.setattr(teach_cmds, "err_console",
                        Console(file=screen, force_terminal=True, width=100))
    result = shell(hand_taught, "evaluate", "good", "Avoid", "--trials", "3", "--json")
    assert result["trials"] == 3
    drawn = screen.getvalue()
    assert "evaluating good: trials" in drawn and "3/3" in drawn


def test_continuous_mode_gets_three_times_the_steps_and_says_so(hand_taught: Path) -> None:
    with EventStore.open(str(hand_taught)) as store:
        discrete = khepera.evaluate(store, "good", "Avoid", 3, 2)
        continuous = khepera.evaluate(store, "good", "Avoid", 3, 2, continuous=True)
        run = khepera.run(store, "good", "Avoid", None, 2, None, None, continuous=True)
    assert discrete["mode"] == "discrete" and continuous["mode"] == "continuous"
    assert continuous["steps"] == CONTINUOUS_STEP_FACTOR * discrete["steps"]
    assert run["mode"] == "continuous" and run["criterion"] == "goal-without-collision"


def test_limits_are_enforced_before_anything_runs(hand_taught: Path) -> None:
    with EventStore.open(str(hand_taught)) as store, \
            pytest.raises(ValidationError, match=f"between 1 and {MAX_TRIALS}"):
        khepera.evaluate(store, "good", "Avoid", MAX_TRIALS + 1, 0)
    result = cli(hand_taught, "evaluate", "good", "--trials", str(MAX_TRIALS + 1))
    assert result.exit_code == 2 and "10000" in result.stderr
    result = cli(hand_taught, "evaluate", "good", "Avoid", "--jobs", "0")
    assert result.exit_code == 2


def test_evaluate_help_lists_the_criteria_and_the_bounds(hand_taught: Path) -> None:
    text = cli(hand_taught, "evaluate", "--help").stdout
    for word in ("scared-of-light", "tidy-up-copper", "goal-without-collision",
                 "no-collision:N", "10,000", "--jobs", "--continuous"):
        assert word in text


HEADER = 'name = "mine"\nrobot = "khepera"\ndescription = "d"\nworld = "light-room"\nseed = 1\n'
BODY = '[[teach]]\ncompetence = "Back"\nlevel = "sequence"\nactions = ["backward"]\n'


def test_a_lesson_goes_into_a_session_once(tmp_path: Path, store: EventStore) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(HEADER + BODY, encoding="utf-8")
    report = khepera.run_lesson(store, path, None, None)
    assert report["budget"]["Back"]["episodes"] == 1
    before = store.event_counts()
    with pytest.raises(ValidationError, match="session 'mine' already has lesson 'mine'"):
        khepera.run_lesson(store, path, None, None)
    khepera.new_session(store, "other", 1, "light-room")
    khepera.run_lesson(store, path, "other", None)
    with pytest.raises(ValidationError, match="session 'other' already has lesson 'mine' "
                                              r"\(taught with seed 1\)"):
        khepera.run_lesson(store, path, "other", 5)
    assert store.event_counts()["mine"] == before["mine"]


def test_evaluate_reports_the_success_rates_95_percent_interval(hand_taught: Path) -> None:
    cramped = str(hand_taught.parent / "cramped.toml")
    bad = evaluated(hand_taught, "bad", "--world", cramped)  # 5 of 20
    interval = bad["success_interval"]
    assert interval["level"] == 0.95
    assert interval["low"] == pytest.approx(0.1119, abs=5e-5)  # Wilson, 5 of 20
    assert interval["high"] == pytest.approx(0.4687, abs=5e-5)
    good = evaluated(hand_taught, "good", "--world", cramped)  # 20 of 20
    assert good["success_interval"]["high"] == 1.0 and good["success_interval"]["low"] < 0.9
    shown = cli(hand_taught, "evaluate", "bad", "Avoid", "--trials", "20", "--seed", "3",
                "--world", cramped)
    assert shown.exit_code == 0, shown.stderr
    assert "0.112-0.469 (95%, Wilson)" in shown.stdout
