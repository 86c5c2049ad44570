"""The K213 linear camera: 64 grey pixels over 36 degrees, seeing the containers' bar codes.

Containers are drawn as white drums whose bar code faces the robot, over a grey background;
pixels integrate coverage. Noise comes from the simulator's pre-drawn normals (see sensors.py).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robota_teach.sim.khepera import body as B

_INF = float("inf")
_NPIX = B.CAMERA_PIXELS
_HALF_FOV = B.CAMERA_FOV / 2.0
_PER_RADIAN = 1.0 / B.PIXEL_ANGLE
_COS_HALF, _SIN_HALF = math.cos(_HALF_FOV), math.sin(_HALF_FOV)


class CameraFrame:
    """One K213 image: 64 grey levels 0..255, pixel 0 at the left edge (+18 degrees).

    Kept as noiseless base levels plus the noise it will add, and only turned into pixels when
    read: while nothing is in view every base level is the background, so the darkest pixel
    follows from the smallest noise value alone, with exactly the same result. Levels are
    rounded half up and clamped to 0..255.
    """

    __slots__ = ("_base", "_noise", "_block", "_at", "_bytes", "_barred")

    def __init__(self, base: list[float] | None, noise: list[float], block: np.ndarray,
                 at: int, barred: list[int] | None = None) -> None:
        self._base = base
        # Pixels that may be darker than the background; None means "any of them".
        self._barred = barred
        self._noise = noise  # the same normals as ``block``, as a list for scalar reads
        self._block = block
        self._at = at
        self._bytes: bytes | None = None

    def to_state(self) -> dict[str, Any]:
        """The frame without its noise block: ``from_state`` rebuilds it on the same block."""
        return {"base": self._base, "barred": self._barred, "at": self._at}

    @classmethod
    def from_state(cls, data: dict[str, Any], noise: list[float], block: np.ndarray
                   ) -> CameraFrame:
        return cls(data["base"], noise, block, int(data["at"]), data["barred"])

    def pixel_bytes(self) -> bytes:
        """The 64 pixels as bytes (one grey level each)."""
        if self._bytes is None:
            v = self._block[self._at:self._at + _NPIX] * B.CAMERA_NOISE
            v += _BACKGROUND_HALF if self._base is None else self._base
            if self._base is not None:
                v += 0.5
            np.clip(v, 0.0, 255.5, out=v)
            self._bytes = v.astype(np.uint8).tobytes()  # truncation: rounds half up
        return self._bytes

    def pixels(self) -> list[int]:
        return list(self.pixel_bytes())

    def dark_flags(self) -> bytes:
        """One byte per pixel, b"1" where the pixel is darker than BAR_DARK_BELOW, else b"0".

        Exactly ``pixel_bytes()`` thresholded, but computed only for the pixels that can be that
        dark given the most negative noise in the frame, with the same arithmetic as
        ``pixel_bytes``.
        """
        if self._bytes is not None:
            return self._bytes.translate(_DARK)
        nz, at, s = self._noise, self._at, B.CAMERA_NOISE
        low = min(nz[at:at + _NPIX]) * s
        if self._base is None:
            if low + _BG_HALF >= _DARK_LEVEL:
                return _ALL_LIGHT
            return self.pixel_bytes().translate(_DARK)
        limit = _DARK_LEVEL - 0.5 - low + 1e-6  # base levels from here up cannot turn dark
        base = self._base
        candidates = (self._barred if self._barred is not None and limit <= _LIGHTEST_UNBARRED
                      else range(_NPIX))
        flags = bytearray(_ALL_LIGHT)
        for i in candidates:
            b = base[i]
            if b < limit:
                t = nz[at + i] * s
                t += b
                t += 0.5
                if t < _DARK_LEVEL:
                    flags[i] = 49
        return bytes(flags)


_BG_HALF = B.GREY_BACKGROUND + 0.5
_BACKGROUND_HALF = np.full(B.CAMERA_PIXELS, _BG_HALF)
_DARK_LEVEL = float(B.BAR_DARK_BELOW)
_DARK = bytes(49 if level < B.BAR_DARK_BELOW else 48 for level in range(256))  # b"1" / b"0"
_ALL_LIGHT = b"0" * B.CAMERA_PIXELS
_LIGHTEST_UNBARRED = min(B.GREY_BACKGROUND, B.GREY_CONTAINER)


def camera(x: float, y: float, ch: float, sh: float,
           containers: list[tuple[float, float, tuple[int, ...]]],
           boxes: list[tuple[float, float, float, float]],
           noise: list[float], block: np.ndarray, ni: int) -> tuple[CameraFrame, int]:
    """Render the containers in view (white drums with dark bars) over a grey background."""
    seen = []
    for cx, cy, code in containers:
        vx, vy = cx - x, cy - y
        fwd = ch * vx + sh * vy
        if fwd < 0.0:  # behind the robot: the view is only 36 degrees wide
            continue
        lat = -sh * vx + ch * vy
        # Cheap reject of a drum wholly outside the 36-degree wedge: its distance from the
        # wedge's edge, |lat| cos 18 - fwd sin 18, is more than its radius (the exact test below
        # says the same, so this only saves the trigonometry).
        if (lat if lat > 0.0 else -lat) * _COS_HALF - fwd * _SIN_HALF > B.CONTAINER_RADIUS + 1e-6:
            continue
        dist = math.sqrt(vx * vx + vy * vy)
        half = math.asin(min(1.0, B.CONTAINER_RADIUS / dist))
        bearing = math.atan2(lat, fwd)
        if abs(bearing) - half < B.CAMERA_FOV / 2 and _clear(x, y, cx, cy, dist, containers,
                                                              boxes):
            seen.append((dist, bearing, half, code))
    if not seen:
        return CameraFrame(None, noise, block, ni), ni + B.CAMERA_PIXELS
    base = [B.GREY_BACKGROUND] * B.CAMERA_PIXELS
    barred: set[int] = set()  # pixels a bar was painted on; the others are 170 or lighter
    for dist, bearing, half, code in sorted(seen, reverse=True):
        _fill(base, bearing + half, bearing - half, B.GREY_CONTAINER)
        face = max(dist - B.CONTAINER_RADIUS, 0.5)
        units = sum(code) + len(code) - 1
        u = units * B.BAR_UNIT / 2.0
        for width in code:
            u_end = u - width * B.BAR_UNIT
            barred.update(_fill(base, bearing + math.atan(u / face),
                                bearing + math.atan(u_end / face), B.GREY_BAR))
            u = u_end - B.BAR_UNIT
    return CameraFrame(base, noise, block, ni, sorted(barred)), ni + B.CAMERA_PIXELS


def _fill(base: list[float], left: float, right: float, grey: float) -> range:
    """Paint the angular interval [right, left] (robot frame, + is left), by pixel coverage.

    Returns the pixels touched."""
    p0 = (_HALF_FOV - left) * _PER_RADIAN
    p1 = (_HALF_FOV - right) * _PER_RADIAN
    if p1 <= 0.0 or p0 >= _NPIX or p1 <= p0:
        return range(0)
    i0 = int(p0) if p0 > 0.0 else 0
    i1 = int(p1) if p1 < _NPIX else _NPIX - 1  # pixel holding the right edge
    if i0 == i1:
        base[i0] += (grey - base[i0]) * (min(p1, i0 + 1.0) - max(p0, float(i0)))
        return range(i0, i0 + 1)
    first = i0 + 1.0 - p0 if p0 > i0 else 1.0
    base[i0] += (grey - base[i0]) * first
    if i1 > i0 + 1:
        base[i0 + 1:i1] = [grey] * (i1 - i0 - 1)
    last = p1 - i1 if p1 < i1 + 1.0 else 1.0
    base[i1] += (grey - base[i1]) * last
    return range(i0, i1 + 1)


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


def _ray_box(sx: float, sy: float, dx: float, dy: float,
             x0: float, y0: float, x1: float, y1: float) -> float:
    """Slab test: distance to an axis-aligned box along a unit ray (inf if missed)."""
    if dx > 1e-12 or dx < -1e-12:
        tn = (x0 - sx) / dx
        tf = (x1 - sx) / dx
        if tn > tf:
            tn, tf = tf, tn
    elif x0 <= sx <= x1:
        tn, tf = -_INF, _INF
    else:
        return _INF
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
        return _INF
    if tf < 0.0 or tn > tf:
        return _INF
    return tn if tn > 0.0 else 0.0
