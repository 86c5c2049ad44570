"""Opening the store the way every command needs it: with the memory projections attached.

Commands that only read memories open a :func:`open_reader` instead: on a SQLite file at the
current schema that is plain ``sqlite3``, so they start without loading SQLAlchemy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TypeVar

from robota_teach.app.projections import MemoryProjections, MemoryReader
from robota_teach.storage.reading import EventReader, open_sqlite_reader

if TYPE_CHECKING:
    from robota_teach.storage.store import EventStore

R = TypeVar("R", bound=MemoryReader)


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
    return _attached(store, MemoryProjections) or MemoryProjections(store).attach()


def memory_reader(store: EventReader) -> MemoryReader:
    """The projections attached to ``store`` if it has them, else a reader of its memories."""
    return _attached(store, MemoryReader) or MemoryReader(store)


def _attached(store: EventReader, kind: type[R]) -> R | None:
    """The ``kind`` whose method listens to ``store``'s appends, if one does."""
    for listener in store.listeners:
        owner = getattr(listener, "__self__", None)
        if isinstance(owner, kind):
            return owner
    return None
