"""Step rows read straight off the stored JSON: pinned output, the decoded path, exact numbers."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest

from robota_teach.app.export import export_session, step_rows
from robota_teach.app.export import khepera_steps as fast
from robota_teach.app.export.rows import KHEPERA_COLUMNS, batches, numbers
from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import NewEvent, canonical_json
from robota_teach.core.khepera.events import (
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    NegativeExampleMarked,
    PrimitiveMoulded,
)
from robota_teach.core.retraction import EventsRetracted
from robota_teach.core.trajectory import Trajectory
from robota_teach.storage.store import EventStore, RawEvent

NAME = 'lab "A", day 1'  # a name the CSV must quote


def _state(n: int) -> tuple[float, ...]:
    """Eleven features that print in several ways: integers, exponents, negative zero."""
    return (n + 0.5, 1e-05, -0.0, 0.1, 2.0, 1 / 3, 5e-324, 1.7976931348623157e308, 0.0,
            float(n), 123456.789)


def _session(store: EventStore) -> None:
    """Two episodes (the second retracted), an intermediate-mode execution between them, a
    step recorded without a pose, and one stored in the schema before poses."""
    store.create_session(NAME, "khepera", 0, settings={"world": {}})
    store.append(NAME, [
        NewEvent(LearningStarted("task", "Avoid"), 0),
        NewEvent(PrimitiveMoulded("turn_left", False, _state(1), ("turn_left",),
                                  (10.0, 20.5, 1.5)), 1),
        NewEvent(PrimitiveMoulded("turn_left", True, _state(2), ("turn_left",), None), 2),
        NewEvent(GoalMarked(_state(3), (11.25, -3.0, 0.0)), 3),
        NewEvent(LearningStopped("Avoid"), 3),
        NewEvent(CompetenceExecuted("forward", False, _state(4), ("forward",),
                                    pose=(12.0, 4.0, -1.0)), 4),
        NewEvent(LearningStarted("behaviour", "Wander"), 5),
        NewEvent(NegativeExampleMarked(_state(5), "forward", "Avoid", False, ("turn_left",),
                                       (13.0, 5.0, 3.0)), 6),
        NewEvent(LearningStopped("Wander"), 7),
    ], None)
    old = {"action": "backward", "continuous": False, "executed": ["backward"],
           "state": list(_state(6))}  # PrimitiveMoulded as schema version 1 stored it
    with store.transaction() as conn:
        store.append_in(conn, NAME, [RawEvent(0, "LearningStarted", 1, canonical_json(
            {"label": "Avoid", "level": "task"}), 8, "t"), RawEvent(
            0, "PrimitiveMoulded", 1, canonical_json(old), 9, "t")], None)
    store.append(NAME, [NewEvent(EventsRetracted(8, 10, "bad"), 9)], None)  # episode 2


ROWS = [  # the rows of the pinned CSV, in order; {fN}: the features of _state(N)
    '"lab ""A"", day 1",1,mould,0,1,3,Avoid,{f1},turn_left,10.0,20.5,1.5,',
    '"lab ""A"", day 1",1,mould,1,2,4,Avoid,{f2},turn_left,,,,',
    '"lab ""A"", day 1",1,goal,2,3,5,Avoid,{f3},@goal,11.25,-3.0,0.0,',
    '"lab ""A"", day 1",,execute,0,4,7,,{f4},forward,12.0,4.0,-1.0,',
]
RETRACTED = '"lab ""A"", day 1",2,negative,0,6,9,Wander,{f5},Avoid,13.0,5.0,3.0,'
OLD_SCHEMA = '"lab ""A"", day 1",3,mould,0,9,12,Avoid,{f6},backward,,,,'


def _features(n: int) -> str:
    """The stored text of ``_state(n)``: canonical JSON sorts nothing inside a list."""
    return ",".join(json.dumps(v) for v in _state(n))


def expected_csv(rows: list[str]) -> str:
    header = ",".join(KHEPERA_COLUMNS)
    return "".join(line + "\n" for line in [header, *rows]).format(
        **{f"f{n}": _features(n) for n in range(1, 7)})


@pytest.fixture
def pinned(db_path: Path) -> Path:
    with EventStore.open(str(db_path)) as store:
        _session(store)
    return db_path


def _export(db: Path, fmt: str, out: Path, everything: bool = False) -> str:
    with EventStore.open(str(db)) as store:
        export_session(store, NAME, fmt, out, everything)
    return out.read_text(encoding="utf-8") if fmt == "csv" else ""


def test_the_csv_of_a_small_session_is_pinned(pinned: Path, tmp_path: Path) -> None:
    text = _export(pinned, "csv", tmp_path / "a.csv")
    assert text == expected_csv([*ROWS, OLD_SCHEMA])
    everything = _export(pinned, "csv", tmp_path / "b.csv", everything=True)
    assert everything == expected_csv([*ROWS, RETRACTED, OLD_SCHEMA])
    read = list(csv.reader(io.StringIO(everything)))
    assert read[1][0] == NAME and read[4][1] == "" and read[6][KHEPERA_COLUMNS.index("x")] == ""


def test_parquet_holds_the_pinned_rows(pinned: Path, tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow missing: pip install '.[export]'")
    _export(pinned, "parquet", tmp_path / "a.parquet", everything=True)
    table = pq.read_table(tmp_path / "a.parquet").to_pylist()
    with EventStore.open(str(pinned)) as store:
        rows = list(step_rows(store, NAME, include_retracted=True))
    assert table == rows
    assert [r["episode"] for r in rows] == [1, 1, 1, None, 2, 3]
    assert [(r["x"], r["y"], r["heading"]) for r in rows] == [
        (10.0, 20.5, 1.5), (None, None, None), (11.25, -3.0, 0.0), (12.0, 4.0, -1.0),
        (13.0, 5.0, 3.0), (None, None, None)]
    features = [tuple(r[f] for f in KHEPERA_COLUMNS[7:18]) for r in rows]
    assert features == [_state(n) for n in (1, 2, 3, 4, 5, 6)]  # bit for bit


def _all_formats(db: Path, session: str, out: Path) -> dict[str, bytes]:
    pytest.importorskip("pyarrow", reason="pyarrow missing: pip install '.[export]'")
    pytest.importorskip("mcap", reason="mcap missing: pip install '.[export]'")
    found: dict[str, bytes] = {}
    out.mkdir()
    with EventStore.open(str(db)) as store:
        for fmt in ("parquet", "csv", "mcap"):
            for everything in (False, True):
                path = out / f"{fmt}-{everything}"
                export_session(store, session, fmt, path, everything)
                found[path.name] = path.read_bytes()
    return found


def test_reading_the_json_text_equals_decoding_every_payload(
        pinned: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with EventStore.open(str(pinned)) as store:
        t = Trajectory(end_pose=(1.0, 2.0, 0.5), end_tick=40, world={})
        for i in range(300):  # two chunks
            t.add(_state(i), ("Wander", "Avoid", "forward"), (i / 7, 2.0, -0.5), i * 4, i % 5 == 0)
        store.create_session("r1", "khepera", 0, kind="run", settings={"trial": 2},
                             first_events=t.events())
    quick = {s: _all_formats(pinned, s, tmp_path / f"q-{n}") for n, s in
             enumerate((NAME, "r1"))}
    monkeypatch.setattr(fast, "_fast_step", lambda text, has_action: None)
    monkeypatch.setattr(fast, "_fast_chunk", lambda text: None)
    monkeypatch.setattr(fast, "_MOULDS", type("Never", (), {"findall": lambda self, s: []})())
    decoded = {s: _all_formats(pinned, s, tmp_path / f"d-{n}") for n, s in
               enumerate((NAME, "r1"))}
    assert quick == decoded


@pytest.mark.parametrize("arrow", [True, False])
def test_numbers_are_read_exactly_as_python_reads_them(arrow: bool,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    if arrow:
        pytest.importorskip("pyarrow", reason="pyarrow missing: pip install '.[export]'")
    else:
        monkeypatch.setitem(__import__("sys").modules, "pyarrow", None)
    texts = ["0.1,1e-05,-0.0", "5e-324,1.7976931348623157e+308,2.2250738585072014e-308",
             "0,7,-3", "0.30000000000000004,1e+16,123456789.12345679"]
    parsed = numbers(texts, 3, [1, 2, 3, 4])
    assert parsed.tolist() == [[float(v) for v in t.split(",")] for t in texts]
    assert str(parsed[0][2]) == "-0.0"
    with pytest.raises(InvalidEventError, match="position 8: 2 values where 3 belong"):
        numbers(["1,2,3", "1,2"], 3, [7, 8])
    with pytest.raises(InvalidEventError, match="position 7: 'a,b,c' is not a list"):
        numbers(["a,b,c"], 3, [7])


def test_batches_end_after_the_record_that_fills_them(pinned: Path) -> None:
    with EventStore.open(str(pinned)) as store:
        sizes = [len(b) for b in batches(store, store.get_session(NAME), True, size=2)]
    assert sizes == [2, 2, 2]
