"""Reading the event log: the read interface, and a reader of SQLite files on plain ``sqlite3``.

Commands that only read (``memory query``, ``memory classify``, ``memory show``) open a SQLite
database with :func:`open_sqlite_reader`, which needs neither SQLAlchemy nor a write: it never
creates, stamps or upgrades anything (``PRAGMA query_only``), so a database that is not at the
current schema version is left to the full :class:`~robota_teach.storage.store.EventStore`
(which upgrades it, or refuses it). Both answer the same SQL (:func:`events_sql`).
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple, Protocol

from robota_teach.core.errors import NotFoundError
from robota_teach.core.events import StoredEvent, decode
from robota_teach.storage.layout import (
    BUSY_TIMEOUT_MS,
    CHECKPOINTS_TABLE,
    EVENTS_TABLE,
    META_TABLE,
    SCHEMA_VERSION,
    SESSIONS_TABLE,
    DatabaseError,
    check_supported,
    describe,
    inspect_sqlite_file,
    stamped_version,
)
from robota_teach.storage.messages import damaged_message, first_line

FETCH_BATCH = 2000


@dataclass(frozen=True)
class SessionInfo:
    name: str
    robot: str
    seed: int
    kind: str
    parent: str | None
    created_at: str
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "robot": self.robot,
            "seed": self.seed,
            "kind": self.kind,
            "parent": self.parent,
            "created_at": self.created_at,
            "settings": self.settings,
        }


class EventFilter(NamedTuple):
    """Which events a read returns; see :meth:`EventReader.read_all` for the bounds."""

    stream: str | None
    event_type: str | None
    after: int
    until: int | None
    after_version: int
    until_version: int | None


EVENT_COLUMNS = "position, stream, version, event_type, schema_version, payload, tick, recorded_at"


def events_sql(where: EventFilter, limit: int | None, mark: str) -> tuple[str, list[Any]]:
    """The SELECT of the events ``where`` picks, in position order, with ``mark`` as the
    driver's parameter marker (``?`` or ``%s``), and its parameters."""
    bounds: list[tuple[str, Any]] = [("position > {m}", where.after),
                                     ("position <= {m}", where.until)]
    if where.stream is not None:  # versions count only within a stream
        bounds += [("stream = {m}", where.stream), ("version > {m}", where.after_version or None),
                   ("version <= {m}", where.until_version)]
    bounds.append(("event_type = {m}", where.event_type))
    clauses = [clause for clause, value in bounds if value is not None]
    params = [value for _clause, value in bounds if value is not None]
    sql = (f"SELECT {EVENT_COLUMNS} FROM {EVENTS_TABLE} WHERE "
           + " AND ".join(clauses).format(m=mark) + " ORDER BY position")
    if limit is not None:
        sql += f" LIMIT {mark}"
        params.append(limit)
    return sql, params


def stored_events(rows: Iterator[tuple[Any, ...]]) -> Iterator[StoredEvent]:
    """Rows of :data:`EVENT_COLUMNS` decoded (and upcast) into stored events."""
    for position, stream, version, etype, schema_v, payload, tick, at in rows:
        yield StoredEvent(position, stream, version, etype, schema_v, tick, at,
                          decode(etype, schema_v, payload))


def session_of(row: tuple[Any, ...]) -> SessionInfo:
    """A session row (name, robot, seed, kind, parent, created_at, settings JSON)."""
    name, robot, seed, kind, parent, created_at, settings = row
    return SessionInfo(name, robot, int(seed), kind, parent, created_at, json.loads(settings))


SESSION_COLUMNS = "name, robot, seed, kind, parent, created_at, settings"


class EventReader(Protocol):
    """What reading a session's memory needs of a store (``EventStore`` has it all)."""

    listeners: list[Any]

    def get_session(self, name: str) -> SessionInfo: ...

    def list_sessions(self, kind: str | None = None) -> list[SessionInfo]: ...

    def head_position(self) -> int: ...

    def nearest_checkpoint(self, name: str, *, at: int) -> tuple[int, str] | None: ...

    def read_all(self, *, stream: str | None = None, event_type: str | None = None,
                 after: int = 0, until: int | None = None, after_version: int = 0,
                 until_version: int | None = None, limit: int | None = None
                 ) -> Iterator[StoredEvent]: ...

    def close(self) -> None: ...


