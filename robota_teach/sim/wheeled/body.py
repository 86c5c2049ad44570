"""The two wheeled robots' bodies: drive, collisions and raw sensor readings.

Every constant is our assumption (the paper describes LEGO and Fischertechnik vehicles only
qualitatively); docs/wheeled-experiments.md lists them. One tick is 100 ms. A motor command is
latched: the robot keeps moving that way until another command arrives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robota_teach.sim.wheeled.arena import Arena, Pose, Rect

ROBOT_RADIUS = 8.0  # cm
CONTACT_MARGIN = 0.5  # cm: an obstacle this close to the rim presses the bumper


@dataclass(frozen=True)
class Drive:
    """Speeds of one robot, per tick."""

    move_cm: float
    back_cm: float
    turn_rad: float


TEACHER_DRIVE = Drive(move_cm=1.5, back_cm=0.8, turn_rad=math.radians(4.5))
LEARNER_DRIVE = Drive(move_cm=1.6, back_cm=0.8, turn_rad=math.radians(2.5))
WHEEL_NOISE = 0.03  # relative std-dev of each tick's travel and rotation
DRIFT_NOISE = math.radians(0.3)  # std-dev of heading change per tick of straight travel
COMPASS_NOISE = math.radians(2.0)
ODOMETRY_NOISE = 0.03  # relative std-dev of the learner's measured travel per tick
BEACON_BEARING_NOISE = math.radians(1.5)
BEACON_RANGE_NOISE = 0.03  # relative
INCLINE_NOISE = math.radians(0.5)

NOISE_PER_ROBOT = 3  # normals a robot's motion uses each tick
NOISE_PER_TICK = 2 * NOISE_PER_ROBOT + 6  # plus compass x2, beacon x2, incline x2


@dataclass
class Robot:
    pose: Pose
    drive: Drive
    command: str = "stop"
    blocked: bool = False


def step_motion(robot: Robot, others: list[Pose], arena: Arena, noise: list[float]) -> float:
    """Move ``robot`` one tick by its latched command; returns the distance actually travelled
    (negative backwards). A move that would overlap a wall, the box or the other robot is not
    made (the robot stays where it is, pressing against the obstacle)."""
    p, d = robot.pose, robot.drive
    if robot.command == "stop":
        robot.blocked = False
        return 0.0
    travel = {"move": d.move_cm, "back": -d.back_cm}.get(robot.command, 0.0)
    turn = {"turn_left": d.turn_rad, "turn_right": -d.turn_rad}.get(robot.command, 0.0)
    travel *= 1.0 + WHEEL_NOISE * noise[0]
    turn *= 1.0 + WHEEL_NOISE * noise[1]
    if travel:
        turn += DRIFT_NOISE * noise[2]
    heading = _wrap(p.heading + turn)
    dx, dy = math.cos(heading), math.sin(heading)
    robot.blocked = bool(travel) and not _free(p.x + travel * dx, p.y + travel * dy, others,
                                               arena)
    if robot.blocked:  # go as far as contact: halve the step until it fits
        low, high = 0.0, 1.0
        for _ in range(8):
            mid = (low + high) / 2
            if _free(p.x + mid * travel * dx, p.y + mid * travel * dy, others, arena):
                low = mid
            else:
                high = mid
        travel *= low
    robot.pose = Pose(p.x + travel * dx, p.y + travel * dy, heading)
    return travel


def _free(x: float, y: float, others: list[Pose], arena: Arena) -> bool:
    r = ROBOT_RADIUS
    if not (r <= x <= arena.width - r and r <= y <= arena.height - r):
        return False
    if arena.box is not None and _distance_to_rect(arena.box, x, y) < r:
        return False
    return all(math.hypot(x - o.x, y - o.y) >= 2 * r for o in others)


def bumpers(pose: Pose, others: list[Pose], arena: Arena) -> tuple[bool, bool]:
    """(left, right) halves of the front bumper: pressed by anything touching the front rim.

    A contact within 15 degrees of dead ahead presses both halves."""
    left = right = False
    for angle in _contacts(pose, others, arena):
        rel = _wrap(angle - pose.heading)
        if abs(rel) > math.pi / 2:
            continue
        if rel >= -math.radians(15.0):
            left = True
        if rel <= math.radians(15.0):
            right = True
    return left, right


def _contacts(pose: Pose, others: list[Pose], arena: Arena) -> list[float]:
    """Directions (absolute angles) of everything within CONTACT_MARGIN of the rim."""
    reach = ROBOT_RADIUS + CONTACT_MARGIN
    x, y = pose.x, pose.y
    found: list[float] = []
    if reach < x < arena.width - reach and reach < y < arena.height - reach and all(
            abs(o.x - x) > 2 * reach or abs(o.y - y) > 2 * reach for o in others) and (
            arena.box is None or not (arena.box.x - reach < x < arena.box.x + arena.box.width
                                      + reach and arena.box.y - reach < y < arena.box.y
                                      + arena.box.height + reach)):
        return found  # nothing within reach: the usual case
    for gap, angle in ((x, math.pi), (arena.width - x, 0.0), (y, -math.pi / 2),
                       (arena.height - y, math.pi / 2)):
        if gap <= reach:
            found.append(angle)
    if arena.box is not None and _distance_to_rect(arena.box, x, y) <= reach:
        cx, cy = _closest_in_rect(arena.box, x, y)
        found.append(math.atan2(cy - y, cx - x))
    for o in others:
        if math.hypot(o.x - x, o.y - y) <= 2 * ROBOT_RADIUS + CONTACT_MARGIN:
            found.append(math.atan2(o.y - y, o.x - x))
    return found


def floor_height(arena: Arena, x: float, y: float) -> float:
    total = 0.0
    for h in arena.hills:
        u = (math.hypot(x - h.x, y - h.y) - h.top) / h.flank
        total += h.height * (1.0 if u <= 0 else 0.0 if u >= 1 else 1 - u * u * (3 - 2 * u))
    return total


def pitch(arena: Arena, pose: Pose) -> float:
    """The slope along the robot's heading, in radians (positive: nose up)."""
    rise = 0.0
    for h in arena.hills:
        dx, dy = pose.x - h.x, pose.y - h.y
        d = math.hypot(dx, dy)
        u = (d - h.top) / h.flank
        if 0.0 < u < 1.0 and d > 0:
            fall = h.height * 6 * u * (1 - u) / h.flank  # height lost per cm outwards
            rise -= fall * (dx * math.cos(pose.heading) + dy * math.sin(pose.heading)) / d
    return math.atan(rise)


def under_lamp(arena: Arena, pose: Pose) -> bool:
    lamp = arena.lamp
    return lamp is not None and math.hypot(pose.x - lamp.x, pose.y - lamp.y) <= lamp.radius


def on_foil(arena: Arena, pose: Pose) -> bool:
    """The reflectance sensor looks at the floor under the robot's centre."""
    return arena.foil is not None and arena.foil.contains(pose.x, pose.y)


def compass_bearing(heading: float) -> float:
    """Degrees clockwise from north, in [0, 360)."""
    return (90.0 - math.degrees(heading)) % 360.0


def _distance_to_rect(rect: Rect, x: float, y: float) -> float:
    cx, cy = _closest_in_rect(rect, x, y)
    return math.hypot(x - cx, y - cy)


def _closest_in_rect(rect: Rect, x: float, y: float) -> tuple[float, float]:
    return (min(max(x, rect.x), rect.x + rect.width), min(max(y, rect.y), rect.y + rect.height))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


wrap = _wrap
