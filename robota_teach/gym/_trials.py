"""How ``evaluate`` builds, stops and judges one Khepera trial, for the environment to follow.

The environment must step through exactly the trial ``evaluate`` would run: the same world drawn
from ``(evaluation seed, trial index)``, the same simulator seed, the same step budget, the same
stop when the criterion's placement is reached, and the same verdict. Everything here calls the
evaluation's own functions (``app.khepera_eval``); only the order of the draws is repeated, and
``tests/test_gym_khepera.py`` checks a rollout against ``evaluate --keep`` step by step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robota_teach.app import khepera_eval as ev
from robota_teach.app.khepera_trials import RecordingWorld, settling, with_plastic_only
from robota_teach.core.khepera.criteria import CriterionChoice, judge, parse_criterion
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.sim.khepera import WorldSpec, load_world, random_world
from robota_teach.storage.store import EventStore

DEFAULT_TEMPLATE = "obstacle-room"


@dataclass(frozen=True)
class Judging:
    """What judges a trial: the criterion, the step budget, how trial worlds are drawn, and
    the tasks' step caps (as ``evaluate`` gives them)."""

    choice: CriterionChoice
    budget: int
    template: WorldSpec
    options: dict[str, Any] = field(default_factory=dict)
    task_caps: dict[str, int] = field(default_factory=dict)

    @property
    def criterion(self) -> str:
        return self.choice.name

    def trial(self, seed: int, index: int) -> tuple[WorldSpec, int]:
        """Trial ``index`` of an evaluation with ``seed``: its world and simulator seed."""
        rng = np.random.default_rng([seed, index])
        spec = random_world(self.template, rng, **self.options)
        return spec, int(rng.integers(2**31))

    def world(self, spec: WorldSpec, seed: int) -> RecordingWorld:
        return RecordingWorld(spec, seed)

    def placed(self, world: RecordingWorld) -> bool:
        """Is the run settled (the criterion's placement reached), so ``evaluate`` stops it?"""
        settled = settling(self.choice, world.spec)
        return settled is not None and settled(world)

    def verdict(self, world: RecordingWorld, outcome: str = "steps"
                ) -> tuple[bool, dict[str, float]]:
        """The criterion's verdict on the run so far, ended by ``outcome``, and what it
        measured."""
        verdict = judge(self.choice, world.ground_truth(outcome), self.budget)
        return verdict.success, dict(verdict.measures)


def judging_for(criterion: str | None, steps: int | None, template: str | WorldSpec | None,
                options: dict[str, Any] | None = None, continuous: bool = False) -> Judging:
    """A judging without a session: a built-in world (or file) and a criterion (default: from
    the world, tidy-up with canisters, tidy-up-copper with copper ones and two containers,
    else scared-of-light)."""
    spec = template if isinstance(template, WorldSpec) else \
        load_world(template or DEFAULT_TEMPLATE)
    choice = parse_criterion(criterion or _criterion_from_world(spec))
    name = choice.criterion.name
    budget = steps or choice.steps or ev.DEFAULT_STEPS.get(name, ev.OTHER_STEPS)
    if continuous and steps is None:
        from robota_teach.app.khepera_trials import CONTINUOUS_STEP_FACTOR

        budget *= CONTINUOUS_STEP_FACTOR
    if name == "tidy-up":
        spec = with_plastic_only(spec)
    chosen = ev.RANDOM_OPTIONS.get(name, {}) if options is None else options
    return Judging(choice, int(budget), spec, dict(chosen))


def session_judging(store: EventStore, session: str, competence: str | None,
                    criterion: str | None = None, steps: int | None = None,
                    continuous: bool = False) -> tuple[Hierarchy, str, Judging]:
    """The hierarchy, competence and judging ``evaluate SESSION`` uses."""
    info, hierarchy = ev.teaching_hierarchy(store, session)
    label = ev.pick_competence(hierarchy, competence)
    how = ev.judging(info, hierarchy, label, criterion, steps, continuous)
    return hierarchy, label, Judging(how.choice, how.budget, how.template, how.options,
                                     ev.session_task_caps(store, session))


def _criterion_from_world(spec: WorldSpec) -> str:
    materials = {o.material for o in spec.objects}
    if not materials:
        return "scared-of-light"
    return "tidy-up-copper" if "copper" in materials and len(spec.containers) > 1 else "tidy-up"
