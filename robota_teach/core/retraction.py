"""Forgetting a bad demonstration without rewriting the log.

``EventsRetracted`` marks a range of a session's own events (by global position) as left out of
its projections; ``RetractionRestored`` undoes one retraction, named by the position of its
``EventsRetracted`` event. The events themselves stay in the log.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from robota_teach.core.errors import ValidationError
from robota_teach.core.events import DomainEvent, StoredEvent, event_type


@event_type("EventsRetracted", version=1)
@dataclass(frozen=True)
class EventsRetracted(DomainEvent):
    from_position: int
    to_position: int
    reason: str = ""


@event_type("RetractionRestored", version=1)
@dataclass(frozen=True)
class RetractionRestored(DomainEvent):
    retraction_position: int


BOOKKEEPING = (EventsRetracted, RetractionRestored)


def active_retractions(events: Iterable[StoredEvent]) -> dict[int, tuple[int, int]]:
    """Retractions in force after ``events``: retraction position -> (from, to)."""
    active: dict[int, tuple[int, int]] = {}
    for stored in events:
        event = stored.event
        if isinstance(event, EventsRetracted):
            active[stored.position] = (event.from_position, event.to_position)
        elif isinstance(event, RetractionRestored):
            active.pop(event.retraction_position, None)
    return active


def effective_events(events: Sequence[StoredEvent]) -> list[StoredEvent]:
    """The events a projection folds: all but the retracted ones and the bookkeeping."""
    ranges = list(active_retractions(events).values())
    return [
        e for e in events
        if not isinstance(e.event, BOOKKEEPING)
        and not any(lo <= e.position <= hi for lo, hi in ranges)
    ]


def check_retraction(events: Sequence[StoredEvent], from_position: int, to_position: int) -> None:
    """Refuse a retraction that names no events of the session or touches its start."""
    if from_position > to_position:
        raise ValidationError(f"--from {from_position} is after --to {to_position}")
    inside = [e for e in events if from_position <= e.position <= to_position]
    if not inside:
        raise ValidationError(
            f"the session has no events between positions {from_position} and {to_position}"
        )
    if any(e.version == 1 for e in inside):
        raise ValidationError("the session's first event (its start) cannot be retracted")
    if any(isinstance(e.event, BOOKKEEPING) for e in inside):
        raise ValidationError("a retraction range cannot contain retract or restore events")


def check_restore(events: Sequence[StoredEvent], retraction_position: int) -> None:
    if retraction_position not in active_retractions(events):
        active = ", ".join(str(p) for p in active_retractions(events)) or "none"
        raise ValidationError(
            f"no retraction in force at position {retraction_position} (in force: {active})"
        )
