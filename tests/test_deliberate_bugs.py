"""Fast tests aimed at bugs that once survived the whole suite.

- ``replay --verify`` must compare ticks: a stored event whose tick alone was changed diverges.
- C4.5 fields are stripped of surrounding spaces, as TiMBL reads them: ``1,2, left`` is class
  ``left`` with features 1 and 2 (checked against TiMBL itself when it is installed).
"""

from __future__ import annotations

import shutil
import sqlite3
import subprocess
from pathlib import Path

import numpy as np
import pytest

from robota_teach.core.knn.c45 import parse_c45, parse_names
from tests.bad_inputs import assert_ok, run_cli


@pytest.fixture
def taught(tmp_path: Path) -> Path:
    db = tmp_path / "t.db"
    for args in (["session", "new", "k", "--robot", "khepera", "--world", "empty"],
                 ["learn", "k", "start", "--level", "task", "--label", "Go"],
                 ["mould", "k", "forward", "--times", "2"], ["goal", "k"],
                 ["learn", "k", "stop"]):
        assert_ok(db, *args)
    return db


def test_replay_verify_reports_a_changed_tick_alone(taught: Path) -> None:
    assert_ok(taught, "replay", "k", "--verify")
    with sqlite3.connect(taught) as conn:
        position, tick = conn.execute(
            "SELECT position, tick FROM rt_events WHERE stream = 'k' AND "
            "event_type = 'PrimitiveMoulded' ORDER BY position LIMIT 1").fetchone()
        conn.execute("UPDATE rt_events SET tick = ? WHERE position = ?", (tick + 1, position))
    conn.close()
    result = run_cli(taught, "replay", "k", "--verify")
    assert result.exit_code == 1
    assert f"position {position} (PrimitiveMoulded, version 3): field 'tick': stored " \
           f"{tick + 1}, regenerated {tick}" in result.stderr, result.stderr


PADDED = " 1 , 2 , left\n3,4,right \n\t5,\t6,\tleft\n"


def test_c45_fields_are_stripped_as_timbl_reads_them() -> None:
    names, X, labels = parse_c45(PADDED)
    assert labels == ["left", "right", "left"]
    assert X.tolist() == [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]] and names == ["f1", "f2"]
    classes, features = parse_names(" left ,  right .\n\n a : continuous.\n b: continuous .\n")
    assert classes == ["left", "right"] and features == ["a", "b"]


def test_a_padded_c45_file_imports_and_classifies_with_stripped_labels(tmp_path: Path) -> None:
    data, queries = tmp_path / "pad.c45", tmp_path / "q.c45"
    data.write_text(PADDED, encoding="utf-8")
    queries.write_text("1,2, ?\n3.1,4,?\n", encoding="utf-8")
    db = tmp_path / "c.db"
    assert_ok(db, "memory", "import", str(data), "--session", "t", "--competence", "T")
    shown = assert_ok(db, "memory", "show", "t", "T", "--json").stdout
    assert '"label": " left"' not in shown and shown.count('"label": "left"') == 2
    result = assert_ok(db, "memory", "classify", "t", "T", "--input", str(queries))
    assert result.stdout.split() == ["left", "right"]


@pytest.mark.timbl
def test_padded_c45_classification_agrees_with_timbl(tmp_path: Path) -> None:
    if shutil.which("timbl") is None:
        pytest.skip("timbl not installed: set up TiMBL to run the agreement tests")
    rng = np.random.default_rng(5)
    rows = rng.integers(0, 9, size=(60, 3))
    labels = [["left", "right", "stay"][int(r.sum()) % 3] for r in rows]
    train = "".join(f" {a} ,{b} , {c},  {lab} \n" for (a, b, c), lab in zip(rows, labels,
                                                                            strict=True))
    tests = rng.integers(0, 9, size=(25, 3))
    test = "".join(f"{a}, {b},{c} , ?\n" for a, b, c in tests)
    (tmp_path / "train.c45").write_text(train)
    (tmp_path / "test.c45").write_text(test)
    out = tmp_path / "timbl.out"
    subprocess.run(["timbl", "-F", "C4.5", "-a0", "-mN", "-w", "ig", "-k", "1", "-f",
                    str(tmp_path / "train.c45"), "-t", str(tmp_path / "test.c45"), "-o",
                    str(out)], check=True, capture_output=True)
    timbl_labels = [line.rsplit(",", 1)[1] for line in out.read_text().splitlines()]
    db = tmp_path / "c.db"
    assert_ok(db, "memory", "import", str(tmp_path / "train.c45"), "--session", "t",
              "--competence", "T")
    ours = assert_ok(db, "memory", "classify", "t", "T", "--input", str(tmp_path / "test.c45"),
                     "--k", "1").stdout.splitlines()
    assert ours == timbl_labels
    assert set(timbl_labels) <= {"left", "right", "stay"}
