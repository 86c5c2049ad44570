"""Acceptance: the paper's two experiments, noise, and capacity, end to end."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from robota_teach.app import robota as app
from robota_teach.core.robota.lesson_format import Lesson, parse_lesson
from robota_teach.core.robota.retrieval import retrieve, score
from robota_teach.core.robota.units import trigger_units
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"


def lesson(name: str) -> Lesson:
    path = LESSONS / f"{name}.toml"
    return parse_lesson(path.read_text(), path.name)


def test_experiment_1_eight_sequences_in_order_within_one_tick_after_three_demos(store):
    report = app.run_lesson(store, LESSONS / "robota-sequences.toml", None, None)
    effort = report["effort"]
    assert effort["max_trials_per_item"] <= 3
    assert effort["demonstrations"] >= 8 and effort["key_presses"] >= 8 and effort["ticks"] > 0
    result = app.evaluate(store, "robota-sequences")
    assert (result["trials"], result["successes"]) == (8, 8)
    assert result["max_delay_error_ticks"] <= 1
    taught = lesson("robota-sequences")
    spans = [d for item in taught.items for d in item.delays]
    assert min(spans) == 10 and max(spans) == 60  # 0.5 s to 3 s at 50 ms a tick
    run = app.run(store, "robota-sequences", "key:5", None)
    assert [a["unit"] for a in run["actions"]] == list(taught.items[4].targets)
    ticks = [a["tick"] for a in run["actions"]]
    gaps = [b - a for a, b in zip(ticks, ticks[1:], strict=False)]
    assert gaps == list(taught.items[4].delays)


def test_experiment_2_sentences_come_back_in_grammatical_order(store):
    app.run_lesson(store, LESSONS / "robota-sentences.toml", None, None)
    result = app.evaluate(store, "robota-sentences")
    assert result["trials"] == 10 and result["success_rate"] == 1.0
    spoken = app.run(store, "robota-sentences", "show:look-right", None)
    assert [w["word"] for w in spoken["words"]] == ["I", "move", "head", "right"]
    assert [s["text"] for s in spoken["slots_played"]] == ["I", "move", "head", "right"]


def test_32_key_capacity_lesson_retrieves_at_least_95_percent(store):
    app.run_lesson(store, LESSONS / "robota-32-keys.toml", None, None)
    result = app.evaluate(store, "robota-32-keys")
    assert result["trials"] == 32 and result["success_rate"] >= 0.95


def _noisy_accuracy(name: str, seeds: range, drama: dict | None = None) -> tuple[float, int]:
    """Accuracy at 30% noise of a lesson taught as `lesson run` does into new sessions."""
    base = lesson(name)
    plan = dataclasses.replace(base.teaching, noise=0.3, max_trials=10)
    noisy = dataclasses.replace(base, teaching=plan)
    settings = app.settings_for(base.keys, drama)
    right = total = most = 0
    for seed in seeds:
        world = RobotaWorld(SessionStarted("n", "robota", seed, settings=settings))
        effort = teach(world, noisy, np.random.default_rng(seed))
        most = max(most, effort["max_trials_per_item"])
        for item in noisy.items:
            got = retrieve(world.net, trigger_units(item.trigger, world.keys))
            right += score(item.targets, item.delays, got, item.kind).correct
            total += 1
    return right / total, most


def test_thirty_percent_noise_still_gives_ninety_percent_within_ten_trials():
    for name in ("robota-sequences", "robota-sentences"):
        accuracy, most = _noisy_accuracy(name, range(6))
        assert most <= 10
        assert accuracy >= 0.9, (name, accuracy)


def test_noisy_lesson_through_the_app_is_recorded_and_seeded(store, tmp_path):
    text = (LESSONS / "robota-sequences.toml").read_text()
    noisy = tmp_path / "noisy.toml"
    noisy.write_text(text.replace("noise = 0.0", "noise = 0.3").replace("max_trials = 3",
                                                                        "max_trials = 10"))
    first = app.run_lesson(store, noisy, "a", seed=7)
    second = app.run_lesson(store, noisy, "b", seed=7)
    assert first["effort"] == second["effort"] and first["effort"]["noise"] == 0.3
    assert [e.event for e in store.read_stream("a")][1:] == [
        e.event for e in store.read_stream("b")][1:]


def _noisy_counts(drama: dict, seeds: range) -> tuple[int, int]:
    right = 0
    for name in ("robota-sequences", "robota-sentences"):
        accuracy, _most = _noisy_accuracy(name, seeds, drama)
        right += round(accuracy * len(lesson(name).items) * len(seeds))
    return right, 18 * len(seeds)


def test_the_noise_rules_are_what_the_noise_figures_rest_on():
    """At 30% noise (seeds 0-2), the robust preset gets 53 of 54 items; without counting only
    confirming samples in cf, or without the challenger, the same teaching does far worse."""
    seeds = range(3)
    assert _noisy_counts({}, seeds) == (53, 54)
    assert _noisy_counts({"cf_confirming": False}, seeds) == (30, 54)
    assert _noisy_counts({"robust_tp": False}, seeds) == (22, 54)


@pytest.mark.slow
def test_the_paper_preset_fails_both_experiments_as_documented():
    """docs/robota-experiments.md, "The paper preset": 0 of 8 sequences, 0 of 10 sentences,
    each item taught the most trials the lessons allow (3)."""
    for name in ("robota-sequences", "robota-sentences"):
        base = lesson(name)
        settings = app.settings_for(base.keys, preset="paper")
        world = RobotaWorld(SessionStarted("p", "robota", base.seed, settings=settings))
        effort = teach(world, base, np.random.default_rng(base.seed))
        assert effort["max_trials_per_item"] == 3
        right = [score(item.targets, item.delays, retrieve(world.net, trigger_units(
            item.trigger, world.keys)), item.kind).correct for item in base.items]
        assert sum(right) == 0, name
