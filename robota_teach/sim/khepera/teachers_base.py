"""Shared parts of the scripted teachers: the teaching interface, sensing and placement helpers.

A teacher plays the human trainer: it scaffolds the world (moves the robot, switches the lamp,
places objects), presses start/stop learning, moulds the robot through actions and marks goals
and negative examples. It may read the ground truth (``ops.sim``: pose, lamp, objects) and the
raw sensors to decide what to do; the learner only ever sees the state vectors recorded in the
moulding events. Randomness comes from the generator passed in.

``ops`` is the application's teaching session (duck-typed, see :class:`TeachingOps`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from robota_teach.core.errors import ValidationError
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.sim import KheperaSim
from robota_teach.sim.khepera.world import WorldSpec

MAX_TURNS = 60  # most turns a teacher moulds to clear the way (more than a full circle)


class TeachingOps(Protocol):
    """What a teacher can do: the application's teaching session provides it."""

    @property
    def sim(self) -> KheperaSim: ...

    @property
    def hierarchy(self) -> Any: ...

    def start(self, level: str, label: str) -> None: ...

    def stop(self) -> None: ...

    def mould(self, action: str, continuous: bool = False) -> None: ...

    def goal(self) -> None: ...

    def negative(self, rejected: str, action: str, continuous: bool = False) -> None: ...

    def scaffold(self, change: str, **details: Any) -> None: ...

    def execute(self, action: str, continuous: bool = False) -> Any: ...


TeachFn = Callable[[TeachingOps, str, str, int, dict[str, Any], np.random.Generator], None]


@dataclass(frozen=True)
class Teacher:
    """A named teaching strategy: its levels, options (allowed values or type) and defaults."""

    name: str
    levels: tuple[str, ...]
    options: dict[str, tuple[Any, ...] | type]
    defaults: dict[str, Any]
    fn: TeachFn

    def teach(self, ops: TeachingOps, label: str, level: str, episodes: int,
              options: dict[str, Any], rng: np.random.Generator) -> None:
        if level not in self.levels:
            raise ValidationError(f"teacher {self.name!r} teaches a {' or '.join(self.levels)}, "
                                  f"not a {level}")
        self.fn(ops, label, level, episodes, {**self.defaults, **options}, rng)


# ----------------------------------------------------------------------- sensing helpers
def lamp_bearing(sim: KheperaSim, pose: Any = None) -> float | None:
    """Bearing of the lit lamp from the robot's heading (radians, + left), None when off."""
    spec = sim.spec
    if spec.lamp is None or not spec.lamp_on:
        return None
    pose = pose or sim.pose
    b = math.atan2(spec.lamp[1] - pose.y, spec.lamp[0] - pose.x) - pose.heading
    return (b + math.pi) % (2 * math.pi) - math.pi


def gap_to_things(spec: WorldSpec, x: float, y: float) -> float:
    """Free distance (cm) from a robot centred at (x, y) to the nearest wall or thing."""
    r = B.ROBOT_RADIUS
    gaps = [x - r, y - r, spec.width - x - r, spec.height - y - r]
    for o in spec.obstacles:
        px = min(max(x, o.x), o.x + o.width)
        py = min(max(y, o.y), o.y + o.height)
        gaps.append(math.hypot(x - px, y - py) - r)
    for obj in spec.objects:
        if obj.id != spec.carried and obj.id not in dict(spec.contents):
            gaps.append(math.hypot(x - obj.x, y - obj.y) - r - B.OBJECT_RADIUS)
    for c in spec.containers:
        gaps.append(math.hypot(x - c.x, y - c.y) - r - B.CONTAINER_RADIUS)
    return min(gaps)


def random_pose(sim: KheperaSim, rng: np.random.Generator, min_gap: float,
                max_gap: float = math.inf) -> tuple[float, float, float]:
    """A random robot pose whose free distance lies in [min_gap, max_gap]."""
    spec = sim.spec
    for _ in range(2000):
        x = float(rng.uniform(0, spec.width))
        y = float(rng.uniform(0, spec.height))
        if min_gap <= gap_to_things(spec, x, y) <= max_gap:
            return x, y, float(rng.uniform(-math.pi, math.pi))
    raise ValidationError("teacher: found no free place to put the robot")


def move_robot(ops: TeachingOps, x: float, y: float, heading: float) -> None:
    ops.scaffold("robot_moved", x=round(x, 3), y=round(y, 3), heading=round(heading, 4))


def set_lamp(ops: TeachingOps, choice: str, rng: np.random.Generator, episode: int = 0) -> None:
    """Switch the lamp per ``choice`` (on, off, random, or alternate: on in even episodes) if
    the world has one."""
    spec = ops.sim.spec
    if spec.lamp is None:
        return
    if choice == "random":
        on = bool(rng.integers(2))
    else:
        on = episode % 2 == 0 if choice == "alternate" else choice == "on"
    if on != spec.lamp_on:
        ops.scaffold("lamp_switched", on=on)


def nearest_thing(spec: WorldSpec, x: float, y: float) -> tuple[float, float]:
    """The point of the nearest wall or thing to (x, y)."""
    cands = [(x, 0.0), (x, spec.height), (0.0, y), (spec.width, y)]
    for o in spec.obstacles:
        cands.append((min(max(x, o.x), o.x + o.width), min(max(y, o.y), o.y + o.height)))
    for c in spec.containers:
        cands.append((c.x, c.y))
    for obj in spec.objects:
        if obj.id != spec.carried and obj.id not in dict(spec.contents):
            cands.append((obj.x, obj.y))
    return min(cands, key=lambda p: (p[0] - x) ** 2 + (p[1] - y) ** 2)


def learner_choice(ops: TeachingOps, label: str) -> str | None:
    """What the robot would do now if it ran ``label`` (None before it has any example).

    Execution in training mode: the teacher watches the robot act and steps in only when it
    would go wrong, as the paper's trainers did when extending a competence.
    """
    if label not in ops.hierarchy.tables:
        return None
    return str(ops.hierarchy.choose(label, [float(v) for v in ops.sim.state_vector()]))


def act(ops: TeachingOps, label: str, action: str, practice: bool,
        continuous: bool = False) -> None:
    """Mould ``action``, or in practice mode let the robot do it itself when it would anyway."""
    if practice and learner_choice(ops, label) == action:
        ops.execute(action, continuous)
    else:
        ops.mould(action, continuous)


