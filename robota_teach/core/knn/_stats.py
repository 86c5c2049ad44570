"""Incremental value/class counts and TiMBL's information-gain weights for numeric features.

TiMBL 6.5 (``-mN -w ig``, default ``-B 20``) computes the weight of a numeric feature by sorting
the feature's *distinct* training values, cutting that sorted list into B bins that hold equal
numbers of distinct values (the first ``n_distinct mod B`` bins hold one more), and taking the
information gain of the bin over the class labels (log2 entropies). When the split info of the
binning is below DBL_EPSILON the gain is 0 (so a constant feature weighs 0). The tree order that
fixes the order in which TiMBL adds up a distance is gain ratio / number of distinct values,
largest first, the lower feature index first on ties.
"""

from __future__ import annotations

import math

import numpy as np

EPSILON = float(np.finfo(float).eps)  # TiMBL's Common::Epsilon (DBL_EPSILON)
DEFAULT_BINS = 20


class FeatureCounts:
    """Distinct values of one feature with a class-count row per value, grown incrementally.

    The first batch of rows (a table read back from a checkpoint) fills slots ``0..`` with its
    distinct values in sorted order, found again by binary search; values added later are
    found through a dict. (A dict of every value would cost more to build than the rest of
    loading the table.)
    """

    def __init__(self) -> None:
        self._index: dict[float, int] = {}  # slot of each value added after the first batch
        self._sorted = 0  # slots below this hold the first batch's values, sorted
        self._n = 0
        self._values = np.empty(16, dtype=float)
        self._counts = np.zeros((16, 1), dtype=np.int32)

    @property
    def n_distinct(self) -> int:
        return self._n

    def minmax(self) -> tuple[float, float]:
        values = self._values[: self.n_distinct]
        return float(values.min()), float(values.max())

    def add(self, value: float, class_index: int) -> None:
        slot = self._slot(value)
        if slot is None:
            slot = self._new_slot(value)
        self._ensure_classes(class_index + 1)
        self._counts[slot, class_index] += 1

    def add_many(self, column: np.ndarray, class_indices: np.ndarray) -> None:
        uniques, inverse = np.unique(column, return_inverse=True)
        if not self._n:  # the first rows (a table loaded from a checkpoint): all at once
            self._take(uniques)
            slots = np.arange(len(uniques), dtype=np.int64)
        else:
            slots = np.empty(len(uniques), dtype=np.int64)
            for position, value in enumerate(uniques.tolist()):
                slot = self._slot(value)
                slots[position] = self._new_slot(value) if slot is None else slot
        self._ensure_classes(int(class_indices.max()) + 1)
        used, classes = self.n_distinct, self._counts.shape[1]
        cells = slots[inverse.ravel()] * classes + class_indices
        self._counts[:used] += np.bincount(cells, minlength=used * classes).reshape(
            used, classes).astype(np.int32)

    def binned_counts(self, bins: int) -> np.ndarray:
        """Class counts per bin (rows), distinct values sorted and split as TiMBL does."""
        n = self.n_distinct
        order = np.argsort(self._values[:n], kind="stable")
        sorted_counts = self._counts[:n][order]
        sizes = bin_sizes(n, bins)
        starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
        return np.add.reduceat(sorted_counts, starts, axis=0)

    def _take(self, uniques: np.ndarray) -> None:
        """Slots 0.. for the sorted distinct ``uniques`` of an empty feature (the slots
        ``_new_slot`` would give them one by one)."""
        size = max(16, len(uniques))
        self._values = np.empty(size, dtype=float)
        self._values[: len(uniques)] = uniques
        self._counts = np.zeros((size, self._counts.shape[1]), dtype=np.int32)
        self._n = self._sorted = len(uniques)

    def _slot(self, value: float) -> int | None:
        if self._sorted:
            at = int(np.searchsorted(self._values[: self._sorted], value))
            if at < self._sorted and self._values[at] == value:
                return at
        return self._index.get(value)

    def _new_slot(self, value: float) -> int:
        slot = self._n
        if slot == len(self._values):
            self._values = np.concatenate((self._values, np.empty_like(self._values)))
            self._counts = np.concatenate((self._counts, np.zeros_like(self._counts)))
        self._values[slot] = value
        self._index[value] = slot
        self._n += 1
        return slot

    def _ensure_classes(self, n_classes: int) -> None:
        missing = n_classes - self._counts.shape[1]
        if missing > 0:
            extra = np.zeros((self._counts.shape[0], missing), dtype=np.int32)
            self._counts = np.concatenate((self._counts, extra), axis=1)


def bin_sizes(n_distinct: int, bins: int) -> list[int]:
    """Number of distinct values in each non-empty bin."""
    per_bin, rest = divmod(n_distinct, bins)
    sizes = [per_bin + 1] * rest + [per_bin] * (bins - rest)
    return [size for size in sizes if size > 0]


def entropy_of(counts: np.ndarray) -> float:
    """Entropy (bits) of a count vector, summed in the given order."""
    total = float(counts.sum())
    result = 0.0
    for count in counts.tolist():
        if count > 0:
            p = count / total
            result += p * _log2(p)
    return abs(result)


def gain_and_ratio(binned: np.ndarray, db_entropy: float, n_rows: int) -> tuple[float, float]:
    """Information gain and gain ratio of one binned feature."""
    entropy = 0.0
    split_info = 0.0
    for row in binned:
        freq = int(row.sum())
        if freq == 0:
            continue
        fv_entropy = 0.0
        for count in row.tolist():
            if count > 0:
                p = count / freq
                fv_entropy += p * _log2(p)
        entropy += -fv_entropy * freq / n_rows
        q = freq / n_rows
        split_info += q * _log2(q)
    split_info = -split_info
    if abs(split_info) < EPSILON:
        return 0.0, 0.0
    gain = db_entropy - abs(entropy)
    return gain, gain / split_info


def _log2(x: float) -> float:
    return 0.0 if abs(x) < EPSILON else math.log2(x)


def timbl_permutation(gain_ratios: list[float], n_distinct: list[int]) -> list[int]:
    """Feature order of TiMBL's instance tree: gain ratio / values, descending, stable."""
    keys = [ratio / max(count, 1) for ratio, count in zip(gain_ratios, n_distinct, strict=True)]
    return sorted(range(len(keys)), key=lambda j: (-keys[j], j))
