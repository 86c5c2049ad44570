"""Fold equivalence (property test): incremental fold == full rebuild == checkpoint + tail.

For random teaching event sequences, at every split point, the three ways of computing a
session's memory give equal state: folding event by event, rebuilding from scratch, and loading
a checkpoint dumped at the split and folding the rest.
"""

from __future__ import annotations

from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robota_teach.app.khepera_memory import ADAPTER as KHEPERA
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent, canonical_json
from robota_teach.core.khepera.events import (
    GoalMarked,
    LearningStarted,
    LearningStopped,
    MemoryKSet,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.projection import FoldAdapter, fold
from robota_teach.core.retraction import EventsRetracted
from robota_teach.core.session import SessionStarted
from robota_teach.sim.khepera import PRIMITIVES

VALUES = st.sampled_from([0.0, 0.5, 1.0, 2.0, 150.0])  # few values: ties and constant features
STATE = st.tuples(*[VALUES] * 11)


@st.composite
def episode(draw: st.DrawFn) -> list[Any]:
    level = draw(st.sampled_from(["task", "behaviour"]))
    label = {"task": "Find", "behaviour": "Roam"}[level]
    events: list[Any] = [LearningStarted(level, label)]
    for _ in range(draw(st.integers(1, 6))):
        if draw(st.integers(0, 5)) == 0:
            events.append(ScaffoldChanged("lamp_switched", {"on": draw(st.booleans())}))
        events.append(PrimitiveMoulded(draw(st.sampled_from(PRIMITIVES)), False, draw(STATE)))
    if level == "task":
        events.append(GoalMarked(draw(STATE)))
    events.append(LearningStopped(label))
    if draw(st.integers(0, 3)) == 0:
        events.append(MemoryKSet(label, draw(st.integers(1, 5))))
    return events


@st.composite
def khepera_session(draw: st.DrawFn) -> list[StoredEvent]:
    events: list[Any] = [SessionStarted("s", "khepera", 1)]
    for _ in range(draw(st.integers(1, 4))):
        events.extend(draw(episode()))
    stored = [_stored(n, e) for n, e in enumerate(events, start=1)]
    if draw(st.booleans()) and len(stored) > 3:  # retract a random stretch
        lo = draw(st.integers(2, len(stored)))
        hi = draw(st.integers(lo, len(stored)))
        stored.append(_stored(len(stored) + 1, EventsRetracted(lo, hi)))
    return stored


def _stored(n: int, event: Any) -> StoredEvent:
    return StoredEvent(n, "s", n, event.event_type, event.schema_version, n, "", event)


def dumped(adapter: FoldAdapter, state: Any) -> str:
    return canonical_json(adapter.dump(state))


def assert_equivalent(adapter: FoldAdapter, events: list[StoredEvent]) -> None:
    from robota_teach.core.projection import fold_tail

    try:
        full = dumped(adapter, fold(adapter, events))
    except ValidationError as exc:  # a retraction may cut an episode in two: refused either way
        for split in range(len(events) + 1):
            try:
                state = fold(adapter, events[:split])
                fold_tail(adapter, state, events[:split], events[split:])
            except type(exc):
                continue
            raise AssertionError(f"rebuild raised {exc!r} but split {split} did not") from None
        return
    incremental = adapter.start()
    history: list[StoredEvent] = []
    for stored in events:
        incremental = fold_tail(adapter, incremental, history, [stored])
        history.append(stored)
    assert dumped(adapter, incremental) == full
    for split in range(len(events) + 1):
        checkpoint = adapter.load(adapter.dump(fold(adapter, events[:split])))
        state = fold_tail(adapter, checkpoint, events[:split], events[split:])
        assert dumped(adapter, state) == full, f"checkpoint at {split} + tail differs"


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(khepera_session())
def test_khepera_memory_folds_agree(events: list[StoredEvent]) -> None:
    assert_equivalent(KHEPERA, events)


ROBOTA_UNITS = ["switch:foot_left", "switch:hand_right", "switch:mouth", "tilt:vertical",
                "key:1", "key:2", "key:3", "key:5", "motor:arm_left", "motor:head_right",
                "ir:chest_left"]


@st.composite
def robota_session(draw: st.DrawFn, settings: dict[str, Any] | None = None,
                   units: list[str] = ROBOTA_UNITS, motors: tuple[str, ...] = ()
                   ) -> list[StoredEvent]:
    """Random detector streams of a doll: sensor rises and falls, waits, erasures, and, with
    ``motors``, motor rises and falls (echoed as inputs when the settings say so)."""
    from robota_teach.core.robota.events import (
        ActuatorChanged,
        ConnectionsErased,
        SensorChanged,
        TicksWaited,
    )

    started = SessionStarted("s", "robota", 1, settings=settings or {"keys": 8})
    events: list[tuple[Any, int]] = [(started, 0)]
    tick = 0
    for _ in range(draw(st.integers(1, 16))):
        tick += draw(st.integers(1, 40))
        kind = draw(st.integers(0, 12))
        if kind == 0:
            events.append((ConnectionsErased("switch", "key"), tick))
        elif kind == 1:
            wait = draw(st.integers(1, 30))
            events.append((TicksWaited(wait), tick))
            tick += wait
        elif motors and kind <= 5:
            motor = draw(st.sampled_from(motors))
            events.append((ActuatorChanged(motor, 1, tick), tick))
            events.append((ActuatorChanged(motor, 0, tick + 3), tick + 3))
            tick += 3
        else:
            unit = draw(st.sampled_from(units))
            events.append((SensorChanged(unit, 1, tick), tick))
            tick += 1
            events.append((SensorChanged(unit, 0, tick), tick))
    return [StoredEvent(n, "s", n, e.event_type, e.schema_version, t, "", e)
            for n, (e, t) in enumerate(events, start=1)]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(robota_session())
def test_drama_weights_folds_agree(events: list[StoredEvent]) -> None:
    from robota_teach.app.robota_memory import ADAPTER as ROBOTA
    from robota_teach.app.robota_memory import network_of

    assert_equivalent(ROBOTA, events)
    # and the matrices themselves, byte for byte, after presenting what is pending
    full = network_of(fold(ROBOTA, events)).matrices_bytes()
    for split in (len(events) // 3, len(events) // 2):
        checkpoint = ROBOTA.load(ROBOTA.dump(fold(ROBOTA, events[:split])))
        for stored in events[split:]:
            checkpoint = ROBOTA.apply(checkpoint, stored)
        assert network_of(checkpoint).matrices_bytes() == full
