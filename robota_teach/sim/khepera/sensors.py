"""Raw sensor models: IR proximity and IR ambient light (the K213 camera is in camera.py).

Written with scalar ``math`` on purpose: for eight sensors and a handful of shapes it is several
times faster than numpy, and the simulator must run well over 20,000 steps a second. Noise comes
from a list of standard normals that the simulator draws from its one seeded Generator; every
function takes the list and an index and returns the index past what it used.

Geometry arguments: ``boxes`` are ``(x0, y0, x1, y1)``, ``circles`` are ``(cx, cy, r)``,
``ch, sh`` the cosine and sine of the robot's heading.
"""

from __future__ import annotations

import math

from robota_teach.sim.khepera import body as B

_R = B.ROBOT_RADIUS
_IR_REACH = B.ROBOT_RADIUS + B.IR_RANGE
_IR_NUM = B.IR_M * (B.IR_C - B.IR_X0 * B.IR_X0)
# Per sensor: position and facing in the robot frame, then its rays (dx, dy, weight).
SENSOR_LOCAL = tuple((_R * math.cos(a), _R * math.sin(a), math.cos(a), math.sin(a))
                     for a in B.IR_ANGLES)
_RAYS_LOCAL = tuple(tuple((math.cos(a + o), math.sin(a + o), w)
                          for o, w in zip(B.IR_RAY_OFFSETS, B.IR_RAY_WEIGHTS, strict=True))
                    for a in B.IR_ANGLES)
_INF = float("inf")
_FACING = tuple((fx, fy) for _, _, fx, fy in SENSOR_LOCAL)
_TWO_R = 2.0 * B.ROBOT_RADIUS
_SPREAD = max(abs(o) for o in B.IR_RAY_OFFSETS)
_COS_SPREAD, _SIN_SPREAD = math.cos(_SPREAD), math.sin(_SPREAD)
_IR_B, _IR_CC = -2.0 * B.IR_X0, B.IR_C
_TAN_SPREAD, _SEC_SPREAD = math.tan(_SPREAD), 1.0 / math.cos(_SPREAD)
_NOISE_ABS, _NOISE_REL, _IR_MAX = B.IR_NOISE_ABS, B.IR_NOISE_REL, B.IR_MAX


