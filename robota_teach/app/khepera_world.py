"""A Khepera teaching session being worked on: the world, the hierarchy, the new events.

A session is rebuilt either from the start (``TeachingSession(stored)``: a fresh simulator reset
with the session's seed, every recorded mould, execution and scaffold replayed in order, checking
that each regenerated state equals the stored one, while the hierarchy folds the same events) or
from a checkpoint (``TeachingSession.resume``: a restored world and the memory projection's
hierarchy, see ``app.live``). Acts are then validated by the fold and kept in ``new_events`` for
one append.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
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
    PoseTuple,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.selection import Executor, TraceStep
from robota_teach.core.retraction import effective_events
from robota_teach.core.session import SessionStarted
from robota_teach.core.wording import unknown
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

    journal: list[tuple[str, dict[str, Any]]] | None = None
    """When a list, every step's (primitive, info) is appended to it (for reports)."""

    def __init__(self, spec: WorldSpec, seed: int) -> None:
        self.sim = KheperaSim(spec)
        state, _ = self.sim.reset(seed=seed)
        self.state = _tuple(state)

    @classmethod
    def restored(cls, spec: WorldSpec, data: dict[str, Any]) -> World:
        """The world a ``sim.to_state()`` checkpoint describes (ValidationError if not one)."""
        world = cls.__new__(cls)
        world.sim = KheperaSim.from_state(spec, data)
        world.state = _tuple(world.sim.state_vector())
        return world

    def state_vector(self) -> tuple[float, ...]:
        return self.state

    def pose(self) -> PoseTuple:
        """Where the robot is (ground truth, recorded for analysis; never learned from)."""
        p = self.sim.pose
        return (float(p.x), float(p.y), float(p.heading))

    def step(self, primitive: str, continuous: bool = False) -> tuple[Any, dict[str, Any]]:
        state, info = self.sim.step(primitive, continuous=continuous)
        self.state = _tuple(state)
        if self.journal is not None:
            self.journal.append((primitive, info))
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
            raise ValidationError(unknown("scaffold change", change, SCAFFOLD_CHANGES))
    except KeyError as exc:
        raise ValidationError(f"scaffold {change}: missing detail {exc.args[0]!r}") from None


def replay_world(world: World, session: str, items: Iterable[StoredEvent]) -> None:
    """Re-drive ``world`` through the stored events' moves and scaffolds, checking each stored
    state against the regenerated one (ReplayDivergedError where they differ)."""
    for item in items:
        ev = item.event
        if isinstance(ev, PrimitiveMoulded | NegativeExampleMarked | CompetenceExecuted):
            _check_state(session, item, ev.state, world.state)
            _check_pose(session, item, ev.pose, world.pose())
            for primitive in ev.executed:
                world.step(primitive, continuous=ev.continuous)
        elif isinstance(ev, GoalMarked):
            _check_state(session, item, ev.state, world.state)
            _check_pose(session, item, ev.pose, world.pose())
        elif isinstance(ev, ScaffoldChanged):
            world.scaffold(ev.change, dict(ev.details))


def _check_state(session: str, item: StoredEvent, stored: tuple[float, ...],
                 regenerated: tuple[float, ...]) -> None:
    if tuple(stored) != regenerated:
        raise ReplayDivergedError(
            f"replay of session {session!r} diverged at version {item.version} "
            f"({item.event_type}): stored state ({', '.join(map(str, stored))}) differs from the "
            f"regenerated ({', '.join(map(str, regenerated))})"
        )


def _check_pose(session: str, item: StoredEvent, stored: PoseTuple | None,
                regenerated: PoseTuple) -> None:
    if stored is not None and tuple(stored) != regenerated:
        raise ReplayDivergedError(
            f"replay of session {session!r} diverged at version {item.version} "
            f"({item.event_type}): stored pose {list(stored)} != regenerated "
            f"{list(regenerated)}"
        )


def started_event(stored: Sequence[StoredEvent]) -> SessionStarted:
    """The khepera ``SessionStarted`` a stream begins with (ValidationError if it does not)."""
    if not stored or not isinstance(stored[0].event, SessionStarted):
        raise ValidationError("a session stream must start with SessionStarted")
    started = stored[0].event
    if started.robot != "khepera":
        raise ValidationError(f"session {started.name!r} is a {started.robot} session, "
                              "not a khepera one")
    return started


def hierarchy_of(stored: Sequence[StoredEvent]) -> Hierarchy:
    """The hierarchy teaching commands see after ``stored``, as the memory projection has it.

    Retracted events still happened to the world, but the hierarchy (what was learned, which
    validates and executes new commands) leaves them out.
    """
    hierarchy = Hierarchy()
    for item in effective_events(stored):
        hierarchy.apply(item)
    return hierarchy


def world_of(name: str, settings: dict[str, Any]) -> WorldSpec:
    """The world a session teaches in; a session of imported tables only has none."""
    world = settings.get("world")
    if not isinstance(world, dict):
        raise ValidationError(
            f"session {name!r} has no world to teach or run in (a session made by `memory "
            "import` holds imported tables only); teach in a session made by `session new` or "
            "`lesson run`"
        )
    return WorldSpec.from_dict(world)


