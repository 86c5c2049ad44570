"""World description of the Khepera arena: frozen value types and their dict form.

A :class:`WorldSpec` is plain data. ``to_dict`` gives a JSON-able dict with the same nested layout
as a world TOML file (see ``docs/khepera-sim.md``); ``from_dict`` validates such a dict and is its
exact inverse. Lists may come back as tuples (event payloads decode JSON arrays as tuples), so
every sequence type is accepted on input.

Conventions: centimetres, the arena spans ``[0, width] x [0, height]`` with walls all round,
headings in radians counter-clockwise from +x. An obstacle's ``x, y`` is its lower-left corner.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from robota_teach.core.errors import ValidationError

MATERIALS = ("plastic", "copper")
CONTAINER_NAMES = ("basket", "cupboard")
DEFAULT_BARCODES: dict[str, tuple[int, ...]] = {"basket": (1, 1, 1, 1), "cupboard": (3, 1, 3)}


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    heading: float  # radians, counter-clockwise from +x


@dataclass(frozen=True)
class WorldObject:
    """A film canister; plastic ones read a high resistivity, copper-striped ones a low one."""

    id: str
    material: str
    x: float
    y: float


@dataclass(frozen=True)
class Container:
    """A round bar-coded container; ``barcode`` is the widths of its dark bars in bar units."""

    name: str
    x: float
    y: float
    barcode: tuple[int, ...]


@dataclass(frozen=True)
class Obstacle:
    """An axis-aligned box; ``x, y`` is the lower-left corner."""

    x: float
    y: float
    width: float
    height: float


@dataclass(frozen=True)
class WorldSpec:
    width: float
    height: float
    robot: Pose
    lamp: tuple[float, float] | None = None
    lamp_on: bool = False
    obstacles: tuple[Obstacle, ...] = ()
    objects: tuple[WorldObject, ...] = ()
    containers: tuple[Container, ...] = ()
    # Snapshot extras (defaults mean "nothing carried, every object on the floor"):
    carried: str | None = None  # id of the object held in the gripper
    contents: tuple[tuple[str, str], ...] = ()  # (object id, container name) pairs

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "arena": {"width": self.width, "height": self.height},
            "robot": {"x": self.robot.x, "y": self.robot.y, "heading": self.robot.heading},
            "obstacles": [
                {"x": o.x, "y": o.y, "width": o.width, "height": o.height} for o in self.obstacles
            ],
            "objects": [
                {"id": o.id, "material": o.material, "x": o.x, "y": o.y} for o in self.objects
            ],
            "containers": [
                {"name": c.name, "x": c.x, "y": c.y, "barcode": list(c.barcode)}
                for c in self.containers
            ],
        }
        if self.lamp is not None:
            out["lamp"] = {"x": self.lamp[0], "y": self.lamp[1], "on": self.lamp_on}
        if self.carried is not None:
            out["carried"] = self.carried
        if self.contents:
            out["contents"] = [{"object": o, "container": c} for o, c in self.contents]
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> WorldSpec:
        """Validate and build; raises ValidationError naming the offending field."""
        try:
            return parse_spec(d)
        except FieldError as err:
            raise ValidationError(f"world: {err}") from None


class FieldError(Exception):
    """A problem at a path of fields, e.g. ``("objects", 2, "material")``."""

    def __init__(self, path: tuple[str | int, ...], message: str) -> None:
        super().__init__(f"field {format_path(path)!r}: {message}")
        self.path = path
        self.message = message


def format_path(path: tuple[str | int, ...]) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


_TOP_KEYS = {"name", "description", "arena", "robot", "lamp", "obstacles", "objects",
             "containers", "carried", "contents"}


def parse_spec(d: Mapping[str, Any]) -> WorldSpec:
    """Build a WorldSpec from its dict form, raising FieldError with the field's path."""
    if not isinstance(d, Mapping):
        raise FieldError((), "a world must be a table/dict")
    for key in d:
        if key not in _TOP_KEYS:
            raise FieldError((str(key),),
                             f"unknown key (expected one of {', '.join(sorted(_TOP_KEYS))})")
    arena = _table(d, ("arena",))
    width = _number(arena, ("arena", "width"), positive=True)
    height = _number(arena, ("arena", "height"), positive=True)
    robot = _parse_robot(_table(d, ("robot",)), width, height)
    lamp, lamp_on = _parse_lamp(d, width, height)
    obstacles = tuple(_parse_obstacle(t, i, width, height)
                      for i, t in enumerate(_array(d, "obstacles")))
    objects = tuple(_parse_object(t, i, width, height) for i, t in enumerate(_array(d, "objects")))
    containers = tuple(_parse_container(t, i, width, height)
                       for i, t in enumerate(_array(d, "containers")))
    _unique([o.id for o in objects], "objects", "id")
    _unique([c.name for c in containers], "containers", "name")
    carried, contents = _parse_placement(d, objects, containers)
    return WorldSpec(width, height, robot, lamp, lamp_on, obstacles, objects, containers,
                     carried, contents)


def _parse_robot(t: Mapping[str, Any], width: float, height: float) -> Pose:
    _keys(t, ("robot",), {"x", "y", "heading", "heading_deg"})
    x = _coord(t, ("robot", "x"), width)
    y = _coord(t, ("robot", "y"), height)
    if "heading" in t and "heading_deg" in t:
        raise FieldError(("robot", "heading_deg"), "give either heading (radians) or heading_deg")
    if "heading_deg" in t:
        heading = math.radians(_number(t, ("robot", "heading_deg")))
    else:
        heading = _number(t, ("robot", "heading"), default=0.0)
    return Pose(x, y, heading)


