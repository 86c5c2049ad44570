"""The noisy demonstrator: the one noise model of every Robota lesson, test and benchmark.

Each act of a trial (a movement, a touch, a tilt, a key press) is corrupted with probability
``rate``, independently. A corrupted act suffers one of four faults, equally likely:

- ``wrong``: another act of its kind is made instead (another key, movement or switch; a tilt
  becomes a touch of a random switch, the doll having only two postures);
- ``dropped``: the act is not made at all;
- ``extra``: it is made, and a spurious movement (one of the four, at random) is made too, at
  a tick drawn uniformly over the trial (from its first act to its last);
- ``jitter``: its tick is moved by a non-zero amount drawn uniformly from
  ``-MAX_JITTER..MAX_JITTER`` ticks (0.15 s at most).

Randomness comes only from the numpy Generator passed in. Acts pushed onto an occupied tick
are later moved to the next free tick by the world (the demonstrator does one thing a tick).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from robota_teach.core.events import DomainEvent
from robota_teach.core.robota.events import (
    DemonstratorMoved,
    DollTilted,
    KeyPressed,
    SwitchTouched,
)
from robota_teach.core.robota.units import MOVES, SWITCHES

MAX_JITTER = 3
FAULTS = ("wrong", "dropped", "extra", "jitter")

TimedAct = tuple[int, DomainEvent]


def corrupt(
    acts: list[TimedAct], rate: float, keys: int, rng: np.random.Generator
) -> list[TimedAct]:
    """The acts as a noisy demonstrator performs them, sorted by tick."""
    if rate <= 0:
        return list(acts)
    out: list[TimedAct] = []
    first, last = min(t for t, _a in acts), max(t for t, _a in acts)
    for tick, act in acts:
        if rng.random() >= rate:
            out.append((tick, act))
            continue
        fault = FAULTS[int(rng.integers(len(FAULTS)))]
        if fault == "wrong":
            out.append((tick, _wrong(act, keys, rng)))
        elif fault == "extra":
            when = int(rng.integers(first, last + 1))
            out += [(tick, act), (when, DemonstratorMoved(_pick(MOVES, rng)))]
        elif fault == "jitter":
            shift = int(rng.integers(1, MAX_JITTER + 1)) * (1 if rng.random() < 0.5 else -1)
            out.append((max(0, tick + shift), act))
    return sorted(out, key=lambda item: item[0])


def _wrong(act: DomainEvent, keys: int, rng: np.random.Generator) -> DomainEvent:
    if isinstance(act, KeyPressed):
        others = [k for k in range(1, keys + 1) if k != act.key] or [act.key]
        return replace(act, key=others[int(rng.integers(len(others)))])
    if isinstance(act, DemonstratorMoved):
        return replace(act, move=_pick([m for m in MOVES if m != act.move], rng))
    if isinstance(act, SwitchTouched):
        return replace(act, switch=_pick([s for s in SWITCHES if s != act.switch], rng))
    if isinstance(act, DollTilted):
        return SwitchTouched(_pick(SWITCHES, rng))
    return act


def _pick(options: tuple[str, ...] | list[str], rng: np.random.Generator) -> str:
    return options[int(rng.integers(len(options)))]
