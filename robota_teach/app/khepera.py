"""Application functions for Khepera sessions: create, teach step by step, lessons, run, evaluate.

Each teaching command opens the session's live teaching session (``app.live``: the world
resumed from its latest checkpoint, the hierarchy from the memory projection), does its act,
which appends every new event in ONE ``store.append`` with the expected version after all
validation and simulation succeeded, and returns the act's result as a dict.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from robota_teach.app.live_khepera import SCAFFOLD_ALIASES, KheperaLive
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.events import LEVELS
from robota_teach.core.wording import unknown

if TYPE_CHECKING:
    from robota_teach.app.khepera_world import TeachingSession
    from robota_teach.storage.store import EventStore, SessionInfo

DEFAULT_WORLD = "obstacle-room"
MAX_MOULD_TIMES = 1000
"""Most repetitions of one `mould` (each is a step the session must replay ever after)."""
Progress = Callable[[str, int, int], None]

def world_settings(world: str | None) -> dict[str, Any]:
    """Session settings for a world given by built-in name or file (default: DEFAULT_WORLD)."""
    from robota_teach.sim.khepera.worldfile import load_world

    name = world or DEFAULT_WORLD
    spec = load_world(name)
    return {"world": spec.to_dict(), "world_name": Path(name).stem}


def new_session(store: EventStore, name: str, seed: int, world: str | None) -> SessionInfo:
    """Create a Khepera teaching session in ``world``; its SessionStarted records the world."""
    return store.create_session(name, "khepera", seed, settings=world_settings(world))


def open_live(store: EventStore, session: str) -> KheperaLive:
    """The session's live teaching session (resumed from its latest world checkpoint)."""
    return KheperaLive.open(store, session)


def open_session(store: EventStore, session: str) -> TeachingSession:
    return open_live(store, session).teaching


def mould(store: EventStore, session: str, action: str, times: int = 1,
          continuous: bool = False) -> dict[str, Any]:
    """Mould ``action`` ``times`` times (intermediate mode when not learning)."""
    if not 1 <= times <= MAX_MOULD_TIMES:
        raise ValidationError(f"--times must be from 1 to {MAX_MOULD_TIMES}, got {times}")
    return open_live(store, session).mould(action, times, continuous).to_dict()


def learn_start(store: EventStore, session: str, level: str, label: str,
                k: int | None = None) -> dict[str, Any]:
    """Start learning ``label`` at ``level``; ``k`` overrides its memory's k rule."""
    if level not in LEVELS:
        raise ValidationError(unknown("level", level, LEVELS))
    return open_live(store, session).learn_start(level, label, k).to_dict()


def learn_stop(store: EventStore, session: str) -> dict[str, Any]:
    return open_live(store, session).learn_stop().to_dict()


def goal(store: EventStore, session: str) -> dict[str, Any]:
    return open_live(store, session).goal().to_dict()


def negative(store: EventStore, session: str, rejected: str, action: str,
             continuous: bool = False) -> dict[str, Any]:
    return open_live(store, session).negative(rejected, action, continuous).to_dict()


def scaffold(store: EventStore, session: str, change: str, details: dict[str, Any]
             ) -> dict[str, Any]:
    """Change the environment; ``change`` is a CLI name (object-place, lamp, ...)."""
    if SCAFFOLD_ALIASES.get(change, change) not in SCAFFOLD_ALIASES.values():
        raise ValidationError(unknown("scaffold change", change, SCAFFOLD_ALIASES))
    return open_live(store, session).scaffold(change, details).to_dict()


def show(store: EventStore, session: str) -> dict[str, Any]:
    """The hierarchy and world of a session now (see ``KheperaLive.view``)."""
    return open_live(store, session).view()


def run_lesson(store: EventStore, lesson_path: Path, session: str | None, seed: int | None,
               progress: Progress | None = None) -> dict[str, Any]:
    """Teach a lesson file with its scripted teachers; returns the teaching effort."""
    from robota_teach.app.khepera_lessons import teach_lesson

    return teach_lesson(store, Path(lesson_path), session, seed, progress)


def run(store: EventStore, session: str, competence: str | None, world: str | None, seed: int,
        steps: int | None, plot: Path | None, *, criterion: str | None = None,
        continuous: bool = False) -> dict[str, Any]:
    """Execute a learned competence in a fresh world; the run is recorded as its own stream.

    ``steps`` defaults to the lesson's evaluation budget (Tidy Up needs far more than 400).
    """
    from robota_teach.app.khepera_eval import run_session

    return run_session(store, session, competence, world, seed, steps, plot,
                       criterion=criterion, continuous=continuous)


def evaluate(store: EventStore, session: str, competence: str | None, trials: int, seed: int,
             keep: bool = False, *, criterion: str | None = None, steps: int | None = None,
             continuous: bool = False, jobs: int = 1, world: str | None = None,
             progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Success rate of a competence over ``trials`` randomised worlds (see docs).

    ``keep`` stores every trial as a run session with its trajectory (listed under ``kept``);
    ``jobs`` runs trials in parallel with identical results.
    """
    from robota_teach.app.khepera_eval import evaluate_session

    options: dict[str, Any] = {"criterion": criterion, "steps": steps, "world": world,
                               "continuous": continuous, "jobs": jobs, "progress": progress}
    if not keep:
        return evaluate_session(store, session, competence, trials, seed, **options)
    from robota_teach.app.khepera_runs import TrialKeeper

    keeper = TrialKeeper(store, session)
    result = evaluate_session(store, session, competence, trials, seed, recorder=keeper,
                              **options)
    return {**result, "kept": keeper.commit()}
