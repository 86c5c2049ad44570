"""DRAMA weights as a fold of a Robota session's events.

``apply(state, stored_event)`` feeds one stored event to the network: a detector bit rising to 1
(``SensorChanged`` with value 1) is an input to its unit at the event's tick; inputs of one tick
are presented together. ``ConnectionsErased`` and ``KnowledgeLoaded`` edit the network between
ticks; ``TicksWaited`` lets it run on. Everything else (the demonstrator's acts, the actuator
and loudspeaker events, lesson bookkeeping) leaves the weights alone: the acts reach the
network only through the detector events they caused, and the actuators are driven by the
network, so feeding them back would count the network's own activity twice.

The simulator runs the very same :class:`NetworkDriver` while it records, so the weights
folded from the store are byte-identical to the ones the doll had (tested).

While teaching, only the fixed (predefined) connections fire: the doll mirrors the demonstrator
but does not replay what it learned, so a new input does not set off the episode it was just
associated with in the middle of a demonstration. Retrieval (``run``, the lesson's checks,
``evaluate``) is done with learning off and recall on.

Gaps between inputs are run with the network's fast idle path, which is exactly that many
input-free ticks (and reports any firings on the way), so the calls made do not depend on how
the session was split into commands. The state object is updated in place (the numpy
matrices are large); ``apply`` returns it so it can be used as a left fold.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.robota import network
from robota_teach.core.robota.events import (
    ConnectionsErased,
    KnowledgeLoaded,
    SensorChanged,
    TicksWaited,
)
from robota_teach.core.session import SessionStarted

# (tick, units that fired, the inputs presented at that tick)
Recorder = Callable[[int, list[str], list[str]], None]


def _ignore(_tick: int, _fired: list[str], _inputs: list[str]) -> None:
    return None


@dataclass
class NetworkDriver:
    """Steps a DRAMA network through logical time, reporting every firing to a recorder."""

    net: Any
    clock: int = 0  # the next tick the network will compute
    learn: bool = True
    recall: bool = False  # learned connections fire (retrieval); fixed ones always do

    def settle(self, until: int, record: Recorder = _ignore) -> None:
        """Run the network without input up to (not including) tick ``until``."""
        if until <= self.clock:
            return
        for offset, fired in network.advance(self.net, until - self.clock, self.recall):
            record(self.clock + offset, fired, [])
        self.clock = until

    def present(self, tick: int, inputs: list[str], record: Recorder = _ignore) -> list[str]:
        """Present ``inputs`` at ``tick`` (>= clock); returns the units that fired then."""
        if tick < self.clock:
            raise ValueError(f"input at tick {tick} but the network is at tick {self.clock}")
        self.settle(tick, record)
        fired = network.tick(self.net, inputs, self.learn, self.recall)
        record(tick, fired, list(inputs))
        self.clock = tick + 1
        return fired


@dataclass
class FoldState:
    driver: NetworkDriver | None = None
    keys: int = 0
    pending_tick: int = -1
    pending: list[str] = field(default_factory=list)
    record: Recorder = _ignore

    @property
    def net(self) -> Any:
        if self.driver is None:
            raise ValueError("the stream has no SessionStarted event")
        return self.driver.net


def start(settings: dict[str, Any], record: Recorder = _ignore) -> FoldState:
    """The network a session starts with (its keyboard size and predefined wiring)."""
    keys = int(settings.get("keys", 8))
    return FoldState(NetworkDriver(network.build(keys, settings)), keys, record=record)


def apply(state: FoldState, stored: StoredEvent) -> FoldState:
    return apply_event(state, stored.event, stored.tick)


def apply_event(state: FoldState, event: DomainEvent, tick: int) -> FoldState:
    if isinstance(event, SessionStarted):
        fresh = start(event.settings, state.record)
        state.driver, state.keys, state.pending = fresh.driver, fresh.keys, []
    elif isinstance(event, SensorChanged):
        if event.value == 1:
            if state.pending and state.pending_tick != tick:
                flush(state)
            state.pending_tick = tick
            state.pending.append(event.unit)
    elif isinstance(event, ConnectionsErased | KnowledgeLoaded | TicksWaited):
        flush(state)
        _driver(state).settle(tick, state.record)
        if isinstance(event, ConnectionsErased):
            network.erase(state.net, event.modality_a, event.modality_b)
        elif isinstance(event, KnowledgeLoaded):
            network.load(state.net, event.params)
        else:
            _driver(state).settle(tick + event.ticks, state.record)
    return state


def flush(state: FoldState) -> None:
    """Present the inputs gathered for the pending tick."""
    if state.pending:
        _driver(state).present(state.pending_tick, state.pending, state.record)
        state.pending = []


def finish(state: FoldState, clock: int | None = None) -> FoldState:
    """Present what is pending and settle the network up to the session's ``clock``."""
    flush(state)
    if clock is not None:
        _driver(state).settle(clock, state.record)
    return state


def fold(events: Iterable[StoredEvent], clock: int | None = None) -> FoldState:
    state = FoldState()
    for stored in events:
        apply(state, stored)
    return finish(state, clock)


def _driver(state: FoldState) -> NetworkDriver:
    if state.driver is None:
        raise ValueError("the stream has no SessionStarted event")
    return state.driver
