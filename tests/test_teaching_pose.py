"""Teaching steps record where the robot was: exported, checked by replay, never learned from."""

from __future__ import annotations

import csv
import json
import math
import sqlite3
from dataclasses import replace
from pathlib import Path

import pytest

from robota_teach.app.khepera_memory import ADAPTER
from robota_teach.core.projection import fold
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, ok

POSED = ("PrimitiveMoulded", "NegativeExampleMarked", "GoalMarked", "CompetenceExecuted")


@pytest.fixture
def taught(db_path: Path) -> Path:
    ok(db_path, "session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room",
       "--seed", "4")
    ok(db_path, "scaffold", "k1", "robot-move", "--x", "30", "--y", "40", "--heading-deg", "90")
    ok(db_path, "mould", "k1", "forward")  # intermediate mode
    ok(db_path, "learn", "k1", "start", "--level", "task", "--label", "Avoid")
    ok(db_path, "mould", "k1", "turn_left", "--times", "2")
    ok(db_path, "negative", "k1", "forward", "turn_right")
    ok(db_path, "goal", "k1")
    ok(db_path, "learn", "k1", "stop")
    return db_path


def steps(db: Path) -> list:
    with EventStore.open(str(db)) as store:
        return [e for e in store.read_stream("k1") if e.event_type in POSED]


def test_every_teaching_step_records_the_pose_it_was_taken_in(taught: Path) -> None:
    found = steps(taught)
    assert [e.event_type for e in found] == ["CompetenceExecuted", "PrimitiveMoulded",
                                             "PrimitiveMoulded", "NegativeExampleMarked",
                                             "GoalMarked"]
    assert found[0].event.pose == (30.0, 40.0, math.radians(90))  # before moving forward
    x, y, heading = found[1].event.pose
    assert x == pytest.approx(30.0, abs=0.5) and y > 40.0  # moved forward, along +y
    assert heading == pytest.approx(math.radians(90), abs=0.1)
    assert found[2].event.pose[2] > found[1].event.pose[2]  # a left turn happened between
    assert found[4].event.pose[2] < found[3].event.pose[2]  # the correction turned right


def test_the_learner_never_reads_the_pose(taught: Path) -> None:
    with EventStore.open(str(taught)) as store:
        events = store.read_stream("k1")
    moved = [e._replace(event=replace(e.event, pose=(1.0, 2.0, 3.0)))
             if e.event_type in POSED else e for e in events]
    assert ADAPTER.dump(fold(ADAPTER, moved)) == ADAPTER.dump(fold(ADAPTER, events))


def _rewrite(db: Path, change) -> None:  # noqa: ANN001
    """Change the stored payloads of the session's teaching steps in place."""
    con = sqlite3.connect(db)
    rows = con.execute("SELECT position, event_type, schema_version, payload FROM rt_events "
                       "WHERE stream = 'k1' AND event_type IN (?, ?, ?, ?)", POSED).fetchall()
    for position, etype, schema_version, payload in rows:
        version, new = change(etype, schema_version, json.loads(payload))
        con.execute("UPDATE rt_events SET schema_version = ?, payload = ? WHERE position = ?",
                    (version, json.dumps(new, sort_keys=True, separators=(",", ":")), position))
    con.commit()
    con.close()


def test_replay_verify_names_a_tampered_pose(taught: Path) -> None:
    first = steps(taught)[1].position

    def shift(etype: str, version: int, payload: dict) -> tuple[int, dict]:
        if etype == "PrimitiveMoulded" and payload["pose"] == list(steps(taught)[1].event.pose):
            payload["pose"][0] += 0.5
        return version, payload

    _rewrite(taught, shift)
    result = cli(taught, "replay", "k1", "--verify")
    assert result.exit_code == 1
    assert result.stderr.startswith(f"Error: position {first} (PrimitiveMoulded, version 5): "
                                    "field 'pose[0]': stored ")
    assert result.stderr.count("\n") == 1


def test_steps_stored_before_poses_were_recorded_have_none(taught: Path, tmp_path: Path
                                                          ) -> None:
    before = {e.position: e.event for e in steps(taught)}

    def older(etype: str, version: int, payload: dict) -> tuple[int, dict]:
        del payload["pose"]
        return version - 1, payload  # the schema each type had before the pose

    _rewrite(taught, older)
    after = steps(taught)
    assert [e.schema_version for e in after] == [2, 1, 1, 1, 1]
    assert all(e.event.pose is None for e in after)
    assert [replace(e.event, pose=before[e.position].pose) for e in after] == list(
        before.values())
    ok(taught, "replay", "k1", "--verify")
    ok(taught, "check")
    ok(taught, "export", "k1", "--format", "csv", "-o", str(tmp_path / "k1.csv"))
    with open(tmp_path / "k1.csv", encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 5 and {(r["x"], r["y"], r["heading"]) for r in rows} == {("", "", "")}
