"""Sampling uncertainty of success rates measured over independent trials.

An evaluation's success rate is a binomial proportion: 50 trials at a true rate of 86 % give
anything from about 76 to 94 %. These functions say how far a measured rate can be trusted and
how often a cell of a seed table falls below a threshold by chance alone.
"""

from __future__ import annotations

import math

LEVEL = 0.95
"""The confidence of the intervals reported."""
Z_95 = 1.959963984540054
"""The standard normal quantile of a two-sided 95 % interval."""


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of a proportion (95 % by default).

    Unlike the normal approximation it stays inside [0, 1] and is sound at 0 or all successes.
    """
    if trials <= 0:
        raise ValueError("trials must be positive")
    if not 0 <= successes <= trials:
        raise ValueError("successes must lie between 0 and trials")
    p = successes / trials
    z2 = z * z
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = z / (1 + z2 / trials) * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials))
    low = 0.0 if successes == 0 else centre - half  # exact at the ends, where the
    high = 1.0 if successes == trials else centre + half  # float sum misses by an ulp
    return low, high


def success_interval(successes: int, trials: int) -> dict[str, float]:
    """A success rate's 95 % Wilson interval as an evaluation reports it."""
    low, high = wilson_interval(successes, trials)
    return {"level": LEVEL, "low": low, "high": high}


def chance_below(rate: float, trials: int, needed: int) -> float:
    """P(fewer than ``needed`` successes in ``trials`` trials at success ``rate``): how often
    a cell of that many trials misses a threshold of ``needed`` by chance alone."""
    if not 0.0 <= rate <= 1.0:
        raise ValueError("rate must lie between 0 and 1")
    return sum(math.comb(trials, k) * rate ** k * (1 - rate) ** (trials - k)
               for k in range(max(0, min(needed, trials + 1))))


def interval_text(interval: dict[str, float]) -> str:
    """An evaluation's ``success_interval`` for people: ``0.738-0.930 (95%, Wilson)``."""
    return f"{interval['low']:.3f}-{interval['high']:.3f} ({interval['level']:.0%}, Wilson)"
