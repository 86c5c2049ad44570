"""Exact TiMBL IB1 neighbour levels and votes over a fitted snapshot of a memory table.

Distances are computed with TiMBL's own arithmetic: for each feature, in the instance-tree
order, ``|(x - s) / range| * w`` is added to a running sum (features whose range is below
DBL_EPSILON use the overlap metric instead: ``w`` if the values differ, else 0). Rows whose
distances differ by less than DBL_EPSILON form one *level*. Identical rows are searched once, as
one *point* with class counts (as TiMBL's instance tree stores them), so big piles of equal
states cost no more than one. Small searches compute every point's distance; bigger batches
visit the leaves of a k-d partition (:mod:`._leaves`) nearest box first, and stop only when the
next box is provably beyond the last level asked for, so a level is never cut short.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robota_teach.core.knn._leaves import LeafIndex
from robota_teach.core.knn._stats import EPSILON

BRUTE_FORCE_ROWS = 256  # at or below this many points a query batch is answered by brute force
BRUTE_FORCE_SINGLE = 16384  # ... and a batch of at most SMALL_BATCH queries up to this many
SMALL_BATCH = 4
BRUTE_FORCE_CELLS = 2_000_000
"""Queries x points up to which a batch is answered by brute force (below it the full scan costs
less than building the leaf index)."""
_FIRST_CANDIDATES = 32
_LEAF_CANDIDATES = 128  # points first taken from the nearest leaves of each query
_BRUTE_CHUNK_CELLS = 1 << 18  # points x queries per brute-force block
_QUERY_CHUNK = 64  # queries whose leaf bounds are computed together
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
    _columns: np.ndarray | None = None  # points.T, contiguous: one feature's values together
    _index: LeafIndex | None = None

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

    def all_distances(self, queries: np.ndarray) -> np.ndarray:
        """(queries, points): every TiMBL distance, with the same operations as
        :meth:`exact_distances` (so the same bits), one feature column at a time."""
        if self._columns is None:
            self._columns = np.ascontiguousarray(self.points.T)
        total = np.zeros((len(queries), len(self.points)), dtype=float)
        term = np.empty_like(total)
        for j in self.permutation:
            column, value = self._columns[j], queries[:, j, None]
            if self.overlap[j]:
                np.multiply(column != value, self.weights[j], out=term)
            else:
                np.subtract(value, column, out=term)
                np.divide(term, self.ranges[j], out=term)
                np.abs(term, out=term)
                np.multiply(term, self.weights[j], out=term)
            total += term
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

    def scale(self) -> np.ndarray:
        """Per feature, the factor that makes scaled Manhattan distances lower bounds of TiMBL
        distances: ``w / range``, and 0 for overlap features and weights below 0."""
        safe_ranges = np.where(self.overlap, 1.0, self.ranges)
        return np.where(self.overlap, 0.0, np.maximum(self.weights, 0.0) / safe_ranges)

    def index(self) -> LeafIndex:
        if self._index is None:
            self._index = LeafIndex(self.points * self.scale())
        return self._index

    def levels(self, queries: np.ndarray, n_levels: int) -> list[list[Level]]:
        """The first ``n_levels`` distance levels of each query (fewer if the table has fewer)."""
        n = len(self.points)
        if (n <= BRUTE_FORCE_ROWS or len(queries) * n <= BRUTE_FORCE_CELLS
                or (len(queries) <= SMALL_BATCH and n <= BRUTE_FORCE_SINGLE)):
            return self._brute_levels(queries, n_levels)
        return self._indexed_levels(queries, n_levels)

    def _brute_levels(self, queries: np.ndarray, n_levels: int) -> list[list[Level]]:
        chunk = max(1, _BRUTE_CHUNK_CELLS // max(1, len(self.points)))
        found: list[list[Level]] = []
        for start in range(0, len(queries), chunk):
            distances = self.all_distances(queries[start : start + chunk])
            found.extend(levels_of(row, n_levels) for row in distances)
        return found

    def _indexed_levels(self, queries: np.ndarray, n_levels: int) -> list[list[Level]]:
        index = self.index()
        scale = self.scale()
        found: list[list[Level]] = []
        for start in range(0, len(queries), _QUERY_CHUNK):
            block = queries[start : start + _QUERY_CHUNK]
            bounds = index.bounds(block * scale)
            results: list[list[Level] | None] = [None] * len(block)
            pending = np.arange(len(block))
            reach = max(1, -(-_LEAF_CANDIDATES // index.padded.shape[1]))
            while len(pending) and reach < len(index):
                # the reach nearest leaves, then the nearest of the others at column reach
                nearest = np.argpartition(bounds[pending], reach, axis=1)
                beyond = np.take_along_axis(bounds[pending], nearest[:, reach, None], axis=1)
                done = self._levels_in_leaves(block[pending], nearest[:, :reach], beyond[:, 0],
                                              n_levels)
                for q, levels in zip(pending.tolist(), done, strict=True):
                    results[q] = levels
                pending = pending[[levels is None for levels in done]]
                reach *= 4
            for q in pending.tolist():
                ranking = np.argsort(bounds[q], kind="stable")
                results[q] = self._levels_by_leaves(block[q], ranking, bounds[q][ranking],
                                                    n_levels)
            found.extend(levels for levels in results if levels is not None)
        return found

    def _levels_in_leaves(self, queries: np.ndarray, leaves: np.ndarray, next_bounds: np.ndarray,
                          n_levels: int) -> list[list[Level] | None]:
        """For each query, its levels among the points of its ``leaves`` when they provably
        are its first levels (the next leaf's box lies beyond the last one), else None."""
        if self._columns is None:
            self._columns = np.ascontiguousarray(self.points.T)
        ids = self.index().padded[leaves].reshape(len(queries), -1)
        missing = ids < 0
        ids = np.where(missing, 0, ids)
        total = np.zeros(ids.shape, dtype=float)
        for j in self.permutation:
            column, value = self._columns[j][ids], queries[:, j, None]
            if self.overlap[j]:
                total += (column != value) * self.weights[j]
            else:
                total += np.abs((value - column) / self.ranges[j]) * self.weights[j]
        total[missing] = np.inf
        order = np.argsort(total, axis=1, kind="stable")
        ids = np.take_along_axis(ids, order, axis=1)
        total = np.take_along_axis(total, order, axis=1)
        width = ids.shape[-1]
        ends = np.zeros((n_levels + 1, len(queries)), dtype=np.int64)
        rows = np.arange(len(queries))
        for level in range(n_levels):
            first = total[rows, np.minimum(ends[level], width - 1)]
            ends[level + 1] = np.count_nonzero(total - first[:, None] < EPSILON, axis=1)
        last = total[rows, np.minimum(ends[n_levels - 1], width - 1)]
        limit = last + _RELATIVE_MARGIN * np.abs(last) + 4 * EPSILON
        proven = (ends[n_levels] > ends[n_levels - 1]) & (next_bounds > limit)
        return [_levels_from(ids[q], total[q], ends[:, q]) if proven[q] else None
                for q in range(len(queries))]

    def _levels_by_leaves(self, query: np.ndarray, leaves: np.ndarray, bounds: np.ndarray,
                          n_levels: int) -> list[Level]:
        """Visit leaves nearest box first until the next box is beyond the last level: no point
        left unvisited can then join or precede a level found (its distance exceeds the box's,
        up to rounding far below the margin)."""
        index = self.index()
        wanted = max(_FIRST_CANDIDATES, 4 * n_levels)
        taken, reach = 0, max(1, -(-wanted // max(1, len(self.points) // len(index))))
        ids = np.empty(0, dtype=np.int64)
        distances = np.empty(0, dtype=float)
        while True:
            reach = min(reach, len(leaves))
            new = index.members(leaves[taken:reach])
            ids = np.concatenate((ids, new))
            distances = np.concatenate(
                (distances, self.exact_distances(query, self.points[new])))
            taken = reach
            found = group_levels(ids, distances, n_levels)
            if taken == len(leaves):
                return found
            last = found[-1].distance
            limit = last + _RELATIVE_MARGIN * abs(last) + 4 * EPSILON
            if len(found) < n_levels:
                reach = 2 * taken
            elif bounds[taken] > limit:
                return found
            else:  # every leaf whose box is within reach of the last level
                reach = max(taken + 1, int(np.searchsorted(bounds, limit, side="right")))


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


def _levels_from(ids: np.ndarray, distances: np.ndarray, ends: np.ndarray) -> list[Level]:
    """Levels from points sorted by distance, level i being ``ends[i]:ends[i + 1]``."""
    levels = []
    for start, end in zip(ends[:-1].tolist(), ends[1:].tolist(), strict=True):
        members = np.argsort(ids[start:end], kind="stable")
        levels.append(Level(distance=float(distances[start]), points=ids[start:end][members],
                            distances=distances[start:end][members]))
    return levels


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
