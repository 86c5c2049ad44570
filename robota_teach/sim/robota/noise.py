"""The noisy demonstrator's noise model.

Each act of a trial (a movement, a touch, a tilt, a key press) is corrupted with probability
``rate``, independently. A corrupted act suffers one fault, chosen with equal odds among those
that apply to it (a key press: all three; any other act: ``extra`` or ``jitter``):

- ``wrong``: a wrong key is pressed instead (any other key of the keyboard);
- ``extra``: it is kept, and a spurious extra movement (one of the four, at random) is made at
  a tick drawn uniformly over the trial (from its first act to its last);
- ``jitter``: its tick is moved by a non-zero amount drawn uniformly from
  ``-MAX_JITTER..MAX_JITTER`` ticks.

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
FAULTS = ("wrong", "extra", "jitter")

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
        faults = FAULTS if isinstance(act, KeyPressed) else FAULTS[1:]
        fault = faults[int(rng.integers(len(faults)))]
        if fault == "wrong":
            out.append((tick, _wrong(act, keys, rng)))
        elif fault == "extra":
            when = int(rng.integers(first, last + 1))
            out += [(tick, act), (when, DemonstratorMoved(_pick(MOVES, rng)))]
        else:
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
