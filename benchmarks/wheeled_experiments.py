"""The wheeled-robot experiments' figures: every built-in lesson at several seeds, clean and noisy.

Run: ``python3 benchmarks/wheeled_experiments.py [--seeds 1,2,3] [--noise 0,0.3]
[--drama paper|robust] [--lessons wheeled-actions,...]``. Teaches
each lesson in process (no store) and prints, per lesson, seed and noise: the rounds the
teacher needed, the accuracy both ways (and the strict reading), the landmarks' place errors,
the follower's distance to the teacher, the tour's travel times, and the robot time taught.
It asserts nothing; docs/wheeled-experiments.md quotes its output.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from robota_teach.app.wheeled import teach_in_process
from robota_teach.core.wheeled import network
from robota_teach.core.wheeled.evaluation import (
    evaluate_places,
    evaluate_vocabulary,
    quiet_copy,
    travel_delays,
)
from robota_teach.core.wheeled.units import seconds

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"
VOCABULARY_LESSONS = ("wheeled-actions", "wheeled-compass", "wheeled-inclination",
                      "wheeled-landmarks")


def measure(name: str, seed: int, noise: float, preset: str | None = None) -> str:
    started = time.perf_counter()
    world, lesson = teach_in_process(LESSONS / f"{name}.toml", seed, noise, keep_samples=True,
                                     preset=preset)
    net = quiet_copy(world.net)
    gaps = [math.hypot(s.teacher.x - s.learner.x, s.teacher.y - s.learner.y)
            for s in world.samples]
    cells = [name, str(seed), f"{noise:g}"]
    if lesson.teaching.vocabularies:
        (kind,) = lesson.teaching.vocabularies
        score = evaluate_vocabulary(net, world.vocabulary, kind)
        effort = next(e.event.effort for e in reversed(world.log)  # type: ignore[attr-defined]
                      if e.event.event_type == "LessonCompleted")
        rounds = effort["vocabularies"][kind]["rounds"]
        cells += [str(rounds), f"{score['accuracy']:.2f}", f"{score['word_to_percept']:.2f}",
                  f"{score['percept_to_word']:.2f}", f"{score['exact']:.2f}"]
    else:
        cells += ["-"] * 5
    cells.append(_places(world, net) if "landmarks" in lesson.teaching.vocabularies else "-")
    cells += [f"{np.mean(gaps):.0f} / {np.percentile(gaps, 95):.0f} / {max(gaps):.0f}",
              _travel(world, net) if lesson.teaching.tour else "-",
              f"{seconds(world.clock):.0f}", f"{time.perf_counter() - started:.1f}"]
    return "| " + " | ".join(cells) + " |"


def _places(world, net) -> str:  # type: ignore[no-untyped-def]
    arena = world.arena
    places = evaluate_places(net, world.vocabulary, network.place_code(world.started.settings),
                             (arena.learner.x, arena.learner.y), arena.landmark_places())
    each = ", ".join(f"{r['landmark']} {r['error_cm']}/{r['centre_error_cm']}"
                     for r in places["items"])
    return f"{places['mean_error_cm']} / {places['mean_centre_error_cm']} ({each})"


def _travel(world, net) -> str:  # type: ignore[no-untyped-def]
    timed = [(e.event, e.tick) for e in world.log]
    rows = travel_delays(net, timed, world.arena.landmarks())
    return "; ".join(f"{r['from']}->{r['to']} {r['recorded_s']} s vs {r['measured_mean_s']} s "
                     f"({r['within_memory']}/{r['trips']})" for r in rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--noise", default="0,0.3")
    parser.add_argument("--drama", choices=("paper", "robust"), default=None,
                        help="DRAMA preset instead of the lessons' (robust)")
    parser.add_argument("--lessons", default=",".join((*VOCABULARY_LESSONS, "wheeled-tour")))
    args = parser.parse_args()
    chosen = args.lessons.split(",")
    seeds = [int(s) for s in args.seeds.split(",")]
    noises = [float(n) for n in args.noise.split(",")]
    print("| lesson | seed | noise | rounds | accuracy | word->percept | percept->word | exact "
          "| places: sensed / centre error, cm | follow mean / p95 / max, cm | travel "
          "(recorded vs measured, trips in memory) | robot s | wall s |")
    print("|" + "---|" * 13)
    for name in (n for n in VOCABULARY_LESSONS if n in chosen):
        for noise in noises:
            for seed in seeds:
                print(measure(name, seed, noise, args.drama), flush=True)
    if "wheeled-tour" in chosen:
        for seed in seeds:
            print(measure("wheeled-tour", seed, 0.0, args.drama), flush=True)


if __name__ == "__main__":
    main()
