"""Opening a database by path or URL: SQLite files in WAL mode, or any SQLAlchemy URL.

A database is inspected before anything is written to it: a file that is not SQLite, a SQLite
database of another application, or one stamped by a newer robota-teach is refused and left
byte-for-byte untouched. Only then is WAL mode switched on and the schema upgraded.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from functools import partial
from pathlib import Path

from sqlalchemy import Connection, Engine, create_engine, event, text
from sqlalchemy.engine import make_url
from sqlalchemy.exc import ArgumentError, DBAPIError, NoSuchModuleError

from robota_teach.core.errors import RobotaTeachError
from robota_teach.storage import migrations
from robota_teach.storage.layout import (
    BUSY_TIMEOUT_MS,
    SQLITE_MAGIC,
    DatabaseError,
    describe,
    inspect_sqlite_file,
    to_url,
)
from robota_teach.storage.messages import damaged_message, first_line, mask_credentials

__all__ = ["BUSY_TIMEOUT_MS", "SQLITE_MAGIC", "DatabaseError", "damaged_message", "describe",
           "first_line", "mask_credentials", "open_engine", "to_url", "write_transaction"]

PG_APPEND_LOCK_KEY = 0x726F626F  # any fixed 64-bit key, shared by every writer of the database
SYNC_SETTING = "ROBOTA_TEACH_SQLITE_SYNC"
SYNC_MODES = ("full", "normal")


def sqlite_path(url: str) -> Path | None:
    """The file of a SQLite URL (any driver spelling, e.g. ``sqlite+pysqlite:///x.db``)."""
    parsed = make_url(url)
    if parsed.get_backend_name() != "sqlite":
        return None
    if not parsed.database or parsed.database == ":memory:":
        raise DatabaseError("an in-memory SQLite database would be lost when the command ends; "
                            "give a file path")
    return Path(parsed.database).expanduser()


def open_engine(target: str, create: bool = True) -> Engine:
    url = to_url(target)
    where = describe(target)
    try:
        path = sqlite_path(url)
    except (ArgumentError, ValueError) as exc:
        raise DatabaseError(f"cannot use database URL {where}: {_reason(exc)}") from None
    if path is not None:
        inspect_sqlite_file(path, create)
        url = "sqlite:///" + str(path)
    try:
        engine = _create_engine(url)
    except NoSuchModuleError:
        raise DatabaseError(f"cannot use database URL {where}: unknown kind of database "
                            f"{make_url(url).drivername!r}") from None
    except ImportError as exc:
        raise DatabaseError(
            f"cannot use database URL {where}: its driver is not installed ({exc}); for "
            "PostgreSQL use postgresql+psycopg:// with pip install 'robota-teach[postgres]'"
        ) from None
    except (ArgumentError, ValueError) as exc:
        raise DatabaseError(f"cannot use database URL {where}: {_reason(exc)}") from None
    try:
        _prepare(engine, where)
    except DBAPIError as exc:
        engine.dispose()
        damaged = damaged_message(exc, where)
        raise DatabaseError(damaged or f"cannot open {where}: {first_line(exc)}") from None
    except RobotaTeachError:
        engine.dispose()
        raise
    return engine


def sqlite_sync_mode() -> str:
    """SQLite's ``synchronous`` setting, from ``ROBOTA_TEACH_SQLITE_SYNC`` (default ``full``).

    ``full`` syncs the write-ahead log to the disk at every commit: an acknowledged event
    survives a power cut. ``normal`` leaves that to the operating system: an acknowledged event
    still survives the process being killed, but the last few may be lost in a power cut or an
    operating-system crash (the database itself stays sound). It spares each teaching act the
    disk's flush, which on a slow or busy disk is most of the act's time.
    """
    mode = os.environ.get(SYNC_SETTING, "full").strip().lower() or "full"
    if mode not in SYNC_MODES:
        raise DatabaseError(f"unknown {SYNC_SETTING} {mode!r}: valid values are full, normal")
    return mode


def _create_engine(url: str) -> Engine:
    if url.startswith("sqlite"):
        engine = create_engine(url, connect_args={"timeout": BUSY_TIMEOUT_MS / 1000})
        event.listen(engine, "connect", partial(_sqlite_on_connect, sqlite_sync_mode()))
        event.listen(engine, "begin", _sqlite_on_begin)
        return engine
    return create_engine(url, pool_pre_ping=True)


def _sqlite_on_connect(sync: str, dbapi_connection: object, _record: object) -> None:
    # Let SQLAlchemy's "begin" event issue BEGIN itself, so writers can take the lock up front.
    dbapi_connection.isolation_level = None  # type: ignore[attr-defined]
    cursor = dbapi_connection.cursor()  # type: ignore[attr-defined]
    cursor.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
    cursor.execute(f"PRAGMA synchronous = {sync.upper()}")
    cursor.close()


def _sqlite_on_begin(conn: Connection) -> None:
    mode = "IMMEDIATE" if conn.get_execution_options().get("rt_write") else "DEFERRED"
    conn.exec_driver_sql(f"BEGIN {mode}")


def _prepare(engine: Engine, where: str) -> None:
    """Refuse foreign or newer databases without writing, then switch on WAL and upgrade."""
    with engine.connect() as conn:
        version = migrations.stored_version(conn, where)
        conn.rollback()
    migrations.check_supported(version, where)
    if engine.dialect.name == "sqlite":
        raw = engine.raw_connection()  # outside any transaction: WAL cannot be set inside one
        try:
            raw.cursor().execute("PRAGMA journal_mode = WAL")
        finally:
            raw.close()
    from robota_teach.storage.schema import SCHEMA_VERSION

    if version < SCHEMA_VERSION:
        with write_transaction(engine) as conn:
            current = migrations.stored_version(conn, where)  # re-read under the lock
            migrations.check_supported(current, where)
            migrations.upgrade(conn, current)


@contextlib.contextmanager
def write_transaction(engine: Engine) -> Iterator[Connection]:
    """A transaction that holds the database's single append lock from its first statement.

    SQLite: ``BEGIN IMMEDIATE`` (waits up to the busy timeout). PostgreSQL: a transaction-scoped
    advisory lock, so positions are assigned and committed strictly in order and a reader never
    sees a position filled in behind it.
    """
    with engine.connect().execution_options(rt_write=True) as conn, conn.begin():
        if engine.dialect.name == "postgresql":
            conn.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": PG_APPEND_LOCK_KEY})
        yield conn


def _reason(exc: BaseException) -> str:
    text = first_line(exc)
    if "invalid literal for int()" in text:
        return "its port is not a number"
    return text
