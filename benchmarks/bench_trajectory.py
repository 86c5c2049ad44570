"""What storing trajectories costs `evaluate`: with and without --keep, side by side.

Teaches the scared-of-light lesson once, then alternates `evaluate` (nothing stored) and
`evaluate --keep` (every trial stored as a run session with its trajectory chunks) on the same
session, trials and seed, and prints the median wall time of each and their ratio (goal: at
most 1.20). Also prints the median time to store one chunked trial against one event per step
(the old RunStepped layout), to show why trajectories are chunked.

    python benchmarks/bench_trajectory.py [--trials 20] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from robota_teach.app import khepera
from robota_teach.app.database import open_store
from robota_teach.app.lessons import find_lesson
from robota_teach.core.events import NewEvent
from robota_teach.core.khepera.events import RunStepped
from robota_teach.core.trajectory import Trajectory, TrajectoryRecorded


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        store = open_store(str(Path(tmp) / "bench.db"))
        khepera.run_lesson(store, find_lesson("scared-of-light").path, "s", None)
        plain: list[float] = []
        kept: list[float] = []
        for _ in range(args.repeat):
            for keep, times in ((False, plain), (True, kept)):
                start = time.perf_counter()
                khepera.evaluate(store, "s", None, args.trials, 0, keep=keep)
                times.append(time.perf_counter() - start)
        a, b = statistics.median(plain), statistics.median(kept)
        print(f"evaluate, {args.trials} trials: {a:.3f} s plain, {b:.3f} s with --keep "
              f"(medians of {args.repeat}); ratio {b / a:.3f} (goal <= 1.20)")
        run = next(s.name for s in store.list_sessions(kind="run"))
        trajectory = Trajectory.from_events(store.read_stream(run))
        chunked: list[float] = []
        per_step: list[float] = []
        for n in range(args.repeat):
            for layout, times in (("chunks", chunked), ("steps", per_step)):
                events = trajectory.events() if layout == "chunks" else [
                    NewEvent(RunStepped(i, s, c, k), i) for i, (s, c, k) in enumerate(
                        zip(trajectory.states, trajectory.chains, trajectory.collided,
                            strict=True))]
                start = time.perf_counter()
                store.create_session(f"{layout}{n}", "khepera", 0, kind="run",
                                     first_events=events)
                times.append(time.perf_counter() - start)
        chunks = sum(isinstance(e.event, TrajectoryRecorded) for e in trajectory.events())
        print(f"storing one {len(trajectory)}-step trial: {statistics.median(chunked) * 1e3:.1f}"
              f" ms as {chunks} chunk(s), {statistics.median(per_step) * 1e3:.1f} ms as one "
              f"event per step")
        store.close()


if __name__ == "__main__":
    main()
