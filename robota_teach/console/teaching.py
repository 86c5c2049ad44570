"""The console's hold on a teaching session: the live session, and what each act stored.

The console keeps one in-process live session (``app.live``) open: a key press is one act,
appended before the act returns, with the very events the matching command appends (the
commands go through the same live session). An act that is refused stores nothing; the live
session then rebuilds itself from the store before the screen reads it again.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from robota_teach.app.live import KheperaLive, RobotaLive, open_live
from robota_teach.core.errors import RobotaTeachError
from robota_teach.core.events import StoredEvent
from robota_teach.storage.store import EventStore


@dataclass(frozen=True)
class ActResult:
    """What one act stored, and what the teacher should be told about it."""

    what: str
    stored: list[StoredEvent]
    warnings: list[str] = field(default_factory=list)
    changed: list[str] = field(default_factory=list)


class Teaching:
    """A session open in the console (either robot)."""

    def __init__(self, store: EventStore, session: str) -> None:
        self.store, self.name = store, session
        self.live: Any = open_live(store, session)

    @property
    def version(self) -> int:
        return int(self.live.version)

    def recent(self, count: int) -> list[StoredEvent]:
        return self.store.read_stream(self.name, after_version=max(0, self.version - count))

    def _stored(self, infos: Sequence[Any]) -> list[StoredEvent]:
        """The events an act appended, read back with their payloads (for the log)."""
        if not infos:
            return []
        return self.store.read_stream(self.name, after_version=infos[0].version - 1,
                                      until_version=infos[-1].version)

    def run(self, call: Callable[[], Any]) -> Any:
        """Carry out one act, after catching up with whatever another command appended to
        the session meanwhile; after a refused act, bring the live session back in step."""
        try:
            self.live.sync()
            return call()
        except RobotaTeachError:
            self.live.sync()
            raise

    def undo(self) -> ActResult:
        """Retract the last act (a retraction, never a rewrite), as ``robota-teach undo`` does;
        the live session then catches up with the retraction."""
        from robota_teach.app.episodes import undo

        def retract() -> Any:
            edit = undo(self.store, self.name)
            self.live.sync()
            return edit

        edit = self.run(retract)
        act = edit.report.get("act") or {}
        first, last = act.get("positions", ("?", "?"))
        return ActResult(f"undo {act.get('act', 'the last act')} (#{first}-#{last})",
                         list(edit.appended))


class KheperaTeaching(Teaching):
    live: KheperaLive

    @property
    def sim(self) -> Any:
        return self.live.sim

    @property
    def hierarchy(self) -> Any:
        return self.live.hierarchy

    @property
    def state(self) -> tuple[float, ...]:
        return tuple(self.live.state)

    def _act(self, call: Callable[[], Any]) -> ActResult:
        act = self.run(call)
        return ActResult(act.act, self._stored(act.stored), list(act.warnings),
                         list(act.changed))

    def mould(self, action: str, continuous: bool = False) -> ActResult:
        return self._act(lambda: self.live.mould(action, 1, continuous))

    def learn_start(self, level: str, label: str) -> ActResult:
        return self._act(lambda: self.live.learn_start(level, label))

    def learn_stop(self) -> ActResult:
        return self._act(self.live.learn_stop)

    def goal(self) -> ActResult:
        return self._act(self.live.goal)

    def negative(self, rejected: str, action: str, continuous: bool = False) -> ActResult:
        return self._act(lambda: self.live.negative(rejected, action, continuous))

    def scaffold(self, change: str, details: dict[str, Any]) -> ActResult:
        return self._act(lambda: self.live.scaffold(change, details))

    def execute(self, action: str, continuous: bool, watch: Callable[[Any], bool]
                ) -> ActResult:
        """Run ``action`` step by step; ``watch`` sees each primitive and may stop it."""
        return self._act(lambda: self.live.execute(action, continuous, watch))


class RobotaTeaching(Teaching):
    live: RobotaLive

    @property
    def world(self) -> Any:
        return self.live.world

    @property
    def clock(self) -> int:
        return int(self.live.clock)

    @property
    def keys(self) -> int:
        return int(self.live.keys)

    def learned_network(self) -> Any:
        """The network as the session's memory has it (undone acts left out), for what the
        doll learned; the doll's own ``world.net`` saw everything it lived through."""
        from robota_teach.app.robota_memory import network_of

        return network_of(self.live.projections.live_state(self.name))

    def _act(self, call: Callable[[], Any]) -> ActResult:
        act = self.run(call)
        return ActResult(act.act, self._stored(act.stored))

    def press(self, key: int) -> ActResult:
        return self._act(lambda: self.live.press(key))

    def touch(self, switch: str) -> ActResult:
        return self._act(lambda: self.live.touch(switch))

    def show(self, move: str) -> ActResult:
        return self._act(lambda: self.live.show(move))

    def tilt(self) -> ActResult:
        return self._act(lambda: self.live.tilt())

    def record(self, key: int, text: str) -> ActResult:
        return self._act(lambda: self.live.record(key, text))

    def wait(self, ticks: int) -> ActResult:
        return self._act(lambda: self.live.wait(ticks))
