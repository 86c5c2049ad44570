"""Events common to every session, whatever the robot, and the rules for session names."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Any

from robota_teach.core.errors import ValidationError
from robota_teach.core.events import DomainEvent, event_type
from robota_teach.core.validation import NonNegative, OneOf, Text

ROBOT_KINDS = ("khepera", "robota", "wheeled")
SESSION_KINDS = ("teaching", "run")
MAX_NAME_LENGTH = 200
"""Longest session name (the database columns holding names are this wide)."""

SessionName = Annotated[str, Text(MAX_NAME_LENGTH)]
Seed = Annotated[int, NonNegative]
"""Seeds are whole numbers from 0 to 2**63 - 1, on the command line and in imported files."""


def check_session_name(name: object) -> str:
    """The rule `session new` applies: printable, no outer spaces, 1 to 200 characters."""
    problem = "it is not text" if not isinstance(name, str) else Text(MAX_NAME_LENGTH).problem(name)
    if problem:
        shown = repr(name)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise ValidationError(f"invalid session name {shown}: it {problem}")
    assert isinstance(name, str)
    return name


@event_type("SessionStarted", version=1)
@dataclass(frozen=True)
class SessionStarted(DomainEvent):
    """First event of every stream: what was set up, and the seed every later step derives from.

    ``settings`` holds robot-specific set-up (the world for a Khepera, the keyboard size for a
    Robota); ``kind`` is ``teaching`` for a teaching session and ``run`` for a recorded execution.
    """

    name: SessionName
    robot: Annotated[str, OneOf(ROBOT_KINDS)]
    seed: Seed
    kind: Annotated[str, OneOf(SESSION_KINDS)] = "teaching"
    parent: SessionName | None = None
    settings: dict[str, Any] = field(default_factory=dict)
