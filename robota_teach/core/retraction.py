"""Forgetting a bad demonstration without rewriting the log.

``EventsRetracted`` marks a range of its session's own earlier events, by stream version, as left
out of the session's memory; ``RetractionRestored`` undoes one retraction, named by the version
of its ``EventsRetracted``. The events themselves stay in the log. Versions belong to the
session, so a retraction means the same thing after an export and an import into another
database, where every event gets a new global position.

Schema 1 of both events named global positions instead. Such events are still honoured where
they were written (:class:`Retractions` compares them with positions), but positions mean
nothing in another database, so an import refuses them (:func:`check_stream`).

A retraction only ever covers events *before* it: even a malformed range cannot leave later
teaching out of the memory.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from robota_teach.core.errors import ValidationError
from robota_teach.core.events import DomainEvent, JSONDict, StoredEvent, event_type, upcaster


@event_type("EventsRetracted", version=2, kinds=("teaching",))
@dataclass(frozen=True)
class EventsRetracted(DomainEvent):
    """The session's events with ``from_version <= version <= to_version`` are left out.

    ``undo`` marks a retraction appended by ``undo`` (so ``redo`` can find it). ``positions``
    is set only on schema-1 events, whose range was global positions.
    """

    from_version: int | None
    to_version: int | None
    reason: str = ""
    undo: bool = False
    positions: tuple[int, int] | None = None

    def to_payload(self) -> JSONDict:
        payload = super().to_payload()
        if self.positions is None:
            del payload["positions"]
        return payload


@event_type("RetractionRestored", version=2, kinds=("teaching",))
@dataclass(frozen=True)
class RetractionRestored(DomainEvent):
    """The retraction at stream version ``retraction_version`` no longer counts.

    ``retraction_position`` is set only on schema-1 events, which named it by global position.
    """

    retraction_version: int | None
    retraction_position: int | None = None

    def to_payload(self) -> JSONDict:
        payload = super().to_payload()
        if self.retraction_position is None:
            del payload["retraction_position"]
        return payload


@upcaster("EventsRetracted", from_version=1)
def _retracted_v1(payload: JSONDict) -> JSONDict:
    return {"from_version": None, "to_version": None, "reason": payload.get("reason", ""),
            "positions": [payload["from_position"], payload["to_position"]]}


@upcaster("RetractionRestored", from_version=1)
def _restored_v1(payload: JSONDict) -> JSONDict:
    return {"retraction_version": None, "retraction_position": payload["retraction_position"]}


BOOKKEEPING = (EventsRetracted, RetractionRestored)
BOOKKEEPING_TYPES = frozenset(cls.event_type for cls in BOOKKEEPING)


@dataclass(frozen=True)
class Retraction:
    """One retraction in force: it leaves out ``first..last`` (versions, or positions when
    ``by_position``), already clipped to the events before it."""

    version: int
    position: int
    first: int
    last: int
    by_position: bool
    undo: bool
    reason: str

    def covers(self, stored: StoredEvent) -> bool:
        """Whether this retraction leaves ``stored`` (an event of its stream) out."""
        key = stored.position if self.by_position else stored.version
        return self.first <= key <= self.last


class Retractions:
    """The retractions in force after some events of one stream, and what they leave out.

    Built from the stream's events in order; only the bookkeeping events matter, so a caller
    that streams a long session can build it from ``EventsRetracted`` and
    ``RetractionRestored`` events alone (in position order) and then test events one by one.
    """

    def __init__(self) -> None:
        self.active: dict[int, Retraction] = {}  # by the retraction's version
        self._version_of: dict[int, int] = {}  # retraction position -> version
        self._ranges: tuple[list[int], list[int]] | None = None
        self._legacy: tuple[list[int], list[int]] | None = None

    @classmethod
    def of(cls, events: Iterable[StoredEvent]) -> Retractions:
        retractions = cls()
        for stored in events:
            retractions.add(stored)
        return retractions

    def add(self, stored: StoredEvent) -> None:
        """Take one more event of the stream into account (others than bookkeeping: no-op)."""
        event = stored.event
        if isinstance(event, EventsRetracted):
            self._version_of[stored.position] = stored.version
            self.active[stored.version] = _in_force(stored, event)
        elif isinstance(event, RetractionRestored):
            target = event.retraction_version
            if target is None and event.retraction_position is not None:
                target = self._version_of.get(event.retraction_position)
            if target is not None:
                self.active.pop(target, None)
        else:
            return
        self._ranges = self._legacy = None

    def covers(self, stored: StoredEvent) -> bool:
        """Whether ``stored`` (an event of this stream) is left out of the memory."""
        return self.covers_at(stored.version, stored.position)

    def covers_at(self, version: int, position: int) -> bool:
        """Whether the stream's event at ``version`` (global ``position``) is left out."""
        if self._ranges is None or self._legacy is None:
            self._ranges = _merged(r for r in self.active.values() if not r.by_position)
            self._legacy = _merged(r for r in self.active.values() if r.by_position)
        return _inside(self._ranges, version) or _inside(self._legacy, position)

    def kept(self, stored: StoredEvent) -> bool:
        """Whether a projection folds ``stored``: not bookkeeping and not retracted."""
        return not isinstance(stored.event, BOOKKEEPING) and not self.covers(stored)

    def undone(self) -> list[Retraction]:
        """The retractions made by ``undo`` still in force, oldest first."""
        return sorted((r for r in self.active.values() if r.undo), key=lambda r: r.version)


