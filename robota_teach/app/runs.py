"""Recorded runs, whatever the robot: drawing one again from what its session stored."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.robots import robot_support
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore


def plot_run(store: EventStore, run: str, out: Path) -> dict[str, Any]:
    """Draw the recorded run ``run`` (``SESSION.runN``) to ``out``, as ``run --plot`` did."""
    info = store.get_session(run)
    if info.kind != "run":
        raise ValidationError(f"session {run!r} is a {info.kind} session; plot draws a recorded "
                              f"run (such as {run}.run1)")
    return robot_support(info.robot).runs().plot(store, info, store.read_stream(run), out)
