"""Events that build memory tables directly, without moulding (e.g. a C4.5 table imported)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from robota_teach.core.events import DomainEvent, event_type
from robota_teach.core.validation import Length, Text

Name = Annotated[str, Text(200)]


@event_type("MemoryTableImported", version=1, robots=("khepera",), kinds=("teaching",))
@dataclass(frozen=True)
class MemoryTableImported(DomainEvent):
    """Rows of a kNN table brought in from a file; they extend ``competence``'s table."""

    competence: Annotated[str, Text(64)]
    feature_names: Annotated[tuple[Name, ...], Length(1)]
    rows: tuple[tuple[float, ...], ...]
    labels: tuple[Name, ...]
    source: str = ""
