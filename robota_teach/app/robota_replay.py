"""Regenerating a Robota session: the demonstrator's acts, re-applied to a fresh doll.

The commands are the stored acts (key presses, touches, movements, tilts, recordings, waits)
and network edits; the detector, actuator and loudspeaker events are what the fresh doll and
its DRAMA network produce for them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from robota_teach.core.events import NewEvent, StoredEvent
from robota_teach.core.robota.events import DERIVED
from robota_teach.sim.robota.world import RobotaWorld

Progress = Callable[[str, int, int], None]
Observer = Callable[[StoredEvent, Callable[[], dict[str, Any]]], None]


def regenerate(stored: Sequence[StoredEvent], progress: Progress | None = None,
               observe: Observer | None = None) -> list[NewEvent]:
    """The events re-applying the stored acts produces; ``observe(item, world_state)`` is
    called after each stored event (to compare world checkpoints, which are taken where a
    command's events end, so the doll has done everything up to them)."""
    world = RobotaWorld(stored[0].event)  # type: ignore[arg-type]
    for n, item in enumerate(stored[1:], start=2):
        if not isinstance(item.event, DERIVED):
            world.act(item.event, item.tick)
        if observe is not None:
            observe(item, world.to_state)
        if progress is not None and n % 200 == 0:
            progress("replaying", n, len(stored))
    return list(world.log)
