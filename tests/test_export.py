"""Exports read back with the real libraries: Parquet and LeRobot by pyarrow, MCAP by mcap."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from robota_teach.app.export import KHEPERA_FEATURES, step_rows
from robota_teach.app.export.rows import KHEPERA_COLUMNS
from robota_teach.core.khepera.competences import PRIMITIVES
from robota_teach.core.robota.units import unit_names
from robota_teach.core.trajectory import Trajectory
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, ok, sha256

pa = pytest.importorskip("pyarrow", reason="pyarrow missing: pip install '.[export]' (or .[test])")
pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow missing: pip install '.[export]'")

STEP_TYPES = ("PrimitiveMoulded", "NegativeExampleMarked", "GoalMarked", "CompetenceExecuted")


@pytest.fixture
def taught(db_path: Path) -> Path:
    """Three moulding episodes (a task with a goal, a behaviour using it, a second task
    episode with a negative example), an intermediate-mode execution between them, one run."""
    ok(db_path, "session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room",
       "--seed", "4")
    ok(db_path, "learn", "k1", "start", "--level", "task", "--label", "Avoid")
    ok(db_path, "mould", "k1", "turn_left", "--times", "3")
    ok(db_path, "goal", "k1")
    ok(db_path, "learn", "k1", "stop")
    ok(db_path, "mould", "k1", "forward")
    ok(db_path, "learn", "k1", "start", "--level", "behaviour", "--label", "Wander")
    ok(db_path, "mould", "k1", "forward", "--times", "2")
    ok(db_path, "mould", "k1", "Avoid")
    ok(db_path, "learn", "k1", "stop")
    ok(db_path, "learn", "k1", "start", "--level", "task", "--label", "Avoid")
    ok(db_path, "mould", "k1", "turn_right")
    ok(db_path, "negative", "k1", "forward", "turn_left")
    ok(db_path, "goal", "k1")
    ok(db_path, "learn", "k1", "stop")
    ok(db_path, "run", "k1", "Wander", "--steps", "300", "--seed", "1")
    return db_path


def stored(db: Path, session: str) -> list:
    with EventStore.open(str(db)) as store:
        return store.read_stream(session)


def export(db: Path, session: str, fmt: str, out: Path, *extra: str) -> dict:
    return json.loads(ok(db, "export", session, "--format", fmt, "-o", str(out), "--json",
                         *extra))


def test_parquet_has_one_named_row_per_step_equal_to_the_events(taught: Path,
                                                                tmp_path: Path) -> None:
    out = tmp_path / "k1.parquet"
    result = export(taught, "k1", "parquet", out)
    table = pq.read_table(out)
    steps = [e for e in stored(taught, "k1") if e.event_type in STEP_TYPES]
    assert result["rows"] == table.num_rows == len(steps) == 11
    assert tuple(table.column_names) == KHEPERA_COLUMNS
    assert table.schema.field("episode").type == pa.int32()
    rows = table.to_pylist()
    assert [r["position"] for r in rows] == [e.position for e in steps]
    assert [tuple(r[f] for f in KHEPERA_FEATURES) for r in rows] == [e.event.state for e in steps]
    assert [(r["episode"], r["kind"], r["step"], r["competence"], r["primitive"])
            for r in rows] == [
        (1, "mould", 0, "Avoid", "turn_left"), (1, "mould", 1, "Avoid", "turn_left"),
        (1, "mould", 2, "Avoid", "turn_left"), (1, "goal", 3, "Avoid", "@goal"),
        (None, "execute", 0, "", "forward"),
        (2, "mould", 0, "Wander", "forward"), (2, "mould", 1, "Wander", "forward"),
        (2, "mould", 2, "Wander", "Avoid"),
        (3, "mould", 0, "Avoid", "turn_right"), (3, "negative", 1, "Avoid", "turn_left"),
        (3, "goal", 2, "Avoid", "@goal")]
    assert [r["tick"] for r in rows] == [e.tick for e in steps]
    assert {r["session"] for r in rows} == {"k1"}
    # teaching steps record where the robot was (ground truth, for analysis)
    assert [(r["x"], r["y"], r["heading"]) for r in rows] == [e.event.pose for e in steps]
    assert all(e.event.pose is not None for e in steps)


def test_a_run_exports_its_trajectory_with_poses(taught: Path, tmp_path: Path) -> None:
    out = tmp_path / "run.parquet"
    export(taught, "k1.run1", "parquet", out)
    rows = pq.read_table(out).to_pylist()
    t = Trajectory.from_events(stored(taught, "k1.run1"))
    assert len(rows) == len(t) == 300
    assert [(r["x"], r["y"], r["heading"]) for r in rows] == t.poses
    assert [r["primitive"] for r in rows] == t.primitives
    assert [r["competence"] for r in rows] == t.competences
    assert [r["collided"] for r in rows] == t.collided and [r["tick"] for r in rows] == t.ticks
    assert {r["kind"] for r in rows} == {"run"} and {r["episode"] for r in rows} == {1}
    assert [r["step"] for r in rows] == list(range(300))


def test_csv_holds_the_same_rows_as_parquet(taught: Path, tmp_path: Path) -> None:
    export(taught, "k1.run1", "csv", tmp_path / "run.csv")
    export(taught, "k1.run1", "parquet", tmp_path / "run.parquet")
    with open(tmp_path / "run.csv", encoding="utf-8", newline="") as handle:
        read = list(csv.reader(handle))
    assert tuple(read[0]) == KHEPERA_COLUMNS and len(read) == 301
    table = pq.read_table(tmp_path / "run.parquet").to_pylist()
    for line, row in zip(read[1:], table, strict=True):
        assert float(line[KHEPERA_COLUMNS.index("x")]) == row["x"]
        assert line[KHEPERA_COLUMNS.index("collided")] == str(int(row["collided"]))
        assert [float(line[KHEPERA_COLUMNS.index(f)]) for f in KHEPERA_FEATURES] == \
            [row[f] for f in KHEPERA_FEATURES]


def test_retracted_episodes_are_left_out_unless_asked_for(taught: Path, tmp_path: Path) -> None:
    events = stored(taught, "k1")
    starts = [e.position for e in events if e.event_type == "LearningStarted"]
    stops = [e.position for e in events if e.event_type == "LearningStopped"]
    ok(taught, "retract", "k1", "--from", str(starts[1]), "--to", str(stops[1]))
    before = sha256(taught)
    export(taught, "k1", "parquet", tmp_path / "a.parquet")
    everything = export(taught, "k1", "parquet", tmp_path / "b.parquet", "--include-retracted")
    assert sha256(taught) == before  # exporting writes nothing to the database
    kept = pq.read_table(tmp_path / "a.parquet").to_pylist()
    assert [r["episode"] for r in kept] == [1, 1, 1, 1, None, 3, 3, 3]
    assert everything["rows"] == 11 and everything["include_retracted"] is True


def test_mcap_reads_back_with_its_channels_schemas_and_foxglove_poses(taught: Path,
                                                                     tmp_path: Path) -> None:
    reader_mod = pytest.importorskip("mcap.reader", reason="mcap missing: pip install '.[export]'")
    out = tmp_path / "run.mcap"
    result = export(taught, "k1.run1", "mcap", out)
    with open(out, "rb") as handle:
        reader = reader_mod.make_reader(handle)
        summary = reader.get_summary()
        messages = list(reader.iter_messages())
    counts: dict[str, int] = {}
    for _schema, channel, _ in messages:
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert counts == {"/khepera/state": 300, "/khepera/primitive": 300, "/khepera/pose": 300,
                      "/teaching/events": 3}  # SessionStarted, TrajectoryEnded, RunFinished
    assert {k: v for k, v in result["messages"].items() if v} == counts
    assert {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()} == {
        "/khepera/state": "robota_teach.KheperaState",
        "/khepera/primitive": "robota_teach.Primitive",
        "/khepera/pose": "foxglove.PoseInFrame", "/robota/drama": "robota_teach.UnitActivity",
        "/teaching/events": "robota_teach.TeachingEvent"}
    assert {s.encoding for s in summary.schemas.values()} == {"jsonschema"}
    assert {c.message_encoding for c in summary.channels.values()} == {"json"}
    t = Trajectory.from_events(stored(taught, "k1.run1"))
    poses = [(m, json.loads(m.data)) for _, c, m in messages if c.topic == "/khepera/pose"]
    message, pose = poses[10]
    assert message.log_time == t.ticks[10] * 50_000_000
    assert pose["frame_id"] == "arena" and set(pose["pose"]) == {"position", "orientation"}
    assert pose["pose"]["position"]["x"] == pytest.approx(t.poses[10][0] / 100)
    q = pose["pose"]["orientation"]
    assert q["w"] ** 2 + q["z"] ** 2 == pytest.approx(1.0)
    state = json.loads(next(m.data for _, c, m in messages if c.topic == "/khepera/state"))
    assert [state[f] for f in KHEPERA_FEATURES] == list(t.states[0])
    schema = json.loads(summary.schemas[1].data)
    assert set(KHEPERA_FEATURES) <= set(schema["properties"])


def test_lerobot_dataset_has_the_v21_layout_and_the_sessions_episodes(taught: Path,
                                                                     tmp_path: Path) -> None:
    out = tmp_path / "dataset"
    result = export(taught, "k1", "lerobot", out)
    assert (result["episodes"], result["frames"], result["tasks"]) == (3, 10, 2)
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["codebase_version"] == "v2.1" and info["robot_type"] == "khepera"
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (3, 10, 2)
    assert (info["total_chunks"], info["chunks_size"], info["fps"]) == (1, 1000, 20)
    assert info["splits"] == {"train": "0:3"}
    assert info["data_path"] == \
        "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
    features = info["features"]
    assert features["observation.state"] == {"dtype": "float32", "shape": [11],
                                             "names": list(KHEPERA_FEATURES)}
    actions = features["action"]["names"]
    assert actions == [*PRIMITIVES, "Avoid", "@goal"]
    for name in ("timestamp", "frame_index", "episode_index", "index", "task_index"):
        assert set(features[name]) == {"dtype", "shape", "names"}
    episodes = [json.loads(line) for line in
                (out / "meta" / "episodes.jsonl").read_text().splitlines()]
    tasks = [json.loads(line) for line in (out / "meta" / "tasks.jsonl").read_text().splitlines()]
    assert tasks == [{"task_index": 0, "task": "Avoid"}, {"task_index": 1, "task": "Wander"}]
    assert [(e["episode_index"], e["tasks"], e["length"]) for e in episodes] == [
        (0, ["Avoid"], 4), (1, ["Wander"], 3), (2, ["Avoid"], 3)]
    steps = [e for e in stored(taught, "k1")
             if e.event_type in ("PrimitiveMoulded", "NegativeExampleMarked", "GoalMarked")]
    index = 0
    for episode in episodes:
        path = out / info["data_path"].format(episode_chunk=0,
                                              episode_index=episode["episode_index"])
        frames = pq.read_table(path).to_pylist()
        assert len(frames) == episode["length"]
        assert [f["frame_index"] for f in frames] == list(range(episode["length"]))
        assert [f["index"] for f in frames] == list(range(index, index + len(frames)))
        assert {f["task_index"] for f in frames} == {tasks[[t["task"] for t in tasks].index(
            episode["tasks"][0])]["task_index"]}
        for frame in frames:
            event = steps[frame["index"]].event
            assert frame["observation.state"] == pytest.approx(event.state, rel=1e-6)
            label = "@goal" if steps[frame["index"]].event_type == "GoalMarked" else event.action
            assert frame["action"] == [1.0 if a == label else 0.0 for a in actions]
            assert frame["timestamp"] == pytest.approx(frame["frame_index"] / 20)
        index += len(frames)
    assert index == info["total_frames"]
    stats = [json.loads(line) for line in
             (out / "meta" / "episodes_stats.jsonl").read_text().splitlines()]
    assert [s["stats"]["observation.state"]["count"] for s in stats] == [[4], [3], [3]]
    assert set(stats[0]["stats"]["action"]) == {"min", "max", "mean", "std", "count"}


def test_a_recorded_run_is_a_lerobot_episode_of_its_steps(taught: Path, tmp_path: Path
                                                          ) -> None:
    out = tmp_path / "run"
    result = export(taught, "k1.run1", "lerobot", out)
    assert (result["episodes"], result["frames"], result["tasks"]) == (1, 300, 1)
    info = json.loads((out / "meta" / "info.json").read_text())
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (1, 300, 1)
    assert info["features"]["action"]["names"] == list(PRIMITIVES)
    assert [json.loads(line) for line in (out / "meta" / "tasks.jsonl").read_text().splitlines()
            ] == [{"task_index": 0, "task": "Wander"}]
    episode = json.loads((out / "meta" / "episodes.jsonl").read_text())
    assert (episode["length"], episode["session"], episode["session_episode"]) == (
        300, "k1.run1", 1)
    frames = pq.read_table(out / "data/chunk-000/episode_000000.parquet").to_pylist()
    t = Trajectory.from_events(stored(taught, "k1.run1"))
    assert [f["observation.state"] for f in frames] == [
        pytest.approx(s, rel=1e-6) for s in t.states]
    assert [PRIMITIVES[f["action"].index(1.0)] for f in frames] == t.primitives
    assert [f["frame_index"] for f in frames] == list(range(300))


def test_a_robota_session_exports_its_units_as_columns(db_path: Path, tmp_path: Path) -> None:
    ok(db_path, "session", "new", "d1", "--robot", "robota")
    ok(db_path, "show", "d1", "hand-left")
    ok(db_path, "wait", "d1", "10")
    ok(db_path, "press", "d1", "2")
    ok(db_path, "wait", "d1", "320")
    out = tmp_path / "d1.parquet"
    export(db_path, "d1", "parquet", out)
    table = pq.read_table(out)
    assert table.column_names == ["session", "episode", "kind", "step", "tick", "position",
                                  "unit", "value", *unit_names(8)]
    changes = [e for e in stored(db_path, "d1")
               if e.event_type in ("SensorChanged", "ActuatorChanged")]
    rows = table.to_pylist()
    assert [(r["unit"], r["value"], r["tick"]) for r in rows] == [
        (e.event.unit, e.event.value, e.event.tick) for e in changes]
    key = next(r for r in rows if r["unit"] == "key:2" and r["value"] == 1)
    assert key["key:2"] == 1 and sum(key[u] for u in unit_names(8)) >= 1
    refused = cli(db_path, "export", "d1", "--format", "lerobot", "-o", str(tmp_path / "ds"))
    assert (refused.exit_code, refused.stderr) == (1, (
        "Error: session 'd1' is a robota session: a LeRobot dataset pairs each frame's "
        "observation with the action taken in it, and a DRAMA robot learns associations "
        "between sensor and actuator changes, not actions chosen frame by frame; export it "
        "as parquet, csv or mcap\n"))
    assert not (tmp_path / "ds").exists()


def test_robota_rows_carry_the_episodes_episodes_list_numbers(db_path: Path,
                                                              tmp_path: Path) -> None:
    ok(db_path, "session", "new", "d1", "--robot", "robota")
    for act, gap in (("hand-left", "10"), ("2", "320"), ("3", "320"), ("hand-right", "5"),
                     ("4", "320")):
        ok(db_path, "press" if act.isdigit() else "show", "d1", act)
        ok(db_path, "wait", "d1", gap)
    listed = json.loads(ok(db_path, "episodes", "list", "d1", "--json"))["episodes"]
    assert [e["number"] for e in listed] == [1, 2]  # the lone key 3 between them is none
    ok(db_path, "episodes", "drop", "d1", "1")

    def rows(*extra: str) -> list[tuple]:
        out = tmp_path / f"d1{len(extra)}.parquet"
        export(db_path, "d1", "parquet", out, *extra)
        return [(r["episode"], r["step"], r["unit"], r["value"])
                for r in pq.read_table(out).to_pylist()]

    episode_1 = [(1, 0, "ir:chest_right", 1), (1, 1, "motor:arm_right", 1),
                 (1, 2, "ir:chest_right", 0), (1, 3, "motor:arm_right", 0),
                 (1, 4, "key:2", 1), (1, 5, "key:2", 0)]
    between = [(None, 0, "key:3", 1), (None, 1, "key:3", 0)]
    episode_2 = [(2, 0, "ir:chest_left", 1), (2, 1, "motor:arm_left", 1),
                 (2, 2, "ir:chest_left", 0), (2, 3, "key:4", 1), (2, 4, "motor:arm_left", 0),
                 (2, 5, "key:4", 0)]
    assert rows("--include-retracted") == episode_1 + between + episode_2
    assert rows() == between + episode_2  # the dropped episode's rows go; numbers stay
    ok(db_path, "run", "d1", "--trigger", "show:hand-right")
    with EventStore.open(str(db_path)) as store:
        run_rows = list(step_rows(store, "d1.run1"))
    assert run_rows and {r["episode"] for r in run_rows} == {1}  # a run is its episode 1


def test_step_rows_serve_python_callers(taught: Path) -> None:
    with EventStore.open(str(taught)) as store:
        rows = list(step_rows(store, "k1.run1"))
    assert len(rows) == 300 and tuple(rows[0]) == KHEPERA_COLUMNS


@pytest.mark.parametrize(("args", "message"), [
    (["--format", "xlsx", "-o", "x.xlsx"], "Error: unknown export format 'xlsx': valid export "
                                           "formats are jsonl, parquet, csv, mcap, lerobot\n"),
    (["--format", "lerobot", "-o", "teach.db"], "Error: teach.db exists and is not an empty "
                                                 "directory\n"),
])
def test_bad_exports_fail_in_one_line_and_write_nothing(taught: Path, tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch,
                                                        args: list[str], message: str) -> None:
    monkeypatch.chdir(tmp_path)
    before = sha256(taught)
    result = cli(taught, "export", "k1.run1", *args)
    assert (result.exit_code, result.stderr) == (1, message)
    assert sha256(taught) == before and sorted(p.name for p in tmp_path.iterdir()) == ["teach.db"]


def test_export_refuses_a_directory_for_a_file_format(taught: Path, tmp_path: Path) -> None:
    result = cli(taught, "export", "k1", "--format", "parquet", "-o", str(tmp_path))
    assert (result.exit_code, result.stderr) == (
        1, f"Error: {tmp_path} is a directory; give a file name\n")
