"""Events that build memory tables directly, without moulding (e.g. a C4.5 table imported)."""

from __future__ import annotations

from dataclasses import dataclass

from robota_teach.core.events import DomainEvent, event_type


@event_type("MemoryTableImported", version=1)
@dataclass(frozen=True)
class MemoryTableImported(DomainEvent):
    """Rows of a kNN table brought in from a file; they extend ``competence``'s table."""

    competence: str
    feature_names: tuple[str, ...]
    rows: tuple[tuple[float, ...], ...]
    labels: tuple[str, ...]
    source: str = ""
