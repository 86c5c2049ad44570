"""The scripted demonstrator: the acts that teach one lesson item, optionally noisy.

A sequence trial: the demonstrator makes the item's movements with the taught delays, then
presses the item's key ``press_after`` ticks after the last one. A sentence trial: the
demonstrator touches the switch, tilts the doll or moves (the trigger), then presses the words'
keys one after the other, ``gap`` ticks apart. With a noise rate the acts are corrupted as
:mod:`.noise` describes. The demonstrator reads the lesson (ground truth); the doll only its
sensors.
"""

from __future__ import annotations

import numpy as np

from robota_teach.core.events import DomainEvent
from robota_teach.core.robota.events import (
    DemonstratorMoved,
    DollTilted,
    KeyPressed,
    SwitchTouched,
)
from robota_teach.core.robota.lesson_format import Item
from robota_teach.core.robota.units import detail
from robota_teach.sim.robota.noise import TimedAct, corrupt


def trigger_act(trigger: str) -> DomainEvent:
    """The demonstrator's act that presents a (non-key) trigger."""
    kind, _, arg = trigger.partition(":")
    if kind == "touch":
        return SwitchTouched(arg)
    if kind == "show":
        return DemonstratorMoved(arg)
    if kind == "tilt":
        return DollTilted(arg)
    return KeyPressed(int(arg))


def trial_acts(item: Item, start: int, vocabulary: dict[str, int]) -> list[TimedAct]:
    """The acts of one clean trial of ``item``, starting at tick ``start``."""
    acts: list[TimedAct] = []
    tick = start
    if item.kind == "sequence":
        for n, move in enumerate(item.moves):
            if n:
                tick += item.delays[n - 1]
            acts.append((tick, DemonstratorMoved(move)))
        acts.append((tick + item.press_after, KeyPressed(int(detail(item.trigger)))))
        return acts
    acts.append((tick, trigger_act(item.trigger)))
    for word, gap in zip(item.words, item.delays, strict=True):
        tick += gap
        acts.append((tick, KeyPressed(vocabulary[word])))
    return acts


def noisy_trial(
    item: Item, start: int, vocabulary: dict[str, int], noise: float, keys: int,
    rng: np.random.Generator,
) -> list[TimedAct]:
    return corrupt(trial_acts(item, start, vocabulary), noise, keys, rng)
