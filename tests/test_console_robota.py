"""Teaching Robota in the console: keys show, touch, tilt, press and record; time passes as
the doll's clock runs; the events stored are those of the same acts as CLI commands."""

from __future__ import annotations

from pathlib import Path

import pytest

from robota_teach.console.robota_screen import RobotaScreen
from tests.console_helpers import drive, form, ok, rows, verified

pytest.importorskip("textual")

NEW = ("session", "new", "d1", "--robot", "robota", "--seed", "2")

CONSOLE_ACTS: list[str] = [
    "a", "full_stop", "full_stop",  # show the left hand, let two ticks pass
    "3",  # press key 3
    "greater_than_sign",  # one second
    "m", "t",  # touch the mouth, tilt the doll
    "r", *form("3", "hello"),  # record a word on key 3
    "full_stop", "z", "c", "f", "g", "h", "j", "0", "t",
    "k", *form("7"),  # press a key by number
]
CLI_ACTS: list[tuple[str, ...]] = [
    ("show", "d1", "hand-left"), ("wait", "d1", "1"), ("wait", "d1", "1"),
    ("press", "d1", "3"),
    ("wait", "d1", "20"),
    ("touch", "d1", "mouth"), ("tilt", "d1"),
    ("record", "d1", "3", "hello"),
    ("wait", "d1", "1"), ("show", "d1", "look-left"), ("show", "d1", "look-right"),
    ("touch", "d1", "foot_left"), ("touch", "d1", "foot_right"), ("touch", "d1", "hand_left"),
    ("touch", "d1", "hand_right"), ("press", "d1", "10"), ("tilt", "d1"),
    ("press", "d1", "7"),
]


def test_keys_store_the_same_events_as_the_commands_byte_for_byte(tmp_path: Path) -> None:
    by_keys, by_commands = tmp_path / "keys.db", tmp_path / "commands.db"
    ok(by_keys, *NEW, "--keys", "10")
    ok(by_commands, *NEW, "--keys", "10")
    drive(by_keys, "d1", CONSOLE_ACTS)
    for command in CLI_ACTS:
        ok(by_commands, *command)
    stored = rows(by_keys, "d1")
    assert stored == rows(by_commands, "d1")
    types = [r[1] for r in stored]
    assert types.count("KeyPressed") == 3 and types.count("TicksWaited") == 4
    assert "ActuatorChanged" in types and "SoundRecorded" in types
    verified(by_keys, "d1")


def test_the_clock_runs_tick_by_tick_while_the_doll_is_busy_and_waits_are_stored_once(
        tmp_path: Path) -> None:
    """Time driven explicitly: each call of pass_ticks(1) is one 50 ms tick of the clock."""
    db = tmp_path / "d.db"
    ok(db, *NEW)

    def run(ticks: int):  # noqa: ANN202
        def advance(app) -> None:  # noqa: ANN001
            screen = app.screen
            assert isinstance(screen, RobotaScreen)
            screen.running = True
            for _ in range(ticks):
                screen.pass_ticks(1)
        return advance

    drive(db, "d1", ["a", run(30), "3", run(5), "space"])
    stored = [(r[1], r[3], r[4]) for r in rows(db, "d1")]
    waits = [(payload, tick) for kind, payload, tick in stored if kind == "TicksWaited"]
    # The receptor is lit at tick 0, the arm goes up at tick 1 and down at tick 7: followed
    # tick by tick, then one wait for the quiet rest; after the key press (lit 2 ticks) the
    # same; the pause stores the rest.
    assert [p for p, _ in waits] == ['{"ticks":1}'] * 7 + ['{"ticks":23}'] + \
        ['{"ticks":1}'] * 2 + ['{"ticks":3}']
    pressed = [tick for kind, _, tick in stored if kind == "KeyPressed"]
    assert pressed == [31]
    assert sum(int(p.split(":")[1].rstrip("}")) for p, _ in waits) == 35
    verified(db, "d1")


def test_the_timer_counts_the_ticks_the_wall_clock_says_have_passed(tmp_path: Path) -> None:
    db = tmp_path / "d.db"
    ok(db, *NEW)

    def late_timer(app) -> None:  # noqa: ANN001
        screen = app.screen
        now = [100.0]
        screen.wall_clock = lambda: now[0]
        screen.running, screen.counted_until = True, 100.0
        for at in (100.37, 100.38, 100.42):  # fired late (7 ticks), early (none), then 1
            now[0] = at
            screen.on_tick()
        screen.action_pause()  # stores what passed as one wait

    drive(db, "d1", [late_timer])
    assert [(r[1], r[3]) for r in rows(db, "d1")][1:] == [("TicksWaited", '{"ticks":8}')]


def test_the_screen_shows_the_doll_and_what_the_network_learned(tmp_path: Path) -> None:
    db = tmp_path / "d.db"
    ok(db, *NEW)
    seen: dict[str, str] = {}

    def look(app) -> None:  # noqa: ANN001
        seen["doll"] = str(app.screen.query_one("#doll").render())
        seen["drama"] = str(app.screen.query_one("#drama").render())
        seen["status"] = str(app.screen.status_text())

    drive(db, "d1", ["a", "full_stop", "full_stop", "3", "full_stop", look])
    assert seen["status"].startswith("d1 PAUSED tick 5 (0.25 s)")
    assert "\\" in seen["doll"].splitlines()[1]  # the right arm is up, mirroring
    assert "newest connections" in seen["drama"]
    assert "key:3→" in seen["drama"] or "→key:3" in seen["drama"]
    assert "key 3 → " in seen["drama"]


def test_undo_retracts_the_last_act_as_the_undo_command_does(tmp_path: Path) -> None:
    pytest.importorskip("robota_teach.app.episodes")
    by_keys, by_commands = tmp_path / "keys.db", tmp_path / "commands.db"
    for db in (by_keys, by_commands):
        ok(db, *NEW)
    drive(by_keys, "d1", ["3", "full_stop", "a", "u"])
    for command in [("press", "d1", "3"), ("wait", "d1", "1"), ("show", "d1", "hand-left"),
                    ("undo", "d1")]:
        ok(by_commands, *command)
    assert rows(by_keys, "d1") == rows(by_commands, "d1")
    assert rows(by_keys, "d1")[-1][1] == "EventsRetracted"
    verified(by_keys, "d1")


def test_quitting_stores_the_time_that_passed_since_the_last_act(tmp_path: Path) -> None:
    db = tmp_path / "d.db"
    ok(db, *NEW)

    def five_ticks(app) -> None:  # noqa: ANN001
        app.screen.running = True
        for _ in range(5):
            app.screen.pass_ticks(1)

    drive(db, "d1", ["3", "full_stop", "full_stop", five_ticks, "q"])
    assert [(r[1], r[3]) for r in rows(db, "d1")][-1] == ("TicksWaited", '{"ticks":5}')
    verified(db, "d1")