def changed_ranges(marks: Sequence[StoredEvent], after: int) -> list[Retraction]:
    """The ranges whose events the retractions and restores after position ``after`` changed
    the counting of. ``marks``: a stream's retractions and restores, in order (a restore's
    range is the one of the retraction it takes back). Events before every range count as they
    did at ``after``, so a fold saved there still holds for them."""
    made: dict[tuple[bool, int], Retraction] = {}  # by (legacy, version or position)
    ranges = []
    for stored in marks:
        event = stored.event
        if isinstance(event, EventsRetracted):
            retraction = _in_force(stored, event)
            made[(False, stored.version)] = made[(True, stored.position)] = retraction
        elif isinstance(event, RetractionRestored):
            key = ((False, event.retraction_version) if event.retraction_version is not None
                   else (True, event.retraction_position or 0))
            found = made.get(key)
            if found is None:
                continue
            retraction = found
        else:
            continue
        if stored.position > after and retraction.first <= retraction.last:
            ranges.append(retraction)
    return ranges


def _in_force(stored: StoredEvent, event: EventsRetracted) -> Retraction:
    if event.positions is not None:
        lo, hi = event.positions
        return Retraction(stored.version, stored.position, lo, min(hi, stored.position - 1),
                          True, event.undo, event.reason)
    lo, hi = event.from_version or 0, event.to_version or -1
    return Retraction(stored.version, stored.position, lo, min(hi, stored.version - 1),
                      False, event.undo, event.reason)


def _merged(ranges: Iterable[Retraction]) -> tuple[list[int], list[int]]:
    """Disjoint sorted intervals covering the ranges: (starts, ends)."""
    starts: list[int] = []
    ends: list[int] = []
    for r in sorted((r for r in ranges if r.first <= r.last), key=lambda r: r.first):
        if ends and r.first <= ends[-1] + 1:
            ends[-1] = max(ends[-1], r.last)
        else:
            starts.append(r.first)
            ends.append(r.last)
    return starts, ends


def _inside(intervals: tuple[list[int], list[int]], key: int) -> bool:
    starts, ends = intervals
    k = bisect_right(starts, key) - 1
    return k >= 0 and key <= ends[k]


def active_retractions(events: Iterable[StoredEvent]) -> dict[int, Retraction]:
    """Retractions in force after ``events``, by the stream version of each."""
    return dict(Retractions.of(events).active)


def effective_events(events: Sequence[StoredEvent]) -> list[StoredEvent]:
    """The events a projection folds: all but the retracted ones and the bookkeeping."""
    retractions = Retractions.of(events)
    return [e for e in events if retractions.kept(e)]


# ---- validation ---------------------------------------------------------------------------

def versions_between(events: Sequence[StoredEvent], from_position: int,
                     to_position: int) -> list[StoredEvent]:
    """Check a retraction given by global positions (as ``events list`` prints them) and
    return the session's events it names.

    Refused: a reversed range, one reaching past the session's last event (it would swallow
    teaching still to come), one naming none of the session's events, the session's start,
    a retraction or restore, or only events already left out.
    """
    if from_position < 1:
        raise ValidationError(f"positions start at 1, not {from_position}")
    if from_position > to_position:
        raise ValidationError(f"--from {from_position} is after --to {to_position}")
    last = events[-1].position if events else 0
    if to_position > last:
        raise ValidationError(
            f"--to {to_position} is beyond the end of the session (its last event is at "
            f"position {last}); a retraction covers only events already taught"
        )
    inside = [e for e in events if from_position <= e.position <= to_position]
    if not inside:
        raise ValidationError(
            f"the session has no events between positions {from_position} and {to_position}"
        )
    check_range(events, inside)
    return inside