def ir_proximity(x: float, y: float, ch: float, sh: float, width: float, height: float,
                 boxes: list[tuple[float, float, float, float]],
                 circles: list[tuple[float, float, float]],
                 noise: list[float], ni: int) -> tuple[list[int], int]:
    """Eight proximity readings 0..1023 (KiKS order), each the weighted sum of three rays."""
    reach = _IR_REACH
    walls = x < reach or y < reach or width - x < reach or height - y < reach
    near_boxes = [b for b in boxes
                  if b[0] - reach < x < b[2] + reach and b[1] - reach < y < b[3] + reach]
    near_circles = [c for c in circles
                    if (c[0] - x) ** 2 + (c[1] - y) ** 2 < (reach + c[2]) ** 2]
    if not (walls or near_boxes or near_circles):
        return [int(v + 0.5) if v > 0.0 else 0
                for v in [n * _NOISE_ABS for n in noise[ni:ni + 8]]], ni + 8
    out = []
    shapes = bool(near_boxes or near_circles)
    rng_ = B.IR_RANGE
    # Each shape as a disc for the cone test: boxes by their bounding circle (conservative).
    discs: list[tuple[float, float, float, tuple[float, float, float, float] | None]] = []
    for b in near_boxes:
        hw, hh = (b[2] - b[0]) * 0.5, (b[3] - b[1]) * 0.5
        discs.append((b[0] + hw, b[1] + hh, math.sqrt(hw * hw + hh * hh), b))
    for c in near_circles:
        discs.append((c[0], c[1], c[2], None))
    for (lx, ly, fx, fy), rays, nz in zip(SENSOR_LOCAL, _RAYS_LOCAL, noise[ni:ni + 8],
                                          strict=True):
        sx = x + ch * lx - sh * ly
        sy = y + sh * lx + ch * ly
        east = west = north = south = False
        if walls:
            # A wall is worth casting at if it is in range and one of the rays, which lie
            # within +-15 degrees of the axis, can point at it steeply enough to reach it.
            ax = ch * fx - sh * fy
            ay = sh * fx + ch * fy
            # The largest component towards a wall of rays within +-15 degrees of the axis:
            # 1 if the axis is within 15 degrees of the wall's normal, else that of the edge ray.
            abs_x = ax if ax > 0.0 else -ax
            abs_y = ay if ay > 0.0 else -ay
            p = width - sx
            if p < rng_:
                east = p < rng_ * (1.0 if ax >= _COS_SPREAD
                                   else ax * _COS_SPREAD + abs_y * _SIN_SPREAD) + 1e-9
            if sx < rng_:
                west = sx < rng_ * (1.0 if -ax >= _COS_SPREAD
                                    else -ax * _COS_SPREAD + abs_y * _SIN_SPREAD) + 1e-9
            p = height - sy
            if p < rng_:
                north = p < rng_ * (1.0 if ay >= _COS_SPREAD
                                    else ay * _COS_SPREAD + abs_x * _SIN_SPREAD) + 1e-9
            if sy < rng_:
                south = sy < rng_ * (1.0 if -ay >= _COS_SPREAD
                                     else -ay * _COS_SPREAD + abs_x * _SIN_SPREAD) + 1e-9
        sensor_boxes, sensor_circles = near_boxes, near_circles
        if shapes:  # only the shapes this sensor's cone can reach
            if not walls:
                ax = ch * fx - sh * fy
                ay = sh * fx + ch * fy
            sensor_boxes, sensor_circles = [], []
            # A disc is reachable if it comes within range along the axis and within the cone
            # widened by its radius (conservative: it may still be missed by the three rays).
            for cx, cy, r, box in discs:
                ox = cx - sx
                oy = cy - sy
                along = ox * ax + oy * ay
                if along < -r or along > rng_ + r:
                    continue
                across = ox * ay - oy * ax
                if (across if across > 0.0 else -across) <= \
                        (along if along > 0.0 else 0.0) * _TAN_SPREAD + r * _SEC_SPREAD:
                    if box is None:
                        sensor_circles.append((cx, cy, r))
                    else:
                        sensor_boxes.append(box)
        total = 0.0
        if sensor_boxes or sensor_circles:
            total = _shape_rays(sx, sy, ch, sh, rays, east, west, north, south, width, height,
                                sensor_boxes, sensor_circles)
        elif east or west or north or south:
            # Walls only: work out just the ray components towards the walls in reach.
            ew = east or west
            ns = north or south
            for rx, ry, w in rays:
                d = rng_
                if ew:
                    dx = ch * rx - sh * ry
                    if east and dx > 1e-12:
                        t = (width - sx) / dx
                        d = t if t < d else d
                    elif west and dx < -1e-12:
                        t = -sx / dx
                        d = t if t < d else d
                if ns:
                    dy = sh * rx + ch * ry
                    if north and dy > 1e-12:
                        t = (height - sy) / dy
                        d = t if t < d else d
                    elif south and dy < -1e-12:
                        t = -sy / dy
                        d = t if t < d else d
                if d < rng_:
                    total += w * _IR_NUM / (d * d + _IR_B * d + _IR_CC)
        v = total + nz * (_NOISE_ABS + _NOISE_REL * total)
        out.append(0 if v <= 0.0 else (_IR_MAX if v >= _IR_MAX else int(v + 0.5)))
    return out, ni + 8


