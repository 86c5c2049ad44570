"""Wheeled sessions export their step rows: every radio word, sensor change and motor act, with
where both robots were (re-simulated), to CSV, Parquet and MCAP; LeRobot is refused."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from robota_teach.app import wheeled as app
from robota_teach.app.export.wheeled_steps import COLUMNS, step_rows
from robota_teach.app.wheeled_eval import resimulate
from robota_teach.sim.wheeled.world import DERIVED
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256

pa = pytest.importorskip("pyarrow", reason="pyarrow missing: pip install '.[export]' (or .[test])")
pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow missing: pip install '.[export]'")


@pytest.fixture
def taught(db_path: Path) -> Path:
    with EventStore.open(str(db_path)) as store:
        app.new_session(store, "w", seed=3)
        app.radio(store, "w", "move", 40)
        app.drive(store, "w", "turn_left", 20)
        app.radio(store, "w", "north", 30)
        app.radio(store, "w", "stop", 20)
    return db_path


def export(db: Path, session: str, fmt: str, out: Path, *extra: str) -> dict:
    result = cli(db, "export", session, "--format", fmt, "-o", str(out), "--json", *extra)
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


def test_csv_has_a_row_per_detector_and_radio_event_with_both_poses(taught: Path,
                                                                    tmp_path: Path) -> None:
    out = tmp_path / "w.csv"
    assert export(taught, "w", "csv", out)["rows"] > 0
    with open(out, encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    with EventStore.open(str(taught)) as store:
        stream = store.read_stream("w")
    derived = [s for s in stream if isinstance(s.event, DERIVED)]
    assert len(rows) == len(derived)
    assert list(rows[0]) == list(COLUMNS)
    assert [int(r["position"]) for r in rows] == [s.position for s in derived]
    assert [int(r["step"]) for r in rows] == list(range(len(rows)))
    poses = {s.tick: s for s in resimulate(stream).samples}
    for row, stored in zip(rows, derived, strict=True):
        event = stored.event
        assert int(row["tick"]) == stored.tick
        if stored.event_type == "RadioSent":
            assert (row["kind"], row["robot"], row["word"], row["bits"]) == (
                "radio", event.sender, event.word, event.bits)
        else:
            kind = "motor" if stored.event_type.endswith("Acted") else "sensor"
            robot = "learner" if stored.event_type.startswith("Learner") else "teacher"
            assert (row["kind"], row["robot"], row["unit"], int(row["value"])) == (
                kind, robot, event.unit, event.value)
        at = poses[stored.tick]
        assert float(row["learner_x"]) == round(at.learner.x, 2)
        assert float(row["teacher_y"]) == round(at.teacher.y, 2)
    heard = [r for r in rows if r["kind"] == "radio"]
    assert [(r["robot"], r["word"]) for r in heard] == [("human", "move"), ("human", "north"),
                                                         ("human", "stop")]
    moved = next(r for r in rows if r["robot"] == "learner" and r["unit"] == "motor:move"
                 and r["value"] == "1")
    assert int(moved["tick"]) == 2  # the learner follows the teacher off at once


def test_parquet_holds_the_same_rows_as_csv_and_step_rows(taught: Path, tmp_path: Path) -> None:
    result = export(taught, "w", "parquet", tmp_path / "w.parquet")
    table = pq.read_table(tmp_path / "w.parquet")
    assert table.num_rows == result["rows"]
    assert table.schema.field("tick").type == pa.int64()
    assert table.schema.field("learner_heading").type == pa.float64()
    assert table.schema.metadata[b"robota_teach.robot"] == b"wheeled"
    with EventStore.open(str(taught)) as store:
        assert table.to_pylist() == list(step_rows(store, "w"))


def test_mcap_has_the_steps_and_both_robots_poses(taught: Path, tmp_path: Path) -> None:
    reader_mod = pytest.importorskip("mcap.reader", reason="mcap missing: pip install '.[export]'")
    out = tmp_path / "w.mcap"
    result = export(taught, "w", "mcap", out)
    with open(out, "rb") as handle:
        messages = list(reader_mod.make_reader(handle).iter_messages())
    steps = [json.loads(m.data) for _, c, m in messages if c.topic == "/wheeled/steps"]
    learner = [(m.log_time, json.loads(m.data)) for _, c, m in messages
               if c.topic == "/wheeled/learner/pose"]
    assert len(steps) == result["rows"]
    assert len(learner) == len({s["tick"] for s in steps})
    assert learner[0][0] == steps[0]["tick"] * 100_000_000  # 100 ms ticks
    assert learner[0][1]["pose"]["position"]["x"] == pytest.approx(steps[0]["learner_x"] / 100)


def test_retracted_words_are_left_out_unless_asked_for(taught: Path, tmp_path: Path) -> None:
    with EventStore.open(str(taught)) as store:
        stream = store.read_stream("w")
    spoken = [e.position for e in stream if e.event_type == "WordSpoken"]
    assert cli(taught, "retract", "w", "--from", str(spoken[1]), "--to", str(stream[-1].position),
               "--reason", "test").exit_code == 0
    kept = export(taught, "w", "csv", tmp_path / "kept.csv")["rows"]
    every = export(taught, "w", "csv", tmp_path / "all.csv", "--include-retracted")["rows"]
    derived = [s for s in stream if isinstance(s.event, DERIVED)]
    assert every == len(derived)
    assert kept == sum(1 for s in derived if s.position < spoken[1])


def test_a_run_exports_its_steps(taught: Path, tmp_path: Path) -> None:
    with EventStore.open(str(taught)) as store:
        app.run(store, "w", seed=1)
        derived = [s for s in store.read_stream("w.run1") if isinstance(s.event, DERIVED)]
    assert export(taught, "w.run1", "csv", tmp_path / "r.csv")["rows"] == len(derived) > 100


def test_lerobot_is_refused_for_a_wheeled_session(taught: Path, tmp_path: Path) -> None:
    before = sha256(taught)
    result = cli(taught, "export", "w", "--format", "lerobot", "-o", str(tmp_path / "ds"))
    assert result.exit_code == 1
    assert result.stderr.strip().splitlines() == [
        "Error: session 'w' is a wheeled session: LeRobot datasets need fixed-rate frames; "
        "export it as csv, parquet, mcap or jsonl"]
    assert not (tmp_path / "ds").exists() and sha256(taught) == before


def test_python_callers_get_the_same_rows(taught: Path) -> None:
    from robota_teach.app.export import columns_of, step_batches
    from robota_teach.app.export import step_rows as any_step_rows

    with EventStore.open(str(taught)) as store:
        rows = list(step_rows(store, "w"))
        assert list(any_step_rows(store, "w")) == rows
        batches = list(step_batches(store, "w", size=7))
        assert columns_of(store.get_session("w")) == COLUMNS
    assert [len(b["step"]) for b in batches][:-1] == [7] * (len(batches) - 1)
    assert [s for b in batches for s in b["step"]] == [r["step"] for r in rows]
