"""Schema versioning: stamp, check and upgrade a database in place.

Each migration is a function run inside the same transaction as the new version stamp, so an
interrupted upgrade leaves the database at its old version. A database stamped with a version
newer than :data:`SCHEMA_VERSION` is refused before anything is written.
"""

from __future__ import annotations

from collections.abc import Callable

from sqlalchemy import Connection, inspect, select

from robota_teach.storage import schema
from robota_teach.storage.layout import SchemaError, check_supported, stamped_version

__all__ = ["MIGRATIONS", "SchemaError", "check_supported", "stored_version", "upgrade"]

Migration = Callable[[Connection], None]


def _create_tables(version: int) -> Migration:
    def migrate(conn: Connection) -> None:
        for table in schema.TABLES_BY_VERSION[version]:
            table.create(conn)

    return migrate


MIGRATIONS: dict[int, Migration] = {v: _create_tables(v) for v in schema.TABLES_BY_VERSION}


def stored_version(conn: Connection, where: str) -> int:
    """The schema version a database is stamped with; 0 for an empty database."""
    names = set(inspect(conn).get_table_names())
    if schema.meta.name not in names:
        return stamped_version(names, None, where)
    rows = dict(conn.execute(select(schema.meta.c.key, schema.meta.c.value)).all())
    return stamped_version(names, rows, where)


def upgrade(conn: Connection, current: int, target: int = schema.SCHEMA_VERSION) -> int:
    """Apply migrations ``current+1 .. target`` on ``conn`` (inside the caller's transaction)."""
    for version in range(current + 1, target + 1):
        MIGRATIONS[version](conn)
        _stamp(conn, version)
    return max(current, target)


def _stamp(conn: Connection, version: int) -> None:
    table = schema.meta
    conn.execute(table.delete().where(table.c.key.in_(["application", "schema_version"])))
    conn.execute(
        table.insert(),
        [
            {"key": "application", "value": schema.APPLICATION_ID},
            {"key": "schema_version", "value": str(version)},
        ],
    )
