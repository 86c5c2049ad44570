"""Event store throughput on a SQLite file in WAL mode, against raw SQLAlchemy Core baselines.

Prints medians over repeats and the ratio of our throughput to the baseline measured in the same
run:

- batch append of N small events in one ``append`` vs Core ``executemany`` of the same rows in
  one transaction (target ratio >= 0.6);
- one commit per event vs raw one-row commits (target ratio >= 0.8);
- a full read with decoding (target >= 200k events/s).

Usage: ``python benchmarks/bench_store.py [--events 100000] [--commits 2000] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from robota_teach.core.events import DomainEvent, NewEvent, encode, event_type  # noqa: E402
from robota_teach.storage import schema  # noqa: E402
from robota_teach.storage.database import write_transaction  # noqa: E402
from robota_teach.storage.store import EventStore  # noqa: E402


@event_type("BenchTicked", version=1)
@dataclass(frozen=True)
class BenchTicked(DomainEvent):
    n: int
    unit: str


def small_events(count: int) -> list[NewEvent]:
    return [NewEvent(BenchTicked(n, "key:3"), tick=n) for n in range(count)]


def fresh_store(folder: Path, name: str) -> EventStore:
    return EventStore.open(str(folder / f"{name}.db"))


def core_rows(events: list[NewEvent], stream: str, recorded_at: str) -> list[dict[str, object]]:
    return [
        {"position": n + 1, "stream": stream, "version": n + 1, "event_type": e.event.event_type,
         "schema_version": 1, "payload": encode(e.event), "tick": e.tick,
         "recorded_at": recorded_at}
        for n, e in enumerate(events)
    ]


def time_batch_ours(folder: Path, events: list[NewEvent], run: int) -> float:
    with fresh_store(folder, f"batch-ours-{run}") as store:
        start = time.perf_counter()
        store.append("bench", events, expected_version=0)
        return time.perf_counter() - start


def time_batch_core(folder: Path, events: list[NewEvent], run: int) -> float:
    with fresh_store(folder, f"batch-core-{run}") as store:
        rows = core_rows(events, "bench", store.clock())  # encoding is not charged to Core
        start = time.perf_counter()
        with store.engine.begin() as conn:
            conn.execute(schema.events.insert(), rows)
        return time.perf_counter() - start


def time_commits_ours(folder: Path, events: list[NewEvent], run: int) -> float:
    with fresh_store(folder, f"commit-ours-{run}") as store:
        start = time.perf_counter()
        for version, event in enumerate(events):
            store.append("bench", [event], expected_version=version)
        return time.perf_counter() - start


def time_commits_core(folder: Path, events: list[NewEvent], run: int) -> float:
    with fresh_store(folder, f"commit-core-{run}") as store:
        rows = core_rows(events, "bench", store.clock())
        start = time.perf_counter()
        for row in rows:
            with write_transaction(store.engine) as conn:
                conn.execute(schema.events.insert(), row)
        return time.perf_counter() - start


def time_full_read(folder: Path, events: list[NewEvent], run: int) -> float:
    with fresh_store(folder, f"read-{run}") as store:
        store.append("bench", events, expected_version=0)
        start = time.perf_counter()
        count = sum(1 for _ in store.read_all())
        elapsed = time.perf_counter() - start
        assert count == len(events)
        return elapsed


def median_time(fn: Callable[[Path, list[NewEvent], int], float], events: list[NewEvent],
                repeats: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        return statistics.median(fn(Path(tmp), events, run) for run in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=100_000)
    parser.add_argument("--commits", type=int, default=2_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    batch, single = small_events(args.events), small_events(args.commits)

    ours = median_time(time_batch_ours, batch, args.repeats)
    core = median_time(time_batch_core, batch, args.repeats)
    report("batch append", args.events, ours, core, target=0.6)

    ours = median_time(time_commits_ours, single, args.repeats)
    core = median_time(time_commits_core, single, args.repeats)
    report("one commit per event", args.commits, ours, core, target=0.8)

    read = median_time(time_full_read, batch, args.repeats)
    rate = args.events / read
    verdict = "meets" if rate >= 200_000 else "MISSES"
    print(f"full read with decoding: {rate:,.0f} events/s (median of {args.repeats}); "
          f"{verdict} the 200,000 events/s target")


def report(name: str, count: int, ours: float, baseline: float, target: float) -> None:
    ratio = baseline / ours
    verdict = "meets" if ratio >= target else "MISSES"
    print(f"{name}: ours {count / ours:,.0f} events/s, raw Core {count / baseline:,.0f} events/s, "
          f"ratio {ratio:.2f} ({verdict} the {target} target)")


if __name__ == "__main__":
    main()
