"""Robota application functions: open the session, act, append once.

Every teaching function opens the session's live teaching session (``app.live``: the doll
resumed from its latest world checkpoint and the acts after it re-applied, checking they
regenerate to themselves), does its act, which appends all new events in one
``store.append(expected_version=...)`` after everything succeeded, so a bad input never changes
the database, and returns the act's result as a dict.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.app.lessons import read_lesson_text
from robota_teach.app.live_robota import RobotaLive
from robota_teach.app.live_session import create_session
from robota_teach.app.robota_memory import LearnedNetwork
from robota_teach.core.drama import DEFAULT_PRESET, DramaParams, check_knowledge
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.events import NewEvent
from robota_teach.core.retraction import Retractions, effective_events
from robota_teach.core.robota import network, units
from robota_teach.core.robota.evaluation import evaluate as evaluate_goals
from robota_teach.core.robota.evaluation import goals
from robota_teach.core.robota.events import SoundPlayed, TicksWaited
from robota_teach.core.robota.lesson_format import parse_lesson
from robota_teach.core.session import SessionStarted
from robota_teach.core.trajectory import RetrievalRecorded
from robota_teach.sim.robota.demonstrator import trigger_act
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld
from robota_teach.storage.store import EventStore, SessionInfo

Progress = Callable[[str, int, int], None]
RUN_TICKS = 400  # a run lasts 20 s of robot time: the longest taught sequence takes ~12 s


# ---- sessions ------------------------------------------------------------------------------

def settings_for(keys: int, drama: dict[str, Any] | None = None,
                 preset: str = DEFAULT_PRESET) -> dict[str, Any]:
    """A new session's settings: the keyboard, the DRAMA preset and every parameter it
    resolves to (so a later change of a preset cannot change what a stored session means),
    and motors as inputs of the network."""
    params = DramaParams.preset(preset, drama)
    settings: dict[str, Any] = {
        "keys": units.check_key_count(keys), "tick_ms": units.TICK_MS,
        "drama_preset": preset, "drama": params.to_dict(), "motor_inputs": True,
    }
    network.build(keys, settings)
    return settings


def new_session(store: EventStore, name: str, seed: int, keys: int = 8,
                drama: str = DEFAULT_PRESET) -> SessionInfo:
    return store.create_session(name, "robota", seed, settings=settings_for(keys, preset=drama))


def open_live(store: EventStore, name: str) -> RobotaLive:
    """The session's live teaching session (resumed from its latest world checkpoint)."""
    info = store.get_session(name)
    if info.robot != "robota":
        raise ValidationError(
            f"session {name!r} is a {info.robot} session; this command needs a robota session"
        )
    if info.kind == "run":
        raise ValidationError(f"session {name!r} is a recorded run of {info.parent!r}; "
                              "use the teaching session")
    return RobotaLive(store, info)


# ---- teaching verbs ------------------------------------------------------------------------

def press(store: EventStore, name: str, key: str | int) -> dict[str, Any]:
    return open_live(store, name).press(key).to_dict()


def touch(store: EventStore, name: str, switch: str) -> dict[str, Any]:
    return open_live(store, name).touch(switch).to_dict()


def show(store: EventStore, name: str, move: str) -> dict[str, Any]:
    return open_live(store, name).show(move).to_dict()


def tilt(store: EventStore, name: str, posture: str | None = None) -> dict[str, Any]:
    """Turn the doll to ``posture`` (default: the other one than now)."""
    return open_live(store, name).tilt(posture).to_dict()


def record(store: EventStore, name: str, key: str | int, text: str) -> dict[str, Any]:
    return open_live(store, name).record(key, text).to_dict()


def wait(store: EventStore, name: str, ticks: int) -> dict[str, Any]:
    return open_live(store, name).wait(ticks).to_dict()


# ---- lessons -------------------------------------------------------------------------------