class SqliteReader:
    """A read-only view of a robota-teach SQLite file at the current schema version."""

    def __init__(self, connection: sqlite3.Connection, where: str) -> None:
        self.connection = connection
        self.where = where
        self.listeners: list[Any] = []  # nothing is ever appended through a reader

    def close(self) -> None:
        self.connection.close()

    def __enter__(self) -> SqliteReader:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def get_session(self, name: str) -> SessionInfo:
        row = self._one(f"SELECT {SESSION_COLUMNS} FROM {SESSIONS_TABLE} WHERE name = ?", name)
        if row is None:
            raise NotFoundError(f"no session named {name!r}")
        return session_of(row)

    def list_sessions(self, kind: str | None = None) -> list[SessionInfo]:
        """Every session, oldest first; only those of ``kind`` when given."""
        where, params = ("WHERE kind = ? ", (kind,)) if kind is not None else ("", ())
        rows = self.connection.execute(f"SELECT {SESSION_COLUMNS} FROM {SESSIONS_TABLE} {where}"
                                       "ORDER BY created_at, name", params)
        return [session_of(row) for row in rows]

    def head_position(self) -> int:
        row = self._one(f"SELECT coalesce(max(position), 0) FROM {EVENTS_TABLE}")
        return int(row[0]) if row else 0

    def nearest_checkpoint(self, name: str, *, at: int) -> tuple[int, str] | None:
        row = self._one(f"SELECT position, state FROM {CHECKPOINTS_TABLE} WHERE projection = ? "
                        "AND position <= ? ORDER BY position DESC LIMIT 1", name, at)
        return None if row is None else (int(row[0]), row[1])

    def read_all(self, *, stream: str | None = None, event_type: str | None = None,
                 after: int = 0, until: int | None = None, after_version: int = 0,
                 until_version: int | None = None, limit: int | None = None
                 ) -> Iterator[StoredEvent]:
        """As :meth:`EventStore.read_all`: events decoded, in position order."""
        where = EventFilter(stream, event_type, after, until, after_version, until_version)
        sql, params = events_sql(where, limit, "?")
        cursor = self.connection.execute(sql, params)
        try:
            while rows := cursor.fetchmany(FETCH_BATCH):
                yield from stored_events(iter(rows))
        finally:
            cursor.close()

    def _one(self, sql: str, *params: Any) -> Any:
        return self.connection.execute(sql, params).fetchone()


def open_sqlite_reader(target: str) -> SqliteReader | None:
    """A reader of the SQLite file ``target`` (a plain path), or None when the full store must
    open it: a URL, or a database not at the current schema version (to be upgraded or refused
    there). A missing file, a folder, a foreign or damaged file: the store's own errors."""
    if "://" in target or not target.strip():
        return None
    path = Path(target).expanduser()
    inspect_sqlite_file(path, create=False)
    where = describe(target)
    try:
        connection = sqlite3.connect(f"{path.absolute().as_uri()}?mode=rw", uri=True,
                                     timeout=BUSY_TIMEOUT_MS / 1000, isolation_level=None)
    except sqlite3.Error as exc:
        raise DatabaseError(f"cannot open {where}: {first_line(exc)}") from None
    try:
        connection.execute("PRAGMA query_only = 1")
        version = _stamped_version(connection, where)
    except sqlite3.DatabaseError as exc:
        connection.close()
        raise DatabaseError(damaged_message(exc, where)
                            or f"cannot open {where}: {first_line(exc)}") from None
    except BaseException:
        connection.close()
        raise
    if version != SCHEMA_VERSION:
        connection.close()
        return None
    return SqliteReader(connection, where)


def _stamped_version(connection: sqlite3.Connection, where: str) -> int:
    names = {name for (name,) in connection.execute(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite~_%' "
        "ESCAPE '~'")}
    meta = dict(connection.execute(f"SELECT key, value FROM {META_TABLE}").fetchall()) \
        if META_TABLE in names else None
    version = stamped_version(names, meta, where)
    check_supported(version, where)
    return version
