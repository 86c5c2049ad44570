"""Wheeled-robot application functions: re-derive both robots from the store, act, append once.

Every function rebuilds the session's world from its stored events (``WheeledWorld.replay``,
which also checks the stream re-simulates to itself), applies the command's acts, and appends
all new events in one ``store.append(expected_version=...)`` after everything succeeded, so a
bad input never changes the database. A person teaches by driving the teacher robot
(``drive``: a silent motor command; ``radio``: a word, which also drives the teacher robot if
it is an action word) and letting time pass (``wait``); the learner follows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.app.lessons import read_lesson_text
from robota_teach.app.wheeled_eval import evaluate_session, run_session
from robota_teach.core.drama import DEFAULT_PRESET, DramaParams
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.events import DomainEvent
from robota_teach.core.session import SessionStarted
from robota_teach.core.wheeled import network, units
from robota_teach.core.wheeled.events import (
    LeaderDriven,
    LearnerActed,
    LearnerSensed,
    RadioSent,
    TimePassed,
    WordSpoken,
)
from robota_teach.core.wheeled.lesson_format import Lesson, parse_lesson
from robota_teach.core.wheeled.place import RING_CM, SECTOR_DEG, rings_for
from robota_teach.core.wheeled.vocabulary import Vocabulary, default_vocabulary
from robota_teach.sim.wheeled.arena import Arena, load_arena
from robota_teach.sim.wheeled.teacher import teach
from robota_teach.sim.wheeled.world import WheeledWorld
from robota_teach.storage.store import EventStore, SessionInfo

Progress = Callable[[str, int, int], None]
ROBOT = "wheeled"


# ---- sessions ------------------------------------------------------------------------------

def settings_for(world: str | None = None, vocabulary: Vocabulary | None = None,
                 drama: dict[str, Any] | None = None,
                 erase: tuple[tuple[str, str], ...] = (),
                 preset: str = DEFAULT_PRESET) -> dict[str, Any]:
    """A new session's settings: its arena, vocabulary, place code, DRAMA preset and every
    parameter it resolves to with the wheeled defaults and ``drama`` over it (so a later change
    of a preset cannot change what a stored session means), and the modality pairs its learner
    does not associate (the predefined bias plus ``erase``)."""
    name, arena = load_arena(world)
    words = vocabulary if vocabulary is not None else default_vocabulary()
    settings: dict[str, Any] = {
        "tick_ms": units.TICK_MS, "world": arena.to_dict(), "world_name": name,
        "vocabulary": words.to_list(),
        "place": {"rings": rings_for(arena.width, arena.height), "ring_cm": RING_CM,
                  "sector_deg": SECTOR_DEG},
        "drama_preset": preset,
        "drama": DramaParams.preset(preset, {**network.DRAMA_DEFAULTS,
                                             **(drama or {})}).to_dict(),
        "bias": [list(pair) for pair in (*network.BIAS, *erase)],
    }
    network.build_learner(settings)  # validates the DRAMA parameters and the vocabulary
    return settings


def new_session(store: EventStore, name: str, seed: int, world: str | None = None,
                drama: str = DEFAULT_PRESET) -> SessionInfo:
    return store.create_session(name, ROBOT, seed, settings=settings_for(world, preset=drama))


class _Session:
    """A session's replayed world, and the version its new events must follow."""

    def __init__(self, store: EventStore, name: str) -> None:
        info = store.get_session(name)
        if info.robot != ROBOT:
            raise ValidationError(f"session {name!r} is a {info.robot} session; this command "
                                  "needs a wheeled session")
        if info.kind != "teaching":
            raise ValidationError(f"session {name!r} is a recorded run of {info.parent!r}; "
                                  "use the teaching session")
        stream = store.read_stream(name)
        self.store, self.info, self.version = store, info, len(stream)
        self.world = WheeledWorld.replay(stream)

    def commit(self) -> int:
        new = self.world.log[self.version:]
        self.store.append(self.info.name, new, expected_version=self.version)
        return len(new)


def _act(store: EventStore, name: str, acts: list[DomainEvent]) -> dict[str, Any]:
    session = _Session(store, name)
    world = session.world
    start = world.clock
    for act in acts:
        world.act(act)
    new = world.log[session.version:]
    count = session.commit()
    sim = world.sim
    return {
        "session": name, "tick": start, "clock": world.clock, "events": count,
        "heard": [_word(e.event) for e in new if isinstance(e.event, RadioSent)
                  and e.event.sender != "learner"],
        "said": [_word(e.event) for e in new if isinstance(e.event, RadioSent)
                 and e.event.sender == "learner"],
        "sensed": [_bit(e.event) for e in new if isinstance(e.event, LearnerSensed)],
        "acted": [_bit(e.event) for e in new if isinstance(e.event, LearnerActed)],
        "teacher": _pose(sim.teacher.pose), "learner": _pose(sim.learner.pose),
        "distance_cm": round(sim.distance(), 1),
    }


def _word(ev: RadioSent) -> dict[str, Any]:
    return {"tick": ev.tick, "sender": ev.sender, "word": ev.word, "bits": ev.bits,
            "fault": ev.fault}


def _bit(ev: LearnerSensed | LearnerActed) -> dict[str, Any]:
    return {"tick": ev.tick, "unit": ev.unit, "value": ev.value}


def _pose(pose: Any) -> dict[str, float]:
    return {"x": round(pose.x, 1), "y": round(pose.y, 1),
            "heading_deg": round(float(np.degrees(pose.heading)), 1)}


def _vocabulary(store: EventStore, name: str) -> Vocabulary:
    info = store.get_session(name)
    if info.robot != ROBOT:
        raise ValidationError(f"session {name!r} is a {info.robot} session; this command needs "
                              "a wheeled session")
    return Vocabulary.from_list(info.settings["vocabulary"])


