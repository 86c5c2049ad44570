"""How ``evaluate`` builds, stops and judges one Khepera trial, for the environment to follow.

The environment must step through exactly the trial ``evaluate`` would run: the same world drawn
from ``(evaluation seed, trial index)``, the same simulator seed, the same step budget, the same
stop when the criterion's placement is reached, and the same verdict. Everything here calls the
evaluation's own functions (``app.khepera_eval``); only the order of the draws is repeated, and
``tests/test_gym_khepera.py`` checks a rollout against ``evaluate --keep`` step by step.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from robota_teach.app import khepera_eval as ev
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.sim.khepera import WorldSpec, load_world, random_world
from robota_teach.storage.store import EventStore

DEFAULT_TEMPLATE = "obstacle-room"


@dataclass(frozen=True)
class Judging:
    """What judges a trial: the criterion, the step budget, and how trial worlds are drawn."""

    criterion: str
    budget: int
    template: WorldSpec
    options: dict[str, Any] = field(default_factory=dict)

    def trial(self, seed: int, index: int) -> tuple[WorldSpec, int]:
        """Trial ``index`` of an evaluation with ``seed``: its world and simulator seed."""
        rng = np.random.default_rng([seed, index])
        spec = random_world(self.template, rng, **self.options)
        return spec, int(rng.integers(2**31))

    def world(self, spec: WorldSpec, seed: int) -> ev.PathWorld:
        return ev.PathWorld(spec, seed)

    def placed(self, world: ev.PathWorld) -> bool:
        """Has the run reached what the criterion asks for, so ``evaluate`` stops it here?"""
        return self.criterion != "scared-of-light" and ev.tidy_done(world, self.criterion)

    def verdict(self, spec: WorldSpec, world: ev.PathWorld) -> tuple[bool, dict[str, float]]:
        """The criterion's verdict on the run so far, and what it measured."""
        if self.criterion == "scared-of-light":
            return ev.light_success(spec, world.path)
        return ev.tidy_done(world, self.criterion), {}


def judging_for(criterion: str | None, steps: int | None, template: str | WorldSpec | None,
                options: dict[str, Any] | None = None) -> Judging:
    """A judging without a session: a built-in world (or file) and a criterion."""
    spec = template if isinstance(template, WorldSpec) else \
        load_world(template or DEFAULT_TEMPLATE)
    name = criterion or _criterion_from_world(spec)
    return _judging(name, steps, spec, options)


def session_judging(store: EventStore, session: str, competence: str | None,
                    criterion: str | None = None, steps: int | None = None
                    ) -> tuple[Hierarchy, str, Judging]:
    """The hierarchy, competence and judging ``evaluate SESSION`` uses."""
    info, hierarchy = ev.teaching_hierarchy(store, session)
    label = ev.pick_competence(hierarchy, competence)
    settings = info.settings.get("evaluation") or {}
    template = load_world(settings["template"]) if settings.get("template") else \
        WorldSpec.from_dict(info.settings["world"])
    name = criterion or ev.criterion_of(info, template)
    return hierarchy, label, _judging(name, steps or settings.get("steps"), template, None)


def _criterion_from_world(spec: WorldSpec) -> str:
    from robota_teach.storage.store import SessionInfo

    return ev.criterion_of(SessionInfo("", "khepera", 0, "teaching", None, ""), spec)


def _judging(name: str, steps: int | None, template: WorldSpec,
             options: dict[str, Any] | None) -> Judging:
    from robota_teach.core.errors import ValidationError

    if name not in ev.DEFAULT_STEPS:
        raise ValidationError(f"unknown criterion {name!r}; built-in criteria: "
                              f"{', '.join(ev.DEFAULT_STEPS)}")
    if name == "tidy-up":  # Tidy Up on its own: only plastic canisters to tidy
        template = replace(template, objects=tuple(o for o in template.objects
                                                   if o.material == "plastic"))
    chosen = ev.RANDOM_OPTIONS[name] if options is None else options
    return Judging(name, int(steps or ev.DEFAULT_STEPS[name]), template, dict(chosen))
