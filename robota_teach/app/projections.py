"""Each teaching session's learned memory as a live, checkpointed projection of its events.

The projection of session ``S`` is named ``memory:S``. On every append to ``S`` the new events
are folded into the in-memory state, and in the same transaction the tracked position is
advanced (``rt_projections``). Every so often the whole state is written as a checkpoint
(``rt_checkpoints``), so the state at any position is the nearest checkpoint plus a fold of the
events after it. Checkpoints are taken when at least ``max(CHECKPOINT_MIN, events / 4)`` events
came since the last one: their total cost stays linear in the session's length while early
positions, which time travel visits most, stay densely covered.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from robota_teach.core.errors import DATA_ERRORS, NotFoundError, ValidationError
from robota_teach.core.events import StoredEvent, canonical_json
from robota_teach.core.projection import FoldAdapter, first_difference, fold
from robota_teach.core.retraction import (
    BOOKKEEPING,
    BOOKKEEPING_TYPES,
    Retraction,
    Retractions,
    changed_ranges,
)
from robota_teach.core.session import SessionStarted
from robota_teach.storage.reading import EventReader

if TYPE_CHECKING:
    from sqlalchemy import Connection

    from robota_teach.storage.store import EventStore

CHECKPOINT_MIN = 256
MARKS = BOOKKEEPING_TYPES
Progress = Callable[[int, int], None]


def adapter_for(robot: str) -> FoldAdapter | None:
    """The memory fold of ``robot``'s sessions, if that robot has one."""
    from robota_teach.app.robots import ROBOTS

    support = ROBOTS.get(robot) if isinstance(robot, str) else None
    return None if support is None else support.memory_adapter()


def projection_name(session: str) -> str:
    return f"memory:{session}"


@dataclass
class LiveMemory:
    state: Any
    position: int
    events: int
    since_checkpoint: int


class MemoryReader:
    """Each teaching session's memory at any position, read from checkpoints and events."""

    def __init__(
        self, store: EventReader, adapters: dict[str, FoldAdapter] | None = None
    ) -> None:
        self.store = store
        self._adapters = adapters
        self._robots: dict[str, tuple[str, str]] = {}

    def adapter(self, robot: str) -> FoldAdapter | None:
        if self._adapters is not None:
            return self._adapters.get(robot)
        return adapter_for(robot)

    def _load(self, adapter: FoldAdapter, stream: str, upto: int,
              new: Sequence[StoredEvent] = ()) -> LiveMemory:
        """The memory after every event of ``stream`` up to position ``upto``, then ``new``
        (events being appended, not committed yet), with every retraction among them in force.

        Folded from the latest checkpoint that the retractions and restores after it leave as
        it was: each changes which events count from the first one it reaches on, so undoing
        the last act refolds from the checkpoint before that act, not the whole session. From
        scratch when there is no such checkpoint (or it is damaged: ``check`` says so).
        """
        name = projection_name(stream)
        marks = sorted([*self._marks(stream, upto), *(e for e in new if e.event_type in MARKS)],
                       key=lambda e: e.position)
        checkpoint = self.store.nearest_checkpoint(name, at=upto)
        while checkpoint is not None:
            reach = self._reach(stream, changed_ranges(marks, after=checkpoint[0]))
            if reach > checkpoint[0]:
                break
            checkpoint = self.store.nearest_checkpoint(name, at=reach - 1)
        loaded = None if checkpoint is None else _read_checkpoint(adapter, checkpoint[1])
        state, count, after = adapter.start(), 0, 0
        if loaded is not None and checkpoint is not None:
            (state, count), after = loaded, checkpoint[0]
        tail = [*self.store.read_all(stream=stream, after=after, until=upto), *new]
        retractions = Retractions.of(marks)
        for event in tail:
            if retractions.kept(event):
                state = adapter.apply(state, event)
        return LiveMemory(state, max(after, _last(tail)), count + len(tail), len(tail))

    def _marks(self, stream: str, upto: int) -> list[StoredEvent]:
        """The stream's retractions and restores up to position ``upto``."""
        return [e for name in sorted(MARKS)
                for e in self.store.read_all(stream=stream, event_type=name, until=upto)]

    def _reach(self, stream: str, ranges: list[Retraction]) -> int:
        """The position of the first event any of ``ranges`` reaches (a huge number for
        none)."""
        reach = sys.maxsize
        for r in ranges:
            if r.by_position:
                reach = min(reach, r.first)
                continue
            first = self.store.read_all(stream=stream, after_version=r.first - 1,
                                        until_version=r.first, limit=1)
            reach = min(reach, next((e.position for e in first), reach))
        return reach

    def state_at(self, session: str, position: int | None = None,
                 include_retracted: bool = False) -> tuple[Any, int]:
        """The session's memory at a global position (default: now), and that position.

        ``include_retracted``: as if no retraction had been made (a full fold, no checkpoint).
        """
        adapter = self._teaching_adapter(session)
        upto = self.store.head_position() if position is None else position
        if upto < 0:
            raise ValidationError(f"--at must be a position (>= 0), not {upto}")
        if include_retracted:
            events = list(self.store.read_all(stream=session, until=upto))
            return fold(adapter, events, include_retracted=True), upto
        live = self._load(adapter, session, upto)
        return live.state, upto

    def _teaching_adapter(self, session: str) -> FoldAdapter:
        if session not in self._robots:
            info = self.store.get_session(session)
            self._robots[session] = (info.robot, info.kind)
        robot, kind = self._robots[session]
        adapter = self.adapter(robot)
        if kind != "teaching" or adapter is None:
            raise NotFoundError(f"session {session!r} is a {kind} and has no memory")
        return adapter


