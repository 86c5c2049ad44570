"""A Khepera teaching session being worked on: the replayed world, the hierarchy, new events.

Every command rebuilds this from the stored events: a fresh simulator reset with the session's
seed, then every recorded mould, execution and scaffold replayed in order (checking that each
regenerated state equals the stored one), while the hierarchy folds the same events. The command
then adds its own acts, which are validated by the fold, and the app appends ``new_events`` in
one call.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from robota_teach.core.errors import RobotaTeachError, ValidationError
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent
from robota_teach.core.khepera.competences import GOAL_LABEL, PRIMITIVES
from robota_teach.core.khepera.events import (
    SCAFFOLD_CHANGES,
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    MemoryKSet,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.selection import Executor
from robota_teach.core.retraction import Retractions, effective_events
from robota_teach.core.session import SessionStarted
from robota_teach.sim.khepera import (
    DEFAULT_BARCODES,
    Container,
    KheperaSim,
    Pose,
    WorldObject,
    WorldSpec,
)

MOULD_STEP_CAP = 400
"""Most primitives one moulded or executed competence may run while teaching."""


class ReplayDivergedError(RobotaTeachError):
    """The regenerated state differs from the stored one: the log and the simulator disagree."""


class World:
    """A simulator whose ``state_vector()`` is the last state it reported (no extra sensing).

    The replay must make exactly the same simulator calls as the original commands, so nothing
    but ``reset``, ``step`` and the scaffolding calls may touch the simulator's generator.
    """

    def __init__(self, spec: WorldSpec, seed: int) -> None:
        self.sim = KheperaSim(spec)
        state, _ = self.sim.reset(seed=seed)
        self.state = _tuple(state)

    def state_vector(self) -> tuple[float, ...]:
        return self.state

    def step(self, primitive: str, continuous: bool = False) -> tuple[Any, dict[str, Any]]:
        state, info = self.sim.step(primitive, continuous=continuous)
        self.state = _tuple(state)
        return self.state, info

    def scaffold(self, change: str, details: dict[str, Any]) -> None:
        apply_scaffold(self.sim, change, details)
        self.state = _tuple(self.sim.state_vector())


def _tuple(state: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in state)


def apply_scaffold(sim: KheperaSim, change: str, d: dict[str, Any]) -> None:
    """Carry out one recorded scaffold change on the simulator (details as in the event)."""
    try:
        if change == "object_placed":
            sim.place_object(WorldObject(str(d["id"]), str(d["material"]), float(d.get("x", 0)),
                                         float(d.get("y", 0))),
                             in_gripper=bool(d.get("in_gripper", False)))
        elif change == "object_removed":
            sim.remove_object(str(d["id"]))
        elif change == "lamp_switched":
            sim.set_lamp(bool(d["on"]))
        elif change == "robot_moved":
            sim.move_robot(Pose(float(d["x"]), float(d["y"]), float(d["heading"])))
        elif change == "container_placed":
            name = str(d["name"])
            code = d.get("barcode", DEFAULT_BARCODES.get(name, (1,)))
            sim.place_container(Container(name, float(d["x"]), float(d["y"]),
                                          tuple(int(b) for b in code)))
        elif change == "container_removed":
            sim.remove_container(str(d["name"]))
        else:
            raise ValidationError(
                f"unknown scaffold change {change!r}; expected one of {', '.join(SCAFFOLD_CHANGES)}"
            )
    except KeyError as exc:
        raise ValidationError(f"scaffold {change}: missing detail {exc.args[0]!r}") from None


class TeachingSession:
    """Replays a session's stored events, then records new teaching acts."""

    def __init__(self, stored: Sequence[StoredEvent]) -> None:
        if not stored or not isinstance(stored[0].event, SessionStarted):
            raise ValidationError("a session stream must start with SessionStarted")
        started = stored[0].event
        if started.robot != "khepera":
            raise ValidationError(f"session {started.name!r} is a {started.robot} session, "
                                  "not a khepera one")
        self.name = started.name
        self.settings = dict(started.settings)
        self.world = World(WorldSpec.from_dict(self.settings["world"]), started.seed)
        self.hierarchy = Hierarchy()
        self.hierarchy.apply(stored[0])
        self.version = len(stored)
        self.new_events: list[NewEvent] = []
        self.lesson_k: int | None = None
        # Retracted events still happened to the world, but the hierarchy (what was learned,
        # which validates and executes new commands) leaves them out, as the projection does.
        self._retractions = Retractions.of(stored)
        for item in stored[1:]:
            self._replay(item)

    def refold(self, stored: Sequence[StoredEvent]) -> None:
        """Fold the hierarchy again from ``stored`` (this session's events so far), leaving
        out what its retractions name: after a retraction or restore was appended (``undo``,
        ``episodes drop``), which changes which earlier events count. The world stays as is."""
        self.hierarchy = Hierarchy()
        for item in effective_events(stored):
            self.hierarchy.apply(item)
        self._retractions = Retractions.of(stored)

    # --------------------------------------------------------------- replay
    def _replay(self, item: StoredEvent) -> None:
        ev = item.event
        if isinstance(ev, PrimitiveMoulded | NegativeExampleMarked | CompetenceExecuted):
            self._check_state(item, ev.state)
            for primitive in ev.executed:
                self.world.step(primitive, continuous=ev.continuous)
        elif isinstance(ev, GoalMarked):
            self._check_state(item, ev.state)
        elif isinstance(ev, ScaffoldChanged):
            self.world.scaffold(ev.change, dict(ev.details))
        if not self._retractions.covers(item):
            self.hierarchy.apply(item)

    def _check_state(self, item: StoredEvent, stored: tuple[float, ...]) -> None:
        if tuple(stored) != self.world.state:
            raise ReplayDivergedError(
                f"replay of session {self.name!r} diverged at version {item.version} "
                f"({item.event_type}): stored state {list(stored)} != regenerated "
                f"{list(self.world.state)}"
            )

    # ------------------------------------------------------------ recording
    @property
    def sim(self) -> KheperaSim:
        """Ground truth, for scripted teachers (the learner never reads it)."""
        return self.world.sim

    def record(self, event: DomainEvent) -> None:
        """Validate ``event`` by folding it, then keep it for the append."""
        self.hierarchy.apply(event)
        self.new_events.append(NewEvent(event, int(self.world.sim.tick)))

    def start(self, level: str, label: str, k: int | None = None) -> None:
        """Start learning; ``k`` (or ``self.lesson_k`` set by a lesson step) overrides the
        table's k rule, recorded as a MemoryKSet event when it changes anything."""
        self.record(LearningStarted(level, label))
        k = k if k is not None else self.lesson_k
        if k is not None and self.hierarchy.k_of.get(label) != k:
            self.record(MemoryKSet(label, k))

    def stop(self) -> None:
        if self.hierarchy.active is None:
            raise ValidationError("cannot stop learning: not learning")
        self.record(LearningStopped(self.hierarchy.active))

    def check_action(self, action: str) -> None:
        if not self.hierarchy.is_action(action):
            raise ValidationError(
                f"unknown action {action!r}; valid actions: {', '.join(self.hierarchy.actions())}"
            )

    def _run_action(self, action: str, continuous: bool) -> tuple[tuple[str, ...], bool]:
        self.check_action(action)
        if action in PRIMITIVES:
            self.world.step(action, continuous=continuous)
            return (action,), False
        trace = Executor(self.hierarchy, self.world, MOULD_STEP_CAP, continuous,
                         MOULD_STEP_CAP).run(action)
        return trace.primitives, trace.capped_tasks > 0 or trace.reason == "steps"

    def mould(self, action: str, continuous: bool = False) -> None:
        """One moulding step (learning) or, when not learning, an intermediate-mode execution."""
        if self.hierarchy.active is None:
            self.execute(action, continuous)
            return
        if action == self.hierarchy.active:
            raise ValidationError(f"{action!r} is being learned; it cannot be its own action")
        state = self.world.state
        self.check_action(action)
        self.hierarchy.apply(PrimitiveMoulded(action, continuous, state, ()))  # validate first
        executed, _ = self._run_action(action, continuous)
        event = PrimitiveMoulded(action, continuous, state, executed)
        self.new_events.append(NewEvent(event, int(self.world.sim.tick)))

    def execute(self, action: str, continuous: bool = False) -> CompetenceExecuted:
        state = self.world.state
        executed, capped = self._run_action(action, continuous)
        event = CompetenceExecuted(action, continuous, state, executed, capped)
        self.record(event)
        return event

    def goal(self) -> None:
        self.record(GoalMarked(self.world.state))

    def negative(self, rejected: str, action: str, continuous: bool = False) -> None:
        """In the current state ``rejected`` is wrong: record ``action`` and carry it out."""
        state = self.world.state
        if rejected != GOAL_LABEL:
            self.check_action(rejected)
        self.hierarchy.apply(NegativeExampleMarked(state, rejected, action, continuous, ()))
        executed, _ = self._run_action(action, continuous)
        event = NegativeExampleMarked(state, rejected, action, continuous, executed)
        self.new_events.append(NewEvent(event, int(self.world.sim.tick)))

    def scaffold(self, change: str, **details: Any) -> None:
        self.world.scaffold(change, details)
        self.record(ScaffoldChanged(change, details))