def _shape_rays(sx: float, sy: float, ch: float, sh: float,
                rays: tuple[tuple[float, float, float], ...],
                east: bool, west: bool, north: bool, south: bool, width: float, height: float,
                boxes: list[tuple[float, float, float, float]],
                circles: list[tuple[float, float, float]]) -> float:
    """Noiseless reading of one sensor whose rays may meet shapes as well as walls."""
    total = 0.0
    rng_ = B.IR_RANGE
    for rx, ry, w in rays:
        dx = ch * rx - sh * ry
        dy = sh * rx + ch * ry
        d = rng_
        if east and dx > 1e-12:
            t = (width - sx) / dx
            d = t if t < d else d
        elif west and dx < -1e-12:
            t = -sx / dx
            d = t if t < d else d
        if north and dy > 1e-12:
            t = (height - sy) / dy
            d = t if t < d else d
        elif south and dy < -1e-12:
            t = -sy / dy
            d = t if t < d else d
        d = _cast_shapes(sx, sy, dx, dy, d, boxes, circles)
        if d < rng_:
            d = d if d > 0.0 else 0.0
            total += w * _IR_NUM / (d * d + _IR_B * d + _IR_CC)
    return total


def _cast_shapes(sx: float, sy: float, dx: float, dy: float, best: float,
                 boxes: list[tuple[float, float, float, float]],
                 circles: list[tuple[float, float, float]]) -> float:
    """Distance along a unit ray to the nearest box or circle, if nearer than ``best``."""
    for x0, y0, x1, y1 in boxes:  # slab test, as _ray_box, inlined for speed
        if dx > 1e-12 or dx < -1e-12:
            tn = (x0 - sx) / dx
            tf = (x1 - sx) / dx
            if tn > tf:
                tn, tf = tf, tn
        elif x0 <= sx <= x1:
            tn, tf = -_INF, _INF
        else:
            continue
        if dy > 1e-12 or dy < -1e-12:
            ta = (y0 - sy) / dy
            tb = (y1 - sy) / dy
            if ta > tb:
                ta, tb = tb, ta
            if ta > tn:
                tn = ta
            if tb < tf:
                tf = tb
        elif not y0 <= sy <= y1:
            continue
        if tf >= 0.0 and tn <= tf:
            t = tn if tn > 0.0 else 0.0
            if t < best:
                best = t
    for cx, cy, r in circles:
        ox = cx - sx
        oy = cy - sy
        b = ox * dx + oy * dy
        if b <= 0.0:
            continue
        disc = b * b - (ox * ox + oy * oy - r * r)
        if disc >= 0.0:
            t = b - math.sqrt(disc)
            t = t if t > 0.0 else 0.0
            if t < best:
                best = t
    return best


def ambient(x: float, y: float, ch: float, sh: float, lamp: tuple[float, float] | None,
            lamp_on: bool, noise: list[float], ni: int) -> tuple[list[int], int]:
    """Eight ambient readings: about 500 in the dark, down to about 50 facing a close lamp."""
    dark, spread = B.AMBIENT_DARK, B.AMBIENT_NOISE
    if lamp is None or not lamp_on:
        return [int(dark + n * spread + 0.5) for n in noise[ni:ni + 8]], ni + 8
    # The lamp in the robot frame; sensor k sits at R f_k on the rim, facing f_k, so the squared
    # distance from sensor to lamp is |v|^2 + R^2 - 2 R (v . f_k).
    wx, wy = lamp[0] - x, lamp[1] - y
    vx, vy = ch * wx + sh * wy, ch * wy - sh * wx
    v2 = vx * vx + vy * vy + _R * _R
    inv_d0 = 1.0 / (B.LIGHT_D0 * B.LIGHT_D0)
    diffuse = B.AMBIENT_SPAN * B.LIGHT_DIFFUSE
    direct = B.AMBIENT_SPAN * (1.0 - B.LIGHT_DIFFUSE)
    out = []
    for (fx, fy), n in zip(_FACING, noise[ni:ni + 8], strict=True):
        dot = vx * fx + vy * fy
        d2 = v2 - _TWO_R * dot
        along = dot - _R  # (lamp - sensor) . f_k
        if along > 0.0:
            facing = along / math.sqrt(d2)
            lit = (diffuse + direct * (facing if facing < 1.0 else 1.0)) / (1.0 + d2 * inv_d0)
        else:
            lit = diffuse / (1.0 + d2 * inv_d0)
        v = dark - lit + n * spread
        out.append(0 if v <= 0.0 else int(v + 0.5))
    return out, ni + 8
