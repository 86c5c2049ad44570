"""kNN memory tables with the semantics of TiMBL's IB1 (``timbl -a0 -mN -w ig -k K``).

A :class:`MemoryTable` holds numeric feature rows with a class label each, in insertion order.
Weights are TiMBL's information gain with B = 20 bins (see :mod:`._stats`); queries follow
TiMBL's distance levels and tie rules (see :mod:`._search` and ``docs/knn.md``). The table
is pure: no I/O, and equal contents give equal state.
"""

from __future__ import annotations

import base64
import binascii
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from robota_teach.core.errors import ValidationError
from robota_teach.core.knn._search import Level, Snapshot, count_votes, vote
from robota_teach.core.knn._stats import (
    DEFAULT_BINS,
    FeatureCounts,
    entropy_of,
    gain_and_ratio,
    timbl_permutation,
)

MAX_K = 5
MAX_MAGNITUDE = 1e300
"""Largest feature value in magnitude, so that a feature's range (max - min) stays finite."""
# (rows below this size, k): the k rule. Tables of 1000 rows or more use MAX_K.
K_RULE: tuple[tuple[int, int], ...] = ((30, 1), (100, 2), (300, 3), (1000, 4))


def k_for_size(n_rows: int) -> int:
    """The documented k rule: 1 for small tables, rising to 5 as the table grows."""
    for limit, k in K_RULE:
        if n_rows < limit:
            return k
    return MAX_K


@dataclass(frozen=True)
class Neighbour:
    """A table row that falls in one of the k nearest distance levels of a query."""

    index: int
    features: tuple[float, ...]
    label: str
    distance: float
    level: int  # 1 = the nearest level


@dataclass(frozen=True)
class ExplainedRow:
    index: int
    features: tuple[float, ...]
    label: str
    distance: float
    contributions: tuple[float, ...]  # w_i * |x_i - s_i| / range_i, per feature


@dataclass(frozen=True)
class ExplainedLevel:
    level: int
    distance: float
    rows: tuple[ExplainedRow, ...]


