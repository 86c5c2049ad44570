"""The paper's Table 1 state vector, computed from raw sensor readings only.

Nothing here sees the world: the inputs are the eight proximity and eight ambient readings, the
camera frame and the gripper's own sensors. The pre-processing is the paper's: the IR readings
are formed into vectors and the camera line is reduced to bar statistics (zero when no bars).
"""

from __future__ import annotations

import math

from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.sensors import CameraFrame

PRIMITIVES = ("forward", "backward", "turn_right", "turn_left",
              "raise_arm", "lower_arm", "open_gripper", "close_gripper")
STATE_FEATURES = ("repulsive_force", "repulsive_angle", "light_distance", "light_angle",
                  "bars_seen", "bar_size", "bar_std", "arm_up", "gripper_open",
                  "object_in_gripper", "resistivity")

_UNIT = tuple((math.cos(a), math.sin(a)) for a in B.IR_ANGLES)


def repulsive(proximity: list[int]) -> tuple[float, float]:
    """Magnitude and bearing of the IR vector (sum of readings along the sensor directions).

    The bearing is where the obstacles are (0 = straight ahead, + = left); the repulsion pushes
    the other way. Reporting the obstacle side keeps the angle continuous for the obstacle dead
    ahead, the case that matters most when approaching things. Readings at or below the noise
    floor count as nothing, so free space gives exactly (0, 0).
    """
    vx = vy = 0.0
    for k in range(8):
        v = proximity[k]
        if v > B.IR_FLOOR:
            ux, uy = _UNIT[k]
            vx += v * ux
            vy += v * uy
    if vx == 0.0 and vy == 0.0:
        return 0.0, 0.0
    return math.hypot(vx, vy), math.atan2(vy, vx)


def light(ambient: list[int]) -> tuple[float, float]:
    """Estimated distance (cm) and bearing (rad) of a lit lamp from the ambient readings.

    Each sensor's drop below the dark level is a vector along its direction; their sum gives the
    bearing. The brightest sensor's drop, corrected for how far it faces away from that bearing,
    inverts the intensity model to a distance. No light: (LIGHT_MAX_DISTANCE, 0).
    """
    vx = vy = 0.0
    best_drop, best_k = 0.0, -1
    for k in range(8):
        drop = B.AMBIENT_DARK - ambient[k]
        if drop > B.LIGHT_FLOOR:
            ux, uy = _UNIT[k]
            vx += drop * ux
            vy += drop * uy
            if drop > best_drop:
                best_drop, best_k = drop, k
    if best_k < 0:
        return B.LIGHT_MAX_DISTANCE, 0.0
    bearing = math.atan2(vy, vx)
    ux, uy = _UNIT[best_k]
    facing = ux * math.cos(bearing) + uy * math.sin(bearing)
    gain = B.LIGHT_DIFFUSE + (1.0 - B.LIGHT_DIFFUSE) * max(facing, 0.0)
    intensity = best_drop / (B.AMBIENT_SPAN * gain)
    if intensity >= 1.0:
        return B.ROBOT_RADIUS, bearing
    distance = B.LIGHT_D0 * math.sqrt(1.0 / intensity - 1.0) + B.ROBOT_RADIUS
    return min(distance, B.LIGHT_MAX_DISTANCE), bearing


def bars(frame: CameraFrame) -> tuple[float, float, float]:
    """Number of dark runs on the camera line, their mean width and std-dev (pixels)."""
    if frame.darkest() > B.BAR_THRESHOLD:
        return 0.0, 0.0, 0.0
    widths = []
    run = 0
    for v in frame.pixels():
        if v < B.BAR_THRESHOLD:
            run += 1
        elif run:
            widths.append(run)
            run = 0
    if run:
        widths.append(run)
    n = len(widths)
    mean = sum(widths) / n
    var = sum((w - mean) ** 2 for w in widths) / n
    return float(n), mean, math.sqrt(var)


def state_features(proximity: list[int], ambient: list[int], frame: CameraFrame,
                   arm_up: bool, gripper_open: bool, object_present: bool,
                   resistivity: float) -> list[float]:
    """Table 1, in STATE_FEATURES order."""
    force, angle = repulsive(proximity)
    distance, bearing = light(ambient)
    seen, size, std = bars(frame)
    return [force, angle, distance, bearing, seen, size, std, float(arm_up),
            float(gripper_open), float(object_present), resistivity]
