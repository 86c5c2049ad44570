"""`memory classify` on an imported C4.5 table agrees with `timbl -a0 -mN -w ig`, k = 1..5."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import cli

pytestmark = pytest.mark.timbl


def write_table(path: Path, rng: np.random.Generator, rows: int, with_class: bool) -> None:
    lines = []
    for _ in range(rows):
        values = [rng.integers(0, 6), rng.integers(0, 3), round(float(rng.normal(0, 2)), 2),
                  rng.integers(0, 2), 7]  # a constant column too
        label = ["forward", "turn_left", "backward"][int(values[0] + values[1]) % 3]
        if rng.random() < 0.15:
            label = "close_gripper"  # noise: duplicates with conflicting labels
        lines.append(",".join(str(v) for v in values) + "," + (label if with_class else "?"))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def timbl_predictions(train: Path, test: Path, k: int, out: Path) -> list[str]:
    subprocess.run(["timbl", "-a0", "-mN", "-w", "ig", "-k", str(k), "-f", str(train),
                    "-t", str(test), "-o", str(out)], check=True, capture_output=True)
    return [line.rsplit(",", 1)[1].strip() for line in out.read_text().splitlines() if line]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_classify_agrees_with_timbl(tmp_path: Path, seed: int) -> None:
    if shutil.which("timbl") is None:
        pytest.skip("timbl is not installed (Debian package timbl); TiMBL agreement not checked")
    rng = np.random.default_rng(seed)
    train, test, db = tmp_path / "train.data", tmp_path / "test.data", tmp_path / "t.db"
    write_table(train, rng, 120, with_class=True)
    write_table(test, rng, 60, with_class=False)
    result = cli(db, "memory", "import", str(train), "--format", "c45", "--session", "imp",
                 "--competence", "Table")
    assert result.exit_code == 0, result.stderr
    for k in range(1, 6):
        ours = cli(db, "memory", "classify", "imp", "Table", "--input", str(test), "--k", str(k))
        assert ours.exit_code == 0, ours.stderr
        expected = timbl_predictions(train, test, k, tmp_path / f"out{k}")
        assert ours.stdout.split() == expected, f"k={k}"


def test_export_writes_names_that_import_reads_back(tmp_path: Path) -> None:
    rng = np.random.default_rng(4)
    train, db, exported = tmp_path / "train.data", tmp_path / "t.db", tmp_path / "out.data"
    write_table(train, rng, 30, with_class=True)
    cli(db, "memory", "import", str(train), "--session", "imp", "--competence", "Table")
    assert cli(db, "memory", "export", "imp", "Table", "--format", "c45", "-o",
               str(exported)).exit_code == 0
    assert exported.with_suffix(".names").exists()
    cli(db, "memory", "import", str(exported), "--session", "again", "--competence", "Table")
    import json

    diff = json.loads(cli(db, "memory", "diff", "imp", "again", "Table", "--json").stdout)
    assert diff["competences"]["Table"]["rows_added"] == []
    assert diff["competences"]["Table"]["rows_removed"] == []
    bad = tmp_path / "bad.data"
    bad.write_text("1,2,x\n1,oops,y\n", encoding="utf-8")
    result = cli(db, "memory", "import", str(bad), "--session", "imp", "--competence", "Other")
    assert result.exit_code == 1 and "line 2" in result.stderr
