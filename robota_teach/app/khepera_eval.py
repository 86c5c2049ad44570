"""Running and evaluating what a Khepera session learned, in fresh (randomised) worlds.

Success criteria (ground truth, see docs/khepera-teaching.md):
- scared-of-light: with the lamp on, the distance to the lamp grows by at least
  ``min(LIGHT_GAIN_CM, half the straight retreat room behind the start)``; with it off, the
  robot's net forward travel (displacement along its heading, summed over steps) is at least
  ``FORWARD_CM``.
- tidy-up: every plastic object ends in the basket.
- tidy-up-copper: every plastic object in the basket and every copper one in the cupboard.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.app.database import projections_of
from robota_teach.app.khepera_world import World
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import NewEvent
from robota_teach.core.khepera.events import RunFinished
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.lesson_format import CRITERIA
from robota_teach.core.khepera.selection import Executor, Trace
from robota_teach.core.trajectory import Trajectory
from robota_teach.sim.khepera import Pose, WorldSpec, load_world, random_world
from robota_teach.storage.store import EventStore, SessionInfo

LIGHT_GAIN_CM = 10.0
FORWARD_CM = 30.0
DEFAULT_STEPS = {"scared-of-light": 200, "tidy-up": 1500, "tidy-up-copper": 2500}
RANDOM_OPTIONS: dict[str, dict[str, Any]] = {
    "scared-of-light": {},
    "tidy-up": {"move_obstacles": False},
    "tidy-up-copper": {"move_obstacles": False},
}


class PathWorld(World):
    """A World that remembers the robot's pose after every step (for criteria and plots)."""

    def __init__(self, spec: WorldSpec, seed: int) -> None:
        super().__init__(spec, seed)
        self.path: list[Pose] = [self.sim.pose]
        self.ticks: list[int] = [int(self.sim.tick)]

    def step(self, primitive: str, continuous: bool = False) -> tuple[Any, dict[str, Any]]:
        out = super().step(primitive, continuous)
        self.path.append(self.sim.pose)
        self.ticks.append(int(self.sim.tick))
        return out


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


def criterion_of(info: SessionInfo, spec: WorldSpec) -> str:
    ev = info.settings.get("evaluation") or {}
    if ev.get("criterion") in CRITERIA:
        return str(ev["criterion"])
    materials = {o.material for o in spec.objects}
    if not materials:
        return "scared-of-light"
    return "tidy-up-copper" if "copper" in materials and len(spec.containers) > 1 else "tidy-up"


# ------------------------------------------------------------------------ criteria
def light_success(spec: WorldSpec, path: list[Pose]) -> tuple[bool, dict[str, float]]:
    start, end = path[0], path[-1]
    if spec.lamp is not None and spec.lamp_on:
        lx, ly = spec.lamp
        d0 = math.hypot(start.x - lx, start.y - ly)
        d1 = math.hypot(end.x - lx, end.y - ly)
        need = min(LIGHT_GAIN_CM, 0.5 * max(retreat_room(spec, start) - d0, 0.0))
        return d1 - d0 >= need, {"lamp_on": 1.0, "gain_cm": round(d1 - d0, 3)}
    forward = sum((b.x - a.x) * math.cos(a.heading) + (b.y - a.y) * math.sin(a.heading)
                  for a, b in zip(path, path[1:], strict=False))
    return forward >= FORWARD_CM, {"lamp_on": 0.0, "forward_cm": round(forward, 3)}


def retreat_room(spec: WorldSpec, start: Pose) -> float:
    """Distance from the lamp of the wall point straight behind ``start`` (seen from the lamp),
    less the robot's radius and a margin: how far a robot can retreat in a straight line."""
    assert spec.lamp is not None
    lx, ly = spec.lamp
    dx, dy = start.x - lx, start.y - ly
    norm = math.hypot(dx, dy) or 1.0
    dx, dy = dx / norm, dy / norm
    exits = []
    for d, lo, hi, p in ((dx, 0.0, spec.width, lx), (dy, 0.0, spec.height, ly)):
        if d > 1e-12:
            exits.append((hi - p) / d)
        elif d < -1e-12:
            exits.append((lo - p) / d)
    return min(exits) - 4.0 if exits else 0.0


def tidy_done(world: World, criterion: str) -> bool:
    sim = world.sim
    plastic = {o.id for o in sim.spec.objects if o.material == "plastic"}
    copper = {o.id for o in sim.spec.objects if o.material == "copper"}
    in_basket = {o.id for o in sim.objects_in("basket")} if _has(sim, "basket") else set()
    if not plastic <= in_basket:
        return False
    if criterion == "tidy-up-copper":
        in_cupboard = {o.id for o in sim.objects_in("cupboard")} if _has(sim, "cupboard") \
            else set()
        return copper <= in_cupboard
    return True


def _has(sim: Any, name: str) -> bool:
    return any(c.name == name for c in sim.spec.containers)


def run_trial(h: Hierarchy, spec: WorldSpec, seed: int, competence: str, steps: int,
              criterion: str) -> tuple[bool, Trace, PathWorld, dict[str, float]]:
    world = PathWorld(spec, seed)
    stop: Callable[[], bool] | None = None
    if criterion != "scared-of-light":
        def stop() -> bool:
            return tidy_done(world, criterion)
    trace = Executor(h, world, steps, should_stop=stop).run(competence)
    if criterion == "scared-of-light":
        ok, extra = light_success(spec, world.path)
    else:
        ok, extra = tidy_done(world, criterion), {}
    return ok, trace, world, extra


