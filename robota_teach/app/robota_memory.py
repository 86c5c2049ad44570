"""The Robota memory projection: the DRAMA network folded from a session's detector events."""

from __future__ import annotations

import copy
from typing import Any

from robota_teach.core.drama import Drama
from robota_teach.core.events import StoredEvent
from robota_teach.core.robota import fold
from robota_teach.sim.robota.world import RobotaWorld


class RobotaMemoryAdapter:
    robot = "robota"

    def start(self) -> fold.FoldState:
        return fold.FoldState()

    def apply(self, state: fold.FoldState, stored: StoredEvent) -> fold.FoldState:
        return fold.apply(state, stored)

    def dump(self, state: fold.FoldState) -> dict[str, Any]:
        driver = state.driver
        motors = {"motor_inputs": True} if state.motor_inputs else {}  # absent before motors
        return {
            **motors,
            "network": None if driver is None else driver.net.to_state(),
            "clock": 0 if driver is None else driver.clock,
            "learn": True if driver is None else driver.learn,
            "recall": False if driver is None else driver.recall,
            "keys": state.keys,
            "pending_tick": state.pending_tick,
            "pending": list(state.pending),
        }

    def load(self, data: dict[str, Any]) -> fold.FoldState:
        driver = None
        if data["network"] is not None:
            driver = fold.NetworkDriver(Drama.from_state(data["network"]), int(data["clock"]),
                                        bool(data["learn"]), bool(data["recall"]))
        return fold.FoldState(driver, int(data["keys"]), int(data["pending_tick"]),
                              list(data["pending"]),
                              motor_inputs=bool(data.get("motor_inputs", False)))


ADAPTER = RobotaMemoryAdapter()


def network_of(state: fold.FoldState) -> Drama:
    """The network with every input so far presented (the projection itself is left as is)."""
    settled = fold.FoldState(copy.deepcopy(state.driver), state.keys, state.pending_tick,
                             list(state.pending), motor_inputs=state.motor_inputs)
    fold.flush(settled)
    return settled.net


class LearnedNetwork:
    """The memory's network while a scripted teacher acts on a live doll: the memory when
    teaching began (``state``, left as is), with the doll's events recorded since folded in.

    Calling it gives the network as the memory will have it once the events are appended:
    what a lesson's checks retrieve from in a session with dropped demonstrations, whose doll
    still carries them.
    """

    def __init__(self, state: fold.FoldState, world: RobotaWorld) -> None:
        self.state = ADAPTER.load(ADAPTER.dump(state))
        self.world = world
        self.seen = len(world.log)

    def __call__(self) -> Drama:
        for new in self.world.log[self.seen:]:
            fold.apply_event(self.state, new.event, new.tick)
        self.seen = len(self.world.log)
        return network_of(self.state)
