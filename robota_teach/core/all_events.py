"""Import every module that registers event types, so any stored event can be decoded."""

from __future__ import annotations

from robota_teach.core import khepera, retraction, robota, session, trajectory  # noqa: F401
from robota_teach.core.knn import events as knn_events  # noqa: F401
from robota_teach.core.wheeled import events as wheeled_events  # noqa: F401