StepWatcher = Callable[[TraceStep], bool]
"""Called after every primitive of an execution; returning False stops the execution there."""


class TeachingSession:
    """A session's world and hierarchy; records new teaching acts into ``new_events``."""

    def __init__(self, stored: Sequence[StoredEvent]) -> None:
        """Replay ``stored`` (the whole stream) from the start."""
        started = started_event(stored)
        self._setup(started, World(world_of(started.name, dict(started.settings)),
                                   started.seed), hierarchy_of(stored), len(stored))
        replay_world(self.world, self.name, stored[1:])

    @classmethod
    def resume(cls, started: SessionStarted, world: World, hierarchy: Hierarchy,
               version: int) -> TeachingSession:
        """A session at stream ``version`` whose world and hierarchy are already rebuilt."""
        session = cls.__new__(cls)
        session._setup(started, world, hierarchy, version)
        return session

    def _setup(self, started: SessionStarted, world: World, hierarchy: Hierarchy,
               version: int) -> None:
        self.name = started.name
        self.settings = dict(started.settings)
        self.world = world
        self.hierarchy = hierarchy
        self.version = version
        self.new_events: list[NewEvent] = []
        self.lesson_k: int | None = None

    def refold(self, stored: Sequence[StoredEvent]) -> None:
        """Fold the hierarchy again from ``stored`` (this session's events so far), leaving
        out what its retractions name: after a retraction or restore was appended (``undo``,
        ``episodes drop``), which changes which earlier events count. The world stays as is."""
        self.hierarchy = hierarchy_of(stored)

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
            raise ValidationError(unknown("action", action, self.hierarchy.actions()))

    def _run_action(self, action: str, continuous: bool, watch: StepWatcher | None = None,
                    stop_after: int | None = None) -> tuple[tuple[str, ...], bool, bool]:
        """Run ``action``: (primitives run, capped, stopped). ``watch`` sees every primitive and
        may stop the run; ``stop_after`` stops it after that many primitives (a replay)."""
        self.check_action(action)
        if action in PRIMITIVES:
            state = self.world.state
            _, info = self.world.step(action, continuous=continuous)
            if watch is not None:
                watch(TraceStep(state, (action,), bool(info.get("collided", False))))
            return (action,), False, False
        executor = Executor(self.hierarchy, self.world, MOULD_STEP_CAP, continuous,
                            MOULD_STEP_CAP)
        stopped = False

        def should_stop() -> bool:
            nonlocal stopped
            steps = executor.trace.steps
            replayed = stop_after is not None and len(steps) >= stop_after
            stopped = replayed or (watch is not None and not watch(steps[-1]))
            return stopped

        if watch is not None or stop_after is not None:
            executor.should_stop = should_stop
        trace = executor.run(action)
        return trace.primitives, trace.capped_tasks > 0 or trace.reason == "steps", stopped

    def mould(self, action: str, continuous: bool = False) -> None:
        """One moulding step (learning) or, when not learning, an intermediate-mode execution."""
        if self.hierarchy.active is None:
            self.execute(action, continuous)
            return
        if action == self.hierarchy.active:
            raise ValidationError(f"{action!r} is being learned; it cannot be its own action")
        state, pose = self.world.state, self.world.pose()
        self.check_action(action)
        self.hierarchy.apply(PrimitiveMoulded(action, continuous, state, ()))  # validate first
        executed, _, _ = self._run_action(action, continuous)
        event = PrimitiveMoulded(action, continuous, state, executed, pose)
        self.new_events.append(NewEvent(event, int(self.world.sim.tick)))

    def execute(self, action: str, continuous: bool = False, watch: StepWatcher | None = None,
                stop_after: int | None = None) -> CompetenceExecuted:
        """Intermediate mode: run ``action`` to put the robot in place (see ``_run_action``)."""
        state, pose = self.world.state, self.world.pose()
        executed, capped, stopped = self._run_action(action, continuous, watch, stop_after)
        event = CompetenceExecuted(action, continuous, state, executed, capped, stopped, pose)
        self.record(event)
        return event

    def goal(self) -> None:
        self.record(GoalMarked(self.world.state, self.world.pose()))

    def negative(self, rejected: str, action: str, continuous: bool = False) -> None:
        """In the current state ``rejected`` is wrong: record ``action`` and carry it out."""
        state, pose = self.world.state, self.world.pose()
        if rejected != GOAL_LABEL:
            self.check_action(rejected)
        self.hierarchy.apply(NegativeExampleMarked(state, rejected, action, continuous, ()))
        executed, _, _ = self._run_action(action, continuous)
        event = NegativeExampleMarked(state, rejected, action, continuous, executed, pose)
        self.new_events.append(NewEvent(event, int(self.world.sim.tick)))

    def scaffold(self, change: str, **details: Any) -> None:
        self.world.scaffold(change, details)
        self.record(ScaffoldChanged(change, details))
