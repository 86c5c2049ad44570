"""Acceptance of the wheeled experiments: every vocabulary at three seeds, clean and noisy.

Each case teaches one built-in lesson in process (no store: the same world and fold the
commands use) and scores the learner as ``evaluate`` does. Thresholds: taught by a clean
teacher, every word right both ways and the landmarks' places within the stated bound; by a
teacher whose transmitter corrupts 30% of its words, at least 90% of the checks right. In every
case the learner keeps within the stated following distance of the teacher at every tick.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from robota_teach.app.wheeled import teach_in_process
from robota_teach.app.wheeled_eval import following
from robota_teach.core.events import encode
from robota_teach.core.wheeled import network
from robota_teach.core.wheeled.evaluation import (
    evaluate_places,
    evaluate_vocabulary,
    quiet_copy,
    travel_delays,
)
from robota_teach.core.wheeled.events import LeaderDriven
from robota_teach.core.wheeled.lesson_format import Lesson
from robota_teach.sim.wheeled.pilot import WAIT_AT
from robota_teach.sim.wheeled.world import WheeledWorld

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"


def taught(name: str, seed: int, noise: float | None = None) -> tuple[WheeledWorld, Lesson]:
    return teach_in_process(LESSONS / f"{name}.toml", seed, noise, keep_samples=True)


def assert_followed(world: WheeledWorld) -> None:
    follow = following(world.samples)
    assert follow["bound_cm"] == 80.0 and follow["within_bound"], follow
    assert follow["p95_cm"] <= 65.0, follow


@pytest.mark.slow
@pytest.mark.parametrize("noise", [0.0, 0.3])
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("lesson", ["wheeled-actions", "wheeled-compass", "wheeled-inclination",
                                    "wheeled-landmarks"])
def test_each_vocabulary_reaches_its_thresholds(lesson, seed, noise):
    world, plan = taught(lesson, seed, noise)
    net = quiet_copy(world.net)
    (kind,) = plan.teaching.vocabularies
    score = evaluate_vocabulary(net, world.vocabulary, kind)
    assert score["accuracy"] >= (1.0 if noise == 0 else 0.9), score["items"]
    assert_followed(world)
    if kind == "landmarks":
        arena = world.arena
        places = evaluate_places(net, world.vocabulary, network.place_code(world.started.settings),
                                 (arena.learner.x, arena.learner.y), arena.landmark_places())
        assert places["located"] == 3
        if noise == 0:
            assert places["within_bound"], places


@pytest.mark.slow
def test_the_tour_records_a_travel_time_as_measured():
    world, _lesson = taught("wheeled-tour", 1)
    assert_followed(world)
    timed = [(e.event, e.tick) for e in world.log]
    rows = travel_delays(quiet_copy(world.net), timed, world.arena.landmarks())
    recorded = [r for r in rows if r["recorded_s"] is not None and r["measured_mean_s"]]
    assert recorded
    assert min(abs(r["recorded_s"] - r["measured_mean_s"]) for r in recorded) <= 1.0


@pytest.mark.slow
def test_a_lesson_with_a_waiting_teacher_gives_the_same_bytes_for_the_same_seed():
    def bytes_of(seed: int) -> tuple[list[str], bytes, int]:
        world, _lesson = taught("wheeled-tour", seed)
        gaps = {s.tick: math.hypot(s.teacher.x - s.learner.x, s.teacher.y - s.learner.y)
                for s in world.samples}
        waits = sum(1 for e in world.log if isinstance(e.event, LeaderDriven)
                    and e.event.command == "stop" and gaps.get(e.tick - 1, 0.0) > WAIT_AT)
        return ([f"{e.tick}:{encode(e.event)}" for e in world.log],
                world.net.matrices_bytes(), waits)

    first = bytes_of(2)
    assert first[2] > 0  # the teacher waited for its learner
    assert bytes_of(2) == first
    assert bytes_of(3)[:2] != first[:2]
