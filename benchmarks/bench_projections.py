"""Incremental projections: the cost of one moulding step must not grow with the log.

Builds Khepera sessions whose memory (one behaviour's kNN table) already holds 1k, 10k and 100k
moulded rows, all through the live projection, then times appending one more moulding step
(the append, the fold into the table and the tracked position, in one transaction). Prints the
median per size and the ratio of 100k to 1k (target <= 1.5). Then asks for the memory at an
early position of the 100k-event session, in process and as a whole ``robota-teach memory show
--at`` process (target <= 1 s).

Usage: ``python benchmarks/bench_projections.py [--sizes 1000 10000 100000] [--steps 200]``
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from robota_teach.app.database import open_store, projections_of  # noqa: E402
from robota_teach.core.events import NewEvent  # noqa: E402
from robota_teach.core.khepera.events import LearningStarted, PrimitiveMoulded  # noqa: E402
from robota_teach.sim.khepera import PRIMITIVES  # noqa: E402
from robota_teach.storage.store import EventStore  # noqa: E402

BATCH = 2_000


def robota_teach_command() -> list[str]:
    """The CLI of the Python running this script (its venv need not be on PATH)."""
    script = Path(sys.executable).parent / "robota-teach"
    if script.is_file():
        return [str(script)]
    return [sys.executable, "-c", "from robota_teach.cli.main import app; app()"]


def moulds(rng: np.random.Generator, count: int) -> list[NewEvent]:
    states = np.round(rng.uniform(0, 1000, size=(count, 11)), 1)
    actions = rng.integers(0, len(PRIMITIVES), size=count)
    return [NewEvent(PrimitiveMoulded(PRIMITIVES[a], False, tuple(s)), n)
            for n, (s, a) in enumerate(zip(states.tolist(), actions, strict=True))]


def build(store: EventStore, name: str, rows: int, rng: np.random.Generator) -> None:
    store.create_session(name, "khepera", 1, settings={"world": None},
                         first_events=[LearningStarted("behaviour", "Roam")])
    for start in range(0, rows, BATCH):
        store.append(name, moulds(rng, min(BATCH, rows - start)), store.stream_version(name))


def time_steps(store: EventStore, name: str, steps: int, rng: np.random.Generator) -> float:
    times = []
    for event in moulds(rng, steps):
        version = store.stream_version(name)
        start = time.perf_counter()
        store.append(name, [event], version)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    with tempfile.TemporaryDirectory() as tmp:
        db = str(Path(tmp) / "bench.db")
        medians = {}
        with open_store(db) as store:
            for size in args.sizes:
                name = f"s{size}"
                started = time.perf_counter()
                build(store, name, size, rng)
                built = time.perf_counter() - started
                medians[size] = time_steps(store, name, args.steps, rng)
                print(f"{size:>7} events before: one moulding step {medians[size] * 1e3:.3f} ms "
                      f"(median of {args.steps}); session built in {built:.1f} s")
            small, large = min(args.sizes), max(args.sizes)
            ratio = medians[large] / medians[small]
            verdict = "meets" if ratio <= 1.5 else "MISSES"
            print(f"ratio {large} / {small}: {ratio:.2f} ({verdict} the 1.5 target)")
            early = store.read_stream(f"s{large}")[500].position
            times = []
            for _ in range(5):
                start = time.perf_counter()
                state, _ = projections_of(store).state_at(f"s{large}", early)
                times.append(time.perf_counter() - start)
            size = len(state.tables()["Roam"])
            print(f"memory at position {early} of the {large}-event session, in process: "
                  f"{statistics.median(times) * 1e3:.1f} ms median ({size} rows)")
        command = [*robota_teach_command(), "--db", db, "memory", "show", f"s{large}", "Roam",
                   "--at", str(early), "--json"]
        times = []
        for _ in range(3):
            start = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True)
            times.append(time.perf_counter() - start)
        whole = statistics.median(times)
        verdict = "meets" if whole <= 1.0 else "MISSES"
        print(f"`robota-teach memory show --at {early}` as a whole process: {whole:.2f} s median "
              f"({verdict} the 1 s target)")


if __name__ == "__main__":
    main()