# ---- teaching by hand ----------------------------------------------------------------------

def radio(store: EventStore, name: str, word: str, ticks: int = 1) -> dict[str, Any]:
    """Say ``word`` (a name or a bit-string of the session's vocabulary), then let ``ticks``
    pass. The learner hears it; an action word also drives the teacher robot."""
    spoken = _vocabulary(store, name).get(word).word
    return _act(store, name, [WordSpoken(spoken, "human"), TimePassed(units.check_ticks(ticks))])


def drive(store: EventStore, name: str, command: str, ticks: int = 1) -> dict[str, Any]:
    """Give the teacher robot a silent drive command, then let ``ticks`` pass."""
    _vocabulary(store, name)
    command = units.check_motor(command.replace("-", "_"))
    return _act(store, name, [LeaderDriven(command), TimePassed(units.check_ticks(ticks))])


def wait(store: EventStore, name: str, ticks: int) -> dict[str, Any]:
    _vocabulary(store, name)
    return _act(store, name, [TimePassed(units.check_ticks(ticks))])


# ---- lessons -------------------------------------------------------------------------------

def run_lesson(store: EventStore, lesson_path: Path, session: str | None, seed: int | None,
               progress: Progress | None = None) -> dict[str, Any]:
    lesson = parse_lesson(read_lesson_text(lesson_path), Path(lesson_path).name)
    name = session or lesson.name
    existing = _find(store, name)
    if existing is None:
        world_ref = _world_ref(lesson.world, Path(lesson_path))
        use_seed = lesson.seed if seed is None else seed
        settings = settings_for(world_ref, lesson.vocabulary, lesson.drama_overrides,
                                lesson.teaching.erase, lesson.drama_preset)
        world = WheeledWorld(SessionStarted(name, ROBOT, use_seed, settings=settings))
        version, rng = 1, np.random.default_rng([use_seed, 1])
    else:
        current = _Session(store, name)
        if Vocabulary.from_list(existing.settings["vocabulary"]).to_list() != \
                lesson.vocabulary.to_list():
            raise ValidationError(f"lesson {lesson.name!r} has another vocabulary than session "
                                  f"{name!r}")
        bias = {tuple(p) for p in existing.settings.get("bias", ())}
        missing = [p for p in lesson.teaching.erase if p not in bias and p[::-1] not in bias]
        if missing:
            raise ValidationError(f"lesson {lesson.name!r} erases {missing} for a new learner; "
                                  f"session {name!r} did not start so: teach it into a new session")
        use_seed = existing.seed if seed is None else seed
        world, version = current.world, current.version
        rng = np.random.default_rng([use_seed, version])
    effort = teach(world, lesson, rng, progress)
    new = world.log[version:]
    if existing is None:
        store.create_session(name, ROBOT, use_seed, settings=world.started.settings,
                             first_events=new)
    else:
        store.append(name, new, expected_version=version)
    result = evaluate_session(store, name)
    return {
        "session": name, "lesson": lesson.name, "robot": ROBOT, "seed": use_seed,
        "effort": effort, "events": len(new) + (1 if existing is None else 0),
        **{k: result[k] for k in ("trials", "successes", "success_rate", "accuracy")},
    }


def teach_in_process(lesson_path: Path, seed: int, noise: float | None = None,
                     keep_samples: bool = False, preset: str | None = None,
                     drama: dict[str, Any] | None = None) -> tuple[WheeledWorld, Lesson]:
    """Teach a lesson to a fresh learner without a store (for measurements and tests):
    the same world, teacher and fold as ``run_lesson``; ``noise``, the DRAMA ``preset`` and
    the DRAMA parameters in ``drama`` override the lesson's."""
    lesson = parse_lesson(read_lesson_text(lesson_path), Path(lesson_path).name)
    if noise is not None:
        lesson = replace(lesson, teaching=replace(lesson.teaching, noise=noise))
    if preset is not None or drama:
        lesson = replace(lesson, drama={**lesson.drama, **(drama or {}),
                                        **({"preset": preset} if preset else {})})
    settings = settings_for(_world_ref(lesson.world, Path(lesson_path)), lesson.vocabulary,
                            lesson.drama_overrides, lesson.teaching.erase, lesson.drama_preset)
    world = WheeledWorld(SessionStarted(lesson.name, ROBOT, seed, settings=settings))
    world.keep_samples = keep_samples
    teach(world, lesson, np.random.default_rng([seed, 1]))
    return world, lesson


def _world_ref(world: str, lesson_path: Path) -> str:
    """A lesson's arena: a built-in name, or a file relative to the lesson file."""
    if world.endswith(".toml"):
        candidate = lesson_path.parent / world
        return str(candidate if candidate.is_file() else world)
    return world


def _find(store: EventStore, name: str) -> SessionInfo | None:
    try:
        info = store.get_session(name)
    except NotFoundError:
        return None
    if info.robot != ROBOT:
        raise ValidationError(f"session {name!r} is a {info.robot} session, not wheeled")
    return info


# ---- running and evaluating ----------------------------------------------------------------

def run(store: EventStore, session: str, seed: int = 0, plot: Path | None = None
        ) -> dict[str, Any]:
    """The trained learner follows the (silent) teacher round the arena and says what it
    senses; recorded as a session of its own."""
    _Session(store, session)  # checks the session is a wheeled teaching one that replays
    return run_session(store, session, seed, plot)


def evaluate(store: EventStore, session: str) -> dict[str, Any]:
    _Session(store, session)
    return evaluate_session(store, session)


def arena_of(store: EventStore, session: str) -> Arena:
    return Arena.from_dict(store.get_session(session).settings["world"])
