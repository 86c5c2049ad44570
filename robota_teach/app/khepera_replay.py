"""Regenerating a Khepera session: its teaching commands, re-executed in a fresh simulator.

The commands are read from the stored events (start and stop learning, each moulded action, each
goal mark, negative example, scaffold change and intermediate-mode execution); the states,
executed primitives and ticks are what the fresh simulator produces for them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

from robota_teach.app.khepera_world import TeachingSession
from robota_teach.core.events import NewEvent, StoredEvent
from robota_teach.core.khepera.events import (
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.knn.events import MemoryTableImported
from robota_teach.core.retraction import BOOKKEEPING

Progress = Callable[[str, int, int], None]
Observer = Callable[[StoredEvent, Callable[[], dict[str, Any]]], None]
PASSIVE = (MemoryTableImported, *BOOKKEEPING)
"""Events that are not teaching commands: a session of only these has nothing to re-execute."""
POSED = (PrimitiveMoulded, NegativeExampleMarked, GoalMarked, CompetenceExecuted)


def regenerate(stored: Sequence[StoredEvent], progress: Progress | None = None,
               observe: Observer | None = None) -> list[NewEvent]:
    """The events re-issuing the stored commands produces; ``observe(item, world_state)`` is
    called after each stored event (to compare world checkpoints)."""
    if "world" not in stored[0].event.settings and all(  # type: ignore[attr-defined]
            isinstance(item.event, PASSIVE) for item in stored[1:]):
        return [NewEvent(item.event, item.tick) for item in stored]  # imported tables only
    session = TeachingSession(stored[:1])
    regenerated = [NewEvent(stored[0].event, stored[0].tick)]
    if observe is not None:
        observe(stored[0], session.sim.to_state)
    for n, item in enumerate(stored[1:], start=2):
        before = len(session.new_events)
        if isinstance(item.event, BOOKKEEPING):  # which earlier events count has changed
            if n == len(stored) or not isinstance(stored[n].event, BOOKKEEPING):
                session.refold(stored[:n])  # once a run (one drop: retractions valid together)
        else:
            _reissue(session, item)
        produced = _as_recorded(session.new_events[before:], item)
        regenerated.extend(produced if produced else [NewEvent(item.event, item.tick)])
        if observe is not None:
            observe(item, session.sim.to_state)
        if progress is not None and n % 200 == 0:
            progress("replaying", n, len(stored))
    return regenerated


def _as_recorded(produced: list[NewEvent], item: StoredEvent) -> list[NewEvent]:
    """A teaching step stored before poses were recorded regenerates without its pose, so old
    sessions still replay to themselves byte for byte."""
    if not isinstance(item.event, POSED) or item.event.pose is not None:
        return produced
    return [NewEvent(replace(e.event, pose=None), e.tick) if isinstance(e.event, POSED) else e
            for e in produced]


def _reissue(session: TeachingSession, item: StoredEvent) -> None:
    """Issue the command that produced ``item``; events that are not commands pass through."""
    ev = item.event
    if isinstance(ev, LearningStarted):
        session.start(ev.level, ev.label)
    elif isinstance(ev, LearningStopped):
        session.stop()
    elif isinstance(ev, PrimitiveMoulded):
        session.mould(ev.action, ev.continuous)
    elif isinstance(ev, GoalMarked):
        session.goal()
    elif isinstance(ev, NegativeExampleMarked):
        session.negative(ev.rejected, ev.action, ev.continuous)
    elif isinstance(ev, ScaffoldChanged):
        session.scaffold(ev.change, **dict(ev.details))
    elif isinstance(ev, CompetenceExecuted):
        session.execute(ev.action, ev.continuous,
                        stop_after=len(ev.executed) if ev.stopped else None)
    else:
        session.hierarchy.apply(item)  # imports: not commands
