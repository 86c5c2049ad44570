"""Episodes and acts of a teaching session, by number: list, drop, restore, undo, redo.

Drops, restores, undos and redos go through the same events as ``retract`` and ``restore``
(``EventsRetracted``, ``RetractionRestored``), appended in one batch at the stream's version,
so the memory projection follows in the same transaction and the log is never rewritten. See
``core.episodes`` for what an episode and an act are, per robot.

Every function takes the store and the session name, so a command-line command and a live,
in-process teaching session call the same code. A live session passes its own ``append``
(e.g. ``live.append_bookkeeping``), so its memory sees the retraction at once; without one,
the events are appended to the store directly (a live session then catches up with
``live.sync()``). Each returns an :class:`Edit`: what was done, and the stored events.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.app.projections import adapter_for
from robota_teach.core import editing
from robota_teach.core.episodes import episodes_of
from robota_teach.core.errors import RobotaTeachError, ValidationError
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent
from robota_teach.core.session import SessionStarted
from robota_teach.storage.store import EventStore

Append = Callable[[Sequence[DomainEvent]], list[StoredEvent]]


@dataclass(frozen=True)
class Edit:
    """The outcome of a drop, restore, undo or redo."""

    session: str
    action: str
    appended: list[StoredEvent]
    report: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"session": self.session, "action": self.action, **self.report,
                "appended": [{"position": e.position, "version": e.version,
                              "type": e.event_type} for e in self.appended]}


def teaching_stream(store: EventStore, session: str) -> list[StoredEvent]:
    """Every event of a teaching session, in order (a recorded run has no episodes)."""
    info = store.get_session(session)
    if info.kind != "teaching":
        raise ValidationError(f"session {session!r} is a recorded {info.kind}; episodes belong "
                              "to teaching sessions")
    return store.read_stream(session)


def list_episodes(store: EventStore, session: str) -> dict[str, Any]:
    stream = teaching_stream(store, session)
    found = episodes_of(stream)
    robot = store.get_session(session).robot
    return {"session": session, "robot": robot, "count": len(found),
            "dropped": sum(1 for e in found if e.retracted == "yes"),
            "episodes": [e.to_dict() for e in found]}


def drop(store: EventStore, session: str, numbers: Iterable[int], reason: str = "",
         append: Append | None = None) -> Edit:
    """Leave episodes out of the session's memory (refused: unknown, in progress, dropped)."""
    stream = teaching_stream(store, session)
    chosen, events = editing.plan_drop(stream, numbers, session, reason)
    doing = f"dropping {editing.episodes_named(chosen)}"
    stored = _append(store, session, stream, events, append, doing)
    return Edit(session, "drop", stored, {"episodes": [e.number for e in chosen],
                                          "summaries": [e.summary for e in chosen]})


def restore(store: EventStore, session: str, numbers: Iterable[int],
            append: Append | None = None) -> Edit:
    """Bring dropped episodes back (refused: unknown, not dropped, shares a retraction)."""
    stream = teaching_stream(store, session)
    chosen, events = editing.plan_restore(stream, numbers, session)
    doing = f"restoring {editing.episodes_named(chosen)}"
    stored = _append(store, session, stream, events, append, doing)
    return Edit(session, "restore", stored, {"episodes": [e.number for e in chosen],
                                             "summaries": [e.summary for e in chosen]})


def undo(store: EventStore, session: str, append: Append | None = None) -> Edit:
    """Retract the last act that still counts; refused once back at the session's start."""
    stream = teaching_stream(store, session)
    act, event = editing.plan_undo(stream, session)
    stored = _append(store, session, stream, [event], append, f"undoing {act.description}")
    return Edit(session, "undo", stored, {"act": act.to_dict()})


def redo(store: EventStore, session: str, append: Append | None = None) -> Edit:
    """Restore the latest undo, while no act has been taught since."""
    stream = teaching_stream(store, session)
    retraction, event = editing.plan_redo(stream, session)
    act = retraction.reason.removeprefix("undo ")
    stored = _append(store, session, stream, [event], append, f"redoing {act}")
    return Edit(session, "redo", stored, {"act": act,
                                          "retraction_position": retraction.position})


def _append(store: EventStore, session: str, stream: list[StoredEvent],
            events: Sequence[DomainEvent], append: Append | None, doing: str
            ) -> list[StoredEvent]:
    """Append the edit's events in one batch, refused whole when its result does not fold.

    The memory projection folds the edit inside the append's transaction, before anything
    commits (from the latest checkpoint the edit leaves as it was, so undoing the last act of a
    long session stays cheap): an edit whose result is no valid session is rolled back there.
    Only then is the whole session folded again, to name the act that fails and why.
    """
    projections_of(store)  # attached, so the append folds the edit before it commits
    try:
        return _store(store, session, stream, events, append)
    except (RobotaTeachError, ValueError):
        started = stream[0].event
        assert isinstance(started, SessionStarted)
        editing.check_folds(stream, events, adapter_for(started.robot), doing)
        raise


def _store(store: EventStore, session: str, stream: list[StoredEvent],
           events: Sequence[DomainEvent], append: Append | None) -> list[StoredEvent]:
    if append is not None:
        return append(events)
    tick = stream[-1].tick
    return store.append(session, [NewEvent(e, tick) for e in events], stream[-1].version)
