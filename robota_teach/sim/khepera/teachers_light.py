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
from robota_teach.sim.khepera.world import WorldSpec

# ---------------------------------------------------------------- Scared of Light
NEAR_BAND = math.radians(45)  # "in the way": within this of the direction of motion
FORWARD_FORCES = (200.0, 400.0)  # going forward, avoid an IR vector stronger than this in the
FORWARD_BAND = math.radians(110)  # near band, or than the second one out to this angle
BACKWARD_FORCE = 50.0  # going backward, avoid anything sensed out to this angle: the two rear
BACKWARD_BAND = math.radians(135)  # sensors see little, a flank is where a rear corner shows
SAFETY_CM = 0.0  # ... and whatever the sensors say, never drive on with less room than this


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


def light_motion(sim: KheperaSim) -> str:
    """Scared of Light (the paper): backward while the lamp is on, forward while it is off."""
    return "backward" if lamp_bearing(sim) is not None else "forward"


def sensed_danger(state: Any, motion: str) -> bool:
    """Something close on the side the robot is about to move to, as its own IR says.

    The teacher decides from what the robot senses, so that states that look the same are
    taught the same; the thresholds were chosen so that this rule, run as a controller, drives
    the random light-room worlds without a collision.
    """
    force, angle = float(state[0]), float(state[1])
    off = abs(angle) if motion == "forward" else math.pi - abs(angle)
    if motion == "backward":
        return force > BACKWARD_FORCE and off < BACKWARD_BAND
    near, flank = FORWARD_FORCES
    return force > near if off < NEAR_BAND else (force > flank and off < FORWARD_BAND)


def blocked(sim: KheperaSim, motion: str) -> bool:
    """The way for ``motion`` is blocked: sensed, or (ground truth) almost no room left."""
    return sensed_danger(sim.state_vector(), motion) or \
        clearance(sim.spec, sim.pose, backwards=motion == "backward") < SAFETY_CM


def blocked_pose(sim: KheperaSim, rng: np.random.Generator, motion: str
                 ) -> tuple[float, float, float]:
    """A pose near something, facing (or backing onto) it for ``motion``."""
    x, y, _ = random_pose(sim, rng, 0.3, 4.0)
    px, py = nearest_thing(sim.spec, x, y)
    heading = math.atan2(py - y, px - x) + float(rng.uniform(-1.0, 1.0))
    return x, y, heading + (math.pi if motion == "backward" else 0.0)


DEAD_BEHIND = 0.15  # rad: an obstacle this close to straight behind has no side to turn from


def turn_away(sim: KheperaSim, motion: str) -> str:
    """Which way to turn to clear the way for ``motion``.

    Forward: always left. One direction keeps the memory consistent (two teaching acts that
    turn opposite ways in neighbouring states make the robot dither between them).
    Backward: the rear swings away from the side the obstacle is on (behind-left: turn left),
    the shorter way round, which matters because the two rear sensors see so little; dead
    behind, where the sensed side flips with every reading, left again.
    """
    force, angle = (float(v) for v in sim.state_vector()[:2])
    if motion == "forward" or force <= 0.0 or math.pi - abs(angle) < DEAD_BEHIND:
        return "turn_left"
    return "turn_left" if angle > 0 else "turn_right"


def teach_avoid(ops: TeachingOps, label: str, level: str, episodes: int,
                opt: dict[str, Any], rng: np.random.Generator) -> None:
    """Avoid obstacles (a task): put the robot close to a wall or box with it in its way
    (``direction``: ahead, or behind), turn it away until that way is clear, mark the goal.
    Some episodes start in open floor, or with the thing on the other side, where the goal
    holds at once. Taught with the lamp off (``lamp``), the light features are constant and
    the task's memory decides by the IR alone."""
    motion = "forward" if opt["direction"] == "ahead" else "backward"
    other = "backward" if motion == "forward" else "forward"
    for episode in range(episodes):
        set_lamp(ops, opt["lamp"], rng, episode)
        if rng.random() < opt["free_share"]:  # nothing in the way: the goal holds at once
            move_robot(ops, *random_pose(ops.sim, rng, B.IR_RANGE + 1.0))
        else:
            other_side = bool(rng.random() < opt["other_side_share"])
            move_robot(ops, *blocked_pose(ops.sim, rng, other if other_side else motion))
        ops.start(level, label)
        for _ in range(MAX_TURNS):
            if not blocked(ops.sim, motion):
                break
            ops.mould(turn_away(ops.sim, motion))
        ops.goal()
        ops.stop()


def teach_scared_of_light(ops: TeachingOps, label: str, level: str, episodes: int,
                          opt: dict[str, Any], rng: np.random.Generator) -> None:
    """Scared of Light (a behaviour): forward while the lamp is off, backward while it is on,
    and turn away from what lies in the way. With ``advance`` and ``retreat`` (competences
    that clear the way and then move, e.g. sequences of an avoid task and a step) the teacher
    moulds those by the lamp alone; without them it moulds the primitives (the flat teaching).
    ``light_only`` ends an episode at the first obstacle instead (the second user of the paper
    taught the light response first); ``open_floor`` starts every episode away from anything
    (scaffolding: the IR features stay constant, so only the lamp can explain the choices)."""
    composed = bool(opt["advance"]) and bool(opt["retreat"])
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        set_lamp(ops, opt["lamp"], rng, episode)
        motion = light_motion(ops.sim)
        if opt["open_floor"] or opt["light_only"]:  # nothing within IR range at the start
            x, y, h = random_pose(ops.sim, rng, B.IR_RANGE + 1.0)
        elif rng.random() < opt["near_share"]:
            x, y, h = blocked_pose(ops.sim, rng, motion)
        else:
            x, y, h = random_pose(ops.sim, rng, 1.0)
        move_robot(ops, x, y, h)
        ops.start(level, label)
        for _ in range(int(opt["moulds"])):
            if composed:
                act(ops, label, str(opt["retreat" if motion == "backward" else "advance"]),
                    practice)
            elif not blocked(ops.sim, motion):
                act(ops, label, motion, practice)
            elif opt["light_only"]:
                break
            else:
                act(ops, label, turn_away(ops.sim, motion), practice)
        ops.stop()
