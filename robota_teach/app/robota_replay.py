"""Regenerating a Robota session: the demonstrator's acts, re-applied to a fresh doll.

The commands are the stored acts (key presses, touches, movements, tilts, recordings, waits)
and network edits; the detector, actuator and loudspeaker events are what the fresh doll and
its DRAMA network produce for them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from robota_teach.core.events import NewEvent, StoredEvent
from robota_teach.sim.robota.world import DERIVED, RobotaWorld

Progress = Callable[[str, int, int], None]


def regenerate(stored: Sequence[StoredEvent], progress: Progress | None = None) -> list[NewEvent]:
    world = RobotaWorld(stored[0].event)  # type: ignore[arg-type]
    for n, item in enumerate(stored[1:], start=2):
        if not isinstance(item.event, DERIVED):
            world.act(item.event, item.tick)
        if progress is not None and n % 200 == 0:
            progress("replaying", n, len(stored))
    return list(world.log)
