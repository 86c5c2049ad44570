"""Opening the store the way every command needs it: with the memory projections attached."""

from __future__ import annotations

from robota_teach.app.projections import MemoryProjections
from robota_teach.storage.store import EventStore


def open_store(target: str, create: bool = True) -> EventStore:
    store = EventStore.open(target, create=create)
    MemoryProjections(store).attach()
    return store


def projections_of(store: EventStore) -> MemoryProjections:
    """The projections attached to ``store`` (attaching them if it was opened bare)."""
    for listener in store.listeners:
        owner = getattr(listener, "__self__", None)
        if isinstance(owner, MemoryProjections):
            return owner
    return MemoryProjections(store).attach()
