"""Benchmark: the four Khepera lessons at many teaching seeds, each evaluated at several seeds.

For every lesson and teaching seed the lesson is taught into a fresh SQLite database, then
evaluated with ``--trials`` trials at every evaluation seed (the lesson's own criterion; for
the copper extension also Tidy Up alone, with the ``tidy-up`` criterion). Prints one table per
lesson (rows: teaching seeds, columns: evaluation seeds, cells: success rate) with the minimum
and the threshold it must meet, the pooled rate of all cells with its 95 % interval and the
number of cells expected below the threshold by sampling alone at that rate, then the teaching
budget in the paper's terms.

Run: python3 benchmarks/khepera_seeds.py [--teach-seeds 0-9] [--eval-seeds 100-102]
     [--trials 50] [--jobs 2] [--lessons tidy-up,tidy-up-copper] [--continuous]
It is CPU-heavy (the full table took 36 minutes with --jobs 2 on 2 shared cores): use ``nice``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from robota_teach.app import khepera
from robota_teach.app.lessons import LESSON_DIR
from robota_teach.core.stats import chance_below, wilson_interval
from robota_teach.storage.store import EventStore

THRESHOLDS = {"scared-of-light": 0.90, "scared-of-light-flat": 0.90, "tidy-up": 0.85,
              "tidy-up-copper": 0.80, "tidy-up-copper/tidy-up": 0.85}
LESSONS = ("scared-of-light", "scared-of-light-flat", "tidy-up", "tidy-up-copper")


def seeds(text: str) -> list[int]:
    """``0-9`` or ``100,101``."""
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def measure(lesson: str, teach_seed: int, eval_seeds: list[int], trials: int, jobs: int,
            folder: Path, continuous: bool = False) -> dict[str, object]:
    with EventStore.open(str(folder / f"{lesson}-{teach_seed}.db")) as store:
        report = khepera.run_lesson(store, LESSON_DIR / f"khepera-{lesson}.toml", None,
                                    teach_seed)
        session = report["session"]
        cells: dict[str, dict[int, dict[str, object]]] = {lesson: {}}
        if lesson == "tidy-up-copper":
            cells["tidy-up-copper/tidy-up"] = {}
        for es in eval_seeds:
            cells[lesson][es] = khepera.evaluate(store, session, None, trials, es, jobs=jobs,
                                                 continuous=continuous)
            if lesson == "tidy-up-copper":
                cells["tidy-up-copper/tidy-up"][es] = khepera.evaluate(
                    store, session, None, trials, es, criterion="tidy-up", jobs=jobs,
                    continuous=continuous)
    return {"budget": report["budget_summary"], "cells": cells}


def row(cells: dict[int, dict[str, object]]) -> str:
    """One teaching seed's cells as they come: rate, bumps and capped share per seed."""
    return ", ".join(f"{c['success_rate']:.0%} ({c['collisions']} bumps, "
                     f"{float(c['capped_share']):.1%} capped)"  # type: ignore[arg-type]
                     for c in cells.values())


def table(name: str, rows: dict[int, dict[int, dict[str, object]]], eval_seeds: list[int]
          ) -> list[str]:
    need = THRESHOLDS[name]
    lines = [f"\n{name} (success rate; every cell must be >= {need:.0%})",
             "teach seed | " + " | ".join(f"eval {s}" for s in eval_seeds)
             + " | collisions | capped share"]
    rates = []
    for ts, cells in rows.items():
        rate = [float(cells[s]["success_rate"]) for s in eval_seeds]  # type: ignore[arg-type]
        rates += rate
        bumps = sum(int(cells[s]["collisions"]) for s in eval_seeds)  # type: ignore[call-overload]
        capped = statistics.mean(float(cells[s]["capped_share"])  # type: ignore[arg-type]
                                 for s in eval_seeds)
        lines.append(f"{ts:10d} | " + " | ".join(f"{r:7.0%}" for r in rate)
                     + f" | {bumps:10d} | {capped:12.1%}")
    below = sum(r < need for r in rates)
    lines.append(f"min {min(rates):.0%}, median {statistics.median(rates):.0%}, "
                 f"{below} of {len(rates)} cells below {need:.0%}")
    lines.append(pooled_line(list(rows.values()), eval_seeds, need))
    return lines


def pooled_line(rows: list[dict[int, dict[str, object]]], eval_seeds: list[int],
                need: float) -> str:
    """All cells pooled, with the 95 % interval, and how many cells would miss ``need`` by
    chance alone if every cell had the pooled rate (binomial sampling of its trials)."""
    cells = [r[s] for r in rows for s in eval_seeds]
    successes = sum(int(c["successes"]) for c in cells)  # type: ignore[call-overload]
    trials = sum(int(c["trials"]) for c in cells)  # type: ignore[call-overload]
    per_cell = int(cells[0]["trials"])  # type: ignore[call-overload]
    rate = successes / trials
    low, high = wilson_interval(successes, trials)
    miss = chance_below(rate, per_cell, math.ceil(need * per_cell - 1e-9))
    return (f"pooled {rate:.1%} ({successes}/{trials}, 95% interval {low:.1%}-{high:.1%}); "
            f"at that rate a {per_cell}-trial cell falls below {need:.0%} by chance with "
            f"probability {miss:.1%}: {miss * len(cells):.1f} of {len(cells)} cells expected")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--teach-seeds", default="0-9")
    parser.add_argument("--eval-seeds", default="100-102")
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--lessons", default=",".join(LESSONS))
    parser.add_argument("--continuous", action="store_true",
                        help="evaluate in continuous mode (run and evaluate --continuous)")
    args = parser.parse_args()
    teach_seeds, eval_seeds = seeds(args.teach_seeds), seeds(args.eval_seeds)
    results: dict[str, dict[int, dict[int, dict[str, object]]]] = {}
    budgets: dict[str, dict[int, dict[str, Any]]] = {}
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for lesson in args.lessons.split(","):
            for ts in teach_seeds:
                out = measure(lesson, ts, eval_seeds, args.trials, args.jobs, Path(tmp),
                              args.continuous)
                budgets.setdefault(lesson, {})[ts] = out["budget"]  # type: ignore[assignment]
                for name, cells in out["cells"].items():  # type: ignore[attr-defined]
                    results.setdefault(name, {})[ts] = cells
                    print(f"{name} teaching seed {ts}: {row(cells)} "
                          f"({time.perf_counter() - start:.0f} s)", flush=True)
    for name, rows in results.items():
        print("\n".join(table(name, rows, eval_seeds)))
    print("\nteaching budget (paper, Tidy Up: 7 steps, <= 3 scaffolds per task, "
          "<= 15 moulding episodes per scaffold)")
    for lesson, per_seed in budgets.items():
        worst_s = max(int(b["max_scaffolds_per_competence"]) for b in per_seed.values())
        worst_e = max(int(b["max_episodes_per_scaffold"]) for b in per_seed.values())
        moulds = [int(b["moulds"]) for b in per_seed.values()]
        steps = next(iter(per_seed.values()))["steps"]
        print(f"{lesson}: {steps} steps, at most {worst_s} scaffolds per competence, at most "
              f"{worst_e} episodes per scaffold, {min(moulds)}-{max(moulds)} moulds")


if __name__ == "__main__":
    main()
