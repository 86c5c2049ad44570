"""Scripted teachers that reproduce the paper's teaching (Saunders et al. 2006, section 5).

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
from robota_teach.sim.khepera.world import Pose, WorldSpec

FRONT_BLOCKED = 200  # a front IR reading above this (about 4.5 cm) means "obstacle ahead"
REAR_BLOCKED = 200
CLEAR = 90  # every watched reading below this (about 7 cm) means "clear again"
MAX_TURNS = 60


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
def ir(sim: KheperaSim) -> list[int]:
    return list(sim.sensors()["ir_proximity"])


def front(sim: KheperaSim) -> int:
    p = ir(sim)
    return max(p[1], p[2], p[3], p[4])


def rear(sim: KheperaSim) -> int:
    p = ir(sim)
    return max(p[6], p[7])


def away_turn(sim: KheperaSim, behind: bool = False) -> str:
    """The turn that takes the robot's front (or back) away from the nearer obstacles."""
    p = ir(sim)
    left, right = p[0] + p[1] + p[2], p[3] + p[4] + p[5]
    if behind:
        left, right = p[7] + p[0], p[6] + p[5]
        return "turn_left" if left > right else "turn_right"
    return "turn_right" if left >= right else "turn_left"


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


def set_lamp(ops: TeachingOps, choice: str, rng: np.random.Generator) -> None:
    """Switch the lamp per ``choice`` (on, off, random) if the world has one."""
    spec = ops.sim.spec
    if spec.lamp is None:
        return
    on = bool(rng.integers(2)) if choice == "random" else choice == "on"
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


# ---------------------------------------------------------------- Scared of Light
BLOCKED_CM = 4.0  # free way ahead (in the direction of motion) below this: avoid
CLEAR_CM = 7.0  # ... above this again: the way is clear


def clearance(spec: WorldSpec, pose: Any, backwards: bool = False, reach: float = 10.0) -> float:
    """How far (cm, up to ``reach``) the robot can drive straight ahead (or back) freely."""
    sign = -1.0 if backwards else 1.0
    dx, dy = sign * math.cos(pose.heading), sign * math.sin(pose.heading)
    start = min(gap_to_things(spec, pose.x, pose.y), 0.05)
    t = 0.25
    while t < reach:
        if gap_to_things(spec, pose.x + t * dx, pose.y + t * dy) < start - 0.01:
            return t - 0.25
        t += 0.25
    return reach


SIDE_BAND = (math.radians(70), math.radians(110))


def light_motion(sim: KheperaSim, pose: Any = None) -> str:
    """Scared of Light: back away from a lit lamp ahead, drive forward from one behind, turn
    away from one at the side (so it ends behind); forward when the lamp is off."""
    bearing = lamp_bearing(sim, pose)
    if bearing is None or abs(bearing) >= SIDE_BAND[1]:
        return "forward"
    if abs(bearing) <= SIDE_BAND[0]:
        return "backward"
    return turn_away(sim)


def way_clearance(sim: KheperaSim, pose: Any = None) -> float:
    """Free way in the direction Scared of Light wants to move now (turning needs none)."""
    pose = pose or sim.pose
    motion = light_motion(sim, pose)
    if motion.startswith("turn"):
        return math.inf
    return clearance(sim.spec, pose, backwards=motion == "backward")


def blocked_pose(sim: KheperaSim, rng: np.random.Generator) -> tuple[float, float, float]:
    """A pose near something whose Scared-of-Light way is blocked (a situation to teach)."""
    for _ in range(50):
        x, y, _ = random_pose(sim, rng, 0.02, BLOCKED_CM)
        headings = [h for h in np.linspace(-math.pi, math.pi, 36, endpoint=False)
                    if way_clearance(sim, Pose(x, y, float(h))) < BLOCKED_CM]
        if headings:
            return x, y, float(headings[int(rng.integers(len(headings)))])
    return random_pose(sim, rng, 0.3, BLOCKED_CM)


def turn_away(sim: KheperaSim) -> str:
    """The teacher always turns left, to avoid and to put a lamp at the side behind or ahead.

    One turning direction keeps the memories consistent: two teaching acts that turn opposite
    ways in neighbouring states make the robot dither between them.
    """
    return "turn_left"


