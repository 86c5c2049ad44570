"""What both robots' live teaching sessions share: opening, one append per act, catching up.

See ``app.live`` for the API. A subclass keeps its world in memory and implements
``_load()`` (rebuild everything from the store), ``_catch_up(events)`` (re-apply events appended
by someone else), ``_world_state()`` (the checkpoint of its world) and ``_fold_target()`` (the
memory state its acts fold into themselves, or None when the projection folds them).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from robota_teach.app import world_checkpoints as checkpoints
from robota_teach.app.database import projections_of
from robota_teach.app.projections import MemoryProjections
from robota_teach.core.errors import RobotaTeachError, ValidationError
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent
from robota_teach.core.retraction import BOOKKEEPING
from robota_teach.core.session import SessionStarted
from robota_teach.storage.store import EventStore, SessionInfo

W = TypeVar("W")


class LiveSession:
    """One teaching session kept in memory; subclasses add the robot's acts."""

    robot = ""

    def __init__(self, store: EventStore, info: SessionInfo) -> None:
        if info.robot != self.robot:
            raise ValidationError(f"session {info.name!r} is a {info.robot} session; this "
                                  f"command teaches a {self.robot}")
        if info.kind != "teaching":
            raise ValidationError(f"session {info.name!r} is a recorded {info.kind}, not a "
                                  "teaching session; use the teaching session")
        self.store = store
        self.info = info
        self.name = info.name
        self.version = 0
        self.notes: list[str] = []  # what resuming met (a damaged checkpoint, ...)
        self._since_checkpoint = 0
        self._last_tick = 0  # of the session's last event: bookkeeping is stamped with it
        self._stale = True
        self._busy = False
        self.projections.note_session(info.name, info.robot, info.kind)
        self.reload()

    @classmethod
    def open(cls, store: EventStore, session: str) -> Any:
        return cls(store, store.get_session(session))

    @property
    def projections(self) -> MemoryProjections:
        return projections_of(self.store)

    # ---- loading ---------------------------------------------------------------------------

    def reload(self) -> None:
        """Rebuild the session from the store (latest world checkpoint plus the events after)."""
        self.projections.forget(self.name)
        self.notes = []
        self._load()
        self._stale = False

    def _resume(self, restore: Callable[[checkpoints.WorldCheckpoint, list[StoredEvent]], W],
                from_start: Callable[[list[StoredEvent]], W]) -> tuple[W, int]:
        """The world rebuilt by ``restore(checkpoint, events after it)`` from the latest sound
        world checkpoint, else by ``from_start(stream)``; and the position of the session's
        last event. Sets ``version`` and how many events came since the checkpoint."""
        try:
            found = checkpoints.latest(self.store, self.name)
        except checkpoints.CheckpointError as exc:
            self.notes.append(f"{exc}; replayed the session from its start")
            found = None
        if found is not None:
            checkpoint, tail = found
            try:
                world = restore(checkpoint, tail)
            except RobotaTeachError as exc:
                self.notes.append(f"world checkpoint at position {checkpoint.position} does not "
                                  f"resume ({exc}); replayed the session from its start")
            else:
                last = tail[-1] if tail else None
                self.version = last.version if last else checkpoint.version
                self._last_tick = last.tick if last else checkpoint.tick
                self._since_checkpoint = len(tail)
                return world, last.position if last else checkpoint.position
        stream = self.store.read_stream(self.name)
        world = from_start(stream)
        self.version = self._since_checkpoint = stream[-1].version
        self._last_tick = stream[-1].tick
        return world, stream[-1].position

    def sync(self) -> list[StoredEvent]:
        """Catch up with events appended to the session by others (e.g. ``undo``); returns them."""
        if self._stale:
            self.reload()
            return []
        new = self.store.read_stream(self.name, after_version=self.version)
        if new:
            try:
                self._catch_up(new)
            except Exception:
                self._stale = True
                raise
            self.version, self._last_tick = new[-1].version, new[-1].tick
            self._since_checkpoint += len(new)
        return new

    def _ready(self) -> None:
        if self._busy:
            raise ValidationError(f"session {self.name!r} is busy with another act")
        if self._stale:
            self.reload()

    # ---- writing ---------------------------------------------------------------------------

    def _commit(self, events: Sequence[NewEvent | DomainEvent]) -> list[StoredEvent]:
        """Append ``events`` in one transaction at the expected version, with a world
        checkpoint when one is due; the memory projection folds them (or adopts our fold)."""
        if not events:
            return []
        due = self._since_checkpoint + len(events) >= checkpoints.EVERY[self.robot]

        def world(last: StoredEvent) -> str | None:
            return checkpoints.encode_checkpoint(self.robot, last, self._world_state()) \
                if due else None

        target = self._fold_target()
        with checkpoints.written_with(self.store, self.name, world) as written:
            if target is None:
                stored = self.store.append(self.name, events, expected_version=self.version)
            else:
                with self.projections.prefolded(self.name, target):
                    stored = self.store.append(self.name, events, expected_version=self.version)
        self.version, self._last_tick = stored[-1].version, stored[-1].tick
        self._since_checkpoint = 0 if written else self._since_checkpoint + len(stored)
        self._after_commit()
        return stored

    def _guarded(self, act: Any) -> Any:
        """Run ``act()``; if it fails, the in-memory state is rebuilt before the next act."""
        self._ready()
        self._busy = True
        try:
            return act()
        except BaseException:
            self._stale = True
            self.projections.forget(self.name)
            raise
        finally:
            self._busy = False

    def append_bookkeeping(self, events: Sequence[DomainEvent]) -> list[StoredEvent]:
        """Append retractions or restores (``EventsRetracted``, ``RetractionRestored``) through
        this session, so its memory sees them at once. The caller validates them first. They
        are stamped with the tick of the session's last event, as ``app.episodes`` does."""
        for event in events:
            if not isinstance(event, BOOKKEEPING):
                raise ValidationError(f"{type(event).__name__} is not a retraction or restore")

        def commit() -> list[StoredEvent]:
            return self._commit([NewEvent(e, self._last_tick) for e in events])

        return list(self._guarded(commit))

    # ---- for subclasses ----------------------------------------------------------------------

    def _load(self) -> None:
        raise NotImplementedError

    def _catch_up(self, events: list[StoredEvent]) -> None:
        raise NotImplementedError

    def _world_state(self) -> dict[str, Any]:
        raise NotImplementedError

    def _fold_target(self) -> Any:
        return None

    def _after_commit(self) -> None:
        return None


def create_session(store: EventStore, started: SessionStarted,
                   events: Sequence[NewEvent | DomainEvent],
                   world_state: Callable[[], dict[str, Any]]) -> SessionInfo:
    """Create a session with its first ``events`` (a lesson taught into a new session), with a
    world checkpoint after them when they are enough to make one due."""
    due = len(events) + 1 >= checkpoints.EVERY[started.robot]

    def world(last: StoredEvent) -> str | None:
        return checkpoints.encode_checkpoint(started.robot, last, world_state()) if due else None

    with checkpoints.written_with(store, started.name, world):
        return store.create_session(started.name, started.robot, started.seed, started.kind,
                                    started.parent, dict(started.settings), first_events=events)