def evaluate_hierarchy(h: Hierarchy, competence: str, criterion: str, template: WorldSpec,
                       trials: int, seed: int, steps: int | None = None,
                       options: dict[str, Any] | None = None,
                       recorder: TrialRecorder | None = None) -> dict[str, Any]:
    """Run ``competence`` in ``trials`` randomised variants of ``template``; ``recorder``
    (``evaluate --keep``) is handed every finished trial."""
    if trials < 1:
        raise ValidationError("--trials must be 1 or more")
    budget = steps or DEFAULT_STEPS[criterion]
    opts = RANDOM_OPTIONS[criterion] if options is None else options
    if criterion == "tidy-up":  # Tidy Up on its own: only plastic canisters to tidy
        template = replace(template, objects=tuple(o for o in template.objects
                                                   if o.material == "plastic"))
    successes = collisions = blocked = collided_trials = capped = stalled = 0
    for i in range(trials):
        rng = np.random.default_rng([seed, i])
        spec = random_world(template, rng, **opts)
        trial_seed = int(rng.integers(2**31))
        ok, trace, world, extra = run_trial(h, spec, trial_seed, competence, budget, criterion)
        if recorder is not None:
            recorder(TrialRecord(i, spec, trial_seed, competence, budget, criterion, ok, trace,
                                 world, extra))
        bumps = world.sim.collisions()
        successes += ok
        collisions += bumps
        blocked += trace.collisions
        collided_trials += bumps > 0
        capped += trace.capped_tasks
        stalled += trace.reason == "stalled"
    return {
        "competence": competence,
        "criterion": criterion,
        "trials": trials,
        "successes": successes,
        "success_rate": successes / trials,
        "collisions": collisions,
        "blocked_steps": blocked,
        "trials_with_collisions": collided_trials,
        "capped_tasks": capped,
        "stalled": stalled,
        "steps": budget,
        "seed": seed,
    }


def evaluate_session(store: EventStore, session: str, competence: str | None, trials: int,
                     seed: int, recorder: TrialRecorder | None = None) -> dict[str, Any]:
    info, h = teaching_hierarchy(store, session)
    label = pick_competence(h, competence)
    ev = info.settings.get("evaluation") or {}
    template = load_world(ev["template"]) if ev.get("template") else \
        WorldSpec.from_dict(info.settings["world"])
    criterion = criterion_of(info, template)
    result = evaluate_hierarchy(h, label, criterion, template, trials, seed, ev.get("steps"),
                                recorder=recorder)
    return {"session": session, **result}


def run_session(store: EventStore, session: str, competence: str | None, world: str | None,
                seed: int, steps: int, plot: Path | None) -> dict[str, Any]:
    info, h = teaching_hierarchy(store, session)
    label = pick_competence(h, competence)
    spec = load_world(world) if world else WorldSpec.from_dict(info.settings["world"])
    criterion = criterion_of(info, spec)
    ok, trace, pw, extra = run_trial(h, spec, seed, label, steps, criterion)
    record = TrialRecord(None, spec, seed, label, steps, criterion, ok, trace, pw, extra)
    name = run_name(store, session)
    store.create_session(name, "khepera", seed, kind="run", parent=session,
                         settings=record.settings(store.stream_version(session)),
                         first_events=record.events())
    if plot is not None:
        from robota_teach.app.runs import plot_run as draw_recorded

        draw_recorded(store, name, plot)  # the figure `plot RUN` draws, byte for byte
    return {"run": name, "session": session, "competence": label, "steps": len(trace.steps),
            "reason": trace.reason, **record.summary(), "plot": str(plot) if plot else None}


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
    criterion: str
    ok: bool
    trace: Trace
    world: PathWorld
    extra: dict[str, float]

    def summary(self) -> dict[str, Any]:
        pw = self.world
        return {"criterion": self.criterion, "success": self.ok,
                "collisions": pw.sim.collisions(), "blocked_steps": self.trace.collisions,
                "capped_tasks": self.trace.capped_tasks, **self.extra,
                "start": _pose(pw.path[0]), "end": _pose(pw.path[-1]),
                "contents": {c.name: [o.id for o in pw.sim.objects_in(c.name)]
                             for c in pw.sim.spec.containers}}

    def settings(self, teaching_version: int) -> dict[str, Any]:
        """The run session's settings: everything a replay needs to execute it again."""
        settings = {"world": self.spec.to_dict(), "competence": self.competence,
                    "steps": self.steps, "criterion": self.criterion,
                    "teaching_version": teaching_version}
        if self.trial is not None:
            settings["trial"] = self.trial
        return settings

    def events(self) -> list[NewEvent]:
        """The run's trajectory (chunked) and its RunFinished summary."""
        pw = self.world
        trajectory = Trajectory.of_trace(self.trace.steps, pw.path, pw.ticks,
                                         pw.sim.spec.to_dict())
        finished = RunFinished(len(self.trace.steps), self.trace.reason, self.summary())
        return [*trajectory.events(), NewEvent(finished, pw.ticks[-1])]


TrialRecorder = Callable[[TrialRecord], None]


def run_name(store: EventStore, session: str) -> str:
    taken = {s.name for s in store.list_sessions()}
    n = 1
    while f"{session}.run{n}" in taken:
        n += 1
    return f"{session}.run{n}"


def _pose(p: Pose) -> dict[str, float]:
    return {"x": round(p.x, 3), "y": round(p.y, 3), "heading": round(p.heading, 4)}
