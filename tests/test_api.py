"""The Python API (``import robota_teach as rt``): thin, light to import, the CLI's events."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import robota_teach as rt
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.storage.store import EventStore
from tests.cli_helpers import ok


def payloads(db: Path, session: str) -> list[tuple[str, int, str]]:
    """(type, tick, payload JSON) of every event of a session after its SessionStarted."""
    with EventStore.open(str(db)) as store:
        return [(e.event_type, e.tick, json.dumps(e.event.to_payload(), sort_keys=True))
                for e in store.read_stream(session)[1:]]


def test_importing_the_package_loads_nothing_heavy() -> None:
    code = ("import sys, robota_teach as rt; heavy = [m for m in ('numpy', 'sqlalchemy', "
            "'matplotlib', 'pandas', 'robota_teach.api') if m in sys.modules]; "
            "print(rt.__version__, heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == f"{rt.__version__} []"


def test_lazy_names_resolve_and_unknown_ones_raise() -> None:
    from robota_teach.core.drama import Drama
    from robota_teach.core.knn import MemoryTable

    assert rt.MemoryTable is MemoryTable and rt.Drama is Drama
    assert rt.KHEPERA_FEATURES[0] == "repulsive_force" and len(rt.PRIMITIVES) == 8
    assert {"open", "MemoryTable", "Drama"} <= set(dir(rt))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        _ = rt.nothing


def test_teaching_from_python_stores_the_events_the_cli_stores(tmp_path: Path) -> None:
    api_db, cli_db = tmp_path / "api.db", tmp_path / "cli.db"
    with rt.open(api_db) as db:
        k = db.sessions.new("k1", robot="khepera", world="obstacle-room", seed=4)
        k.scaffold("robot-move", x=30, y=30, heading=3.0)
        k.learn_start("behaviour", "Wander", k=1)
        act = k.mould("turn_left", times=2)
        k.mould("forward")
        k.learn_stop()
        assert [s.primitive for s in act.steps] == ["turn_left", "turn_left"]
        assert set(act.features) == set(rt.KHEPERA_FEATURES)
    ok(cli_db, "session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room",
       "--seed", "4")
    ok(cli_db, "scaffold", "k1", "robot-move", "--x", "30", "--y", "30", "--heading-deg",
       str(3.0 * 180 / 3.141592653589793))
    ok(cli_db, "learn", "k1", "start", "--level", "behaviour", "--label", "Wander", "--k", "1")
    ok(cli_db, "mould", "k1", "turn_left", "--times", "2")
    ok(cli_db, "mould", "k1", "forward")
    ok(cli_db, "learn", "k1", "stop")
    api, by_cli = payloads(api_db, "k1"), payloads(cli_db, "k1")
    assert [t for t, _, _ in api] == [t for t, _, _ in by_cli]
    assert api[1:] == by_cli[1:]  # the scaffold's heading went through degrees on the CLI
    assert [t for t, _, _ in api] == ["ScaffoldChanged", "LearningStarted", "MemoryKSet",
                                      "PrimitiveMoulded", "PrimitiveMoulded", "PrimitiveMoulded",
                                      "LearningStopped"]


def test_robota_acts_and_run_from_python_match_the_cli(tmp_path: Path) -> None:
    api_db, cli_db = tmp_path / "api.db", tmp_path / "cli.db"
    with rt.open(api_db) as db:
        d = db.sessions.new("d1", robot="robota", seed=2)
        d.show("hand-left")
        d.wait(10)
        press = d.press(3)
        assert [(e.unit, e.value) for e in press.timeline] == [("key:3", 1)]
        d.wait(320)
        run = d.run("key:3")
        assert run.name == "d1.run1" and run.kind == "run" and run.parent == "d1"
        assert [a["unit"] for a in run.result["actions"]] == ["motor:arm_right"]
        assert d.evaluate()["success_rate"] == 1.0
        assert [r.name for r in d.runs()] == ["d1.run1"]
    ok(cli_db, "session", "new", "d1", "--robot", "robota", "--seed", "2")
    for args in (("show", "d1", "hand-left"), ("wait", "d1", "10"), ("press", "d1", "3"),
                 ("wait", "d1", "320"), ("run", "d1", "--trigger", "key:3")):
        ok(cli_db, *args)
    assert payloads(api_db, "d1") == payloads(cli_db, "d1")
    assert payloads(api_db, "d1.run1") == payloads(cli_db, "d1.run1")


def test_sessions_list_get_new_and_errors(tmp_path: Path) -> None:
    with rt.open(tmp_path / "s.db") as db:
        assert db.sessions.list() == [] and len(db.sessions) == 0
        db.sessions.new("a", robot="robota")
        db.sessions.new("b", robot="khepera")
        assert db.sessions.names() == ["a", "b"]
        assert isinstance(db.sessions["a"], rt.RobotaSession)
        assert isinstance(db.sessions.get("b"), rt.KheperaSession)
        assert "a" in db.sessions and "zz" not in db.sessions
        assert [s.name for s in db.sessions] == ["a", "b"]
        with pytest.raises(NotFoundError):
            db.sessions.get("zz")
        with pytest.raises(ValidationError, match="world applies to a khepera"):
            db.sessions.new("c", robot="robota", world="obstacle-room")
        with pytest.raises(ValidationError, match="unknown robot"):
            db.sessions.new("c", robot="dalek")


def test_a_bad_act_raises_and_stores_nothing(tmp_path: Path) -> None:
    with rt.open(tmp_path / "e.db") as db:
        k = db.sessions.new("k", robot="khepera")
        before = k.version
        with pytest.raises(ValidationError, match="unknown action 'fly'"):
            k.mould("fly")
        with pytest.raises(ValidationError, match="unknown scaffold"):
            k.scaffold("teleport", x=1)
        assert k.version == before
        k.mould("forward")  # the session still works after a failed act
        assert k.version == before + 1
        with pytest.raises(ValidationError, match="one network"):
            db.sessions.new("r", robot="robota").memory("Wander")


def test_acts_from_two_objects_on_one_session_interleave(tmp_path: Path) -> None:
    """Each act catches up with what others appended first (no stale version)."""
    with rt.open(tmp_path / "i.db") as db:
        first = db.sessions.new("k", robot="khepera")
        second = db.sessions.get("k")
        first.mould("forward")
        second.mould("turn_left")
        first.mould("forward")
        assert first.version == 4
        assert [r["primitive"] for r in first.rows()] == ["forward", "turn_left", "forward"]


def test_to_pandas_equals_the_parquet_export(tmp_path: Path) -> None:
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    with rt.open(tmp_path / "p.db") as db:
        k = db.sessions.new("k", robot="khepera", seed=1)
        k.learn_start("behaviour", "Go", k=1)
        k.mould("forward", times=2)
        k.mould("turn_right")
        k.learn_stop()
        run = k.run(seed=3, steps=12)
        for session in (k, run):
            frame = session.to_pandas()
            session.export(tmp_path / "s.parquet", format="parquet")
            exported = pd.read_parquet(tmp_path / "s.parquet")
            assert list(frame.columns) == list(exported.columns)
            assert len(frame) == len(exported) == (3 if session is k else 12)
            assert frame.primitive.tolist() == exported.primitive.tolist()
            assert frame.repulsive_force.tolist() == exported.repulsive_force.tolist()
        assert run.result["steps"] == 12
        assert list(db.sessions.new("empty", robot="khepera").to_pandas().columns) == \
            list(frame.columns)


def test_to_pandas_without_pandas_says_what_to_install(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pandas", None)
    with rt.open(tmp_path / "n.db") as db:
        k = db.sessions.new("k", robot="khepera")
        with pytest.raises(ImportError, match=r"pip install 'robota-teach\[pandas\]'"):
            k.to_pandas()


def test_memory_at_a_position_is_the_table_then(tmp_path: Path) -> None:
    with rt.open(tmp_path / "m.db") as db:
        k = db.sessions.new("k", robot="khepera")
        k.learn_start("behaviour", "Go", k=1)
        first = k.mould("forward")
        k.mould("turn_left", times=3)
        k.learn_stop()
        then = k.memory("Go", at=first.stored[-1].position)
        assert isinstance(then, rt.MemoryTable)
        assert (len(then), len(k.memory("Go"))) == (1, 4)
        assert k.memory().top == "Go"
        assert k.replay()["ok"] is True


def test_a_report_from_python_is_the_commands(tmp_path: Path) -> None:
    with rt.open(tmp_path / "r.db") as db:
        d = db.sessions.new("d", robot="robota")
        d.show("hand-left")
        d.wait(5)
        d.press(1)
        written = db.report(["d"], tmp_path / "out")
    assert written == {"index": str(tmp_path / "out" / "index.html"),
                       "pages": [str(tmp_path / "out" / "d.html")]}
    assert "Taught by hand, without a lesson." in (tmp_path / "out" / "d.html").read_text()
