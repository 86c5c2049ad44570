"""Rebuilding projections and retracting demonstrations."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.core.errors import NotFoundError
from robota_teach.core.events import NewEvent
from robota_teach.core.retraction import (
    RetractionRestored,
    retraction_at,
    retraction_for,
    versions_between,
)
from robota_teach.storage.store import EventStore

Progress = Callable[[str, int, int], None]


def rebuild(store: EventStore, session: str | None, progress: Progress | None = None) -> list[str]:
    """Rebuild one session's memory (or every teaching session's) from its events."""
    memory = projections_of(store)
    if session is not None:
        names = [store.get_session(session).name]
    else:
        names = [s.name for s in store.list_sessions("teaching") if memory.adapter(s.robot)]
    for name in names:
        step = None if progress is None else _stage(progress, name)
        memory.rebuild(name, step)
    return names


def retract(store: EventStore, session: str, from_position: int, to_position: int,
            reason: str = "") -> dict[str, Any]:
    """Leave a range of the session's events out of its memory, by appending a retraction.

    The range is given by global positions (as ``events list`` prints them) and stored as the
    session's own stream versions; it may not reach past the session's last event.
    """
    _teaching(store, session)
    events = store.read_stream(session)
    inside = versions_between(events, from_position, to_position)
    retraction = NewEvent(retraction_for(inside, reason), events[-1].tick)
    (stored,) = store.append(session, [retraction], events[-1].version)
    return {"session": session, "retraction_position": stored.position,
            "events_left_out": len(inside), "from": inside[0].position,
            "to": inside[-1].position,
            "versions": [inside[0].version, inside[-1].version]}


def restore(store: EventStore, session: str, retraction_position: int) -> dict[str, Any]:
    """Undo a retraction: the events it named count again."""
    _teaching(store, session)
    events = store.read_stream(session)
    target = retraction_at(events, retraction_position)
    restored = NewEvent(RetractionRestored(target.version), events[-1].tick)
    (stored,) = store.append(session, [restored], events[-1].version)
    return {"session": session, "restored": retraction_position, "position": stored.position}


def _teaching(store: EventStore, session: str) -> None:
    info = store.get_session(session)
    if info.kind != "teaching":
        raise NotFoundError(f"session {session!r} is a {info.kind}; only teaching is retracted")


def _stage(progress: Progress, name: str) -> Callable[[int, int], None]:
    def report(done: int, total: int) -> None:
        progress(name, done, total)

    return report
