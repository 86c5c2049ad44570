"""Export speed and memory: a 10k- and a 100k-event session to every format.

The sessions are synthetic Khepera teaching sessions (moulding episodes of 50 steps with random
states, appended straight to the store: export reads events and never re-simulates them), plus
one recorded run of 100k steps (trajectory chunks). Each export runs in a fresh process, so its
peak memory (resident set growth over the process before the export, and the Python heap peak
by tracemalloc) is its own. Prints steps/s and events/s (medians of --repeat runs), peak memory,
and the 100k/10k memory ratio per format; goals: Parquet >= 200k steps/s, ratio <= 1.5.

    python benchmarks/bench_export.py [--repeat 3] [--sizes 10000,100000]
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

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
            batch.append(NewEvent(PrimitiveMoulded(PRIMS[steps % 4], False, state,
                                                   (PRIMS[steps % 4],)), steps))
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


def one(db: str, session: str, fmt: str, out: str, measure_memory: bool) -> dict[str, float]:
    """Run one export in this process; print its time and memory as JSON."""
    from robota_teach.app.export import export_session

    store = EventStore.open(db, create=False)
    base_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if measure_memory:
        tracemalloc.start()
    start = time.perf_counter()
    result = export_session(store, session, fmt, Path(out))
    seconds = time.perf_counter() - start
    heap = tracemalloc.get_traced_memory()[1] if measure_memory else 0
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base_rss
    rows = result.get("rows", result.get("frames", result.get("events", 0)))
    return {"seconds": seconds, "rows": rows, "heap_mb": heap / 2**20, "rss_mb": grown / 1024}


def in_child(db: str, session: str, fmt: str, out: Path, memory: bool) -> dict[str, float]:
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
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        db = str(Path(tmp) / "bench.db")
        store = EventStore.open(db)
        steps = {f"t{n}": build_teaching(store, f"t{n}", n) for n in sizes}
        steps["run"] = build_run(store, "run", 100_000)
        store.close()
        events = {f"t{n}": n for n in sizes}
        events["run"] = 100_000 // 256 + 4
        print(f"{'session':>8} {'format':>8} {'steps':>7} {'steps/s':>10} {'events/s':>10} "
              f"{'heap MB':>8} {'RSS MB':>7}")
        peaks: dict[tuple[str, str], float] = {}
        for session in [*events]:
            for fmt in FORMATS:
                if session == "run" and fmt == "lerobot":
                    continue
                times = []
                for n in range(args.repeat):
                    out = Path(tmp) / f"{session}-{fmt}-{n}"
                    times.append(in_child(db, session, fmt, out, False)["seconds"])
                mem = in_child(db, session, fmt, Path(tmp) / f"{session}-{fmt}-mem", True)
                secs = statistics.median(times)
                peaks[(session, fmt)] = max(mem["heap_mb"], mem["rss_mb"])
                print(f"{session:>8} {fmt:>8} {steps[session]:>7} "
                      f"{steps[session] / secs:>10,.0f} {events[session] / secs:>10,.0f} "
                      f"{mem['heap_mb']:>8.1f} {mem['rss_mb']:>7.1f}")
        if len(sizes) >= 2:
            small, large = f"t{sizes[0]}", f"t{sizes[-1]}"
            print(f"\npeak memory ratio {large}/{small} (max of heap and RSS growth; goal <= 1.5):")
            for fmt in FORMATS:
                ratio = peaks[(large, fmt)] / max(peaks[(small, fmt)], 1e-9)
                print(f"  {fmt:>8}: {peaks[(small, fmt)]:.1f} MB -> {peaks[(large, fmt)]:.1f} MB,"
                      f" ratio {ratio:.2f}")


if __name__ == "__main__":
    main()
