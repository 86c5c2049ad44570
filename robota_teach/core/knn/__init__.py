"""kNN memory tables with TiMBL's IB1 semantics (``timbl -a0 -mN -w ig -k K``).

The public face is :class:`MemoryTable`, with :func:`k_for_size` (the default k rule) and
``MAX_K``; :mod:`robota_teach.core.knn.c45` reads and writes TiMBL's C4.5 files and
:mod:`robota_teach.core.knn.events` holds the imported-table event. The modules with a leading
underscore are internal: information-gain statistics and the distance-level search.
"""

from robota_teach.core.knn._table import (
    MAX_K,
    Explanation,
    MemoryTable,
    Neighbour,
    k_for_size,
)

__all__ = ["MAX_K", "Explanation", "MemoryTable", "Neighbour", "k_for_size"]
