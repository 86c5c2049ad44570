"""Ablation of the DRAMA reconstruction: which deviation from the printed equations buys what.

Runs the paper's two Robota experiments and the 30% noise experiment once per configuration,
in three blocks: ``alone``, the ``paper`` preset (equations 1-4 as printed) and the paper preset
with each named deviation switched on alone; ``without``, the ``robust`` preset and the robust
preset with each deviation switched off alone; ``cumulative``, the paper preset with the
deviations switched on one after the other (``PATH``) until it is the robust preset. Prints one
markdown table (the one in docs/drama.md).

- exp 1: the lesson robota-sequences (8 action sequences, each labelled by a key), taught by
  its checking teacher (at most 3 trials per sequence); success = sequences retrieved by
  their key in the right order, every delay within one tick.
- exp 2: the lesson robota-sentences (10 four-word sentences); success = sentences retrieved
  by their percept in grammatical order, every delay within one tick.
- noise: both lessons at 30% noise (the noise model of docs/robota-sim.md), checking teacher
  with at most 10 trials per item, seeds 0..SEEDS-1; success = items right over items taught.

Sessions are built as ``session new --drama PRESET`` builds them (motors as network inputs).
Run: ``python3 benchmarks/drama_ablation.py [SEEDS] [BLOCK...] [--jobs N]`` (default 3 seeds,
every block, one process). The printed network keeps every unit firing on every tick, so each
row of the ``alone`` block takes minutes (about 40 minutes in all on a quiet 2-core machine);
the rest takes a minute. ``--jobs N`` computes N rows at once in worker processes; every row is
deterministic, so the table is the same.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

import robota_teach.core.all_events  # noqa: F401
from robota_teach.app.robota import settings_for
from robota_teach.core.drama import DEVIATIONS, DramaParams
from robota_teach.core.robota.lesson_format import Lesson, parse_lesson
from robota_teach.core.robota.retrieval import retrieve, score
from robota_teach.core.robota.units import trigger_units
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"
NOISE = 0.3


def lesson(name: str) -> Lesson:
    path = LESSONS / f"{name}.toml"
    return parse_lesson(path.read_text(), path.name)


def taught(base: Lesson, preset: str, drama: dict[str, Any], seed: int, noise: float,
           max_trials: int) -> tuple[int, int, int]:
    """(items right, items taught, most trials any item needed) for one teaching."""
    plan = dataclasses.replace(base.teaching, noise=noise, max_trials=max_trials)
    settings = settings_for(base.keys, drama, preset)
    world = RobotaWorld(SessionStarted("a", "robota", seed, settings=settings))
    effort = teach(world, dataclasses.replace(base, teaching=plan), np.random.default_rng(seed))
    right = 0
    for item in base.items:
        got = retrieve(world.net, trigger_units(item.trigger, world.keys))
        right += score(item.targets, item.delays, got, item.kind).correct
    return right, len(base.items), int(effort["max_trials_per_item"])


def row(preset: str, drama: dict[str, Any], seeds: int) -> dict[str, Any]:
    seq, sent = lesson("robota-sequences"), lesson("robota-sentences")
    e1 = taught(seq, preset, drama, seq.seed, 0.0, seq.teaching.max_trials)
    e2 = taught(sent, preset, drama, sent.seed, 0.0, sent.teaching.max_trials)
    right = total = 0
    for seed in range(seeds):
        for base in (seq, sent):
            r, t, _most = taught(base, preset, drama, seed, NOISE, 10)
            right, total = right + r, total + t
    return {"exp1": e1, "exp2": e2, "noise": (right, total)}


# The order in which the cumulative block adds the deviations to the paper preset.
PATH = ("quiet_learning", "cues_are_inputs", "inputs_associate", "flip_ratio", "replay_episode",
        "fire_at_delay", "relative_e", "fixed_exempt", "cue_wta", "cf_confirming", "robust_tp")
BLOCKS = ("alone", "without", "cumulative")


def switched(names: tuple[str, ...], on: bool) -> dict[str, Any]:
    """Overrides that set the named deviations; the tolerance follows ``relative_e``."""
    extra: dict[str, Any] = dict.fromkeys(names, on)
    if "relative_e" in names:
        extra["e"] = DramaParams.preset("robust" if on else "paper").e
    return extra


def configurations(blocks: tuple[str, ...] = BLOCKS) -> list[tuple[str, str, dict[str, Any]]]:
    """(label, preset, overrides) of every row, in table order."""
    rows: list[tuple[str, str, dict[str, Any]]] = []
    if "alone" in blocks:
        rows.append(("paper", "paper", {}))
        rows += [(f"paper + {name}", "paper", switched((name,), True)) for name in DEVIATIONS]
    if "without" in blocks:
        rows.append(("robust", "robust", {}))
        rows += [(f"robust - {name}", "robust", switched((name,), False)) for name in DEVIATIONS]
    if "cumulative" in blocks:
        rows += [(f"paper + {' + '.join(PATH[:n])}" if n < 3 else f"paper + ... + {PATH[n - 1]}",
                  "paper", switched(PATH[:n], True)) for n in range(1, len(PATH) + 1)]
    return rows


def cell(result: tuple[int, ...]) -> str:
    return f"{result[0]}/{result[1]}"


def table_row(config: tuple[str, str, dict[str, Any]], seeds: int) -> str:
    label, preset, extra = config
    result = row(preset, extra, seeds)
    right, total = result["noise"]
    return (f"| {label} | {cell(result['exp1'])} | {cell(result['exp2'])} | {right}/{total} | "
            f"{right / total:.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seeds", nargs="?", type=int, default=3, help="noise seeds (default 3)")
    parser.add_argument("blocks", nargs="*", metavar="BLOCK",
                        help=f"which blocks: {', '.join(BLOCKS)} (default all)")
    parser.add_argument("--jobs", type=int, default=1, help="rows computed at once (default 1)")
    args = parser.parse_args()
    seeds, blocks = args.seeds, tuple(args.blocks) or BLOCKS
    unknown = set(blocks) - set(BLOCKS)
    if unknown:
        parser.error(f"unknown block(s) {', '.join(sorted(unknown))}: use {', '.join(BLOCKS)}")
    print(f"noise: {NOISE:.0%}, seeds 0..{seeds - 1}, both lessons, <= 10 trials per item\n")
    print("| configuration | exp 1 (8 sequences) | exp 2 (10 sentences) | 30% noise | noise rate |")
    print("|---|---|---|---|---|")
    started = time.perf_counter()
    configs = configurations(blocks)
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            for line in pool.map(table_row, configs, [seeds] * len(configs)):
                print(line, flush=True)
    else:
        for config in configs:
            print(table_row(config, seeds), flush=True)
    print(f"\n({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
