"""Regenerating a wheeled session: the teachers' acts, re-applied to fresh robots.

The commands are the stored acts (words said, drive commands, time passing, the teacher
robot's configuration) and bookkeeping; the detector and radio events are what the fresh
robots and their networks produce for them. Wheeled worlds keep no world checkpoints, so a
checkpoint row found for one is foreign: ``observe`` is shown an empty world for it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from robota_teach.core.events import NewEvent, StoredEvent
from robota_teach.core.wheeled.events import DERIVED
from robota_teach.sim.wheeled.world import WheeledWorld

Progress = Callable[[str, int, int], None]
Observer = Callable[[StoredEvent, Callable[[], dict[str, Any]]], None]


def regenerate(stored: Sequence[StoredEvent], progress: Progress | None = None,
               observe: Observer | None = None) -> list[NewEvent]:
    world = WheeledWorld(stored[0].event)  # type: ignore[arg-type]
    for n, item in enumerate(stored[1:], start=2):
        if not isinstance(item.event, DERIVED):
            world.act(item.event, item.tick)
        if observe is not None:
            observe(item, dict)
        if progress is not None and n % 500 == 0:
            progress("replaying", n, len(stored))
    return list(world.log)
