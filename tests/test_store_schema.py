"""Upcasting, migrations, projection tracking and session metadata."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from sqlalchemy import inspect

from robota_teach.core.errors import ValidationError
from robota_teach.storage import migrations, schema
from robota_teach.storage.database import write_transaction
from robota_teach.storage.store import EventStore, RawEvent
from tests.store_helpers import TestMeasured, TestNoted


def test_a_version_1_event_is_read_back_as_version_2(store: EventStore) -> None:
    old = RawEvent(0, "TestMeasured", 1, '{"value":2.5}', 7, "2026-01-01T00:00:00+00:00")
    with store.transaction() as conn:
        store.append_in(conn, "s", [old], expected_version=0)
    (stored,) = store.read_stream("s")
    assert stored.event == TestMeasured(millimetres=25.0, unit="mm")
    assert stored.tick == 7
    raw = store.read_raw("s")[0]
    assert (raw.schema_version, raw.payload) == (1, '{"value":2.5}'), "never rewritten"


def test_an_older_database_is_upgraded_in_place(db_path: Path) -> None:
    from sqlalchemy import create_engine

    engine = create_engine(f"sqlite:///{db_path}")
    with engine.begin() as conn:
        migrations.upgrade(conn, 0, target=1)
        conn.execute(
            schema.events.insert(),
            {"position": 1, "stream": "old", "version": 1, "event_type": "TestNoted",
             "schema_version": 1, "payload": '{"n":1,"text":"kept"}', "tick": 0,
             "recorded_at": "2026-01-01T00:00:00+00:00"},
        )
    assert "rt_projections" not in inspect(engine).get_table_names()
    engine.dispose()
    with EventStore.open(str(db_path)) as store:
        assert [e.event for e in store.read_stream("old")] == [TestNoted(1, "kept")]
        with store.engine.connect() as conn:
            assert migrations.stored_version(conn, "db") == schema.SCHEMA_VERSION
        assert "rt_projections" in inspect(store.engine).get_table_names()


def test_projection_state_commits_with_its_events_or_not_at_all(store: EventStore) -> None:
    with store.transaction() as conn:
        (ev,) = store.append_in(conn, "s", store.encode([TestNoted(1)]), expected_version=0)
        store.save_projection(conn, "count", ev.position, '{"n":1}')
    assert store.load_projection("count") == (1, '{"n":1}')
    with pytest.raises(RuntimeError), store.transaction() as conn:
        store.append_in(conn, "s", store.encode([TestNoted(2)]), expected_version=1)
        store.save_projection(conn, "count", 2, '{"n":2}')
        raise RuntimeError("projection failed half-way")
    assert store.load_projection("count") == (1, '{"n":1}')
    assert store.stream_version("s") == 1


def test_checkpoints_are_found_by_position(store: EventStore) -> None:
    with write_transaction(store.engine) as conn:
        store.save_checkpoint(conn, "p", 10, "ten")
        store.save_checkpoint(conn, "p", 20, "twenty")
    assert store.nearest_checkpoint("p", at=15) == (10, "ten")
    assert store.nearest_checkpoint("p", at=25) == (20, "twenty")
    assert store.nearest_checkpoint("p", at=5) is None


def test_session_metadata(store: EventStore) -> None:
    info = store.create_session("lesson-1", "khepera", 42, settings={"world": "empty"})
    again = store.get_session("lesson-1")
    assert again == info
    assert (again.robot, again.seed, again.settings) == ("khepera", 42, {"world": "empty"})
    (started,) = store.read_stream("lesson-1")
    assert started.event.seed == 42 and started.version == 1
    with pytest.raises(ValidationError, match="already exists"):
        store.create_session("lesson-1", "robota", 1)
    with pytest.raises(ValidationError, match="unknown robot"):
        store.create_session("other", "roomba", 1)
    assert [s.name for s in store.list_sessions()] == ["lesson-1"]


def test_sqlite_runs_in_wal_mode_with_a_busy_timeout(store: EventStore, db_path: Path) -> None:
    with sqlite3.connect(db_path) as conn:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    with store.engine.connect() as conn:
        assert conn.exec_driver_sql("PRAGMA busy_timeout").scalar() >= 5000
