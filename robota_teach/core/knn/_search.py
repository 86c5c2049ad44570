"""Exact TiMBL IB1 neighbour levels and votes over a fitted snapshot of a memory table.

Distances are computed with TiMBL's own arithmetic: for each feature, in the instance-tree
order, ``|(x - s) / range| * w`` is added to a running sum (features whose range is below
DBL_EPSILON use the overlap metric instead: ``w`` if the values differ, else 0). Rows whose
distances differ by less than DBL_EPSILON form one *level*. Identical rows are searched once, as
one *point* with class counts (as TiMBL's instance tree stores them), so big piles of equal
states cost no more than one. A scikit-learn KD-tree over the points scaled by ``w / range``
(Manhattan) proposes candidates; a candidate set is only used when it
provably holds every row of the levels asked for, otherwise the search widens and finally falls
back to brute force.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robota_teach.core.knn._stats import EPSILON

if TYPE_CHECKING:
    from sklearn.neighbors import NearestNeighbors

BRUTE_FORCE_ROWS = 256  # at or below this many rows a query batch is answered by brute force
BRUTE_FORCE_SINGLE = 16384  # ... and a batch of at most SMALL_BATCH queries up to this many
SMALL_BATCH = 4
BRUTE_FORCE_CELLS = 4_000_000
"""Queries x rows up to which a batch is answered by brute force: below it the exact numpy scan
takes less time than importing scikit-learn and fitting its KD-tree (a whole process pays both)."""
_FIRST_CANDIDATES = 32
_BRUTE_CHUNK_CELLS = 1 << 20  # rows x queries per brute-force block
_RELATIVE_MARGIN = 1e-9


@dataclass(frozen=True)
class Level:
    """One distance level: the distinct points (ascending id) at that distance."""

    distance: float
    points: np.ndarray
    distances: np.ndarray


@dataclass
class Snapshot:
    """What a query needs, frozen at one table version."""

    points: np.ndarray  # distinct rows (U, F)
    point_counts: np.ndarray  # class counts of each point (U, C)
    member_order: np.ndarray  # row indices grouped by point, ascending within a point
    member_start: np.ndarray  # point p's rows are member_order[start[p]:start[p + 1]]
    class_totals: np.ndarray
    weights: np.ndarray
    ranges: np.ndarray
    overlap: np.ndarray
    permutation: list[int]
    _tree: NearestNeighbors | None = None
    _scale: np.ndarray | None = None

    @classmethod
    def build(
        cls,
        rows: np.ndarray,
        class_of_row: np.ndarray,
        class_totals: np.ndarray,
        weights: np.ndarray,
        ranges: np.ndarray,
        permutation: list[int],
    ) -> Snapshot:
        points, inverse = np.unique(rows, axis=0, return_inverse=True)
        inverse = inverse.ravel()
        counts = np.zeros((len(points), len(class_totals)), dtype=np.int64)
        np.add.at(counts, (inverse, class_of_row), 1)
        order = np.argsort(inverse, kind="stable")
        start = np.searchsorted(inverse[order], np.arange(len(points) + 1))
        return cls(
            points=points,
            point_counts=counts,
            member_order=order,
            member_start=start,
            class_totals=class_totals,
            weights=weights,
            ranges=ranges,
            overlap=np.abs(ranges) < EPSILON,
            permutation=permutation,
        )

    def members(self, level: Level) -> tuple[np.ndarray, np.ndarray]:
        """The table rows of a level (ascending index) and their distances."""
        parts = [
            self.member_order[self.member_start[p] : self.member_start[p + 1]] for p in level.points
        ]
        sizes = [len(part) for part in parts]
        rows = np.concatenate(parts)
        distances = np.repeat(level.distances, sizes)
        order = np.argsort(rows, kind="stable")
        return rows[order], distances[order]

    def exact_distances(self, query: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """TiMBL distances from one query (F,) to rows (..., F), summed in tree order."""
        total = np.zeros(np.broadcast_shapes(query.shape[:-1], rows.shape[:-1]), dtype=float)
        for j in self.permutation:
            if self.overlap[j]:
                total += (rows[..., j] != query[..., j]) * self.weights[j]
            else:
                total += np.abs((query[..., j] - rows[..., j]) / self.ranges[j]) * self.weights[j]
        return total

    def contributions(self, query: np.ndarray, row: np.ndarray) -> list[float]:
        """Each feature's term of the distance between a query and one row."""
        terms = []
        for j in range(len(query)):
            if self.overlap[j]:
                terms.append(float(self.weights[j]) if row[j] != query[j] else 0.0)
            else:
                terms.append(float(abs((query[j] - row[j]) / self.ranges[j]) * self.weights[j]))
        return terms

    def tree(self) -> NearestNeighbors:
        if self._tree is None:
            from sklearn.neighbors import NearestNeighbors  # slow import: only when needed

            safe_ranges = np.where(self.overlap, 1.0, self.ranges)
            scale = np.where(self.overlap, 0.0, np.maximum(self.weights, 0.0) / safe_ranges)
            self._scale = scale
            self._tree = NearestNeighbors(algorithm="kd_tree", metric="manhattan")
            self._tree.fit(self.points * scale)
        return self._tree

    def levels(self, queries: np.ndarray, n_levels: int) -> list[list[Level]]:
        """The first ``n_levels`` distance levels of each query (fewer if the table has fewer)."""
        n = len(self.points)
        if (n <= BRUTE_FORCE_ROWS or len(queries) * n <= BRUTE_FORCE_CELLS
                or (len(queries) <= SMALL_BATCH and n <= BRUTE_FORCE_SINGLE)):
            return self._brute_levels(queries, n_levels)
        return self._tree_levels(queries, n_levels)

    def _brute_levels(self, queries: np.ndarray, n_levels: int) -> list[list[Level]]:
        chunk = max(1, _BRUTE_CHUNK_CELLS // max(1, len(self.points)))
        found: list[list[Level]] = []
        for start in range(0, len(queries), chunk):
            block = queries[start : start + chunk]
            distances = self.exact_distances(block[:, None, :], self.points[None, :, :])
            found.extend(levels_of(row, n_levels) for row in distances)
        return found

    def _tree_levels(self, queries: np.ndarray, n_levels: int) -> list[list[Level]]:
        tree = self.tree()
        assert self._scale is not None
        scaled = queries * self._scale
        n = len(self.points)
        take = min(n, max(_FIRST_CANDIDATES, 4 * n_levels))
        results: list[list[Level] | None] = [None] * len(queries)
        pending = np.arange(len(queries))
        while len(pending) and take < n // 4:
            approx, index = tree.kneighbors(scaled[pending], n_neighbors=take)
            exact = self.exact_distances(queries[pending][:, None, :], self.points[index])
            still = []
            for row, q in enumerate(pending):
                found = group_levels(index[row], exact[row], n_levels)
                last = found[-1].distance
                margin = _RELATIVE_MARGIN * abs(last) + 4 * EPSILON
                if len(found) < n_levels:
                    still.append(q)
                elif approx[row, -1] > last + margin:
                    results[q] = found
                else:  # the last level may go on past the candidates: take all within reach
                    results[q] = self._within(queries[q], scaled[q], last + 2 * margin, n_levels)
            pending = np.asarray(still, dtype=np.int64)
            take *= 4
        for q, levels in zip(pending, self._brute_levels(queries[pending], n_levels), strict=True):
            results[q] = levels
        return [found for found in results if found is not None]

    def _within(
        self, query: np.ndarray, scaled: np.ndarray, radius: float, n_levels: int
    ) -> list[Level]:
        """Levels from every row whose tree distance is within radius (it never exceeds the
        exact distance by more than rounding, so no row of the levels is missed)."""
        index = self.tree().radius_neighbors(scaled[None, :], radius=radius)[1][0]
        index = np.asarray(index, dtype=np.int64)
        return group_levels(index, self.exact_distances(query, self.points[index]), n_levels)


def levels_of(distances: np.ndarray, n_levels: int) -> list[Level]:
    """The first levels among all rows, given every row's distance to the query."""
    n = len(distances)
    take = min(n, _FIRST_CANDIDATES)
    while True:
        candidates = np.arange(n) if take >= n else np.argpartition(distances, take - 1)[:take]
        found = group_levels(candidates, distances[candidates], n_levels)
        if take >= n:
            return found
        boundary = float(distances[candidates].max())
        if len(found) == n_levels and boundary - found[-1].distance >= EPSILON:
            return found
        take *= 4


def group_levels(candidates: np.ndarray, distances: np.ndarray, n_levels: int) -> list[Level]:
    """Split candidate points into TiMBL levels: a level holds the points within DBL_EPSILON of
    its nearest one."""
    order = np.lexsort((candidates, distances))
    sorted_d = distances[order]
    sorted_rows = candidates[order]
    levels: list[Level] = []
    start = 0
    while start < len(sorted_d) and len(levels) < n_levels:
        first = sorted_d[start]
        end = int(np.searchsorted(sorted_d, first + EPSILON, side="left"))
        end = max(end, start + 1)
        while end < len(sorted_d) and sorted_d[end] - first < EPSILON:
            end += 1
        while end > start + 1 and sorted_d[end - 1] - first >= EPSILON:
            end -= 1
        members = np.argsort(sorted_rows[start:end], kind="stable")
        levels.append(
            Level(
                distance=float(first),
                points=sorted_rows[start:end][members],
                distances=sorted_d[start:end][members],
            )
        )
        start = end
    return levels


@dataclass(frozen=True)
class Vote:
    """Outcome of TiMBL's vote: the winner, the counts of the k levels, how a tie was broken."""

    winner: int
    counts: np.ndarray
    tie_break: str | None  # None, "k+1 levels", "table frequency" or "first seen"


def vote(levels: list[Level], k: int, point_counts: np.ndarray, totals: np.ndarray) -> Vote:
    """Majority over the first k levels; a tie is re-voted over k+1 levels, and if that is
    still tied the k-level winner stands: the tied class most frequent in the table, then the
    one seen first."""
    n_classes = len(totals)
    counts = count_votes(levels[:k], point_counts, n_classes)
    winner, tied = _best(counts, totals)
    if len(tied) == 1:
        return Vote(winner, counts, None)
    wider = count_votes(levels[: k + 1], point_counts, n_classes)
    wider_winner, wider_tied = _best(wider, totals)
    if len(wider_tied) == 1:
        return Vote(wider_winner, counts, "k+1 levels")
    top = totals[tied].max()
    by_frequency = int(np.count_nonzero(totals[tied] == top)) == 1
    return Vote(winner, counts, "table frequency" if by_frequency else "first seen")


def count_votes(levels: list[Level], point_counts: np.ndarray, n_classes: int) -> np.ndarray:
    """Class counts of all rows in the given levels."""
    if not levels:
        return np.zeros(n_classes, dtype=np.int64)
    members = np.concatenate([level.points for level in levels])
    return point_counts[members].sum(axis=0)


def _best(counts: np.ndarray, totals: np.ndarray) -> tuple[int, np.ndarray]:
    tied = np.flatnonzero(counts == counts.max())
    return int(tied[np.argmax(totals[tied])]), tied
