"""The ground truth of one Khepera execution, step by step: what the success criteria judge.

A run step produces one :class:`GroundTruthStep` per primitive: the robot's pose after it, the
lamp during it, whether the motion was stopped by contact, and what the gripper picked up or let
go. The learner never sees any of this; it is the referee's view. ``steps[i]`` belongs to the
i-th primitive of the execution (the i-th step of its trace, and of the recorded
``core.trajectory.Trajectory``, which keeps what the learner saw and chose). Poses are in
centimetres and radians, counter-clockwise from +x, in the world's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class GroundTruthStep:
    """One executed primitive, as the world saw it.

    ``ticks`` is how long it took (a discrete move or turn lasts several ticks, a continuous
    one a single tick).
    ``blocked``: the motion was stopped by contact (pushing on against a wall counts every
    step); ``bumped``: a new contact began on this step (one collision). ``dropped`` is the id
    of the object let go on this step and ``dropped_into`` the container it fell into (None: it
    fell on the floor); ``grasped`` the id of the object picked up.
    """

    primitive: str
    x: float
    y: float
    heading: float
    lamp_on: bool
    ticks: int = 1
    blocked: bool = False
    bumped: bool = False
    grasped: str | None = None
    dropped: str | None = None
    dropped_into: str | None = None


@dataclass(frozen=True)
class GroundTruth:
    """A whole execution: where it started, what lay where, every step, and how it ended.

    ``objects`` pairs every object id with its material; ``contents`` says which objects were
    in which container at the start; ``containers`` names the containers of the world;
    ``outcome`` is how the execution ended (``goal``, ``done``, ``steps``, ``stalled`` or
    ``settled``, see the executor); ``tick_s`` the length of a tick in seconds.
    """

    start: tuple[float, float, float]
    objects: tuple[tuple[str, str], ...] = ()
    contents: tuple[tuple[str, str], ...] = ()
    containers: tuple[str, ...] = ()
    steps: tuple[GroundTruthStep, ...] = ()
    outcome: str = "done"
    tick_s: float = 0.05

    @property
    def collisions(self) -> int:
        """Bumps: runs of blocked steps against one contact count once."""
        return sum(1 for s in self.steps if s.bumped)

    @property
    def blocked_steps(self) -> int:
        return sum(1 for s in self.steps if s.blocked)

    def materials(self) -> dict[str, str]:
        return dict(self.objects)

    def final_contents(self) -> dict[str, str]:
        """Object id -> container at the end: the starting contents plus every drop into one.

        Objects in a container stay there (nothing takes them out), so the drops tell it all.
        """
        where = dict(self.contents)
        for s in self.steps:
            if s.dropped is not None and s.dropped_into is not None:
                where[s.dropped] = s.dropped_into
        return where

    def drops_outside(self) -> tuple[str, ...]:
        """Ids of objects let go outside every container, in order."""
        return tuple(s.dropped for s in self.steps
                     if s.dropped is not None and s.dropped_into is None)

    @property
    def seconds(self) -> float:
        return self.tick_s * sum(s.ticks for s in self.steps)

    def travel(self, lamp_on: bool) -> tuple[float, float, float]:
        """(forward cm, backward cm, seconds) travelled along the heading while the lamp was
        ``lamp_on``: each step's displacement projected on the heading it started with."""
        forward = backward = 0.0
        ticks = 0
        x, y, heading = self.start
        for s in self.steps:
            if s.lamp_on == lamp_on:
                along = (s.x - x) * math.cos(heading) + (s.y - y) * math.sin(heading)
                if along > 0:
                    forward += along
                else:
                    backward -= along
                ticks += s.ticks
            x, y, heading = s.x, s.y, s.heading
        return forward, backward, ticks * self.tick_s
