"""``status`` of a wheeled session: both robots now, the learner's bits, what it heard and
learned. Wheeled worlds keep no checkpoints, so the session is re-simulated from its start (as
every wheeled command does); nothing is appended. ``heard`` counts every word that went on the
air (retracting words edits the learner's memory, not what happened); the connections are the
memory's, as ``drama show`` has them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.app.wheeled_eval import learned_network, resimulate
from robota_teach.core.drama import Drama
from robota_teach.core.errors import ValidationError
from robota_teach.core.wheeled.events import RadioSent, TeacherConfigured
from robota_teach.core.wheeled.units import seconds
from robota_teach.sim.wheeled.arena import Pose
from robota_teach.sim.wheeled.world import WheeledWorld
from robota_teach.storage.store import EventStore

CONNECTIONS = 10


def view(store: EventStore, session: str, plot: Path | None = None) -> tuple[dict[str, Any],
                                                                              int]:
    """The session now (and a figure of both robots' paths so far if ``plot``); the view and
    the stream's version."""
    info = store.get_session(session)
    if info.kind != "teaching":
        raise ValidationError(f"session {session!r} is a recorded run of {info.parent!r}; "
                              "status shows teaching sessions")
    stream = store.read_stream(session)
    world = resimulate(stream)
    if [(e.event, e.tick) for e in world.log] != [(s.event, s.tick) for s in stream]:
        raise ValidationError(f"session {session!r} does not re-simulate to its stored events "
                              "(see `replay --verify`)")
    result = _now(world, learned_network(store, session))
    result.update({"session": session, "robot": info.robot, "version": len(stream),
                   "notes": []})
    if plot is not None:
        _draw(world, Path(plot))
        result["plot"] = str(plot)
    return result, len(stream)


def _now(world: WheeledWorld, net: Drama) -> dict[str, Any]:
    """``net``: the learner's memory as its projection has it (retracted events left out)."""
    sim = world.sim
    heard: dict[str, dict[str, int]] = {}
    for item in world.log:
        e = item.event
        if isinstance(e, RadioSent) and e.sender != "learner" and e.fault != "dropped":
            kind = world.vocabulary.get(e.word).vocabulary
            heard.setdefault(kind, {}).setdefault(e.word, 0)
            heard[kind][e.word] += 1
    configured = next((e.event for e in reversed(world.log)
                       if isinstance(e.event, TeacherConfigured)), None)
    learned = [c for c in net.connections() if not c.fixed]
    learned.sort(key=lambda c: (-c.cf, c.src, c.dst))
    return {
        "clock": world.clock, "seconds": seconds(world.clock),
        "teacher": {**_pose(sim.teacher.pose), "command": sim.teacher.command,
                    "names": list(configured.names) if configured else [],
                    "noise": float(configured.noise) if configured else 0.0},
        "learner": {**_pose(sim.learner.pose), "command": sim.learner.command},
        "distance_cm": round(sim.distance(), 1),
        "on": sorted(sim.learner_bits.on, key=sim.learner_bits.order.__getitem__),
        "heard": {k: dict(sorted(v.items())) for k, v in sorted(heard.items())},
        "learned_connections": len(learned),
        "connections": [{"src": c.src, "dst": c.dst, "tp": c.tp, "cf": c.cf,
                         "delay_ticks": c.delay} for c in learned[:CONNECTIONS]],
    }


def _pose(pose: Pose) -> dict[str, float]:
    return {"x": round(pose.x, 1), "y": round(pose.y, 1),
            "heading_deg": round(float(np.degrees(pose.heading)), 1)}


def _draw(world: WheeledWorld, out: Path) -> None:
    from robota_teach.sim.wheeled.plot import plot_run

    plot_run(out, world.arena, [s.teacher for s in world.samples],
             [s.learner for s in world.samples], [],
             f"{world.started.name} now (tick {world.clock}): both robots' paths so far")
