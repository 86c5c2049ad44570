"""Benchmark: MemoryTable against ``timbl -a0 -mN -w ig -k 3`` on the same C4.5 files.

    python3 benchmarks/bench_knn.py [--quick]

For tables of 1k, 10k and 100k rows (``--quick``: 1k and 10k, fewer repeats) it classifies
1,000 states
  - in process (table built and index fitted beforehand; build time reported apart),
  - as a whole process (this script's ``--classify`` mode: read files, build, classify, write),
  - with timbl, timing its whole run and its own classification time ("Seconds taken"),
  - as the CLI a user runs: whole-process `robota-teach memory import` of the training file
    plus whole-process `robota-teach memory classify` of the test file,
prints medians over repeats and the ratios, and asserts that all of them give identical
predictions. Then it times single queries against a 10k-row table (median of 1,000), and one
whole-process `robota-teach memory query` on the 10k-row table against timbl on a one-line
test file. timbl runs once at 100k rows (it takes minutes there).
Targets: >= 20x faster than timbl's own classification time at 100k rows; single query <= 1 ms;
CLI import + classify faster than timbl's whole run at every size; CLI query within 1.5x of
timbl on one line.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robota_teach.core.knn import MemoryTable  # noqa: E402
from robota_teach.core.knn.c45 import format_c45, parse_c45  # noqa: E402

ACTIONS = ["forward", "backward", "turn_right", "turn_left", "raise_arm", "lower_arm"]
N_QUERIES = 1000
K = 3
TIMBL_REPEATS_100K = 1


def khepera_like(rng: np.random.Generator, n: int) -> tuple[np.ndarray, list[str]]:
    """Rows shaped like the Khepera state vector: continuous, small-integer and flag columns."""
    force = rng.uniform(0, 4000, n).round(1)
    angle = rng.uniform(-180, 180, n).round(0)
    light = rng.uniform(0, 500, n).round(1)
    light_angle = rng.uniform(-180, 180, n).round(0)
    bars = rng.integers(0, 3, n).astype(float)
    bar_size = rng.integers(0, 64, n).astype(float)
    bar_std = rng.uniform(0, 20, n).round(2)
    flags = rng.integers(0, 2, (n, 3)).astype(float)
    resistivity = rng.choice([0.0, 1.0, 250.0], n)
    X = np.column_stack(
        [force, angle, light, light_angle, bars, bar_size, bar_std, flags, resistivity]
    )
    score = (force > 2000) * 2 + (light < 200) + flags[:, 0] + rng.integers(0, 2, n)
    return X, [ACTIONS[int(s) % len(ACTIONS)] for s in score]


def median_time(run, repeats: int) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def run_timbl(workdir: Path) -> tuple[float, list[str]]:
    out = workdir / "timbl.out"
    command = ["timbl", "-a0", "-mN", "-w", "ig", "-k", str(K)]
    command += ["-f", str(workdir / "train.c45"), "-t", str(workdir / "test.c45"), "-o", str(out)]
    log = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    seconds = [line for line in log.splitlines() if line.startswith("Seconds taken")]
    own = float(seconds[0].split(":")[1].split()[0]) if seconds else float("nan")
    return own, [line.rsplit(",", 1)[1] for line in out.read_text().splitlines()]


def run_ours_process(workdir: Path) -> list[str]:
    out = workdir / "ours.out"
    files = [str(workdir / name) for name in ("train.c45", "test.c45")] + [str(out)]
    subprocess.run([sys.executable, __file__, "--classify", *files], check=True)
    return out.read_text().split()


def robota_teach_command() -> list[str]:
    """The CLI of the Python running this script (its venv need not be on PATH)."""
    script = Path(sys.executable).parent / "robota-teach"
    if script.is_file():
        return [str(script)]
    return [sys.executable, "-c", "from robota_teach.cli.main import app; app()"]


def run_cli_import_classify(workdir: Path) -> tuple[float, float, list[str]]:
    """Whole-process `memory import` then `memory classify`: (import s, classify s, labels)."""
    db = workdir / "cli.db"
    for stale in workdir.glob("cli.db*"):
        stale.unlink()
    cli = [*robota_teach_command(), "--db", str(db), "memory"]
    start = time.perf_counter()
    subprocess.run([*cli, "import", str(workdir / "train.c45"), "--session", "s",
                    "--competence", "T"], check=True, capture_output=True)
    imported = time.perf_counter()
    out = subprocess.run([*cli, "classify", "s", "T", "--input", str(workdir / "test.c45"),
                          "--k", str(K)], check=True, capture_output=True, text=True).stdout
    return imported - start, time.perf_counter() - imported, out.split()


def classify_files(train: str, test: str, out: str) -> None:
    """Whole-process mode: what a CLI-free caller would do with two C4.5 files."""
    names, X, labels = parse_c45(Path(train).read_text())
    _, queries, _ = parse_c45(Path(test).read_text(), allow_unknown_class=True)
    table = MemoryTable(names, k=K)
    table.add_many(X, labels)
    Path(out).write_text("\n".join(table.predict(queries)) + "\n")


def bench_size(
    rng: np.random.Generator, n: int, repeats: int, timbl_repeats: int
) -> dict[str, float]:
    X, labels = khepera_like(rng, n)
    queries, _ = khepera_like(rng, N_QUERIES)
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        (workdir / "train.c45").write_text(format_c45(X, labels))
        (workdir / "test.c45").write_text(format_c45(queries, ["?"] * N_QUERIES))
        build_start = time.perf_counter()
        table = MemoryTable([f"f{i}" for i in range(1, X.shape[1] + 1)], k=K)
        table.add_many(X, labels)
        first = table.predict(queries)  # fits weights and the index
        build = time.perf_counter() - build_start
        inproc, ours = median_time(lambda: table.predict(queries), repeats)
        process, ours_process = median_time(lambda: run_ours_process(workdir), repeats)
        timbl_own: list[float] = []

        def timbl_once() -> list[str]:
            own, predictions = run_timbl(workdir)
            timbl_own.append(own)
            return predictions

        timbl_whole, timbl_predictions = median_time(timbl_once, timbl_repeats)
        cli_runs = [run_cli_import_classify(workdir) for _ in range(repeats)]
    cli_labels = cli_runs[-1][2]
    assert ours == first == ours_process == timbl_predictions == cli_labels, \
        f"predictions differ at {n} rows"
    return {
        "rows": n,
        "build": build,
        "inproc": inproc,
        "process": process,
        "timbl_own": statistics.median(timbl_own),
        "timbl_whole": timbl_whole,
        "cli_import": statistics.median(r[0] for r in cli_runs),
        "cli_classify": statistics.median(r[1] for r in cli_runs),
        "cli_total": statistics.median(r[0] + r[1] for r in cli_runs),
    }


def bench_cli_query(rng: np.random.Generator, n: int = 10_000, repeats: int = 9
                    ) -> tuple[float, float]:
    """Whole-process `memory query` on an n-row table vs timbl on a one-line test file, run
    alternately (so a change in the machine's load falls on both alike); medians."""
    X, labels = khepera_like(rng, n)
    query, _ = khepera_like(rng, 1)
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        (workdir / "train.c45").write_text(format_c45(X, labels))
        (workdir / "test.c45").write_text(format_c45(query, ["?"]))
        db = workdir / "q.db"
        cli = [*robota_teach_command(), "--db", str(db), "memory"]
        subprocess.run([*cli, "import", str(workdir / "train.c45"), "--session", "s",
                        "--competence", "T"], check=True, capture_output=True)
        state = ",".join(f"f{i}={v!r}" for i, v in enumerate(query[0].tolist(), start=1))
        command = [*cli, "query", "s", "T", "--state", state, "--k", str(K), "--json"]
        ours_times, timbl_times = [], []
        for _ in range(repeats):
            seconds, out = median_time(lambda: subprocess.run(
                command, check=True, capture_output=True, text=True).stdout, 1)
            ours_times.append(seconds)
            seconds, timbl_labels = median_time(lambda: run_timbl(workdir)[1], 1)
            timbl_times.append(seconds)
        ours, timbl = statistics.median(ours_times), statistics.median(timbl_times)
    label = json.loads(str(out))["label"]
    assert [label] == timbl_labels, f"query label {label!r}, timbl {timbl_labels}"
    return ours, timbl


def bench_single_query(rng: np.random.Generator, n: int = 10_000) -> float:
    X, labels = khepera_like(rng, n)
    queries, _ = khepera_like(rng, N_QUERIES)
    table = MemoryTable([f"f{i}" for i in range(1, X.shape[1] + 1)], k=K)
    table.add_many(X, labels)
    table.predict(queries[:1])
    times = []
    for query in queries:
        start = time.perf_counter()
        table.predict([query])
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1k and 10k rows, fewer repeats")
    parser.add_argument("--classify", nargs=3, metavar=("TRAIN", "TEST", "OUT"))
    args = parser.parse_args()
    if args.classify:
        classify_files(*args.classify)
        return
    if shutil.which("timbl") is None:
        sys.exit("timbl is not installed: the baseline cannot be measured")
    rng = np.random.default_rng(2006)
    sizes, repeats = ((1_000, 10_000), 2) if args.quick else ((1_000, 10_000, 100_000), 3)
    print(
        f"classifying {N_QUERIES} states, k={K}, 11 features; medians of {repeats} runs"
        f" (timbl at 100k rows: {TIMBL_REPEATS_100K} run, it takes minutes)"
    )
    header = (
        f"{'rows':>7} {'build s':>8} {'ours s':>8} {'ours proc s':>11} {'timbl own s':>11}"
        f" {'timbl run s':>11} {'own/ours':>9} {'run/proc':>9}"
        f" {'cli import s':>12} {'cli classify s':>14} {'timbl/cli':>9}"
    )
    print(header)
    for n in sizes:
        r = bench_size(rng, n, repeats, TIMBL_REPEATS_100K if n >= 100_000 else repeats)
        print(
            f"{n:>7} {r['build']:>8.3f} {r['inproc']:>8.4f} {r['process']:>11.3f}"
            f" {r['timbl_own']:>11.3f} {r['timbl_whole']:>11.3f}"
            f" {r['timbl_own'] / r['inproc']:>8.1f}x {r['timbl_whole'] / r['process']:>8.1f}x"
            f" {r['cli_import']:>12.3f} {r['cli_classify']:>14.3f}"
            f" {r['timbl_whole'] / r['cli_total']:>8.2f}x"
        )
    print("predictions identical to timbl at every size (in process, script and CLI)")
    print("timbl/cli > 1 means `memory import` + `memory classify` beat timbl's whole run")
    ours_query, timbl_query = bench_cli_query(rng)
    print(f"whole-process `memory query` on 10000 rows: {ours_query:.3f} s median of 9, timbl "
          f"on a one-line test file {timbl_query:.3f} s (alternated): ratio "
          f"{ours_query / timbl_query:.2f} (target <= 1.5)")
    single = bench_single_query(rng)
    print(f"single query against 10000 rows: median {single * 1e3:.3f} ms (target <= 1 ms)")


if __name__ == "__main__":
    main()
