"""What a robota-teach database is, as far as opening one needs, without SQLAlchemy.

The table names, the application stamp and the schema version; how a SQLite file is told apart
from other files; and how the stamp is read. ``schema`` defines the tables with these names,
``migrations`` upgrades them, and the plain-``sqlite3`` reader (``reading``) opens a database
with no SQLAlchemy loaded at all.
"""

from __future__ import annotations

from collections.abc import Mapping, Set
from pathlib import Path

from robota_teach.core.errors import NotFoundError, RobotaTeachError
from robota_teach.storage.messages import mask_credentials

APPLICATION_ID = "robota-teach"
SCHEMA_VERSION = 2

META_TABLE = "rt_meta"
EVENTS_TABLE = "rt_events"
SESSIONS_TABLE = "rt_sessions"
PROJECTIONS_TABLE = "rt_projections"
CHECKPOINTS_TABLE = "rt_checkpoints"
OUR_TABLE_NAMES = frozenset(
    {META_TABLE, EVENTS_TABLE, SESSIONS_TABLE, PROJECTIONS_TABLE, CHECKPOINTS_TABLE})

SQLITE_MAGIC = b"SQLite format 3\x00"
BUSY_TIMEOUT_MS = 30_000


def to_url(target: str) -> str:
    """A plain path means a SQLite file; anything with ``://`` is an SQLAlchemy URL."""
    if not target.strip():
        raise DatabaseError("the database is an empty name: give --db a file path or a URL")
    if "://" in target:
        return target
    return "sqlite:///" + str(Path(target).expanduser())


def describe(target: str) -> str:
    """A printable name for the database that never shows a password."""
    return mask_credentials(target, target)


class DatabaseError(RobotaTeachError):
    """The database could not be opened or used."""


class SchemaError(RobotaTeachError):
    """The database is not one of ours, or was made by a newer version."""


def inspect_sqlite_file(path: Path, create: bool) -> None:
    """Refuse a path that is a folder, missing (unless ``create``) or not a SQLite file."""
    if path.is_dir():
        raise DatabaseError(f"{path} is a directory, not a database file")
    if not path.exists():
        if not create:
            raise NotFoundError(f"no database at {path} (run `robota-teach init` first)")
        if not path.parent.exists():
            raise DatabaseError(f"cannot create {path}: folder {path.parent} does not exist")
        return
    with path.open("rb") as handle:
        head = handle.read(len(SQLITE_MAGIC))
    if head and head != SQLITE_MAGIC:
        raise DatabaseError(f"{path} is not a robota-teach database (not an SQLite file)")


def stamped_version(table_names: Set[str], meta: Mapping[str, str] | None, where: str) -> int:
    """The schema version of a database with ``table_names`` and ``meta`` rows (None when it
    has no meta table); 0 for an empty database. SchemaError for a foreign one."""
    if meta is None:
        names = set(table_names)
        if names & OUR_TABLE_NAMES or (names and not names <= {"sqlite_sequence"}):
            raise SchemaError(f"{where} is not a robota-teach database (it has other tables)")
        return 0
    if meta.get("application") != APPLICATION_ID:
        raise SchemaError(f"{where} is not a robota-teach database")
    try:
        return int(meta["schema_version"])
    except (KeyError, ValueError):
        raise SchemaError(f"{where} has no valid schema version") from None


def check_supported(version: int, where: str) -> None:
    if version > SCHEMA_VERSION:
        raise SchemaError(
            f"{where} has schema version {version}, newer than this robota-teach supports "
            f"({SCHEMA_VERSION}); upgrade robota-teach to open it"
        )
