"""Teaching a Khepera step by step from the shell, then running and evaluating what it learned."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robota_teach.core.trajectory import Trajectory
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, ok, sha256
from tests.png_checks import assert_png_drawing


def fails(db: Path, *args: str) -> str:
    result = cli(db, *args)
    assert result.exit_code == 1, result.stdout
    assert result.stderr.startswith("Error: ")
    return result.stderr


def counts(db: Path) -> dict[str, int]:
    with EventStore.open(str(db)) as store:
        return store.event_counts()


@pytest.fixture
def taught(db_path: Path) -> Path:
    """A session with an Avoid task and a Wander behaviour that uses it, taught by hand."""
    ok(db_path, "session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room",
       "--seed", "4")
    ok(db_path, "scaffold", "k1", "robot-move", "--x", "30", "--y", "30", "--heading-deg", "180")
    ok(db_path, "learn", "k1", "start", "--level", "task", "--label", "Avoid")
    ok(db_path, "mould", "k1", "turn_left", "--times", "4")
    ok(db_path, "goal", "k1")
    ok(db_path, "learn", "k1", "stop")
    ok(db_path, "learn", "k1", "start", "--level", "behaviour", "--label", "Wander", "--k", "1")
    ok(db_path, "mould", "k1", "forward", "--times", "3")
    ok(db_path, "mould", "k1", "Avoid")
    ok(db_path, "learn", "k1", "stop")
    return db_path


def test_a_session_taught_from_the_shell_records_every_act(taught: Path) -> None:
    with EventStore.open(str(taught)) as store:
        types = [e.event_type for e in store.read_stream("k1")]
    assert types[:3] == ["SessionStarted", "ScaffoldChanged", "LearningStarted"]
    assert types.count("PrimitiveMoulded") == 4 + 3 + 1
    assert types.count("GoalMarked") == 1 and "MemoryKSet" in types
    out = json.loads(ok(taught, "mould", "k1", "turn_right", "--json"))
    assert out["learning"] is None and out["events"] == 1  # intermediate mode: executed only
    with EventStore.open(str(taught)) as store:
        assert store.read_stream("k1")[-1].event_type == "CompetenceExecuted"


def test_run_records_its_own_stream_and_plots(taught: Path, tmp_path: Path) -> None:
    plot = tmp_path / "run.png"
    out = json.loads(ok(taught, "run", "k1", "--steps", "60", "--seed", "2", "--plot", str(plot),
                        "--json"))
    assert out["competence"] == "Wander" and out["steps"] == 60 and out["reason"] == "steps"
    assert_png_drawing(plot)
    with EventStore.open(str(taught)) as store:
        info = store.get_session(out["run"])
        stream = store.read_stream(out["run"])
    assert (info.kind, info.parent) == ("run", "k1")
    trajectory = Trajectory.from_events(stream)
    assert len(trajectory) == 60 and all(c[0] == "Wander" for c in trajectory.chains)
    assert stream[-1].event_type == "RunFinished"
    again = json.loads(ok(taught, "run", "k1", "--steps", "60", "--seed", "2", "--json"))
    assert again["run"] != out["run"] and again["end"] == out["end"]  # deterministic


def test_evaluate_reports_success_and_collisions(taught: Path) -> None:
    first = json.loads(ok(taught, "evaluate", "k1", "--trials", "4", "--seed", "3", "--json"))
    # Exact figures for seed 3, so that any change to teaching or judging shows here.
    assert (first["trials"], first["successes"], first["success_rate"]) == (4, 2, 0.5)
    assert (first["collisions"], first["trials_with_collisions"]) == (2, 2)
    again = json.loads(ok(taught, "evaluate", "k1", "Wander", "--trials", "4", "--seed", "3",
                          "--json"))
    assert again == first


def test_scaffold_changes_the_world_and_is_checked(taught: Path) -> None:
    ok(taught, "scaffold", "k1", "object-place", "--id", "can", "--material", "plastic",
       "--x", "50", "--y", "20")
    ok(taught, "scaffold", "k1", "object-remove", "--id", "can")
    ok(taught, "scaffold", "k1", "container-place", "--name", "basket", "--x", "70", "--y", "50")
    before = counts(taught)
    assert "lamp" in fails(taught, "scaffold", "k1", "lamp", "on")  # obstacle-room has no lamp
    assert "no object" in fails(taught, "scaffold", "k1", "object-remove", "--id", "ghost")
    assert "needs --x" in fails(taught, "scaffold", "k1", "robot-move", "--y", "3",
                                "--heading-deg", "0")
    assert "unknown scaffold" in fails(taught, "scaffold", "k1", "teleport")
    assert counts(taught) == before


def test_bad_commands_fail_cleanly_and_change_nothing(taught: Path) -> None:
    ok(taught, "session", "new", "doll", "--robot", "robota")
    before = counts(taught)
    err = fails(taught, "mould", "k1", "fly")
    assert "unknown action 'fly'" in err and "forward" in err and "Wander" in err
    assert "robota session" in fails(taught, "mould", "doll", "forward")
    assert "not learning" in fails(taught, "goal", "k1")
    assert "start learning first" in fails(taught, "negative", "k1", "forward", "backward")
    assert "needs --level and --label" in fails(taught, "learn", "k1", "start")
    assert "no session" in fails(taught, "mould", "nobody", "forward")
    assert "expects 'start' or 'stop'" in fails(taught, "learn", "k1", "pause")
    assert counts(taught) == before


def test_lesson_run_prints_the_teaching_effort(db_path: Path, tmp_path: Path) -> None:
    lesson = tmp_path / "short.toml"
    lesson.write_text('name = "short"\nrobot = "khepera"\ndescription = "d"\n'
                      'world = "light-room"\nseed = 5\n\n[[teach]]\ncompetence = "Avoid"\n'
                      'level = "task"\nteacher = "avoid-obstacles"\nepisodes = 3\n',
                      encoding="utf-8")
    out = ok(db_path, "lesson", "run", str(lesson))
    shown = out.splitlines()
    cells = [[c.strip() for c in line.split("│")[1:-1]] for line in shown]
    assert shown[0] == "Lesson 'short' taught in session 'short'."
    assert cells[5] == ["Avoid", "task", "3", "1", "3", "34"]
    assert cells[11] == ["totals", "moulding steps 34, scaffolds 4, episodes 3, competences 1, "
                                   "events 48"]
    before = sha256(db_path)
    refused = fails(db_path, "lesson", "run", str(lesson))
    assert refused.startswith("Error: session 'short' already has lesson 'short' (taught with "
                              "seed 5); nothing was changed")
    assert len(refused.splitlines()) == 1 and sha256(db_path) == before  # byte for byte
    report = json.loads(ok(db_path, "lesson", "run", str(lesson), "--session", "again",
                           "--json"))
    assert report["effort"]["Avoid"]["episodes"] == 3 and report["robot"] == "khepera"
    assert report["budget"]["Avoid"]["episodes"] == 3 and report["budget_summary"]["steps"] == 1
    listed = json.loads(ok(db_path, "lesson", "list", "--json"))
    assert {"scared-of-light", "tidy-up"} <= {x["name"] for x in listed if x["robot"] ==
                                               "khepera"}