class MemoryProjections(MemoryReader):
    """Keeps every teaching session's memory up to date as events are appended."""

    store: EventStore

    def __init__(
        self, store: EventStore, adapters: dict[str, FoldAdapter] | None = None
    ) -> None:
        super().__init__(store, adapters)
        self._live: dict[str, LiveMemory] = {}
        self._seen_checkpoints: set[tuple[str, int]] = set()
        self._prefolded: dict[str, Any] = {}

    def attach(self) -> MemoryProjections:
        self.store.listeners.append(self.on_append)
        return self

    # ---- the write path ------------------------------------------------------------------

    def on_append(self, conn: Connection, stream: str, stored: list[StoredEvent]) -> None:
        adapter = self._adapter(stream, stored)
        if adapter is None:
            return
        name = projection_name(stream)
        saved = self.store.load_projection_in(conn, name)
        tracked, last_checkpoint = _tracking(saved)
        live = self._live.pop(stream, None)  # re-inserted only if everything below succeeds
        if any(isinstance(e.event, BOOKKEEPING) for e in stored):  # which events count changed
            live = self._load(adapter, stream, stored[0].position - 1, stored)
        else:
            if live is None or live.position != tracked:
                live = self._load(adapter, stream, stored[0].position - 1)
            if self._prefolded.get(stream) is not live.state:
                for event in stored:
                    live.state = adapter.apply(live.state, event)
            live.position = stored[-1].position
            live.events += len(stored)
            live.since_checkpoint += len(stored)
        if last_checkpoint is not None and not self._has_checkpoint(name, last_checkpoint):
            last_checkpoint = None  # the row named a checkpoint that is not there
        checkpoint = self._maybe_checkpoint(conn, adapter, name, live, last_checkpoint)
        self.store.save_projection(
            conn, name, live.position, canonical_json({"checkpoint": checkpoint})
        )
        self._live[stream] = live

    def _maybe_checkpoint(
        self, conn: Connection, adapter: FoldAdapter, name: str, live: LiveMemory,
        last: int | None,
    ) -> int:
        if last is not None and live.since_checkpoint < max(CHECKPOINT_MIN, live.events // 4):
            return last
        state = canonical_json({"events": live.events, "state": adapter.dump(live.state)})
        self.store.save_checkpoint(conn, name, live.position, state)
        live.since_checkpoint = 0
        return live.position

    def _has_checkpoint(self, name: str, position: int) -> bool:
        """Whether the checkpoint a projection row names exists (looked up once a process)."""
        if (name, position) in self._seen_checkpoints:
            return True
        found = self.store.nearest_checkpoint(name, at=position)
        if found is not None and found[0] == position:
            self._seen_checkpoints.add((name, position))
            return True
        return False

    def _adapter(self, stream: str, stored: list[StoredEvent]) -> FoldAdapter | None:
        if stream not in self._robots:
            first = stored[0].event
            if stored[0].version == 1 and isinstance(first, SessionStarted):
                self._robots[stream] = (first.robot, first.kind)
            else:
                info = self.store.get_session(stream)
                self._robots[stream] = (info.robot, info.kind)
        robot, kind = self._robots[stream]
        return self.adapter(robot) if kind == "teaching" else None

    # ---- a writer that folds for itself (app.live) ----------------------------------------

    def note_session(self, name: str, robot: str, kind: str) -> None:
        """Tell the projections what a session is (saves looking its row up again)."""
        self._robots.setdefault(name, (robot, kind))

    def live_state(self, session: str, last: int | None = None) -> Any:
        """The teaching session's memory after its last event (at position ``last`` when
        given), kept here for the next append.

        The object is the projection's own: a caller that folds its new events into it before
        appending says so with :meth:`prefolded`, and must :meth:`forget` the session if it
        changed the object without appending.
        """
        live = self._live.get(session)
        if live is None or (last is not None and live.position != last):
            adapter = self._teaching_adapter(session)
            upto = self.store.head_position() if last is None else last
            live = self._live[session] = self._load(adapter, session, upto)
        return live.state

    @contextmanager
    def prefolded(self, session: str, state: Any) -> Iterator[None]:
        """Appends to ``session`` inside this block carry events already folded into ``state``
        (the object :meth:`live_state` gave): the projection then only tracks and checkpoints
        them. Had the projection dropped that object meanwhile, it folds as usual."""
        self._prefolded[session] = state
        try:
            yield
        finally:
            self._prefolded.pop(session, None)

    def forget(self, session: str) -> None:
        """Drop the in-memory state of ``session``; the next use reloads it from the store."""
        self._live.pop(session, None)

    def rebuild(self, session: str, progress: Progress | None = None) -> Any:
        """Fold the session from scratch and store the result as its projection."""
        adapter = self._teaching_adapter(session)
        name = projection_name(session)
        with self.store.transaction() as conn:
            events = list(self.store.read_all(stream=session))
            state = fold(adapter, events, progress)
            self.store.clear_projection(conn, name)
            live = LiveMemory(state, _last(events), len(events), len(events))
            checkpoint = self._maybe_checkpoint(conn, adapter, name, live, None)
            self.store.save_projection(
                conn, name, live.position, canonical_json({"checkpoint": checkpoint})
            )
        self._live[session] = live
        return state

    def difference_from_rebuild(self, session: str) -> str | None:
        """Where the stored projection differs from a fresh rebuild (None when equal)."""
        adapter = self._teaching_adapter(session)
        tracked = self.store.load_projection(projection_name(session))
        events = list(self.store.read_all(stream=session))
        if tracked is None:
            return "no stored projection (run `robota-teach rebuild`)"
        if tracked[0] != _last(events):
            return f"tracked position {tracked[0]} but the session's last event is {_last(events)}"
        stored = adapter.dump(self._load(adapter, session, tracked[0]).state)
        fresh = adapter.dump(fold(adapter, events))
        where = first_difference(stored, fresh)
        return None if where is None else f"state differs from a rebuild at {where}"


def _tracking(saved: tuple[int, str] | None) -> tuple[int | None, int | None]:
    """The tracked position and last checkpoint position of a stored projection row.

    A damaged row counts as no row: the memory is folded again and the row written anew.
    """
    if saved is None:
        return None, None
    try:
        checkpoint = json.loads(saved[1])["checkpoint"]
    except DATA_ERRORS:
        return None, None
    if checkpoint is not None and checkpoint.__class__ is not int:
        return None, None
    return saved[0], checkpoint


def _read_checkpoint(adapter: FoldAdapter, text: str) -> tuple[Any, int] | None:
    """A checkpoint's (state, event count), or None when it is damaged."""
    try:
        saved = json.loads(text)
        return adapter.load(saved["state"]), int(saved["events"])
    except DATA_ERRORS:
        return None


def _last(events: list[StoredEvent]) -> int:
    return events[-1].position if events else 0
