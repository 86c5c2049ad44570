"""The wheeled learner's memory projection: its DRAMA network folded from a session's events."""

from __future__ import annotations

import copy
from typing import Any

from robota_teach.core.drama import Drama
from robota_teach.core.events import StoredEvent
from robota_teach.core.robota.fold import NetworkDriver
from robota_teach.core.wheeled import fold


class WheeledMemoryAdapter:
    robot = "wheeled"

    def start(self) -> fold.FoldState:
        return fold.FoldState()

    def apply(self, state: fold.FoldState, stored: StoredEvent) -> fold.FoldState:
        return fold.apply(state, stored)

    def dump(self, state: fold.FoldState) -> dict[str, Any]:
        driver = state.driver
        return {
            "network": None if driver is None else driver.net.to_state(),
            "clock": 0 if driver is None else driver.clock,
            "learn": True if driver is None else driver.learn,
            "recall": False if driver is None else driver.recall,
            "pending_tick": state.pending_tick,
            "pending": list(state.pending),
        }

    def load(self, data: dict[str, Any]) -> fold.FoldState:
        driver = None
        if data["network"] is not None:
            driver = NetworkDriver(Drama.from_state(data["network"]), int(data["clock"]),
                                   bool(data["learn"]), bool(data["recall"]))
        return fold.FoldState(driver, int(data["pending_tick"]), list(data["pending"]))

    def network_of(self, state: fold.FoldState) -> Drama | None:
        """The network with every input so far presented (the projection is left as is)."""
        if state.driver is None:
            return None
        settled = fold.FoldState(copy.deepcopy(state.driver), state.pending_tick,
                                 list(state.pending))
        fold.flush(settled)
        return settled.net


ADAPTER = WheeledMemoryAdapter()
