"""The plain-sqlite3 reader: the store's answers exactly, the store's refusals, no SQLAlchemy."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from robota_teach.core.events import NewEvent
from robota_teach.storage import migrations, schema
from robota_teach.storage.reading import SqliteReader, open_sqlite_reader
from robota_teach.storage.store import EventStore, RawEvent
from tests.bad_inputs import assert_ok, assert_refused
from tests.cli_helpers import cli
from tests.store_helpers import TestMeasured, TestNoted
from tests.test_cli_startup import modules_loaded_by


@pytest.fixture
def filled(db_path: Path) -> Path:
    """Two streams interleaved, an old-version event, a session row and checkpoints."""
    with EventStore.open(str(db_path)) as store:
        store.create_session("k", "khepera", 7, settings={"world": "empty"})
        for n in range(1, 6):
            store.append("a", [NewEvent(TestNoted(n, f"a{n}"), tick=n)], None)
            store.append("b", [TestNoted(10 * n)], None)
        old = RawEvent(0, "TestMeasured", 1, '{"value":2.5}', 3, "2026-01-01T00:00:00+00:00")
        with store.transaction() as conn:
            store.append_in(conn, "b", [old], expected_version=None)
            store.save_checkpoint(conn, "memory:a", 4, '{"x":1}')
            store.save_checkpoint(conn, "memory:a", 9, '{"x":2}')
    return db_path


FILTERS = [
    {}, {"stream": "a"}, {"stream": "b", "after": 4}, {"stream": "a", "until": 7},
    {"stream": "a", "after_version": 2, "until_version": 4}, {"event_type": "TestMeasured"},
    {"after": 3, "until": 9, "limit": 2}, {"stream": "nope"}, {"limit": 0},
]


@pytest.mark.parametrize("where", FILTERS, ids=lambda w: json.dumps(w))
def test_the_reader_reads_what_the_store_reads(filled: Path, where: dict) -> None:
    with EventStore.open(str(filled)) as store:
        expected = list(store.read_all(**where))
    reader = open_sqlite_reader(str(filled))
    assert isinstance(reader, SqliteReader)
    with reader:
        assert list(reader.read_all(**where)) == expected
    if not where:
        assert expected[-1].event == TestMeasured(millimetres=25.0, unit="mm")


def test_the_reader_answers_sessions_heads_and_checkpoints_as_the_store(filled: Path) -> None:
    with EventStore.open(str(filled)) as store:
        reader = open_sqlite_reader(str(filled))
        assert reader is not None
        with reader:
            assert reader.get_session("k") == store.get_session("k")
            assert reader.get_session("k").settings == {"world": "empty"}
            assert reader.list_sessions() == store.list_sessions()
            assert reader.list_sessions("teaching") == store.list_sessions("teaching")
            assert reader.list_sessions("run") == store.list_sessions("run") == []
            assert reader.head_position() == store.head_position() == 12
            for at in (0, 3, 4, 8, 9, 100):
                assert reader.nearest_checkpoint("memory:a", at=at) == \
                    store.nearest_checkpoint("memory:a", at=at)
            assert reader.nearest_checkpoint("memory:a", at=8) == (4, '{"x":1}')


def test_the_reader_never_writes(filled: Path) -> None:
    reader = open_sqlite_reader(str(filled))
    assert reader is not None
    with reader, pytest.raises(sqlite3.OperationalError, match="readonly"):
        reader.connection.execute("DELETE FROM rt_events")


def test_a_database_not_at_the_current_schema_is_left_to_the_store(db_path: Path) -> None:
    from sqlalchemy import create_engine

    engine = create_engine(f"sqlite:///{db_path}")
    with engine.begin() as conn:
        migrations.upgrade(conn, 0, target=1)
    engine.dispose()
    assert open_sqlite_reader(str(db_path)) is None
    assert open_sqlite_reader(f"sqlite:///{db_path}") is None
    assert cli(db_path, "session", "list", "--json").exit_code == 0  # upgrades it
    with sqlite3.connect(db_path) as conn:
        assert dict(conn.execute("SELECT key, value FROM rt_meta"))["schema_version"] == \
            str(schema.SCHEMA_VERSION)
    assert isinstance(open_sqlite_reader(str(db_path)), SqliteReader)


@pytest.fixture
def imported(tmp_path: Path) -> Path:
    data = tmp_path / "t.c45"
    data.write_text("1.0,2.0,left\n3.0,1.0,right\n2.5,2.5,left\n")
    db = tmp_path / "m.db"
    assert_ok(db, "memory", "import", str(data), "--session", "m", "--competence", "T")
    return db


MEMORY_READS = [["memory", "query", "m", "T", "--state", "f1=1,f2=2", "--json"],
                ["memory", "classify", "m", "T", "--input", "{data}"],
                ["memory", "show", "m", "T", "--json"]]


@pytest.mark.parametrize("args", MEMORY_READS, ids=lambda a: a[1])
def test_memory_reads_load_no_sqlalchemy_or_rich(imported: Path, args: list[str]) -> None:
    data = str(imported.parent / "t.c45")
    loaded = modules_loaded_by("--db", str(imported), *(a.format(data=data) for a in args))
    assert "robota_teach.storage.reading" in loaded
    assert sorted(m for m in loaded if m.split(".")[0] in {"sqlalchemy", "rich"}) == []


def test_memory_query_answers_the_same_through_the_reader_and_the_store(imported: Path) -> None:
    by_reader = cli(imported, *MEMORY_READS[0])
    by_store = cli(f"sqlite:///{imported}", *MEMORY_READS[0])  # a URL opens the full store
    assert by_reader.exit_code == by_store.exit_code == 0
    assert json.loads(by_reader.stdout)["label"] == "left"
    assert by_reader.stdout == by_store.stdout


@pytest.mark.parametrize("args", MEMORY_READS, ids=lambda a: a[1])
def test_memory_reads_refuse_what_is_not_a_usable_database(tmp_path: Path,
                                                         args: list[str]) -> None:
    args = [a.format(data=str(tmp_path / "t.c45")) for a in args if a != "--json"]
    assert_refused(tmp_path / "missing.db", *args, message="no database at")
    assert_refused(tmp_path, *args, message="is a directory")
    notes = tmp_path / "notes.db"
    notes.write_text("just notes\n")
    assert_refused(notes, *args, message="not an SQLite file")
    foreign = tmp_path / "foreign.db"
    with sqlite3.connect(foreign) as conn:
        conn.execute("CREATE TABLE songs (title TEXT)")
    assert_refused(foreign, *args, message="is not a robota-teach database (it has other")
    newer = tmp_path / "newer.db"
    with sqlite3.connect(newer) as conn:
        conn.execute("CREATE TABLE rt_meta (key TEXT PRIMARY KEY, value TEXT)")
        conn.executemany("INSERT INTO rt_meta VALUES (?, ?)",
                         [("application", "robota-teach"), ("schema_version", "99")])
    assert_refused(newer, *args, message="has schema version 99, newer than")
