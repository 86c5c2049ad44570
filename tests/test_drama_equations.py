"""Equations 1-4 as printed (the ``paper`` preset), checked against hand-computed values.

Notation as in docs/drama.md: the paper's ``tp_ij`` belongs to the connection j -> i (source j,
target i), stored at ``tp[j, i]``. lambda = 0.98, a = 1, T = 3, e = 0.005 (absolute), floor
0.002 (memory span 307 ticks). Every expected number below is written out, not recomputed by
the code under test.
"""

from __future__ import annotations

import pytest

from robota_teach.core.drama import DEVIATIONS, Drama, DramaParams
from robota_teach.core.errors import ValidationError

PAPER = DramaParams.preset("paper")
ROBUST = DramaParams.preset("robust")
LAMBDA = 0.98


def net_of(params: DramaParams, units: tuple[str, ...] = ("u:a", "u:b", "u:c")) -> Drama:
    return Drama(units, params)


def present(net: Drama, schedule: dict[int, list[str]], until: int | None = None,
            learn: bool = True) -> dict[int, list[str]]:
    """Tick the network from its clock, inputs at the given offsets; firings by offset."""
    start = net.clock
    end = until if until is not None else max(schedule) + 1
    fired = {}
    for offset in range(end):
        out = net.tick_named(schedule.get(offset, []), learn=learn)
        driven = [u for u in out if u not in schedule.get(offset, [])]
        if driven:
            fired[offset] = driven
    assert net.clock == start + end
    return fired


def tp_cf(net: Drama, src: str, dst: str) -> tuple[float, float]:
    tp, cf, _fixed = net.matrices()
    return float(tp[net.index(src), net.index(dst)]), float(cf[net.index(src), net.index(dst)])


def quiet(net: Drama) -> None:
    net.advance_idle(net.memory_ticks + 2)


def wire(net: Drama, *connections: tuple[str, str, float, float]) -> None:
    """Learned connections written directly: (src, dst, tp, cf)."""
    knowledge = net.export_params()
    knowledge["connections"] = tuple((s, d, tp, cf, False) for s, d, tp, cf in connections)
    net.load_params(knowledge)


# ------------------------------------------------------------------------------- presets
def test_presets_differ_exactly_in_the_named_deviations_and_the_tolerance():
    assert DramaParams() == ROBUST
    assert all(ROBUST.deviations().values()) and not any(PAPER.deviations().values())
    assert tuple(PAPER.deviations()) == DEVIATIONS
    assert (PAPER.e, ROBUST.e) == (0.005, 0.5)
    assert PAPER.preset_name() == "paper" and ROBUST.preset_name() == "robust"
    assert DramaParams(T=4.0).preset_name() == "custom"
    with pytest.raises(ValidationError, match="unknown DRAMA preset 'literal'"):
        DramaParams.preset("literal")
    with pytest.raises(ValidationError, match=r"e must be in \(0, 0.5\] ticks"):
        DramaParams(e=0.6)
    assert DramaParams(relative_e=False, e=0.6).e == 0.6  # absolute: any e in (0, 1)


def test_legacy_plain_rule_meant_both_eq1_and_eq2_plain():
    assert DramaParams.from_legacy({"robust_tp": False}).cf_confirming is False
    assert DramaParams.from_legacy({}) == ROBUST


# ------------------------------------------------------------------- eq. 1 and eq. 2
def test_eq1_first_sample_is_the_printed_ratio_target_over_source():
    net = net_of(PAPER)
    present(net, {0: ["u:a"], 10: ["u:b"]})
    # association at tick 10: y_b = 1 (new input), y_a = 0.98**10 = 0.8170728068875467
    # tp_ij = y_i / y_j on j -> i: tp(b -> a) = y_a / y_b, tp(a -> b) = y_b / y_a
    assert tp_cf(net, "u:b", "u:a") == pytest.approx((0.8170728068875467, 1.0), rel=1e-12)
    assert tp_cf(net, "u:a", "u:b") == pytest.approx((1.2238811420, 1.0), rel=1e-9)
    assert tp_cf(net, "u:a", "u:c") == (0.0, 0.0)


