"""Unit tests of MemoryTable: weights, levels, ties, the k rule, state and incremental building."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from robota_teach.core.errors import ValidationError
from robota_teach.core.knn import MAX_K, MemoryTable, k_for_size
from robota_teach.core.knn import _search as memory_search


def table_of(rows: list[list[float]], labels: list[str], k: int | None = None) -> MemoryTable:
    table = MemoryTable([f"f{i}" for i in range(1, len(rows[0]) + 1)], k=k)
    table.add_many(rows, labels)
    return table


def entropy(*probabilities: float) -> float:
    return -sum(p * math.log2(p) for p in probabilities if p > 0)


# ------------------------------------------------------------------ weights
def test_constant_feature_weighs_zero_and_adds_nothing_to_distances() -> None:
    table = table_of([[0, 5], [1, 5], [2, 5], [3, 5]], ["a", "a", "b", "b"])
    weights = table.feature_weights()
    assert weights[1] == 0.0
    assert weights[0] == pytest.approx(1.0)
    near = table.neighbours([0, 999], k=1)
    assert [(n.index, n.distance) for n in near] == [(0, 0.0)]


def test_separating_feature_gains_the_class_entropy() -> None:
    table = table_of([[0], [0], [1], [1], [1]], ["a", "a", "b", "b", "b"])
    assert table.feature_weights()[0] == pytest.approx(entropy(0.4, 0.6), abs=1e-12)


def test_extra_distinct_values_go_to_the_first_bins() -> None:
    """21 distinct values in 20 bins: the first bin holds 0 and 1, so it mixes a and b."""
    rows = [[float(v)] for v in range(21)]
    labels = ["a"] + ["b"] * 20
    expected = entropy(1 / 21, 20 / 21) - (2 / 21) * 1.0
    assert table_of(rows, labels).feature_weights()[0] == pytest.approx(expected, abs=1e-12)


def test_weights_follow_incremental_adds() -> None:
    table = table_of([[0], [1]], ["a", "a"])
    assert table.feature_weights()[0] == 0.0
    table.add([2], "b")
    assert table.feature_weights()[0] > 0.0


# ------------------------------------------------------------------ levels and votes
def test_k_counts_distance_levels_not_rows() -> None:
    table = table_of([[1], [-1], [1], [3]], ["a", "b", "b", "c"])
    first = table.neighbours([0], k=1)
    assert [(n.index, n.level) for n in first] == [(0, 1), (1, 1), (2, 1)]
    assert len({n.distance for n in first}) == 1
    second = table.neighbours([0], k=2)
    assert [(n.index, n.level) for n in second] == [(0, 1), (1, 1), (2, 1), (3, 2)]
    assert table.predict([[0]], k=1) == ["b"]


def test_duplicate_rows_with_conflicting_labels_vote_together() -> None:
    table = table_of([[1, 1], [1, 1], [1, 1], [5, 5]], ["go", "stop", "stop", "go"])
    assert table.predict([[1, 1]], k=1) == ["stop"]
    assert [n.index for n in table.neighbours([1, 1], k=1)] == [0, 1, 2]


def test_tie_is_revoted_over_one_more_level() -> None:
    rows = [[1, 0], [1, 0], [2, 0], [9, 1]]
    table = table_of(rows, ["a", "b", "b", "a"])
    explanation = table.explain([0, 0], k=1)
    assert explanation.label == "b"
    assert explanation.tie_break == "k+1 levels"
    assert explanation.votes == {"a": 1, "b": 2}
    assert len(explanation.levels) == 2


def test_unresolved_tie_goes_to_the_class_most_frequent_in_the_table() -> None:
    rows = [[1, 0], [1, 0], [2, 0], [2, 0], [9, 1]]
    table = table_of(rows, ["b", "a", "a", "b", "a"])
    explanation = table.explain([0, 0], k=1)
    assert (explanation.label, explanation.tie_break) == ("a", "table frequency")


def test_tie_of_equally_frequent_classes_goes_to_the_first_seen() -> None:
    rows = [[1, 0], [1, 0], [2, 0], [2, 0], [9, 1], [9, 1]]
    for labels, first in ((list("baabcc"), "b"), (list("abbacc"), "a")):
        explanation = table_of(rows, labels).explain([0, 0], k=1)
        assert (explanation.label, explanation.tie_break) == (first, "first seen")


def test_k_level_winner_stands_when_the_wider_vote_ties_other_classes() -> None:
    """Levels 1..2 tie b and c, but TiMBL keeps the level-1 tie break between a and b."""
    rows = [[1, 0], [1, 0], [2, 0], [2, 0], [2, 0]] + [[10, 1]] * 5 + [[9, 1]] * 10
    labels = ["a", "b", "b", "c", "c"] + ["a"] * 5 + ["c"] * 10
    assert table_of(rows, labels).predict([[0, 0]], k=1) == ["a"]


def test_distances_within_machine_epsilon_are_one_level() -> None:
    table = table_of([[0.1], [0.3], [0.9]], ["a", "b", "a"])
    level = table.neighbours([0.2], k=1)
    assert [n.index for n in level] == [0, 1]
    assert level[0].distance != level[1].distance


def test_explain_contributions_add_up_to_the_distance() -> None:
    table = table_of([[0, 0, 1], [4, 2, 1], [2, 1, 0], [3, 3, 0]], ["a", "b", "a", "b"])
    explanation = table.explain([1, 1, 1], k=2)
    assert explanation.k == 2
    assert set(explanation.weights) == {"f1", "f2", "f3"}
    for level in explanation.levels:
        for row in level.rows:
            assert sum(row.contributions) == pytest.approx(row.distance, rel=1e-12)
            assert row.distance == pytest.approx(level.distance, abs=1e-15)
    json.dumps(explanation.to_dict())


# ------------------------------------------------------------------ the k rule
def test_k_rule_grows_from_one_to_five() -> None:
    sizes = [0, 29, 30, 99, 100, 299, 300, 999, 1000, 10**6]
    assert [k_for_size(n) for n in sizes] == [1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
    assert MAX_K == 5


def test_explicit_k_overrides_the_rule() -> None:
    rows = [[float(i)] for i in range(40)]
    labels = ["a" if i % 3 else "b" for i in range(40)]
    assert table_of(rows, labels).effective_k() == 2
    assert table_of(rows, labels, k=4).effective_k() == 4
    table = table_of(rows, labels, k=4)
    assert table.explain([3.2], k=1).k == 1
    assert table.explain([3.2]).k == 4


# ------------------------------------------------------------------ state and building
def test_state_round_trip_is_exact_and_json_able() -> None:
    rng = np.random.default_rng(3)
    rows = rng.uniform(-2, 2, (50, 3))
    labels = [str(v) for v in rng.choice(["x", "y", "z"], 50)]
    table = MemoryTable(["a", "b", "c"], k=2)
    table.add_many(rows, labels)
    state = json.loads(json.dumps(table.to_state()))
    copy = MemoryTable.from_state(state)
    assert copy == table
    assert copy.to_state() == table.to_state()
    queries = rng.uniform(-3, 3, (20, 3))
    assert copy.predict(queries) == table.predict(queries)
    assert np.array_equal(copy.feature_weights(), table.feature_weights())


def test_incremental_adds_equal_a_batch_build() -> None:
    rng = np.random.default_rng(11)
    rows = rng.integers(0, 4, (80, 3)).astype(float)
    labels = [str(v) for v in rng.choice(["l", "r", "f"], 80)]
    batch = table_of(rows.tolist(), labels)
    step = MemoryTable(["f1", "f2", "f3"])
    for row, label in zip(rows.tolist(), labels, strict=True):
        step.add(row, label)
        step.feature_weights()  # interleave queries with adds
    assert step == batch
    assert np.array_equal(step.feature_weights(), batch.feature_weights())
    assert step.labels == batch.labels == list(dict.fromkeys(labels))
    queries = rng.uniform(-1, 5, (30, 3))
    assert step.predict(queries) == batch.predict(queries)


def test_rows_come_back_in_insertion_order() -> None:
    table = table_of([[2, 1], [0, 0]], ["b", "a"])
    table.add([-0.0, 3.5], "b")
    assert table.rows() == [((2.0, 1.0), "b"), ((0.0, 0.0), "a"), ((0.0, 3.5), "b")]
    assert table.labels == ["b", "a"]
    assert len(table) == 3


def test_tables_with_different_order_are_not_equal() -> None:
    assert table_of([[1], [2]], ["a", "b"]) != table_of([[2], [1]], ["b", "a"])


def test_leaf_index_gives_the_same_answers_as_brute_force(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    rng = np.random.default_rng(5)
    n = 3000
    rows = np.column_stack([rng.integers(0, 6, n), rng.uniform(0, 1, (n, 2)).round(2)])
    labels = [
        ["a", "b", "c"][int(v)] for v in np.clip(rows[:, 0] / 2 + rng.normal(0, 0.4, n), 0, 2)
    ]
    queries = np.column_stack([rng.integers(0, 6, 300), rng.uniform(-0.1, 1.1, (300, 2))])
    table = MemoryTable(["a", "b", "c"])
    table.add_many(rows, labels)
    for name in ("BRUTE_FORCE_ROWS", "BRUTE_FORCE_SINGLE", "BRUTE_FORCE_CELLS"):
        monkeypatch.setattr(memory_search, name, 0)
    via_index = {k: table.predict(queries, k=k) for k in (1, 2, 5)}
    for name in ("BRUTE_FORCE_ROWS", "BRUTE_FORCE_SINGLE", "BRUTE_FORCE_CELLS"):
        monkeypatch.setattr(memory_search, name, 10**9)
    for k, expected in via_index.items():
        assert table.predict(queries, k=k) == expected


@pytest.mark.parametrize("seed", range(4))
def test_leaf_index_finds_the_same_levels_as_brute_force(seed: int) -> None:
    """Levels (points, distances, bits) equal: ties on a grid, a constant column, an overlap
    column (range below DBL_EPSILON), continuous values, and queries beyond the table."""
    rng = np.random.default_rng(seed)
    n = 2500
    rows = np.column_stack([rng.integers(0, 5, n), rng.uniform(0, 1, n).round(1), np.full(n, 3.0),
                            np.where(rng.random(n) < 0.5, 0.0, 1e-20), rng.normal(0, 50, n)])
    labels = [["a", "b", "c"][int(v)] for v in rng.integers(0, 3, n)]
    table = MemoryTable(["grid", "tenths", "constant", "overlap", "wide"])
    table.add_many(rows, labels)
    snapshot = table._fitted()
    queries = np.vstack([rows[rng.choice(n, 60)],
                         rows[rng.choice(n, 60)] * rng.uniform(0.5, 2.0, (60, 5)) + 1.0])
    for n_levels in (1, 4, 6):
        indexed = snapshot._indexed_levels(queries, n_levels)
        brute = snapshot._brute_levels(queries, n_levels)
        assert [[(lv.distance, lv.points.tolist(), lv.distances.tolist()) for lv in found]
                for found in indexed] == \
            [[(lv.distance, lv.points.tolist(), lv.distances.tolist()) for lv in found]
             for found in brute]


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda t: t.add([1.0], "a"), "expected rows of 2 features"),
        (lambda t: t.add([1.0, float("nan")], "a"), "finite"),
        (lambda t: t.add([1.0, 2.0], ""), "label"),
        (lambda t: t.add_many([[1, 2], [3, 4]], ["a"]), "2 rows but 1 labels"),
        (lambda t: t.predict([[1, 2]]), "empty"),
        (lambda t: t.neighbours([1, 2], k=0), "k must be a positive integer"),
    ],
)
def test_bad_input_raises_validation_errors(call, message: str) -> None:
    table = MemoryTable(["x", "y"])
    with pytest.raises(ValidationError, match=message):
        call(table)
    assert len(table) == 0


def test_a_failed_add_many_leaves_the_table_unchanged() -> None:
    table = table_of([[1, 2]], ["a"])
    with pytest.raises(ValidationError):
        table.add_many([[3, 4], [5, float("inf")]], ["b", "c"])
    assert table.rows() == [((1.0, 2.0), "a")]
    assert table.labels == ["a"]


def test_feature_names_are_checked() -> None:
    with pytest.raises(ValidationError, match="duplicate"):
        MemoryTable(["a", "a"])
    with pytest.raises(ValidationError):
        MemoryTable([])


def test_piles_of_identical_states_are_all_neighbours() -> None:
    rng = np.random.default_rng(9)
    states = rng.integers(0, 2, (3000, 4)).astype(float)
    labels = [["l", "r"][int(v)] for v in (states[:, 0] + rng.integers(0, 2, 3000)) % 2]
    table = MemoryTable(["a", "b", "c", "d"])
    table.add_many(states, labels)
    query = [1.0, 0.0, 1.0, 1.0]
    same = np.flatnonzero((states == query).all(axis=1))
    level = table.neighbours(query, k=1)
    assert [n.index for n in level] == same.tolist()
    votes = {label: sum(labels[i] == label for i in same) for label in ("l", "r")}
    explanation = table.explain(query, k=1)
    assert explanation.votes == {key: value for key, value in votes.items() if value}
