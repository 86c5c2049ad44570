"""Recorded Robota runs: performing one again, and drawing one again, from what was stored.

A run's settings name the trigger and the teaching session's version at the time
(``parent_version``). The teaching stream up to that version gives the doll's sound slots and
the demonstration; the network projection at that version gives what the doll had learned.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.drama_memory import network_at
from robota_teach.app.robota import perform_run, run_events, run_title
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import NewEvent, StoredEvent
from robota_teach.core.robota import network, units
from robota_teach.core.session import SessionStarted
from robota_teach.core.trajectory import RetrievalRecorded
from robota_teach.sim.robota.world import RobotaWorld
from robota_teach.storage.store import EventStore, SessionInfo


def _teaching(store: EventStore, info: SessionInfo) -> tuple[list[StoredEvent], RobotaWorld]:
    if info.parent is None:
        raise ValidationError(f"run {info.name!r} names no teaching session")
    version = int(info.settings["parent_version"])
    stream = store.read_stream(info.parent, until_version=version)
    return stream, RobotaWorld.replay(stream)


def regenerate(store: EventStore, info: SessionInfo) -> list[NewEvent]:
    """Perform a recorded run again: its SessionStarted, then every event it stored."""
    stream, world = _teaching(store, info)
    assert info.parent is not None
    net, _ = network_at(store, info.parent, stream[-1].position)
    started = SessionStarted(info.name, "robota", info.seed, "run", info.parent,
                             dict(info.settings))
    performer = perform_run(started, net, world.body.slots, str(info.settings["trigger"]))
    return run_events(performer)


def plot(store: EventStore, info: SessionInfo, stream: list[StoredEvent], out: Path
         ) -> dict[str, Any]:
    """Draw a recorded run's retrieval against its demonstration, as ``run --plot`` did."""
    from robota_teach.sim.robota.plots import plot_run

    recorded = [s.event for s in stream if isinstance(s.event, RetrievalRecorded)]
    if not recorded:
        raise ValidationError(f"run {info.name!r} was recorded without its retrieved units "
                              "(by an older version); run it again to plot it")
    teaching, world = _teaching(store, info)
    trigger = str(info.settings["trigger"])
    retrieved = [{"tick": t, "unit": u} for u, t in zip(recorded[-1].units, recorded[-1].ticks,
                                                        strict=True)]
    assert info.parent is not None
    plot_run(out, trigger, teaching, units.trigger_units(trigger, world.keys), retrieved,
             network.memory_ticks(world.net), run_log=stream,
             title=run_title(info.name, trigger, info.parent, world.clock))
    return {"run": info.name, "session": info.parent, "retrieved": len(retrieved),
            "plot": str(out)}