def test_eq1_is_a_running_mean_weighted_by_cf_and_eq2_adds_a_every_time():
    net = net_of(PAPER)
    for delay in (10, 12, 30):
        present(net, {0: ["u:a"], delay: ["u:b"]})
        quiet(net)
    # after 10: tp = 0.98**10 = 0.81707281, cf = 1
    # after 12: tp = (0.81707281 * 1 + 0.98**12) / 2 = (0.81707281 + 0.78471672) / 2
    #         = 0.80089476, cf = 2
    # after 30: tp = (0.80089476 * 2 + 0.98**30) / 3 = (1.60178953 + 0.54548432) / 3
    #         = 0.71575795, cf = 3 (the printed eq. 2 counts every association)
    tp, cf = tp_cf(net, "u:b", "u:a")
    assert tp == pytest.approx(0.71575795, abs=1e-8)
    assert cf == 3.0


def test_the_robust_rules_keep_a_disagreeing_sample_out_of_tp_and_cf():
    net = net_of(ROBUST)
    for delay in (10, 12, 30):
        present(net, {0: ["u:a"], delay: ["u:b"]})
        quiet(net)
    # flipped ratio: tp(a -> b) = y_a / y_b; 30 is 18 ticks off 10-12: the challenger takes it
    tp, cf = tp_cf(net, "u:a", "u:b")
    assert tp == pytest.approx(0.80089476, abs=1e-8)
    assert cf == 2.0
    state = net.export_params()
    challenger = {(c[0], c[1]): c[5:] for c in state["connections"]}[("u:a", "u:b")]
    assert challenger == pytest.approx((0.98**30, 1.0), rel=1e-12)


@pytest.mark.parametrize("name", ["cf_confirming", "robust_tp"])
def test_each_learning_deviation_alone(name):
    net = net_of(DramaParams.preset("paper", {name: True}))
    for delay in (10, 12, 30):
        present(net, {0: ["u:a"], delay: ["u:b"]})
        quiet(net)
    tp, cf = tp_cf(net, "u:b", "u:a")
    if name == "cf_confirming":  # tp averages all three, cf counts the two that agree
        assert (tp, cf) == (pytest.approx(0.71575795, abs=1e-8), 2.0)
    else:  # tp keeps 10 and 12, cf counts all three
        assert (tp, cf) == (pytest.approx(0.80089476, abs=1e-8), 3.0)


# ---------------------------------------------------------------------------- eq. 3
def test_eq3_input_sets_y_to_one_and_it_decays_along_the_self_connection():
    net = net_of(PAPER)
    net.tick_named(["u:a"])
    assert net.activation("u:a") == 1.0
    tp, _cf, _fixed = net.matrices()
    assert tp[0, 0] == LAMBDA  # tp_ii
    net.advance_idle(1)
    assert net.activation("u:a") == pytest.approx(0.98)
    net.advance_idle(9)
    assert net.activation("u:a") == pytest.approx(0.8170728068875467, rel=1e-12)
    net.advance_idle(297)  # age 307: 0.98**307 = 0.0020249 > floor 0.002
    assert net.activation("u:a") == pytest.approx(0.0020249, abs=1e-7)
    net.advance_idle(1)  # age 308: 0.98**308 = 0.0019844 <= floor: inactive
    assert net.activation("u:a") == 0.0


def test_eq3_an_excited_unit_is_at_one_then_decays():
    net = net_of(PAPER)
    wire(net, ("u:a", "u:b", 0.98**4, 1.0))
    fired = present(net, {0: ["u:a"]}, until=7)
    assert fired == {5: ["u:b"]}  # G reads y_a(t-1) = 0.98**4 at t = 5
    assert net.activation("u:b") == pytest.approx(0.98)  # excited at 5, one tick ago


# ---------------------------------------------------------------------------- eq. 4
def test_eq4_fires_at_the_literal_tick_after_y_j_t_minus_1():
    """tp = 0.98**10: |tp - y_j(t-1)| is 0 at t = 11 only; 0.01667 at t = 10, 0.01634 at 12."""
    net = net_of(PAPER)
    wire(net, ("u:a", "u:b", 0.98**10, 1.0))
    assert present(net, {0: ["u:a"]}, until=40) == {11: ["u:b"]}
    robust = net_of(ROBUST)
    wire(robust, ("u:a", "u:b", 0.98**10, 1.0))
    assert present(robust, {0: ["u:a"]}, until=40) == {10: ["u:b"]}  # fire_at_delay


def test_eq4_absolute_tolerance_at_its_boundary():
    """|tp - y| < e, e = 0.005: tp 0.0049 above 0.98**10 still fires at age 10 (t = 11);
    0.0051 above it fires nowhere (0.98**9 is 0.0116 further)."""
    inside, outside = net_of(PAPER), net_of(PAPER)
    wire(inside, ("u:a", "u:b", 0.98**10 + 0.0049, 1.0))
    wire(outside, ("u:a", "u:b", 0.98**10 + 0.0051, 1.0))
    assert present(inside, {0: ["u:a"]}, until=40) == {11: ["u:b"]}
    assert present(outside, {0: ["u:a"]}, until=40) == {}


