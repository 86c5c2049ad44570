"""What a teaching act did, as the teacher needs to see it: the results of ``app.live`` acts.

A Khepera act reports the robot's pose, the 11 named state features and which of them changed,
every primitive it ran, and warnings when a step was blocked or an obstacle is very close. A
Robota act reports what the doll's detectors saw and what it did, in tick order. Both list the
events stored, with their positions. ``to_dict()`` is the ``--json`` form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.events import StoredEvent
from robota_teach.core.khepera.competences import STATE_FEATURES
from robota_teach.core.wording import count

NEAR_FORCE = 1000.0
"""A repulsive force from here up means an obstacle within about a centimetre of the body (one
IR sensor reads about 1000 at 1 cm; touching a wall head-on reads about 2100)."""


@dataclass(frozen=True)
class StoredInfo:
    """One stored event: where it is in the log and what it is."""

    position: int
    version: int
    type: str
    tick: int

    @classmethod
    def of(cls, stored: StoredEvent) -> StoredInfo:
        return cls(stored.position, stored.version, stored.event_type, stored.tick)

    def to_dict(self) -> dict[str, Any]:
        return {"position": self.position, "version": self.version, "type": self.type,
                "tick": self.tick}


@dataclass(frozen=True)
class PoseInfo:
    x: float
    y: float
    heading: float  # radians, counter-clockwise from +x

    def to_dict(self) -> dict[str, Any]:
        return {"x": self.x, "y": self.y, "heading": self.heading,
                "heading_deg": math.degrees(self.heading)}

    def text(self) -> str:
        return f"({self.x:.1f}, {self.y:.1f}) cm heading {math.degrees(self.heading):+.0f} deg"


@dataclass(frozen=True)
class StepInfo:
    """One primitive the simulator ran for the act."""

    primitive: str
    collided: bool
    ticks: int
    grasped: str | None = None
    dropped: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"primitive": self.primitive, "collided": self.collided, "ticks": self.ticks,
                "grasped": self.grasped, "dropped": self.dropped}


def named(state: tuple[float, ...]) -> dict[str, float]:
    """The Table 1 state vector by feature name."""
    return dict(zip(STATE_FEATURES, state, strict=True))


def changes(before: tuple[float, ...], after: tuple[float, ...]) -> dict[str, tuple[float, float]]:
    """The features whose value differs, with (before, after)."""
    return {name: (a, b) for name, a, b in zip(STATE_FEATURES, before, after, strict=True)
            if a != b}


def warnings_for(steps: list[StepInfo], features: dict[str, float]) -> list[str]:
    """Blocked steps, and an obstacle within about a centimetre after the act."""
    found = []
    blocked = [s.primitive for s in steps if s.collided]
    if blocked:
        names = ", ".join(sorted(set(blocked)))
        found.append(f"blocked: {len(blocked)} of {count(len(steps), 'step')} could not be made "
                     f"({names}): the robot is pressed against an obstacle")
    force = features["repulsive_force"]
    if force >= NEAR_FORCE:
        side = int(round(math.degrees(features["repulsive_angle"])))
        found.append(f"obstacle very close: repulsive force {force:.0f} at {side:+d} deg "
                     "(0 is dead ahead, + is left)")
    return found


@dataclass(frozen=True)
class KheperaAct:
    """The result of one Khepera act (see ``app.live.KheperaLive``)."""

    session: str
    act: str
    stored: tuple[StoredInfo, ...]
    pose: PoseInfo
    state: tuple[float, ...]
    changed: dict[str, tuple[float, float]]
    steps: tuple[StepInfo, ...]
    warnings: tuple[str, ...]
    learning: str | None
    level: str | None
    tick: int
    stopped: bool = False

    @property
    def features(self) -> dict[str, float]:
        return named(self.state)

    @property
    def collisions(self) -> int:
        return sum(1 for s in self.steps if s.collided)

    def to_dict(self) -> dict[str, Any]:
        return {
            "session": self.session, "act": self.act, "events": len(self.stored),
            "stored": [s.to_dict() for s in self.stored], "pose": self.pose.to_dict(),
            "features": self.features,
            "changed": {k: {"from": a, "to": b} for k, (a, b) in self.changed.items()},
            "steps": [s.to_dict() for s in self.steps], "collisions": self.collisions,
            "warnings": list(self.warnings), "learning": self.learning, "level": self.level,
            "state": list(self.state), "tick": self.tick, "stopped": self.stopped,
        }


@dataclass(frozen=True)
class DollEvent:
    """Something the doll's detectors saw or the doll did, at a tick."""

    tick: int
    kind: str  # sensor, actuator or sound
    unit: str  # the detector or motor unit; for a sound, key:N
    value: int | str  # 0/1 for a bit, the slot's text for a sound

    def to_dict(self) -> dict[str, Any]:
        return {"tick": self.tick, "kind": self.kind, "unit": self.unit, "value": self.value}

    def text(self) -> str:
        if self.kind == "sound":
            return f"tick {self.tick:>7}  plays slot {self.unit.split(':')[1]}: {self.value!r}"
        return f"tick {self.tick:>7}  {self.unit} -> {self.value}"


def doll_events(stored: list[StoredEvent]) -> list[DollEvent]:
    """The detector, actuator and loudspeaker events among ``stored``, in tick order."""
    from robota_teach.core.robota.events import ActuatorChanged, SensorChanged, SoundPlayed

    found = []
    for item in stored:
        ev = item.event
        if isinstance(ev, SensorChanged):
            found.append(DollEvent(ev.tick, "sensor", ev.unit, ev.value))
        elif isinstance(ev, ActuatorChanged):
            found.append(DollEvent(ev.tick, "actuator", ev.unit, ev.value))
        elif isinstance(ev, SoundPlayed):
            found.append(DollEvent(ev.tick, "sound", f"key:{ev.key}", ev.text))
    return sorted(found, key=lambda d: d.tick)  # stable: the log order within a tick


@dataclass(frozen=True)
class RobotaAct:
    """The result of one Robota act (see ``app.live.RobotaLive``)."""

    session: str
    act: str
    stored: tuple[StoredInfo, ...]
    tick: int  # when the act happened
    clock: int  # the doll's clock after it
    timeline: tuple[DollEvent, ...] = field(default=())

    def to_dict(self) -> dict[str, Any]:
        def bits(kind: str) -> list[dict[str, Any]]:
            return [{"tick": d.tick, "unit": d.unit, "value": d.value}
                    for d in self.timeline if d.kind == kind]

        return {
            "session": self.session, "act": self.act, "tick": self.tick, "clock": self.clock,
            "events": len(self.stored), "stored": [s.to_dict() for s in self.stored],
            "timeline": [d.to_dict() for d in self.timeline],
            "sensors": bits("sensor"), "actuators": bits("actuator"),
            "sounds": [{"tick": d.tick, "key": int(d.unit.split(":")[1]), "text": d.value}
                       for d in self.timeline if d.kind == "sound"],
        }
