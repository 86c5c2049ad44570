"""The association rule of DRAMA (equations 1 and 2 as settled in docs/drama.md), vectorised.

Per connection j -> i the network keeps four numbers:

- tp: the time parameter, the running mean of eq. 1 of the activation ratio, weighted by cf / a;
- cf: the confidence factor, ``cf += a`` (eq. 2) each time an association *confirms* tp, i.e.
  its delay is within ``learn_tolerance`` ticks of the recorded one;
- tp_alt, cf_alt: a challenger. A sample that disagrees with tp feeds the challenger instead
  (eq. 1 and 2 applied to it); a sample that fits neither weakens the challenger by a, or seeds
  it when empty. Once the challenger holds more confidence than tp, the two swap.

So cf counts the temporally consistent co-activations: a unit that turns up in a trace at
random moments (noise: extra, wrong or re-fired events) keeps a low cf and loses the
winner-take-all of eq. 4, and scattered samples cannot move tp. ``robust_tp=False`` gives the
plain paper rule (every association confirms: cf counts all, tp averages all).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from robota_teach.core.drama_params import DramaParams

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class Slots(NamedTuple):
    """The four numbers of a batch of connections (parallel arrays)."""

    tp: FloatArray
    cf: FloatArray
    tp_alt: FloatArray
    cf_alt: FloatArray


def associate(old: Slots, sample: FloatArray, params: DramaParams, log_decay: float) -> Slots:
    """New values of the connections ``old`` after one association with ratios ``sample``."""
    tp, cf, tpa, cfa = old
    a = params.a
    empty = cf <= 0
    agree = ~empty & (_near(sample, tp, params, log_decay) | (not params.robust_tp))
    other = ~empty & ~agree
    challenge = other & (cfa > 0) & _near(sample, tpa, params, log_decay)
    stray = other & ~challenge
    seed_alt = stray & (cfa <= 0)
    weaken_alt = stray & (cfa > 0)

    new_tp = np.where(empty, sample, np.where(agree, _mean(tp, cf / a, sample), tp))
    new_cf = np.where(empty | agree, cf + a, cf)
    new_tpa = np.where(challenge, _mean(tpa, cfa / a, sample), np.where(seed_alt, sample, tpa))
    new_cfa = np.where(challenge | seed_alt, cfa + a, np.where(weaken_alt, cfa - a, cfa))
    gone = new_cfa <= a * 1e-9
    new_tpa = np.where(gone, 0.0, new_tpa)
    new_cfa = np.where(gone, 0.0, new_cfa)

    swap = new_cfa > new_cf
    return Slots(
        tp=np.where(swap, new_tpa, new_tp),
        cf=np.where(swap, new_cfa, new_cf),
        tp_alt=np.where(swap, new_tp, new_tpa),
        cf_alt=np.where(swap, new_cf, new_cfa),
    )


def _near(sample: FloatArray, ref: FloatArray, params: DramaParams, log_decay: float) -> BoolArray:
    """Whether each sample's delay is within learn_tolerance ticks of the reference's."""
    safe = np.where(ref > 0, ref, 1.0)
    gap = np.abs(np.log(sample) - np.log(safe)) / abs(log_decay)
    near: BoolArray = (ref > 0) & (gap <= params.learn_tolerance)
    return near


def _mean(value: FloatArray, weight: FloatArray, sample: FloatArray) -> FloatArray:
    """Eq. 1: running mean of the activation ratio, weighted by the samples already held."""
    mean: FloatArray = (value * weight + sample) / (weight + 1.0)
    return mean
