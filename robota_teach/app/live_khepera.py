"""The live Khepera teaching session: world and hierarchy in memory, one append per act.

See ``app.live`` for the API. The hierarchy is the memory projection's own object: an act folds
its events into it while validating them (as a command always did), and the projection then
only tracks and checkpoints them, so an act costs one fold, not two.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from robota_teach.app.khepera_memory import KheperaMemory
from robota_teach.app.khepera_world import (
    TeachingSession,
    World,
    replay_world,
    started_event,
    world_of,
)
from robota_teach.app.live_report import (
    KheperaAct,
    PoseInfo,
    StepInfo,
    StoredInfo,
    changes,
    named,
    warnings_for,
)
from robota_teach.app.live_session import LiveSession
from robota_teach.app.world_checkpoints import WorldCheckpoint
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.core.khepera.competences import STATE_FEATURES
from robota_teach.core.khepera.events import LEVELS
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.selection import TraceStep
from robota_teach.core.wording import unknown
from robota_teach.sim.khepera import KheperaSim

T = TypeVar("T")
SCAFFOLD_ALIASES = {
    "object-place": "object_placed",
    "object-remove": "object_removed",
    "lamp": "lamp_switched",
    "robot-move": "robot_moved",
    "container-place": "container_placed",
    "container-remove": "container_removed",
}


@dataclass(frozen=True)
class ExecutionStep:
    """One primitive of a running execution, as a watcher sees it (after the step)."""

    index: int  # 1 for the first primitive
    primitive: str
    chain: tuple[str, ...]  # top-down, from the competence run to the primitive
    collided: bool
    pose: PoseInfo
    state: tuple[float, ...]

    @property
    def features(self) -> dict[str, float]:
        return named(self.state)


Watcher = Callable[[ExecutionStep], bool | None]
"""Called after every primitive of ``execute``; returning False stops the execution there."""


class KheperaLive(LiveSession):
    """A Khepera teaching session kept in memory (see ``app.live``)."""

    robot = "khepera"
    teaching: TeachingSession
    memory: KheperaMemory

    def __init__(self, store: Any, info: Any) -> None:
        self._stop = threading.Event()
        super().__init__(store, info)

    # ---- what the teacher sees ---------------------------------------------------------------

    @property
    def sim(self) -> KheperaSim:
        """The simulator (ground truth: pose, objects, lamp). Read it; act through methods."""
        return self.teaching.sim

    @property
    def hierarchy(self) -> Hierarchy:
        return self.teaching.hierarchy

    @property
    def state(self) -> tuple[float, ...]:
        return self.teaching.world.state

    @property
    def features(self) -> dict[str, float]:
        return named(self.state)

    @property
    def pose(self) -> PoseInfo:
        pose = self.sim.pose
        return PoseInfo(pose.x, pose.y, pose.heading)

    # ---- acts --------------------------------------------------------------------------------

    def mould(self, action: str, times: int = 1, continuous: bool = False) -> KheperaAct:
        """Mould ``action`` ``times`` times (an intermediate-mode execution when not learning)."""
        if isinstance(times, bool) or not isinstance(times, int) or times < 1:
            raise ValidationError("--times must be 1 or more")

        def do(t: TeachingSession) -> None:
            for _ in range(times):
                t.mould(action, continuous)

        label = f"mould {action}" + (f" x{times}" if times > 1 else "")
        return self._act(label, do)

    def learn_start(self, level: str, label: str, k: int | None = None) -> KheperaAct:
        """Start learning ``label`` at ``level``; ``k`` overrides its memory's k rule."""
        if level not in LEVELS:
            raise ValidationError(unknown("level", level, LEVELS))
        if k is not None and (isinstance(k, bool) or not 1 <= k <= 50):
            raise ValidationError(f"k must be between 1 and 50, got {k!r}")
        return self._act("learn start", lambda t: t.start(level, label, k))

    def learn_stop(self) -> KheperaAct:
        return self._act("learn stop", lambda t: t.stop())

    def goal(self) -> KheperaAct:
        return self._act("goal", lambda t: t.goal())

    def negative(self, rejected: str, action: str, continuous: bool = False) -> KheperaAct:
        """In the current state ``rejected`` is wrong: record ``action`` and carry it out."""
        return self._act("negative", lambda t: t.negative(rejected, action, continuous))

    def scaffold(self, change: str, details: dict[str, Any]) -> KheperaAct:
        """Change the environment; ``change`` is a CLI name (``object-place``, ``lamp``, ...)
        or an event name (``object_placed``, ...); ``details`` as in the event."""
        kind = SCAFFOLD_ALIASES.get(change, change)
        if kind not in SCAFFOLD_ALIASES.values():
            raise ValidationError(unknown("scaffold change", change, SCAFFOLD_ALIASES))
        return self._act(f"scaffold {change}", lambda t: t.scaffold(kind, **dict(details)))

    def execute(self, action: str, continuous: bool = False, watch: Watcher | None = None
                ) -> KheperaAct:
        """Run ``action`` (intermediate mode), calling ``watch`` after every primitive.

        The execution ends when the action does, when ``watch`` returns False, or when
        :meth:`request_stop` was called (from any thread); one ``CompetenceExecuted`` is then
        appended (``stopped`` set when it was cut short).
        """
        self._stop.clear()
        count = 0

        def on_step(step: TraceStep) -> bool:
            nonlocal count
            count += 1
            seen = ExecutionStep(count, step.chain[-1], step.chain, step.collided, self.pose,
                                 self.state)
            go_on = watch(seen) if watch is not None else True
            return go_on is not False and not self._stop.is_set()

        def do(t: TeachingSession) -> None:
            t.execute(action, continuous, watch=on_step)

        return self._act(f"execute {action}", do)

    def request_stop(self) -> None:
        """Ask a running :meth:`execute` to stop after its current primitive (thread-safe)."""
        self._stop.set()

    def teach_with(self, acts: Callable[[TeachingSession], T]) -> tuple[T, list[StoredEvent]]:
        """Let ``acts`` (scripted teachers) teach through the session, then append all their
        events at once."""
        def run() -> tuple[T, list[StoredEvent]]:
            t = self.teaching
            t.new_events = []
            outcome = acts(t)
            new, t.new_events = t.new_events, []
            return outcome, self._commit(new)

        result: tuple[T, list[StoredEvent]] = self._guarded(run)
        return result

    # ---- what an act does --------------------------------------------------------------------

    def _act(self, what: str, do: Callable[[TeachingSession], None]) -> KheperaAct:
        def run() -> KheperaAct:
            t = self.teaching
            before = t.world.state
            journal: list[tuple[str, dict[str, Any]]] = []
            t.new_events = []
            t.world.journal = journal
            try:
                do(t)
            finally:
                t.world.journal = None
            new, t.new_events = t.new_events, []
            stored = self._commit(new)
            return self._report(what, before, journal, stored)

        result: KheperaAct = self._guarded(run)
        return result

    def _report(self, what: str, before: tuple[float, ...],
                journal: list[tuple[str, dict[str, Any]]], stored: list[StoredEvent]
                ) -> KheperaAct:
        steps = [StepInfo(p, bool(i.get("collided")), int(i.get("ticks", 0)), i.get("grasped"),
                          i.get("dropped")) for p, i in journal]
        after = self.state
        h = self.hierarchy
        stopped = any(bool(getattr(s.event, "stopped", False)) for s in stored)
        return KheperaAct(
            self.name, what, tuple(StoredInfo.of(s) for s in stored), self.pose, after,
            changes(before, after), tuple(steps), tuple(warnings_for(steps, named(after))),
            h.active, h.active_level, int(self.sim.tick), stopped)

    # ---- LiveSession -------------------------------------------------------------------------

    def _load(self) -> None:
        started = started_event(self.store.read_stream(self.name, until_version=1))
        spec = world_of(started.name, dict(started.settings))

        def restore(checkpoint: WorldCheckpoint, tail: list[StoredEvent]) -> World:
            world = World.restored(spec, checkpoint.world)
            replay_world(world, self.name, tail)
            return world

        def from_start(stream: list[StoredEvent]) -> World:
            world = World(spec, started.seed)
            replay_world(world, self.name, stream[1:])
            return world

        world, last_position = self._resume(restore, from_start)
        self.memory = self.projections.live_state(self.name, last_position)
        self.teaching = TeachingSession.resume(started, world, self.memory.hierarchy,
                                               self.version)

    def _catch_up(self, events: list[StoredEvent]) -> None:
        replay_world(self.teaching.world, self.name, events)
        self.memory = self.projections.live_state(self.name, events[-1].position)
        self._after_commit()

    def _world_state(self) -> dict[str, Any]:
        return self.sim.to_state()

    def _fold_target(self) -> Any:
        return self.memory

    def _after_commit(self) -> None:
        self.memory = self.projections.live_state(self.name)
        self.teaching.hierarchy = self.memory.hierarchy
        self.teaching.version = self.version

    # ---- status ------------------------------------------------------------------------------

    def view(self, weights: int = 3) -> dict[str, Any]:
        """Everything a status display shows: pose, named state, sensors, world, learning,
        the hierarchy (with each table's ``weights`` strongest features)."""
        sim, h = self.sim, self.hierarchy
        sensors = sim.sensors()
        return {
            "session": self.name, "robot": self.robot, "version": self.version,
            "tick": int(sim.tick), "pose": self.pose.to_dict(), "features": self.features,
            "ir": sensors["ir_proximity"], "ambient": sensors["ir_ambient"],
            "gripper": {"arm_up": sensors["arm_up"], "open": sensors["gripper_open"],
                        "object_present": sensors["object_present"],
                        "carried": sim.spec.carried},
            "world": sim.spec.to_dict(),
            "learning": {"mode": "train" if h.active else "intermediate",
                         "label": h.active, "level": h.active_level},
            "hierarchy": hierarchy_summary(h, weights),
            "notes": list(self.notes),
        }


def hierarchy_summary(h: Hierarchy, weights: int = 3) -> dict[str, Any]:
    """Each competence with its level, rows, goals, k and strongest feature weights."""
    competences = []
    for label, comp in sorted(h.competences.items()):
        entry: dict[str, Any] = {"label": label, "level": comp.level, "rows": comp.rows,
                                 "goals": comp.goals, "steps": list(comp.steps),
                                 "uses": sorted(comp.uses)}
        table = h.tables.get(label)
        if table is not None and len(table):
            entry["k"] = table.effective_k()
            gains = table.feature_weights().tolist()
            ranked = sorted(zip(STATE_FEATURES, gains, strict=True), key=lambda fw: -fw[1])
            entry["top_weights"] = [{"feature": f, "weight": w}
                                    for f, w in ranked[:weights] if w > 0 and math.isfinite(w)]
        competences.append(entry)
    return {"competences": competences, "top": h.top, "active": h.active,
            "effort": h.effort_dict()}
