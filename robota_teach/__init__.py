"""robota-teach: an event-sourced teaching database for robots taught by demonstration.

``import robota_teach as rt`` stays light: the API (``rt.open``, ``rt.Database``,
``rt.Session``), ``rt.MemoryTable`` and ``rt.Drama`` are imported when first used, so the
command line starts without them. See docs/api.md.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "open": ("robota_teach.api", "open"),
    "Database": ("robota_teach.api", "Database"),
    "Session": ("robota_teach.api", "Session"),
    "KheperaSession": ("robota_teach.api", "KheperaSession"),
    "RobotaSession": ("robota_teach.api", "RobotaSession"),
    "MemoryTable": ("robota_teach.core.knn", "MemoryTable"),
    "Drama": ("robota_teach.core.drama", "Drama"),
    "DramaParams": ("robota_teach.core.drama", "DramaParams"),
    "KHEPERA_FEATURES": ("robota_teach.core.khepera.competences", "STATE_FEATURES"),
    "PRIMITIVES": ("robota_teach.core.khepera.competences", "PRIMITIVES"),
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'robota_teach' has no attribute {name!r}")
    import importlib

    module, attribute = _LAZY[name]
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
