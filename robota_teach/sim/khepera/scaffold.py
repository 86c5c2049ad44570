"""World state of a KheperaSim: loading a spec, ground-truth views and teacher scaffolding.

Scaffolding changes the world between steps (the teacher's hand): place or remove objects and
containers, switch or move the lamp, pick the robot up and put it down. Every change is followed
by a fresh sensor reading, so ``state_vector()`` reflects it at once; the tick does not advance.
"""

from __future__ import annotations

import math

from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.world import (
    CONTAINER_NAMES,
    MATERIALS,
    Container,
    Obstacle,
    Pose,
    WorldObject,
    WorldSpec,
)


class ScaffoldMixin:
    """State and scaffolding half of KheperaSim (kept apart to keep modules small)."""

    _width: float
    _height: float
    _x: float
    _y: float
    _h: float
    _obstacles: tuple[Obstacle, ...]
    _boxes: list[tuple[float, float, float, float]]
    _floor: dict[str, tuple[str, float, float]]
    _carried: tuple[str, str] | None
    _containers: dict[str, tuple[float, float, tuple[int, ...]]]
    _contents: dict[str, list[tuple[str, str]]]
    _order: list[str]
    _circles: list[tuple[float, float, float]]
    _camera_targets: list[tuple[float, float, tuple[int, ...]]]
    _lamp: tuple[float, float] | None
    _lamp_on: bool
    _arm_up: bool
    _gripper_open: bool
    _moving: str | None
    _touching: bool
    _collisions: int
    _tick: int

    def _sense(self) -> None:  # provided by KheperaSim
        raise NotImplementedError

    def _collides(self, x: float, y: float) -> bool:  # provided by KheperaSim
        raise NotImplementedError

    def _gripper_point(self) -> tuple[float, float]:  # provided by KheperaSim
        raise NotImplementedError

    def _load(self, spec: WorldSpec) -> None:
        self._width, self._height = spec.width, spec.height
        self._x, self._y, self._h = spec.robot.x, spec.robot.y, spec.robot.heading
        self._obstacles = spec.obstacles
        self._boxes = [(o.x, o.y, o.x + o.width, o.y + o.height) for o in spec.obstacles]
        self._containers = {c.name: (c.x, c.y, c.barcode) for c in spec.containers}
        self._contents = {c.name: [] for c in spec.containers}
        where = dict(spec.contents)
        self._floor, self._carried = {}, None
        for o in spec.objects:
            if o.id == spec.carried:
                self._carried = (o.id, o.material)
            elif o.id in where:
                self._contents[where[o.id]].append((o.id, o.material))
            else:
                self._floor[o.id] = (o.material, o.x, o.y)
        self._order = [o.id for o in spec.objects]
        self._lamp, self._lamp_on = spec.lamp, spec.lamp_on and spec.lamp is not None
        self._arm_up, self._gripper_open = True, False
        self._moving, self._touching = None, False
        self._collisions, self._tick = 0, 0
        self._rebuild_circles()
        if self._collides(self._x, self._y):
            raise ValidationError("world: the robot's start pose overlaps a wall, obstacle, "
                                  "object or container")

    def _rebuild_circles(self) -> None:
        self._circles = [(x, y, B.OBJECT_RADIUS) for _, x, y in self._floor.values()]
        self._circles += [(x, y, B.CONTAINER_RADIUS) for x, y, _ in self._containers.values()]
        self._camera_targets = list(self._containers.values())

    # --- ground truth ----------------------------------------------------------------------
    @property
    def pose(self) -> Pose:
        return Pose(self._x, self._y, self._h)

    @property
    def spec(self) -> WorldSpec:
        """The current world: objects where they are now (carried / contained ones flagged)."""
        objects = []
        contents = []
        for oid in self._order:
            obj = self._find(oid)
            if obj is None:
                continue
            objects.append(obj)
            for name, held in self._contents.items():
                if any(h[0] == oid for h in held):
                    contents.append((oid, name))
        return WorldSpec(
            self._width, self._height, self.pose, self._lamp, self._lamp_on, self._obstacles,
            tuple(objects),
            tuple(Container(n, x, y, code) for n, (x, y, code) in self._containers.items()),
            self._carried[0] if self._carried else None, tuple(contents))

    def carried_object(self) -> WorldObject | None:
        """The object in the gripper (at the gripper's position), or None."""
        if self._carried is None:
            return None
        gx, gy = self._gripper_point()
        return WorldObject(self._carried[0], self._carried[1], gx, gy)

    def objects_in(self, container_name: str) -> list[WorldObject]:
        """Objects dropped into a container, in the order they went in."""
        if container_name not in self._containers:
            raise NotFoundError(f"no container {container_name!r} in this world")
        x, y, _ = self._containers[container_name]
        return [WorldObject(oid, m, x, y) for oid, m in self._contents[container_name]]

    def floor_objects(self) -> list[WorldObject]:
        """Objects lying on the floor (neither carried nor in a container)."""
        return [WorldObject(oid, m, x, y) for oid, (m, x, y) in self._floor.items()]

    def _find(self, oid: str) -> WorldObject | None:
        if oid in self._floor:
            m, x, y = self._floor[oid]
            return WorldObject(oid, m, x, y)
        if self._carried is not None and self._carried[0] == oid:
            return self.carried_object()
        for name, held in self._contents.items():
            for hid, m in held:
                if hid == oid:
                    x, y, _ = self._containers[name]
                    return WorldObject(oid, m, x, y)
        return None

    # --- scaffolding -----------------------------------------------------------------------
    def place_object(self, obj: WorldObject, in_gripper: bool = False) -> None:
        """Put an object on the floor (or into the closed gripper); an existing id is moved."""
        if obj.material not in MATERIALS:
            raise ValidationError(f"object {obj.id!r}: material must be one of "
                                  f"{', '.join(MATERIALS)}")
        if in_gripper:
            if self._carried is not None and self._carried[0] != obj.id:
                raise ValidationError(f"the gripper already holds {self._carried[0]!r}")
        else:
            self._check_inside(obj.x, obj.y, B.OBJECT_RADIUS, f"object {obj.id!r}")
            if math.hypot(obj.x - self._x, obj.y - self._y) < B.ROBOT_RADIUS + B.OBJECT_RADIUS:
                raise ValidationError(f"object {obj.id!r} would overlap the robot")
        if obj.id in self._order:
            self._take(obj.id)
        else:
            self._order.append(obj.id)
        if in_gripper:
            self._carried, self._gripper_open = (obj.id, obj.material), False
        else:
            self._floor[obj.id] = (obj.material, obj.x, obj.y)
        self._changed()

    def remove_object(self, obj_id: str) -> None:
        """Take an object out of the world, wherever it is (floor, gripper, container)."""
        if not self._take(obj_id):
            raise NotFoundError(f"no object {obj_id!r} in this world")
        self._order.remove(obj_id)
        self._changed()

    def _take(self, oid: str) -> bool:
        if oid in self._floor:
            del self._floor[oid]
            return True
        if self._carried is not None and self._carried[0] == oid:
            self._carried = None
            return True
        for held in self._contents.values():
            for i, (hid, _) in enumerate(held):
                if hid == oid:
                    del held[i]
                    return True
        return False

    def set_lamp(self, on: bool, at: tuple[float, float] | None = None) -> None:
        """Switch the lamp; ``at`` also moves it (or installs one in a world without a lamp)."""
        if at is not None:
            self._check_inside(at[0], at[1], 0.0, "lamp")
            self._lamp = (float(at[0]), float(at[1]))
        if self._lamp is None:
            raise ValidationError("this world has no lamp; give its position with at=(x, y)")
        self._lamp_on = bool(on)
        self._changed()

    def move_robot(self, pose: Pose) -> None:
        """Pick the robot up and put it down at ``pose`` (wheels stopped)."""
        if self._collides(pose.x, pose.y):
            raise ValidationError(f"robot pose ({pose.x:g}, {pose.y:g}) overlaps a wall, "
                                  "obstacle, object or container")
        self._x, self._y = pose.x, pose.y
        self._h = (pose.heading + math.pi) % (2.0 * math.pi) - math.pi
        self._moving, self._touching = None, False
        self._changed()

    def place_container(self, container: Container) -> None:
        """Put a container in the world, or move it (with its contents) if already there."""
        if container.name not in CONTAINER_NAMES:
            raise ValidationError(f"container name must be one of {', '.join(CONTAINER_NAMES)}")
        if not container.barcode or any(b < 1 for b in container.barcode):
            raise ValidationError(f"container {container.name!r}: bad barcode")
        self._check_inside(container.x, container.y, 0.0, f"container {container.name!r}")
        if (math.hypot(container.x - self._x, container.y - self._y)
                < B.ROBOT_RADIUS + B.CONTAINER_RADIUS):
            raise ValidationError(f"container {container.name!r} would overlap the robot")
        self._containers[container.name] = (container.x, container.y, tuple(container.barcode))
        self._contents.setdefault(container.name, [])
        self._changed()

    def remove_container(self, name: str) -> None:
        """Take a container away, with whatever is in it."""
        if name not in self._containers:
            raise NotFoundError(f"no container {name!r} in this world")
        for oid, _ in self._contents.pop(name):
            self._order.remove(oid)
        del self._containers[name]
        self._changed()

    def _check_inside(self, x: float, y: float, margin: float, what: str) -> None:
        if not (margin <= x <= self._width - margin and margin <= y <= self._height - margin):
            raise ValidationError(f"{what} at ({x:g}, {y:g}) is outside the arena")

    def _changed(self) -> None:
        self._rebuild_circles()
        self._sense()
