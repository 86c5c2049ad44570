"""The encoding of a landmark's polar co-ordinates into DRAMA units, and back.

The learner's odometry (wheel travel, with the compass for the heading) keeps an estimate of
its position. When a landmark feature is sensed, the locator forwards that position as polar
co-ordinates from the learner's start point: two ``dist`` units (the two rings, ``RING_CM``
wide, whose centres are nearest) and two ``bearing`` units (the two nearest sectors,
``SECTOR_DEG`` wide, clockwise from north). Both fall again when
the feature does. Decoding a recall takes the mean of the recalled rings' centres and the
circular mean of the recalled sectors' centres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

RING_CM = 20.0
SECTOR_DEG = 15.0


@dataclass(frozen=True)
class PlaceCode:
    rings: int
    ring_cm: float = RING_CM
    sector_deg: float = SECTOR_DEG

    @property
    def sectors(self) -> int:
        return int(round(360.0 / self.sector_deg))

    def dist_unit(self, ring: int) -> str:
        low = ring * self.ring_cm
        return f"dist:{low:03.0f}-{low + self.ring_cm:03.0f}"

    def bearing_unit(self, sector: int) -> str:
        low = sector * self.sector_deg
        return f"bearing:{low:03.0f}-{low + self.sector_deg:03.0f}"

    def units(self) -> list[str]:
        return ([self.dist_unit(r) for r in range(self.rings)]
                + [self.bearing_unit(s) for s in range(self.sectors)])

    def encode(self, dx: float, dy: float) -> tuple[str, ...]:
        """The units of a point ``(dx, dy)`` cm from the start (y is north): the two rings and
        the two sectors whose centres are nearest (a coarse population code, so that points a
        little apart still share units)."""
        r = math.hypot(dx, dy)
        bearing = math.degrees(math.atan2(dx, dy)) % 360.0
        rings = _nearest_two(r / self.ring_cm, self.rings, wrap=False)
        sectors = _nearest_two(bearing / self.sector_deg, self.sectors, wrap=True)
        return (*(self.dist_unit(k) for k in rings), *(self.bearing_unit(k) for k in sectors))

    def decode(self, units: list[str], weights: list[float] | None = None
               ) -> tuple[float, float] | None:
        """The point (dx, dy) a recall of dist and bearing units stands for: the mean of the
        rings' centres and the circular mean of the sectors' centres, each unit weighted (by
        default equally); None if either co-ordinate was not recalled."""
        w = weights if weights is not None else [1.0] * len(units)
        radii = [(_centre(u), k) for u, k in zip(units, w, strict=True) if u.startswith("dist:")]
        angles = [(math.radians(_centre(u)), k) for u, k in zip(units, w, strict=True)
                  if u.startswith("bearing:")]
        if not radii or not angles:
            return None
        r = sum(c * k for c, k in radii) / sum(k for _c, k in radii)
        b = math.atan2(sum(math.sin(a) * k for a, k in angles),
                       sum(math.cos(a) * k for a, k in angles))
        return r * math.sin(b), r * math.cos(b)


def rings_for(width: float, height: float, ring_cm: float = RING_CM) -> int:
    """Enough rings to cover any point of a ``width`` x ``height`` arena from any start."""
    return int(math.ceil(math.hypot(width, height) / ring_cm))


def _nearest_two(position: float, count: int, wrap: bool) -> tuple[int, int]:
    """The two bins whose centres are nearest to ``position`` (in bin widths), in order."""
    low = int(math.floor(position - 0.5))
    pair = (low, low + 1)
    if wrap:
        return (pair[0] % count, pair[1] % count)
    first = min(max(pair[0], 0), count - 2)
    return (first, first + 1)


def _centre(unit: str) -> float:
    low, high = unit.split(":", 1)[1].split("-")
    return (float(low) + float(high)) / 2.0
