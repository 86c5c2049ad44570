"""Executing a learned Khepera competence and judging it: one execution, and many trials.

An execution runs a competence in a fresh world while a :class:`RecordingWorld` records the
ground truth of every step, which a criterion of ``core.khepera.criteria`` then judges. Trial
``i`` of an evaluation with seed ``s`` draws its world and its simulator seed from
``default_rng([s, i])`` alone, so trials can run in any order, in any process, on any joblib
backend, and the results are the same; they are always gathered in trial order.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from robota_teach.app.khepera_world import World
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import NewEvent
from robota_teach.core.khepera.criteria import CriterionChoice, Verdict, judge
from robota_teach.core.khepera.events import RunFinished
from robota_teach.core.khepera.ground_truth import GroundTruth, GroundTruthStep
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.limits import MAX_JOBS, MAX_STEPS, MAX_TRIALS
from robota_teach.core.khepera.selection import (
    CONTINUOUS_STEP_FACTOR,
    TASK_STEP_CAP,
    Executor,
    Trace,
)
from robota_teach.core.stats import success_interval
from robota_teach.core.trajectory import Trajectory
from robota_teach.sim.khepera import Pose, WorldSpec, random_world

TrialProgress = Callable[[int, int], None]


class RecordingWorld(World):
    """A World that records every step: the ground truth, and the poses and ticks."""

    def __init__(self, spec: WorldSpec, seed: int) -> None:
        super().__init__(spec, seed)
        self.spec = spec
        self.truth: list[GroundTruthStep] = []
        self.path: list[Pose] = [self.sim.pose]
        self.ticks: list[int] = [int(self.sim.tick)]
        self._lamp_on = spec.lamp is not None and spec.lamp_on
        self._bumps = self.sim.collisions()

    def step(self, primitive: str, continuous: bool = False) -> tuple[Any, dict[str, Any]]:
        out = super().step(primitive, continuous)
        info = out[1]
        sim = self.sim
        bumps = sim.collisions()
        dropped = info.get("dropped")
        pose = sim.pose
        self.path.append(pose)
        self.ticks.append(int(sim.tick))
        self.truth.append(GroundTruthStep(
            primitive, pose.x, pose.y, pose.heading, self._lamp_on, int(info.get("ticks", 1)),
            bool(info.get("collided")), bumps > self._bumps, info.get("grasped"), dropped,
            container_of(sim, dropped) if dropped is not None else None))
        self._bumps = bumps
        return out

    def scaffold(self, change: str, details: dict[str, Any]) -> None:
        super().scaffold(change, details)
        self._lamp_on = self.sim.spec.lamp_on

    def contents(self) -> dict[str, str]:
        """Object id -> container, now."""
        return {o.id: c.name for c in self.spec.containers for o in self.sim.objects_in(c.name)}

    def ground_truth(self, outcome: str) -> GroundTruth:
        start = self.spec.robot
        return GroundTruth((start.x, start.y, start.heading),
                           tuple((o.id, o.material) for o in self.spec.objects),
                           self.spec.contents, tuple(c.name for c in self.spec.containers),
                           tuple(self.truth), outcome, self.sim.tick_s)


def container_of(sim: Any, oid: str) -> str | None:
    for c in sim.spec.containers:
        if any(o.id == oid for o in sim.objects_in(c.name)):
            return str(c.name)
    return None


@dataclass(frozen=True)
class TrialRecord:
    """One finished run or evaluation trial, with what a recorded run session stores of it.

    ``trial`` is the trial's index in its evaluation, None for a run of its own.
    """

    trial: int | None
    spec: WorldSpec
    seed: int
    competence: str
    steps: int
    choice: CriterionChoice
    continuous: bool
    trace: Trace
    world: RecordingWorld
    truth: GroundTruth
    verdict: Verdict
    task_caps: dict[str, int] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.verdict.success

    def summary(self) -> dict[str, Any]:
        trace, truth, world = self.trace, self.truth, self.world
        contents = world.contents()
        return {"criterion": self.choice.name, "success": self.ok, "verdict": self.verdict.reason,
                "mode": "continuous" if self.continuous else "discrete",
                "collisions": truth.collisions, "blocked_steps": truth.blocked_steps,
                "task_runs": trace.task_runs, "capped_tasks": trace.capped_tasks,
                "measures": dict(self.verdict.measures),
                "start": _pose(world.path[0]), "end": _pose(world.path[-1]),
                "contents": {c.name: sorted(o for o, n in contents.items() if n == c.name)
                             for c in self.spec.containers}}

    def settings(self, teaching_version: int) -> dict[str, Any]:
        """The run session's settings: everything a replay needs to execute it again."""
        settings = {"world": self.spec.to_dict(), "competence": self.competence,
                    "steps": self.steps, "criterion": self.choice.name,
                    "continuous": self.continuous, "task_caps": self.task_caps,
                    "teaching_version": teaching_version}
        if self.trial is not None:
            settings["trial"] = self.trial
        return settings

    def events(self) -> list[NewEvent]:
        """The run's trajectory (chunked) and its RunFinished summary."""
        world = self.world
        trajectory = Trajectory.of_trace(self.trace.steps, world.path, world.ticks,
                                         world.sim.spec.to_dict())
        finished = RunFinished(len(self.trace.steps), self.trace.reason, self.summary())
        return [*trajectory.events(), NewEvent(finished, world.ticks[-1])]

    def kept(self) -> KeptTrial:
        return KeptTrial(self.seed, self.settings(0), self.events())


