"""Events of a Khepera teaching session (and of a recorded run).

Every teaching act is one event. A moulding step records the action the teacher chose and the
robot's full state vector *before* the action, plus the primitives the simulator actually ran
(one for a primitive, several when the action is a competence), so a replay can re-drive a fresh
simulator without re-running action selection.

Teaching steps (moulds, negative examples, goal marks, intermediate-mode executions) also record
the robot's ``pose`` at that moment: ``(x, y, heading)`` in cm and radians, the simulator's
ground truth. It is there for analysis (exports, plots) and for a replay to check; nothing the
robot learns reads it, since the real robot has no such sensor. Steps stored before it was
recorded (the previous schema version of each) have no pose (None).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Any

from robota_teach.core.events import DomainEvent, event_type, upcaster
from robota_teach.core.validation import Between, NonNegative, OneOf, Text

LEVELS = ("sequence", "task", "behaviour")

SCAFFOLD_CHANGES = (
    "object_placed",
    "object_removed",
    "lamp_switched",
    "robot_moved",
    "container_placed",
    "container_removed",
)

Label = Annotated[str, Text(64)]
Action = Annotated[str, Text(64)]
State = tuple[float, ...]
PoseTuple = tuple[float, float, float]
TEACHING = {"robots": ("khepera",), "kinds": ("teaching",)}
RUN = {"robots": ("khepera",), "kinds": ("run",)}


@event_type("LearningStarted", version=1, **TEACHING)
@dataclass(frozen=True)
class LearningStarted(DomainEvent):
    """The teacher pressed "start learning" for a (new or existing) competence."""

    level: Annotated[str, OneOf(LEVELS)]
    label: Label


@event_type("MemoryKSet", version=1, **TEACHING)
@dataclass(frozen=True)
class MemoryKSet(DomainEvent):
    """From now on competence ``label``'s memory table uses ``k`` instead of the k rule."""

    label: Label
    k: Annotated[int, Between(1, 50)]


@event_type("LearningStopped", version=1, **TEACHING)
@dataclass(frozen=True)
class LearningStopped(DomainEvent):
    """The teacher pressed "stop learning": the episode is over, the label is usable."""

    label: Label


def _no_pose(payload: dict[str, Any]) -> dict[str, Any]:
    """Teaching steps recorded before poses were have none."""
    return {**payload, "pose": None}


@event_type("PrimitiveMoulded", version=2, **TEACHING)
@dataclass(frozen=True)
class PrimitiveMoulded(DomainEvent):
    """One moulding step while learning.

    ``action`` is a primitive or an existing competence label; ``state`` the full state vector
    when the teacher chose it; ``executed`` the primitives the simulator ran for it; ``pose``
    where the robot was then (ground truth, never learned from; schema version 2).
    """

    action: Action
    continuous: bool
    state: State
    executed: tuple[Action, ...] = ()
    pose: PoseTuple | None = None


upcaster("PrimitiveMoulded", from_version=1)(_no_pose)


@event_type("GoalMarked", version=2, **TEACHING)
@dataclass(frozen=True)
class GoalMarked(DomainEvent):
    """The teacher signalled that the task being learned has reached its goal in ``state``
    (``pose``: where the robot was, as in a mould; schema version 2)."""

    state: State
    pose: PoseTuple | None = None


upcaster("GoalMarked", from_version=1)(_no_pose)


@event_type("NegativeExampleMarked", version=2, **TEACHING)
@dataclass(frozen=True)
class NegativeExampleMarked(DomainEvent):
    """In ``state``, the competence must not do ``rejected``; it should do ``action`` instead.

    Stored in the memory table as an ordinary row labelled ``action`` (the correction), while
    the hierarchy keeps the rejected choice for explanation. ``executed`` and ``pose`` are as
    in a mould (``pose`` since schema version 2).
    """

    state: State
    rejected: Action
    action: Action
    continuous: bool = False
    executed: tuple[str, ...] = ()
    pose: PoseTuple | None = None


upcaster("NegativeExampleMarked", from_version=1)(_no_pose)


@event_type("ScaffoldChanged", version=1, **TEACHING)
@dataclass(frozen=True)
class ScaffoldChanged(DomainEvent):
    """The teacher changed the environment: ``change`` is one of ``SCAFFOLD_CHANGES``."""

    change: Annotated[str, OneOf(SCAFFOLD_CHANGES)]
    details: dict[str, Any] = field(default_factory=dict)


@event_type("LessonTaught", version=1, **TEACHING)
@dataclass(frozen=True)
class LessonTaught(DomainEvent):
    """A lesson file's whole curriculum was taught into this session (with ``seed``); a lesson
    is taught into a session once."""

    lesson: str
    seed: int


@event_type("CompetenceExecuted", version=3, **TEACHING)
@dataclass(frozen=True)
class CompetenceExecuted(DomainEvent):
    """Intermediate mode: a primitive or competence was run to put the robot in place.

    Not a training record. ``executed`` lists the primitives run; ``capped`` is true when a task
    hit its step cap before reaching its goal; ``stopped`` when the teacher stopped the
    execution after the primitives in ``executed`` (schema version 2); ``pose`` where the robot
    was before it, as in a mould (schema version 3).
    """

    action: Action
    continuous: bool
    state: State
    executed: tuple[Action, ...] = ()
    capped: bool = False
    stopped: bool = False
    pose: PoseTuple | None = None


@upcaster("CompetenceExecuted", from_version=1)
def _execution_not_stopped(payload: dict[str, Any]) -> dict[str, Any]:
    """Version 1 had no stop: every recorded execution ran to its end."""
    return {**payload, "stopped": False}


upcaster("CompetenceExecuted", from_version=2)(_no_pose)


@event_type("RunStepped", version=1, **RUN)
@dataclass(frozen=True)
class RunStepped(DomainEvent):
    """One primitive of a recorded run: the state it was chosen in and the choice at each level.

    ``chain`` goes top-down, from the competence being run to the primitive executed.
    """

    step: Annotated[int, NonNegative]
    state: State
    chain: tuple[Action, ...]
    collided: bool


@event_type("RunFinished", version=1, **RUN)
@dataclass(frozen=True)
class RunFinished(DomainEvent):
    """End of a recorded run, with its ground-truth summary (path, collisions, objects)."""

    steps: Annotated[int, NonNegative]
    reason: str
    summary: dict[str, Any] = field(default_factory=dict)
