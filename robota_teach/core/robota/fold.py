"""DRAMA weights as a fold of a Robota session's events.

``apply(state, stored_event)`` feeds one stored event to the network: a detector bit rising to 1
(``SensorChanged`` with value 1) is an input to its unit at the event's tick; inputs of one tick
are presented together. An actuator bit rising to 1 (``ActuatorChanged``) is the detector's
report of a motor the network itself fired at that tick: in a session with ``motor_inputs``
it is echoed to the network as an input of that tick (``Drama.echo``), so the motor units take
part in association like any sensor and a key learns its motor sequence. Sessions recorded
before motors were inputs have no ``motor_inputs`` setting and ignore them, as they did.
``ConnectionsErased`` and ``KnowledgeLoaded`` edit the network between ticks; ``TicksWaited``
lets it run on (with ``motor_inputs`` lazily: the motors the network moves during the wait
follow the wait in the stream, and each is echoed at its tick, so the fold may not run past
them; the next event or :func:`finish` settles the network). Everything else (the
demonstrator's acts, the loudspeaker events, lesson bookkeeping) leaves the weights alone: the
acts reach the network only through the detector events they caused.

The simulator runs the very same :class:`NetworkDriver` while it records, so the weights
folded from the store are byte-identical to the ones the doll had (tested).

While teaching, with the ``quiet_learning`` reading (the robust preset), only the fixed
(predefined) connections fire: the doll mirrors the demonstrator but does not replay what it
learned, so a new input does not set off the episode it was just associated with in the middle
of a demonstration. Retrieval (``run``, the lesson's checks, ``evaluate``) is done with
learning off and recall on.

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
    ActuatorChanged,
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
        """Run the network without input up to (not including) tick ``until``.

        It stops at every tick where something fires and reports it before going on, so the
        recorder can echo the motors it moved into that very tick.
        """
        while self.clock < until:
            offset, fired = network.advance_to_firing(self.net, until - self.clock, self.recall)
            if offset is None:
                self.clock = until
                break
            tick = self.clock + offset
            self.clock = tick + 1
            record(tick, fired, [])

    def present(self, tick: int, inputs: list[str], record: Recorder = _ignore) -> list[str]:
        """Present ``inputs`` at ``tick`` (>= clock); returns the units that fired then."""
        if tick < self.clock:
            raise ValueError(f"input at tick {tick} but the network is at tick {self.clock}")
        self.settle(tick, record)
        fired = network.tick(self.net, inputs, self.learn, self.recall)
        self.clock = tick + 1
        record(tick, fired, list(inputs))
        return fired

    def echo(self, tick: int, units: list[str], record: Recorder = _ignore) -> None:
        """Report ``units`` (fired at ``tick``) back to the network as inputs of ``tick``."""
        self.settle(tick + 1, record)
        if self.clock != tick + 1:
            raise ValueError(f"actuator change at tick {tick} but the network is at tick "
                             f"{self.clock}")
        network.echo(self.net, units, self.learn)


@dataclass
class FoldState:
    driver: NetworkDriver | None = None
    keys: int = 0
    pending_tick: int = -1
    pending: list[str] = field(default_factory=list)
    record: Recorder = _ignore
    motor_inputs: bool = False  # actuator rises are echoed to the network (see module doc)

    @property
    def net(self) -> Any:
        if self.driver is None:
            raise ValueError("the stream has no SessionStarted event")
        return self.driver.net


def start(settings: dict[str, Any], record: Recorder = _ignore) -> FoldState:
    """The network a session starts with (its keyboard size and predefined wiring)."""
    keys = int(settings.get("keys", 8))
    net = network.build(keys, settings)
    driver = NetworkDriver(net, recall=not network.quiet_learning(net))
    return FoldState(driver, keys, record=record,
                     motor_inputs=bool(settings.get("motor_inputs", False)))


def apply(state: FoldState, stored: StoredEvent) -> FoldState:
    return apply_event(state, stored.event, stored.tick)


def apply_event(state: FoldState, event: DomainEvent, tick: int) -> FoldState:
    if isinstance(event, SessionStarted):
        fresh = start(event.settings, state.record)
        state.driver, state.keys, state.pending = fresh.driver, fresh.keys, []
        state.motor_inputs = fresh.motor_inputs
    elif isinstance(event, SensorChanged):
        if event.value == 1:
            if state.pending and state.pending_tick != tick:
                flush(state)
            state.pending_tick = tick
            state.pending.append(event.unit)
    elif isinstance(event, ActuatorChanged):
        if event.value == 1 and state.motor_inputs:
            flush(state)
            _driver(state).echo(tick, [event.unit], state.record)
    elif isinstance(event, ConnectionsErased | KnowledgeLoaded | TicksWaited):
        flush(state)
        _driver(state).settle(tick, state.record)
        if isinstance(event, ConnectionsErased):
            network.erase(state.net, event.modality_a, event.modality_b)
        elif isinstance(event, KnowledgeLoaded):
            network.load(state.net, event.params)
        elif not state.motor_inputs:
            _driver(state).settle(tick + event.ticks, state.record)
    return state


def flush(state: FoldState) -> None:
    """Present the inputs gathered for the pending tick."""
    if state.pending:
        inputs, state.pending = state.pending, []
        _driver(state).present(state.pending_tick, inputs, state.record)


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
