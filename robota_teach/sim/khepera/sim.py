"""KheperaSim: a Gymnasium-style simulator of one Khepera with gripper and K213 camera.

``reset(seed)`` creates the one numpy Generator every bit of noise comes from; ``step`` runs a
Table 2 primitive and returns the Table 1 state vector, computed from the simulated sensors.
The ground truth (pose, objects, containers) is public for teachers and success checks; the
scaffolding methods (in :mod:`.scaffold`) let a teacher change the world between steps, and
``to_state`` / ``from_state`` (in :mod:`.state`) write and restore a checkpoint of all of it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import unknown
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.camera import CameraFrame, camera
from robota_teach.sim.khepera.perception import PRIMITIVES, state_features
from robota_teach.sim.khepera.scaffold import ScaffoldMixin
from robota_teach.sim.khepera.sensors import ambient, ir_proximity
from robota_teach.sim.khepera.state import CheckpointMixin
from robota_teach.sim.khepera.world import WorldSpec

_NOISE_BLOCK = 1 << 14
_NOISE_RESERVE = 128  # normals one step can use at most
_MOTIONS = ("forward", "backward", "turn_right", "turn_left")
_VALID = frozenset(PRIMITIVES)


class KheperaSim(ScaffoldMixin, CheckpointMixin):
    """One robot in one world. Call ``reset(seed)`` before anything else."""

    def __init__(self, spec: WorldSpec, tick_s: float = 0.05) -> None:
        if not 0.0 < tick_s <= 0.05:
            raise ValidationError(f"tick_s must be in (0, 0.05] seconds, got {tick_s!r}")
        self.tick_s = tick_s
        self._initial = spec
        self._rng: np.random.Generator | None = None
        self._block_state: dict[str, Any] = {}  # the generator's state when _block was drawn
        self._block = np.zeros(0)
        self._noise: list[float] = []
        self._ni = 0
        self._load(spec)

    @classmethod
    def from_state(cls, spec: WorldSpec, data: Mapping[str, Any]) -> KheperaSim:
        """The simulator a ``to_state()`` dict describes, in the session's initial ``spec``: it
        continues exactly as the original would have. ValidationError if ``data`` is not one."""
        try:
            sim = cls(spec, data["tick_s"])
            sim._restore(data)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            raise ValidationError(f"not a Khepera simulator checkpoint: {exc!r}") from None
        return sim

    # --- Gymnasium-style API ---------------------------------------------------------------
    def reset(self, seed: int | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Back to the initial world; all noise from now on comes from ``default_rng(seed)``."""
        self._rng = np.random.default_rng(seed)
        self._new_noise_block()
        self._load(self._initial)
        self._sense()
        return self.state_vector(), {"tick": 0, "seed": seed}

    def step(self, primitive: str, continuous: bool = False
             ) -> tuple[np.ndarray, dict[str, Any]]:
        """Run one Table 2 primitive (see docs/khepera-sim.md for durations and semantics)."""
        if primitive not in _VALID:
            raise ValidationError(unknown("primitive", primitive, PRIMITIVES))
        self._reserve_noise()
        grasped = dropped = None
        if primitive in _MOTIONS:
            collided, ticks = self._move(primitive, continuous)
        else:
            collided = False
            self._moving = None
            ticks, grasped, dropped = self._actuate(primitive)
        self._tick += ticks
        self._sense()
        info = {"collided": collided, "tick": self._tick, "ticks": ticks,
                "moving": self._moving is not None, "grasped": grasped, "dropped": dropped}
        return np.array(self._vector), info

    def advance(self) -> tuple[np.ndarray, dict[str, Any]]:
        """One tick with no new command: a continuous motion keeps going, else nothing moves."""
        self._reserve_noise()
        collided = False
        if self._moving is not None:
            collided, _ = self._move(self._moving, True)
        self._tick += 1
        self._sense()
        info = {"collided": collided, "tick": self._tick, "ticks": 1,
                "moving": self._moving is not None, "grasped": None, "dropped": None}
        return np.array(self._vector), info

    def state_vector(self) -> np.ndarray:
        """The current Table 1 vector (STATE_FEATURES order), from the latest sensor readings."""
        self._require_reset()
        return np.array(self._vector)

    def sensors(self) -> dict[str, Any]:
        """The latest raw readings, as the robot's own sensors report them."""
        self._require_reset()
        ir, amb, frame, arm_up, gripper_open, present, resistivity = self._readings
        return {"ir_proximity": list(ir), "ir_ambient": list(amb),
                "camera": list(frame.pixels()), "arm_up": arm_up,
                "gripper_open": gripper_open, "object_present": present,
                "resistivity": resistivity}

    # --- ground truth ----------------------------------------------------------------------
    @property
    def tick(self) -> int:
        return self._tick

    def collisions(self) -> int:
        """Number of bumps: blocked motions, a run of them against one contact counting once."""
        return self._collisions

    # --- motion ----------------------------------------------------------------------------
    def _move(self, primitive: str, continuous: bool) -> tuple[bool, int]:
        nz, ni = self._noise, self._ni
        self._ni = ni + 2
        if primitive in ("forward", "backward"):
            sign = 1.0 if primitive == "forward" else -1.0
            travel = B.CRUISE_SPEED * self.tick_s if continuous else B.DISCRETE_DISTANCE
            left = right = sign * travel
            speed = B.CRUISE_SPEED
        else:
            sign = 1.0 if primitive == "turn_left" else -1.0
            travel = (B.TURN_WHEEL_SPEED * self.tick_s if continuous
                      else B.DISCRETE_TURN * B.WHEELBASE / 2.0)
            left, right = -sign * travel, sign * travel
            speed = B.TURN_WHEEL_SPEED
        left *= 1.0 + B.WHEEL_NOISE * nz[ni]
        right *= 1.0 + B.WHEEL_NOISE * nz[ni + 1]
        ticks = 1 if continuous else max(1, math.ceil(travel / (speed * self.tick_s) - 1e-9))
        collided = self._drive(left, right)
        self._moving = primitive if continuous and not collided else None
        return collided, ticks

    def _drive(self, left: float, right: float) -> bool:
        """Integrate wheel travels along an arc, stopping at first contact. True if blocked."""
        dist = (left + right) / 2.0
        dtheta = (right - left) / B.WHEELBASE
        if abs(dist) < 1e-12:
            self._h = (self._h + dtheta + math.pi) % (2.0 * math.pi) - math.pi
            return False
        n = max(1, math.ceil(abs(dist) / B.MAX_SUBSTEP))
        dd, dh = dist / n, dtheta / n
        for _ in range(n):
            x, y, h = self._x, self._y, self._h
            mid = h + dh / 2.0
            nx, ny = x + dd * math.cos(mid), y + dd * math.sin(mid)
            if self._collides(nx, ny):
                self._x, self._y = self._contact_point(x, y, nx, ny)
                self._h = (h + dh / 2.0 + math.pi) % (2.0 * math.pi) - math.pi
                if not self._touching:
                    self._collisions += 1
                self._touching = True
                return True
            self._x, self._y, self._h = nx, ny, h + dh
        self._h = (self._h + math.pi) % (2.0 * math.pi) - math.pi
        self._touching = False
        return False

    def _contact_point(self, x: float, y: float, nx: float, ny: float) -> tuple[float, float]:
        """Furthest free point on the segment to a blocked position (bisection, ~0.01 cm)."""
        lo, hi = 0.0, 1.0
        for _ in range(6):
            mid = (lo + hi) / 2.0
            if self._collides(x + (nx - x) * mid, y + (ny - y) * mid):
                hi = mid
            else:
                lo = mid
        return x + (nx - x) * lo, y + (ny - y) * lo

    def _collides(self, x: float, y: float) -> bool:
        r = B.ROBOT_RADIUS
        if x < r or y < r or x > self._width - r or y > self._height - r:
            return True
        r2 = r * r
        for x0, y0, x1, y1 in self._boxes:
            px = x0 if x < x0 else (x1 if x > x1 else x)
            py = y0 if y < y0 else (y1 if y > y1 else y)
            if (x - px) ** 2 + (y - py) ** 2 < r2:
                return True
        for cx, cy, cr in self._circles:  # noqa: SIM110 (a loop beats any() here)
            if (x - cx) ** 2 + (y - cy) ** 2 < (r + cr) ** 2:
                return True
        return False

    # --- arm and gripper -------------------------------------------------------------------
    def _actuate(self, primitive: str) -> tuple[int, str | None, str | None]:
        """Arm/gripper primitive, acting only 'if not already' (Table 2). Wheels stop first."""
        grasped = dropped = None
        if primitive in ("raise_arm", "lower_arm"):
            want = primitive == "raise_arm"
            if self._arm_up == want:
                return 1, None, None
            self._arm_up = want
        else:
            want = primitive == "open_gripper"
            if self._gripper_open == want:
                return 1, None, None
            self._gripper_open = want
            if want and self._carried is not None:
                dropped = self._drop()
            elif not want and not self._arm_up:
                grasped = self._grasp()
        return B.ACTUATOR_TICKS, grasped, dropped

    def _object_in_grip_zone(self) -> str | None:
        """Id of the floor object between the fingers of the lowered gripper, if any."""
        ch, sh = math.cos(self._h), math.sin(self._h)
        lo = B.ROBOT_RADIUS
        hi = B.ROBOT_RADIUS + B.OBJECT_RADIUS + B.GRIP_REACH
        best, best_f = None, hi
        for oid, (_, ox, oy) in self._floor.items():
            vx, vy = ox - self._x, oy - self._y
            fwd = ch * vx + sh * vy
            if lo <= fwd <= best_f and abs(ch * vy - sh * vx) <= B.GRIP_HALF_WIDTH:
                best, best_f = oid, fwd
        return best

    def _grasp(self) -> str | None:
        oid = self._object_in_grip_zone()
        if oid is not None:
            material, _, _ = self._floor.pop(oid)
            self._carried = (oid, material)
            self._rebuild_circles()
        return oid

    def _drop(self) -> str:
        assert self._carried is not None
        oid, material = self._carried
        self._carried = None
        gx, gy = self._gripper_point()
        for name, (cx, cy, _) in self._containers.items():
            if math.hypot(gx - cx, gy - cy) <= B.CONTAINER_RADIUS + B.DROP_MARGIN:
                self._contents[name].append((oid, material))
                return oid
        r = B.OBJECT_RADIUS
        gx = min(max(gx, r), self._width - r)
        gy = min(max(gy, r), self._height - r)
        self._floor[oid] = (material, gx, gy)
        self._rebuild_circles()
        return oid

    def _gripper_point(self) -> tuple[float, float]:
        reach = B.ROBOT_RADIUS + B.OBJECT_RADIUS + 0.5
        return self._x + reach * math.cos(self._h), self._y + reach * math.sin(self._h)

    # --- sensing ---------------------------------------------------------------------------
    def _sense(self) -> None:
        """Read every sensor once (drawing their noise) and compute the state vector."""
        self._reserve_noise()
        x, y, nz = self._x, self._y, self._noise
        ch, sh = math.cos(self._h), math.sin(self._h)
        ir, ni = ir_proximity(x, y, ch, sh, self._width, self._height, self._boxes,
                              self._circles, nz, self._ni)
        amb, ni = ambient(x, y, ch, sh, self._lamp, self._lamp_on, nz, ni)
        frame: CameraFrame
        frame, ni = camera(x, y, ch, sh, self._camera_targets, self._boxes, nz, self._block,
                           ni)
        present = self._carried is not None or (
            not self._arm_up and self._object_in_grip_zone() is not None)
        resistivity = 0.0
        if self._carried is not None and not self._gripper_open:
            resistivity = B.RESISTIVITY[self._carried[1]] + B.RESISTIVITY_NOISE * nz[ni]
            ni += 1
        self._ni = ni
        self._readings = (ir, amb, frame, self._arm_up, self._gripper_open, present,
                          resistivity)
        self._vector = state_features(ir, amb, frame, self._arm_up, self._gripper_open,
                                      present, resistivity)

    def _reserve_noise(self) -> None:
        if self._ni + _NOISE_RESERVE > len(self._noise):  # also true before the first reset
            self._require_reset()
            self._new_noise_block()

    def _new_noise_block(self) -> None:
        """Draw the next block of standard normals (numpy array plus a list for scalar use)."""
        assert self._rng is not None
        self._block_state = dict(self._rng.bit_generator.state)
        self._block = self._rng.standard_normal(_NOISE_BLOCK)
        self._noise = self._block.tolist()
        self._ni = 0

    def _require_reset(self) -> None:
        if self._rng is None:
            raise ValidationError("call reset(seed) before using the simulator")
