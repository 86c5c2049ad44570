"""The event store: an append-only log of events in streams, one stream per session.

``append`` is one transaction: either every event of the batch is stored, at consecutive
versions of its stream and consecutive global positions, or none is. A stale
``expected_version`` raises :class:`ConcurrencyConflictError`.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy import Connection, Engine, func, select
from sqlalchemy.exc import IntegrityError

from robota_teach.core.errors import (
    ConcurrencyConflictError,
    InvalidEventError,
    NotFoundError,
    ValidationError,
)
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent, decode, encode
from robota_teach.core.session import ROBOT_KINDS, SessionStarted, check_session_name
from robota_teach.core.validation import check_payload
from robota_teach.core.wording import unknown
from robota_teach.storage import schema
from robota_teach.storage.database import describe, open_engine, write_transaction
from robota_teach.storage.reading import (
    FETCH_BATCH,
    EventFilter,
    SessionInfo,
    events_sql,
    session_of,
    stored_events,
)

__all__ = ["EventFilter", "EventStore", "RawEvent", "SessionInfo", "utc_now"]

Clock = Callable[[], str]
EventLike = NewEvent | DomainEvent
AppendListener = Callable[[Connection, str, list[StoredEvent]], None]


def utc_now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="microseconds")


@dataclass(frozen=True)
class RawEvent:
    """A stored event before decoding, as export and import see it."""

    version: int
    event_type: str
    schema_version: int
    payload: str
    tick: int
    recorded_at: str


class EventStore:
    """An append-only event log on one SQLAlchemy engine (SQLite file or PostgreSQL).

    Writers call :meth:`append` (or :meth:`append_in` inside :meth:`transaction`); readers
    call :meth:`read_all` and :meth:`read_stream`. ``listeners`` run inside every append's
    transaction, which is how projections commit their state atomically with the events.
    """

    def __init__(
        self, engine: Engine, *, clock: Clock = utc_now, where: str = "database"
    ) -> None:
        self.engine = engine
        self.clock = clock
        self.where = where
        # Called inside every append's transaction, after the insert: projections use this to
        # advance their state and tracked position atomically with the events.
        self.listeners: list[AppendListener] = []

    @classmethod
    def open(cls, target: str, *, create: bool = True, clock: Clock = utc_now) -> EventStore:
        """Open the store at ``target`` (a path or an SQLAlchemy URL), migrating its schema."""
        return cls(open_engine(target, create=create), clock=clock, where=describe(target))

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> EventStore:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    # ---- writing ---------------------------------------------------------------------------

    def append(
        self, stream: str, events: Sequence[EventLike], expected_version: int | None
    ) -> list[StoredEvent]:
        """Append ``events`` to ``stream`` atomically; ``None`` skips the version check."""
        decoded = _events_of(events)
        raws = self.encode(events)
        with self.transaction() as conn:
            return self.append_in(conn, stream, raws, expected_version, decoded)

    def transaction(self) -> Any:
        """A write transaction holding the append lock; projections commit their state in it."""
        return write_transaction(self.engine)

    def append_in(
        self,
        conn: Connection,
        stream: str,
        raws: Sequence[RawEvent],
        expected_version: int | None,
        events: Sequence[DomainEvent] | None = None,
    ) -> list[StoredEvent]:
        """Append already-encoded events inside the caller's write transaction.

        ``events`` are the decoded events of ``raws`` when the caller has them (saves decoding).
        """
        if not raws:
            return []
        current, head = _stream_and_head(conn, stream)
        if expected_version is not None and current != expected_version:
            raise ConcurrencyConflictError(stream, expected_version, current)
        rows = [
            (head + n + 1, stream, current + n + 1, raw.event_type, raw.schema_version,
             raw.payload, raw.tick, raw.recorded_at)
            for n, raw in enumerate(raws)
        ]
        try:
            conn.exec_driver_sql(_insert_sql(conn), rows)
        except IntegrityError:
            raise ConcurrencyConflictError(stream, current, _stream_version(conn, stream)) from None
        if events is None:
            events = [decode(r.event_type, r.schema_version, r.payload) for r in raws]
        pairs = zip(rows, events, strict=True)
        stored = [StoredEvent(*row[:5], row[6], row[7], ev) for row, ev in pairs]
        for listener in self.listeners:
            listener(conn, stream, stored)
        return stored

    def encode(self, events: Iterable[EventLike]) -> list[RawEvent]:
        """Events as the rows ``append_in`` stores, stamped with the clock's time now."""
        now = self.clock()
        raws = []
        for item in events:
            ev, tick = (item.event, item.tick) if isinstance(item, NewEvent) else (item, 0)
            raws.append(RawEvent(0, ev.event_type, ev.schema_version, encode(ev), tick, now))
        return raws

    def create_session(
        self,
        name: str,
        robot: str,
        seed: int,
        kind: str = "teaching",
        parent: str | None = None,
        settings: dict[str, Any] | None = None,
        first_events: Sequence[EventLike] = (),
    ) -> SessionInfo:
        """Register a session and append its ``SessionStarted`` (plus ``first_events``)."""
        check_session_name(name)
        if robot not in ROBOT_KINDS:
            raise ValidationError(unknown("robot", robot, ROBOT_KINDS))
        settings = dict(settings or {})
        started = SessionStarted(name, robot, seed, kind, parent, settings)
        try:
            check_payload(SessionStarted, started.to_payload())
        except InvalidEventError as exc:
            raise ValidationError(str(exc).replace("event 'SessionStarted': ", "")) from None
        raws = self.encode([started, *first_events])
        with self.transaction() as conn:
            if kind == "run" and parent is not None and name.startswith(f"{parent}.run"):
                # Concurrent runs of one session: the next free run name, chosen under the lock.
                name = _free_run_name(conn, parent)
                started = SessionStarted(name, robot, seed, kind, parent, settings)
                raws[0] = dataclasses.replace(self.encode([started])[0],
                                              recorded_at=raws[0].recorded_at)
            info = SessionInfo(name, robot, seed, kind, parent, raws[0].recorded_at, settings)
            self.insert_session(conn, info)
            self.append_in(conn, name, raws, 0, [started, *_events_of(first_events)])
        return info

    def insert_session(self, conn: Connection, info: SessionInfo) -> None:
        exists = conn.execute(
            select(schema.sessions.c.name).where(schema.sessions.c.name == info.name)
        ).first()
        if exists or _stream_version(conn, info.name):
            raise ValidationError(f"session {info.name!r} already exists")
        conn.execute(
            schema.sessions.insert(),
            {**info.to_dict(), "settings": json.dumps(info.settings, sort_keys=True)},
        )

    # ---- projection tracking ---------------------------------------------------------------

    def save_projection(self, conn: Connection, name: str, position: int, state: str) -> None:
        """Record a projection's state and last applied position, in the caller's transaction."""
        mark, table = _mark(conn), schema.projections.name
        conn.exec_driver_sql(  # one statement, written once: this runs at every append
            f"INSERT INTO {table} (name, position, state) VALUES ({mark}, {mark}, {mark}) "
            "ON CONFLICT (name) DO UPDATE SET position = excluded.position, "
            "state = excluded.state",
            (name, position, state),
        )

    def load_projection(self, name: str) -> tuple[int, str] | None:
        """The stored ``(position, state)`` of a projection, or None if it was never saved."""
        with self.engine.connect() as conn:
            return self.load_projection_in(conn, name)

    def load_projection_in(self, conn: Connection, name: str) -> tuple[int, str] | None:
        row = conn.exec_driver_sql(
            f"SELECT position, state FROM {schema.projections.name} WHERE name = {_mark(conn)}",
            (name,),
        ).first()
        return None if row is None else (int(row[0]), row[1])

    def clear_projection(self, conn: Connection, name: str) -> None:
        """Forget a projection's tracked state and all its checkpoints (before a rebuild)."""
        conn.execute(schema.projections.delete().where(schema.projections.c.name == name))
        conn.execute(schema.checkpoints.delete().where(schema.checkpoints.c.projection == name))

    def save_checkpoint(self, conn: Connection, name: str, position: int, state: str) -> None:
        table = schema.checkpoints
        conn.execute(
            table.delete().where((table.c.projection == name) & (table.c.position == position))
        )
        conn.execute(table.insert(), {"projection": name, "position": position, "state": state})

    def checkpoints(self, name: str) -> list[tuple[int, str]]:
        """Every checkpoint of projection ``name`` as stored: (position, state text), in order."""
        table = schema.checkpoints
        query = (select(table.c.position, table.c.state).where(table.c.projection == name)
                 .order_by(table.c.position))
        with self.engine.connect() as conn:
            return [(int(position), state) for position, state in conn.execute(query)]

    def nearest_checkpoint(self, name: str, *, at: int) -> tuple[int, str] | None:
        """The latest checkpoint of ``name`` at or before position ``at``."""
        table = schema.checkpoints
        query = (
            select(table.c.position, table.c.state)
            .where((table.c.projection == name) & (table.c.position <= at))
            .order_by(table.c.position.desc())
            .limit(1)
        )
        with self.engine.connect() as conn:
            row = conn.execute(query).first()
        return None if row is None else (int(row.position), row.state)

    # ---- reading ---------------------------------------------------------------------------

    def get_session(self, name: str) -> SessionInfo:
        """The metadata row of session ``name``; :class:`NotFoundError` if there is none."""
        with self.engine.connect() as conn:
            row = conn.execute(
                select(schema.sessions).where(schema.sessions.c.name == name)
            ).first()
        if row is None:
            raise NotFoundError(f"no session named {name!r}")
        return _session(row)

    def list_sessions(self, kind: str | None = None) -> list[SessionInfo]:
        """Every session, oldest first; only those of ``kind`` (teaching, run) when given."""
        cols = schema.sessions.c
        query = select(schema.sessions).order_by(cols.created_at, cols.name)
        if kind is not None:
            query = query.where(schema.sessions.c.kind == kind)
        with self.engine.connect() as conn:
            return [_session(row) for row in conn.execute(query)]

    def stream_version(self, stream: str) -> int:
        """The version of the stream's last event; 0 for a stream with no events."""
        with self.engine.connect() as conn:
            return _stream_version(conn, stream)

    def head_position(self) -> int:
        """The position of the log's last event; 0 for an empty log."""
        with self.engine.connect() as conn:
            return _head_position(conn)

    def head_position_in(self, conn: Connection) -> int:
        """The log's last position, read in the caller's (write) transaction."""
        return _head_position(conn)

    def stream_positions(self, stream: str) -> list[int]:
        """The global positions of the stream's events, in version order."""
        cols = schema.events.c
        query = select(cols.position).where(cols.stream == stream).order_by(cols.version)
        with self.engine.connect() as conn:
            return [int(p) for (p,) in conn.execute(query)]

    def event_counts(self) -> dict[str, int]:
        """The number of events in each stream that has any."""
        query = select(schema.events.c.stream, func.count()).group_by(schema.events.c.stream)
        with self.engine.connect() as conn:
            return {stream: int(n) for stream, n in conn.execute(query)}

    def read_stream(
        self, stream: str, *, after_version: int = 0, until_version: int | None = None
    ) -> list[StoredEvent]:
        """The stream's events with ``after_version < version <= until_version``, in order."""
        return list(
            self.read_all(stream=stream, after_version=after_version, until_version=until_version)
        )

    def read_all(
        self,
        *,
        stream: str | None = None,
        event_type: str | None = None,
        after: int = 0,
        until: int | None = None,
        after_version: int = 0,
        until_version: int | None = None,
        limit: int | None = None,
    ) -> Iterator[StoredEvent]:
        """Events decoded and upcast, in position order, streamed in batches.

        Bounds are half-open the same way for positions and versions: ``after < position <=
        until`` and ``after_version < version <= until_version`` (versions count only with a
        ``stream``). ``None`` leaves a bound open; ``limit`` caps the number of events.
        """
        where = EventFilter(stream, event_type, after, until, after_version, until_version)
        with self.engine.connect() as conn:
            sql, params = events_sql(where, limit, _mark(conn))
            result = conn.exec_driver_sql(sql, tuple(params))
            while rows := result.fetchmany(FETCH_BATCH):
                yield from stored_events(iter(rows))

    def iter_raw(self) -> Iterator[tuple[int, str, int, str, int, str]]:
        """Every event undecoded, in position order: (position, stream, version, type,
        schema version, payload), for integrity checks that must survive bad payloads."""
        cols = schema.events.c
        query = select(cols.position, cols.stream, cols.version, cols.event_type,
                       cols.schema_version, cols.payload).order_by(cols.position)
        with self.engine.connect() as conn:
            result = conn.execute(query)
            while rows := result.fetchmany(FETCH_BATCH):
                yield from (tuple(row) for row in rows)

    def iter_stream_raw(self, stream: str) -> Iterator[tuple[int, int, str, int, str, int, str]]:
        """The stream's rows undecoded, in version order, streamed in batches (exports of long
        sessions never hold them all): (position, version, type, schema version, payload,
        tick, recorded_at)."""
        columns = "position, version, event_type, schema_version, payload, tick, recorded_at"
        for rows in self._stream_chunks(columns, stream, (), FETCH_BATCH):
            yield from rows

    def iter_stream_chunks(self, stream: str, *, skip_types: Sequence[str] = (),
                           size: int = FETCH_BATCH
                           ) -> Iterator[list[tuple[int, int, str, int, str, int]]]:
        """The stream's rows undecoded, in version order, as lists of up to ``size``, leaving
        out the event types ``skip_types``: (position, version, type, schema version, payload,
        tick). For readers that go through every row of a long stream."""
        columns = "position, version, event_type, schema_version, payload, tick"
        yield from self._stream_chunks(columns, stream, tuple(skip_types), size)

    def _stream_chunks(self, columns: str, stream: str, skip: tuple[str, ...], size: int
                       ) -> Iterator[list[Any]]:
        not_in = f" AND event_type NOT IN ({', '.join(['{mark}'] * len(skip))})" if skip else ""
        sql = (f"SELECT {columns} FROM {schema.events.name} WHERE stream = {{mark}}{not_in} "
               f"ORDER BY version")
        params = (stream, *skip)
        with self.engine.connect() as conn:
            if conn.dialect.name == "sqlite":  # the driver's own cursor: plain tuples, fast
                cursor = conn.connection.cursor()
                cursor.execute(sql.format(mark="?"), params)
                while rows := cursor.fetchmany(size):
                    yield list(rows)
                cursor.close()
                return
            result = conn.execution_options(stream_results=True).exec_driver_sql(
                sql.format(mark="%s"), params)
            while rows := result.fetchmany(size):
                yield [tuple(row) for row in rows]

    def read_raw(self, stream: str) -> list[RawEvent]:
        """The stream's rows as stored (payload text undecoded), in version order."""
        cols = schema.events.c
        query = (
            select(cols.version, cols.event_type, cols.schema_version, cols.payload, cols.tick,
                   cols.recorded_at)
            .where(cols.stream == stream)
            .order_by(cols.version)
        )
        with self.engine.connect() as conn:
            return [RawEvent(*row) for row in conn.execute(query)]