def check_range(events: Sequence[StoredEvent], inside: Sequence[StoredEvent]) -> None:
    """Refuse retracting ``inside`` (contiguous events of ``events``) for what it contains."""
    if any(e.version == 1 for e in inside):
        raise ValidationError("the session's first event (its start) cannot be retracted")
    if any(isinstance(e.event, BOOKKEEPING) for e in inside):
        raise ValidationError("a retraction range cannot contain retract or restore events")
    retractions = Retractions.of(events)
    if all(retractions.covers(e) for e in inside):
        raise ValidationError(
            f"positions {inside[0].position}..{inside[-1].position} are already left out"
        )


def retraction_for(inside: Sequence[StoredEvent], reason: str = "",
                   undo: bool = False) -> EventsRetracted:
    """The event retracting ``inside`` (contiguous events of one stream, in order)."""
    return EventsRetracted(inside[0].version, inside[-1].version, reason, undo)


def retraction_at(events: Sequence[StoredEvent], retraction_position: int) -> StoredEvent:
    """The retraction in force at global position ``retraction_position`` (for ``restore``)."""
    active = Retractions.of(events).active
    found = [e for e in events if e.position == retraction_position]
    if not found or found[0].version not in active:
        in_force = ", ".join(str(r.position) for r in active.values()) or "none"
        raise ValidationError(
            f"no retraction in force at position {retraction_position} (in force: {in_force})"
        )
    return found[0]


def check_stream(events: Iterable[tuple[int, DomainEvent]],
                 where: Callable[[int], str] = "version {}".format, stored: bool = False) -> None:
    """Check every retraction and restore of a whole stream, given as (version, event) in order.

    For a stream about to be imported: each retraction must name earlier events of the stream
    by version (not its start, no retraction or restore, nothing at or after itself), and each
    restore a retraction in force. The message starts with ``where(version)`` of the offender.
    ``stored``: a stream checked in the database it was written in, where schema-1 events
    (naming global positions) are honoured as written.
    """
    bookkeeping: set[int] = set()
    active: set[int] = set()
    for version, event in events:
        if isinstance(event, EventsRetracted):
            legacy = stored and event.positions is not None
            problem = None if legacy else _retraction_problem(version, event, bookkeeping)
            active.add(version)
        elif isinstance(event, RetractionRestored):
            legacy = stored and event.retraction_version is None
            problem = None if legacy else _restore_problem(event, active)
            active.discard(event.retraction_version or 0)
        else:
            continue
        if problem:
            raise ValidationError(f"{where(version)}: {problem}")
        bookkeeping.add(version)


_MOVED = "names global positions of the database it was written in (schema 1), which mean " \
    "nothing in another"


def _retraction_problem(version: int, event: EventsRetracted, bookkeeping: set[int]
                        ) -> str | None:
    lo, hi = event.from_version, event.to_version
    if lo is None or hi is None:
        return f"this EventsRetracted {_MOVED}"
    if lo > hi:
        return f"retraction from version {lo} is after its end {hi}"
    if lo < 2:
        return "the session's start (version 1) cannot be retracted"
    if hi >= version:
        return f"retraction reaches version {hi}, beyond the events before it"
    inside = sorted(v for v in bookkeeping if lo <= v <= hi)
    if inside:
        return f"retraction range contains the retract or restore event at version {inside[0]}"
    return None


def _restore_problem(event: RetractionRestored, active: set[int]) -> str | None:
    target = event.retraction_version
    if target is None:
        return f"this RetractionRestored {_MOVED}"
    if target not in active:
        return f"restores version {target}, which is no retraction in force"
    return None


def describe(retraction: Retraction) -> dict[str, Any]:
    """A retraction in force as commands print it."""
    unit = "positions" if retraction.by_position else "versions"
    return {"position": retraction.position, "version": retraction.version, unit:
            [retraction.first, retraction.last], "undo": retraction.undo,
            "reason": retraction.reason}