@dataclass(frozen=True)
class KeptTrial:
    """What ``evaluate --keep`` stores of a trial: computed where the trial ran, so only this
    (not the simulator) travels back from a worker process."""

    seed: int
    settings: dict[str, Any]
    events: list[NewEvent]


def settling(choice: CriterionChoice, spec: WorldSpec
             ) -> Callable[[RecordingWorld], bool] | None:
    """When a run judged by ``choice`` from ``spec`` may stop: a criterion that judges the
    placement of objects is settled once the world is in that placement, or once every object
    is in a container (nothing takes one out again, so the verdict cannot change). None for
    the criteria that judge the whole run."""
    placed = choice.criterion.placed
    if placed is None:
        return None
    materials = {o.id: o.material for o in spec.objects}

    def settled(world: RecordingWorld) -> bool:
        if not world.truth or not world.truth[-1].dropped:
            return False
        contents = world.contents()
        return placed(materials, contents) or len(contents) == len(materials)

    return settled


def step_caps(continuous: bool, task_caps: dict[str, int] | None) -> tuple[int, dict[str, int]]:
    """The executor's default task step cap and per-task caps for a mode (continuous: 3 times
    as many steps, the same robot time)."""
    factor = CONTINUOUS_STEP_FACTOR if continuous else 1
    return TASK_STEP_CAP * factor, {label: cap * factor
                                    for label, cap in (task_caps or {}).items()}


def execute(h: Hierarchy, competence: str, spec: WorldSpec, seed: int, budget: int,
            choice: CriterionChoice, continuous: bool = False,
            trial: int | None = None, task_caps: dict[str, int] | None = None) -> TrialRecord:
    """Run ``competence`` from ``spec`` (simulator seeded with ``seed``) and judge it.

    The run stops early once ``settling`` says the verdict is settled; a behaviour never ends
    by itself. ``task_caps`` are the tasks' step caps (see ``core.khepera.budget.task_caps``),
    in discrete steps.
    """
    world = RecordingWorld(spec, seed)
    settled = settling(choice, spec)
    stop = (lambda: settled(world)) if settled is not None else None
    cap, caps = step_caps(continuous, task_caps)
    trace = Executor(h, world, budget, continuous, cap, should_stop=stop,
                     task_caps=caps).run(competence)
    truth = world.ground_truth(trace.reason)
    return TrialRecord(trial, spec, seed, competence, budget, choice, continuous, trace, world,
                       truth, judge(choice, truth, budget), dict(task_caps or {}))


@dataclass(frozen=True)
class EvaluationPlan:
    """Everything one trial needs; picklable, so trials can run in other processes."""

    hierarchy: Hierarchy
    competence: str
    choice: CriterionChoice
    template: WorldSpec
    seed: int
    budget: int
    continuous: bool = False
    options: dict[str, Any] = field(default_factory=dict)
    keep: bool = False
    task_caps: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class TrialResult:
    index: int
    success: bool
    reason: str
    outcome: str
    steps: int
    collisions: int
    blocked_steps: int
    capped_tasks: int
    task_runs: int
    kept: KeptTrial | None = None


