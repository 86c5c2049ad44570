"""Evaluating and running what a wheeled session's learner learned.

``evaluate`` scores the learner's network as its memory projection has it (retracted events
left out): every vocabulary it was taught, both ways; the landmarks' places; the travel delays
it recorded; and, from a re-simulation of the session, how closely it followed the teacher.
``run`` lets the trained learner (learning off, recall on) follow the silent teacher round
the landmarks and over the hill, recording what it says, as a session of its own.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.app.database import projections_of
from robota_teach.app.wheeled_memory import ADAPTER
from robota_teach.core.drama import Drama
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.core.session import SessionStarted
from robota_teach.core.wheeled import network
from robota_teach.core.wheeled.evaluation import (
    evaluate_places,
    evaluate_vocabulary,
    quiet_copy,
    taught_vocabularies,
    travel_delays,
)
from robota_teach.core.wheeled.events import (
    DERIVED,
    LearnerSensed,
    RadioSent,
    TeacherConfigured,
    TimePassed,
)
from robota_teach.core.wheeled.units import FEATURE_UNITS, FEATURES, seconds
from robota_teach.core.wheeled.vocabulary import Vocabulary
from robota_teach.sim.wheeled import protocols
from robota_teach.sim.wheeled.arena import Arena
from robota_teach.sim.wheeled.pilot import Pilot
from robota_teach.sim.wheeled.world import Sample, WheeledWorld
from robota_teach.storage.store import EventStore

FOLLOW_BOUND_CM = 80.0  # the follower's centre-to-centre distance to the teacher, every tick


def learned_network(store: EventStore, session: str) -> Drama:
    state, position = projections_of(store).state_at(session)
    net = ADAPTER.network_of(state)
    if net is None:
        raise ValidationError(f"session {session!r} has no network at position {position}")
    return net


def resimulate(stream: list[StoredEvent]) -> WheeledWorld:
    """The session's world re-run from its acts, keeping both robots' poses."""
    world = WheeledWorld(stream[0].event)  # type: ignore[arg-type]
    world.keep_samples = True
    for stored in stream[1:]:
        if not isinstance(stored.event, DERIVED):
            world.act(stored.event, stored.tick)
    return world


def following(samples: list[Sample]) -> dict[str, Any]:
    gaps = np.array([math.hypot(s.teacher.x - s.learner.x, s.teacher.y - s.learner.y)
                     for s in samples]) if samples else np.zeros(1)
    p95 = float(np.percentile(gaps, 95))
    return {"mean_cm": round(float(gaps.mean()), 1), "p95_cm": round(p95, 1),
            "max_cm": round(float(gaps.max()), 1), "bound_cm": FOLLOW_BOUND_CM,
            "within_bound": bool(gaps.max() <= FOLLOW_BOUND_CM)}


def evaluate_session(store: EventStore, session: str) -> dict[str, Any]:
    info = store.get_session(session)
    stream = store.read_stream(session)
    settings = info.settings
    vocabulary = Vocabulary.from_list(settings["vocabulary"])
    arena = Arena.from_dict(settings["world"])
    net = quiet_copy(learned_network(store, session))
    timed = [(s.event, s.tick) for s in stream]
    kinds = taught_vocabularies(vocabulary, timed)
    scores = {kind: evaluate_vocabulary(net, vocabulary, kind) for kind in kinds}
    result: dict[str, Any] = {"session": session, "vocabularies": scores}
    if "landmarks" in kinds:
        result["places"] = evaluate_places(net, vocabulary, network.place_code(settings),
                                           (arena.learner.x, arena.learner.y),
                                           arena.landmark_places())
    result["travel"] = travel_delays(net, timed, arena.landmarks())
    result["following"] = following(resimulate(stream).samples)
    checks = sum(s["checks"] for s in scores.values())
    correct = sum(s["correct"] for s in scores.values())
    result.update({
        "trials": checks, "successes": correct,
        "success_rate": correct / checks if checks else 0.0,
        "accuracy": {kind: s["accuracy"] for kind, s in scores.items()},
    })
    return result


def run_session(store: EventStore, session: str, seed: int, plot: Path | None
                ) -> dict[str, Any]:
    info = store.get_session(session)
    runs = [s for s in store.list_sessions(kind="run") if s.parent == session]
    name = f"{session}.run{len(runs) + 1}"
    started = SessionStarted(name, info.robot, seed, "run", session, {
        **info.settings, "parent_version": store.stream_version(session)})
    world = perform_run(started, learned_network(store, session))
    store.create_session(name, info.robot, seed, kind="run", parent=session,
                         settings=started.settings, first_events=world.log[1:])
    result = run_report(world)
    if plot is not None:
        result["plot"] = draw_run(world, plot)
    return {"session": session, "run": name, **result}


def perform_run(started: SessionStarted, net: Drama) -> WheeledWorld:
    """The trained learner (learning off, recall on) follows the silent teacher round the
    landmarks and over the hill; everything it says is recorded."""
    world = WheeledWorld(started, learner=quiet_copy(net))
    world.keep_samples = True
    world.act(TeacherConfigured((), 0.0))
    pilot, rng = Pilot(world), np.random.default_rng([started.seed, 2])
    protocols.landmarks_round(pilot, rng)
    protocols.inclination_round(pilot, rng)
    world.act(TimePassed(1))
    return world


def run_report(world: WheeledWorld) -> dict[str, Any]:
    said = _said(world)
    return {"seconds": seconds(world.clock), "said": said, "counts": _counts(said),
            "landmarks_named": _landmarks_named(world, said),
            "following": following(world.samples)}


def draw_run(world: WheeledWorld, out: Path) -> str:
    from robota_teach.sim.wheeled.plot import plot_run

    plot_run(out, world.arena, [s.teacher for s in world.samples],
             [s.learner for s in world.samples],
             [(w["sender"], w["word"], w["x"], w["y"]) for w in _said(world)],
             f"{world.started.name}: what the learner said as it followed the silent teacher")
    return str(out)


def _said(world: WheeledWorld) -> list[dict[str, Any]]:
    where = {s.tick: s.learner for s in world.samples}
    out = []
    for item in world.log:
        event = item.event
        if isinstance(event, RadioSent) and event.sender == "learner":
            pose = where.get(event.tick, world.sim.learner.pose)
            out.append({"tick": event.tick, "sender": "learner", "word": event.word,
                        "x": round(pose.x, 1), "y": round(pose.y, 1)})
    return out


def _counts(said: list[dict[str, Any]]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for w in said:
        counts[w["word"]] = counts.get(w["word"], 0) + 1
    return dict(sorted(counts.items()))


def _landmarks_named(world: WheeledWorld, said: list[dict[str, Any]]) -> dict[str, Any]:
    """Each time the learner came to a landmark (a feature rising, at least 5 s after the last
    rise of the same landmark), the landmark words it said in the next 5 s: right if exactly
    the landmark's own word."""
    words = {w.word: w.means.split(":", 1)[1] for w in world.vocabulary.of("landmarks")}
    kind_of = {u: k for k, units in FEATURES.items() for u in units}
    visits: list[tuple[int, str]] = []
    for item in world.log:
        e = item.event
        if isinstance(e, LearnerSensed) and e.value == 1 and e.unit in FEATURE_UNITS:
            if visits and visits[-1][1] == kind_of[e.unit] and e.tick - visits[-1][0] < 50:
                continue
            visits.append((e.tick, kind_of[e.unit]))
    right = 0
    for tick, kind in visits:
        named = {words[w["word"]] for w in said
                 if w["word"] in words and 0 <= w["tick"] - tick <= 50}
        right += named == {kind}
    return {"visits": len(visits), "named_right": right}
