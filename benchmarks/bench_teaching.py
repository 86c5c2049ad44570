"""Teaching by hand: the cost of one act must not grow with the session, and commands start fast.

Measured in one run, each against a baseline measured in the same run:

1. In process, one moulding step of a live session (``app.live``: the act simulated, its event
   appended, the memory folded) with 100 and with 10,000 events before it, the two sessions
   taking turns. Target: the 10k/100 ratio of the medians <= 1.2, and the median <= 2 ms.
2. As a whole process, one ``robota-teach mould`` on a 10,000-event session against the import
   floor ``python -c "import sqlalchemy, numpy"``. Target: <= 1.5x.
3. ``robota-teach --version`` against ``python -c pass``. Target: <= 4x.

Processes are started alternately with their baseline (so both see the same machine load),
with bytecode caching on (as in an installed package) after one warm-up run; the figures are
medians of wall-clock time, with CPU time (user + system) beside them.

Each step is one append. Part 1 runs twice: committed with SQLite's default
``synchronous = FULL``, whose wall-clock time includes the disk's fsync (on a busy shared disk
most of it), and with ``ROBOTA_TEACH_SQLITE_SYNC=normal``, which leaves the flush to the
operating system (an acknowledged act still survives a killed process). The CPU time beside
each is the step's own cost; ``--dir /dev/shm`` measures the step without the disk.

Usage: ``python benchmarks/bench_teaching.py [--steps 200] [--runs 15] [--dir DIR]``
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from robota_teach.app.database import open_store  # noqa: E402
from robota_teach.app.khepera import world_settings  # noqa: E402
from robota_teach.app.khepera_lessons import fresh_session  # noqa: E402
from robota_teach.app.live import KheperaLive  # noqa: E402
from robota_teach.app.live_session import create_session  # noqa: E402
from robota_teach.core.session import SessionStarted  # noqa: E402
from robota_teach.storage.store import EventStore  # noqa: E402

MOVES = ("forward", "turn_left", "backward", "turn_right")


def build(store: EventStore, name: str, events: int) -> None:
    """A Khepera session learning one task, with ``events`` events (moulds of primitives)."""
    teaching = fresh_session(name, 3, world_settings("empty"))
    teaching.start("task", "Roam")
    n = 0
    while len(teaching.new_events) < events - 1:
        teaching.mould(MOVES[n % len(MOVES)])
        n += 1
    started = SessionStarted(name, "khepera", 3, "teaching", None, teaching.settings)
    create_session(store, started, teaching.new_events, teaching.sim.to_state)


def in_process(tmp: Path, steps: int, sync: str) -> None:
    """One mould step of a live session with 100 and with 10,000 events before it, the two
    sessions taking turns step by step (so both see the same machine load)."""
    sizes = (100, 10_000)
    os.environ["ROBOTA_TEACH_SQLITE_SYNC"] = sync
    print(f"SQLite synchronous = {sync.upper()}:")
    with open_store(str(tmp / f"steps-{sync}.db")) as store:
        sessions = {}
        for events in sizes:
            build(store, f"s{events}", events)
            sessions[events] = KheperaLive.open(store, f"s{events}")
        walls: dict[int, list[float]] = {n: [] for n in sizes}
        cpus: dict[int, list[float]] = {n: [] for n in sizes}
        for step in range(-10, steps):  # the first ten are a warm-up
            for events, live in sessions.items():
                wall, cpu = time.perf_counter(), time.process_time()
                live.mould(MOVES[step % len(MOVES)])
                if step >= 0:
                    walls[events].append(time.perf_counter() - wall)
                    cpus[events].append(time.process_time() - cpu)
    medians = {n: (statistics.median(walls[n]), statistics.median(cpus[n])) for n in sizes}
    for events, (wall, cpu) in medians.items():
        print(f"  in process, one mould step after {events:>6} events: {wall * 1e3:.3f} ms "
              f"(CPU {cpu * 1e3:.3f} ms; medians of {steps})")
    (small, small_cpu), (large, large_cpu) = medians[100], medians[10_000]
    ratio = large / small
    print(f"    ratio 10,000 / 100: {ratio:.2f} ({verdict(ratio <= 1.2)} <= 1.2; CPU "
          f"{large_cpu / small_cpu:.2f}); median at 10,000: {large * 1e3:.3f} ms "
          f"({verdict(large <= 2e-3)} <= 2 ms; CPU {large_cpu * 1e3:.3f} ms)")


def run_process(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall-clock and CPU seconds of one run of ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def against(label: str, command: list[str], baseline: list[str], runs: int, target: float,
            env: dict[str, str]) -> None:
    run_process(command, env)  # warm-up: compiles the bytecode caches
    run_process(baseline, env)
    ours, base = [], []
    for _ in range(runs):
        ours.append(run_process(command, env))
        base.append(run_process(baseline, env))
    wall, cpu = (statistics.median(t[i] for t in ours) for i in (0, 1))
    base_wall, base_cpu = (statistics.median(t[i] for t in base) for i in (0, 1))
    ratio = wall / base_wall
    print(f"{label}: {wall * 1e3:.0f} ms against {base_wall * 1e3:.0f} ms (medians of {runs}): "
          f"{ratio:.2f}x ({verdict(ratio <= target)} <= {target:g}x); CPU {cpu * 1e3:.0f} ms "
          f"against {base_cpu * 1e3:.0f} ms: {cpu / base_cpu:.2f}x")


def verdict(ok: bool) -> str:
    return "meets" if ok else "MISSES"


def whole_process(tmp: Path, runs: int) -> None:
    db = str(tmp / "big.db")
    with open_store(db) as store:
        build(store, "big", 10_000)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    tool = str(Path(sys.executable).with_name("robota-teach"))
    python = sys.executable
    against("`robota-teach mould` on a 10,000-event session",
            [tool, "--db", db, "mould", "big", "turn_left"],
            [python, "-c", "import sqlalchemy, numpy"], runs, 1.5, env)
    against("`robota-teach --version`", [tool, "--version"], [python, "-c", "pass"], runs, 4.0,
            env)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--dir", default=None,
                        help="Where to put the databases (default: the system's temp folder); "
                             "a tmpfs such as /dev/shm takes the disk's fsync out of the step.")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        for sync in ("full", "normal"):
            in_process(Path(tmp), args.steps, sync)
        os.environ.pop("ROBOTA_TEACH_SQLITE_SYNC")  # the processes run with the default
        whole_process(Path(tmp), args.runs)


if __name__ == "__main__":
    main()
