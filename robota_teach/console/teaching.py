"""The console's hold on a teaching session: one object per robot that acts and reports.

Every act goes through the application layer (the functions the CLI commands call), so the
events a key press stores are the events the matching command would store. Each act is
appended before it returns: an act the screen shows is in the database.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.events import StoredEvent
from robota_teach.storage.store import EventStore


@dataclass(frozen=True)
class ActResult:
    """What one act stored, and what the teacher should be told about it."""

    what: str
    stored: list[StoredEvent]
    warnings: list[str] = field(default_factory=list)
    changed: list[str] = field(default_factory=list)


class KheperaTeaching:
    """A Khepera session open in the console."""

    def __init__(self, store: EventStore, session: str) -> None:
        from robota_teach.app import khepera

        self.store, self.name, self._app = store, session, khepera
        self._reload()

    def _reload(self) -> None:
        self.session = self._app.open_session(self.store, self.name)
        self.version = self.session.version

    # ---- what the screen reads -------------------------------------------------------------
    @property
    def sim(self) -> Any:
        return self.session.sim

    @property
    def hierarchy(self) -> Any:
        return self.session.hierarchy

    @property
    def state(self) -> tuple[float, ...]:
        return tuple(self.session.world.state)

    def recent(self, count: int) -> list[StoredEvent]:
        return self.store.read_stream(self.name, after_version=max(0, self.version - count))

    # ---- acts ------------------------------------------------------------------------------
    def _act(self, what: str, call: Callable[..., Any], *args: Any) -> ActResult:
        state, pose, bumps = self.state, self.sim.pose, self.sim.collisions()
        call(self.store, self.name, *args)
        stored = self.store.read_stream(self.name, after_version=self.version)
        self._reload()
        warnings = []
        if self.sim.collisions() > bumps:
            warnings.append("collision: the robot bumped into something")
        elif _moved_nowhere(what, pose, self.sim.pose):
            warnings.append("blocked: the robot did not move")
        from robota_teach.console.khepera_view import changed_features

        return ActResult(what, stored, warnings, changed_features(state, self.state))

    def mould(self, action: str, continuous: bool = False) -> ActResult:
        return self._act(f"mould {action}", self._app.mould, action, 1, continuous)

    def learn_start(self, level: str, label: str) -> ActResult:
        return self._act(f"learn start {level} {label}", self._app.learn_start, level, label)

    def learn_stop(self) -> ActResult:
        return self._act("learn stop", self._app.learn_stop)

    def goal(self) -> ActResult:
        return self._act("goal", self._app.goal)

    def negative(self, rejected: str, action: str, continuous: bool = False) -> ActResult:
        return self._act(f"negative {rejected} -> {action}", self._app.negative, rejected,
                         action, continuous)

    def scaffold(self, change: str, details: dict[str, Any]) -> ActResult:
        return self._act(f"scaffold {change}", self._app.scaffold, change, details)


def _moved_nowhere(what: str, before: Any, after: Any) -> bool:
    motions = ("forward", "backward", "turn_left", "turn_right")
    return what.split(" ")[-1] in motions and before == after


class RobotaTeaching:
    """A Robota session open in the console; time passes only through :meth:`wait`."""

    def __init__(self, store: EventStore, session: str) -> None:
        from robota_teach.app import robota

        self.store, self.name, self._app = store, session, robota
        self._reload()

    def _reload(self) -> None:
        from robota_teach.sim.robota.world import RobotaWorld

        stream = self.store.read_stream(self.name)
        self.version = len(stream)
        self.world = RobotaWorld.replay(stream)

    @property
    def clock(self) -> int:
        return int(self.world.clock)

    @property
    def keys(self) -> int:
        return int(self.world.keys)

    def recent(self, count: int) -> list[StoredEvent]:
        return self.store.read_stream(self.name, after_version=max(0, self.version - count))

    def _act(self, what: str, call: Callable[..., Any], *args: Any) -> ActResult:
        call(self.store, self.name, *args)
        stored = self.store.read_stream(self.name, after_version=self.version)
        self._reload()
        return ActResult(what, stored)

    def press(self, key: int) -> ActResult:
        return self._act(f"press {key}", self._app.press, key)

    def touch(self, switch: str) -> ActResult:
        return self._act(f"touch {switch}", self._app.touch, switch)

    def show(self, move: str) -> ActResult:
        return self._act(f"show {move}", self._app.show, move)

    def tilt(self) -> ActResult:
        return self._act("tilt", self._app.tilt, None)

    def record(self, key: int, text: str) -> ActResult:
        return self._act(f"record {key}", self._app.record, key, text)

    def wait(self, ticks: int) -> ActResult:
        return self._act(f"wait {ticks}", self._app.wait, ticks)
