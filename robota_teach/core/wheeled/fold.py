"""The learner's DRAMA network as a fold of a wheeled session's events.

Inputs to the network (a bit turning on is the input ``x_i > 0`` of its unit at its tick;
inputs of one tick are presented together):

- ``LearnerSensed`` with value 1 (a sensor bit rose);
- ``LearnerActed`` with value 1 (the motor now runs that command; the network fired it the
  tick before, through a fixed connection, and the motor's detector reports it);
- ``RadioSent`` from the teacher or a person: the learner heard that word (unless the fault
  is ``dropped``: the teacher meant to send it, but nothing went on the air).

The teacher robot's events, the acts, the learner's own transmissions and lesson bookkeeping
leave the network alone. The simulator runs this very fold while it records, so the network
folded from the store is byte-identical to the one the learner had (tested).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.drama import Drama
from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.robota.fold import NetworkDriver, Recorder
from robota_teach.core.session import SessionStarted
from robota_teach.core.wheeled import network
from robota_teach.core.wheeled.events import LearnerActed, LearnerSensed, RadioSent
from robota_teach.core.wheeled.units import radio_unit


def _ignore(_tick: int, _fired: list[str], _inputs: list[str]) -> None:
    return None


@dataclass
class FoldState:
    driver: NetworkDriver | None = None
    pending_tick: int = -1
    pending: list[str] = field(default_factory=list)
    record: Recorder = _ignore

    @property
    def net(self) -> Drama:
        if self.driver is None:
            raise ValueError("the stream has no SessionStarted event")
        net: Drama = self.driver.net
        return net


def start(settings: dict[str, Any], record: Recorder = _ignore) -> FoldState:
    """The learner as a session starts it: learning on, recall off, fixed connections wired."""
    return FoldState(NetworkDriver(network.build_learner(settings)), record=record)


def input_unit(event: DomainEvent) -> str | None:
    """The unit an event presents to the learner's network, if any."""
    if isinstance(event, LearnerSensed | LearnerActed):
        return event.unit if event.value == 1 else None
    if isinstance(event, RadioSent) and event.sender != "learner" and event.fault != "dropped":
        return radio_unit(event.word)
    return None


def apply(state: FoldState, stored: StoredEvent) -> FoldState:
    return apply_event(state, stored.event, stored.tick)


def apply_event(state: FoldState, event: DomainEvent, tick: int) -> FoldState:
    if isinstance(event, SessionStarted):
        fresh = start(event.settings, state.record)
        state.driver, state.pending, state.pending_tick = fresh.driver, [], -1
        return state
    unit = input_unit(event)
    if unit is not None:
        if state.pending and state.pending_tick != tick:
            flush(state)
        state.pending_tick = tick
        state.pending.append(unit)
    return state


def flush(state: FoldState) -> None:
    """Present the inputs gathered for the pending tick."""
    if state.pending:
        _driver(state).present(state.pending_tick, state.pending, state.record)
        state.pending = []


def finish(state: FoldState) -> FoldState:
    flush(state)
    return state


def fold(events: Iterable[StoredEvent]) -> FoldState:
    state = FoldState()
    for stored in events:
        apply(state, stored)
    return finish(state)


def _driver(state: FoldState) -> NetworkDriver:
    if state.driver is None:
        raise ValueError("the stream has no SessionStarted event")
    return state.driver
