"""Recorded wheeled runs: performing one again, and drawing one again, from what was stored.

A run's settings are its teaching session's, plus the session's version at the time
(``parent_version``); the learner's network is the teaching session's memory projection at
that version, and the run's seed drives both the world and the silent teacher's route.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.drama_memory import network_at
from robota_teach.app.wheeled_eval import draw_run, perform_run
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import NewEvent, StoredEvent, encode
from robota_teach.core.session import SessionStarted
from robota_teach.sim.wheeled.world import WheeledWorld
from robota_teach.storage.store import EventStore, SessionInfo


def performed_run(store: EventStore, info: SessionInfo) -> WheeledWorld:
    if info.parent is None:
        raise ValidationError(f"run {info.name!r} names no teaching session")
    version = int(info.settings["parent_version"])
    teaching = store.read_stream(info.parent, until_version=version)
    net, _ = network_at(store, info.parent, teaching[-1].position)
    started = SessionStarted(info.name, info.robot, info.seed, "run", info.parent,
                             dict(info.settings))
    return perform_run(started, net)


def regenerate(store: EventStore, info: SessionInfo) -> list[NewEvent]:
    """Perform a recorded run again: its SessionStarted, then every event it stored."""
    return list(performed_run(store, info).log)


def plot(store: EventStore, info: SessionInfo, stream: list[StoredEvent], out: Path
         ) -> dict[str, Any]:
    """Draw a recorded run again (both robots' paths, what the learner said), as ``run --plot``
    did: the run is performed again, and must give the events it stored."""
    world = performed_run(store, info)
    if [(encode(e.event), e.tick) for e in world.log] != \
            [(encode(s.event), s.tick) for s in stream]:
        raise ValidationError(f"run {info.name!r} does not perform again as it was stored "
                              "(see `replay --verify`)")
    return {"run": info.name, "session": info.parent, "plot": draw_run(world, out)}
