"""A memory table read back from its checkpoint state goes on exactly as the original."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robota_teach.core.knn import MemoryTable

NAMES = ["a", "b", "c"]
VALUES = st.sampled_from([0.0, -0.0, 1.0, 2.5, 1e-9, 3.0, 7.25, 100.0])
ROWS = st.lists(st.tuples(st.lists(VALUES, min_size=3, max_size=3),
                          st.sampled_from(["forward", "turn_left", "GOAL"])),
                min_size=1, max_size=40)


@settings(max_examples=60, deadline=None)
@given(rows=ROWS, split=st.integers(0, 40), batch=st.booleans())
def test_a_restored_table_weighs_and_predicts_as_the_original(rows: list, split: int,
                                                              batch: bool) -> None:
    split = min(split, len(rows))
    whole = MemoryTable(NAMES)
    for features, label in rows:
        whole.add(features, label)
    part = MemoryTable(NAMES)
    for features, label in rows[:split]:
        part.add(features, label)
    restored = MemoryTable.from_state(json.loads(json.dumps(part.to_state())))
    rest = rows[split:]
    if batch and rest:
        restored.add_many([f for f, _ in rest], [label for _, label in rest])
    else:
        for features, label in rest:
            restored.add(features, label)
    assert restored.to_state() == whole.to_state()
    assert restored.feature_weights().tolist() == whole.feature_weights().tolist()
    probes = np.array([f for f, _ in rows] + [[0.5, 2.0, 50.0]])
    assert restored.predict(probes) == whole.predict(probes)


def test_rows_are_packed_exactly_and_the_older_list_form_still_reads() -> None:
    table = MemoryTable(NAMES, k=3)
    table.add_many([[0.1, 0.2, 0.30000000000000004], [1e300, -2.5, 0.0]], ["x", "y"])
    state = table.to_state()
    assert set(state["rows"]) == {"float64", "shape"} and state["rows"]["shape"] == [2, 3]
    older = {**state, "rows": [[0.1, 0.2, 0.30000000000000004], [1e300, -2.5, 0.0]]}
    assert MemoryTable.from_state(older) == table == MemoryTable.from_state(state)
