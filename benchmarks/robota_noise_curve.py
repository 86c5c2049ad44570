"""Accuracy against trials at 0, 10, 20 and 30% noise (the table in docs/robota-experiments.md).

For each noise rate and each number of trials n = 1..10, the experiment-1 and experiment-2
lessons are taught with n unchecked rounds (every item demonstrated n times, interleaved), for
several seeds; accuracy = items retrieved correctly (order exact, delays within one tick) over
items taught. The last column is the lessons' own checking teacher (re-demonstrates what
fails, at most 10 trials per item). Sessions are made as ``session new`` makes them (the noise
model of docs/robota-sim.md, motors as network inputs), with the DRAMA preset given.
Run: ``python3 benchmarks/robota_noise_curve.py [SEEDS] [PRESET]`` (default 5 seeds, robust).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

import robota_teach.core.all_events  # noqa: F401
from robota_teach.app.robota import settings_for
from robota_teach.core.robota.lesson_format import Lesson, parse_lesson
from robota_teach.core.robota.retrieval import retrieve, score
from robota_teach.core.robota.units import trigger_units
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"
NOISE = (0.0, 0.1, 0.2, 0.3)
TRIALS = range(1, 11)


def accuracy(lesson: Lesson, noise: float, trials: int | None, seeds: int, preset: str
             ) -> float:
    plan = dataclasses.replace(lesson.teaching, noise=noise, max_trials=10)
    taught = dataclasses.replace(lesson, teaching=plan)
    settings = settings_for(lesson.keys, lesson.drama_overrides, preset)
    right = total = 0
    for seed in range(seeds):
        world = RobotaWorld(SessionStarted("c", "robota", seed, settings=settings))
        teach(world, taught, np.random.default_rng(seed), trials=trials)
        for item in lesson.items:
            got = retrieve(world.net, trigger_units(item.trigger, world.keys))
            right += score(item.targets, item.delays, got, item.kind).correct
            total += 1
    return right / total


def main() -> None:
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    preset = sys.argv[2] if len(sys.argv) > 2 else "robust"
    for name in ("robota-sequences", "robota-sentences"):
        path = LESSONS / f"{name}.toml"
        lesson = parse_lesson(path.read_text(), path.name)
        print(f"\n{name} ({len(lesson.items)} items x {seeds} seeds, DRAMA {preset})")
        print("| noise | " + " | ".join(f"n={n}" for n in TRIALS) + " | checked (<=10) |")
        print("|---" * (len(TRIALS) + 2) + "|")
        for noise in NOISE:
            row = [accuracy(lesson, noise, n, seeds, preset) for n in TRIALS]
            checked = accuracy(lesson, noise, None, seeds, preset)
            cells = " | ".join(f"{a:.2f}" for a in row)
            print(f"| {noise:.0%} | {cells} | {checked:.2f} |")


if __name__ == "__main__":
    main()
