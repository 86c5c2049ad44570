"""Events of a Khepera teaching session (and of a recorded run).

Every teaching act is one event. A moulding step records the action the teacher chose and the
robot's full state vector *before* the action, plus the primitives the simulator actually ran
(one for a primitive, several when the action is a competence), so a replay can re-drive a fresh
simulator without re-running action selection.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.events import DomainEvent, event_type, upcaster

LEVELS = ("sequence", "task", "behaviour")

SCAFFOLD_CHANGES = (
    "object_placed",
    "object_removed",
    "lamp_switched",
    "robot_moved",
    "container_placed",
    "container_removed",
)


@event_type("LearningStarted", version=1)
@dataclass(frozen=True)
class LearningStarted(DomainEvent):
    """The teacher pressed "start learning" for a (new or existing) competence."""

    level: str
    label: str


@event_type("MemoryKSet", version=1)
@dataclass(frozen=True)
class MemoryKSet(DomainEvent):
    """From now on competence ``label``'s memory table uses ``k`` instead of the k rule."""

    label: str
    k: int


@event_type("LearningStopped", version=1)
@dataclass(frozen=True)
class LearningStopped(DomainEvent):
    """The teacher pressed "stop learning": the episode is over, the label is usable."""

    label: str


@event_type("PrimitiveMoulded", version=1)
@dataclass(frozen=True)
class PrimitiveMoulded(DomainEvent):
    """One moulding step while learning.

    ``action`` is a primitive or an existing competence label; ``state`` the full state vector
    when the teacher chose it; ``executed`` the primitives the simulator ran for it.
    """

    action: str
    continuous: bool
    state: tuple[float, ...]
    executed: tuple[str, ...] = ()


@event_type("GoalMarked", version=1)
@dataclass(frozen=True)
class GoalMarked(DomainEvent):
    """The teacher signalled that the task being learned has reached its goal in ``state``."""

    state: tuple[float, ...]


@event_type("NegativeExampleMarked", version=1)
@dataclass(frozen=True)
class NegativeExampleMarked(DomainEvent):
    """In ``state``, the competence must not do ``rejected``; it should do ``action`` instead.

    Stored in the memory table as an ordinary row labelled ``action`` (the correction), while
    the hierarchy keeps the rejected choice for explanation. ``executed`` is as in a mould.
    """

    state: tuple[float, ...]
    rejected: str
    action: str
    continuous: bool = False
    executed: tuple[str, ...] = ()


@event_type("ScaffoldChanged", version=1)
@dataclass(frozen=True)
class ScaffoldChanged(DomainEvent):
    """The teacher changed the environment: ``change`` is one of ``SCAFFOLD_CHANGES``."""

    change: str
    details: dict[str, Any] = field(default_factory=dict)


@event_type("LessonTaught", version=1)
@dataclass(frozen=True)
class LessonTaught(DomainEvent):
    """A lesson file's whole curriculum was taught into this session (with ``seed``); a lesson
    is taught into a session once."""

    lesson: str
    seed: int


@event_type("CompetenceExecuted", version=2)
@dataclass(frozen=True)
class CompetenceExecuted(DomainEvent):
    """Intermediate mode: a primitive or competence was run to put the robot in place.

    Not a training record. ``executed`` lists the primitives run; ``capped`` is true when a task
    hit its step cap before reaching its goal; ``stopped`` when the teacher stopped the
    execution after the primitives in ``executed`` (schema version 2).
    """

    action: str
    continuous: bool
    state: tuple[float, ...]
    executed: tuple[str, ...] = ()
    capped: bool = False
    stopped: bool = False


@upcaster("CompetenceExecuted", from_version=1)
def _execution_not_stopped(payload: dict[str, Any]) -> dict[str, Any]:
    """Version 1 had no stop: every recorded execution ran to its end."""
    return {**payload, "stopped": False}


@event_type("RunStepped", version=1)
@dataclass(frozen=True)
class RunStepped(DomainEvent):
    """One primitive of a recorded run: the state it was chosen in and the choice at each level.

    ``chain`` goes top-down, from the competence being run to the primitive executed.
    """

    step: int
    state: tuple[float, ...]
    chain: tuple[str, ...]
    collided: bool


@event_type("RunFinished", version=1)
@dataclass(frozen=True)
class RunFinished(DomainEvent):
    """End of a recorded run, with its ground-truth summary (path, collisions, objects)."""

    steps: int
    reason: str
    summary: dict[str, Any] = field(default_factory=dict)
