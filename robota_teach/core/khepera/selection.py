"""Free-flow, top-down action selection over a learned hierarchy.

The competence being run picks an action for the current state by its kNN table (a behaviour or
task) or its recorded list (a sequence). A primitive is executed at once; a sequence runs its
actions in order without looking at the state; a task is iterated, polling the state after each
primitive, until its table's choice for the current state is the goal label. A behaviour never
chooses a goal and runs until the step budget is spent.

The simulator is duck-typed: it needs ``state_vector()`` and
``step(primitive, continuous=...) -> (state, info)`` with ``info["collided"]``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.competences import GOAL_LABEL, PRIMITIVES
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.wording import unknown

TASK_STEP_CAP = 150
"""Most primitives one task invocation may run before it is stopped and reported as capped."""

CONTINUOUS_STEP_FACTOR = 3
"""A discrete move or turn lasts 3 ticks, a continuous primitive 1: in continuous mode the
default step budget and the task step cap are 3 times larger, giving the robot the same time."""

STALL_LIMIT = 50
"""Most consecutive selections without a primitive before a run is declared stalled."""


class SimLike(Protocol):
    def state_vector(self) -> Any: ...

    def step(self, primitive: str, continuous: bool = False) -> tuple[Any, dict[str, Any]]: ...


@dataclass(frozen=True)
class TraceStep:
    """One executed primitive: the state it was chosen in and the choice at each level."""

    state: tuple[float, ...]
    chain: tuple[str, ...]
    collided: bool


@dataclass
class Trace:
    """What one execution did. ``reason``: goal, done, steps, stalled (see ``execute``).

    ``task_runs`` counts task invocations that executed at least one primitive (an invocation
    already at its goal does nothing and is not counted); ``capped_tasks`` those of them that
    were stopped by the step cap.
    """

    steps: list[TraceStep] = field(default_factory=list)
    reason: str = "done"
    capped_tasks: int = 0
    task_runs: int = 0

    @property
    def primitives(self) -> tuple[str, ...]:
        return tuple(s.chain[-1] for s in self.steps)

    @property
    def collisions(self) -> int:
        """Steps whose motion was blocked by contact (a long push counts every step)."""
        return sum(1 for s in self.steps if s.collided)


class _Stop(Exception):
    def __init__(self, reason: str) -> None:
        self.reason = reason


class Executor:
    """Runs competences of ``hierarchy`` on ``sim`` within a budget of ``max_steps`` primitives."""

    def __init__(
        self,
        hierarchy: Hierarchy,
        sim: SimLike,
        max_steps: int,
        continuous: bool = False,
        task_step_cap: int = TASK_STEP_CAP,
        should_stop: Callable[[], bool] | None = None,
        task_caps: Mapping[str, int] | None = None,
    ) -> None:
        """``task_caps`` gives some tasks a cap of their own instead of ``task_step_cap``."""
        self.hierarchy = hierarchy
        self.task_caps = dict(task_caps or {})
        self.should_stop = should_stop
        self.sim = sim
        self.max_steps = max_steps
        self.continuous = continuous
        self.task_step_cap = task_step_cap
        self.trace = Trace()
        self._idle_selections = 0

    def run(self, action: str) -> Trace:
        """Execute ``action`` (primitive or competence) until it ends or the budget is spent.

        ``reason`` is "goal" when a task reached its goal, "done" when a primitive or sequence
        finished, "steps" when the budget ran out (always, for a behaviour), "stalled" when
        selections stopped executing primitives, "settled" when ``should_stop`` said so.
        """
        if not self.hierarchy.is_action(action):
            raise ValidationError(unknown("action", action, self.hierarchy.actions()))
        try:
            self._do(action, (), self.continuous)
            level = self.hierarchy.competences.get(action)
            self.trace.reason = "goal" if level is not None and level.level == "task" else "done"
        except _Stop as stop:
            self.trace.reason = stop.reason
        return self.trace

    def _do(self, action: str, chain: tuple[str, ...], continuous: bool) -> None:
        if action in PRIMITIVES:
            self._primitive(action, chain + (action,), continuous)
            return
        comp = self.hierarchy.competences[action]
        if comp.level == "sequence":
            for sub in comp.steps:
                self._do(sub, chain + (action,), continuous)
        elif comp.level == "task":
            self._task(action, chain + (action,))
        else:
            self._behaviour(action, chain + (action,))

    def _choose(self, label: str) -> str:
        self._idle_selections += 1
        if self._idle_selections > STALL_LIMIT:
            raise _Stop("stalled")
        state = [float(v) for v in self.sim.state_vector()]
        return self.hierarchy.choose(label, state)

    def _task(self, label: str, chain: tuple[str, ...]) -> None:
        start = len(self.trace.steps)
        cap = self.task_caps.get(label, self.task_step_cap)
        try:
            while True:
                choice = self._choose(label)
                if choice == GOAL_LABEL:
                    return
                if len(self.trace.steps) - start >= cap:
                    self.trace.capped_tasks += 1
                    return
                if self._select(label, choice, chain) == GOAL_LABEL:
                    return
        finally:
            if len(self.trace.steps) > start:
                self.trace.task_runs += 1

    def _behaviour(self, label: str, chain: tuple[str, ...]) -> None:
        while True:
            choice = self._choose(label)
            if choice == GOAL_LABEL:  # a behaviour has no goals; only reachable via bad data
                raise _Stop("stalled")
            self._select(label, choice, chain)

    def _select(self, label: str, choice: str, chain: tuple[str, ...]) -> str:
        """Run ``choice``; if it is a task already at its goal, run the next choice instead.

        A task that ends without moving has nothing to offer in this state, so the parent
        takes its nearest differing record (see ``alternative``). Returns what was run.
        """
        before = len(self.trace.steps)
        self._do(choice, chain, self.continuous)
        if len(self.trace.steps) > before or self.hierarchy.level_of_action(choice) != "task":
            return choice
        state = [float(v) for v in self.sim.state_vector()]
        alt = alternative(self.hierarchy, label, state, {choice})
        if alt is None or alt == GOAL_LABEL:
            return GOAL_LABEL if alt == GOAL_LABEL else choice
        self._do(alt, chain, self.continuous)
        return alt

    def _primitive(self, primitive: str, chain: tuple[str, ...], continuous: bool) -> None:
        if len(self.trace.steps) >= self.max_steps:
            raise _Stop("steps")
        state = tuple(float(v) for v in self.sim.state_vector())
        _, info = self.sim.step(primitive, continuous=continuous)
        self.trace.steps.append(TraceStep(state, chain, bool(info.get("collided", False))))
        self._idle_selections = 0
        if self.should_stop is not None and self.should_stop():
            raise _Stop("settled")


def alternative(
    hierarchy: Hierarchy, label: str, state: list[float], excluded: set[str], max_k: int = 12
) -> str | None:
    """The label of the nearest distance level of ``label``'s table holding a label outside
    ``excluded``: the majority of such labels at that level (ties: the lowest row index)."""
    table = hierarchy.tables[label]
    levels: dict[int, list[tuple[int, str]]] = {}
    for n in table.neighbours(state, k=min(max_k, len(table))):
        if n.label not in excluded:
            levels.setdefault(n.level, []).append((n.index, n.label))
    if not levels:
        return None
    rows = levels[min(levels)]
    counts: dict[str, int] = {}
    for _, name in rows:
        counts[name] = counts.get(name, 0) + 1
    best = max(counts.values())
    return next(name for _, name in sorted(rows) if counts[name] == best)


def execute(
    hierarchy: Hierarchy,
    sim: SimLike,
    action: str,
    max_steps: int,
    continuous: bool = False,
    task_step_cap: int = TASK_STEP_CAP,
    should_stop: Callable[[], bool] | None = None,
) -> Trace:
    """Run ``action`` on ``sim`` and return the trace (see ``Executor.run``)."""
    return Executor(hierarchy, sim, max_steps, continuous, task_step_cap, should_stop).run(action)
