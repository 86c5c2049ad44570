"""Events that build memory tables directly, without moulding (e.g. a C4.5 table imported).

``MemoryTableImported`` version 2 stores the feature values packed: the base64 of their
little-endian float64 bytes, row after row (exact, and a 100k-row table is one short string
instead of a million JSON numbers). Version 1 stored a list of rows; it is upcast on read.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import DomainEvent, JSONDict, event_type, upcaster
from robota_teach.core.knn._table import MAX_MAGNITUDE, pack_floats, unpack_floats
from robota_teach.core.validation import FieldProblem, Length, Text, checker_for

Name = Annotated[str, Text(200)]
_FLOAT64_BYTES = 8


@dataclass(frozen=True)
class PackedFloats:
    """Base64 of little-endian float64 values, each finite and at most MAX_MAGNITUDE."""

    def problem(self, value: str) -> str | None:
        try:
            values = unpack_floats(value)
        except ValueError as exc:
            return str(exc)
        if not (np.abs(values) <= MAX_MAGNITUDE).all():
            return f"holds a value that is not a finite number of magnitude at most " \
                   f"{MAX_MAGNITUDE:g}"
        return None


@event_type("MemoryTableImported", version=2, robots=("khepera",), kinds=("teaching",))
@dataclass(frozen=True)
class MemoryTableImported(DomainEvent):
    """Rows of a kNN table brought in from a file; they extend ``competence``'s table.

    ``rows`` packs one row per label, each of one value per feature (see :meth:`matrix`).
    """

    competence: Annotated[str, Text(64)]
    feature_names: Annotated[tuple[Name, ...], Length(1)]
    rows: Annotated[str, PackedFloats()]
    labels: tuple[Name, ...]
    source: str = ""

    def __post_init__(self) -> None:
        expected = len(self.labels) * len(self.feature_names) * _FLOAT64_BYTES
        if isinstance(self.rows, str) and _decoded_size(self.rows) != expected:
            raise InvalidEventError(
                f"event 'MemoryTableImported': field 'rows': packs "
                f"{_decoded_size(self.rows) // _FLOAT64_BYTES} values, but "
                f"{len(self.labels)} rows of {len(self.feature_names)} features need "
                f"{len(self.labels) * len(self.feature_names)}")

    @classmethod
    def of(cls, competence: str, feature_names: Sequence[str], X: np.ndarray,
           labels: Sequence[str], source: str = "") -> MemoryTableImported:
        """The event of rows ``X`` (n, features) with their labels."""
        return cls(competence, tuple(feature_names), pack_floats(X), tuple(labels), source)

    def matrix(self) -> np.ndarray:
        """The rows as an (n, features) float array."""
        return unpack_floats(self.rows).reshape(len(self.labels), len(self.feature_names))


def _decoded_size(text: str) -> int:
    return len(text) // 4 * 3 - text[-2:].count("=") if text else 0


_V1_ROWS = checker_for(tuple[tuple[float, ...], ...])


@upcaster("MemoryTableImported", from_version=1)
def _rows_packed(payload: JSONDict) -> JSONDict:
    """Version 1 listed the rows; version 2 packs them (the same float64 values)."""
    rows: Any = payload["rows"]
    try:
        _V1_ROWS(rows, "rows")
    except FieldProblem as exc:
        raise InvalidEventError(f"event 'MemoryTableImported': {exc}") from None
    width = len(payload["feature_names"])
    for n, row in enumerate(rows):
        if len(row) != width:
            raise InvalidEventError(f"event 'MemoryTableImported': field 'rows[{n}]': "
                                    f"{len(row)} values for {width} features")
    matrix = np.asarray(rows, dtype=float).reshape(len(rows), width)
    return {**payload, "rows": pack_floats(matrix)}
