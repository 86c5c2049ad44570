"""Robota application functions: re-derive the doll from the store, act, append once.

Every function rebuilds the session's world from its stored events (``RobotaWorld.replay``,
which also checks the stream re-simulates to itself), applies the command's acts, and appends
all new events in one ``store.append(expected_version=...)`` after everything succeeded, so a
bad input never changes the database.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.events import DomainEvent, NewEvent
from robota_teach.core.robota import network, units
from robota_teach.core.robota.evaluation import evaluate as evaluate_goals
from robota_teach.core.robota.evaluation import goals
from robota_teach.core.robota.events import (
    ActuatorChanged,
    ConnectionsErased,
    DemonstratorMoved,
    DollTilted,
    KeyPressed,
    KnowledgeLoaded,
    SensorChanged,
    SoundPlayed,
    SoundRecorded,
    SwitchTouched,
    TicksWaited,
)
from robota_teach.core.robota.lesson_format import parse_lesson
from robota_teach.core.session import SessionStarted
from robota_teach.core.trajectory import RetrievalRecorded
from robota_teach.sim.robota.demonstrator import trigger_act
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld
from robota_teach.storage.store import EventStore, SessionInfo

Progress = Callable[[str, int, int], None]
RUN_TICKS = 400  # a run lasts 20 s of robot time: the longest taught sequence takes ~12 s
MAX_WAIT = 10_000_000


# ---- sessions ------------------------------------------------------------------------------

def settings_for(keys: int, drama: dict[str, Any] | None = None) -> dict[str, Any]:
    settings: dict[str, Any] = {"keys": units.check_key_count(keys), "tick_ms": units.TICK_MS}
    if drama:
        settings["drama"] = dict(drama)
    network.build(keys, settings)  # validates the DRAMA parameters
    return settings


def new_session(store: EventStore, name: str, seed: int, keys: int = 8) -> SessionInfo:
    return store.create_session(name, "robota", seed, settings=settings_for(keys))


class _Session:
    """A session's replayed world, and the version its new events must follow."""

    def __init__(self, store: EventStore, name: str) -> None:
        info = store.get_session(name)
        if info.robot != "robota":
            raise ValidationError(
                f"session {name!r} is a {info.robot} session; this command needs a robota session"
            )
        if info.kind == "run":
            raise ValidationError(f"session {name!r} is a recorded run of {info.parent!r}; "
                                  "use the teaching session")
        stream = store.read_stream(name)
        self.store, self.info, self.stream = store, info, stream
        self.version = len(stream)
        self.world = RobotaWorld.replay(stream)

    def commit(self) -> int:
        new = self.world.log[self.version:]
        self.store.append(self.info.name, new, expected_version=self.version)
        return len(new)


def _act(store: EventStore, name: str, event: DomainEvent) -> dict[str, Any]:
    session = _Session(store, name)
    return _report(session, session.world.act(event))


def _report(session: _Session, tick: int) -> dict[str, Any]:
    new = session.world.log[session.version:]
    count = session.commit()
    return {
        "session": session.info.name, "tick": tick, "clock": session.world.clock,
        "events": count,
        "sensors": [_bit(e.event) for e in new if isinstance(e.event, SensorChanged)],
        "actuators": [_bit(e.event) for e in new if isinstance(e.event, ActuatorChanged)],
        "sounds": [_sound(e.event) for e in new if isinstance(e.event, SoundPlayed)],
    }


def _bit(ev: SensorChanged | ActuatorChanged) -> dict[str, Any]:
    return {"tick": ev.tick, "unit": ev.unit, "value": ev.value}


def _sound(ev: SoundPlayed) -> dict[str, Any]:
    return {"tick": ev.tick, "key": ev.key, "text": ev.text}


def _keys(store: EventStore, name: str) -> int:
    return int(store.get_session(name).settings.get("keys", units.DEFAULT_KEYS))


# ---- teaching verbs ------------------------------------------------------------------------

def press(store: EventStore, name: str, key: str | int) -> dict[str, Any]:
    return _act(store, name, KeyPressed(units.check_key(key, _keys(store, name))))


def touch(store: EventStore, name: str, switch: str) -> dict[str, Any]:
    return _act(store, name, SwitchTouched(units.check_switch(switch)))


def show(store: EventStore, name: str, move: str) -> dict[str, Any]:
    return _act(store, name, DemonstratorMoved(units.check_move(move)))