def teach_avoid(ops: TeachingOps, label: str, level: str, episodes: int,
                opt: dict[str, Any], rng: np.random.Generator) -> None:
    """Avoid obstacles (a task): put the robot close to a wall or box, facing it (or with its
    back to it), turn it until its way (forward, or backward from a lit lamp ahead) is clear,
    mark the goal."""
    for _ in range(episodes):
        set_lamp(ops, opt["lamp"], rng)
        if rng.random() < opt["free_share"]:  # nothing in the way: the goal holds at once
            move_robot(ops, *random_pose(ops.sim, rng, B.IR_RANGE + 1.0))
            ops.start(level, label)
            ops.goal()
            ops.stop()
            continue
        behind = bool(rng.random() < opt["rear_share"])
        x, y, _ = random_pose(ops.sim, rng, 0.3, BLOCKED_CM)
        px, py = nearest_thing(ops.sim.spec, x, y)
        heading = math.atan2(py - y, px - x) + float(rng.uniform(-1.0, 1.0))
        move_robot(ops, x, y, heading + (math.pi if behind else 0.0))
        ops.start(level, label)
        turn = turn_away(ops.sim)
        for _ in range(MAX_TURNS):
            if way_clearance(ops.sim) > CLEAR_CM:
                break
            ops.mould(turn)
        ops.goal()
        ops.stop()


def learner_choice(ops: TeachingOps, label: str) -> str | None:
    """What the robot would do now if it ran ``label`` (None before it has any example).

    Execution in training mode: the teacher watches the robot act and steps in only when it
    would go wrong, as the paper's trainers did when extending a competence.
    """
    table = ops.hierarchy.tables.get(label)
    if table is None:
        return None
    return str(table.predict([list(ops.sim.state_vector())])[0])


def act(ops: TeachingOps, label: str, action: str, practice: bool) -> None:
    """Mould ``action``, or in practice mode let the robot do it itself when it would anyway."""
    if practice and learner_choice(ops, label) == action:
        ops.execute(action)
    else:
        ops.mould(action)


def teach_scared_of_light(ops: TeachingOps, label: str, level: str, episodes: int,
                          opt: dict[str, Any], rng: np.random.Generator) -> None:
    """Scared of Light (a behaviour): move forward when the lamp is off, away from it when it is
    on, and avoid what lies in the way - with the ``avoid`` task, or with turn primitives when
    ``avoid`` is empty (the flat teaching). ``light_only`` ends an episode at the first
    obstacle instead (the second user of the paper taught the light response first)."""
    avoid = str(opt["avoid"])
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        set_lamp(ops, opt["lamp"], rng)
        near = bool(rng.random() < opt["near_share"])
        x, y, h = blocked_pose(ops.sim, rng) if near else random_pose(ops.sim, rng, 1.0)
        move_robot(ops, x, y, h)
        ops.start(level, label)
        turning: str | None = None
        for _ in range(int(opt["moulds"])):
            way = way_clearance(ops.sim)
            if turning is None and way < BLOCKED_CM:
                if opt["light_only"]:
                    break
                if avoid:
                    act(ops, label, avoid, practice)
                    continue
                turning = turn_away(ops.sim)
            if turning is not None and way <= CLEAR_CM:
                act(ops, label, turning, practice)
                continue
            turning = None
            act(ops, label, light_motion(ops.sim), practice)
        ops.stop()


# ------------------------------------------------------------------------- registry
LAMP_CHOICES = ("random", "on", "off")

TEACHERS: dict[str, Teacher] = {
    t.name: t
    for t in (
        Teacher("avoid-obstacles", ("task",),
                {"lamp": LAMP_CHOICES, "rear_share": float, "free_share": float},
                {"lamp": "random", "rear_share": 0.3, "free_share": 0.2}, teach_avoid),
        Teacher("scared-of-light", ("behaviour",),
                {"lamp": LAMP_CHOICES, "avoid": str, "moulds": int, "near_share": float,
                 "light_only": bool, "demonstrations": int},
                {"lamp": "random", "avoid": "", "moulds": 25, "near_share": 0.5,
                 "light_only": False, "demonstrations": 1000}, teach_scared_of_light),
    )
}


def option_specs() -> dict[str, dict[str, tuple[Any, ...] | type]]:
    """Each teacher's options, for validating lesson files."""
    return {name: dict(t.options) for name, t in TEACHERS.items()}
