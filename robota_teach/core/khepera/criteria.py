"""Success criteria of the Khepera experiments, as pure functions over the ground truth of a run.

Each criterion reads only a :class:`GroundTruth` (the referee's view of one execution) and returns a
:class:`Verdict`; none knows anything about teachers or memories. The built-in ones:

- ``scared-of-light``: the paper's "forward when the light is off, backwards when it is on,
  and avoid bumping into obstacles in all cases";
- ``tidy-up``: every plastic object in the basket, nothing let go outside a container, no copper
  object in the basket;
- ``tidy-up-copper``: as ``tidy-up``, and every copper object in the cupboard;
- ``goal-without-collision``: the task ended at its goal and never collided;
- ``no-collision[:N]``: no collision in the first N steps (N: the step budget), not stalled.

docs/khepera-teaching.md gives the reasoning behind every threshold.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.ground_truth import GroundTruth
from robota_teach.core.khepera.limits import MAX_STEPS
from robota_teach.core.wording import count, unknown

MIN_SPEED_CM_S = 1.0
"""Scared of Light: net travel in the right direction, in cm per second spent in a lamp state:
30 cm in the 30 s of 200 discrete steps. Driving straight covers 6.7 cm/s in discrete steps
(1 cm in 0.15 s) and 8 cm/s continuously; 1 cm/s leaves room for avoiding and turning, none
for turning on the spot or dithering."""

MAX_WRONG_SHARE = 0.1
"""Scared of Light: travel the wrong way (forward with the lamp on, backward with it off) may be
at most this share of the travel the right way."""

MIN_STATE_SECONDS = 3.0
"""Scared of Light: a lamp state held for less time than this (20 discrete steps) is too short
to judge."""


@dataclass(frozen=True)
class Verdict:
    """Whether a run meets a criterion, why (one line), and what was measured."""

    success: bool
    reason: str
    measures: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Criterion:
    """A named criterion. ``placed`` says, from the object placement alone, whether the world
    is in the state the criterion asks for, so an execution that never ends by itself (a
    behaviour) can stop there; None for criteria that judge the whole run."""

    name: str
    summary: str
    judge: Callable[[GroundTruth, int], Verdict]
    placed: Callable[[Mapping[str, str], Mapping[str, str]], bool] | None = None


def scared_of_light(truth: GroundTruth, steps: int = 0) -> Verdict:
    """Forward while the lamp is off, backward while it is on, and no collision at all."""
    measures: dict[str, float] = {"collisions": float(truth.collisions)}
    judged = 0
    failures = []
    for lamp_on, word in ((False, "off"), (True, "on")):
        forward, backward, seconds = truth.travel(lamp_on)
        right, wrong = (backward, forward) if lamp_on else (forward, backward)
        measures[f"lamp_{word}_seconds"] = round(seconds, 3)
        measures[f"lamp_{word}_right_cm"] = round(right, 3)
        measures[f"lamp_{word}_wrong_cm"] = round(wrong, 3)
        if seconds < MIN_STATE_SECONDS:
            continue
        judged += 1
        way = "backward" if lamp_on else "forward"
        need = MIN_SPEED_CM_S * seconds
        if right - wrong < need:
            failures.append(f"with the lamp {word} it moved {right - wrong:.1f} cm net {way} in "
                            f"{seconds:.1f} s (needs {need:.1f})")
        elif wrong > MAX_WRONG_SHARE * right:
            failures.append(f"with the lamp {word} it moved {wrong:.1f} cm the wrong way "
                            f"against {right:.1f} cm {way}")
    if truth.collisions:
        failures.insert(0, count(truth.collisions, "collision"))
    if judged == 0:
        failures.append(f"no lamp state lasted {MIN_STATE_SECONDS:g} s")
    if failures:
        return Verdict(False, "; ".join(failures), measures)
    return Verdict(True, "moved the way the lamp says, without a collision", measures)


def tidy_placed(objects: Mapping[str, str], where: Mapping[str, str]) -> bool:
    """Tidy Up's placement: every plastic object in the basket, no copper one in it."""
    return all(where.get(oid) == "basket" if material == "plastic" else
               where.get(oid) != "basket" for oid, material in objects.items())


def copper_placed(objects: Mapping[str, str], where: Mapping[str, str]) -> bool:
    """The copper extension's placement: plastic in the basket, copper in the cupboard."""
    wanted = {"plastic": "basket", "copper": "cupboard"}
    return all(where.get(oid) == wanted[material] for oid, material in objects.items())


