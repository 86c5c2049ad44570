"""Randomised variants of a world, for evaluation over many trials."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from robota_teach.core.errors import ValidationError
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.world import Obstacle, Pose, WorldSpec
from robota_teach.sim.khepera.worldfile import load_world

_OPTIONS = {
    "lamp_on": None,  # True/False forces the lamp state; None draws it (50/50) if there is a lamp
    "move_lamp": False,  # also draw a new lamp position
    "move_robot": True,
    "move_obstacles": True,
    "n_obstacles": None,  # None keeps the template's count; sizes are drawn from its obstacles
    "move_objects": True,
    "move_containers": False,
    "clearance": 4.0,  # cm kept free between anything placed
}
_TRIES = 500


def random_world(template: WorldSpec | str, rng: np.random.Generator,
                 **options: Any) -> WorldSpec:
    """A variant of ``template``: robot pose, lamp state, obstacles and objects redrawn.

    Containers stay put unless ``move_containers=True``. Everything placed keeps ``clearance``
    cm from walls and from everything else. Options: see ``_OPTIONS`` / docs/khepera-sim.md.
    """
    unknown = set(options) - set(_OPTIONS)
    if unknown:
        word = "option" if len(unknown) == 1 else "options"
        raise ValidationError(f"unknown random_world {word} {', '.join(sorted(unknown))}; "
                              f"valid options are {', '.join(sorted(_OPTIONS))}")
    opt = {**_OPTIONS, **options}
    spec = load_world(template) if isinstance(template, str) else template
    placer = _Placer(spec, rng, float(opt["clearance"]))
    if not opt["move_robot"]:
        placer.add_circles([(spec.robot.x, spec.robot.y, B.ROBOT_RADIUS)])
    containers = spec.containers
    if opt["move_containers"]:
        containers = tuple(replace(c, x=p[0], y=p[1]) for c in containers
                           for p in [placer.point(B.CONTAINER_RADIUS)])
    placer.add_circles([(c.x, c.y, B.CONTAINER_RADIUS) for c in containers])
    obstacles = spec.obstacles
    if opt["move_obstacles"] or opt["n_obstacles"] is not None:
        obstacles = _random_obstacles(spec, placer, opt["n_obstacles"], rng)
    placer.add_boxes(obstacles)
    lamp = spec.lamp
    if lamp is not None and opt["move_lamp"]:
        lamp = placer.point(0.0, occupy=False)
    lamp_on = spec.lamp_on if lamp is None else (
        bool(rng.integers(2)) if opt["lamp_on"] is None else bool(opt["lamp_on"]))
    objects = spec.objects
    if opt["move_objects"]:
        objects = tuple(replace(o, x=p[0], y=p[1]) for o in spec.objects
                        for p in [placer.point(B.OBJECT_RADIUS)])
    else:
        placer.add_circles([(o.x, o.y, B.OBJECT_RADIUS) for o in objects])
    robot = spec.robot
    if opt["move_robot"]:
        x, y = placer.point(B.ROBOT_RADIUS)
        robot = Pose(x, y, float(rng.uniform(-math.pi, math.pi)))
    return replace(spec, robot=robot, lamp=lamp, lamp_on=lamp_on and lamp is not None,
                   obstacles=obstacles, objects=objects, containers=containers,
                   carried=None, contents=())


def _random_obstacles(spec: WorldSpec, placer: _Placer, count: int | None,
                      rng: np.random.Generator) -> tuple[Obstacle, ...]:
    sizes = [(o.width, o.height) for o in spec.obstacles] or [(8.0, 8.0)]
    n = len(spec.obstacles) if count is None else int(count)
    out = []
    for i in range(n):
        w, h = sizes[i % len(sizes)]
        if rng.integers(2):
            w, h = h, w
        x0, y0 = placer.box(w, h)
        out.append(Obstacle(x0, y0, w, h))
    return tuple(out)


class _Placer:
    """Rejection sampling of free spots, remembering what has been placed."""

    def __init__(self, spec: WorldSpec, rng: np.random.Generator, clearance: float) -> None:
        self.width, self.height, self.rng, self.gap = spec.width, spec.height, rng, clearance
        self.circles: list[tuple[float, float, float]] = []
        self.boxes: list[tuple[float, float, float, float]] = []

    def add_circles(self, circles: list[tuple[float, float, float]]) -> None:
        self.circles += circles

    def add_boxes(self, boxes: tuple[Obstacle, ...]) -> None:
        self.boxes += [(b.x, b.y, b.x + b.width, b.y + b.height) for b in boxes]

    def point(self, radius: float, occupy: bool = True) -> tuple[float, float]:
        margin = radius + self.gap
        for _ in range(_TRIES):
            x = float(self.rng.uniform(margin, self.width - margin))
            y = float(self.rng.uniform(margin, self.height - margin))
            if self._free(x, y, radius):
                if occupy:
                    self.circles.append((x, y, radius))
                return x, y
        raise ValidationError("random_world: could not find free space; the arena is too full")

    def box(self, w: float, h: float) -> tuple[float, float]:
        for _ in range(_TRIES):
            x0 = float(self.rng.uniform(self.gap, self.width - self.gap - w))
            y0 = float(self.rng.uniform(self.gap, self.height - self.gap - h))
            box = (x0, y0, x0 + w, y0 + h)
            if all(_box_dist(box, cx, cy) > r + self.gap for cx, cy, r in self.circles) and all(
                    _boxes_apart(box, b, self.gap) for b in self.boxes):
                self.boxes.append(box)
                return x0, y0
        raise ValidationError("random_world: could not place an obstacle; the arena is too full")

    def _free(self, x: float, y: float, radius: float) -> bool:
        need = radius + self.gap
        return all(math.hypot(x - cx, y - cy) > r + need for cx, cy, r in self.circles) and all(
            _box_dist(b, x, y) > need for b in self.boxes)


def _box_dist(box: tuple[float, float, float, float], x: float, y: float) -> float:
    px = min(max(x, box[0]), box[2])
    py = min(max(y, box[1]), box[3])
    return math.hypot(x - px, y - py)


def _boxes_apart(a: tuple[float, float, float, float], b: tuple[float, float, float, float],
                 gap: float) -> bool:
    return (a[2] + gap < b[0] or b[2] + gap < a[0] or a[3] + gap < b[1] or b[3] + gap < a[1])
