"""Opening the store the way every command needs it: with the memory projections attached.

Commands that only read memories open a :func:`reader` instead: on a SQLite file at the
current schema that is plain ``sqlite3``, so they start without loading SQLAlchemy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from robota_teach.app.projections import MemoryProjections, MemoryReader
from robota_teach.storage.reading import EventReader, open_sqlite_reader

if TYPE_CHECKING:
    from robota_teach.storage.store import EventStore


def open_store(target: str, create: bool = True) -> EventStore:
    from robota_teach.storage.store import EventStore

    store = EventStore.open(target, create=create)
    MemoryProjections(store).attach()
    return store


def open_reader(target: str) -> EventReader:
    """The database ``target`` for reading only (never created, upgraded or written)."""
    reader = open_sqlite_reader(target)
    return reader if reader is not None else open_store(target, create=False)


def projections_of(store: EventStore) -> MemoryProjections:
    """The projections attached to ``store`` (attaching them if it was opened bare)."""
    for listener in store.listeners:
        owner = getattr(listener, "__self__", None)
        if isinstance(owner, MemoryProjections):
            return owner
    return MemoryProjections(store).attach()


def memory_reader(store: EventReader) -> MemoryReader:
    """The projections attached to ``store`` if it has them, else a reader of its memories."""
    for listener in store.listeners:
        owner = getattr(listener, "__self__", None)
        if isinstance(owner, MemoryReader):
            return owner
    return MemoryReader(store)
