"""Simulated Khepera with gripper and K213 camera (Saunders, Nehaniv & Dautenhahn 2006).

See docs/khepera-sim.md for the model, its calibration and the world file format. The names
below are imported from their modules on first use, so importing one module of the package
(the simulator, say) does not import the world-file parser, the random worlds or the plots.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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

_HOME = {
    "PRIMITIVES": "perception", "STATE_FEATURES": "perception", "plot_run": "plot",
    "random_world": "randomworld", "KheperaSim": "sim",
    **{name: "world" for name in ("CONTAINER_NAMES", "DEFAULT_BARCODES", "MATERIALS",
                                  "Container", "Obstacle", "Pose", "WorldObject", "WorldSpec")},
    **{name: "worldfile" for name in ("builtin_worlds", "dump_world_toml", "load_world",
                                      "parse_world_toml")},
}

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
assert sorted(__all__) == sorted(_HOME)


def __getattr__(name: str) -> Any:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value
