"""Benchmark: `evaluate --jobs 2` against `--jobs 1`, 50 trials (goal: speed-up >= 1.7 on 2 cores).

Teaches a lesson once into a temporary database, then evaluates it with 1 and with N jobs,
alternating, several times; prints the median wall time of each and their ratio, and checks that
the results are byte-identical. The first parallel call also starts the worker processes (loky
keeps them for the next calls); it is reported apart and left out of the median.
Run: python3 benchmarks/bench_evaluate_jobs.py [--lesson tidy-up] [--trials 50] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from robota_teach.app import khepera
from robota_teach.app.lessons import LESSON_DIR
from robota_teach.storage.store import EventStore


def timed(store: EventStore, session: str, trials: int, jobs: int) -> tuple[float, str]:
    start = time.perf_counter()
    result = khepera.evaluate(store, session, None, trials, 100, jobs=jobs)
    return time.perf_counter() - start, json.dumps(result, sort_keys=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lesson", default="tidy-up")
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, EventStore.open(str(Path(tmp) / "b.db")) as store:
        session = khepera.run_lesson(store, LESSON_DIR / f"khepera-{args.lesson}.toml", None,
                                     None)["session"]
        warm, reference = timed(store, session, args.trials, args.jobs)
        serial, parallel = [], []
        for _ in range(args.repeats):
            seconds, text = timed(store, session, args.trials, 1)
            serial.append(seconds)
            assert text == reference, "--jobs 1 and --jobs N differ"
            seconds, text = timed(store, session, args.trials, args.jobs)
            parallel.append(seconds)
            assert text == reference, "two parallel runs differ"
    one, many = statistics.median(serial), statistics.median(parallel)
    print(f"{args.lesson}, {args.trials} trials: --jobs 1 median {one:.2f} s, "
          f"--jobs {args.jobs} median {many:.2f} s (first call, starting the workers, "
          f"{warm:.2f} s)")
    print(f"speed-up {one / many:.2f}x (goal >= 1.7x on 2 cores); results byte-identical")
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"load average at the end {load} on {os.cpu_count()} cores (other work shares them)")


if __name__ == "__main__":
    main()
