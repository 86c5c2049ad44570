"""The main job: teach every built-in experiment, execute and evaluate it, summarise.

A first run teaches each lesson into a session named ``demo-<lesson>``. A second run finds
those sessions already taught and reuses them (lessons are deterministic, so teaching again
would only add a copy); it evaluates again and records new runs. Nothing is ever changed in
place, so repeated runs leave a database that passes ``check``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robota_teach.app.lessons import find_lesson, robot_module
from robota_teach.core.errors import NotFoundError
from robota_teach.core.khepera.budget import budget_summary, teaching_budget
from robota_teach.core.retraction import effective_events
from robota_teach.storage.store import EventStore

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class Experiment:
    lesson: str
    title: str
    paper: str
    trials: int = 0
    seed: int = 0  # evaluate's default, so `evaluate demo-... --trials N` shows the same figure
    trigger: str = "key:1"


EXPERIMENTS = (
    Experiment("scared-of-light", "Khepera: Scared of Light, avoid task first",
               "succeeded (qualitative)", trials=50),
    Experiment("scared-of-light-flat", "Khepera: Scared of Light, one behaviour",
               "succeeded (qualitative)", trials=50),
    Experiment("tidy-up", "Khepera: Tidy Up, plastic to the basket",
               "7 steps; <= 3 scaffolds per task, <= 15 mouldings per scaffold; succeeded",
               trials=30),
    Experiment("tidy-up-copper", "Khepera: Tidy Up + copper to the cupboard",
               "1 new task, 2 negative examples; succeeded", trials=30),
    Experiment("robota-sequences", "Robota: 8 action sequences on keys",
               "each learned in 1-3 trials; complete success"),
    Experiment("robota-sentences", "Robota: proto-sentences",
               "retrieved in grammatical order"),
    Experiment("wheeled-actions", "Wheeled: words for turn, move, stop",
               "learned by following (no figures)"),
    Experiment("wheeled-compass", "Wheeled: words for the cardinal points",
               "learned by following (no figures)"),
    Experiment("wheeled-inclination", "Wheeled: words for up, level, down",
               "learned on a hilly floor (no figures)"),
    Experiment("wheeled-landmarks", "Wheeled: landmark words and places",
               "labels and polar co-ordinates learned (no figures)"),
    Experiment("wheeled-tour", "Wheeled: travel times between landmarks",
               "recorded by the time parameters (no figures)"),
)


@dataclass
class ExperimentResult:
    experiment: Experiment
    session: str
    robot: str
    reused: bool
    effort: dict[str, Any]
    evaluation: dict[str, Any]
    run: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {"lesson": self.experiment.lesson, "title": self.experiment.title,
                "session": self.session, "robot": self.robot, "reused": self.reused,
                "effort": self.effort, "evaluation": self.evaluation,
                "run": self.run.get("run"), "paper": self.experiment.paper}


def write_report(store: EventStore, results: list[ExperimentResult], out: Path
                 ) -> dict[str, Any]:
    """The report of everything the demo taught, with the evaluations and runs it just made
    (``robota-teach report`` on the demo's sessions, without evaluating again)."""
    from robota_teach.app.report import write_reports

    evaluations = {r.session: {**r.evaluation, "run_session": r.run.get("run")}
                   for r in results}
    return write_reports(store, [r.session for r in results], out, evaluations=evaluations)


DEMO_JOBS = max(1, min(4, os.cpu_count() or 1))
"""Trials run in parallel (the figures are the same however many)."""


def session_name(experiment: Experiment) -> str:
    return f"demo-{experiment.lesson}"


def run_demo(store: EventStore, progress: Progress | None = None,
             experiments: tuple[Experiment, ...] = EXPERIMENTS) -> list[ExperimentResult]:
    results = []
    for n, experiment in enumerate(experiments):
        if progress is not None:
            progress(experiment.title, n, len(experiments))
        results.append(run_experiment(store, experiment, progress))
    if progress is not None:
        progress("done", len(experiments), len(experiments))
    return results


def run_experiment(store: EventStore, experiment: Experiment,
                   progress: Progress | None = None) -> ExperimentResult:
    header = find_lesson(experiment.lesson)
    module = robot_module(header.robot)
    name = session_name(experiment)
    reused = _exists(store, name)
    if not reused:
        module.run_lesson(store, header.path, name, None, progress=_within(progress, experiment))
    effort = teaching_effort(store, name, header.robot)
    if header.robot == "khepera":
        evaluation = module.evaluate(store, name, None, experiment.trials, experiment.seed,
                                     jobs=DEMO_JOBS)
        run = module.run(store, name, None, None, experiment.seed, None, None)
    elif header.robot == "wheeled":
        evaluation = module.evaluate(store, name)
        run = module.run(store, name, experiment.seed, None)
    else:
        evaluation = module.evaluate(store, name)
        run = module.run(store, name, experiment.trigger, None)
    return ExperimentResult(experiment, name, header.robot, reused, effort, evaluation, run)


def teaching_effort(store: EventStore, session: str, robot: str) -> dict[str, Any]:
    """The effort a session's teaching took, read back from its memory or its events."""
    if robot == "khepera":  # the paper's terms: scaffolds per task, episodes per scaffold
        budget = budget_summary(teaching_budget(effective_events(store.read_stream(session))))
        return {key: budget[key] for key in ("competences", "episodes",
                                             "max_scaffolds_per_competence",
                                             "max_episodes_per_scaffold", "moulds")}
    completed = [e.event for e in store.read_stream(session) if e.event_type == "LessonCompleted"]
    if not completed:
        return {}
    effort = dict(completed[-1].effort)  # type: ignore[attr-defined]
    keep = ("demonstrations", "key_presses", "max_trials_per_item", "rounds", "words", "seconds")
    return {key: effort[key] for key in keep if key in effort}


def _within(progress: Progress | None, experiment: Experiment) -> Progress | None:
    """Report a lesson's own progress under the experiment's title."""
    if progress is None:
        return None

    def report(stage: str, done: int, total: int) -> None:
        progress(f"{experiment.title}: {stage}", done, total)

    return report


def _exists(store: EventStore, name: str) -> bool:
    try:
        store.get_session(name)
    except NotFoundError:
        return False
    return True


NEXT_COMMANDS = (
    "robota-teach sessions list",
    "robota-teach memory show demo-tidy-up FindObject",
    "robota-teach memory query demo-scared-of-light AvoidAhead --state "
    "'repulsive_force=800,repulsive_angle=0'",
    "robota-teach memory diff demo-tidy-up demo-tidy-up-copper TidyUp",
    "robota-teach run demo-tidy-up --plot path.png",
    "robota-teach drama show demo-robota-sequences --plot heatmap.png",
    "robota-teach run demo-robota-sequences --trigger key:2 --plot retrieval.png",
    "robota-teach replay demo-robota-sentences --verify",
    "robota-teach run demo-wheeled-landmarks --plot landmarks.png",
    "robota-teach evaluate demo-wheeled-compass --json",
    "robota-teach check",
)
