"""The store a command works on, opened once per invocation from the global ``--db``.

Only commands that create sessions (``init``, ``session new``, ``lesson run``, ``import``,
``memory import``, ``demo``) create a missing database: any other command on a path where there
is no database says so, and leaves no file behind.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    from robota_teach.storage.reading import EventReader
    from robota_teach.storage.store import EventStore

DEFAULT_DB = "robota-teach.db"
DB_ENV = "ROBOTA_TEACH_DB"


def db_target(ctx: typer.Context) -> str:
    """``--db`` as given (even empty, which is refused when opened), else the environment's."""
    root = ctx.find_root()
    obj = root.obj if isinstance(root.obj, dict) else {}
    given = obj.get("db")
    if given is not None:
        return str(given)
    return os.environ.get(DB_ENV) or DEFAULT_DB


def get_store(ctx: typer.Context, create: bool = False) -> EventStore:
    """Open the database named by ``--db``, creating it (and upgrading it) if ``create``."""
    root = ctx.find_root()
    if not isinstance(root.obj, dict):
        root.obj = {}
    store = root.obj.get("store")
    if store is None:
        from robota_teach.app.database import open_store

        store = open_store(db_target(ctx), create=create)
        root.obj["store"] = store
        root.call_on_close(store.close)
    return store


def get_reader(ctx: typer.Context) -> EventReader:
    """The database named by ``--db`` for a command that only reads it: the command's store if
    one is open, else a reader that never creates or writes (on SQLite, without SQLAlchemy)."""
    root = ctx.find_root()
    if not isinstance(root.obj, dict):
        root.obj = {}
    reader = root.obj.get("store") or root.obj.get("reader")
    if reader is None:
        from robota_teach.app.database import open_reader

        reader = open_reader(db_target(ctx))
        root.obj["reader"] = reader
        root.call_on_close(reader.close)
    return reader