def run_lesson(
    store: EventStore, lesson_path: Path, session: str | None, seed: int | None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    lesson = parse_lesson(read_lesson_text(lesson_path), Path(lesson_path).name)
    name = session or lesson.name
    existing = _find(store, name)
    if existing is None:
        use_seed = lesson.seed if seed is None else seed
        settings = settings_for(lesson.keys, lesson.drama_overrides, lesson.drama_preset)
        world = RobotaWorld(SessionStarted(name, "robota", use_seed, settings=settings))
        effort = teach(world, lesson, np.random.default_rng(use_seed), progress)
        create_session(store, world.started, world.log[1:], world.to_state)
        count = len(world.log)
        timed = [(e.event, e.tick) for e in world.log]
        memory = None
    else:
        live = open_live(store, name)
        world = live.world
        if world.keys != lesson.keys:
            raise ValidationError(f"lesson {lesson.name!r} needs {lesson.keys} keys, session "
                                  f"{name!r} has {world.keys}")
        use_seed = existing.seed if seed is None else seed
        rng = np.random.default_rng([use_seed, live.version])
        memory = _memory_of(store, name, world)
        effort, stored = live.teach_with(
            lambda doll: teach(doll, lesson, rng, progress, memory=memory))
        count = len(stored)
        timed = [(e.event, e.tick) for e in effective_events(store.read_stream(name))]
    net = world.net if memory is None else learned_network(store, name)
    result = evaluate_goals(net, world.keys, goals(timed, _memory(world)))
    return {
        "session": name, "lesson": lesson.name, "robot": "robota", "seed": use_seed,
        "effort": effort, "events": count,
        "trials": result["trials"], "successes": result["successes"],
        "success_rate": result["success_rate"],
        "max_delay_error_ticks": result["max_delay_error_ticks"],
    }


def _find(store: EventStore, name: str) -> SessionInfo | None:
    try:
        info = store.get_session(name)
    except NotFoundError:
        return None
    if info.robot != "robota":
        raise ValidationError(f"session {name!r} is a {info.robot} session, not robota")
    return info


def _sound(ev: SoundPlayed) -> dict[str, Any]:
    return {"tick": ev.tick, "key": ev.key, "text": ev.text}


def learned_network(store: EventStore, session: str) -> Any:
    """The session's network as its memory projection has it (retracted events left out)."""
    from robota_teach.app.drama_memory import network_at

    return network_at(store, session)[0]


def _memory_of(store: EventStore, name: str, world: RobotaWorld) -> LearnedNetwork | None:
    """What a lesson taught on in session ``name`` checks with: the doll's own network, unless
    retractions leave some of what it saw out of the memory (then the memory's network)."""
    if not Retractions.of(store.read_stream(name)).active:
        return None  # the doll's network is the memory's, byte for byte
    from robota_teach.app.database import projections_of

    return LearnedNetwork(projections_of(store).state_at(name)[0], world)


def _memory(world: RobotaWorld) -> int:
    return network.memory_ticks(world.net)


# ---- retrieval and evaluation ------------------------------------------------------------

def run(store: EventStore, session: str, trigger: str, plot: Path | None) -> dict[str, Any]:
    """Present ``trigger`` to the trained doll (learning off) and record what it does."""
    current = open_live(store, session)
    world = current.world
    trigger = units.normalise_trigger(trigger, world.keys)
    trigger_units = units.trigger_units(trigger, world.keys)
    run_name = f"{session}.run"  # the store numbers it: the next free N, under its lock
    started = SessionStarted(run_name, "robota", current.info.seed, "run", session, {
        **world.started.settings, "trigger": trigger, "parent_version": current.version,
    })
    performer = perform_run(started, learned_network(store, session), world.body.slots, trigger)
    run_name = store.create_session(run_name, "robota", current.info.seed, kind="run",
                                    parent=session, settings=started.settings,
                                    first_events=run_events(performer)[1:]).name
    fired = [f for f in performer.firings if f.driven]
    retrieved = [{"tick": f.tick, "unit": f.unit} for f in fired]
    result: dict[str, Any] = {
        "session": session, "run": run_name, "trigger": trigger, "trigger_units": trigger_units,
        "actions": [{"tick": f.tick, "unit": f.unit} for f in fired
                    if units.modality(f.unit) == "motor"],
        "words": [{"tick": f.tick, "key": int(units.detail(f.unit)),
                   "word": world.body.slots.get(int(units.detail(f.unit)))}
                  for f in fired if units.modality(f.unit) == "key"],
        "slots_played": [_sound(e.event) for e in performer.log
                         if isinstance(e.event, SoundPlayed)],
        "retrieved": retrieved,
    }
    if plot is not None:
        from robota_teach.sim.robota.plots import plot_run

        plot_run(plot, trigger, store.read_stream(session), trigger_units, retrieved,
                 _memory(world), run_log=performer.log,
                 title=run_title(run_name, trigger, session, world.clock))
        result["plot"] = str(plot)
    return result


def run_title(run: str, trigger: str, session: str, clock: int) -> str:
    """A Robota run's figure title: the run, its trigger, and the teaching tick it ran at."""
    return f"{run}: {trigger} on {session} as taught up to tick {clock}"


def perform_run(started: SessionStarted, net: Any, slots: dict[int, str], trigger: str
                ) -> RobotaWorld:
    """The doll, learning off, shown ``trigger`` and left ``RUN_TICKS`` to answer."""
    performer = RobotaWorld.for_run(started, network.quiet_copy(net), slots, trigger)
    performer.act(trigger_act(trigger))
    performer.act(TicksWaited(RUN_TICKS))
    return performer


def run_events(performer: RobotaWorld) -> list[NewEvent]:
    """A run's whole stream: the doll's log, then the units its network retrieved."""
    fired = [f for f in performer.firings if f.driven]
    retrieval = RetrievalRecorded(tuple(f.unit for f in fired), tuple(f.tick for f in fired))
    return [*performer.log, NewEvent(retrieval, performer.clock)]


def evaluate(store: EventStore, session: str) -> dict[str, Any]:
    world = open_live(store, session).world
    timed = [(s.event, s.tick) for s in effective_events(store.read_stream(session))]
    result = evaluate_goals(learned_network(store, session), world.keys,
                            goals(timed, _memory(world)))
    return {"session": session, **result}


# ---- the network ---------------------------------------------------------------------------

def drama_show(store: EventStore, session: str, limit: int = 20,
               plot: Path | None = None) -> dict[str, Any]:
    """The strongest connections of the session's network now (see ``drama_memory.show``)."""
    from robota_teach.app.drama_memory import show as show_network

    return show_network(store, session, None, limit, plot)


def drama_erase(store: EventStore, session: str, modality_a: str, modality_b: str
                ) -> dict[str, Any]:
    return open_live(store, session).erase(modality_a, modality_b).to_dict()


def drama_export(store: EventStore, session: str, path: Path) -> dict[str, Any]:
    """Write the network as its memory projection has it (retracted events left out)."""
    open_live(store, session)  # a robota teaching session
    knowledge = network.export(learned_network(store, session))
    text = json.dumps(knowledge, sort_keys=True, indent=1)
    try:
        Path(path).write_text(text + "\n", encoding="utf-8")
    except OSError as exc:
        raise ValidationError(f"cannot write {path}: {exc}") from None
    return {"session": session, "file": str(path),
            "connections": len(knowledge.get("connections", ()))}


def drama_load(store: EventStore, session: str, path: Path) -> dict[str, Any]:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ValidationError(f"cannot read DRAMA knowledge from {path}: {exc}") from None
    except RecursionError:
        raise ValidationError(f"{path}: JSON nested too deeply to be DRAMA knowledge") from None
    try:
        check_knowledge(data)
    except ValidationError as exc:
        raise ValidationError(f"{path}: {exc}") from None
    return open_live(store, session).load_knowledge(Path(path).name, data).to_dict()
