"""Table definitions, one set per schema version, and the current schema version.

Positions are assigned by the store under a write lock (max + 1) rather than by a sequence, so they
are gap-free on every backend: a rolled-back append leaves no hole.
"""

from __future__ import annotations

from sqlalchemy import (
    BigInteger,
    Column,
    Index,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
)

from robota_teach.storage import layout
from robota_teach.storage.layout import (
    APPLICATION_ID,
    CHECKPOINTS_TABLE,
    EVENTS_TABLE,
    META_TABLE,
    PROJECTIONS_TABLE,
    SCHEMA_VERSION,
    SESSIONS_TABLE,
)

__all__ = ["APPLICATION_ID", "OUR_TABLE_NAMES", "SCHEMA_VERSION", "TABLES_BY_VERSION",
           "checkpoints", "events", "meta", "metadata", "projections", "sessions"]

metadata = MetaData()

meta = Table(
    META_TABLE,
    metadata,
    Column("key", String(64), primary_key=True),
    Column("value", String(256), nullable=False),
)

events = Table(
    EVENTS_TABLE,
    metadata,
    Column("position", BigInteger, primary_key=True, autoincrement=False),
    Column("stream", String(200), nullable=False),
    Column("version", Integer, nullable=False),
    Column("event_type", String(100), nullable=False),
    Column("schema_version", Integer, nullable=False),
    Column("payload", Text, nullable=False),
    Column("tick", BigInteger, nullable=False),
    Column("recorded_at", String(40), nullable=False),
    UniqueConstraint("stream", "version", name="uq_rt_events_stream_version"),
    Index("ix_rt_events_type_position", "event_type", "position"),
)

sessions = Table(
    SESSIONS_TABLE,
    metadata,
    Column("name", String(200), primary_key=True),
    Column("robot", String(20), nullable=False),
    Column("seed", BigInteger, nullable=False),
    Column("kind", String(20), nullable=False),
    Column("parent", String(200), nullable=True),
    Column("settings", Text, nullable=False),
    Column("created_at", String(40), nullable=False),
)

# Added in schema version 2.
projections = Table(
    PROJECTIONS_TABLE,
    metadata,
    Column("name", String(200), primary_key=True),
    Column("position", BigInteger, nullable=False),
    Column("state", Text, nullable=False),
)

checkpoints = Table(
    CHECKPOINTS_TABLE,
    metadata,
    Column("projection", String(200), primary_key=True),
    Column("position", BigInteger, primary_key=True, autoincrement=False),
    Column("state", Text, nullable=False),
)

TABLES_BY_VERSION: dict[int, tuple[Table, ...]] = {
    1: (meta, events, sessions),
    2: (projections, checkpoints),
}
OUR_TABLE_NAMES = frozenset(t.name for t in metadata.sorted_tables)
assert OUR_TABLE_NAMES == layout.OUR_TABLE_NAMES, "layout lists every table"