def run_trial(plan: EvaluationPlan, index: int) -> TrialResult:
    """Trial ``index``: its world and simulator seed come from ``(plan.seed, index)`` only."""
    rng = np.random.default_rng([plan.seed, index])
    spec = random_world(plan.template, rng, **plan.options)
    run = execute(plan.hierarchy, plan.competence, spec, int(rng.integers(2**31)), plan.budget,
                  plan.choice, plan.continuous, index, plan.task_caps)
    return TrialResult(index, run.ok, run.verdict.reason, run.trace.reason,
                       len(run.trace.steps), run.truth.collisions, run.truth.blocked_steps,
                       run.trace.capped_tasks, run.trace.task_runs,
                       run.kept() if plan.keep else None)


def run_trials(plan: EvaluationPlan, trials: int, jobs: int = 1,
               progress: TrialProgress | None = None) -> list[TrialResult]:
    """Every trial's result, in trial order, however many ``jobs`` ran them.

    ``jobs`` > 1 runs chunks of trials through joblib (``Parallel(n_jobs=jobs)``), so a
    ``joblib.parallel_config(backend=...)`` around the call picks the backend (loky processes
    by default; Dask or Ray for a cluster).
    """
    check_limits(trials, plan.budget, jobs)
    results: list[TrialResult] = []
    for batch in _batches(plan, trials, jobs):
        results.extend(batch)
        if progress is not None:
            progress(len(results), trials)
    return results


def _batches(plan: EvaluationPlan, trials: int, jobs: int) -> Iterator[list[TrialResult]]:
    if jobs == 1:
        for i in range(trials):
            yield [run_trial(plan, i)]
        return
    from joblib import Parallel, delayed

    # One trial per task: trial times vary several-fold (a search may run to its cap), so
    # handing them out one at a time keeps both workers busy to the end.
    parallel = Parallel(n_jobs=jobs, return_as="generator")
    for result in parallel(delayed(run_trial)(plan, i) for i in range(trials)):
        yield [result]


def check_limits(trials: int, steps: int, jobs: int) -> None:
    if not 1 <= trials <= MAX_TRIALS:
        raise ValidationError(f"--trials must be between 1 and {MAX_TRIALS}, got {trials}")
    if not 1 <= steps <= MAX_STEPS:
        raise ValidationError(f"--steps must be between 1 and {MAX_STEPS}, got {steps}")
    if not 1 <= jobs <= MAX_JOBS:
        raise ValidationError(f"--jobs must be between 1 and {MAX_JOBS}, got {jobs}")


def summarise(plan: EvaluationPlan, results: list[TrialResult]) -> dict[str, Any]:
    """The evaluation's figures, from the trials in order."""
    trials = len(results)
    successes = sum(r.success for r in results)
    task_runs = sum(r.task_runs for r in results)
    capped = sum(r.capped_tasks for r in results)
    return {
        "competence": plan.competence,
        "criterion": plan.choice.name,
        "mode": "continuous" if plan.continuous else "discrete",
        "trials": trials,
        "successes": successes,
        "success_rate": successes / trials,
        "success_interval": success_interval(successes, trials),
        "collisions": sum(r.collisions for r in results),
        "trials_with_collisions": sum(r.collisions > 0 for r in results),
        "blocked_steps": sum(r.blocked_steps for r in results),
        "task_runs": task_runs,
        "capped_tasks": capped,
        "capped_share": capped / task_runs if task_runs else 0.0,
        "stalled": sum(r.outcome == "stalled" for r in results),
        "already_at_goal": sum(r.outcome == "goal" and r.steps == 0 for r in results),
        "steps": plan.budget,
        "seed": plan.seed,
        "failures": [{"trial": r.index, "reason": r.reason} for r in results if not r.success],
    }


def with_plastic_only(template: WorldSpec) -> WorldSpec:
    """Tidy Up's own world: the plastic canisters only (the paper taught it without copper)."""
    return replace(template, objects=tuple(o for o in template.objects
                                           if o.material == "plastic"))


def _pose(p: Pose) -> dict[str, float]:
    return {"x": round(p.x, 3), "y": round(p.y, 3), "heading": round(p.heading, 4)}
