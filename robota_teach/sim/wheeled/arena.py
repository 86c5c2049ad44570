"""The wheeled robots' arena: plain data, its dict form, and the built-in arenas.

Centimetres; the arena spans ``[0, width] x [0, height]`` with walls all round; +y is north;
headings are radians counter-clockwise from +x (east). A rectangle's ``x, y`` is its lower-left
corner. There is at most one landmark of each kind: a ``box`` (an obstacle the bumpers feel),
a ``lamp`` (hung above the floor: the light sensor reads bright within ``radius`` of the point
under it) and a ``foil`` (an aluminium-covered floor area the reflectance sensor sees). A hill is a
round plateau ``height`` cm high and ``top`` cm in radius, with a smooth flank ``flank`` cm
wide all round (the height falls as a smoothstep from the plateau's edge to the floor).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from robota_teach.core.errors import NotFoundError, ValidationError

WORLDS_DIR = Path(__file__).resolve().parent / "worlds"
LandmarkPlace = tuple[tuple[float, float], Callable[[float, float], float]]
DEFAULT_WORLD = "hill-arena"


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    heading: float


@dataclass(frozen=True)
class Rect:
    x: float
    y: float
    width: float
    height: float

    @property
    def centre(self) -> tuple[float, float]:
        return self.x + self.width / 2, self.y + self.height / 2

    def contains(self, x: float, y: float) -> bool:
        return self.x <= x <= self.x + self.width and self.y <= y <= self.y + self.height


@dataclass(frozen=True)
class Lamp:
    x: float
    y: float
    radius: float


@dataclass(frozen=True)
class Hill:
    x: float
    y: float
    height: float
    top: float
    flank: float

    @property
    def radius(self) -> float:
        return self.top + self.flank


@dataclass(frozen=True)
class Arena:
    width: float
    height: float
    teacher: Pose
    learner: Pose
    box: Rect | None = None
    lamp: Lamp | None = None
    foil: Rect | None = None
    hills: tuple[Hill, ...] = ()

    def landmark_position(self, kind: str) -> tuple[float, float] | None:
        if kind == "box":
            return None if self.box is None else self.box.centre
        if kind == "lamp":
            return None if self.lamp is None else (self.lamp.x, self.lamp.y)
        return None if self.foil is None else self.foil.centre

    def sensed_distance(self, kind: str, x: float, y: float) -> float:
        """How far the point (x, y) is from where a robot's centre is when it senses the
        landmark: touching the box, on the foil, in the lamp's light (0 there)."""
        from robota_teach.sim.wheeled.body import ROBOT_RADIUS

        if kind == "lamp" and self.lamp is not None:
            return max(0.0, math.hypot(x - self.lamp.x, y - self.lamp.y) - self.lamp.radius)
        rect = self.box if kind == "box" else self.foil
        if rect is None:
            raise ValueError(f"the arena has no {kind}")
        cx = min(max(x, rect.x), rect.x + rect.width)
        cy = min(max(y, rect.y), rect.y + rect.height)
        gap = math.hypot(x - cx, y - cy)
        if kind == "box":
            return abs(gap - ROBOT_RADIUS) if gap > 0 else ROBOT_RADIUS
        return gap

    def landmark_places(self) -> dict[str, LandmarkPlace]:
        """Each landmark's centre and the distance from a point to where it is sensed."""
        out: dict[str, LandmarkPlace] = {}
        for kind in self.landmarks():
            centre = self.landmark_position(kind)
            assert centre is not None
            out[kind] = (centre, partial(self.sensed_distance, kind))
        return out

    def landmarks(self) -> tuple[str, ...]:
        return tuple(k for k in ("box", "lamp", "foil") if self.landmark_position(k) is not None)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "arena": {"width": self.width, "height": self.height},
            "teacher": _pose(self.teacher), "learner": _pose(self.learner),
            "hills": [vars(h).copy() for h in self.hills],
        }
        for name in ("box", "lamp", "foil"):
            value = getattr(self, name)
            if value is not None:
                out[name] = vars(value).copy()
        return out

    @classmethod
    def from_dict(cls, data: Any) -> Arena:
        """Validate and build; a ValidationError names the offending field."""
        return parse_arena(data, "world")


def _pose(p: Pose) -> dict[str, float]:
    return {"x": p.x, "y": p.y, "heading_deg": round(math.degrees(p.heading), 9)}


_TOP = {"name", "description", "arena", "teacher", "learner", "box", "lamp", "foil", "hills"}


