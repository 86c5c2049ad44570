"""Checkpoints of a KheperaSim: its whole state as plain JSON data, and back.

A checkpoint holds what ``reset`` and the steps since built up: the pose, every object,
container and its contents, the lamp, the arm and gripper, the motion in progress, the tick,
the latest sensor readings, and the noise. The noise is the generator's state from just before
the current block of normals was drawn plus the index into that block, so a restored simulator
draws the very same block again and goes on exactly as the original would have. Python's JSON
keeps ints and floats apart and floats exact, so a restored simulator reports the same bytes.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from robota_teach.sim.khepera.camera import CameraFrame

FORMAT = 1


class CheckpointMixin:
    """The checkpoint half of KheperaSim (the attributes are KheperaSim's own)."""

    tick_s: float
    _rng: np.random.Generator | None
    _block_state: dict[str, Any]
    _block: np.ndarray
    _noise: list[float]
    _ni: int
    _x: float
    _y: float
    _h: float
    _floor: dict[str, tuple[str, float, float]]
    _carried: tuple[str, str] | None
    _containers: dict[str, tuple[float, float, tuple[int, ...]]]
    _contents: dict[str, list[tuple[str, str]]]
    _order: list[str]
    _lamp: tuple[float, float] | None
    _lamp_on: bool
    _arm_up: bool
    _gripper_open: bool
    _moving: str | None
    _touching: bool
    _collisions: int
    _tick: int
    _readings: tuple[Any, ...]
    _vector: list[float]

    def _require_reset(self) -> None:  # provided by KheperaSim
        raise NotImplementedError

    def _new_noise_block(self) -> None:  # provided by KheperaSim
        raise NotImplementedError

    def _rebuild_circles(self) -> None:  # provided by ScaffoldMixin
        raise NotImplementedError

    def to_state(self) -> dict[str, Any]:
        """Everything resuming needs, JSON-able; ``from_state`` continues exactly from it."""
        self._require_reset()
        ir, amb, frame, arm_up, gripper_open, present, resistivity = self._readings
        return {
            "format": FORMAT,
            "tick_s": self.tick_s,
            "pose": [self._x, self._y, self._h],
            "floor": [[oid, m, x, y] for oid, (m, x, y) in self._floor.items()],
            "carried": None if self._carried is None else list(self._carried),
            "containers": [[n, x, y, list(code)] for n, (x, y, code) in self._containers.items()],
            "contents": [[n, [list(h) for h in held]] for n, held in self._contents.items()],
            "order": list(self._order),
            "lamp": None if self._lamp is None else list(self._lamp),
            "lamp_on": self._lamp_on,
            "arm_up": self._arm_up,
            "gripper_open": self._gripper_open,
            "moving": self._moving,
            "touching": self._touching,
            "collisions": self._collisions,
            "tick": self._tick,
            "noise": {"generator": self._block_state, "index": self._ni},
            "readings": {"ir": list(ir), "ambient": list(amb), "camera": frame.to_state(),
                         "arm_up": arm_up, "gripper_open": gripper_open, "present": present,
                         "resistivity": resistivity},
            "vector": list(self._vector),
        }

    def _restore(self, data: Mapping[str, Any]) -> None:
        """Take over the state of ``data`` (a ``to_state`` dict; KeyError etc. if it is not)."""
        if data.get("format") != FORMAT:
            raise ValueError(f"format {data.get('format')!r}, expected {FORMAT}")
        generator = np.random.Generator(np.random.PCG64())
        generator.bit_generator.state = data["noise"]["generator"]
        self._rng = generator
        self._new_noise_block()  # the same block the original drew at this state
        self._ni = int(data["noise"]["index"])
        self._x, self._y, self._h = data["pose"]
        self._floor = {oid: (m, x, y) for oid, m, x, y in data["floor"]}
        self._carried = None if data["carried"] is None else (data["carried"][0],
                                                              data["carried"][1])
        self._containers = {n: (x, y, tuple(code)) for n, x, y, code in data["containers"]}
        self._contents = {n: [(h[0], h[1]) for h in held] for n, held in data["contents"]}
        self._order = list(data["order"])
        self._lamp = None if data["lamp"] is None else (data["lamp"][0], data["lamp"][1])
        self._lamp_on = bool(data["lamp_on"])
        self._arm_up, self._gripper_open = bool(data["arm_up"]), bool(data["gripper_open"])
        self._moving, self._touching = data["moving"], bool(data["touching"])
        self._collisions, self._tick = int(data["collisions"]), int(data["tick"])
        self._rebuild_circles()
        r = data["readings"]
        frame = CameraFrame.from_state(r["camera"], self._noise, self._block)
        self._readings = (list(r["ir"]), list(r["ambient"]), frame, bool(r["arm_up"]),
                          bool(r["gripper_open"]), bool(r["present"]), r["resistivity"])
        self._vector = list(data["vector"])
