"""The store a command works on, opened once per invocation from the global ``--db``."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    from robota_teach.storage.store import EventStore

DEFAULT_DB = "robota-teach.db"
DB_ENV = "ROBOTA_TEACH_DB"


def db_target(ctx: typer.Context) -> str:
    root = ctx.find_root()
    obj = root.obj if isinstance(root.obj, dict) else {}
    return str(obj.get("db") or os.environ.get(DB_ENV) or DEFAULT_DB)


def get_store(ctx: typer.Context, create: bool = True) -> EventStore:
    """Open (creating and upgrading if ``create``) the database named by ``--db``."""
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
