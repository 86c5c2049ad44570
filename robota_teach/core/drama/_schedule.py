"""When a source fires its targets: the first condition of eq. 4, in ticks (see docs/drama.md).

A *schedule* maps an age of the source (ticks since it fired) to the targets that fire at that
age. Fixed connections have one from their delays; a cue's learned connections have one built
from its row of tp and cf, rebuilt only when that row changes, so a tick costs a dictionary
lookup per active unit instead of a scan of the matrices.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from robota_teach.core.drama._params import DramaParams

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


class Schedule(NamedTuple):
    """What a source fires: ``fire[age]`` = targets at that age of the source; ``ages`` sorted."""

    ages: tuple[int, ...]
    fire: dict[int, tuple[int, ...]]

    @classmethod
    def of(cls, fire: dict[int, tuple[int, ...]]) -> Schedule:
        return cls(tuple(sorted(fire)), fire)


NOTHING = Schedule((), {})


def cue_schedule(tp_row: FloatArray, cf_row: FloatArray, fixed_row: npt.NDArray[np.bool_],
                 params: DramaParams, log_decay: float, memory: int) -> Schedule:
    """When (at which age of the cue) each winning learned target of the cue fires.

    Winners: learned connections whose cf beats the cue's strongest one divided by T (the
    winner-take-all of eq. 4, taken over the cue's own connections). Signed delays
    s = log(tp) / log(decay): s > 0 forward (the target followed the cue), s < 0 backward (it
    preceded the cue). If any winner is backward the cue recalls its whole episode in its
    original order, from the oldest element, starting one tick after the cue:
    offset = s - min(s) + 1. Otherwise targets fire when the cue's age equals s, which is
    eq. 4 read literally.
    """
    idx = np.flatnonzero((cf_row > 0) & ~fixed_row)
    if idx.size == 0:
        return NOTHING
    cf = cf_row[idx]
    win = idx[cf > cf.max() / params.T]
    s = np.log(tp_row[win]) / log_decay
    offsets = s - s.min() + 1.0 if s.min() < 0 else s
    return Schedule.of(group_by_tick(win, offsets, params.e, memory))


def group_by_tick(
    targets: IntArray, offsets: FloatArray, e: float, memory: int
) -> dict[int, tuple[int, ...]]:
    """Eq. 4, first condition, in ticks: target fires at the integer k with -e <= k - o < e."""
    ticks = np.ceil(offsets - e)
    hit = (ticks < offsets + e) & (ticks >= 0) & (ticks <= memory)
    ticks, chosen = ticks[hit].astype(np.intp), targets[hit]
    order = np.lexsort((chosen, ticks))
    ticks, chosen = ticks[order], chosen[order]
    ages, starts = np.unique(ticks, return_index=True)
    bounds = [*starts.tolist(), len(ticks)]
    members = chosen.tolist()
    return {
        age: tuple(members[bounds[k]:bounds[k + 1]]) for k, age in enumerate(ages.tolist())
    }