def tilt(store: EventStore, name: str, posture: str | None = None) -> dict[str, Any]:
    """Turn the doll to ``posture`` (default: the other one than now)."""
    session = _Session(store, name)
    current = session.world.body.posture
    target = units.check_posture(posture) if posture else (
        "horizontal" if current == "vertical" else "vertical")
    return _report(session, session.world.act(DollTilted(target)))


def record(store: EventStore, name: str, key: str | int, text: str) -> dict[str, Any]:
    if not text.strip():
        raise ValidationError("a sound slot needs some text to stand for the recording")
    return _act(store, name, SoundRecorded(units.check_key(key, _keys(store, name)), text))


def wait(store: EventStore, name: str, ticks: int) -> dict[str, Any]:
    if isinstance(ticks, bool) or not isinstance(ticks, int) or not 1 <= ticks <= MAX_WAIT:
        raise ValidationError(f"ticks must be a whole number from 1 to {MAX_WAIT}, got {ticks!r}")
    return _act(store, name, TicksWaited(ticks))


# ---- lessons -------------------------------------------------------------------------------

def run_lesson(
    store: EventStore, lesson_path: Path, session: str | None, seed: int | None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    try:
        text = Path(lesson_path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValidationError(f"cannot read lesson {lesson_path}: {exc}") from None
    lesson = parse_lesson(text, Path(lesson_path).name)
    name = session or lesson.name
    existing = _find(store, name)
    if existing is None:
        use_seed = lesson.seed if seed is None else seed
        settings = settings_for(lesson.keys, lesson.drama)
        world = RobotaWorld(SessionStarted(name, "robota", use_seed, settings=settings))
        version, rng = 1, np.random.default_rng(use_seed)
    else:
        current = _Session(store, name)
        if current.world.keys != lesson.keys:
            raise ValidationError(f"lesson {lesson.name!r} needs {lesson.keys} keys, session "
                                  f"{name!r} has {current.world.keys}")
        use_seed = existing.seed if seed is None else seed
        world, version = current.world, current.version
        rng = np.random.default_rng([use_seed, version])
    effort = teach(world, lesson, rng, progress)
    new = world.log[version:]
    if existing is None:
        store.create_session(name, "robota", use_seed, settings=world.started.settings,
                             first_events=new)
    else:
        store.append(name, new, expected_version=version)
    timed = [(e.event, e.tick) for e in world.log]
    result = evaluate_goals(world.net, world.keys, goals(timed, _memory(world)))
    return {
        "session": name, "lesson": lesson.name, "robot": "robota", "seed": use_seed,
        "effort": effort, "events": len(new) + (1 if existing is None else 0),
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


def learned_network(store: EventStore, session: str) -> Any:
    """The session's network as its memory projection has it (retracted events left out)."""
    from robota_teach.app.drama_memory import network_at

    return network_at(store, session)[0]


def _memory(world: RobotaWorld) -> int:
    return network.memory_ticks(world.net)


# ---- retrieval and evaluation ------------------------------------------------------------

def run(store: EventStore, session: str, trigger: str, plot: Path | None) -> dict[str, Any]:
    """Present ``trigger`` to the trained doll (learning off) and record what it does."""
    current = _Session(store, session)
    world = current.world
    trigger_units = units.trigger_units(trigger, world.keys)
    runs = [s for s in store.list_sessions(kind="run") if s.parent == session]
    run_name = f"{session}.run{len(runs) + 1}"
    started = SessionStarted(run_name, "robota", current.info.seed, "run", session, {
        **world.started.settings, "trigger": trigger, "parent_version": current.version,
    })
    performer = perform_run(started, learned_network(store, session), world.body.slots, trigger)
    store.create_session(run_name, "robota", current.info.seed, kind="run", parent=session,
                         settings=started.settings, first_events=run_events(performer)[1:])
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

        plot_run(plot, trigger, current.stream, trigger_units, retrieved,
                 _memory(world))
        result["plot"] = str(plot)
    return result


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
    current = _Session(store, session)
    world = current.world
    timed = [(s.event, s.tick) for s in current.stream]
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
    event = ConnectionsErased(units.check_modality(modality_a), units.check_modality(modality_b))
    return _act(store, session, event)


def drama_export(store: EventStore, session: str, path: Path) -> dict[str, Any]:
    """Write the network as its memory projection has it (retracted events left out)."""
    _Session(store, session)  # a robota teaching session that replays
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
    if not isinstance(data, dict):
        raise ValidationError(f"{path}: DRAMA knowledge must be a JSON object")
    return _act(store, session, KnowledgeLoaded(Path(path).name, data))
