"""Recorded runs keep their trajectory: drawn again, executed again, and checked byte for byte."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import StoredEvent, encode
from robota_teach.core.trajectory import (
    RetrievalRecorded,
    Trajectory,
    TrajectoryEnded,
    TrajectoryRecorded,
)
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, ok
from tests.png_checks import assert_png_drawing


def stream_of(db: Path, session: str) -> list[StoredEvent]:
    with EventStore.open(str(db)) as store:
        return store.read_stream(session)


@pytest.fixture
def taught(db_path: Path) -> Path:
    """A Khepera session whose Wander behaviour drives forward and turns away from walls."""
    ok(db_path, "session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room",
       "--seed", "4")
    ok(db_path, "scaffold", "k1", "robot-move", "--x", "30", "--y", "30", "--heading-deg", "180")
    ok(db_path, "learn", "k1", "start", "--level", "behaviour", "--label", "Wander", "--k", "1")
    ok(db_path, "mould", "k1", "turn_left", "--times", "3")
    ok(db_path, "mould", "k1", "forward", "--times", "3")
    ok(db_path, "learn", "k1", "stop")
    return db_path


# ---- the core type ---------------------------------------------------------------------------

def _stored(events: list, start: int = 10) -> list[StoredEvent]:
    return [StoredEvent(start + n, "s", n + 2, e.event.event_type, 1, e.tick, "", e.event)
            for n, e in enumerate(events)]


def _sample(steps: int) -> Trajectory:
    t = Trajectory(world={"width": 1.0}, end_pose=(9.0, 9.0, 0.5), end_tick=steps * 4)
    for i in range(steps):
        t.add((float(i), 0.5), ("Top", "Task", "forward"), (i * 1.0, 2.0, 0.1), i * 4, i % 3 == 0)
    return t


def test_a_trajectory_is_stored_in_columnar_chunks_and_read_back_equal() -> None:
    t = _sample(600)
    events = t.events(size=256)
    chunks = [e.event for e in events[:-1]]
    assert [len(c.chains) for c in chunks] == [256, 256, 88]
    assert [c.first_step for c in chunks] == [0, 256, 512]
    assert [e.tick for e in events] == [0, 1024, 2048, 2400]  # each chunk's first tick, then end
    assert events[-1].event == TrajectoryEnded(600, (9.0, 9.0, 0.5), 2400, {"width": 1.0})
    back = Trajectory.from_events(_stored(events))
    assert back == t
    assert back.primitives[:1] == ["forward"] and back.competences[:1] == ["Task"]
    assert back.path[-1] == (9.0, 9.0, 0.5) and len(back.path) == 601


def test_a_chunk_out_of_place_is_named_by_its_position() -> None:
    events = _stored(_sample(300).events(size=100))
    swapped = [events[0], events[2], events[1], events[3]]
    with pytest.raises(InvalidEventError, match=r"position 12: trajectory chunk starts at step "
                                                r"200, expected 100"):
        Trajectory.from_events(swapped)
    with pytest.raises(InvalidEventError, match="position 13: the trajectory ends after 300 "
                                                "steps but its chunks hold 200"):
        Trajectory.from_events([events[0], events[1], events[3]])


def test_the_same_trajectory_encodes_to_the_same_bytes() -> None:
    first = [encode(e.event) for e in _sample(50).events()]
    assert first == [encode(e.event) for e in _sample(50).events()]


# ---- Khepera runs ----------------------------------------------------------------------------

def test_a_run_stores_its_trajectory_and_plot_draws_the_same_figure(taught: Path,
                                                                     tmp_path: Path) -> None:
    drawn, again = tmp_path / "run.png", tmp_path / "again.png"
    out = json.loads(ok(taught, "run", "k1", "--steps", "300", "--seed", "2", "--plot",
                        str(drawn), "--json"))
    stream = stream_of(taught, out["run"])
    types = [e.event_type for e in stream]
    assert types == ["SessionStarted", "TrajectoryRecorded", "TrajectoryRecorded",
                     "TrajectoryEnded", "RunFinished"]
    t = Trajectory.from_events(stream)
    assert len(t) == 300 and set(t.competences) == {"Wander"}
    assert {"turn_left", "forward"} >= set(t.primitives)
    assert t.ticks[0] == 0 and t.ticks == sorted(t.ticks) and t.end_tick > t.ticks[-1]
    assert sum(t.collided) == out["blocked_steps"]
    assert t.poses[0][:2] == (out["start"]["x"], out["start"]["y"])
    assert [round(v, 3) for v in t.end_pose[:2]] == [out["end"]["x"], out["end"]["y"]]
    assert len(t.states[0]) == 11
    printed = json.loads(ok(taught, "plot", out["run"], "-o", str(again), "--json"))
    assert printed == {"run": out["run"], "session": "k1", "steps": 300, "plot": str(again)}
    assert again.read_bytes() == drawn.read_bytes()


def test_replay_verify_passes_on_a_run_and_names_a_tampered_chunk(taught: Path) -> None:
    run = json.loads(ok(taught, "run", "k1", "--steps", "300", "--seed", "2", "--json"))["run"]
    report = json.loads(ok(taught, "replay", run, "--verify", "--json"))
    assert report == {"session": run, "events": 5, "regenerated": 5, "ok": True,
                      "divergence": None, "memory": None, "world": None}
    chunk = stream_of(taught, run)[2]
    assert chunk.event_type == "TrajectoryRecorded"
    payload = json.loads(encode(chunk.event))
    payload["poses"][7][0] += 0.5  # half a centimetre at step 256 + 7
    with sqlite3.connect(taught) as conn:
        conn.execute("UPDATE rt_events SET payload = ? WHERE position = ?",
                     (json.dumps(payload, sort_keys=True, separators=(",", ":")),
                      chunk.position))
    result = cli(taught, "replay", run, "--verify")
    assert result.exit_code == 1
    regenerated = json.loads(encode(chunk.event))["poses"][7][0]
    assert result.stderr.strip() == (
        f"Error: position {chunk.position} (TrajectoryRecorded, version 3): field "
        f"'poses[7][0]': stored {regenerated + 0.5}, regenerated {regenerated}; the event "
        f"before it is position {chunk.position - 1} (TrajectoryRecorded)")


def test_a_run_replays_from_the_memory_it_ran_with_not_the_memory_now(taught: Path) -> None:
    run = json.loads(ok(taught, "run", "k1", "--steps", "40", "--json"))["run"]
    ok(taught, "learn", "k1", "start", "--level", "behaviour", "--label", "Wander")
    ok(taught, "mould", "k1", "backward", "--times", "5")
    ok(taught, "learn", "k1", "stop")
    assert json.loads(ok(taught, "replay", run, "--verify", "--json"))["ok"] is True


def test_evaluate_keep_stores_every_trial_as_a_run_and_costs_nothing_without_it(
        taught: Path, tmp_path: Path) -> None:
    plain = json.loads(ok(taught, "evaluate", "k1", "--trials", "3", "--seed", "5", "--json"))
    assert stream_of(taught, "k1")  # nothing new stored by a plain evaluate:
    with EventStore.open(str(taught)) as store:
        assert [s.name for s in store.list_sessions(kind="run")] == []
    kept = json.loads(ok(taught, "evaluate", "k1", "--trials", "3", "--seed", "5", "--keep",
                         "--json"))
    assert kept.pop("kept") == ["k1.run1", "k1.run2", "k1.run3"]
    assert kept == plain
    with EventStore.open(str(taught)) as store:
        infos = [store.get_session(f"k1.run{n}") for n in (1, 2, 3)]
        finished = [store.read_stream(i.name)[-1].event for i in infos]
    assert [i.settings["trial"] for i in infos] == [0, 1, 2]
    assert sum(f.summary["success"] for f in finished) == plain["successes"]
    assert sum(f.summary["blocked_steps"] for f in finished) == plain["blocked_steps"]
    assert json.loads(ok(taught, "replay", "k1.run2", "--verify", "--json"))["ok"] is True
    ok(taught, "plot", "k1.run3", "-o", str(tmp_path / "trial.png"))
    assert_png_drawing(tmp_path / "trial.png")


def test_the_same_seed_records_the_same_bytes(tmp_path: Path) -> None:
    payloads = []
    for name in ("a.db", "b.db"):
        db = tmp_path / name
        ok(db, "session", "new", "k", "--robot", "khepera", "--world", "light-room", "--seed", "1")
        ok(db, "learn", "k", "start", "--level", "behaviour", "--label", "Go")
        ok(db, "mould", "k", "forward", "--times", "2")
        ok(db, "learn", "k", "stop")
        ok(db, "run", "k", "--steps", "30", "--seed", "7")
        ok(db, "evaluate", "k", "--trials", "2", "--keep")
        with EventStore.open(str(db)) as store:
            payloads.append([(r.event_type, r.payload, r.tick) for s in ("k.run1", "k.run2")
                             for r in store.read_raw(s)])
    assert payloads[0] == payloads[1]


def test_plot_and_keep_refuse_what_they_cannot_do(taught: Path, tmp_path: Path) -> None:
    before = stream_of(taught, "k1")
    result = cli(taught, "plot", "k1", "-o", str(tmp_path / "x.png"))
    assert result.exit_code == 1
    assert result.stderr == ("Error: session 'k1' is a teaching session; plot draws a recorded "
                             "run (such as k1.run1)\n")
    result = cli(taught, "plot", "nope.run1", "-o", str(tmp_path / "x.png"))
    assert (result.exit_code, result.stderr) == (1, "Error: no session named 'nope.run1'\n")
    assert stream_of(taught, "k1") == before and not (tmp_path / "x.png").exists()


# ---- Robota runs -----------------------------------------------------------------------------

@pytest.fixture
def doll(db_path: Path) -> Path:
    ok(db_path, "session", "new", "d1", "--robot", "robota")
    ok(db_path, "show", "d1", "hand-left")
    ok(db_path, "wait", "d1", "10")
    ok(db_path, "press", "d1", "2")
    ok(db_path, "wait", "d1", "320")
    return db_path


def test_a_robota_run_records_what_it_retrieved_plots_and_replays(doll: Path,
                                                                   tmp_path: Path) -> None:
    drawn, again = tmp_path / "r.png", tmp_path / "again.png"
    out = json.loads(ok(doll, "run", "d1", "--trigger", "key:2", "--plot", str(drawn), "--json"))
    stream = stream_of(doll, out["run"])
    recorded = stream[-1].event
    assert isinstance(recorded, RetrievalRecorded)
    assert [{"tick": t, "unit": u} for u, t in zip(recorded.units, recorded.ticks,
                                                   strict=True)] == out["retrieved"]
    assert out["retrieved"]  # the doll answered the key with the movement it was shown
    ok(doll, "plot", out["run"], "-o", str(again))
    assert again.read_bytes() == drawn.read_bytes()
    assert json.loads(ok(doll, "replay", out["run"], "--verify", "--json"))["ok"] is True
    result = cli(doll, "evaluate", "d1", "--keep")
    assert result.exit_code == 1 and "--keep applies to a khepera session" in result.stderr


def test_a_chunk_event_is_columnar_json() -> None:
    chunk = TrajectoryRecorded(0, ((1.0,),), (("forward",),), ((1.0, 2.0, 0.0),), (0,), (False,))
    assert json.loads(encode(chunk)) == {"first_step": 0, "states": [[1.0]],
                                         "chains": [["forward"]], "poses": [[1.0, 2.0, 0.0]],
                                         "ticks": [0], "collided": [False]}


def test_kept_trials_take_the_next_free_run_names(taught: Path) -> None:
    with EventStore.open(str(taught)) as store:  # a run named out of turn (as an import may)
        store.create_session("k1.run2", "khepera", 0, kind="run", settings={})
    ok(taught, "run", "k1", "--steps", "20")
    kept = json.loads(ok(taught, "evaluate", "k1", "--trials", "2", "--steps", "20", "--keep",
                         "--json"))["kept"]
    assert kept == ["k1.run3", "k1.run4"]  # not run2 again, nor run1 (the run above)
    with EventStore.open(str(taught)) as store:
        assert sorted(s.name for s in store.list_sessions(kind="run")) == [
            "k1.run1", "k1.run2", "k1.run3", "k1.run4"]


def test_concurrent_kept_evaluations_and_runs_never_take_one_name(taught: Path) -> None:
    """Four processes at once, two keeping three trials each and two running: every run name
    is chosen under the store's write lock, so all eight are stored, numbered 1 to 8."""
    import subprocess
    import sys
    from concurrent.futures import ThreadPoolExecutor

    base = [str(Path(sys.executable).parent / "robota-teach"), "--db", str(taught)]
    keep = [*base, "evaluate", "k1", "--trials", "3", "--steps", "20", "--keep", "--json"]
    run = [*base, "run", "k1", "--steps", "20", "--json"]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda c: subprocess.run(c, capture_output=True, text=True),
                                [keep, run, keep, run]))
    assert [r.returncode for r in results] == [0] * 4, [r.stderr for r in results]
    outputs = [json.loads(r.stdout) for r in results]
    names = [*outputs[0]["kept"], outputs[1]["run"], *outputs[2]["kept"], outputs[3]["run"]]
    assert sorted(names, key=lambda n: int(n.rsplit("run", 1)[1])) == [
        f"k1.run{n}" for n in range(1, 9)]
    for kept in (outputs[0]["kept"], outputs[2]["kept"]):  # one evaluation's are consecutive
        numbers = [int(n.rsplit("run", 1)[1]) for n in kept]
        assert numbers == list(range(numbers[0], numbers[0] + 3))
    with EventStore.open(str(taught)) as store:
        assert len({s.name for s in store.list_sessions(kind="run")}) == 8
