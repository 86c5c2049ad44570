"""Benchmark of one DRAMA tick against a dense N^2 update, for N = 32, 128, 512, 2048 units.

Run: ``python3 benchmarks/bench_drama.py [--quick]``. Prints medians and ratios; it asserts
nothing (the target, <= 0.2 ms per tick at N = 2048 with <= 10 active units, is read off).

Workload per N: a network trained on random 5-unit sequences (every unit has learned
connections), then a random input stream with one input every 250, 100 and 30 ticks on
average; with the ~307-tick memory span that keeps roughly 10, 20 and 30-100 units active,
counting the units the network itself excites. Every tick is timed: the median and the mean
over all ticks (the mean includes learning and the schedule rebuilds it causes), the median
over input ticks (learning ticks), and the mean number of active units are printed.

The dense baseline is what a direct transcription of eq. 3-4 does each tick: for every pair
(i, j) test |log tp_ij - log y_j| against e and cf_ij against max_j(cf_ij) / T, over the full
N x N matrices, measured in the same run on the same network.

Last: the rebuild speed of a long session (1M ticks) through ``advance_idle`` + ``tick``, in
events/s and ticks/s, for a Robota-like teaching session and for a dense random stream.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from robota_teach.core.drama import Drama


def trained_network(n: int, rng: np.random.Generator, lessons: int) -> Drama:
    net = Drama([f"u:{k}" for k in range(n)])
    for _ in range(lessons):
        units = rng.choice(n, size=5, replace=False)
        for unit in units:
            net.tick([int(unit)])
            net.advance_idle(int(rng.integers(10, 61)))
        net.advance_idle(net.memory_ticks + 1)
    return net


def time_ticks(
    net: Drama, rng: np.random.Generator, ticks: int, rate: float
) -> tuple[float, float, float, float]:
    """(median ns of all ticks, mean ns of all ticks, median ns of input ticks, mean number
    of active units) over a stream with one random input per tick with probability rate."""
    n = len(net.units)
    all_ns: list[int] = []
    input_ns: list[int] = []
    active: list[int] = []
    for _ in range(ticks):
        inputs = [int(rng.integers(n))] if rng.random() < rate else []
        start = time.perf_counter_ns()
        net.tick(inputs)
        took = time.perf_counter_ns() - start
        all_ns.append(took)
        if inputs:
            input_ns.append(took)
        active.append(len(net.active_units()))
    return (statistics.median(all_ns), statistics.fmean(all_ns), statistics.median(input_ns or [0]),
            float(np.mean(active)))


def dense_tick_ns(net: Drama, repeats: int) -> float:
    """Median ns of one dense evaluation of eq. 3-4 over all N x N connections."""
    tp, cf, _fixed = net.matrices()
    n = tp.shape[0]
    y = np.zeros(n)
    y[: min(10, n)] = net.params.decay ** np.arange(min(10, n))
    log_tp = np.log(np.where(tp > 0, tp, 1.0))
    tol = net.params.e * abs(np.log(net.params.decay))
    times = []
    for _ in range(repeats):
        start = time.perf_counter_ns()
        log_y = np.log(np.where(y > 0, y, 1e-300))
        near = np.abs(log_tp - log_y[:, None]) < tol
        live = cf * (y[:, None] > 0)
        strong = cf > live.max(axis=0, keepdims=True) / net.params.T
        excited = np.any(near & strong & (y[:, None] > 0), axis=0)
        y = np.where(excited, 1.0, y * net.params.decay)
        times.append(time.perf_counter_ns() - start)
    return statistics.median(times)


def dense_stream_rebuild(rng: np.random.Generator, total_ticks: int) -> tuple[float, float, int]:
    """Worst case: 64 units, every unit associated with nearly every other (random training),
    random inputs every ~40 ticks with no pauses, so recall fires on most ticks."""
    net = trained_network(64, rng, 200)
    gaps = rng.integers(1, 80, size=total_ticks // 40).tolist()
    units = rng.integers(64, size=len(gaps)).tolist()
    end = net.clock + total_ticks
    start = time.perf_counter()
    events = 0
    for gap, unit in zip(gaps, units, strict=True):
        if net.clock + gap >= end:
            break
        net.advance_idle(gap)
        net.tick([unit])
        events += 1
    net.advance_idle(end - net.clock)
    took = time.perf_counter() - start
    return events / took, total_ticks / took, events


def teaching_rebuild(rng: np.random.Generator, total_ticks: int) -> tuple[float, float, int]:
    """A Robota-like teaching session: 23 units (8 keys), lessons of 2-4 actions 10-60 ticks
    apart then a key, each followed by a pause of one memory span, for ``total_ticks``."""
    actions = [f"a:{k}" for k in range(15)]
    keys = [f"key:{k}" for k in range(8)]
    net = Drama([*actions, *keys])
    plan: list[tuple[int, int]] = []  # (gap before, unit); unit -1 is a pause
    planned = 0
    while planned < total_ticks:
        lesson = rng.choice(15, size=int(rng.integers(2, 5)), replace=False).tolist()
        for unit in [*lesson, 15 + int(rng.integers(8))]:
            plan.append((int(rng.integers(10, 61)), unit))
        plan.append((net.memory_ticks + 1, -1))
        planned += sum(g for g, _ in plan[-len(lesson) - 2:])
    start = time.perf_counter()
    events = 0
    for gap, unit in plan:
        if net.clock + gap >= total_ticks:
            break
        net.advance_idle(gap)
        if unit >= 0:
            net.tick([unit])
            events += 1
    net.advance_idle(total_ticks - net.clock)
    took = time.perf_counter() - start
    return events / took, total_ticks / took, events


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer ticks (a smoke run)")
    args = parser.parse_args()
    ticks = 2000 if args.quick else 20000
    rng = np.random.default_rng(0)
    print(f"{'N':>6} {'rate':>6} {'active':>7} {'median us':>10} {'mean us':>8} "
          f"{'input us':>9} {'dense us':>10} {'dense/median':>13} {'dense/mean':>11}")
    for n in (32, 128, 512, 2048):
        net = trained_network(n, rng, lessons=max(50, n // 4))
        dense = dense_tick_ns(net, repeats=5 if n == 2048 else 20)
        for rate in (1 / 250, 1 / 100, 1 / 30):
            time_ticks(net, rng, 500, rate)  # warm-up
            med, mean, med_input, active = time_ticks(net, rng, ticks, rate)
            print(f"{n:>6} {f'1/{round(1 / rate)}':>6} {active:>7.1f} {med / 1e3:>10.1f} "
                  f"{mean / 1e3:>8.1f} {med_input / 1e3:>9.1f} {dense / 1e3:>10.1f} "
                  f"{dense / med:>13.0f} {dense / mean:>11.0f}")
    total = 100_000 if args.quick else 1_000_000
    for label, run in (("teaching session", teaching_rebuild),
                       ("dense random stream", dense_stream_rebuild)):
        ev_s, tick_s, events = run(rng, total)
        print(f"rebuild, {label}, {total} ticks, {events} inputs: "
              f"{ev_s:,.0f} events/s, {tick_s:,.0f} ticks/s")


if __name__ == "__main__":
    main()
