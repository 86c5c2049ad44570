"""Success-rate uncertainty: the Wilson interval and the chance of a cell missing a threshold."""

import math

import pytest

from robota_teach.core.stats import chance_below, success_interval, wilson_interval


@pytest.mark.parametrize(("successes", "trials", "low", "high"), [
    (0, 10, 0.0, 0.2775),  # published reference values of the Wilson score interval
    (5, 10, 0.2366, 0.7634),
    (43, 50, 0.7381, 0.9305),
    (10, 10, 0.7225, 1.0),
])
def test_wilson_interval_matches_reference_values(successes, trials, low, high):
    lo, hi = wilson_interval(successes, trials)
    assert lo == pytest.approx(low, abs=5e-5)
    assert hi == pytest.approx(high, abs=5e-5)


def test_wilson_interval_is_exact_at_the_ends_and_holds_the_rate():
    assert wilson_interval(0, 50)[0] == 0.0
    assert wilson_interval(50, 50)[1] == 1.0
    for k in range(51):
        lo, hi = wilson_interval(k, 50)
        assert 0.0 <= lo <= k / 50 <= hi <= 1.0


def test_wilson_interval_narrows_with_more_trials():
    narrow = wilson_interval(430, 500)
    wide = wilson_interval(43, 50)
    assert narrow[1] - narrow[0] < (wide[1] - wide[0]) / 3


@pytest.mark.parametrize(("successes", "trials"), [(1, 0), (-1, 10), (11, 10)])
def test_wilson_interval_refuses_impossible_counts(successes, trials):
    with pytest.raises(ValueError):
        wilson_interval(successes, trials)


def test_chance_below_is_the_binomial_lower_tail():
    # 2 trials at 0.5: P(0 successes) = 1/4, P(fewer than 2) = 3/4
    assert chance_below(0.5, 2, 1) == pytest.approx(0.25)
    assert chance_below(0.5, 2, 2) == pytest.approx(0.75)
    assert chance_below(0.9, 50, 0) == 0.0
    assert chance_below(0.9, 50, 51) == pytest.approx(1.0)
    expected = sum(math.comb(50, k) * 0.86 ** k * 0.14 ** (50 - k) for k in range(40))
    assert chance_below(0.86, 50, 40) == pytest.approx(expected)
    assert chance_below(0.86, 50, 40) > chance_below(0.90, 50, 40)


def test_chance_below_refuses_a_rate_outside_0_1():
    with pytest.raises(ValueError):
        chance_below(1.2, 50, 40)


def test_success_interval_is_the_wilson_interval_with_its_level():
    low, high = wilson_interval(43, 50)
    assert success_interval(43, 50) == {"level": 0.95, "low": low, "high": high}
