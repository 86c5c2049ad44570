"""Export speed and memory: a 10k- and a 100k-event session to every format.

The sessions are synthetic Khepera teaching sessions (moulding episodes of 50 steps with random
states and poses, appended straight to the store: export reads events and never re-simulates
them), plus one recorded run of 100k steps (trajectory chunks). Each export runs in a fresh
process, so its peak memory (resident set growth over the process before the export, and the
Python heap peak by tracemalloc) is its own. The libraries a format needs (pyarrow, mcap, and
pandas, which pyarrow imports on first use when it is installed) are imported before the clock
starts, and their one-time import is printed apart: it does not grow with the session.

Prints steps/s by CPU time (user + system, every thread of the process: what the export costs,
however loaded the machine) and by wall-clock time, medians of --repeat runs, then peak memory
and the 100k/10k memory ratio per format; goals: Parquet >= 200k steps/s, ratio <= 1.5.

    python benchmarks/bench_export.py [--repeat 3] [--sizes 10000,100000] [--formats parquet,csv]
"""

from __future__ import annotations

import argparse
import importlib
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.core.events import NewEvent
from robota_teach.core.khepera.events import LearningStarted, LearningStopped, PrimitiveMoulded
from robota_teach.core.trajectory import Trajectory
from robota_teach.storage.store import EventStore

FORMATS = ("jsonl", "parquet", "csv", "mcap", "lerobot")
PRIMS = ("forward", "backward", "turn_left", "turn_right")


def build_teaching(store: EventStore, name: str, events: int) -> int:
    """A session of ``events`` events: episodes of 50 moulds between learn start and stop."""
    rng = np.random.default_rng(0)
    store.create_session(name, "khepera", 0, settings={"world": {}})
    made, batch, steps = 1, [], 0
    while made < events:
        batch.append(NewEvent(LearningStarted("behaviour", "Wander"), steps))
        for _ in range(min(50, events - made - 2)):
            state = tuple(float(v) for v in rng.random(11))
            x, y, heading = (float(v) for v in rng.random(3) * (90.0, 90.0, 6.28))
            batch.append(NewEvent(PrimitiveMoulded(PRIMS[steps % 4], False, state,
                                                   (PRIMS[steps % 4],), (x, y, heading)),
                                  steps))
            steps += 1
        batch.append(NewEvent(LearningStopped("Wander"), steps))
        made += len(batch)
        store.append(name, batch, expected_version=None)
        batch = []
    return steps


def build_run(store: EventStore, name: str, steps: int) -> int:
    rng = np.random.default_rng(1)
    t = Trajectory(end_pose=(1.0, 1.0, 0.0), end_tick=steps * 4, world={})
    for i in range(steps):
        t.add(tuple(float(v) for v in rng.random(11)), ("Wander", PRIMS[i % 4]),
              (float(i % 90), 10.0, 0.5), i * 4, False)
    store.create_session(name, "khepera", 0, kind="run", parent=None, settings={},
                         first_events=t.events())
    return steps


def preload() -> dict[str, float]:
    """Import the export modules and the libraries they use; the seconds each import took."""
    took = {}
    for name in ("robota_teach.app.export.tables", "robota_teach.app.export.lerobot",
                 "robota_teach.app.export.mcap_file", "pyarrow", "pyarrow.compute",
                 "pyarrow.parquet", "mcap.writer", "pandas"):
        start = time.perf_counter()
        try:  # pyarrow imports pandas the first time it converts a list, if it is installed
            importlib.import_module(name)
        except ImportError:
            continue
        took[name] = time.perf_counter() - start
    return took


def one(db: str, session: str, fmt: str, out: str, measure_memory: bool) -> dict[str, Any]:
    """Run one export in this process; print its time and memory as JSON."""
    from robota_teach.app.export import export_session

    imports = preload()
    store = EventStore.open(db, create=False)
    store.get_session(session)
    base_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if measure_memory:
        tracemalloc.start()
    start, cpu = time.perf_counter(), time.process_time()
    result = export_session(store, session, fmt, Path(out))
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    heap = tracemalloc.get_traced_memory()[1] if measure_memory else 0
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base_rss
    rows = result.get("rows", result.get("frames", result.get("events", 0)))
    return {"seconds": seconds, "cpu": cpu, "rows": rows, "heap_mb": heap / 2**20,
            "rss_mb": grown / 1024, "imports": imports}


def in_child(db: str, session: str, fmt: str, out: Path, memory: bool) -> dict[str, Any]:
    code = (f"import json,sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            f"import bench_export as b; print(json.dumps(b.one({db!r}, {session!r}, {fmt!r}, "
            f"{str(out)!r}, {memory})))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", default="10000,100000")
    parser.add_argument("--formats", default=",".join(FORMATS))
    args = parser.parse_args()
    formats = [f for f in args.formats.split(",") if f]
    sizes = [int(s) for s in args.sizes.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        db = str(Path(tmp) / "bench.db")
        store = EventStore.open(db)
        steps = {f"t{n}": build_teaching(store, f"t{n}", n) for n in sizes}
        steps["run"] = build_run(store, "run", 100_000)
        store.close()
        events = {f"t{n}": n for n in sizes}
        events["run"] = 100_000 // 256 + 4
        print(f"{'session':>8} {'format':>8} {'steps':>7} {'steps/s':>10} {'(wall)':>10} "
              f"{'events/s':>10} {'heap MB':>8} {'RSS MB':>7}")
        peaks: dict[tuple[str, str], float] = {}
        imports: dict[str, list[float]] = {}
        for session in [*events]:
            for fmt in formats:
                if session == "run" and fmt == "lerobot":
                    continue
                cpu, wall = [], []
                for n in range(args.repeat):
                    out = Path(tmp) / f"{session}-{fmt}-{n}"
                    done = in_child(db, session, fmt, out, False)
                    cpu.append(done["cpu"])
                    wall.append(done["seconds"])
                    for name, took in done["imports"].items():
                        imports.setdefault(name, []).append(took)
                mem = in_child(db, session, fmt, Path(tmp) / f"{session}-{fmt}-mem", True)
                secs, wall_secs = statistics.median(cpu), statistics.median(wall)
                peaks[(session, fmt)] = max(mem["heap_mb"], mem["rss_mb"])
                print(f"{session:>8} {fmt:>8} {steps[session]:>7} "
                      f"{steps[session] / secs:>10,.0f} {steps[session] / wall_secs:>10,.0f} "
                      f"{events[session] / secs:>10,.0f} {mem['heap_mb']:>8.1f} "
                      f"{mem['rss_mb']:>7.1f}")
        print("\none-time imports before the clock (median seconds): " + ", ".join(
            f"{name} {statistics.median(took):.3f}" for name, took in imports.items()))
        if len(sizes) >= 2:
            small, large = f"t{sizes[0]}", f"t{sizes[-1]}"
            print(f"\npeak memory ratio {large}/{small} (max of heap and RSS growth; goal <= 1.5):")
            for fmt in formats:
                ratio = peaks[(large, fmt)] / max(peaks[(small, fmt)], 1e-9)
                print(f"  {fmt:>8}: {peaks[(small, fmt)]:.1f} MB -> {peaks[(large, fmt)]:.1f} MB,"
                      f" ratio {ratio:.2f}")


if __name__ == "__main__":
    main()
