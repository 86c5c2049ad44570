"""DRAMA weights as a projection: show at a position, diff, replay, check, retraction."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robota_teach.app import robota
from robota_teach.app.database import open_store
from tests.cli_helpers import cli


@pytest.fixture
def taught(db_path: Path) -> Path:
    with open_store(str(db_path)) as store:
        robota.new_session(store, "doll", 4)
        robota.show(store, "doll", "hand-left")
        robota.wait(store, "doll", 12)
        robota.show(store, "doll", "look-right")
        robota.wait(store, "doll", 20)
        robota.press(store, "doll", 3)
        robota.wait(store, "doll", 320)
    return db_path


def test_drama_show_at_a_position_and_diff(taught: Path) -> None:
    events = json.loads(cli(taught, "events", "list", "--session", "doll", "--json").stdout)
    start = events[0]["position"]
    early = json.loads(cli(taught, "drama", "show", "doll", "--at", str(start), "--json").stdout)
    now = json.loads(cli(taught, "drama", "show", "doll", "--json").stdout)
    assert early["at"] == start and now["connections"] > early["connections"]
    diff = json.loads(cli(taught, "drama", "diff", "doll", "--from", str(start), "--to",
                          str(events[-1]["position"]), "--json").stdout)
    gained = {(c["src"], c["dst"]) for c in diff["gained"]}
    # hand-left is seen by the chest's right detector (mirror-fashion), look-right by the
    # glasses' right one; each moves its motor one tick later, and the motors are inputs too:
    # the episode links all five, both ways, except the two fixed imitation connections
    episode = ("ir:chest_right", "motor:arm_right", "ir:glasses_right", "motor:head_right",
               "key:3")
    fixed = {("ir:chest_right", "motor:arm_right"), ("ir:glasses_right", "motor:head_right")}
    assert gained == {(a, b) for a in episode for b in episode if a != b} - fixed
    assert diff["lost"] == []
    same = json.loads(cli(taught, "drama", "diff", "doll", "doll", "--json").stdout)
    assert same["gained"] == same["lost"] == same["changed"] == []
    assert cli(taught, "drama", "diff", "doll", "doll").stdout.strip() == "no difference"


def test_the_projection_matches_the_doll_and_replays(taught: Path) -> None:
    with open_store(str(taught)) as store:
        from robota_teach.app.drama_memory import network_at
        from robota_teach.sim.robota.world import RobotaWorld

        projected, _ = network_at(store, "doll")
        world = RobotaWorld.replay(store.read_stream("doll"))
        assert projected.matrices_bytes() == world.matrices_bytes()
    assert cli(taught, "check").exit_code == 0
    result = cli(taught, "replay", "doll", "--verify", "--json")
    assert result.exit_code == 0 and json.loads(result.stdout)["ok"]


def test_drama_commands_refuse_a_khepera_session(taught: Path) -> None:
    cli(taught, "session", "new", "k", "--robot", "khepera", "--world", "empty")
    result = cli(taught, "drama", "show", "k")
    assert result.exit_code == 1 and "Khepera" in result.stderr
    result = cli(taught, "memory", "show", "doll", "X")
    assert result.exit_code == 1 and "drama show" in result.stderr


def test_retracting_a_demonstration_removes_its_association(taught: Path) -> None:
    def words_for(trigger: str) -> list[str]:
        result = cli(taught, "run", "doll", "--trigger", trigger, "--json")
        assert result.exit_code == 0, result.stderr
        return [a["unit"] for a in json.loads(result.stdout)["retrieved"]]

    assert words_for("key:3"), "the key retrieves the demonstrated movements"
    events = json.loads(cli(taught, "events", "list", "--session", "doll", "--json").stdout)
    taught_part = [e["position"] for e in events if e["type"] != "SessionStarted"]
    result = cli(taught, "retract", "doll", "--from", str(taught_part[0]), "--to",
                 str(taught_part[-1]))
    assert result.exit_code == 0, result.stderr
    assert words_for("key:3") == []
    assert cli(taught, "check").exit_code == 0
    assert cli(taught, "press", "doll", "2").exit_code == 0, "the session goes on after it"
