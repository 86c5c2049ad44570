"""The teaching budget of a Khepera session, in the paper's terms, read from its events.

The paper reports Tidy Up as "seven steps, up to three scaffolding experiences per task and up
to fifteen moulding experiences per scaffold". We count the same things:

- a **scaffold** is an environment the teacher set up: the objects, containers and lamp as the
  scaffold events left them. Putting the robot somewhere is not a scaffold (it is how every
  moulding episode starts, "place the robot in an obstacle facing situation"), and setting the
  same environment up again (the canister put back where it was) is the same scaffold;
- a **moulding episode** is one start/stop of learning the competence; its scaffold is the
  environment when it started, with any change made during it;
- **moulds** are the moulding steps and negative examples recorded while learning it;
- **placements** are the robot moves made to start its episodes.

Pure: give it the session's events (retracted ones left out) in order.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.khepera.events import (
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.khepera.selection import CONTINUOUS_STEP_FACTOR

_KEYED = {"object_placed": ("object", "id"), "object_removed": ("object", "id"),
          "container_placed": ("container", "name"), "container_removed": ("container", "name"),
          "lamp_switched": ("lamp", None)}


@dataclass
class CompetenceBudget:
    """What teaching one competence took."""

    level: str
    episodes: int = 0
    moulds: int = 0
    placements: int = 0
    longest_goal_episode: int = 0  # the longest goal-reaching episode, in discrete primitives
    per_scaffold: dict[str, int] = field(default_factory=dict)  # scaffold key -> episodes

    @property
    def scaffolds(self) -> int:
        return len(self.per_scaffold)

    @property
    def max_episodes_per_scaffold(self) -> int:
        return max(self.per_scaffold.values(), default=0)

    def to_dict(self) -> dict[str, Any]:
        return {"level": self.level, "episodes": self.episodes, "scaffolds": self.scaffolds,
                "max_episodes_per_scaffold": self.max_episodes_per_scaffold,
                "episodes_per_scaffold": sorted(self.per_scaffold.values(), reverse=True),
                "moulds": self.moulds, "placements": self.placements,
                "longest_goal_episode": self.longest_goal_episode}


class _Counter:
    def __init__(self) -> None:
        self.setup: dict[str, str] = {}
        self.budgets: dict[str, CompetenceBudget] = {}
        self.active: str | None = None
        self.episode_setups: list[str] = []
        self.placements = 0
        self.ran = 0  # in thirds of a discrete primitive: a continuous one lasts one third
        self.reached_goal = False

    def key(self) -> str:
        return json.dumps(self.setup, sort_keys=True)

    def apply(self, ev: DomainEvent) -> None:
        if isinstance(ev, ScaffoldChanged):
            self._scaffold(ev)
        elif isinstance(ev, LearningStarted):
            budget = self.budgets.setdefault(ev.label, CompetenceBudget(ev.level))
            budget.episodes += 1
            budget.placements += self.placements
            self.placements = 0
            self.active = ev.label
            self.episode_setups = [self.key()]
            self.ran, self.reached_goal = 0, False
        elif isinstance(ev, PrimitiveMoulded | NegativeExampleMarked | CompetenceExecuted) \
                and self.active:
            self.ran += len(ev.executed) * (1 if ev.continuous else CONTINUOUS_STEP_FACTOR)
            if not isinstance(ev, CompetenceExecuted):
                self.budgets[self.active].moulds += 1
        elif isinstance(ev, GoalMarked):
            self.reached_goal = True
        elif isinstance(ev, LearningStopped) and self.active:
            budget = self.budgets[self.active]
            scaffold = " then ".join(dict.fromkeys(self.episode_setups))
            budget.per_scaffold[scaffold] = budget.per_scaffold.get(scaffold, 0) + 1
            if self.reached_goal:
                budget.longest_goal_episode = max(budget.longest_goal_episode,
                                                  -(-self.ran // CONTINUOUS_STEP_FACTOR))
            self.active = None

    def _scaffold(self, ev: ScaffoldChanged) -> None:
        if ev.change == "robot_moved":
            if self.active is None:
                self.placements += 1
            return
        kind, name_field = _KEYED.get(ev.change, (ev.change, None))
        name = f"{kind}:{ev.details.get(name_field, '')}" if name_field else kind
        self.setup[name] = json.dumps({"change": ev.change, **dict(ev.details)}, sort_keys=True)
        if self.active is not None:
            self.episode_setups.append(self.key())


def teaching_budget(events: Iterable[DomainEvent | StoredEvent]) -> dict[str, CompetenceBudget]:
    """Per competence label, in the order first taught."""
    counter = _Counter()
    for item in events:
        counter.apply(item.event if isinstance(item, StoredEvent) else item)
    return counter.budgets


CAP_FACTOR = 2
"""A task may run this many times as many primitives as the longest episode it was taught in."""


def task_caps(budgets: dict[str, CompetenceBudget], floor: int) -> dict[str, int]:
    """The step cap of each task: ``CAP_FACTOR`` times its longest goal-reaching episode, and
    at least ``floor``. A safety net only: a task that needs more than twice what its teacher
    ever showed it is stuck."""
    return {label: max(floor, CAP_FACTOR * b.longest_goal_episode)
            for label, b in budgets.items() if b.level == "task"}


def budget_summary(budgets: dict[str, CompetenceBudget]) -> dict[str, Any]:
    """The figures the paper gives, over the tasks and behaviours (sequences take no scaffold):
    the most scaffolds of one competence, the most episodes of one scaffold, and the moulds in
    all (the lesson adds its steps, the entries of its curriculum)."""
    taught = [b for b in budgets.values() if b.level != "sequence"]
    return {
        "competences": len(budgets),
        "max_scaffolds_per_competence": max((b.scaffolds for b in taught), default=0),
        "max_episodes_per_scaffold": max((b.max_episodes_per_scaffold for b in taught),
                                         default=0),
        "moulds": sum(b.moulds for b in budgets.values()),
        "episodes": sum(b.episodes for b in budgets.values()),
    }
