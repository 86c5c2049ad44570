"""The lesson's teacher: demonstrates the items in rounds until the doll gets them all.

Round ``r`` demonstrates, once each, every item not yet known (all items while ``r <=
min_trials``), pausing after each trial so the doll's trace fades (at least the network's
memory span, so trials never associate with each other). Then, if the lesson checks, every
item is verified with learning paused (the paper's check press); teaching stops when all are
right. Rounds rather than one item at a time, because the noise of later items can erode what
earlier ones taught: checking everything each round catches that. ``trials`` overrides the
lesson with a fixed number of unchecked rounds (for the accuracy-vs-trials curve).

A check retrieves from the doll's own network, or from ``memory()`` when given: the network
the session's memory has (a session with dropped demonstrations remembers less than the doll
it drives saw).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from robota_teach.core.robota import network
from robota_teach.core.robota.events import (
    ConnectionsErased,
    DollTilted,
    ItemDemonstrated,
    KeyPressed,
    LessonCompleted,
    RetrievalChecked,
    SoundRecorded,
    TicksWaited,
)
from robota_teach.core.robota.lesson_format import Item, Lesson
from robota_teach.core.robota.retrieval import retrieve, score
from robota_teach.core.robota.units import TICK_MS, trigger_units
from robota_teach.sim.robota.demonstrator import noisy_trial
from robota_teach.sim.robota.world import RobotaWorld

Progress = Callable[[str, int, int], None]
Memory = Callable[[], Any]  # the network checks retrieve from


def teach(
    world: RobotaWorld, lesson: Lesson, rng: np.random.Generator,
    progress: Progress | None = None, trials: int | None = None, noise: float | None = None,
    memory: Memory | None = None,
) -> dict[str, Any]:
    plan = lesson.teaching
    rate = plan.noise if noise is None else noise
    for pair in plan.erase:
        world.act(ConnectionsErased(*pair))
    for word, key in sorted(lesson.vocabulary.items(), key=lambda wk: wk[1]):
        world.act(SoundRecorded(key, word))
    start_tick, start_presses = world.clock, _presses(world)
    per_item = {item.name: 0 for item in lesson.items}
    rounds = trials or plan.max_trials
    todo = list(lesson.items)
    for round_no in range(1, rounds + 1):
        if progress is not None:
            progress("teaching round", round_no - 1, rounds)
        for item in todo:
            per_item[item.name] += 1
            _demonstrate(world, lesson, item, rng, rate, per_item[item.name])
        if trials is not None or not plan.check:
            continue
        failing = [item for item in lesson.items
                   if not _checked(world, item, round_no, memory)]
        todo = list(lesson.items) if round_no < plan.min_trials else failing
        if not todo:
            break
    effort = {
        "demonstrations": sum(per_item.values()),
        "trials_per_item": per_item,
        "max_trials_per_item": max(per_item.values()),
        "rounds": round_no,
        "key_presses": _presses(world) - start_presses,
        "ticks": world.clock - start_tick,
        "seconds": (world.clock - start_tick) * TICK_MS / 1000,
        "noise": rate,
    }
    world.act(LessonCompleted(lesson.name, effort))
    if progress is not None:
        progress("teaching round", rounds, rounds)
    return effort


def _demonstrate(
    world: RobotaWorld, lesson: Lesson, item: Item, rng: np.random.Generator, rate: float,
    trial: int,
) -> None:
    kind, _, posture = item.trigger.partition(":")
    if kind == "tilt" and world.body.posture == posture:  # put the doll back first
        world.act(DollTilted("vertical" if posture == "horizontal" else "horizontal"))
        world.act(TicksWaited(max(lesson.teaching.pause, network.memory_ticks(world.net) + 1)))
    for tick, act in noisy_trial(item, world.clock, lesson.vocabulary, rate, lesson.keys, rng):
        world.act(act, tick)
    world.act(ItemDemonstrated(item.name, item.trigger, item.targets, item.delays, trial,
                               item.kind))
    world.act(TicksWaited(max(lesson.teaching.pause, network.memory_ticks(world.net) + 1)))


def _checked(world: RobotaWorld, item: Item, round_no: int, memory: Memory | None) -> bool:
    retrieved = check(world, item, None if memory is None else memory())
    ok = score(item.targets, item.delays, retrieved, item.kind).correct
    world.act(RetrievalChecked(item.name, item.trigger, ok,
                               tuple(unit for _t, unit in retrieved), round_no))
    return ok


def check(world: RobotaWorld, item: Item, net: Any = None) -> list[tuple[int, str]]:
    """Retrieve ``item``'s trigger from ``net`` (default: the doll's own network)."""
    return retrieve(world.net if net is None else net, trigger_units(item.trigger, world.keys))


def _presses(world: RobotaWorld) -> int:
    return sum(1 for e in world.log if isinstance(e.event, KeyPressed))
