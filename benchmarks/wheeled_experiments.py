"""The wheeled-robot experiments' figures: every built-in lesson at several seeds, clean and noisy.

Run: ``python3 benchmarks/wheeled_experiments.py [--seeds 1,2,3] [--noise 0,0.3]
[--drama paper|robust] [--lessons wheeled-actions,...]``. Teaches
each lesson in process (no store) and prints, per lesson, seed and noise: the rounds the
teacher needed, the accuracy both ways (and the strict reading), the landmarks' place errors,
the follower's distance to the teacher, the tour's travel times, and the robot time taught.

``--combined actions,compass,...`` instead teaches those vocabularies, in that order, into one
session (hill-arena, the default learning bias, no lesson's erase list; ``--set decay=0.98,...``
overrides DRAMA parameters) and prints, at the end, each vocabulary's accuracy, and for every
word not right both ways its strongest learned connection beside the one to its own percept.
It asserts nothing; docs/wheeled-experiments.md quotes its output.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path
from typing import Any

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


def measure(name: str, seed: int, noise: float, preset: str | None = None,
            overrides: dict[str, object] | None = None) -> str:
    started = time.perf_counter()
    world, lesson = teach_in_process(LESSONS / f"{name}.toml", seed, noise, keep_samples=True,
                                     preset=preset, drama=overrides)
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


def _places(world: Any, net: Any) -> str:
    arena = world.arena
    places = evaluate_places(net, world.vocabulary, network.place_code(world.started.settings),
                             (arena.learner.x, arena.learner.y), arena.landmark_places())
    each = ", ".join(f"{r['landmark']} {r['error_cm']}/{r['centre_error_cm']}"
                     for r in places["items"])
    return f"{places['mean_error_cm']} / {places['mean_centre_error_cm']} ({each})"


def _travel(world: Any, net: Any) -> str:
    timed = [(e.event, e.tick) for e in world.log]
    rows = travel_delays(net, timed, world.arena.landmarks())
    return "; ".join(f"{r['from']}->{r['to']} {r['recorded_s']} s vs {r['measured_mean_s']} s "
                     f"({r['within_memory']}/{r['trips']})" for r in rows)


def combined(order: list[str], seed: int, noise: float, overrides: dict[str, object]) -> str:
    drama = "".join(f"{k} = {str(v).lower()}\n" for k, v in overrides.items())
    text = (f'name = "combined"\nrobot = "wheeled"\nworld = "hill-arena"\n[teaching]\n'
            f"vocabularies = {order!r}\nrounds = 16\nmin_rounds = 4\n[drama]\n{drama}"
            ).replace("'", '"')
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "combined.toml"
        path.write_text(text, encoding="utf-8")
        world, _lesson = teach_in_process(path, seed, noise)
    net = quiet_copy(world.net)
    learned = [c for c in net.connections() if not c.fixed]
    cells = [",".join(order), str(seed), f"{noise:g}"]
    for kind in order:
        score = evaluate_vocabulary(net, world.vocabulary, kind)
        wrong = []
        for item in score["items"]:
            if item["word_to_percept"] and item["percept_to_word"]:
                continue
            unit = f"radio:{item['word']}"
            mine = [c for c in learned if c.src == unit]
            top = max(mine, key=lambda c: c.cf, default=None)
            own = max((c.cf for c in mine if c.dst in item["percepts"]), default=0.0)
            wrong.append(f"{item['word']}: recalls {item['strongest'] or 'nothing'}, its "
                         f"percept says {item['strongest_word'] or 'nothing'}; strongest link "
                         f"{top.dst if top else '-'} cf {top.cf if top else 0:g}, to its "
                         f"percept {own:g}")
        cells.append(f"{score['accuracy']:.2f}" + (f" ({'; '.join(wrong)})" if wrong else ""))
    return "| " + " | ".join(cells) + " |"


def _value(text: str) -> object:
    low = text.lower()
    return low == "true" if low in ("true", "false") else float(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--noise", default="0,0.3")
    parser.add_argument("--drama", choices=("paper", "robust"), default=None,
                        help="DRAMA preset instead of the lessons' (robust)")
    parser.add_argument("--lessons", default=",".join((*VOCABULARY_LESSONS, "wheeled-tour")))
    parser.add_argument("--combined", default=None,
                        help="vocabularies to teach into one session, in order")
    parser.add_argument("--set", default="", help="DRAMA parameters, name=value,... (over "
                        "the lesson's and the preset's: true/false or a number)")
    args = parser.parse_args()
    overrides = {k: _value(v) for k, v in (kv.split("=", 1) for kv in args.set.split(",") if kv)}
    if args.combined:
        order = args.combined.split(",")
        print("| order | seed | noise | " + " | ".join(order) + " |")
        print("|" + "---|" * (3 + len(order)))
        for noise in (float(n) for n in args.noise.split(",")):
            for seed in (int(s) for s in args.seeds.split(",")):
                print(combined(order, seed, noise, overrides), flush=True)
        return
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
                print(measure(name, seed, noise, args.drama, overrides), flush=True)
    if "wheeled-tour" in chosen:
        for seed in seeds:
            print(measure("wheeled-tour", seed, 0.0, args.drama, overrides), flush=True)


if __name__ == "__main__":
    main()
