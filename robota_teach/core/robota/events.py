"""Robota's domain events.

Two kinds: the demonstrator's acts (what the user or a lesson's scripted demonstrator did:
``KeyPressed``, ``SwitchTouched``, ``DollTilted``, ``DemonstratorMoved``, ``SoundRecorded``,
``TicksWaited``) and what the doll's event detectors saw (``SensorChanged``,
``ActuatorChanged``, ``SoundPlayed``). The DRAMA weights are a fold of the detector events plus
the network edits (``ConnectionsErased``, ``KnowledgeLoaded``); see :mod:`.fold`.
Every event also carries its logical tick in the store's envelope; detector events repeat it
in a ``tick`` field so a payload is meaningful on its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Any

from robota_teach.core.events import DomainEvent, event_type
from robota_teach.core.validation import Between, Bit, Positive, Tick

ROBOTA = {"robots": ("robota",)}
TEACHING = {"robots": ("robota",), "kinds": ("teaching",)}
Key = Annotated[int, Positive]


@event_type("KeyPressed", version=1, **ROBOTA)
@dataclass(frozen=True)
class KeyPressed(DomainEvent):
    key: Key


@event_type("SwitchTouched", version=1, **ROBOTA)
@dataclass(frozen=True)
class SwitchTouched(DomainEvent):
    switch: str


@event_type("DollTilted", version=1, **ROBOTA)
@dataclass(frozen=True)
class DollTilted(DomainEvent):
    """The demonstrator turned the doll; ``posture`` is the new one."""

    posture: str


@event_type("DemonstratorMoved", version=1, **ROBOTA)
@dataclass(frozen=True)
class DemonstratorMoved(DomainEvent):
    """``move`` is one of hand-left, hand-right, look-left, look-right (the demonstrator's)."""

    move: str


@event_type("SoundRecorded", version=1, **TEACHING)
@dataclass(frozen=True)
class SoundRecorded(DomainEvent):
    """The demonstrator recorded the 2-second sound slot of ``key`` (its text stands for it)."""

    key: Key
    text: str


@event_type("TicksWaited", version=1, **ROBOTA)
@dataclass(frozen=True)
class TicksWaited(DomainEvent):
    ticks: Annotated[int, Between(1, 2**62)]


@event_type("SensorChanged", version=1, **ROBOTA)
@dataclass(frozen=True)
class SensorChanged(DomainEvent):
    """A sensor bit changed; a change to 1 is presented to the DRAMA unit ``unit``."""

    unit: str
    value: Bit
    tick: Tick


@event_type("ActuatorChanged", version=1, **ROBOTA)
@dataclass(frozen=True)
class ActuatorChanged(DomainEvent):
    """A motor bit changed because the network drove it (arm up/down, head turned/centred)."""

    unit: str
    value: Bit
    tick: Tick


@event_type("SoundPlayed", version=1, **ROBOTA)
@dataclass(frozen=True)
class SoundPlayed(DomainEvent):
    """The loudspeaker replayed the slot of ``key`` (2 s) because its unit became active."""

    key: Key
    text: str
    tick: Tick


@event_type("ConnectionsErased", version=1, **TEACHING)
@dataclass(frozen=True)
class ConnectionsErased(DomainEvent):
    """Every connection between the two modalities (both directions) was erased and frozen."""

    modality_a: str
    modality_b: str


@event_type("KnowledgeLoaded", version=1, **TEACHING)
@dataclass(frozen=True)
class KnowledgeLoaded(DomainEvent):
    """Network parameters were downloaded into the doll (the paper's transfer of knowledge).

    ``params`` is the exported parameter document itself, so the fold needs no file.
    """

    source: str
    params: dict[str, Any] = field(default_factory=dict)


@event_type("ItemDemonstrated", version=1, **TEACHING)
@dataclass(frozen=True)
class ItemDemonstrated(DomainEvent):
    """The scripted demonstrator finished one trial of a lesson item (ground truth for evaluate).

    ``trigger`` retrieves the item (``key:K``, ``touch:SWITCH``, ``show:MOVE``), ``targets`` are
    the units it should bring back, in order, and ``delays`` the intended ticks between
    consecutive targets (for a sentence the first delay is from the trigger to the first word).
    """

    item: str
    trigger: str
    targets: tuple[str, ...]
    delays: tuple[Tick, ...]
    trial: Tick
    kind: str = "sequence"


@event_type("RetrievalChecked", version=1, **TEACHING)
@dataclass(frozen=True)
class RetrievalChecked(DomainEvent):
    """The demonstrator checked an item with learning paused (the paper's verification press)."""

    item: str
    trigger: str
    correct: bool
    retrieved: tuple[str, ...]
    trial: Tick


@event_type("LessonCompleted", version=1, **TEACHING)
@dataclass(frozen=True)
class LessonCompleted(DomainEvent):
    lesson: str
    effort: dict[str, Any] = field(default_factory=dict)


# ---- groupings: what the doll, its replay and its episodes each make of the events --------

SENSOR_ACTS = (KeyPressed, SwitchTouched, DollTilted, DemonstratorMoved)
"""The demonstrator's acts on the doll's body (each takes a tick; an episode is made of them)."""
TIMED_ACTS = (*SENSOR_ACTS, SoundRecorded)
"""Acts that take a tick of the doll's time."""
NETWORK_EDITS = (ConnectionsErased, KnowledgeLoaded)
"""Edits of the network between ticks (they take no time)."""
LESSON_BOOKKEEPING = (ItemDemonstrated, RetrievalChecked, LessonCompleted)
"""A lesson's notes about what it taught and checked (they take no time, and teach nothing)."""
DERIVED = (SensorChanged, ActuatorChanged, SoundPlayed)
"""What the doll's detectors and loudspeaker report in answer: regenerated on replay."""
INERT = (TicksWaited, SoundRecorded, *LESSON_BOOKKEEPING)
"""Events no memory is folded from (a retraction may step over them harmlessly)."""
