"""Running and evaluating what a Khepera session learned, in fresh (randomised) worlds.

Which criterion judges a competence (see ``core/khepera/criteria.py`` and
docs/khepera-teaching.md): the one asked for, else the lesson's for the competence the lesson
evaluates, else ``goal-without-collision`` for a task and ``no-collision`` (over the step
budget) for anything else.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.app.khepera_trials import (
    CONTINUOUS_STEP_FACTOR,
    EvaluationPlan,
    KeptTrial,
    TrialProgress,
    TrialRecord,
    check_limits,
    execute,
    run_trials,
    summarise,
    with_plastic_only,
)
from robota_teach.app.khepera_world import world_of
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.budget import task_caps, teaching_budget
from robota_teach.core.khepera.criteria import (
    DEFAULT_TASK_CRITERION,
    CriterionChoice,
    describe_criteria,
    parse_criterion,
)
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.selection import TASK_STEP_CAP
from robota_teach.core.retraction import effective_events
from robota_teach.sim.khepera import WorldSpec, load_world
from robota_teach.storage.store import EventStore, SessionInfo

DEFAULT_STEPS = {"scared-of-light": 200, "tidy-up": 4000, "tidy-up-copper": 8000}
"""Step budget per criterion when neither the caller nor the lesson gives one."""

OTHER_STEPS = 400
"""Step budget of the other criteria (and of a run with no lesson budget)."""

RANDOM_OPTIONS: dict[str, dict[str, Any]] = {
    "tidy-up": {"move_obstacles": False},
    "tidy-up-copper": {"move_obstacles": False},
}
"""How trial worlds are drawn from the template, per criterion (default: random_world's)."""


def teaching_hierarchy(store: EventStore, session: str) -> tuple[SessionInfo, Hierarchy]:
    info = store.get_session(session)
    if info.robot != "khepera":
        raise ValidationError(f"session {session!r} is a {info.robot} session, not a khepera one")
    if info.kind != "teaching":
        raise ValidationError(f"session {session!r} is a recorded {info.kind}; give the "
                              "teaching session")
    # The session's memory projection: retracted demonstrations are left out of it.
    state, _ = projections_of(store).state_at(session)
    return info, state.hierarchy


def pick_competence(h: Hierarchy, competence: str | None) -> str:
    if competence is None:
        if h.top is None:
            raise ValidationError("this session has no behaviour yet; name the competence")
        return h.top
    if competence not in h.competences:
        known = ", ".join(sorted(h.competences)) or "none"
        raise ValidationError(f"no competence {competence!r} in this session; learned: {known}")
    return competence


@dataclass(frozen=True)
class Judging:
    """How a competence of a session is judged: the criterion, the step budget, the worlds."""

    choice: CriterionChoice
    budget: int
    template: WorldSpec
    options: dict[str, Any]


def judging(info: SessionInfo, h: Hierarchy, label: str, criterion: str | None,
            steps: int | None, continuous: bool, world: str | None = None) -> Judging:
    """The criterion, budget and world template for ``label`` (see the module docstring)."""
    ev = info.settings.get("evaluation") or {}
    choice, from_lesson = choose_criterion(ev, h, label, criterion)
    name = choice.criterion.name
    if steps is None:
        steps = int(ev["steps"]) if from_lesson and ev.get("steps") else \
            choice.steps or DEFAULT_STEPS.get(name, OTHER_STEPS)
        if continuous:
            steps *= CONTINUOUS_STEP_FACTOR
    if world is not None:
        template = load_world(world)
    elif ev.get("template"):
        template = load_world(str(ev["template"]))
    else:
        template = world_of(info.name, info.settings)
    if name == "tidy-up":
        template = with_plastic_only(template)
    return Judging(choice, steps, template, dict(RANDOM_OPTIONS.get(name, {})))


def choose_criterion(ev: dict[str, Any], h: Hierarchy, label: str, criterion: str | None
                     ) -> tuple[CriterionChoice, bool]:
    """The criterion asked for, else the lesson's (``ev``) for the competence it evaluates,
    else by level; and whether it is the lesson's."""
    if criterion is not None:
        return parse_criterion(criterion), False
    if ev.get("criterion") and label == (ev.get("competence") or h.top):
        return parse_criterion(str(ev["criterion"])), True
    if h.level_of(label) == "task":
        return parse_criterion(DEFAULT_TASK_CRITERION), False
    return parse_criterion("no-collision"), False


TrialKeeperFn = Callable[[KeptTrial], None]


def evaluate_session(store: EventStore, session: str, competence: str | None, trials: int,
                     seed: int, *, criterion: str | None = None, steps: int | None = None,
                     continuous: bool = False, jobs: int = 1, world: str | None = None,
                     progress: TrialProgress | None = None,
                     recorder: TrialKeeperFn | None = None) -> dict[str, Any]:
    """Success rate of a competence over ``trials`` randomised variants of ``world`` (default:
    the lesson's template, else the session's world); ``recorder`` (``evaluate --keep``) is
    handed every trial, in trial order."""
    info, h = teaching_hierarchy(store, session)
    label = pick_competence(h, competence)
    how = judging(info, h, label, criterion, steps, continuous, world)
    check_limits(trials, how.budget, jobs)
    plan = EvaluationPlan(h, label, how.choice, how.template, seed, how.budget, continuous,
                          how.options, keep=recorder is not None,
                          task_caps=session_task_caps(store, session))
    results = run_trials(plan, trials, jobs, progress)
    if recorder is not None:
        for r in results:
            assert r.kept is not None
            recorder(r.kept)
    return {"session": session, **summarise(plan, results), "criteria": describe_criteria()}


def run_session(store: EventStore, session: str, competence: str | None, world: str | None,
                seed: int, steps: int | None, plot: Path | None, *,
                criterion: str | None = None, continuous: bool = False) -> dict[str, Any]:
    """Execute a competence once in ``world`` (default: the session's own), record the run as
    its own stream, and judge it."""
    info, h = teaching_hierarchy(store, session)
    label = pick_competence(h, competence)
    how = judging(info, h, label, criterion, steps, continuous, world)
    check_limits(1, how.budget, 1)
    spec = load_world(world) if world else world_of(session, info.settings)
    if how.choice.criterion.name == "tidy-up":
        spec = with_plastic_only(spec)
    record = execute(h, label, spec, seed, how.budget, how.choice, continuous,
                     task_caps=session_task_caps(store, session))
    name = store.create_session(run_name(store, session), "khepera", seed, kind="run",
                                parent=session,
                                settings=record.settings(store.stream_version(session)),
                                first_events=record.events()).name  # a free name, if raced
    if plot is not None:
        from robota_teach.app.runs import plot_run as draw_recorded

        draw_recorded(store, name, plot)  # the figure `plot RUN` draws, byte for byte
    return {"run": name, "session": session, "competence": label,
            "steps": len(record.trace.steps), "reason": record.trace.reason,
            **record.summary(), "plot": str(plot) if plot else None}


def rerun(h: Hierarchy, spec: WorldSpec, seed: int, settings: dict[str, Any]) -> TrialRecord:
    """Execute a recorded run again from its settings (``replay --verify``)."""
    choice = parse_criterion(str(settings["criterion"]))
    caps = {str(k): int(v) for k, v in (settings.get("task_caps") or {}).items()}
    return execute(h, str(settings["competence"]), spec, seed, int(settings["steps"]), choice,
                   bool(settings.get("continuous", False)), settings.get("trial"), caps)


def session_task_caps(store: EventStore, session: str) -> dict[str, int]:
    """The step cap of each task of a session, from how long its teaching episodes ran."""
    events = effective_events(store.read_stream(session))
    return task_caps(teaching_budget(events), TASK_STEP_CAP)


def run_name(store: EventStore, session: str) -> str:
    taken = {s.name for s in store.list_sessions()}
    n = 1
    while f"{session}.run{n}" in taken:
        n += 1
    return f"{session}.run{n}"
