"""The simulated doll: detectors forward only changes, motors follow the network, noise."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import robota_teach.core.all_events  # noqa: F401
from robota_teach.core.robota.events import (
    ActuatorChanged,
    DemonstratorMoved,
    KeyPressed,
    SensorChanged,
    TicksWaited,
)
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.body import ARM_UP_TICKS, HEAD_RETURN_TICKS, Body
from robota_teach.sim.robota.detectors import EventDetectors
from robota_teach.sim.robota.noise import corrupt


def world(**settings: object):
    from robota_teach.sim.robota.world import RobotaWorld

    return RobotaWorld(SessionStarted("s", "robota", 0, settings={"keys": 8, **settings}))


def bits(w, kind):
    return [(e.tick, e.event.unit, e.event.value) for e in w.log if isinstance(e.event, kind)]


def test_detectors_forward_only_changes():
    det = EventDetectors()
    changes = det.forward([(0, "key:1", 1), (1, "key:1", 1), (2, "key:1", 0), (3, "key:1", 0),
                           (4, "tilt:vertical", 1)])
    assert changes == [(0, "key:1", 1), (2, "key:1", 0)]


def test_mirror_imitation_left_hand_waves_right_arm_up_then_down():
    w = world()
    w.act(DemonstratorMoved("hand-left"))
    w.act(TicksWaited(20))
    assert bits(w, SensorChanged) == [(0, "ir:chest_right", 1), (4, "ir:chest_right", 0)]
    assert bits(w, ActuatorChanged) == [(1, "motor:arm_right", 1),
                                        (1 + ARM_UP_TICKS, "motor:arm_right", 0)]


def test_head_follows_glasses_and_returns_to_centre():
    w = world()
    w.act(DemonstratorMoved("look-left"))
    w.act(TicksWaited(3))
    w.act(DemonstratorMoved("look-right"))
    w.act(TicksWaited(30))
    assert bits(w, ActuatorChanged) == [
        (1, "motor:head_left", 1), (5, "motor:head_left", 0), (5, "motor:head_right", 1),
        (5 + HEAD_RETURN_TICKS, "motor:head_right", 0)]


def test_without_predefined_wiring_the_doll_does_not_mirror():
    w = world(imitation=False)
    w.act(DemonstratorMoved("hand-right"))
    w.act(TicksWaited(20))
    assert bits(w, ActuatorChanged) == []
    assert bits(w, SensorChanged)[0] == (0, "ir:chest_left", 1)


def test_a_taught_key_does_not_replay_while_teaching_but_does_in_a_run():
    from robota_teach.core.robota.network import quiet_copy
    from robota_teach.sim.robota.world import RobotaWorld

    w = world()
    w.act(DemonstratorMoved("hand-right"), 0)
    w.act(DemonstratorMoved("look-right"), 30)
    w.act(KeyPressed(3), 40)
    w.act(TicksWaited(400))
    start = w.clock
    w.act(KeyPressed(3))
    w.act(TicksWaited(100))
    assert [b for b in bits(w, ActuatorChanged) if b[0] >= start] == []  # teaching: no replay
    started = SessionStarted("s.run1", "robota", 0, "run", "s", {"keys": 8})
    performer = RobotaWorld.for_run(started, quiet_copy(w.net), {}, "key:3")
    performer.act(KeyPressed(3))
    performer.act(TicksWaited(100))
    rises = [(t, u) for t, u, v in bits(performer, ActuatorChanged) if v == 1]
    assert [u for _t, u in rises] == ["motor:arm_left", "motor:head_right"]
    assert rises[1][0] - rises[0][0] == 30


def test_body_extends_a_bit_that_is_still_on():
    body = Body()
    assert body.key_pressed(0, 1) == [(0, "key:1", 1)]
    assert body.key_pressed(1, 1) == []
    assert body.due(10) == [(3, "key:1", 0)]


def test_noise_is_seeded_and_corrupts_about_the_given_fraction():
    acts = [(10 * n, KeyPressed(1 + n % 8)) for n in range(2000)]
    a = corrupt(acts, 0.3, 8, np.random.default_rng(5))
    b = corrupt(acts, 0.3, 8, np.random.default_rng(5))
    assert a == b
    assert corrupt(acts, 0.0, 8, np.random.default_rng(5)) == acts
    kept = {(t, e) for t, e in acts}
    untouched = sum(1 for item in a if item in kept)
    extras = sum(1 for _t, e in a if isinstance(e, DemonstratorMoved))
    corrupted = len(acts) - (untouched - extras)
    assert 0.25 < corrupted / len(acts) < 0.40  # extras keep their act: counted as corrupted


def _stored(log):
    from robota_teach.core.events import StoredEvent

    return [StoredEvent(n + 1, "s", n + 1, e.event.event_type, e.event.schema_version, e.tick,
                        "", e.event) for n, e in enumerate(log)]


ACT_CHOICES = [DemonstratorMoved(m) for m in ("hand-left", "hand-right", "look-left")] + [
    KeyPressed(1), KeyPressed(2), TicksWaited(7), TicksWaited(40), TicksWaited(350)]


def new_session_world(preset: str):
    from robota_teach.app.robota import settings_for
    from robota_teach.sim.robota.world import RobotaWorld

    return RobotaWorld(SessionStarted("s", "robota", 0, settings=settings_for(8, preset=preset)))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.sampled_from(ACT_CHOICES), min_size=1, max_size=25),
       st.lists(st.integers(0, 24), max_size=4),
       st.sampled_from(["before presets", "robust", "paper"]))
def test_replaying_at_any_split_continues_exactly_like_one_world(acts, splits, kind):
    """Sessions from before presets (motors not inputs) and new ones of either preset."""
    from robota_teach.core.robota import fold as fold_module
    from robota_teach.sim.robota.world import RobotaWorld

    make = world if kind == "before presets" else (lambda: new_session_world(kind))
    whole = make()
    for act in acts:
        whole.act(act)
    pieces = make()
    for n, act in enumerate(acts):
        if n in splits:  # a new command: rebuild from what was stored so far
            pieces = RobotaWorld.replay(_stored(pieces.log))
        pieces.act(act)
    assert pieces.log == whole.log
    assert pieces.matrices_bytes() == whole.matrices_bytes()
    folded = fold_module.fold(_stored(whole.log)).net.matrices_bytes()
    assert folded == whole.matrices_bytes()
