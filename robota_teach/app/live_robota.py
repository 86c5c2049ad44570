"""The live Robota teaching session: the doll and its DRAMA network in memory, one append per act.

See ``app.live`` for the API. The doll's own network (which also saw any retracted events) lives
in the world; the memory projection folds the appended detector events into the learned network.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from robota_teach.app.live_report import RobotaAct, StoredInfo, doll_events
from robota_teach.app.live_session import LiveSession
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.robota import units
from robota_teach.core.robota.events import (
    DERIVED,
    ConnectionsErased,
    DemonstratorMoved,
    DollTilted,
    KeyPressed,
    KnowledgeLoaded,
    SoundRecorded,
    SwitchTouched,
    TicksWaited,
)
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.world import ReplayMismatchError, RobotaWorld

MAX_WAIT = 10_000_000
T = TypeVar("T")


class RobotaLive(LiveSession):
    """A Robota teaching session kept in memory (see ``app.live``)."""

    robot = "robota"
    world: RobotaWorld

    @property
    def keys(self) -> int:
        return self.world.keys

    @property
    def clock(self) -> int:
        return self.world.clock

    # ---- acts --------------------------------------------------------------------------------

    def press(self, key: str | int) -> RobotaAct:
        return self._act(f"press {key}", KeyPressed(units.check_key(key, self.keys)))

    def touch(self, switch: str) -> RobotaAct:
        return self._act(f"touch {switch}", SwitchTouched(units.check_switch(switch)))

    def show(self, move: str) -> RobotaAct:
        return self._act(f"show {move}", DemonstratorMoved(units.check_move(move)))

    def tilt(self, posture: str | None = None) -> RobotaAct:
        """Turn the doll to ``posture`` (default: the other one than now)."""
        current = self.world.body.posture
        target = units.check_posture(posture) if posture else (
            "horizontal" if current == "vertical" else "vertical")
        return self._act(f"tilt {target}", DollTilted(target))

    def record(self, key: str | int, text: str) -> RobotaAct:
        if not isinstance(text, str) or not text.strip():
            raise ValidationError("a sound slot needs some text to stand for the recording")
        return self._act(f"record {key}", SoundRecorded(units.check_key(key, self.keys), text))

    def wait(self, ticks: int) -> RobotaAct:
        """Let ``ticks`` ticks (of 50 ms) pass; a UI running the doll in real time calls this
        with the ticks that passed since its last act or timer."""
        if isinstance(ticks, bool) or not isinstance(ticks, int) or not 1 <= ticks <= MAX_WAIT:
            raise ValidationError(
                f"ticks must be a whole number from 1 to {MAX_WAIT}, got {ticks!r}")
        return self._act(f"wait {ticks}", TicksWaited(ticks))

    def erase(self, modality_a: str, modality_b: str) -> RobotaAct:
        event = ConnectionsErased(units.check_modality(modality_a),
                                  units.check_modality(modality_b))
        return self._act(f"erase {modality_a}-{modality_b}", event)

    def load_knowledge(self, name: str, data: dict[str, Any]) -> RobotaAct:
        return self._act(f"load {name}", KnowledgeLoaded(name, data))

    def _act(self, what: str, event: DomainEvent) -> RobotaAct:
        def run() -> RobotaAct:
            mark = len(self.world.log)
            tick = self.world.act(event)
            stored = self._commit(self.world.log[mark:])
            return RobotaAct(self.name, what, tuple(StoredInfo.of(s) for s in stored), tick,
                             self.world.clock, tuple(doll_events(stored)))

        result: RobotaAct = self._guarded(run)
        return result

    def teach_with(self, acts: Callable[[RobotaWorld], T]) -> tuple[T, list[StoredEvent]]:
        """Let ``acts`` (a scripted teacher) act on the doll, then append all it recorded."""
        def run() -> tuple[T, list[StoredEvent]]:
            mark = len(self.world.log)
            outcome = acts(self.world)
            return outcome, self._commit(self.world.log[mark:])

        result: tuple[T, list[StoredEvent]] = self._guarded(run)
        return result

    # ---- LiveSession -------------------------------------------------------------------------

    def _load(self) -> None:
        first = self.store.read_stream(self.name, until_version=1)
        started = first[0].event if first else None
        if not isinstance(started, SessionStarted):
            raise ValidationError(f"session {self.name!r} does not start with SessionStarted")
        self.world, _ = self._resume(
            lambda checkpoint, tail: RobotaWorld.resume(started, checkpoint.world, tail),
            RobotaWorld.replay)

    def _catch_up(self, events: list[StoredEvent]) -> None:
        mark = len(self.world.log)
        for item in events:
            if not isinstance(item.event, DERIVED):
                self.world.act(item.event, item.tick)
        if [(e.event, e.tick) for e in self.world.log[mark:]] != \
                [(s.event, s.tick) for s in events]:
            raise ReplayMismatchError(f"session {self.name!r}: the events appended meanwhile "
                                      "do not replay to themselves")

    def _world_state(self) -> dict[str, Any]:
        return self.world.to_state()

    # ---- status ------------------------------------------------------------------------------

    def view(self, connections: int = 10) -> dict[str, Any]:
        """The doll now: clock, posture, the bits that are on, sound slots, and the doll's
        strongest learned connections."""
        world = self.world
        learned = [c for c in world.net.connections() if not c.fixed]
        learned.sort(key=lambda c: (-c.cf, c.src, c.dst))
        return {
            "session": self.name, "robot": self.robot, "version": self.version,
            "clock": world.clock, "keys": world.keys, "posture": world.body.posture,
            "on": sorted(u for u, v in world.detectors.bits.items() if v),
            "slots": {str(k): v for k, v in sorted(world.body.slots.items())},
            "connections": [{"src": c.src, "dst": c.dst, "tp": c.tp, "cf": c.cf,
                             "delay_ticks": c.delay} for c in learned[:connections]],
            "notes": list(self.notes),
        }
