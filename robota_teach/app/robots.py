"""The fixed table of robot kinds and the application modules that serve each.

A robot name read from data (a session row, an imported file, a lesson) is only ever looked up
in this table: no module is imported by a name that came from data. Modules are imported when
first asked for, so a command loads only what its robot needs.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING

from robota_teach.core.errors import ValidationError
from robota_teach.core.session import ROBOT_KINDS
from robota_teach.core.wording import unknown

if TYPE_CHECKING:
    from robota_teach.core.projection import FoldAdapter


@dataclass(frozen=True)
class RobotSupport:
    """Where a robot's teaching, memory fold, replay and recorded runs live (module paths,
    fixed in code)."""

    kind: str
    app_module: str
    memory_module: str | None
    replay_module: str
    runs_module: str

    def app(self) -> ModuleType:
        return importlib.import_module(self.app_module)

    def memory_adapter(self) -> FoldAdapter | None:
        if self.memory_module is None:
            return None
        adapter: FoldAdapter = importlib.import_module(self.memory_module).ADAPTER
        return adapter

    def replay(self) -> ModuleType:
        return importlib.import_module(self.replay_module)

    def runs(self) -> ModuleType:
        """Recorded runs: ``regenerate(store, info)`` and ``plot(store, info, stream, out)``."""
        return importlib.import_module(self.runs_module)


ROBOTS: dict[str, RobotSupport] = {
    "khepera": RobotSupport(
        "khepera", "robota_teach.app.khepera", "robota_teach.app.khepera_memory",
        "robota_teach.app.khepera_replay", "robota_teach.app.khepera_runs",
    ),
    "robota": RobotSupport(
        "robota", "robota_teach.app.robota", "robota_teach.app.robota_memory",
        "robota_teach.app.robota_replay", "robota_teach.app.robota_runs",
    ),
    "wheeled": RobotSupport(
        "wheeled", "robota_teach.app.wheeled", "robota_teach.app.wheeled_memory",
        "robota_teach.app.wheeled_replay", "robota_teach.app.wheeled_runs",
    ),
}
assert tuple(ROBOTS) == ROBOT_KINDS, "every robot kind needs an entry here"


def robot_support(kind: str) -> RobotSupport:
    """The entry of robot ``kind``; a kind outside the table is refused."""
    support = ROBOTS.get(kind) if isinstance(kind, str) else None
    if support is None:
        raise ValidationError(unknown("robot", kind, ROBOTS))
    return support