def _free_run_name(conn: Connection, parent: str) -> str:
    """``PARENT.runN`` with the first N from 1 that no session has."""
    return free_run_names(conn, parent, 1)[0]


def free_run_names(conn: Connection, parent: str, count: int) -> list[str]:
    """The first ``count`` names ``PARENT.runN`` (N from 1 up) that no session has; call it
    inside the write transaction that creates them, so no other writer takes one meanwhile."""
    cols = schema.sessions.c
    prefix = f"{parent}.run"
    taken = {row[0] for row in conn.execute(
        select(cols.name).where(cols.name.startswith(prefix, autoescape=True)))}
    names: list[str] = []
    n = 0
    while len(names) < count:
        n += 1
        if f"{prefix}{n}" not in taken:
            names.append(f"{prefix}{n}")
    return names


def _stream_version(conn: Connection, stream: str) -> int:
    query = select(func.coalesce(func.max(schema.events.c.version), 0)).where(
        schema.events.c.stream == stream
    )
    return int(conn.execute(query).scalar() or 0)


def _events_of(items: Iterable[EventLike]) -> list[DomainEvent]:
    return [e.event if isinstance(e, NewEvent) else e for e in items]


def _stream_and_head(conn: Connection, stream: str) -> tuple[int, int]:
    """The stream's current version and the log's last position, in one round trip."""
    table = schema.events.name
    row = conn.exec_driver_sql(
        f"SELECT (SELECT max(version) FROM {table} WHERE stream = {_mark(conn)}), "
        f"(SELECT max(position) FROM {table})",
        (stream,),
    ).one()
    return int(row[0] or 0), int(row[1] or 0)


def _mark(conn: Connection) -> str:
    return "?" if conn.dialect.paramstyle == "qmark" else "%s"


def _head_position(conn: Connection) -> int:
    query = select(func.coalesce(func.max(schema.events.c.position), 0))
    return int(conn.execute(query).scalar() or 0)


def _insert_sql(conn: Connection) -> str:
    mark = _mark(conn)
    columns = "position, stream, version, event_type, schema_version, payload, tick, recorded_at"
    return f"INSERT INTO {schema.events.name} ({columns}) VALUES ({', '.join([mark] * 8)})"


def _session(row: Any) -> SessionInfo:
    return session_of((row.name, row.robot, row.seed, row.kind, row.parent, row.created_at,
                       row.settings))
