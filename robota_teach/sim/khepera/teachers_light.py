"""Scripted teachers of Scared of Light, both ways of the paper's figure 4."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.sim import KheperaSim
from robota_teach.sim.khepera.teachers_base import (
    MAX_TURNS,
    TeachingOps,
    act,
    gap_to_things,
    lamp_bearing,
    move_robot,
    nearest_thing,
    random_pose,
    set_lamp,
)
from robota_teach.sim.khepera.world import Pose, WorldSpec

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


