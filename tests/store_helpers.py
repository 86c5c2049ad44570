"""Small event types used only by the store tests."""

from __future__ import annotations

from dataclasses import dataclass

from robota_teach.core.events import DomainEvent, event_type, upcaster


@event_type("TestNoted", version=1)
@dataclass(frozen=True)
class TestNoted(DomainEvent):
    """A tiny event: what the tests append by the thousand."""

    __test__ = False  # not a pytest test class
    n: int
    text: str = ""


@event_type("TestMeasured", version=2)
@dataclass(frozen=True)
class TestMeasured(DomainEvent):
    """Version 2 renamed ``value`` to ``millimetres`` and added ``unit``."""

    __test__ = False
    millimetres: float
    unit: str


@upcaster("TestMeasured", from_version=1)
def _measured_v1_to_v2(payload: dict) -> dict:
    return {"millimetres": payload["value"] * 10.0, "unit": "mm"}
