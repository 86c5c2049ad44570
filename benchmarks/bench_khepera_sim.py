"""Benchmark: Khepera simulator steps per second (target >= 20,000).

Each step is one continuous primitive, i.e. 50 ms of robot time, with every sensor read (eight
IR proximity, eight ambient, the 64-pixel camera, the gripper) and the Table 1 state vector
computed. The baseline, measured in the same run, is a bare differential-drive kinematics step
(pose update only, no collisions, no sensors), so the ratio says how many bare steps one full
step costs. Prints the median of several repeats. Run: python3 benchmarks/bench_khepera_sim.py
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from robota_teach.sim.khepera import KheperaSim, load_world

_POLICY = ("forward",) * 6 + ("turn_left", "turn_right") * 2


def bare_kinematics(steps: int) -> tuple[float, float]:
    """Wall and CPU seconds for ``steps`` pose updates of a differential drive (the baseline)."""
    x, y, h = 40.0, 30.0, 0.0
    left, right, base = 0.4, 0.41, 5.3
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        d = (left + right) / 2.0
        dh = (right - left) / base
        mid = h + dh / 2.0
        x += d * math.cos(mid)
        y += d * math.sin(mid)
        h += dh
    return time.perf_counter() - wall, time.process_time() - cpu


def sim_steps(world: str, steps: int, seed: int) -> tuple[float, float]:
    """Wall and CPU seconds for ``steps`` continuous primitives of a random walk in ``world``."""
    sim = KheperaSim(load_world(world))
    sim.reset(seed)
    picks = np.random.default_rng(seed).integers(len(_POLICY), size=steps).tolist()
    actions = [_POLICY[i] for i in picks]
    step = sim.step
    wall, cpu = time.perf_counter(), time.process_time()
    for action in actions:
        step(action, True)
    return time.perf_counter() - wall, time.process_time() - cpu


def reflex_steps(world: str, steps: int, seed: int) -> tuple[float, float]:
    """Wall and CPU seconds for a walk that turns away whenever its IR sees something.

    It keeps the robot near walls, canisters and containers, with the camera busy: the
    sensor-heaviest case (the decision reads the returned state vector each step).
    """
    sim = KheperaSim(load_world(world))
    state, _ = sim.reset(seed)
    draws = np.random.default_rng(seed).random(steps).tolist()
    step = sim.step
    wall, cpu = time.perf_counter(), time.process_time()
    for r in draws:
        force, angle = state[0], state[1]
        if force > 300.0:
            action = "turn_left" if angle <= 0.0 else "turn_right"
        else:
            action = "forward" if r < 0.8 else ("turn_left" if r < 0.9 else "turn_right")
        state, _ = step(action, True)
    return time.perf_counter() - wall, time.process_time() - cpu


def rates(timings: list[tuple[float, float]], steps: int) -> tuple[float, float]:
    """Median steps/s by wall-clock and by CPU time."""
    return (statistics.median(steps / w for w, _ in timings),
            statistics.median(steps / c for _, c in timings))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    n = args.steps
    # The bare step is ~100x cheaper: time 20x as many so the clocks' resolution does not matter.
    base_wall, base_cpu = rates([bare_kinematics(20 * n) for _ in range(args.repeats)], 20 * n)
    print(f"{'baseline':>13} (bare kinematics): {base_wall:11,.0f} steps/s wall, "
          f"{base_cpu:11,.0f} steps/s CPU")
    walks = [("random", sim_steps, w) for w in ("empty", "light-room", "tidy-room")]
    walks += [("reflex", reflex_steps, w) for w in ("light-room", "tidy-room")]
    for kind, walk, world in walks:
        wall, cpu = rates([walk(world, n, seed) for seed in range(args.repeats)], n)
        verdict = "meets" if cpu >= 20_000 else "BELOW"
        print(f"{world:>13} ({kind} walk):    {wall:11,.0f} steps/s wall, {cpu:11,.0f} "
              f"steps/s CPU; one step = {base_cpu / cpu:5.1f} bare steps; {verdict} the "
              f"20,000 target (median of {args.repeats})")


if __name__ == "__main__":
    main()
