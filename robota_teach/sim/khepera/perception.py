"""The paper's Table 1 state vector, computed from raw sensor readings only.

Nothing here sees the world: the inputs are the eight proximity and eight ambient readings, the
camera frame and the gripper's own sensors. The pre-processing is the paper's: the IR readings
are formed into vectors and the camera line is reduced to bar statistics (zero when no bars).
"""

from __future__ import annotations

import math

from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.camera import CameraFrame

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
    floor = B.IR_FLOOR
    if max(proximity) <= floor:
        return 0.0, 0.0
    vx = vy = 0.0
    for v, (ux, uy) in zip(proximity, _UNIT, strict=True):
        if v > floor:
            vx += v * ux
            vy += v * uy
    if vx == 0.0 and vy == 0.0:
        return 0.0, 0.0
    return math.hypot(vx, vy), math.atan2(vy, vx)


def light(ambient: list[int]) -> tuple[float, float]:
    """Estimated distance (cm) and bearing (rad) of a lit lamp from the ambient readings.

    A sensor's drop below the dark level is ``I * SPAN * (diffuse + (1 - diffuse) cos+)`` for a
    lamp of intensity I at the angle between the sensor's axis and the lamp. The smallest drop is
    the diffuse part (some sensor always faces more than 90 degrees away); what remains is linear
    in (cos, sin) of the bearing over the sensors that face the lamp, so a least-squares fit over
    them gives the bearing without the bias of the uneven sensor spacing, and the fitted amplitude
    plus the diffuse part inverts the intensity model to a distance.
    No light detected: (LIGHT_MAX_DISTANCE, 0).
    """
    if B.AMBIENT_DARK - min(ambient) <= B.LIGHT_FLOOR:  # the largest drop
        return B.LIGHT_MAX_DISTANCE, 0.0
    drops = [B.AMBIENT_DARK - v for v in ambient]
    base = min(drops)
    sxx = sxy = syy = sxr = syr = 0.0
    n = 0
    for k in range(8):
        rel = drops[k] - base
        if rel > B.LIGHT_REL_FLOOR:
            c, s = _UNIT[k]
            sxx += c * c
            sxy += c * s
            syy += s * s
            sxr += c * rel
            syr += s * rel
            n += 1
    det = sxx * syy - sxy * sxy
    if n >= 2 and det > 1e-9:
        a = (syy * sxr - sxy * syr) / det
        b = (sxx * syr - sxy * sxr) / det
    else:
        a, b = sxr, syr  # one sensor (or none) stands out: take its direction
    amplitude = math.hypot(a, b)
    bearing = math.atan2(b, a) if amplitude > 0.0 else 0.0
    intensity = (amplitude + max(base, 0.0)) / B.AMBIENT_SPAN
    if intensity >= 1.0:
        return B.ROBOT_RADIUS, bearing
    distance = B.LIGHT_D0 * math.sqrt(1.0 / intensity - 1.0) + B.ROBOT_RADIUS
    return min(distance, B.LIGHT_MAX_DISTANCE), bearing


def bars(frame: CameraFrame) -> tuple[float, float, float]:
    """Number of dark runs on the camera line, their mean width and std-dev (pixels)."""
    flags = frame.dark_flags()
    if b"1" not in flags:
        return 0.0, 0.0, 0.0
    widths = [len(run) for run in flags.split(b"0") if run]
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
