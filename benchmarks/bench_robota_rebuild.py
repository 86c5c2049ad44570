"""Rebuild throughput of a Robota session of 1M ticks (events/s and ticks/s).

The session: the experiment-1 lesson taught again and again (three unchecked, 10%-noisy rounds
at a time), separated by idle stretches of 10,000 ticks (8 minutes), until the clock passes
1,000,000 ticks (about 14 hours of robot time). It is stored in a SQLite file, then rebuilt
three ways, each timed as the median of several runs:

- ``fold``: read the stream and fold the DRAMA weights from it (what a projection does);
- ``replay``: re-simulate the whole doll from the stored acts and check every regenerated
  event against the store (what every CLI verb does before acting);
- baseline ``tick-by-tick``: the same fold, but running every idle tick through
  ``Drama.tick`` instead of the fast idle path, on the first 5% of the session (scaled).

Run: ``python3 benchmarks/bench_robota_rebuild.py``.
"""

from __future__ import annotations

import dataclasses
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import robota_teach.core.all_events  # noqa: F401
from robota_teach.core.events import StoredEvent
from robota_teach.core.robota import fold
from robota_teach.core.robota.events import SensorChanged, TicksWaited
from robota_teach.core.robota.lesson_format import parse_lesson
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld
from robota_teach.storage.store import EventStore

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"
LESSON = LESSONS / "robota-sequences.toml"
TARGET_TICKS = 1_000_000
IDLE = 10_000


def build_session() -> RobotaWorld:
    base = parse_lesson(LESSON.read_text(), LESSON.name)
    lesson = dataclasses.replace(base, teaching=dataclasses.replace(base.teaching, noise=0.1))
    world = RobotaWorld(SessionStarted("bench", "robota", 1, settings={"keys": 8}))
    rng = np.random.default_rng(1)
    while world.clock < TARGET_TICKS:
        teach(world, lesson, rng, trials=3)
        world.act(TicksWaited(IDLE))
    return world


def timed(fn: Callable[[], object], repeat: int = 3) -> float:
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - start)
    return statistics.median(runs)


def tick_by_tick(stream: list[StoredEvent], until: int) -> None:
    """The fold without the idle path: every tick is a ``Drama.tick`` call."""
    started = stream[0].event
    assert isinstance(started, SessionStarted), "a session's stream starts with SessionStarted"
    state = fold.start(started.settings)
    net = state.net
    inputs: dict[int, list[str]] = {}
    for s in stream:
        if isinstance(s.event, SensorChanged) and s.event.value == 1 and s.tick < until:
            inputs.setdefault(s.tick, []).append(s.event.unit)
    for t in range(until):
        net.tick([net.index(u) for u in inputs.get(t, ())], learn=True, recall=False)


def main() -> None:
    world = build_session()
    ticks = world.clock
    with tempfile.TemporaryDirectory() as tmp:
        store = EventStore.open(str(Path(tmp) / "bench.db"))
        store.create_session("bench", "robota", 1, settings=world.started.settings,
                             first_events=world.log[1:])
        stream = store.read_stream("bench")
        events = len(stream)
        read = timed(lambda: store.read_stream("bench"))
        folded = timed(lambda: fold.fold(store.read_stream("bench")))
        replayed = timed(lambda: RobotaWorld.replay(store.read_stream("bench")), repeat=3)
        part = ticks // 20
        base = timed(lambda: tick_by_tick(stream, part), repeat=1) * (ticks / part)
        store.close()
    print(f"session: {ticks:,} ticks, {events:,} events "
          f"({sum(isinstance(s.event, SensorChanged) for s in stream):,} detector changes)")
    print(f"{'rebuild':<28}{'seconds':>10}{'events/s':>14}{'ticks/s':>16}")
    for name, seconds in (("read stream only", read), ("fold (read + DRAMA)", folded),
                          ("replay (read + whole doll)", replayed),
                          ("baseline: tick-by-tick fold", base)):
        print(f"{name:<28}{seconds:>10.3f}{events / seconds:>14,.0f}{ticks / seconds:>16,.0f}")
    print(f"fold vs tick-by-tick baseline: {base / folded:.0f}x faster")
    print(f"replay vs tick-by-tick baseline: {base / replayed:.0f}x faster")


if __name__ == "__main__":
    main()
