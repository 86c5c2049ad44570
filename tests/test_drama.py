"""DRAMA network (robota_teach.core.drama) on synthetic detector-bit traces.

A demonstration is a list of (tick, unit name) events, tick 0 being its first event. Between
demonstrations the teacher waits out the memory span, as docs/drama.md prescribes.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from robota_teach.core.drama import Drama, DramaParams
from robota_teach.core.errors import NotFoundError, ValidationError

Trace = list[tuple[int, str]]

ACTIONS = ("act:arm_left", "act:arm_right", "act:head_left", "act:head_right", "act:tilt")
WORDS = ("you", "i", "touch", "move", "foot", "hand", "head", "arm", "left", "right")
SENTENCES = {
    "touch:foot_left": ("you", "touch", "foot", "left"),
    "touch:foot_right": ("you", "touch", "foot", "right"),
    "touch:hand_left": ("you", "touch", "hand", "left"),
    "touch:hand_right": ("you", "touch", "hand", "right"),
    "ir:glasses_left": ("i", "move", "head", "left"),
    "ir:glasses_right": ("i", "move", "head", "right"),
    "ir:chest_left": ("i", "move", "arm", "right"),
    "ir:chest_right": ("i", "move", "arm", "left"),
}


def teach(net: Drama, trace: Trace, recall: bool = True) -> None:
    """Feed one demonstration, then wait until its trace has decayed away."""
    by_tick: dict[int, list[str]] = {}
    for t, unit in trace:
        by_tick.setdefault(t, []).append(unit)
    start = net.clock
    for t in sorted(by_tick):
        net.advance_idle(start + t - net.clock, recall=recall)
        net.tick_named(by_tick[t], recall=recall)
    net.advance_idle(net.memory_ticks + 1, recall=recall)


def recalled(net: Drama, trigger: str, modality: str) -> list[tuple[int, str]]:
    fired = net.retrieve([net.index(trigger)])
    return [(t, net.units[u]) for t, u in fired if net.modality(u) == modality]


def matches(got: list[tuple[int, str]], wanted: Trace) -> bool:
    """Same units in the same order, and every delay between neighbours within one tick."""
    if [u for _, u in got] != [u for _, u in wanted]:
        return False
    gaps = zip(np.diff([t for t, _ in got]), np.diff([t for t, _ in wanted]), strict=True)
    return all(abs(int(g) - int(w)) <= 1 for g, w in gaps)


def random_sequences(rng: np.random.Generator, count: int) -> dict[str, Trace]:
    """count key -> (actions then the key) traces, 2-4 distinct actions, delays 10-60 ticks."""
    lessons: dict[str, Trace] = {}
    for k in range(count):
        length = int(rng.integers(2, 5))
        units = [str(u) for u in rng.choice(ACTIONS, size=length, replace=False)]
        t, trace = 0, []
        for unit in units:
            trace.append((t, unit))
            t += int(rng.integers(10, 61))
        lessons[f"key:{k}"] = [*trace, (t, f"key:{k}")]
    return lessons


def sentence_traces(rng: np.random.Generator) -> dict[str, Trace]:
    lessons: dict[str, Trace] = {}
    for percept, words in SENTENCES.items():
        t, trace = 0, [(0, percept)]
        for word in words:
            t += int(rng.integers(10, 41))
            trace.append((t, f"key:{word}"))
        lessons[percept] = trace
    return lessons


def action_net(keys: int) -> Drama:
    return Drama([*ACTIONS, *(f"key:{k}" for k in range(keys))])


def sentence_net() -> Drama:
    return Drama([*SENTENCES, *(f"key:{w}" for w in WORDS)])


# ------------------------------------------------------------------ the two experiments
def test_experiment1_keys_retrieve_sequences_in_order_with_their_delays() -> None:
    lessons = random_sequences(np.random.default_rng(1), 8)
    net = action_net(8)
    for _ in range(3):
        for trace in lessons.values():
            teach(net, trace)
    ok = [matches(recalled(net, key, "act"), trace[:-1]) for key, trace in lessons.items()]
    assert all(ok), f"not all 8 sequences retrieved after 3 demonstrations: {ok}"
    first = next(iter(lessons))
    got = recalled(net, first, "act")
    assert [t - got[0][0] for t, _ in got] == [t for t, _ in lessons[first][:-1]]


def test_experiment1_delays_across_the_whole_range_are_exact() -> None:
    """Delays of 10..60 ticks (0.5 s to 3 s at 50 ms) are reproduced to the tick."""
    net = action_net(1)
    for delay in range(10, 61, 7):
        trace = [(0, "act:arm_left"), (delay, "act:head_right"), (delay + 60, "key:0")]
        net.load_params(Drama(net.units).export_params())
        teach(net, trace)
        got = recalled(net, "key:0", "act")
        assert [u for _, u in got] == ["act:arm_left", "act:head_right"]
        assert got[1][0] - got[0][0] == delay


def test_experiment2_percept_retrieves_words_in_grammatical_order() -> None:
    lessons = sentence_traces(np.random.default_rng(2))
    net = sentence_net()
    for _ in range(3):
        for trace in lessons.values():
            teach(net, trace)
    for percept, trace in lessons.items():
        got = recalled(net, percept, "key")
        assert matches(got, trace[1:]), (percept, got)
        assert [t for t, _ in got] == [t for t, _ in trace[1:]]  # eq. 4 forward: exact delays


def test_recalled_units_do_not_chain_into_other_lessons() -> None:
    """A unit shared by two lessons, recalled by one key, does not continue the other lesson."""
    net = action_net(2)
    teach(net, [(0, "act:arm_left"), (20, "act:tilt"), (40, "key:0")])
    teach(net, [(0, "act:head_left"), (30, "act:arm_left"), (50, "key:1")])
    # act:arm_left, as a cue, predicts act:tilt 20 ticks later (lesson 1); recalled, it does not
    assert [u for _, u in recalled(net, "key:1", "act")] == ["act:head_left", "act:arm_left"]
    assert "act:tilt" in [u for _, u in recalled(net, "act:arm_left", "act")]


def test_retrieve_leaves_the_network_untouched() -> None:
    lessons = random_sequences(np.random.default_rng(10), 2)
    net = action_net(2)
    for trace in lessons.values():
        teach(net, trace)
    net.tick_named(["act:tilt"])
    before, digest = net.to_state(), net.matrices_digest()
    first = net.retrieve(["key:0"])
    assert net.retrieve(["key:0"]) == first != []
    assert net.to_state() == before and net.matrices_digest() == digest


def test_recall_off_leaves_only_the_fixed_reflexes() -> None:
    net = mirror_net()
    teach(net, [(0, "ir:chest_right"), (25, "ir:chest_left"), (40, "key:1")])
    assert recalled(net, "key:1", "ir") == [(1, "ir:chest_right"), (26, "ir:chest_left")]
    out = [net.tick_named(["key:1"] if t == 0 else [], recall=False) for t in range(30)]
    assert out[0] == ["key:1"] and not any(out[1:])
    out = [net.tick_named(["ir:chest_left"] if t == 0 else [], recall=False) for t in range(3)]
    assert out == [["ir:chest_left"], ["arm:right_up"], []]


def test_capacity_32_keys() -> None:
    lessons = random_sequences(np.random.default_rng(3), 32)
    net = action_net(32)
    for _ in range(3):
        for trace in lessons.values():
            teach(net, trace)
    ok = [matches(recalled(net, key, "act"), trace[:-1]) for key, trace in lessons.items()]
    assert sum(ok) / len(ok) >= 0.95


# Noise: the one noise model is the demonstrator's (robota_teach/sim/robota/noise.py); the 30%
# noise experiment runs on the doll, in tests/test_robota_experiments.py.


# ---------------------------------------------------- fixed connections, erase, transfer
def mirror_net() -> Drama:
    net = Drama(["ir:chest_left", "ir:chest_right", "arm:right_up", "arm:right_down",
                 "arm:left_up", "key:1"])
    net.set_fixed("ir:chest_left", "arm:right_up", delay=1)
    net.set_fixed("arm:right_up", "arm:right_down", delay=10)
    return net


def test_fixed_connections_drive_their_targets_without_learning() -> None:
    net = mirror_net()
    before = net.matrices_bytes()
    fired = {}
    for t in range(15):
        out = net.tick_named(["ir:chest_left"] if t == 0 else [])
        fired.update({u: t for u in out})
    assert fired == {"ir:chest_left": 0, "arm:right_up": 1, "arm:right_down": 11}
    assert net.matrices_bytes() == before
    assert net.is_fixed("ir:chest_left", "arm:right_up")
    assert not net.is_fixed("arm:right_up", "ir:chest_left")


def test_learning_never_changes_fixed_connections() -> None:
    net = mirror_net()
    fixed = {c for c in net.connections() if c.fixed}
    teach(net, [(0, "ir:chest_left"), (3, "arm:right_up"), (20, "key:1")])
    assert {c for c in net.connections() if c.fixed} == fixed
    assert any(not c.fixed for c in net.connections())


def test_erase_stops_mirroring_and_load_restores_it() -> None:
    net = mirror_net()
    wiring = net.export_params()
    assert net.erase("ir", "arm") == 1
    assert net.retrieve(["ir:chest_left"], 20) == []
    net.load_params(wiring, replace=False)
    got = [(t, net.units[u]) for t, u in net.retrieve(["ir:chest_left"], 20)]
    assert got == [(1, "arm:right_up"), (11, "arm:right_down")]


def test_erase_blocks_relearning_until_allowed() -> None:
    net = action_net(1)
    trace = [(0, "act:arm_left"), (20, "act:tilt"), (40, "key:0")]
    net.erase("act", "key")
    teach(net, trace)
    assert net.erased_pairs == (("act", "key"),)
    assert not [c for c in net.connections() if "key:0" in (c.src, c.dst)]
    assert recalled(net, "key:0", "act") == []
    net.allow("act", "key")
    teach(net, trace)
    assert matches(recalled(net, "key:0", "act"), trace[:-1])


def test_transfer_to_a_network_with_other_unit_order() -> None:
    lessons = random_sequences(np.random.default_rng(8), 8)
    net = action_net(8)
    for trace in lessons.values():
        teach(net, trace)
    other = Drama(list(reversed(net.units)))
    other.load_params(json.loads(json.dumps(net.export_params())))
    for key, trace in lessons.items():
        assert recalled(other, key, "act") == recalled(net, key, "act")
        assert matches(recalled(other, key, "act"), trace[:-1])


def test_bad_knowledge_is_rejected_and_leaves_network_unchanged() -> None:
    net = mirror_net()
    before = net.matrices_bytes()
    knowledge = net.export_params()
    with pytest.raises(ValidationError, match="decay"):
        Drama(net.units, DramaParams(decay=0.9)).load_params(knowledge)
    bad = dict(knowledge, connections=(*knowledge["connections"], ("ir:nose", "key:1", 1, 1,
                                                                      False)))
    with pytest.raises(ValidationError, match="ir:nose"):
        net.load_params(bad)
    assert net.matrices_bytes() == before
    net.load_params(bad, strict=False)
    assert net.matrices_bytes() == before


def test_bad_input_raises_clear_errors() -> None:
    with pytest.raises(ValidationError, match="duplicate"):
        Drama(["key:1", "key:1"])
    with pytest.raises(ValidationError, match="T must"):
        DramaParams(T=1.0)
    net = action_net(1)
    with pytest.raises(NotFoundError, match="key:9"):
        net.index("key:9")
    with pytest.raises(NotFoundError, match="out of range"):
        net.tick([99])
    with pytest.raises(NotFoundError, match="modality"):
        net.erase("act", "nose")
    with pytest.raises(ValidationError, match="delay"):
        net.set_fixed("act:tilt", "key:0", delay=net.memory_ticks + 1)


# ------------------------------------------------------------------------ determinism
def random_session(net: Drama, seed: int, ticks: int) -> list[list[int]]:
    rng = np.random.default_rng(seed)
    outputs = []
    for _ in range(ticks):
        inputs = [int(rng.integers(len(net.units)))] if rng.random() < 0.08 else []
        outputs.append(net.tick(inputs))
    return outputs


def test_same_inputs_give_byte_identical_matrices() -> None:
    a, b = mirror_net(), mirror_net()
    assert random_session(a, 11, 3000) == random_session(b, 11, 3000)
    assert a.matrices_bytes() == b.matrices_bytes()
    c = mirror_net()
    random_session(c, 12, 3000)
    assert c.matrices_digest() != a.matrices_digest()


def test_state_round_trip_continues_identically() -> None:
    net = mirror_net()
    random_session(net, 13, 1500)
    state = json.loads(json.dumps(net.to_state()))
    copy = Drama.from_state(state)
    assert copy.matrices_bytes() == net.matrices_bytes()
    assert copy.to_state() == net.to_state()
    assert random_session(copy, 14, 1500) == random_session(net, 14, 1500)
    assert copy.matrices_bytes() == net.matrices_bytes()


def test_copy_is_independent_and_learns_like_the_original() -> None:
    net = mirror_net()
    random_session(net, 15, 500)
    twin = net.copy()
    assert random_session(twin, 16, 800) == random_session(net, 16, 800)
    assert twin.matrices_bytes() == net.matrices_bytes()
    assert twin.to_state() == net.to_state()
    before = net.matrices_digest()
    random_session(twin, 17, 800)
    assert net.matrices_digest() == before != twin.matrices_digest()


def test_advance_idle_equals_ticking_even_during_recall() -> None:
    lessons = random_sequences(np.random.default_rng(9), 4)
    net = action_net(4)
    for trace in lessons.values():
        teach(net, trace)
    net.set_fixed("act:tilt", "act:arm_left", delay=5)
    stepped = net.copy()
    for n in (0, 1, 37, 400, 5000):
        net.tick_named(["key:2"])
        stepped.tick_named(["key:2"])
        start = net.clock
        jumped = net.advance_idle(n)
        ticked = [(start + k, u) for k in range(n) for u in stepped.tick([])]
        assert jumped == ticked
        assert net.to_state() == stepped.to_state()
    assert any(jumped)
