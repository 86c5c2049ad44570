"""Agreement of MemoryTable with the real ``timbl -a0 -mN -w ig -k K`` (TiMBL 6.5).

Skipped where timbl is not installed (CI installs it). ``run_timbl`` is importable by other
tests that need the reference (``from tests.test_timbl_agreement import run_timbl``).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from robota_teach.core.knn import MemoryTable
from robota_teach.core.knn import _search as memory_search
from robota_teach.core.knn.c45 import format_c45

TIMBL = shutil.which("timbl")
pytestmark = [
    pytest.mark.timbl,
    pytest.mark.skipif(TIMBL is None, reason="the timbl binary is not installed"),
]
CLASSES = ["forward", "left", "right", "stop"]


def run_timbl(
    workdir: Path, rows: np.ndarray, labels: list[str], queries: np.ndarray, k: int
) -> tuple[list[str], list[float]]:
    """Classify queries with ``timbl -a0 -mN -w ig -k K``; return (predictions, IG weights)."""
    assert TIMBL is not None
    train, test = workdir / f"train_k{k}.c45", workdir / f"test_k{k}.c45"
    out, weights = workdir / f"out_k{k}.txt", workdir / f"weights_k{k}.txt"
    train.write_text(format_c45(rows, labels))
    test.write_text(format_c45(queries, ["?"] * len(queries)))
    command = [TIMBL, "-a0", "-mN", "-w", "ig", "-k", str(k)]
    command += ["-f", str(train), "-t", str(test), "-o", str(out), "-W", str(weights)]
    subprocess.run(command, check=True, capture_output=True, text=True)
    predictions = [line.rsplit(",", 1)[1].strip() for line in out.read_text().splitlines()]
    return predictions, read_weights(weights.read_text(), "ig")


def read_weights(text: str, section: str) -> list[float]:
    """The weights of one section (e.g. ``# ig``) of a timbl ``-W`` file (15 digits)."""
    values: list[float] = []
    inside = False
    for line in text.splitlines():
        if line.strip() == f"# {section}":
            inside = True
        elif inside and line.startswith("#") and values:
            break
        elif inside and line.strip() and not line.startswith("#"):
            values.append(float(line.split()[1]))
    return values


def generated_table(seed: int, n: int = 150) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Rows with grid features (many exact ties), continuous ones (more distinct values than
    bins), a constant feature, and duplicate rows with conflicting labels; plus queries that
    copy rows, fall inside the ranges, or lie outside them."""
    rng = np.random.default_rng(seed)
    grid = rng.integers(0, 5, n).astype(float)
    half = rng.integers(0, 3, n) * 0.5
    cont = rng.uniform(-1.0, 1.0, n).round(2)
    wide = rng.normal(0.0, 100.0, n)
    constant = np.full(n, 7.0)
    rows = np.column_stack([grid, cont, constant, half, wide])
    score = grid + 2.0 * cont + rng.normal(0.0, 0.8, n)
    labels = [CLASSES[int(np.clip(s, 0, 3.99))] for s in score]
    dupes = rng.choice(n, 20, replace=False)
    rows = np.vstack([rows, rows[dupes]])
    labels += [CLASSES[(CLASSES.index(labels[i]) + 1 + seed % 3) % 4] for i in dupes]
    inside = np.column_stack(
        [
            rng.integers(0, 5, 20).astype(float),
            rng.uniform(-1.0, 1.0, 20).round(1),
            np.full(20, 7.0),
            rng.integers(0, 3, 20) * 0.5,
            rng.normal(0.0, 100.0, 20).round(0),
        ]
    )
    outside = inside * np.array([2.0, 3.0, 1.0, 4.0, 5.0]) + np.array([-3.0, 0.5, 1.5, 1.0, 0.0])
    copies = rows[rng.choice(len(rows), 20, replace=False)]
    return rows, labels, np.vstack([copies, inside, outside])


@pytest.mark.parametrize("search", ["brute force", "leaf index"])
@pytest.mark.parametrize("seed", range(6))
def test_predictions_and_weights_agree_with_timbl(
    seed: int, search: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    if search == "leaf index":
        force_leaf_index(monkeypatch)
    rows, labels, queries = generated_table(seed)
    table = MemoryTable(["grid", "cont", "constant", "half", "wide"])
    table.add_many(rows, labels)
    ours_weights = table.feature_weights()
    assert ours_weights[2] == 0.0
    for k in range(1, 6):
        expected, timbl_weights = run_timbl(tmp_path, rows, labels, queries, k)
        assert len(expected) == len(queries)
        np.testing.assert_allclose(ours_weights, timbl_weights, rtol=0, atol=1e-9)
        assert table.predict(queries, k=k) == expected, f"seed {seed}, k={k}"


@pytest.mark.parametrize("seed", range(3))
def test_incrementally_built_table_agrees_with_timbl(seed: int, tmp_path: Path) -> None:
    rows, labels, queries = generated_table(100 + seed, n=60)
    table = MemoryTable([f"f{i}" for i in range(1, 6)], k=3)
    for row, label in zip(rows, labels, strict=True):
        table.add(row, label)
    expected, _ = run_timbl(tmp_path, rows, labels, queries, 3)
    assert table.predict(queries) == expected


def force_leaf_index(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every query batch through the leaf index, however small."""
    for name in ("BRUTE_FORCE_ROWS", "BRUTE_FORCE_SINGLE", "BRUTE_FORCE_CELLS"):
        monkeypatch.setattr(memory_search, name, 0)


@pytest.mark.parametrize("search", ["brute force", "leaf index"])
def test_large_table_agrees_by_either_search(
    search: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Big tables are searched through the leaf index; results must not change."""
    if search == "leaf index":
        force_leaf_index(monkeypatch)
    rng = np.random.default_rng(7)
    n = 3000
    rows = np.column_stack([rng.integers(0, 8, n), rng.uniform(0, 1, (n, 3)).round(2)])
    labels = [CLASSES[int(v)] for v in np.clip(rows[:, 0] / 2 + rng.normal(0, 0.5, n), 0, 3.9)]
    queries = np.column_stack([rng.integers(0, 8, 200), rng.uniform(-0.2, 1.2, (200, 3))])
    table = MemoryTable(["a", "b", "c", "d"])
    table.add_many(rows, labels)
    for k in (1, 3, 5):
        expected, _ = run_timbl(tmp_path, rows, labels, queries, k)
        assert table.predict(queries, k=k) == expected


CRAFTED = {
    # level 1 ties a/b, levels 1-2 tie b/c: the k-level winner (a, more frequent) stands
    "k-level tie stands": (
        [[1, 0], [1, 0], [2, 0], [2, 0], [2, 0]] + [[10, 1]] * 5 + [[9, 1]] * 10,
        ["a", "b", "b", "c", "c"] + ["a"] * 5 + ["c"] * 10,
        1,
    ),
    "k+1 re-vote": ([[1, 0], [1, 0], [2, 0], [9, 1]], ["a", "b", "b", "a"], 1),
    "table frequency": ([[1, 0], [1, 0], [2, 0], [2, 0], [9, 1]], ["b", "a", "a", "b", "a"], 1),
    "first seen": ([[1, 0], [1, 0], [2, 0], [2, 0], [9, 1], [9, 1]], list("baabcc"), 1),
    # |0.2 - 0.1| and |0.2 - 0.3| differ in the last bit: one level, so a tie, re-voted to a
    "epsilon level": ([[0.1, 0], [0.3, 0], [0.9, 0], [0.0, 1], [1.0, 1]], list("abacc"), 1),
    # from 0.3 the row at 0.2 is nearer by one ulp than the row at 0.4, in either row order
    "epsilon level, low row first": (
        [[0.2, 0], [0.4, 0], [0.9, 0], [0, 1], [1, 1]],
        list("abbcc"),
        1,
    ),
    "epsilon level, high row first": (
        [[0.4, 0], [0.2, 0], [0.9, 0], [0, 1], [1, 1]],
        list("babcc"),
        1,
    ),
    "one class only": ([[1, 0], [2, 1], [3, 0]], ["a", "a", "a"], 2),
    "fewer levels than k": ([[1, 0], [1, 0], [3, 1]], ["b", "a", "c"], 4),
    "tiny range uses overlap": ([[0, 1], [1e-20, 2], [0, 3], [1e-20, 4], [0, 5]], list("ababb"), 1),
}


@pytest.mark.parametrize("name", list(CRAFTED))
def test_crafted_tie_and_metric_cases_agree(name: str, tmp_path: Path) -> None:
    rows, labels, k = CRAFTED[name]
    matrix = np.asarray(rows, dtype=float)
    queries = np.array(
        [[0, 0], [0, 2], [5e-21, 1], [1, 0], [11, -1], [0.2, 0], [0.3, 0], [0.3, 0.5]]
    )
    table = MemoryTable(["x", "y"])
    table.add_many(matrix, labels)
    expected, weights = run_timbl(tmp_path, matrix, labels, queries, k)
    np.testing.assert_allclose(table.feature_weights(), weights, rtol=0, atol=1e-9)
    assert table.predict(queries, k=k) == expected


def random_table(seed: int) -> tuple[np.ndarray, list[str], np.ndarray]:
    """A random mix of column kinds, sizes and class counts, and queries near the rows."""
    rng = np.random.default_rng(seed)
    n, n_features = int(rng.integers(3, 120)), int(rng.integers(1, 7))
    columns = []
    for kind in rng.integers(0, 4, n_features):
        if kind == 0:
            columns.append(rng.integers(0, int(rng.integers(1, 6)), n).astype(float))
        elif kind == 1:
            columns.append(rng.uniform(-1, 1, n).round(int(rng.integers(1, 3))))
        elif kind == 2:
            columns.append(rng.choice([0.1, 0.2, 0.3, 0.7], n))
        else:
            columns.append(rng.normal(0, 10, n))
    rows = np.column_stack(columns)
    labels = [f"c{int(v)}" for v in rng.integers(0, int(rng.integers(1, 5)), n)]
    near = rows[rng.integers(0, n, 10)] * rng.choice([1, 0.5, 2], (10, n_features))
    near += rng.choice([0, 0.1, -0.1], (10, n_features))
    return rows, labels, np.vstack([rows[rng.integers(0, n, 10)], near])


@pytest.mark.parametrize("seed", range(1000, 1030))
def test_random_tables_agree(seed: int, tmp_path: Path) -> None:
    rows, labels, queries = random_table(seed)
    table = MemoryTable([f"f{i}" for i in range(1, rows.shape[1] + 1)])
    table.add_many(rows, labels)
    for k in range(1, 6):
        expected, weights = run_timbl(tmp_path, rows, labels, queries, k)
        np.testing.assert_allclose(table.feature_weights(), weights, rtol=0, atol=1e-9)
        assert table.predict(queries, k=k) == expected, f"k={k}"
