"""Running a Khepera lesson file: parse and validate it, let its scripted teachers teach, store.

A lesson into a new session creates the session and appends every event in the same
transaction (``create_session(first_events=...)``, with a world checkpoint after them); a lesson
into an existing session resumes it as a live session (``app.live``) and appends with the
expected version. Nothing is written if anything fails.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.app.khepera_world import TeachingSession
from robota_teach.app.live_khepera import KheperaLive
from robota_teach.app.live_session import create_session
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.khepera.budget import budget_summary, teaching_budget
from robota_teach.core.khepera.events import LessonTaught
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.lesson_format import Lesson, TeachStep, parse_lesson
from robota_teach.core.session import SessionStarted
from robota_teach.sim.khepera import WorldSpec, load_world
from robota_teach.sim.khepera.teachers import TEACHERS, option_specs
from robota_teach.storage.store import EventStore, SessionInfo

Progress = Callable[[str, int, int], None]


def read_lesson(path: Path) -> Lesson:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise NotFoundError(f"no lesson file {path}") from None
    except UnicodeDecodeError:
        raise ValidationError(f"{path.name}: not a text file") from None
    return parse_lesson(text, path.name, option_specs())


def lesson_world(lesson: Lesson, path: Path) -> tuple[dict[str, Any], str]:
    """The world of a lesson: inline, a built-in name, or a file relative to the lesson."""
    if isinstance(lesson.world, dict):
        try:
            spec = WorldSpec.from_dict(lesson.world)
        except ValidationError as exc:
            raise ValidationError(f"{path.name}: [world]: {exc}") from None
        return spec.to_dict(), str(lesson.world.get("name", lesson.name))
    candidate = path.parent / lesson.world
    target = str(candidate) if lesson.world.endswith(".toml") and candidate.is_file() else \
        lesson.world
    return load_world(target).to_dict(), Path(lesson.world).stem


def fresh_session(name: str, seed: int, settings: dict[str, Any]) -> TeachingSession:
    started = SessionStarted(name, "khepera", seed, "teaching", None, settings)
    return TeachingSession([StoredEvent(0, name, 1, "SessionStarted", 1, 0, "", started)])


def teach_lesson(store: EventStore, path: Path, session: str | None, seed: int | None,
                 progress: Progress | None = None) -> dict[str, Any]:
    lesson = read_lesson(path)
    name = session or lesson.name
    existing = name in {s.name for s in store.list_sessions()}
    if existing:
        info = store.get_session(name)
        if info.robot != "khepera" or info.kind != "teaching":
            raise ValidationError(f"session {name!r} is not a khepera teaching session")
        refuse_if_taught(store, info, lesson.name)
        run_seed = info.seed if seed is None else seed
        live = KheperaLive(store, info)

        def teach(t: TeachingSession) -> None:
            teach_steps(t, lesson, run_seed, progress)
            t.record(LessonTaught(lesson.name, run_seed))

        _, stored = live.teach_with(teach)
        events = [e.event for e in store.read_stream(name)]
        return lesson_report(name, lesson, run_seed, live.hierarchy, len(stored), events)
    run_seed = lesson.seed if seed is None else seed
    world, world_name = lesson_world(lesson, path)
    settings: dict[str, Any] = {"world": world, "world_name": world_name, "lesson": lesson.name}
    if lesson.evaluation is not None:
        settings["evaluation"] = evaluation_settings(lesson)
    teaching = fresh_session(name, run_seed, settings)
    teach_steps(teaching, lesson, run_seed, progress)
    teaching.record(LessonTaught(lesson.name, run_seed))
    started = SessionStarted(name, "khepera", run_seed, "teaching", None, teaching.settings)
    create_session(store, started, teaching.new_events, teaching.sim.to_state)
    return lesson_report(name, lesson, run_seed, teaching.hierarchy, len(teaching.new_events),
                         [e.event for e in teaching.new_events])


def refuse_if_taught(store: EventStore, info: SessionInfo, lesson: str) -> None:
    """A lesson goes into a session once: teaching it again would only add a copy."""
    taught = [e.event for e in store.read_stream(info.name) if e.event_type == "LessonTaught"]
    seeds = [t.seed for t in taught if isinstance(t, LessonTaught) and t.lesson == lesson]
    if seeds or info.settings.get("lesson") == lesson:
        how = f" with seed {seeds[0]}" if seeds else ""
        raise ValidationError(f"session {info.name!r} already has lesson {lesson!r} (taught"
                              f"{how}); nothing was changed. Teach it into another session "
                              f"with --session NAME")


def lesson_report(name: str, lesson: Lesson, seed: int, hierarchy: Hierarchy, events: int,
                  stream: list[DomainEvent]) -> dict[str, Any]:
    """What a lesson run prints: the teaching effort and the budget in the paper's terms."""
    effort = hierarchy.effort_dict()
    budget = teaching_budget(stream)
    return {
        "session": name,
        "lesson": lesson.name,
        "robot": "khepera",
        "seed": seed,
        "budget": {label: b.to_dict() for label, b in budget.items()},
        "budget_summary": {"steps": len(lesson.steps), **budget_summary(budget)},
        "effort": effort,
        "totals": totals(effort, events),
        "top": hierarchy.top,
    }


def evaluation_settings(lesson: Lesson) -> dict[str, Any]:
    ev = lesson.evaluation
    assert ev is not None
    return {"criterion": ev.criterion, "template": ev.template, "steps": ev.steps,
            "trials": ev.trials, "competence": ev.competence}


def teach_steps(teaching: TeachingSession, lesson: Lesson, seed: int,
                progress: Progress | None) -> None:
    total = len(lesson.steps)
    for done, step in enumerate(lesson.steps):
        if progress is not None:
            progress(step.competence, done, total)
        rng = np.random.default_rng([seed, step.index])
        teach_one(teaching, step, rng)
    if progress is not None:
        progress("done", total, total)


def teach_one(teaching: TeachingSession, step: TeachStep, rng: np.random.Generator) -> None:
    teaching.lesson_k = step.k
    try:
        teach_step(teaching, step, rng)
    finally:
        teaching.lesson_k = None


def teach_step(teaching: TeachingSession, step: TeachStep, rng: np.random.Generator) -> None:
    if step.teacher is None:
        teaching.start("sequence", step.competence)
        for action in step.actions:
            teaching.mould(action, step.continuous)
        teaching.stop()
        return
    TEACHERS[step.teacher].teach(teaching, step.competence, step.level, step.episodes,
                                 dict(step.options), rng)


def totals(effort: dict[str, dict[str, int]], events: int) -> dict[str, int]:
    out = {"moulding_steps": 0, "scaffolds": 0, "episodes": 0}
    for row in effort.values():
        for key in out:
            out[key] += row[key]
    out["competences"] = len(effort)
    out["events"] = events
    return out
