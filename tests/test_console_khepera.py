"""Teaching a Khepera in the console: keys mould, learn, mark goals, scaffold and execute; the
events stored are those of the same acts given as CLI commands, byte for byte."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from robota_teach.console.khepera_screen import KheperaScreen
from tests.console_helpers import choose, drive, form, ok, rows, settled, verified

pytest.importorskip("textual")

NEW = ("session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room", "--seed", "4")

# The console's keys, and the commands that do the same acts.
CONSOLE_ACTS: list[str] = [
    "m", *choose(4), *form("30", "30", "180"),  # scaffold: move the robot
    "l", *form("task", "Avoid"),
    "left", "a", "left", "a",
    "g", "e",
    "l", *form("behaviour", "Wander"),
    "up", "w", "up",
    "k", *choose(0),  # mould the learned task Avoid as a step of Wander
    "e",
    "k", *choose(0),  # not learning: intermediate mode executes Avoid
    "t", "up",  # continuous moulding
    "m", *choose(0), *form("can-1", "copper", "60", "30"),  # scaffold: place an object
    "m", *choose(3),  # lamp off (the world has none: refused, nothing stored)
    "t", "o", "f", "c", "r",  # back to discrete
]
CLI_ACTS: list[tuple[str, ...]] = [
    ("scaffold", "k1", "robot-move", "--x", "30", "--y", "30", "--heading-deg", "180"),
    ("learn", "k1", "start", "--level", "task", "--label", "Avoid"),
    *[("mould", "k1", "turn_left")] * 4,
    ("goal", "k1"),
    ("learn", "k1", "stop"),
    ("learn", "k1", "start", "--level", "behaviour", "--label", "Wander"),
    *[("mould", "k1", "forward")] * 3,
    ("mould", "k1", "Avoid"),
    ("learn", "k1", "stop"),
    ("mould", "k1", "Avoid"),
    ("mould", "k1", "forward", "--continuous"),
    ("scaffold", "k1", "object-place", "--id", "can-1", "--material", "copper", "--x", "60",
     "--y", "30"),
    ("mould", "k1", "open_gripper"), ("mould", "k1", "lower_arm"),
    ("mould", "k1", "close_gripper"), ("mould", "k1", "raise_arm"),
]


def test_keys_store_the_same_events_as_the_commands_byte_for_byte(tmp_path: Path) -> None:
    by_keys, by_commands = tmp_path / "keys.db", tmp_path / "commands.db"
    ok(by_keys, *NEW)
    ok(by_commands, *NEW)
    drive(by_keys, "k1", CONSOLE_ACTS)
    for command in CLI_ACTS:
        ok(by_commands, *command)
    stored = rows(by_keys, "k1")
    assert stored == rows(by_commands, "k1")
    types = [r[1] for r in stored]
    assert types.count("PrimitiveMoulded") == 8 and types.count("CompetenceExecuted") == 6
    assert types.count("GoalMarked") == 1 and types.count("ScaffoldChanged") == 2
    verified(by_keys, "k1")


def test_the_screen_shows_pose_features_hierarchy_and_the_events_just_stored(
        tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    ok(db, *NEW)
    seen: dict[str, str] = {}

    def look(app) -> None:  # noqa: ANN001
        screen = app.screen
        assert isinstance(screen, KheperaScreen)
        seen["status"] = str(screen.status_text())
        seen["hierarchy"] = str(screen.query_one("#hierarchy").render())
        seen["state"] = str(screen.query_one("#state").render())
        log = screen.query_one("#log")
        seen["log"] = "\n".join(line.text for line in log.lines)
        pose = screen.teaching.sim.pose
        seen["pose"] = f"{pose.x:.1f} {pose.y:.1f} {math.degrees(pose.heading):.0f}"

    drive(db, "k1", ["l", *form("task", "Avoid"), "up", "left", look])
    x, y, heading = seen["pose"].split()
    assert seen["status"].startswith(f"k1 TRAIN Avoid (task) tick 6 x {x} y {y} {heading}°")
    assert "Avoid task 2 rows k=" in seen["hierarchy"]
    assert "repulsive_force" in seen["state"] and "resistivity" in seen["state"]
    log_lines = seen["log"].splitlines()
    assert log_lines[-1].startswith("#4") and "PrimitiveMoulded turn_left" in log_lines[-1]
    assert "LearningStarted task Avoid" in log_lines[-3]


def test_a_refused_act_is_shown_as_an_error_and_stores_nothing(tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    ok(db, *NEW)
    messages: list[str] = []
    before = rows(db, "k1")
    drive(db, "k1", ["g", "e", lambda app: messages.append(str(app.screen.message))])
    assert messages == ["Error: cannot stop learning: not learning"]
    assert rows(db, "k1") == before


def test_driving_into_a_box_warns_of_the_collision(tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    ok(db, *NEW)
    ok(db, "scaffold", "k1", "robot-move", "--x", "14", "--y", "22", "--heading-deg", "-90")
    messages: list[str] = []
    drive(db, "k1", ["up"] * 2 + [lambda app: messages.append(str(app.screen.message))])
    assert messages[0].startswith("blocked: 1 of 1 step could not be made (forward)")


TAUGHT = [("scaffold", "k1", "robot-move", "--x", "30", "--y", "30", "--heading-deg", "180"),
          ("learn", "k1", "start", "--level", "task", "--label", "Avoid"),
          ("mould", "k1", "turn_left", "--times", "4"), ("goal", "k1"), ("learn", "k1", "stop"),
          ("learn", "k1", "start", "--level", "behaviour", "--label", "Wander"),
          ("mould", "k1", "forward", "--times", "3"), ("mould", "k1", "Avoid"),
          ("learn", "k1", "stop")]


def test_an_execution_run_to_its_end_stores_what_the_command_stores(tmp_path: Path) -> None:
    by_keys, by_commands = tmp_path / "keys.db", tmp_path / "commands.db"
    for db in (by_keys, by_commands):
        ok(db, *NEW)
        for command in TAUGHT:
            ok(db, *command)
    drive(by_keys, "k1", ["x", *choose(1), settled, "space", settled])  # Wander: 400 steps
    ok(by_commands, "mould", "k1", "Wander")
    assert rows(by_keys, "k1") == rows(by_commands, "k1")
    assert rows(by_keys, "k1")[-1][1] == "CompetenceExecuted"
    verified(by_keys, "k1")


def test_an_execution_watched_step_by_step_and_stopped_keeps_the_steps_run(
        tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    ok(db, *NEW)
    for command in TAUGHT:
        ok(db, *command)
    seen: list[str] = []

    def look(app) -> None:  # noqa: ANN001
        seen.append(str(app.screen.status_text()).splitlines()[0])

    drive(db, "k1", ["x", *choose(1), settled, look, "full_stop", settled, "full_stop",
                     settled, look, "up", look, "escape", settled, look])
    assert seen[0].startswith("k1 EXECUTE PAUSED Wander step 1 ")
    assert seen[1].startswith("k1 EXECUTE PAUSED Wander step 3 ")
    assert seen[2] == seen[1]  # a moulding key while executing is refused
    assert seen[3].startswith("k1 INTERMEDIATE tick")
    last = rows(db, "k1")[-1]
    assert last[1] == "CompetenceExecuted"
    executed = json.loads(last[3])
    assert executed["stopped"] is True and len(executed["executed"]) == 3
    verified(db, "k1")


def test_undo_retracts_the_last_acts_as_the_undo_command_does(tmp_path: Path) -> None:
    pytest.importorskip("robota_teach.app.episodes")
    by_keys, by_commands = tmp_path / "keys.db", tmp_path / "commands.db"
    for db in (by_keys, by_commands):
        ok(db, *NEW)
    seen: list[str] = []
    drive(by_keys, "k1", ["l", *form("task", "Avoid"), "left", "left", "left", "u", "u",
                          lambda app: seen.append(str(app.screen.query_one("#hierarchy")
                                                      .render()))])
    for command in [("learn", "k1", "start", "--level", "task", "--label", "Avoid"),
                    *[("mould", "k1", "turn_left")] * 3, ("undo", "k1"), ("undo", "k1")]:
        ok(by_commands, *command)
    assert rows(by_keys, "k1") == rows(by_commands, "k1")
    assert [r[1] for r in rows(by_keys, "k1")][-2:] == ["EventsRetracted"] * 2
    assert "Avoid task 1 rows" in seen[0]  # the memory left the two undone moulds out
    verified(by_keys, "k1")


def test_quitting_during_an_execution_stores_the_steps_it_ran(tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    ok(db, *NEW)
    for command in TAUGHT:
        ok(db, *command)
    drive(db, "k1", ["x", *choose(1), settled, "full_stop", settled, "q"])
    last = json.loads(rows(db, "k1")[-1][3])
    assert last["action"] == "Wander" and last["stopped"] is True
    assert len(last["executed"]) == 2
    verified(db, "k1")


def test_acts_stored_by_a_command_while_the_console_is_open_are_caught_up(
        tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    ok(db, *NEW)
    drive(db, "k1", ["up", lambda app: ok(db, "mould", "k1", "turn_left") and None, "up"])
    moulded = [json.loads(r[3])["action"] for r in rows(db, "k1")[1:]]
    assert moulded == ["forward", "turn_left", "forward"]
    verified(db, "k1")