def _parse_lamp(d: Mapping[str, Any], width: float, height: float
                ) -> tuple[tuple[float, float] | None, bool]:
    if "lamp" not in d or d["lamp"] is None:
        return None, False
    t = _table(d, ("lamp",))
    _keys(t, ("lamp",), {"x", "y", "on"})
    on = t.get("on", False)
    if not isinstance(on, bool):
        raise FieldError(("lamp", "on"), f"must be true or false, got {on!r}")
    return (_coord(t, ("lamp", "x"), width), _coord(t, ("lamp", "y"), height)), on


def _parse_obstacle(t: Any, i: int, width: float, height: float) -> Obstacle:
    p: tuple[str | int, ...] = ("obstacles", i)
    t = _as_table(t, p)
    _keys(t, p, {"x", "y", "width", "height"})
    ob = Obstacle(_coord(t, (*p, "x"), width), _coord(t, (*p, "y"), height),
                  _number(t, (*p, "width"), positive=True),
                  _number(t, (*p, "height"), positive=True))
    if ob.x + ob.width > width or ob.y + ob.height > height:
        raise FieldError((*p, "width"), "the box reaches outside the arena")
    return ob


def _parse_object(t: Any, i: int, width: float, height: float) -> WorldObject:
    p: tuple[str | int, ...] = ("objects", i)
    t = _as_table(t, p)
    _keys(t, p, {"id", "material", "x", "y"})
    oid = _string(t, (*p, "id"))
    material = _string(t, (*p, "material"))
    if material not in MATERIALS:
        raise FieldError((*p, "material"),
                         f"must be one of {', '.join(MATERIALS)}, got {material!r}")
    return WorldObject(oid, material, _coord(t, (*p, "x"), width), _coord(t, (*p, "y"), height))


def _parse_container(t: Any, i: int, width: float, height: float) -> Container:
    p: tuple[str | int, ...] = ("containers", i)
    t = _as_table(t, p)
    _keys(t, p, {"name", "x", "y", "barcode"})
    name = _string(t, (*p, "name"))
    if name not in CONTAINER_NAMES:
        raise FieldError((*p, "name"), f"must be one of {', '.join(CONTAINER_NAMES)}, got {name!r}")
    code = t.get("barcode", DEFAULT_BARCODES[name])
    if (isinstance(code, str) or not isinstance(code, Sequence) or not code
            or not all(isinstance(b, int) and not isinstance(b, bool) and 1 <= b <= 5
                       for b in code)):
        raise FieldError((*p, "barcode"), f"must be a non-empty list of bar widths 1..5, got "
                         f"{code!r}")
    return Container(name, _coord(t, (*p, "x"), width), _coord(t, (*p, "y"), height),
                     tuple(code))


def _parse_placement(d: Mapping[str, Any], objects: tuple[WorldObject, ...],
                     containers: tuple[Container, ...]
                     ) -> tuple[str | None, tuple[tuple[str, str], ...]]:
    ids = {o.id for o in objects}
    carried = d.get("carried")
    if carried is not None and carried not in ids:
        raise FieldError(("carried",), f"no object with id {carried!r}")
    names = {c.name for c in containers}
    contents = []
    for i, t in enumerate(_array(d, "contents")):
        t = _as_table(t, ("contents", i))
        oid, cname = t.get("object"), t.get("container")
        if oid not in ids or oid == carried:
            raise FieldError(("contents", i, "object"), f"no free object with id {oid!r}")
        if cname not in names:
            raise FieldError(("contents", i, "container"), f"no container named {cname!r}")
        contents.append((str(oid), str(cname)))
    _unique([o for o, _ in contents], "contents", "object")
    return carried, tuple(contents)


def _table(d: Mapping[str, Any], path: tuple[str | int, ...]) -> Mapping[str, Any]:
    key = str(path[-1])
    if key not in d:
        raise FieldError(path, "missing")
    return _as_table(d[key], path)


def _as_table(t: Any, path: tuple[str | int, ...]) -> Mapping[str, Any]:
    if not isinstance(t, Mapping):
        raise FieldError(path, "must be a table")
    return t


def _array(d: Mapping[str, Any], key: str) -> Sequence[Any]:
    value = d.get(key, ())
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise FieldError((key,), "must be an array of tables")
    return value


def _keys(t: Mapping[str, Any], path: tuple[str | int, ...], allowed: set[str]) -> None:
    for key in t:
        if key not in allowed:
            raise FieldError((*path, str(key)),
                             f"unknown key (expected one of {', '.join(sorted(allowed))})")


def _number(t: Mapping[str, Any], path: tuple[str | int, ...], positive: bool = False,
            default: float | None = None) -> float:
    key = str(path[-1])
    if key not in t:
        if default is not None:
            return default
        raise FieldError(path, "missing")
    value = t[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise FieldError(path, f"must be a number, got {value!r}")
    if positive and value <= 0:
        raise FieldError(path, f"must be positive, got {value!r}")
    return float(value)


def _coord(t: Mapping[str, Any], path: tuple[str | int, ...], limit: float) -> float:
    value = _number(t, path)
    if not 0.0 <= value <= limit:
        raise FieldError(path, f"must lie inside the arena (0..{limit:g}), got {value!r}")
    return value


def _string(t: Mapping[str, Any], path: tuple[str | int, ...]) -> str:
    value = t.get(str(path[-1]))
    if not isinstance(value, str) or not value:
        raise FieldError(path, f"must be a non-empty string, got {value!r}")
    return value


def _unique(values: list[str], array: str, key: str) -> None:
    seen: set[str] = set()
    for i, v in enumerate(values):
        if v in seen:
            raise FieldError((array, i, key), f"duplicate {key} {v!r}")
        seen.add(v)