def test_eq4_absolute_tolerance_spans_several_ticks_at_long_delays():
    """tp = 0.98**100 = 0.13262: neighbours 0.98**99 = 0.13533 and 0.98**101 = 0.12997 are
    within 0.005, 0.98**98 = 0.13809 and 0.98**102 = 0.12737 are not: ages 99-101 fire."""
    net = net_of(PAPER)
    wire(net, ("u:a", "u:b", 0.98**100, 1.0))
    fired = present(net, {0: ["u:a"]}, until=130)
    assert fired == {100: ["u:b"], 101: ["u:b"], 102: ["u:b"]}


def test_eq4_winner_take_all_over_the_active_sources():
    """b is fired by a (cf 3, age 10) and c (age 20): cf(c -> b) must beat max cf / T = 1."""
    for cf_c, expected in ((1.0, {11: ["u:b"]}), (1.01, {11: ["u:b"], 21: ["u:b"]})):
        net = net_of(PAPER)
        wire(net, ("u:a", "u:b", 0.98**10, 3.0), ("u:c", "u:b", 0.98**20, cf_c))
        assert present(net, {0: ["u:a", "u:c"]}, until=40, learn=False) == expected
    alone = net_of(PAPER)  # a inactive: c is the only active source into b
    wire(alone, ("u:a", "u:b", 0.98**10, 3.0), ("u:c", "u:b", 0.98**20, 1.0))
    assert present(alone, {0: ["u:c"]}, until=40) == {21: ["u:b"]}


def test_eq4_printed_orientation_recalls_backwards_in_time():
    """Taught a then b (10 ticks later): b recalls a 11 ticks after b; a recalls nothing,
    because tp(a -> b) = 0.98**-10 > 1 can never equal a decayed activation."""
    net = net_of(PAPER)
    present(net, {0: ["u:a"], 10: ["u:b"]})
    quiet(net)
    assert [(t, net.units[u]) for t, u in net.retrieve(["u:b"], 40)] == [(11, "u:a")]
    assert net.retrieve(["u:a"], 40) == []


def test_recalled_units_chain_as_printed_and_not_in_the_robust_reading():
    units = ("u:a", "u:b", "u:c")
    chained = net_of(PAPER, units)
    wire(chained, ("u:a", "u:b", 0.98**4, 1.0), ("u:b", "u:c", 0.98**4, 1.0))
    assert present(chained, {0: ["u:a"]}, until=20) == {5: ["u:b"], 10: ["u:c"]}
    cut = net_of(DramaParams.preset("paper", {"cues_are_inputs": True}), units)
    wire(cut, ("u:a", "u:b", 0.98**4, 1.0), ("u:b", "u:c", 0.98**4, 1.0))
    assert present(cut, {0: ["u:a"]}, until=20) == {5: ["u:b"]}


# ------------------------------------------------------------------------- memory span
@pytest.mark.parametrize("params", [PAPER, ROBUST], ids=["paper", "robust"])
def test_association_at_exactly_the_memory_span_and_none_one_tick_later(params):
    assert params.memory_ticks == 307
    at_span, beyond = net_of(params), net_of(params)
    present(at_span, {0: ["u:a"], 307: ["u:b"]})
    present(beyond, {0: ["u:a"], 308: ["u:b"]})
    # y_a = 0.98**307 = 0.0020249 at the association: the sample y_a / y_b sits on b -> a as
    # printed, on a -> b with the flipped ratio
    src, dst = ("u:b", "u:a") if params is PAPER else ("u:a", "u:b")
    assert tp_cf(at_span, src, dst) == (pytest.approx(0.0020249, abs=1e-7), 1.0)
    _tp, cf_beyond, _f = beyond.matrices()
    assert not cf_beyond.any()


def test_a_cue_fires_at_exactly_the_memory_span():
    """A recorded delay of 307 ticks fires at age 307; the cue has expired at 308."""
    net = net_of(ROBUST)
    wire(net, ("u:a", "u:b", 0.98**307, 1.0), ("u:a", "u:c", 0.98**308, 1.0))
    assert present(net, {0: ["u:a"]}, until=320) == {307: ["u:b"]}
