"""Undoing the last act of a long session: the memory refolds from a checkpoint, not the start.

Builds a Khepera teaching session of about 13k events (moulding episodes of 50 steps with
random states, every append through the live projection, so checkpoints are taken as teaching
would take them), then opens one more episode and, --repeat times, moulds a step in it and
undoes it. Prints how many events the memory's fold took in for each undo (counted at the fold
itself) against the session's length, the median undo time against the median time of a full
rebuild of the same memory, and their ratio. Goal: the undo folds a checkpoint's tail, a small
fraction of the session.

    python benchmarks/bench_undo.py [--events 13000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from robota_teach.app import episodes  # noqa: E402
from robota_teach.app.database import open_store, projections_of  # noqa: E402
from robota_teach.app.projections import adapter_for  # noqa: E402
from robota_teach.core.events import NewEvent  # noqa: E402
from robota_teach.core.khepera.events import (  # noqa: E402
    LearningStarted,
    LearningStopped,
    PrimitiveMoulded,
)
from robota_teach.sim.khepera import PRIMITIVES  # noqa: E402
from robota_teach.storage.store import EventStore  # noqa: E402

EPISODE = 50


def mould(rng: np.random.Generator, tick: int) -> NewEvent:
    state = tuple(float(v) for v in np.round(rng.uniform(0, 1000, 11), 1))
    return NewEvent(PrimitiveMoulded(PRIMITIVES[int(rng.integers(len(PRIMITIVES)))], False,
                                     state), tick)


def build(store: EventStore, name: str, events: int, rng: np.random.Generator) -> None:
    store.create_session(name, "khepera", 1, settings={"world": None})
    tick = 0
    while store.stream_version(name) < events:
        batch = [NewEvent(LearningStarted("behaviour", "Roam"), tick)]
        for _ in range(EPISODE):
            tick += 1
            batch.append(mould(rng, tick))
        batch.append(NewEvent(LearningStopped("Roam"), tick))
        store.append(name, batch, store.stream_version(name))


class Counted:
    """Counts the events the memory's fold applies (wraps the robot's adapter class)."""

    def __init__(self) -> None:
        self.count = 0
        adapter = adapter_for("khepera")
        assert adapter is not None, "the khepera robot has a memory fold"
        cls = type(adapter)
        original = cls.apply

        def apply(adapter: Any, state: Any, stored: Any) -> Any:
            self.count += 1
            return original(adapter, state, stored)

        setattr(cls, "apply", apply)  # noqa: B010 (patching a class method: mypy rejects the assignment)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=13_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(3)
    counted = Counted()
    with tempfile.TemporaryDirectory() as tmp, open_store(str(Path(tmp) / "b.db")) as store:
        build(store, "s", args.events, rng)
        store.append("s", [NewEvent(LearningStarted("behaviour", "Roam"), 10**6)],
                     store.stream_version("s"))  # the episode the acts undone are taught in
        length = store.stream_version("s")
        folded, undo_times = [], []
        for _ in range(args.repeat):
            store.append("s", [mould(rng, 10**6)], store.stream_version("s"))
            counted.count = 0
            start = time.perf_counter()
            episodes.undo(store, "s")
            undo_times.append(time.perf_counter() - start)
            folded.append(counted.count)
        rebuild_times, rebuilt = [], 0
        for _ in range(args.repeat):
            counted.count = 0
            start = time.perf_counter()
            projections_of(store).rebuild("s")
            rebuild_times.append(time.perf_counter() - start)
            rebuilt = counted.count
        assert projections_of(store).difference_from_rebuild("s") is None
        undo, rebuild = statistics.median(undo_times), statistics.median(rebuild_times)
        print(f"session of {length} events: undo of the last act folded {folded} events "
              f"(a rebuild folds {rebuilt})")
        print(f"undo {undo * 1e3:.1f} ms, full rebuild {rebuild * 1e3:.1f} ms (medians of "
              f"{args.repeat}); ratio {undo / rebuild:.3f}")


if __name__ == "__main__":
    main()
