"""Damaged rows inside a database: `check` names them, and no command crashes on them.

Projection rows and checkpoints are caches of a fold of the events; a damaged one is reported
by `check` (with the command that writes it anew), while reads and teaching fall back to folding
the events.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from tests.bad_inputs import assert_ok, assert_refused, copy_db, run_cli


@pytest.fixture(scope="module")
def taught(tmp_path_factory: pytest.TempPathFactory) -> Path:
    db = tmp_path_factory.mktemp("damage") / "d.db"
    for args in (["session", "new", "k", "--robot", "khepera", "--world", "empty"],
                 ["learn", "k", "start", "--level", "task", "--label", "Go"],
                 ["mould", "k", "forward", "--times", "3"], ["goal", "k"],
                 ["learn", "k", "stop"], ["session", "new", "r", "--robot", "robota"],
                 ["press", "r", "1"], ["wait", "r", "5"]):
        assert_ok(db, *args)
    return db


def _sql(db: Path, statement: str, *params: object) -> None:
    with sqlite3.connect(db) as conn:
        conn.execute(statement, params)
    conn.close()


def _first_checkpoint(db: Path, projection: str) -> tuple[int, str]:
    with sqlite3.connect(db) as conn:
        row = conn.execute("SELECT position, state FROM rt_checkpoints WHERE projection = ? "
                           "ORDER BY position LIMIT 1", (projection,)).fetchone()
    conn.close()
    return int(row[0]), str(row[1])


def _check_problems(db: Path) -> list[str]:
    result = run_cli(db, "check", "--json")
    assert result.exit_code == 1, result.stdout
    assert "Traceback" not in result.stderr
    return json.loads(result.stdout)["problems"]


CHECKPOINT_DAMAGE = {
    "not json": lambda text: "{broken",
    "not an object": lambda text: "[1, 2]",
    "no state": lambda text: json.dumps({"events": 3}),
    "state of another kind": lambda text: json.dumps({"events": 3, "state": "x"}),
    "events not a number": lambda text: json.dumps({**json.loads(text), "events": "three"}),
    "empty": lambda text: "",
}


@pytest.mark.parametrize("session", ["k", "r"])
@pytest.mark.parametrize("damage", CHECKPOINT_DAMAGE.values(), ids=CHECKPOINT_DAMAGE.keys())
def test_a_damaged_checkpoint_is_reported_and_crashes_nothing(
    taught: Path, tmp_path: Path, session: str, damage
) -> None:
    db = copy_db(taught, tmp_path)
    position, text = _first_checkpoint(db, f"memory:{session}")
    _sql(db, "UPDATE rt_checkpoints SET state = ? WHERE projection = ? AND position = ?",
         damage(text), f"memory:{session}", position)
    problems = _check_problems(db)
    assert any(f"checkpoint at position {position} is damaged" in p or
               f"checkpoint at position {position} counts" in p for p in problems), problems
    assert all(f"rebuild {session}" in p for p in problems), problems
    if session == "k":
        assert_ok(db, "memory", "show", "k", "Go")
        assert_ok(db, "mould", "k", "forward")
    else:
        assert_ok(db, "drama", "show", "r")
        assert_ok(db, "press", "r", "2")
    assert_ok(db, "rebuild", session)
    assert assert_ok(db, "check").stdout.rstrip().endswith("OK")


def test_a_checkpoint_that_disagrees_with_the_events_is_reported(taught: Path,
                                                                 tmp_path: Path) -> None:
    db = copy_db(taught, tmp_path)
    with sqlite3.connect(db) as conn:
        position, text = conn.execute(
            "SELECT position, state FROM rt_checkpoints WHERE projection = 'memory:k' "
            "ORDER BY position DESC LIMIT 1").fetchone()
    conn.close()
    saved = json.loads(text)
    saved["state"]["hierarchy"]["events_applied"] = 999
    _sql(db, "UPDATE rt_checkpoints SET state = ? WHERE projection = 'memory:k' AND "
         "position = ?", json.dumps(saved), position)
    problems = _check_problems(db)
    assert problems == [f"session 'k': checkpoint at position {position} differs from a "
                        "rebuild at /hierarchy/events_applied (`robota-teach rebuild k` writes "
                        "it anew)"]


@pytest.mark.parametrize("row", ["x", "{}", json.dumps({"checkpoint": "3"}),
                                 json.dumps({"checkpoint": 99999}), "null"])
def test_a_damaged_projection_row_is_reported_and_mould_still_works(
    taught: Path, tmp_path: Path, row: str
) -> None:
    db = copy_db(taught, tmp_path)
    _sql(db, "UPDATE rt_projections SET state = ? WHERE name = 'memory:k'", row)
    problems = _check_problems(db)
    assert len(problems) == 1 and "projection row" in problems[0], problems
    assert_ok(db, "memory", "show", "k", "Go")
    assert_ok(db, "mould", "k", "forward")  # writes the row anew
    assert assert_ok(db, "check").stdout.rstrip().endswith("OK")


@pytest.mark.parametrize(("payload", "message"), [
    ('{"action":"forward","continuous":0,"state":[],"executed":[]}', "expected true or false"),
    ('{"action":"forward"}', "field 'continuous': missing"),
    ("not json", "not valid JSON"),
    ('{"action":"forward","continuous":false,"state":["x"],"executed":[]}', "state[0]"),
])
def test_a_damaged_event_payload_is_reported_by_check(taught: Path, tmp_path: Path,
                                                      payload: str, message: str) -> None:
    db = copy_db(taught, tmp_path)
    _sql(db, "UPDATE rt_events SET payload = ? WHERE stream = 'k' AND version = 3", payload)
    result = run_cli(db, "check")
    assert result.exit_code == 1 and message in result.stdout, result.stdout
    assert "Traceback" not in result.stderr + result.stdout


def test_teaching_on_a_damaged_event_is_one_error(taught: Path, tmp_path: Path) -> None:
    db = copy_db(taught, tmp_path)
    _sql(db, "UPDATE rt_events SET payload = 'not json' WHERE stream = 'k' AND version = 3")
    assert_refused(db, "mould", "k", "forward", message="not valid JSON")
    assert_refused(db, "memory", "show", "k", "Go", message="not valid JSON")
