"""The association rule of DRAMA (equations 1 and 2, docs/drama.md), vectorised.

Per connection j -> i the network keeps four numbers:

- tp: the time parameter, the running mean of eq. 1 of the activation ratio, weighted by cf / a;
- cf: the confidence factor, ``cf += a`` (eq. 2). As printed, at every association; with
  ``cf_confirming`` only when the association *confirms* tp, i.e. its delay is within
  ``learn_tolerance`` ticks of the recorded one;
- tp_alt, cf_alt: a challenger (``robust_tp``). A sample that disagrees with tp feeds the
  challenger instead of the mean (eq. 1 and 2 applied to it); a sample that fits neither
  weakens the challenger by a, or seeds it when empty. Once the challenger holds more
  confidence than tp, the two swap.

With both switches, cf counts the temporally consistent co-activations: a unit that turns up in
a trace at random moments (noise: extra, wrong or re-fired events) keeps a low cf and loses the
winner-take-all of eq. 4, and scattered samples cannot move tp. With neither, this is the
printed rule: every association adds a to cf and its sample to the mean of tp.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from robota_teach.core.drama._params import DramaParams

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


class Slots(NamedTuple):
    """The four numbers of a batch of connections (parallel arrays)."""

    tp: FloatArray
    cf: FloatArray
    tp_alt: FloatArray
    cf_alt: FloatArray


def associate(old: FloatArray, sample: FloatArray, params: DramaParams,
              log_decay: float) -> FloatArray:
    """New values of a batch of connections after one association each.

    ``old`` has shape (4, k): rows tp, cf, tp_alt, cf_alt (the ``Slots`` order); ``sample`` the
    k activation ratios y_j / y_i. Returns the new (4, k) array.
    """
    a = params.a
    new = old.copy()
    tp, cf, tpa, cfa = new  # views into ``new``
    empty = cf <= 0
    log_sample = np.log(sample)
    agree = ~empty
    near = agree
    if params.robust_tp or params.cf_confirming:
        near = agree & _near(log_sample, tp, params, log_decay)
    if params.robust_tp:
        agree = near
    counted = (near | empty) if params.cf_confirming else np.ones_like(empty)
    tp[agree] = _mean(tp[agree], cf[agree] / a, sample[agree])  # eq. 1
    tp[empty] = sample[empty]
    cf[counted] += a  # eq. 2
    other = np.flatnonzero(~(empty | agree))
    if other.size:
        _challenge(new, other, sample, log_sample, params, log_decay)
    return new


def _challenge(new: FloatArray, idx: IntArray, sample: FloatArray, log_sample: FloatArray,
               params: DramaParams, log_decay: float) -> None:
    """Samples that disagree with tp: feed, seed or weaken the challenger; swap if it wins."""
    a = params.a
    tp, cf, tpa, cfa = (row[idx] for row in new)
    s = sample[idx]
    challenge = (cfa > 0) & _near(log_sample[idx], tpa, params, log_decay)
    seed = ~challenge & (cfa <= 0)
    weaken = ~challenge & (cfa > 0)
    tpa[challenge] = _mean(tpa[challenge], cfa[challenge] / a, s[challenge])
    tpa[seed] = s[seed]
    cfa[challenge | seed] += a
    cfa[weaken] -= a
    gone = cfa <= a * 1e-9
    tpa[gone] = 0.0
    cfa[gone] = 0.0
    swap = cfa > cf
    tp[swap], tpa[swap] = tpa[swap], tp[swap]
    cf[swap], cfa[swap] = cfa[swap], cf[swap]
    for row, values in zip(new, (tp, cf, tpa, cfa), strict=True):
        row[idx] = values


def _near(log_sample: FloatArray, ref: FloatArray, params: DramaParams,
          log_decay: float) -> BoolArray:
    """Whether each sample's delay is within learn_tolerance ticks of the reference's."""
    safe = np.where(ref > 0, ref, 1.0)
    gap = np.abs(log_sample - np.log(safe)) / abs(log_decay)
    near: BoolArray = (ref > 0) & (gap <= params.learn_tolerance)
    return near


def _mean(value: FloatArray, weight: FloatArray, sample: FloatArray) -> FloatArray:
    """Eq. 1: running mean of the activation ratio, weighted by the samples already held."""
    mean: FloatArray = (value * weight + sample) / (weight + 1.0)
    return mean
