"""A k-d partition of a table's points into small leaves with bounding boxes, in numpy alone.

The points are scaled so that the Manhattan distance between two of them is a lower bound of
their TiMBL distance (each feature by ``w / range``; overlap features, and features of weight 0,
count 0). The partition splits the widest coordinate at its median until a leaf holds at most
``LEAF_SIZE`` points. For a query, the distance to a leaf's box bounds the distance to every
point in it from below, so leaves can be visited nearest box first and the search stops when
the next box is further than the levels already found (see ``_search``). No scikit-learn: its
import alone costs a whole process more than the search.
"""

from __future__ import annotations

import numpy as np

LEAF_SIZE = 64


class LeafIndex:
    """Leaves of scaled points: ``members(leaves)`` gives their point ids, ``bounds(q)`` the
    distance from each scaled query to each leaf's box."""

    def __init__(self, scaled: np.ndarray, leaf_size: int = LEAF_SIZE) -> None:
        order = np.arange(len(scaled), dtype=np.int64)
        starts: list[int] = []
        pending = [(0, len(scaled))]
        while pending:
            start, end = pending.pop()
            block = scaled[order[start:end]]
            spread = block.max(axis=0) - block.min(axis=0) if end > start else np.zeros(1)
            axis = int(np.argmax(spread))
            if end - start <= leaf_size or spread[axis] <= 0.0:  # equal boxes: cut in turn
                starts += range(start, end, leaf_size)
                continue
            middle = (end - start) // 2
            part = np.argpartition(block[:, axis], middle)
            order[start:end] = order[start:end][part]
            pending += [(start + middle, end), (start, start + middle)]
        self.starts = np.asarray(sorted(starts), dtype=np.int64)
        self.order = order
        leaf_points = scaled[order]
        self.low = np.minimum.reduceat(leaf_points, self.starts, axis=0)
        self.high = np.maximum.reduceat(leaf_points, self.starts, axis=0)
        self._low_columns = np.ascontiguousarray(self.low.T)
        self._high_columns = np.ascontiguousarray(self.high.T)
        ends = np.append(self.starts[1:], len(scaled))
        self._members = [order[s:e] for s, e in zip(self.starts.tolist(), ends.tolist(),
                                                     strict=True)]
        sizes = ends - self.starts
        self.padded = np.full((len(self.starts), int(sizes.max())), -1, dtype=np.int64)
        """(leaves, most points of a leaf): each leaf's point ids, padded with -1."""
        leaf_of = np.repeat(np.arange(len(sizes)), sizes)
        self.padded[leaf_of, np.arange(len(order)) - np.repeat(self.starts, sizes)] = order

    def __len__(self) -> int:
        return len(self.starts)

    def bounds(self, scaled_queries: np.ndarray) -> np.ndarray:
        """(queries, leaves): the Manhattan distance from each query to each leaf's box."""
        total = np.zeros((len(scaled_queries), len(self)), dtype=float)
        gap = np.empty_like(total)
        above = np.empty_like(total)
        for j in range(scaled_queries.shape[1]):
            column = scaled_queries[:, j, None]
            np.subtract(self._low_columns[j], column, out=gap)
            np.subtract(column, self._high_columns[j], out=above)
            np.maximum(gap, above, out=gap)
            np.maximum(gap, 0.0, out=gap)
            total += gap
        return total

    def members(self, leaves: np.ndarray) -> np.ndarray:
        """The point ids of the given leaves."""
        parts = [self._members[leaf] for leaf in leaves.tolist()]
        return parts[0] if len(parts) == 1 else np.concatenate(parts)
