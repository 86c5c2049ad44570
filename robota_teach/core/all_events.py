"""Import every module that registers event types, so any stored event can be decoded."""

from __future__ import annotations

from robota_teach.core import khepera, memory_events, retraction, robota, session  # noqa: F401
