"""Recorded trajectories: what a run (or a kept evaluation trial) did, step by step.

A Khepera trajectory is stored as ``TrajectoryRecorded`` chunks of up to ``CHUNK_STEPS``
consecutive steps, each chunk columnar (one tuple per quantity), then one ``TrajectoryEnded``
with the final pose, tick and world. Per step it holds what held *when the step was chosen*:
the state vector, the pose and the tick, plus the chain of choices (top-down, from the competence
being run to the primitive executed) and whether the motion was blocked by contact.

A Robota run stores the units its network retrieved, with their ticks, as ``RetrievalRecorded``.

:class:`Trajectory` is the in-memory, columnar form both are built from and read back into, so
success criteria, plots and exports all read one type.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent, event_type
from robota_teach.core.khepera.events import PoseTuple

CHUNK_STEPS = 256
"""Steps per ``TrajectoryRecorded`` chunk (see benchmarks/bench_trajectory.py)."""


@event_type("TrajectoryRecorded", version=1)
@dataclass(frozen=True)
class TrajectoryRecorded(DomainEvent):
    """Steps ``first_step`` .. ``first_step + len(chains) - 1`` of a trajectory, column by column.

    ``poses`` are ``(x, y, heading)`` in cm and radians; ``ticks`` simulator ticks.
    """

    first_step: int
    states: tuple[tuple[float, ...], ...]
    chains: tuple[tuple[str, ...], ...]
    poses: tuple[PoseTuple, ...]
    ticks: tuple[int, ...]
    collided: tuple[bool, ...]

    def to_payload(self) -> dict[str, Any]:
        """The columns as they are: tuples of plain numbers and strings are JSON arrays
        already, and skipping the generic conversion keeps ``evaluate --keep`` cheap."""
        return dict(self.__dict__)


@event_type("TrajectoryEnded", version=1)
@dataclass(frozen=True)
class TrajectoryEnded(DomainEvent):
    """The end of a trajectory: its length, where the robot ended, and the world as left."""

    steps: int
    pose: PoseTuple
    tick: int
    world: dict[str, Any] = field(default_factory=dict)


@event_type("RetrievalRecorded", version=1)
@dataclass(frozen=True)
class RetrievalRecorded(DomainEvent):
    """The units a Robota's network drove during a run, in firing order, with their ticks."""

    units: tuple[str, ...]
    ticks: tuple[int, ...]


@dataclass
class Trajectory:
    """A Khepera trajectory, columnar. Build it with :meth:`add`, store it with :meth:`events`."""

    states: list[tuple[float, ...]] = field(default_factory=list)
    chains: list[tuple[str, ...]] = field(default_factory=list)
    poses: list[PoseTuple] = field(default_factory=list)
    ticks: list[int] = field(default_factory=list)
    collided: list[bool] = field(default_factory=list)
    end_pose: PoseTuple | None = None
    end_tick: int = 0
    world: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.chains)

    def add(self, state: tuple[float, ...], chain: tuple[str, ...], pose: PoseTuple, tick: int,
            collided: bool) -> None:
        self.states.append(state)
        self.chains.append(chain)
        self.poses.append(pose)
        self.ticks.append(tick)
        self.collided.append(collided)

    @property
    def primitives(self) -> list[str]:
        return [c[-1] for c in self.chains]

    @property
    def competences(self) -> list[str]:
        """The competence that chose each step ('' for a primitive run on its own)."""
        return [competence_of(c) for c in self.chains]

    @property
    def path(self) -> list[PoseTuple]:
        """Every pose the robot held: before each step, then the end pose."""
        return self.poses + ([self.end_pose] if self.end_pose is not None else [])

    def chunks(self, size: int = CHUNK_STEPS) -> Iterator[TrajectoryRecorded]:
        for lo in range(0, len(self), size):
            hi = lo + size
            yield TrajectoryRecorded(lo, tuple(self.states[lo:hi]), tuple(self.chains[lo:hi]),
                                     tuple(self.poses[lo:hi]), tuple(self.ticks[lo:hi]),
                                     tuple(self.collided[lo:hi]))

    def events(self, size: int = CHUNK_STEPS) -> list[NewEvent]:
        """The chunks and the end marker, each stamped with the tick of its first step."""
        if self.end_pose is None:
            raise ValueError("a trajectory needs its end pose before it is stored")
        out = [NewEvent(chunk, chunk.ticks[0]) for chunk in self.chunks(size)]
        out.append(NewEvent(TrajectoryEnded(len(self), self.end_pose, self.end_tick,
                                            self.world), self.end_tick))
        return out

    @classmethod
    def of_trace(cls, steps: Iterable[Any], path: list[Any], ticks: list[int],
                 world: dict[str, Any]) -> Trajectory:
        """From an execution trace (``TraceStep``s), the poses before each step and after the
        last (objects with ``x``, ``y``, ``heading``), the matching ticks, and the end world."""
        t = cls(world=world, end_pose=_pose(path[-1]), end_tick=int(ticks[-1]))
        for n, step in enumerate(steps):
            t.add(step.state, step.chain, _pose(path[n]), int(ticks[n]), step.collided)
        return t

    @classmethod
    def from_events(cls, events: Iterable[StoredEvent]) -> Trajectory:
        """Read a trajectory back from a stream; a chunk out of place is named by position."""
        trajectory = cls()
        for stored in events:
            event = stored.event
            if isinstance(event, TrajectoryRecorded):
                check_chunk(stored, len(trajectory))
                trajectory.states.extend(event.states)
                trajectory.chains.extend(event.chains)
                trajectory.poses.extend(event.poses)
                trajectory.ticks.extend(event.ticks)
                trajectory.collided.extend(event.collided)
            elif isinstance(event, TrajectoryEnded):
                if event.steps != len(trajectory):
                    raise InvalidEventError(
                        f"position {stored.position}: the trajectory ends after {event.steps} "
                        f"steps but its chunks hold {len(trajectory)}")
                trajectory.end_pose = tuple(event.pose)  # type: ignore[assignment]
                trajectory.end_tick = event.tick
                trajectory.world = dict(event.world)
        return trajectory


def _pose(p: Any) -> PoseTuple:
    return (float(p.x), float(p.y), float(p.heading))


def competence_of(chain: tuple[str, ...]) -> str:
    return chain[-2] if len(chain) > 1 else ""


def check_chunk(stored: StoredEvent, expected_first: int) -> None:
    """A chunk must start where the previous one ended and have columns of one length."""
    chunk = stored.event
    assert isinstance(chunk, TrajectoryRecorded)
    n = len(chunk.chains)
    lengths = {len(chunk.states), len(chunk.poses), len(chunk.ticks), len(chunk.collided)}
    if lengths != {n} or n == 0:
        raise InvalidEventError(f"position {stored.position}: trajectory chunk columns have "
                                f"different lengths")
    if chunk.first_step != expected_first:
        raise InvalidEventError(f"position {stored.position}: trajectory chunk starts at step "
                                f"{chunk.first_step}, expected {expected_first}")
