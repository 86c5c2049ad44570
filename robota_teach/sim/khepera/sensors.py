"""Raw sensor models: IR proximity, IR ambient light, the K213 linear camera.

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


def ir_response(distance: float) -> float:
    """Noiseless reading of one ray at ``distance`` cm from the sensor (Enki's curve)."""
    if distance >= B.IR_RANGE:
        return 0.0
    return _IR_NUM / (distance * distance - 2.0 * B.IR_X0 * distance + B.IR_C)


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
    out = []
    if not (walls or near_boxes or near_circles):
        for k in range(8):
            v = noise[ni + k] * B.IR_NOISE_ABS
            out.append(int(v + 0.5) if v > 0.0 else 0)
        return out, ni + 8
    for k in range(8):
        lx, ly, _, _ = SENSOR_LOCAL[k]
        sx = x + ch * lx - sh * ly
        sy = y + sh * lx + ch * ly
        total = 0.0
        for rx, ry, w in _RAYS_LOCAL[k]:
            dx = ch * rx - sh * ry
            dy = sh * rx + ch * ry
            d = _cast(sx, sy, dx, dy, walls, width, height, near_boxes, near_circles)
            if d < B.IR_RANGE:
                total += w * _IR_NUM / (d * d - 2.0 * B.IR_X0 * d + B.IR_C)
        v = total + noise[ni + k] * (B.IR_NOISE_ABS + B.IR_NOISE_REL * total)
        out.append(0 if v <= 0.0 else (B.IR_MAX if v >= B.IR_MAX else int(v + 0.5)))
    return out, ni + 8


def _cast(sx: float, sy: float, dx: float, dy: float, walls: bool, width: float, height: float,
          boxes: list[tuple[float, float, float, float]],
          circles: list[tuple[float, float, float]]) -> float:
    """Distance along a unit ray to the first surface, or IR_RANGE if none is closer."""
    best = B.IR_RANGE
    if walls:
        if dx > 1e-12:
            t = (width - sx) / dx
            best = t if t < best else best
        elif dx < -1e-12:
            t = -sx / dx
            best = t if t < best else best
        if dy > 1e-12:
            t = (height - sy) / dy
            best = t if t < best else best
        elif dy < -1e-12:
            t = -sy / dy
            best = t if t < best else best
    for x0, y0, x1, y1 in boxes:
        t = _ray_box(sx, sy, dx, dy, x0, y0, x1, y1)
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
    return best if best > 0.0 else 0.0


def _ray_box(sx: float, sy: float, dx: float, dy: float,
             x0: float, y0: float, x1: float, y1: float) -> float:
    """Slab test: distance to an axis-aligned box along a unit ray (inf if missed)."""
    if abs(dx) > 1e-12:
        ta = (x0 - sx) / dx
        tb = (x1 - sx) / dx
        tn, tf = (ta, tb) if ta < tb else (tb, ta)
    elif x0 <= sx <= x1:
        tn, tf = -_INF, _INF
    else:
        return _INF
    if abs(dy) > 1e-12:
        ta = (y0 - sy) / dy
        tb = (y1 - sy) / dy
        if ta > tb:
            ta, tb = tb, ta
        tn = ta if ta > tn else tn
        tf = tb if tb < tf else tf
    elif not y0 <= sy <= y1:
        return _INF
    if tf < 0.0 or tn > tf:
        return _INF
    return tn if tn > 0.0 else 0.0


def ambient(x: float, y: float, ch: float, sh: float, lamp: tuple[float, float] | None,
            lamp_on: bool, noise: list[float], ni: int) -> tuple[list[int], int]:
    """Eight ambient readings: about 500 in the dark, down to about 50 facing a close lamp."""
    out = []
    if lamp is None or not lamp_on:
        for k in range(8):
            out.append(int(B.AMBIENT_DARK + noise[ni + k] * B.AMBIENT_NOISE + 0.5))
        return out, ni + 8
    lx, ly = lamp
    inv_d0 = 1.0 / (B.LIGHT_D0 * B.LIGHT_D0)
    for k in range(8):
        px, py, fx, fy = SENSOR_LOCAL[k]
        vx = lx - (x + ch * px - sh * py)
        vy = ly - (y + sh * px + ch * py)
        d2 = vx * vx + vy * vy
        d = math.sqrt(d2)
        facing = ((ch * fx - sh * fy) * vx + (sh * fx + ch * fy) * vy) / d if d > 1e-9 else 1.0
        gain = B.LIGHT_DIFFUSE + (1.0 - B.LIGHT_DIFFUSE) * (facing if facing > 0.0 else 0.0)
        v = (B.AMBIENT_DARK - B.AMBIENT_SPAN * gain / (1.0 + d2 * inv_d0)
             + noise[ni + k] * B.AMBIENT_NOISE)
        out.append(0 if v <= 0.0 else int(v + 0.5))
    return out, ni + 8


class CameraFrame:
    """One K213 image: 64 grey levels 0..255, pixel 0 at the left edge (+18 degrees).

    Kept as noiseless base levels plus the noise it will add, and only turned into the list of 64
    pixels when read: while nothing is in view every base level is the background, so the darkest
    pixel follows from the smallest noise value alone, with exactly the same result.
    """

    __slots__ = ("_base", "_noise", "_at", "_pixels")

    def __init__(self, base: list[float] | None, noise: list[float], at: int) -> None:
        self._base = base
        self._noise = noise
        self._at = at
        self._pixels: list[int] | None = None

    def pixels(self) -> list[int]:
        if self._pixels is None:
            base = self._base or [B.GREY_BACKGROUND] * B.CAMERA_PIXELS
            nz, at, s = self._noise, self._at, B.CAMERA_NOISE
            self._pixels = [_grey(base[i] + s * nz[at + i]) for i in range(B.CAMERA_PIXELS)]
        return self._pixels

    def darkest(self) -> int:
        if self._base is None and self._pixels is None:
            at = self._at
            return _grey(B.GREY_BACKGROUND + B.CAMERA_NOISE *
                         min(self._noise[at:at + B.CAMERA_PIXELS]))
        return min(self.pixels())


def _grey(v: float) -> int:
    return 0 if v <= 0.0 else (255 if v >= 255.0 else int(v + 0.5))


def camera(x: float, y: float, ch: float, sh: float,
           containers: list[tuple[float, float, tuple[int, ...]]],
           boxes: list[tuple[float, float, float, float]],
           noise: list[float], ni: int) -> tuple[CameraFrame, int]:
    """Render the containers in view (white drums with dark bars) over a grey background."""
    seen = []
    for cx, cy, code in containers:
        vx, vy = cx - x, cy - y
        fwd = ch * vx + sh * vy
        lat = -sh * vx + ch * vy
        dist = math.sqrt(vx * vx + vy * vy)
        half = math.asin(min(1.0, B.CONTAINER_RADIUS / dist))
        bearing = math.atan2(lat, fwd)
        if abs(bearing) - half < B.CAMERA_FOV / 2 and _clear(x, y, cx, cy, dist, containers,
                                                              boxes):
            seen.append((dist, bearing, half, code))
    if not seen:
        return CameraFrame(None, noise, ni), ni + B.CAMERA_PIXELS
    base = [B.GREY_BACKGROUND] * B.CAMERA_PIXELS
    for dist, bearing, half, code in sorted(seen, reverse=True):
        _fill(base, bearing + half, bearing - half, B.GREY_CONTAINER)
        face = max(dist - B.CONTAINER_RADIUS, 0.5)
        units = sum(code) + len(code) - 1
        u = units * B.BAR_UNIT / 2.0
        for width in code:
            u_end = u - width * B.BAR_UNIT
            _fill(base, bearing + math.atan(u / face), bearing + math.atan(u_end / face),
                  B.GREY_BAR)
            u = u_end - B.BAR_UNIT
    return CameraFrame(base, noise, ni), ni + B.CAMERA_PIXELS


def _fill(base: list[float], left: float, right: float, grey: float) -> None:
    """Paint the angular interval [right, left] (robot frame, + is left), by pixel coverage."""
    p0 = (B.CAMERA_FOV / 2 - left) / B.PIXEL_ANGLE
    p1 = (B.CAMERA_FOV / 2 - right) / B.PIXEL_ANGLE
    lo = max(int(math.floor(p0)), 0)
    hi = min(int(math.ceil(p1)), B.CAMERA_PIXELS)
    for i in range(lo, hi):
        cover = min(i + 1.0, p1) - max(float(i), p0)
        if cover > 0.0:
            base[i] += (grey - base[i]) * cover


def _clear(x: float, y: float, cx: float, cy: float, dist: float,
           containers: list[tuple[float, float, tuple[int, ...]]],
           boxes: list[tuple[float, float, float, float]]) -> bool:
    """True when no obstacle box or nearer container blocks the line to a container's centre."""
    dx, dy = (cx - x) / dist, (cy - y) / dist
    reach = dist - B.CONTAINER_RADIUS
    for x0, y0, x1, y1 in boxes:
        if _ray_box(x, y, dx, dy, x0, y0, x1, y1) < reach:
            return False
    for ox, oy, _ in containers:
        if ox == cx and oy == cy:
            continue
        px, py = ox - x, oy - y
        along = px * dx + py * dy
        if 0.0 < along < dist and (px * px + py * py - along * along
                                   < B.CONTAINER_RADIUS * B.CONTAINER_RADIUS):
            return False
    return True
