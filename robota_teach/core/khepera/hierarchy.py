"""The competence hierarchy and its kNN tables, as a fold of a session's events.

``Hierarchy.apply(event)`` advances the state by one event (in place, returning itself, so an
incremental projection can keep one instance per session); ``apply(state, event)`` and
``rebuild(events)`` are the functional forms. The fold reads only event payloads, never clocks,
so the same events always give the same hierarchy. It also validates: an event that makes no
sense in the current state (moulding while not learning, an unknown action, a goal outside a
task) raises ``ValidationError``, which is how the app checks a command before appending it.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from robota_teach.core.errors import ValidationError
from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.khepera.competences import (
    GOAL_LABEL,
    PRIMITIVES,
    STATE_FEATURES,
    Competence,
    Effort,
    check_label,
    check_level,
    check_state,
)
from robota_teach.core.khepera.events import (
    GoalMarked,
    LearningStarted,
    LearningStopped,
    MemoryKSet,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.knn import MemoryTable
from robota_teach.core.wording import unknown


class Hierarchy:
    """Competences, their memory tables, the episode in progress and the teaching effort."""

    def __init__(self) -> None:
        self.competences: dict[str, Competence] = {}
        self.tables: dict[str, MemoryTable] = {}
        self.effort: dict[str, Effort] = {}
        self.active: str | None = None
        self.active_level: str | None = None
        self.top: str | None = None
        self.events_applied = 0
        self.k_of: dict[str, int] = {}
        self._pending_steps: list[str] = []
        self._pending_scaffolds = 0

    # ----------------------------------------------------------------- queries
    def actions(self) -> tuple[str, ...]:
        """Every action usable now: the primitives, then the finished competences by name."""
        done = sorted(c for c in self.competences if c != self.active)
        return PRIMITIVES + tuple(done)

    def is_action(self, name: str) -> bool:
        return name in PRIMITIVES or name in self.competences

    def level_of(self, label: str) -> str:
        return self.competences[label].level

    def level_of_action(self, action: str) -> str:
        """``primitive`` for a primitive, else the competence's level."""
        return "primitive" if action in PRIMITIVES else self.competences[action].level

    def table(self, label: str) -> MemoryTable:
        return self.tables[label]

    def choose(self, label: str, state: list[float]) -> str:
        """What competence ``label``'s table picks for ``state`` (its k rule or override)."""
        return str(self.tables[label].predict([state])[0])

    def effort_dict(self) -> dict[str, dict[str, int]]:
        return {label: e.to_dict() for label, e in sorted(self.effort.items())}

    def uses_transitively(self, label: str, target: str) -> bool:
        """Whether competence ``label`` (or anything it uses) is ``target``."""
        seen: set[str] = set()
        todo = [label]
        while todo:
            name = todo.pop()
            if name == target:
                return True
            if name in seen or name not in self.competences:
                continue
            seen.add(name)
            todo.extend(self.competences[name].uses)
        return False

    # ------------------------------------------------------------------- fold
    def apply(self, event: DomainEvent | StoredEvent) -> Hierarchy:
        ev = event.event if isinstance(event, StoredEvent) else event
        handler = _HANDLERS.get(type(ev))
        if handler is not None:
            handler(self, ev)
        self.events_applied += 1
        return self

    def _start(self, ev: LearningStarted) -> None:
        if self.active is not None:
            raise ValidationError(f"already learning {self.active!r}; stop it first")
        check_level(ev.level)
        check_label(ev.label)
        existing = self.competences.get(ev.label)
        if existing is not None and existing.level != ev.level:
            raise ValidationError(
                f"{ev.label!r} is a {existing.level}, it cannot be extended as a {ev.level}"
            )
        self.active, self.active_level = ev.label, ev.level
        self._pending_steps = []
        effort = self.effort.setdefault(ev.label, Effort())
        effort.episodes += 1
        effort.scaffolds += self._pending_scaffolds
        self._pending_scaffolds = 0

    def _stop(self, ev: LearningStopped) -> None:
        label = self._require_active("stop learning")
        if ev.label != label:
            raise ValidationError(f"learning {label!r}, not {ev.label!r}")
        level = self.active_level or ""
        comp = self.competences.get(label)
        if level == "sequence":
            if not self._pending_steps:
                raise ValidationError(f"sequence {label!r} has no actions: mould some first")
            comp = comp or Competence(label, level)
            comp.steps = tuple(self._pending_steps)
            comp.uses = {a for a in comp.steps if a not in PRIMITIVES}
            self.competences[label] = comp
        elif comp is None:
            raise ValidationError(f"{level} {label!r} has no examples: mould some first")
        if level == "behaviour":
            self.top = label
        self.active = self.active_level = None
        self._pending_steps = []

    def _mould(self, ev: PrimitiveMoulded) -> None:
        label = self._require_active("mould")
        self._check_action(label, ev.action)
        self.effort[label].moulding_steps += 1
        if self.active_level == "sequence":
            self._pending_steps.append(ev.action)
            return
        self._add_row(label, ev.state, ev.action)

    def _goal(self, ev: GoalMarked) -> None:
        label = self._require_active("mark a goal")
        if self.active_level != "task":
            raise ValidationError(f"only a task has goals; {label!r} is a {self.active_level}")
        self._add_row(label, ev.state, GOAL_LABEL)
        self.competences[label].goals += 1

    def _negative(self, ev: NegativeExampleMarked) -> None:
        label = self._require_active("mark a negative example")
        if self.active_level == "sequence":
            raise ValidationError("a sequence has no state, so it takes no negative examples")
        self._check_action(label, ev.action)
        if ev.rejected == ev.action:
            raise ValidationError("a negative example must correct the rejected action")
        if not (self.is_action(ev.rejected) or ev.rejected == GOAL_LABEL):
            raise ValidationError(f"rejected action {ev.rejected!r} is not a known action")
        self.effort[label].moulding_steps += 1
        self._add_row(label, ev.state, ev.action)
        self.competences[label].negatives.append((ev.rejected, ev.action))

    def _scaffold(self, ev: ScaffoldChanged) -> None:
        if self.active is None:
            self._pending_scaffolds += 1
        else:
            self.effort[self.active].scaffolds += 1

    def _set_k_event(self, ev: MemoryKSet) -> None:
        check_label(ev.label)
        if not 1 <= ev.k <= 50:
            raise ValidationError(f"k must be between 1 and 50, got {ev.k}")
        self._set_k(ev.label, ev.k)

    def _set_k(self, label: str, k: int) -> None:
        self.k_of[label] = k
        old = self.tables.get(label)
        if old is not None and old.k != k:
            table = MemoryTable(list(STATE_FEATURES), k=k)
            rows = old.rows()
            if rows:
                table.add_many([r for r, _ in rows], [lab for _, lab in rows])
            self.tables[label] = table

    # ---------------------------------------------------------------- helpers
    def _require_active(self, what: str) -> str:
        if self.active is None:
            raise ValidationError(f"cannot {what}: not learning (start learning first)")
        return self.active

    def _check_action(self, label: str, action: str) -> None:
        if not self.is_action(action):
            raise ValidationError(unknown("action", action, self.actions()))
        if action == label or self.uses_transitively(action, label):
            raise ValidationError(f"{action!r} uses {label!r}: a competence cannot use itself")

    def _add_row(self, label: str, state: tuple[float, ...], row_label: str) -> None:
        check_state(state)
        comp = self.competences.get(label)
        if comp is None:
            comp = Competence(label, self.active_level or "")
            self.competences[label] = comp
            self.tables[label] = MemoryTable(list(STATE_FEATURES), k=self.k_of.get(label))
        self.tables[label].add([float(v) for v in state], row_label)
        comp.rows += 1
        if row_label != GOAL_LABEL and row_label not in PRIMITIVES:
            comp.uses.add(row_label)

    # ------------------------------------------------------------- checkpoints
    def to_state(self) -> dict[str, Any]:
        """Everything the fold holds, JSON-able: ``from_state(h.to_state())`` continues the
        fold exactly where ``h`` was (a projection checkpoint)."""
        return {
            "competences": {k: c.to_dict() for k, c in sorted(self.competences.items())},
            "tables": {k: t.to_state() for k, t in sorted(self.tables.items())},
            "effort": self.effort_dict(),
            "k_of": dict(sorted(self.k_of.items())),
            "active": self.active,
            "active_level": self.active_level,
            "top": self.top,
            "events_applied": self.events_applied,
            "pending_steps": list(self._pending_steps),
            "pending_scaffolds": self._pending_scaffolds,
        }

    @classmethod
    def from_state(cls, data: dict[str, Any]) -> Hierarchy:
        h = cls()
        for label, c in data["competences"].items():
            h.competences[label] = Competence(
                c["label"], c["level"], tuple(c["steps"]), c["rows"], c["goals"],
                [(a, b) for a, b in c["negatives"]], set(c["uses"]))
        h.tables = {k: MemoryTable.from_state(v) for k, v in data["tables"].items()}
        h.effort = {k: Effort(**v) for k, v in data["effort"].items()}
        h.k_of = {k: int(v) for k, v in data.get("k_of", {}).items()}
        h.active, h.active_level, h.top = data["active"], data["active_level"], data["top"]
        h.events_applied = int(data["events_applied"])
        h._pending_steps = list(data["pending_steps"])
        h._pending_scaffolds = int(data["pending_scaffolds"])
        return h

    def summary(self) -> dict[str, Any]:
        """A JSON-able description of the hierarchy (for show commands and equality tests)."""
        return {
            "competences": {k: c.to_dict() for k, c in sorted(self.competences.items())},
            "effort": self.effort_dict(),
            "active": self.active,
            "top": self.top,
            "events_applied": self.events_applied,
        }


_HANDLERS: dict[type, Any] = {
    LearningStarted: Hierarchy._start,
    LearningStopped: Hierarchy._stop,
    PrimitiveMoulded: Hierarchy._mould,
    GoalMarked: Hierarchy._goal,
    NegativeExampleMarked: Hierarchy._negative,
    ScaffoldChanged: Hierarchy._scaffold,
    MemoryKSet: Hierarchy._set_k_event,
}


def apply(state: Hierarchy | None, event: DomainEvent | StoredEvent) -> Hierarchy:
    """Functional form of the fold: ``apply(None, e)`` starts from an empty hierarchy."""
    return (state if state is not None else Hierarchy()).apply(event)


def rebuild(events: Iterable[DomainEvent | StoredEvent]) -> Hierarchy:
    """Fold ``events`` from scratch."""
    state = Hierarchy()
    for event in events:
        state.apply(event)
    return state
