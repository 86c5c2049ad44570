"""Simulated Khepera with gripper and K213 camera (Saunders, Nehaniv & Dautenhahn 2006).

See docs/khepera-sim.md for the model, its calibration and the world file format.
"""

from robota_teach.sim.khepera.perception import PRIMITIVES, STATE_FEATURES
from robota_teach.sim.khepera.plot import plot_run
from robota_teach.sim.khepera.randomworld import random_world
from robota_teach.sim.khepera.sim import KheperaSim
from robota_teach.sim.khepera.world import (
    CONTAINER_NAMES,
    DEFAULT_BARCODES,
    MATERIALS,
    Container,
    Obstacle,
    Pose,
    WorldObject,
    WorldSpec,
)
from robota_teach.sim.khepera.worldfile import (
    builtin_worlds,
    dump_world_toml,
    load_world,
    parse_world_toml,
)

__all__ = [
    "CONTAINER_NAMES",
    "DEFAULT_BARCODES",
    "MATERIALS",
    "PRIMITIVES",
    "STATE_FEATURES",
    "Container",
    "KheperaSim",
    "Obstacle",
    "Pose",
    "WorldObject",
    "WorldSpec",
    "builtin_worlds",
    "dump_world_toml",
    "load_world",
    "parse_world_toml",
    "plot_run",
    "random_world",
]