def _tidy_verdict(truth: GroundTruth, placed: Callable[[Mapping[str, str], Mapping[str, str]],
                                                     bool], wanted: Mapping[str, str]) -> Verdict:
    objects = truth.materials()
    where = truth.final_contents()
    outside = truth.drops_outside()
    measures = {"collisions": float(truth.collisions), "drops_outside": float(len(outside))}
    for material, container in wanted.items():
        mine = [o for o, m in objects.items() if m == material]
        measures[f"{material}_in_{container}"] = float(
            sum(where.get(o) == container for o in mine))
        measures[f"{material}_objects"] = float(len(mine))
    problems = []
    misplaced = sorted(o for o, m in objects.items()
                       if (m in wanted and where.get(o) != wanted[m])
                       or (m not in wanted and where.get(o) == "basket"))
    if misplaced:
        problems.append("not where they belong: " + ", ".join(
            f"{o} ({where.get(o, 'floor')})" for o in misplaced))
    if outside:
        counts = {o: outside.count(o) for o in dict.fromkeys(outside)}
        problems.append("let go outside a container: " + ", ".join(
            o if n == 1 else f"{o} ({n} times)" for o, n in counts.items()))
    if problems or not placed(objects, where):
        return Verdict(False, "; ".join(problems) or "not tidy", measures)
    return Verdict(True, "every object where it belongs, none dropped outside", measures)


def tidy_up(truth: GroundTruth, steps: int = 0) -> Verdict:
    return _tidy_verdict(truth, tidy_placed, {"plastic": "basket"})


def tidy_up_copper(truth: GroundTruth, steps: int = 0) -> Verdict:
    return _tidy_verdict(truth, copper_placed, {"plastic": "basket", "copper": "cupboard"})


def goal_without_collision(truth: GroundTruth, steps: int = 0) -> Verdict:
    measures = {"collisions": float(truth.collisions), "steps": float(len(truth.steps))}
    if truth.collisions:
        return Verdict(False, count(truth.collisions, "collision"), measures)
    if truth.outcome != "goal":
        return Verdict(False, f"ended by {truth.outcome!r}, not at the goal", measures)
    return Verdict(True, "reached the goal without a collision", measures)


def no_collision(truth: GroundTruth, steps: int) -> Verdict:
    """No bump during the first ``steps`` steps; a run that stalled fails (it stopped acting),
    one that ended at a goal or finished earlier succeeds if it never bumped."""
    first = truth.steps[:steps] if steps > 0 else truth.steps
    bumps = sum(1 for s in first if s.bumped)
    measures = {"collisions": float(bumps), "steps": float(len(first))}
    if bumps:
        return Verdict(False, f"{count(bumps, 'collision')} in the first "
                              f"{count(len(first), 'step')}", measures)
    if truth.outcome == "stalled":
        return Verdict(False, "stalled: stopped executing primitives", measures)
    return Verdict(True, f"no collision in {count(len(first), 'step')}", measures)


CRITERIA: dict[str, Criterion] = {c.name: c for c in (
    Criterion("scared-of-light", "forward while the lamp is off, backward while it is on, "
              "never a collision", scared_of_light),
    Criterion("tidy-up", "every plastic object in the basket, none let go outside, no copper "
              "in the basket", tidy_up, tidy_placed),
    Criterion("tidy-up-copper", "as tidy-up, and every copper object in the cupboard",
              tidy_up_copper, copper_placed),
    Criterion("goal-without-collision", "the task reached its goal without a collision",
              goal_without_collision),
    Criterion("no-collision", "no collision for N steps (no-collision:N; N defaults to the "
              "step budget), without stalling", no_collision),
)}

DEFAULT_TASK_CRITERION = "goal-without-collision"
"""For a competence taught by hand: a task is judged by its goal; a behaviour has none, so it is
judged by ``no-collision`` over the step budget."""


@dataclass(frozen=True)
class CriterionChoice:
    """A criterion and its parameter (N of ``no-collision:N``; 0 when not given)."""

    criterion: Criterion
    steps: int = 0

    @property
    def name(self) -> str:
        return self.criterion.name + (f":{self.steps}" if self.steps else "")



def parse_criterion(text: str) -> CriterionChoice:
    """``NAME`` or ``no-collision:N``; unknown names list the known ones."""
    name, sep, arg = text.partition(":")
    if name not in CRITERIA:
        raise ValidationError(unknown("criterion", text, CRITERIA, "criteria"))
    if not sep:
        return CriterionChoice(CRITERIA[name])
    if name != "no-collision":
        raise ValidationError(f"criterion {name!r} takes no parameter (got {text!r})")
    if not arg.isdigit() or not 1 <= int(arg) <= MAX_STEPS:
        raise ValidationError(f"no-collision:N needs N between 1 and {MAX_STEPS}, "
                              f"got {arg!r}")
    return CriterionChoice(CRITERIA[name], int(arg))


def judge(choice: CriterionChoice, truth: GroundTruth, budget: int) -> Verdict:
    """Judge ``truth`` by ``choice``; ``budget`` is N for a ``no-collision`` without one."""
    return choice.criterion.judge(truth, choice.steps or budget)


def describe_criteria() -> list[dict[str, str]]:
    """Every built-in criterion, for ``--help`` and ``evaluate --json``."""
    return [{"name": c.name, "summary": c.summary} for c in CRITERIA.values()]