@dataclass(frozen=True)
class Explanation:
    """Why a query got its label: the voting levels, the votes and the weights."""

    label: str
    k: int
    votes: dict[str, int]
    tie_break: str | None  # None, "k+1 levels", "table frequency" or "first seen"
    levels: tuple[ExplainedLevel, ...]
    weights: dict[str, float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (tuples become lists)."""
        return asdict(self)


class MemoryTable:
    """A kNN memory table: rows of numeric features with labels, queried like TiMBL IB1."""

    def __init__(self, feature_names: Sequence[str], k: int | None = None) -> None:
        names = tuple(feature_names)
        if not names or not all(isinstance(name, str) and name for name in names):
            raise ValidationError("a memory table needs one or more non-empty feature names")
        if len(set(names)) != len(names):
            raise ValidationError(f"duplicate feature names in {', '.join(names)}")
        self._names = names
        self._k = _check_k(k)
        self._data = np.empty((16, len(names)), dtype=float)
        self._class_of_row = np.empty(16, dtype=np.int64)
        self._n = 0
        self._row_labels: list[str] = []
        self._classes: list[str] = []
        self._class_index: dict[str, int] = {}
        self._class_totals: list[int] = []
        self._counts = [FeatureCounts() for _ in names]
        self._snapshot: Snapshot | None = None

    # ----------------------------------------------------------------- contents
    @property
    def feature_names(self) -> tuple[str, ...]:
        return self._names

    @property
    def k(self) -> int | None:
        """The explicit k of this table, or None when the k rule applies."""
        return self._k

    @property
    def labels(self) -> list[str]:
        """The distinct labels, in the order they were first added."""
        return list(self._classes)

    def __len__(self) -> int:
        return self._n

    def rows(self) -> list[tuple[tuple[float, ...], str]]:
        """Every row as (features, label), in insertion order."""
        data = self._data[: self._n].tolist()
        return [(tuple(v), label) for v, label in zip(data, self._row_labels, strict=True)]

    def effective_k(self) -> int:
        return self._k if self._k is not None else k_for_size(self._n)

    # ----------------------------------------------------------------- adding
    def add(self, features: Sequence[float], label: str) -> None:
        self.add_many([features], [label])

    def add_many(self, X: Iterable[Sequence[float]] | np.ndarray, labels: Sequence[str]) -> None:
        """Append rows in order; nothing is added if any row is invalid."""
        matrix = self._check_rows(X)
        label_list = list(labels)
        if len(label_list) != len(matrix):
            raise ValidationError(f"{len(matrix)} rows but {len(label_list)} labels")
        distinct = _distinct_labels(label_list)
        if not len(matrix):
            return
        ids = {label: self._class_id(label, count) for label, count in distinct.items()}
        class_ids = np.array([ids[label] for label in label_list], dtype=np.int64)
        self._grow(len(matrix))
        self._data[self._n : self._n + len(matrix)] = matrix
        self._class_of_row[self._n : self._n + len(matrix)] = class_ids
        self._n += len(matrix)
        self._row_labels.extend(label_list)
        if len(matrix) == 1:
            for j, counts in enumerate(self._counts):
                counts.add(float(matrix[0, j]), int(class_ids[0]))
        else:
            for j, counts in enumerate(self._counts):
                counts.add_many(matrix[:, j], class_ids)
        self._snapshot = None

    # ----------------------------------------------------------------- weights
    def feature_weights(self) -> np.ndarray:
        """Information gain of each feature (TiMBL ``-w ig``, numeric, B = 20)."""
        return self._fitted().weights.copy()

    # ----------------------------------------------------------------- queries
    def predict(self, X: Iterable[Sequence[float]] | np.ndarray, k: int | None = None) -> list[str]:
        """The TiMBL label of each query row, in order."""
        queries = self._check_rows(X)
        if not len(queries):
            return []
        use_k = self._query_k(k)
        snap = self._fitted()
        all_levels = snap.levels(queries, use_k + 1)
        totals = snap.class_totals
        return [
            self._classes[vote(levels, use_k, snap.point_counts, totals).winner]
            for levels in all_levels
        ]

    def neighbours(self, x: Sequence[float], k: int | None = None) -> list[Neighbour]:
        """The rows of the k nearest distance levels, nearest level first, by row index."""
        query = self._check_queries([x])
        use_k = self._query_k(k)
        snap = self._fitted()
        found = []
        for number, level in enumerate(snap.levels(query, use_k)[0], start=1):
            rows, distances = snap.members(level)
            found += [
                Neighbour(int(i), self._row(int(i)), self._row_labels[int(i)], float(d), number)
                for i, d in zip(rows, distances, strict=True)
            ]
        return found

    def explain(self, x: Sequence[float], k: int | None = None) -> Explanation:
        """The label chosen for x, with the levels that voted and each feature's part."""
        query = self._check_queries([x])
        use_k = self._query_k(k)
        snap = self._fitted()
        levels = snap.levels(query, use_k + 1)[0]
        result = vote(levels, use_k, snap.point_counts, snap.class_totals)
        voting = levels[: use_k + 1] if result.tie_break == "k+1 levels" else levels[:use_k]
        return Explanation(
            label=self._classes[result.winner],
            k=use_k,
            votes=self._votes(snap, voting),
            tie_break=result.tie_break,
            levels=tuple(
                self._explain_level(snap, query[0], level, number)
                for number, level in enumerate(voting, start=1)
            ),
            weights=dict(zip(self._names, snap.weights.tolist(), strict=True)),
        )

    # ----------------------------------------------------------------- state
    def to_state(self) -> dict[str, Any]:
        """JSON-able state; equal tables give equal state. The rows are packed as the base64
        of their little-endian float64 values (exact, and quick to read back)."""
        return {
            "feature_names": list(self._names),
            "k": self._k,
            "rows": pack_rows(self._data[: self._n]),
            "labels": list(self._row_labels),
        }

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> MemoryTable:
        """The table ``to_state`` described (rows packed, or as a list of lists as before)."""
        try:
            table = cls(state["feature_names"], state.get("k"))
            rows, labels = unpack_rows(state["rows"], len(table.feature_names)), state["labels"]
        except (KeyError, TypeError, ValueError) as exc:
            raise ValidationError(f"invalid memory table state: {exc}") from exc
        if len(rows):
            table.add_many(rows, labels)
        return table

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MemoryTable):
            return NotImplemented
        return self.to_state() == other.to_state()

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"MemoryTable({len(self._names)} features, {self._n} rows, k={self._k})"

    # ----------------------------------------------------------------- internals
    def _fitted(self) -> Snapshot:
        if self._n == 0:
            raise ValidationError("the memory table is empty")
        if self._snapshot is None:
            self._snapshot = self._build_snapshot()
        return self._snapshot

    def _build_snapshot(self) -> Snapshot:
        totals = np.asarray(self._class_totals, dtype=np.int64)
        db_entropy = entropy_of(totals)
        gains, ratios, ranges = [], [], []
        for counts in self._counts:
            gain, ratio = gain_and_ratio(counts.binned_counts(DEFAULT_BINS), db_entropy, self._n)
            low, high = counts.minmax()
            gains.append(gain)
            ratios.append(ratio)
            ranges.append(high - low)
        return Snapshot.build(
            rows=self._data[: self._n],
            class_of_row=self._class_of_row[: self._n],
            class_totals=totals,
            weights=np.asarray(gains, dtype=float),
            ranges=np.asarray(ranges, dtype=float),
            permutation=timbl_permutation(ratios, [c.n_distinct for c in self._counts]),
        )

    def _row(self, index: int) -> tuple[float, ...]:
        return tuple(self._data[index].tolist())

    def _votes(self, snap: Snapshot, levels: list[Level]) -> dict[str, int]:
        counts = count_votes(levels, snap.point_counts, len(self._classes))
        return {self._classes[c]: int(counts[c]) for c in np.flatnonzero(counts)}

    def _explain_level(
        self, snap: Snapshot, query: np.ndarray, level: Level, number: int
    ) -> ExplainedLevel:
        indices, distances = snap.members(level)
        rows = tuple(
            ExplainedRow(
                index=int(i),
                features=self._row(int(i)),
                label=self._row_labels[int(i)],
                distance=float(d),
                contributions=tuple(snap.contributions(query, self._data[int(i)])),
            )
            for i, d in zip(indices, distances, strict=True)
        )
        return ExplainedLevel(level=number, distance=level.distance, rows=rows)

    def _class_id(self, label: str, rows: int = 1) -> int:
        """The class index of ``label`` (a new one is added last), counting ``rows`` more."""
        index = self._class_index.get(label)
        if index is None:
            index = len(self._classes)
            self._class_index[label] = index
            self._classes.append(label)
            self._class_totals.append(0)
        self._class_totals[index] += rows
        return index

    def _grow(self, extra: int) -> None:
        needed = self._n + extra
        if needed <= len(self._data):
            return
        capacity = max(needed, 2 * len(self._data))
        data = np.empty((capacity, len(self._names)), dtype=float)
        data[: self._n] = self._data[: self._n]
        classes = np.empty(capacity, dtype=np.int64)
        classes[: self._n] = self._class_of_row[: self._n]
        self._data, self._class_of_row = data, classes

    def _check_rows(self, X: Iterable[Sequence[float]] | np.ndarray) -> np.ndarray:
        try:
            matrix = np.array(X if isinstance(X, np.ndarray) else list(X), dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValidationError(f"feature rows must be numbers: {exc}") from exc
        if matrix.size == 0:
            return np.empty((0, len(self._names)))
        if matrix.ndim != 2 or matrix.shape[1] != len(self._names):
            raise ValidationError(
                f"expected rows of {len(self._names)} features ({', '.join(self._names)}), "
                f"got shape {matrix.shape}"
            )
        if not (np.abs(matrix) <= MAX_MAGNITUDE).all():
            raise ValidationError(f"feature values must be finite numbers of magnitude at most "
                                  f"{MAX_MAGNITUDE:g}")
        return matrix + 0.0  # -0.0 becomes 0.0, as one value

    def _check_queries(self, X: Iterable[Sequence[float]] | np.ndarray) -> np.ndarray:
        queries = self._check_rows(X)
        if not len(queries):
            raise ValidationError("no query rows given")
        return queries

    def _query_k(self, k: int | None) -> int:
        return _check_k(k) or self.effective_k()


def pack_floats(values: np.ndarray) -> str:
    """The base64 of ``values`` as little-endian float64 bytes, in C order (exact)."""
    return base64.b64encode(np.ascontiguousarray(values, dtype="<f8").tobytes()).decode("ascii")


def unpack_floats(text: str) -> np.ndarray:
    """The float64 values ``pack_floats`` wrote; ValueError if ``text`` is not such a packing."""
    try:
        raw = base64.b64decode(text.encode("ascii"), validate=True)
    except (UnicodeEncodeError, binascii.Error):
        raise ValueError("is not base64 text") from None
    if len(raw) % 8:
        raise ValueError(f"is {len(raw)} bytes, not a whole number of float64 values")
    return np.frombuffer(raw, dtype="<f8").astype(float)


def pack_rows(rows: np.ndarray) -> dict[str, Any]:
    return {"float64": pack_floats(rows), "shape": list(rows.shape)}


def unpack_rows(rows: Any, width: int) -> Any:
    """A ``pack_rows`` dict as an array; a list of rows (the older form) as it is."""
    if not isinstance(rows, dict):
        return rows
    shape = tuple(int(n) for n in rows["shape"])
    if len(shape) != 2 or shape[1] != width:
        raise ValueError(f"packed rows of shape {shape}, expected (n, {width})")
    return unpack_floats(rows["float64"]).reshape(shape)


def _check_k(k: int | None) -> int | None:
    if k is None:
        return None
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ValidationError(f"k must be a positive integer, got {k!r}")
    return int(k)


def _distinct_labels(labels: list[str]) -> dict[str, int]:
    """Each label once, in order of first appearance, with its count; each one checked."""
    try:
        counts: dict[str, int] = {}
        for label in labels:
            counts[label] = counts.get(label, 0) + 1
    except TypeError:  # an unhashable label: report it as any bad label is
        counts = {}
        for label in labels:
            _check_label(label)
    for label in counts:
        _check_label(label)
    return counts


def _check_label(label: object) -> None:
    if not isinstance(label, str) or not label:
        raise ValidationError(f"a label must be a non-empty string, got {label!r}")
