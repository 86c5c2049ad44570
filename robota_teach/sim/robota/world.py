"""A simulated Robota session: body + event detectors + DRAMA, driven by acts, recording events.

Data flow of one act: the demonstrator's act -> the body's sensor bits -> the detectors forward
the changes as ``SensorChanged`` events -> rising bits are presented to the network (through
the same fold the store is projected with) -> units the network fires drive the motors and the
loudspeaker -> ``ActuatorChanged`` / ``SoundPlayed`` events; a motor bit rising is reported
back to the network as an input of the same tick (when the session has ``motor_inputs``).
Every act takes one tick (the demonstrator does one thing a tick); network edits and lesson
bookkeeping take none.

``replay`` rebuilds a world from a stored stream by re-applying its acts and checks that the
regenerated events equal the stored ones. ``to_state`` / ``resume`` write and restore a
checkpoint of the whole world (body, detectors, network, clock, events not yet due), so a command
can start from the latest checkpoint and re-apply only the acts after it.

``log`` holds the events this world object recorded: from ``SessionStarted`` for a new world,
from the checkpoint on for a resumed one.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from robota_teach.core.drama import Drama
from robota_teach.core.errors import RobotaTeachError, ValidationError
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent, decode, encode
from robota_teach.core.retraction import BOOKKEEPING as MEMORY_EDITS  # about the memory
from robota_teach.core.robota import fold, network
from robota_teach.core.robota.events import (
    DERIVED,
    LESSON_BOOKKEEPING,
    NETWORK_EDITS,
    TIMED_ACTS,
    ActuatorChanged,
    DemonstratorMoved,
    DollTilted,
    KeyPressed,
    SensorChanged,
    SoundPlayed,
    SoundRecorded,
    SwitchTouched,
    TicksWaited,
)
from robota_teach.core.robota.units import modality
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.body import BitWrite, Body
from robota_teach.sim.robota.detectors import EventDetectors

STATE_FORMAT = 1


class ReplayMismatchError(RobotaTeachError):
    """A stored stream does not re-simulate to itself (a corrupted or foreign stream)."""


@dataclass(frozen=True)
class Firing:
    tick: int
    unit: str
    driven: bool  # fired by the network, not by an input


class RobotaWorld:
    def __init__(self, started: SessionStarted) -> None:
        self.started = started
        self.keys = int(started.settings.get("keys", 8))
        self.body = Body()
        self.detectors = EventDetectors()
        self.fold = fold.start(started.settings, record=self._on_fired)
        self.clock = 0
        self.log: list[NewEvent] = [NewEvent(started, 0)]
        self.firings: list[Firing] = []
        self._pending: list[tuple[int, int, DomainEvent]] = []  # a heap by (tick, seq)
        self._seq = 0

    # ---- building ---------------------------------------------------------------------------

    @classmethod
    def replay(cls, stream: list[StoredEvent]) -> RobotaWorld:
        if not stream or not isinstance(stream[0].event, SessionStarted):
            raise ReplayMismatchError("the stream does not start with SessionStarted")
        world = cls(stream[0].event)
        for stored in stream[1:]:
            if not isinstance(stored.event, DERIVED):
                world.act(stored.event, stored.tick)
        regenerated = [(e.event, e.tick) for e in world.log]
        recorded = [(s.event, s.tick) for s in stream]
        if regenerated != recorded:
            raise ReplayMismatchError(
                f"session {world.started.name!r} does not replay to its stored events"
            )
        return world

    @classmethod
    def resume(cls, started: SessionStarted, state: Mapping[str, Any],
               tail: Sequence[StoredEvent]) -> RobotaWorld:
        """The world a ``to_state()`` checkpoint describes, with the acts of ``tail`` (the stored
        events after the checkpoint) re-applied; they must regenerate to themselves."""
        world = cls(started)
        try:
            world._restore(state)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            raise ValidationError(f"not a Robota world checkpoint: {exc!r}") from None
        for stored in tail:
            if not isinstance(stored.event, DERIVED):
                world.act(stored.event, stored.tick)
        if [(e.event, e.tick) for e in world.log] != [(s.event, s.tick) for s in tail]:
            raise ReplayMismatchError(
                f"session {started.name!r} does not replay to its stored events from the "
                "checkpoint on"
            )
        return world

    @classmethod
    def for_run(
        cls, started: SessionStarted, net: Any, slots: dict[int, str], trigger: str
    ) -> RobotaWorld:
        """A doll performing with a trained network (learning off), for a recorded run."""
        world = cls(started)
        world.fold.driver = fold.NetworkDriver(net, learn=False, recall=True)
        world.body.slots = dict(slots)
        kind, _, posture = trigger.partition(":")
        if kind == "tilt" and posture == world.body.posture:  # lie it down first, unrecorded
            world.body.posture = "horizontal" if posture == "vertical" else "vertical"
            world.detectors.bits = {f"tilt:{world.body.posture}": 1}
        return world

    @property
    def net(self) -> Any:
        return self.fold.net

    # ---- acting ----------------------------------------------------------------------------

    def act(self, event: DomainEvent, tick: int | None = None) -> int:
        """Apply one act/edit at ``tick`` (default: now; never before now); returns its tick."""
        if isinstance(event, MEMORY_EDITS):  # recorded as stored; the doll is not involved
            self.log.append(NewEvent(event, self.clock if tick is None else tick))
            return self.clock
        at = self.clock if tick is None else max(tick, self.clock)
        self.advance(at)
        if isinstance(event, (*NETWORK_EDITS, *LESSON_BOOKKEEPING)):  # recorded at once
            self.log.append(NewEvent(event, at))
        else:
            self._emit(at, event)
        if isinstance(event, NETWORK_EDITS):
            fold.apply_event(self.fold, event, at)
        elif isinstance(event, TicksWaited):
            fold.apply_event(self.fold, event, at)
            self.advance(at + event.ticks)
        elif isinstance(event, TIMED_ACTS):
            self._sense(at, event)
            self.advance(at + 1)
        return at

    def advance(self, until: int) -> None:
        """Run the doll up to (not including) tick ``until`` and record what happened."""
        if until <= self.clock:
            return
        self.fold.driver.settle(until, self._on_fired)  # type: ignore[union-attr]
        self._write(self.body.due(until))
        self.clock = until
        ready = []
        while self._pending and self._pending[0][0] < until:
            ready.append(heapq.heappop(self._pending))
        self.log.extend(NewEvent(event, tick) for tick, _seq, event in ready)

    def _sense(self, at: int, event: DomainEvent) -> None:
        self._write(self.body.due(at))
        if isinstance(event, KeyPressed):
            writes = self.body.key_pressed(at, event.key)
        elif isinstance(event, SwitchTouched):
            writes = self.body.switch_touched(at, event.switch)
        elif isinstance(event, DollTilted):
            writes = self.body.tilted(at, event.posture)
        elif isinstance(event, DemonstratorMoved):
            writes = self.body.move_seen(at, event.move)
        else:
            assert isinstance(event, SoundRecorded)
            self.body.record_slot(event.key, event.text)
            return
        for tick, unit, value in self.detectors.forward(writes):
            changed = SensorChanged(unit, value, tick)
            self._emit(tick, changed)
            fold.apply_event(self.fold, changed, tick)
        fold.flush(self.fold)

    def _on_fired(self, tick: int, fired: list[str], inputs: list[str]) -> None:
        self._write(self.body.due(tick))
        for unit in fired:
            driven = unit not in inputs
            self.firings.append(Firing(tick, unit, driven))
            if not driven:
                continue
            if modality(unit) == "motor":
                self._write(self.body.motor_fired(tick, unit))
            elif modality(unit) == "key":
                slot = self.body.slot_requested(tick, int(unit.split(":")[1]))
                if slot is not None:
                    self._emit(slot[0], SoundPlayed(int(unit.split(":")[1]), slot[1], slot[0]))

    def _write(self, writes: list[BitWrite]) -> None:
        for tick, unit, value in self.detectors.forward(writes):
            if modality(unit) == "motor":
                moved = ActuatorChanged(unit, value, tick)
                self._emit(tick, moved)
                fold.apply_event(self.fold, moved, tick)  # echoed when motors are inputs
            else:
                self._emit(tick, SensorChanged(unit, value, tick))

    def _emit(self, tick: int, event: DomainEvent) -> None:
        self._seq += 1
        heapq.heappush(self._pending, (tick, self._seq, event))

    # ---- checkpoints -----------------------------------------------------------------------

    def to_state(self) -> dict[str, Any]:
        """Everything resuming needs, as JSON data (the settings come from ``started``)."""
        driver = self.fold.driver
        assert driver is not None
        return {
            "format": STATE_FORMAT,
            "clock": self.clock,
            "seq": self._seq,
            "body": {"posture": self.body.posture, "off_at": sorted(self.body.off_at.items()),
                     "slots": sorted(self.body.slots.items()),
                     "speaker_free_at": self.body.speaker_free_at},
            "bits": sorted(self.detectors.bits.items()),
            "network": driver.net.to_state(),
            "network_clock": driver.clock,
            "learn": driver.learn,
            "recall": driver.recall,
            "pending_tick": self.fold.pending_tick,
            "pending_inputs": list(self.fold.pending),
            "pending": [[tick, seq, e.event_type, e.schema_version, encode(e)]
                        for tick, seq, e in sorted(self._pending, key=lambda p: p[1])],
        }

    def _restore(self, data: Mapping[str, Any]) -> None:
        if data.get("format") != STATE_FORMAT:
            raise ValueError(f"format {data.get('format')!r}, expected {STATE_FORMAT}")
        self.log = []
        self.clock, self._seq = int(data["clock"]), int(data["seq"])
        body = data["body"]
        self.body = Body(str(body["posture"]), {str(u): int(t) for u, t in body["off_at"]},
                         {int(k): str(v) for k, v in body["slots"]},
                         int(body["speaker_free_at"]))
        self.detectors = EventDetectors({str(u): int(v) for u, v in data["bits"]})
        driver = self.fold.driver
        assert driver is not None
        driver.net = Drama.from_state(data["network"])
        driver.clock = int(data["network_clock"])
        driver.learn, driver.recall = bool(data["learn"]), bool(data["recall"])
        self.fold.pending_tick = int(data["pending_tick"])
        self.fold.pending = [str(u) for u in data["pending_inputs"]]
        self._pending = [(int(t), int(n), decode(str(name), int(version), str(text)))
                         for t, n, name, version, text in data["pending"]]
        heapq.heapify(self._pending)

    # ---- reading ---------------------------------------------------------------------------

    def matrices_bytes(self) -> bytes:
        return network.matrices_bytes(self.net)