def parse_arena(data: Any, source: str) -> Arena:
    where = _Where(source)
    table = where.table(data, "")
    where.only(table, "", _TOP)
    size = where.table(table.get("arena"), "arena")
    where.only(size, "arena", {"width", "height"})
    width = where.number(size, "arena", "width", 50.0, 5000.0)
    height = where.number(size, "arena", "height", 50.0, 5000.0)
    box = _rect(where, table, "box", width, height)
    foil = _rect(where, table, "foil", width, height)
    lamp = None
    if "lamp" in table:
        raw = where.table(table["lamp"], "lamp")
        where.only(raw, "lamp", {"x", "y", "radius"})
        lamp = Lamp(where.number(raw, "lamp", "x", 0.0, width),
                    where.number(raw, "lamp", "y", 0.0, height),
                    where.number(raw, "lamp", "radius", 5.0, 500.0))
    hills = []
    raw_hills = table.get("hills", [])
    if not isinstance(raw_hills, list | tuple):
        raise where.fail("hills", "must be a list of [[hills]] tables")
    for n, raw in enumerate(raw_hills):
        path = f"hills[{n}]"
        raw = where.table(raw, path)
        where.only(raw, path, {"x", "y", "height", "top", "flank"})
        hills.append(Hill(where.number(raw, path, "x", 0.0, width),
                          where.number(raw, path, "y", 0.0, height),
                          where.number(raw, path, "height", -100.0, 100.0),
                          where.number(raw, path, "top", 0.0, 1000.0),
                          where.number(raw, path, "flank", 5.0, 1000.0)))
    arena = Arena(width, height, _start(where, table, "teacher", width, height),
                  _start(where, table, "learner", width, height), box, lamp, foil, tuple(hills))
    _check_starts(where, arena)
    return arena


def _rect(where: _Where, table: Mapping[str, Any], name: str, width: float,
          height: float) -> Rect | None:
    if name not in table:
        return None
    raw = where.table(table[name], name)
    where.only(raw, name, {"x", "y", "width", "height"})
    rect = Rect(where.number(raw, name, "x", 0.0, width), where.number(raw, name, "y", 0.0, height),
                where.number(raw, name, "width", 5.0, width),
                where.number(raw, name, "height", 5.0, height))
    if rect.x + rect.width > width or rect.y + rect.height > height:
        raise where.fail(f"{name}.width", "the rectangle reaches outside the arena")
    return rect


def _start(where: _Where, table: Mapping[str, Any], name: str, width: float,
           height: float) -> Pose:
    raw = where.table(table.get(name), name)
    where.only(raw, name, {"x", "y", "heading_deg"})
    return Pose(where.number(raw, name, "x", 0.0, width), where.number(raw, name, "y", 0.0, height),
                math.radians(where.number(raw, name, "heading_deg", -360.0, 360.0, 90.0)))


def _check_starts(where: _Where, arena: Arena) -> None:
    from robota_teach.sim.wheeled.body import ROBOT_RADIUS

    for name in ("teacher", "learner"):
        p: Pose = getattr(arena, name)
        inside = ROBOT_RADIUS <= p.x <= arena.width - ROBOT_RADIUS and \
            ROBOT_RADIUS <= p.y <= arena.height - ROBOT_RADIUS
        if not inside or (arena.box is not None and _near_rect(arena.box, p, ROBOT_RADIUS)):
            raise where.fail(f"{name}.x", "the robot does not fit there (walls or the box)")
    t, s = arena.teacher, arena.learner
    if math.hypot(t.x - s.x, t.y - s.y) < 2 * ROBOT_RADIUS:
        raise where.fail("learner.x", "the two robots overlap")


def _near_rect(rect: Rect, p: Pose, margin: float) -> bool:
    cx = min(max(p.x, rect.x), rect.x + rect.width)
    cy = min(max(p.y, rect.y), rect.y + rect.height)
    return math.hypot(p.x - cx, p.y - cy) < margin


class _Where:
    """Builds ValidationErrors that name the source and the field."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> ValidationError:
        return ValidationError(f"{self.source}: field {path!r}: {message}")

    def table(self, value: Any, path: str) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path or "/", "must be a table" if path else "must be a TOML table")
        return value

    def only(self, table: Mapping[str, Any], path: str, allowed: set[str]) -> None:
        for key in table:
            if key not in allowed:
                name = f"{path}.{key}" if path else str(key)
                raise self.fail(name, f"unknown key (expected one of {', '.join(sorted(allowed))})")

    def number(self, table: Mapping[str, Any], path: str, key: str, low: float, high: float,
               default: float | None = None) -> float:
        name = f"{path}.{key}"
        if key not in table:
            if default is not None:
                return default
            raise self.fail(name, "missing")
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value) or not low <= value <= high:
            raise self.fail(name, f"must be a number from {low:g} to {high:g}, got {value!r}")
        return float(value)


def builtin_arenas() -> list[str]:
    return sorted(p.stem for p in WORLDS_DIR.glob("*.toml"))


def load_arena(name_or_path: str | None) -> tuple[str, Arena]:
    """A built-in arena by name (default: ``hill-arena``) or an arena TOML file; with its name."""
    text = name_or_path or DEFAULT_WORLD
    path = WORLDS_DIR / f"{text}.toml"
    if text.endswith(".toml") or not path.is_file():
        path = Path(text)
        if not path.is_file():
            raise NotFoundError(f"no wheeled arena {text!r}: not a file and not a built-in arena "
                                f"({', '.join(builtin_arenas())})")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ValidationError(f"{path.name}: not a text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{path.name}: invalid TOML: {exc}") from None
    return path.stem, parse_arena(data, path.name)
