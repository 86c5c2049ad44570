"""Benchmark: the learned FindObject against its own teacher's rule, search by search.

Most capped tasks in Tidy Up are FindObject searches that run past their cap. This isolates
them: the lesson is taught at each teaching seed, then FindObject runs alone (gripper lowered
and open) in ``--worlds`` random worlds of the lesson's plastic-only room, once as learned and
once with the scripted teacher's rule (``find_action``) as the controller, from the same start
and simulator seed. Per teaching seed it prints the median search (primitives until the
canister sits between the fingers; ``--budget`` if never), the searches longer than the task's
cap, and the share of the learner's steps where the teacher would have done otherwise.

With ``--continuous`` both search in continuous steps (0.4 cm, about 2 degrees; a discrete
step lasts three of them), against the continuous cap; ``--lesson`` also takes a lesson file,
e.g. one whose FindObject is taught with the find-object option ``continuous = true``.

Run: python3 benchmarks/khepera_search.py [--teach-seeds 0-2] [--worlds 40] [--seed 7]
     [--lesson tidy-up|FILE.toml] [--budget 1500] [--continuous]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np
from khepera_seeds import seeds  # this folder's seed-table benchmark

from robota_teach.app import khepera
from robota_teach.app.khepera_eval import judging, session_task_caps, teaching_hierarchy
from robota_teach.app.khepera_trials import CONTINUOUS_STEP_FACTOR, step_caps
from robota_teach.app.khepera_world import World
from robota_teach.app.lessons import LESSON_DIR
from robota_teach.core.khepera.competences import GOAL_LABEL
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.sim.khepera import WorldSpec, random_world
from robota_teach.sim.khepera.teachers_tidy import find_action
from robota_teach.storage.store import EventStore

TASK = "FindObject"


def search(h: Hierarchy | None, spec: WorldSpec, seed: int, budget: int,
           continuous: bool = False) -> tuple[int, int]:
    """Primitives until the canister is between the fingers (``budget`` if never), and the
    steps where the teacher's rule would have chosen otherwise. ``h`` None: the teacher's rule
    drives."""
    world = World(spec, seed)
    for primitive in ("open_gripper", "lower_arm"):
        world.step(primitive)
    differ = 0
    for step in range(budget):
        state = [float(v) for v in world.state_vector()]
        if state[9] > 0.5:  # object_in_gripper
            return step, differ
        teacher = find_action(world.sim)
        action = teacher if h is None else h.choose(TASK, state)
        if action == GOAL_LABEL:  # the learner thinks it is there: it stays put
            action = "forward"
        differ += action != teacher
        world.step(action, continuous=continuous)
    return budget, differ


def measure(lesson: Path, teach_seed: int, worlds: int, seed: int, budget: int, folder: Path,
            continuous: bool = False) -> str:
    with EventStore.open(str(folder / f"{teach_seed}.db")) as store:
        report = khepera.run_lesson(store, lesson, None, teach_seed)
        info, h = teaching_hierarchy(store, report["session"])
        caps = session_task_caps(store, report["session"])
        cap = step_caps(continuous, caps)[1][TASK]
        template = judging(info, h, h.top or TASK, "tidy-up", None, False).template
    learned, taught, differ = [], [], 0
    for i in range(worlds):
        rng = np.random.default_rng([seed, i])
        spec = random_world(template, rng)
        sim_seed = int(rng.integers(2**31))
        steps, wrong = search(h, spec, sim_seed, budget, continuous)
        learned.append(steps)
        differ += wrong
        taught.append(search(None, spec, sim_seed, budget, continuous)[0])
    return (f"{teach_seed:10d} | {cap:4d} | {statistics.median(learned):7.0f} | "
            f"{sum(s > cap for s in learned):3d} of {worlds} | "
            f"{statistics.median(taught):7.0f} | {sum(s > cap for s in taught):3d} of {worlds} | "
            f"{differ / max(1, sum(learned)):6.1%}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--teach-seeds", default="0-2")
    parser.add_argument("--worlds", type=int, default=40)
    parser.add_argument("--seed", type=int, default=7, help="seed of the random worlds")
    parser.add_argument("--lesson", default="tidy-up",
                        help="a built-in lesson's name or a lesson file")
    parser.add_argument("--budget", type=int, default=1500,
                        help="most primitives per search (3 times that with --continuous)")
    parser.add_argument("--continuous", action="store_true",
                        help="search in continuous steps (the cap 3 times the discrete one)")
    args = parser.parse_args()
    lesson = Path(args.lesson) if args.lesson.endswith(".toml") else \
        LESSON_DIR / f"khepera-{args.lesson}.toml"
    budget = args.budget * (CONTINUOUS_STEP_FACTOR if args.continuous else 1)
    mode = "continuous" if args.continuous else "discrete"
    print(f"{TASK} alone in {args.worlds} random worlds of {args.lesson} (seed {args.seed}); "
          f"searches in {mode} primitives")
    print("teach seed |  cap | learned | over cap   | teacher | over cap   | steps the "
          "teacher would do otherwise")
    with tempfile.TemporaryDirectory() as tmp:
        for ts in seeds(args.teach_seeds):
            print(measure(lesson, ts, args.worlds, args.seed, budget, Path(tmp),
                          args.continuous), flush=True)


if __name__ == "__main__":
    main()
