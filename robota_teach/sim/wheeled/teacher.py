"""The lesson's teacher robot: each vocabulary in rounds until the learner knows it.

For each vocabulary of the lesson, in order, the teacher robot is configured to name that
vocabulary's percepts by itself (``TeacherConfigured``: its fixed percept -> radio
connections, and its transmitter's noise); the action words it says as it drives. It teaches
one round at a time (see :mod:`.protocols`); from round ``min_rounds`` on, if the lesson checks,
it checks the vocabulary with learning paused (``VocabularyChecked``) and moves on once every
word is right both ways (and, for the landmarks, once the places their words recall are within
the stated bound). Then come the rounds of the landmark tour, if any.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from robota_teach.core.robota.events import LessonCompleted
from robota_teach.core.wheeled.evaluation import evaluate_places, evaluate_vocabulary, quiet_copy
from robota_teach.core.wheeled.events import RadioSent, TeacherConfigured, VocabularyChecked
from robota_teach.core.wheeled.lesson_format import Lesson
from robota_teach.core.wheeled.network import place_code
from robota_teach.core.wheeled.units import seconds
from robota_teach.sim.wheeled import protocols
from robota_teach.sim.wheeled.pilot import Pilot
from robota_teach.sim.wheeled.world import WheeledWorld

Progress = Callable[[str, int, int], None]
ROUNDS: dict[str, Callable[[Pilot, np.random.Generator], None]] = {
    "actions": protocols.actions_round,
    "compass": protocols.compass_round,
    "inclination": protocols.inclination_round,
    "landmarks": protocols.landmarks_round,
}


def teach(world: WheeledWorld, lesson: Lesson, rng: np.random.Generator,
          progress: Progress | None = None) -> dict[str, Any]:
    plan = lesson.teaching
    start, said = world.clock, _words(world)
    per: dict[str, dict[str, Any]] = {}
    for kind in plan.vocabularies:
        begun, words = world.clock, _words(world)
        world.act(TeacherConfigured(() if kind == "actions" else (kind,), plan.noise))
        # Naming its actions, the teacher never pauses for the learner: an unnamed stop and
        # start inside a named move would blur what the words mean.
        pilot = Pilot(world, speak_actions=kind == "actions", waits=kind != "actions")
        rounds = 0
        for rounds in range(1, plan.rounds + 1):
            if progress is not None:
                progress(f"teaching {kind}", rounds - 1, plan.rounds)
            ROUNDS[kind](pilot, rng)
            if plan.check and rounds >= plan.min_rounds and _checked(world, kind, rounds):
                break
        per[kind] = {"rounds": rounds, "words": _words(world) - words,
                     "seconds": seconds(world.clock - begun)}
    if plan.tour:
        begun = world.clock
        world.act(TeacherConfigured((), plan.noise))
        pilot = Pilot(world)
        for n in range(plan.tour):
            if progress is not None:
                progress("landmark tour", n, plan.tour)
            protocols.tour_round(pilot, rng)
        per["tour"] = {"rounds": plan.tour, "words": 0, "seconds": seconds(world.clock - begun)}
    effort = {
        "vocabularies": per,
        "rounds": sum(v["rounds"] for v in per.values()),
        "words": _words(world) - said,
        "seconds": seconds(world.clock - start),
        "noise": plan.noise,
    }
    world.act(LessonCompleted(lesson.name, effort))
    return effort


def _checked(world: WheeledWorld, kind: str, round_no: int) -> bool:
    """Every word right both ways (and, for the landmarks, their places within the bound)."""
    net = quiet_copy(world.net)
    result = evaluate_vocabulary(net, world.vocabulary, kind)
    world.act(VocabularyChecked(kind, round_no, result["correct"], result["checks"]))
    if kind == "landmarks":
        arena = world.arena
        places = evaluate_places(net, world.vocabulary, place_code(world.started.settings),
                                 (arena.learner.x, arena.learner.y), arena.landmark_places())
        if not places["within_bound"]:
            return False
    return bool(result["correct"] == result["checks"])


def _words(world: WheeledWorld) -> int:
    return sum(1 for e in world.log if isinstance(e.event, RadioSent)
               and e.event.sender == "teacher" and e.event.fault != "dropped")
