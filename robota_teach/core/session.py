"""Events common to every session, whatever the robot."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.events import DomainEvent, event_type

ROBOT_KINDS = ("khepera", "robota")


@event_type("SessionStarted", version=1)
@dataclass(frozen=True)
class SessionStarted(DomainEvent):
    """First event of every stream: what was set up, and the seed every later step derives from.

    ``settings`` holds robot-specific set-up (the world for a Khepera, the keyboard size for a
    Robota); ``kind`` is ``teaching`` for a teaching session and ``run`` for a recorded execution.
    """

    name: str
    robot: str
    seed: int
    kind: str = "teaching"
    parent: str | None = None
    settings: dict[str, Any] = field(default_factory=dict)
