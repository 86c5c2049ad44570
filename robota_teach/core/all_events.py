"""Import every module that registers event types, so any stored event can be decoded."""

from __future__ import annotations

import importlib

from robota_teach.core import memory_events, retraction, session  # noqa: F401  (register events)

for _package in ("robota_teach.core.khepera", "robota_teach.core.robota"):
    try:
        importlib.import_module(_package)
    except ModuleNotFoundError as exc:  # a robot package not built yet
        if exc.name != _package:
            raise
