"""The wheeled robots' simulator: sensing, reflexes, following, radio, noise, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robota_teach.app.wheeled import settings_for
from robota_teach.app.wheeled_eval import FOLLOW_BOUND_CM
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent, encode
from robota_teach.core.session import SessionStarted
from robota_teach.core.wheeled import fold
from robota_teach.core.wheeled.events import (
    LeaderDriven,
    LearnerActed,
    LearnerSensed,
    RadioSent,
    TeacherActed,
    TeacherConfigured,
    TimePassed,
    WordSpoken,
)
from robota_teach.core.wheeled.place import PlaceCode
from robota_teach.sim.wheeled.arena import Pose, parse_arena
from robota_teach.sim.wheeled.noise import FAULTS, transmit
from robota_teach.sim.wheeled.pilot import RESUME_AT, WAIT_AT, Pilot
from robota_teach.sim.wheeled.protocols import compass_round, landmarks_round
from robota_teach.sim.wheeled.sensing import Detector, beacon_state, compass_point
from robota_teach.sim.wheeled.world import ReplayMismatchError, WheeledWorld


def world(seed: int = 0, arena: str = "hill-arena") -> WheeledWorld:
    return WheeledWorld(SessionStarted("s", "wheeled", seed, settings=settings_for(arena)))


def rises(w: WheeledWorld, kind: type, prefix: str = "") -> list[tuple[int, str]]:
    return [(e.tick, e.event.unit) for e in w.log if isinstance(e.event, kind)
            and e.event.value == 1 and e.event.unit.startswith(prefix)]


def stored(w: WheeledWorld) -> list[StoredEvent]:
    return [StoredEvent(n + 1, "s", n + 1, e.event.event_type, e.event.schema_version, e.tick,
                        "", e.event) for n, e in enumerate(w.log)]


def test_a_detector_forwards_only_changes_in_unit_order():
    d = Detector({"a:x": 0, "b:y": 1, "c:z": 2})
    assert d.update({"c:z", "a:x"}) == [("a:x", 1), ("c:z", 1)]
    assert d.update({"c:z", "a:x"}) == []
    assert d.update({"b:y"}) == [("a:x", 0), ("b:y", 1), ("c:z", 0)]


def test_compass_points_change_only_past_the_hysteresis():
    assert compass_point(10.0, None) == "N"
    assert compass_point(46.0, "N") == "N"  # 45 + 5 degrees of hysteresis
    assert compass_point(51.0, "N") == "E"
    assert compass_point(181.0, "E") == "S"


def test_the_follower_heads_for_a_far_teacher_and_copies_a_close_ones_turn():
    left = math.radians(30)
    assert beacon_state(left, 80.0, 0.0, "close") == "left"  # far: head for it
    assert beacon_state(0.0, 80.0, left, "close") == "ahead"
    assert beacon_state(0.0, 30.0, left, "close") == "left"  # close: face its way
    assert beacon_state(0.0, 30.0, 0.0, "left") == "close"
    assert beacon_state(0.0, 42.0, 0.0, "ahead") == "ahead"  # hysteresis 38-48 cm
    assert beacon_state(0.0, 42.0, 0.0, "close") == "close"


def test_place_units_are_the_two_nearest_rings_and_sectors_and_decode_to_their_mean():
    code = PlaceCode(rings=30)
    assert code.encode(100.0, 100.0) == ("dist:120-140", "dist:140-160",  # 141 cm, 45 degrees
                                         "bearing:030-045", "bearing:045-060")
    assert code.encode(0.0, -5.0) == ("dist:000-020", "dist:020-040",  # clipped at the centre
                                      "bearing:165-180", "bearing:180-195")
    assert code.encode(-1.0, 100.0)[2:] == ("bearing:345-360", "bearing:000-015")  # wraps
    x, y = code.decode(list(code.encode(100.0, 100.0)))  # type: ignore[misc]
    assert math.hypot(x, y) == pytest.approx(140.0)
    assert math.degrees(math.atan2(x, y)) == pytest.approx(45.0)
    assert code.decode(["dist:140-160"]) is None


def test_an_action_word_drives_the_teacher_through_its_fixed_connections():
    w = world()
    w.act(WordSpoken("move", "human"))
    w.act(TimePassed(5))
    w.act(WordSpoken("north", "human"))
    w.act(TimePassed(5))
    assert rises(w, TeacherActed) == [(2, "motor:move")]  # said at 0, fired at 1, runs at 2
    heard = [(e.tick, e.event.word) for e in w.log if isinstance(e.event, RadioSent)]
    assert heard == [(0, "move"), (5, "north")]
    assert w.sim.teacher.pose.y > w.arena.teacher.y + 3


def test_the_learner_follows_by_its_fixed_beacon_to_motor_connections():
    w = world()
    w.act(LeaderDriven("move"))
    w.act(TimePassed(40))
    beacon = rises(w, LearnerSensed, "beacon:")
    motors = rises(w, LearnerActed)
    assert beacon[0] == (0, "beacon:ahead")  # 50 cm apart at the start: far
    assert motors[0] == (2, "motor:move")  # fired at 1, the motor runs and reports at 2
    assert w.sim.learner.pose.y > w.arena.learner.y + 30


def test_a_bumper_backs_the_robot_off_and_turns_it_away():
    w = world()
    w.act(LeaderDriven("move"))
    w.act(TimePassed(260))  # the teacher drives north into the wall
    contacts = [t for t, u in rises(w, TeacherActed) if u == "motor:back"]
    assert contacts, "the teacher never reached the wall"
    after = [u for t, u in rises(w, TeacherActed) if t >= contacts[0]][:3]
    assert after == ["motor:back", "motor:turn_left", "motor:stop"]  # both halves: left turn


def test_the_learner_keeps_within_the_stated_distance_of_a_teacher_touring_the_arena():
    for arena, lesson in (("landmark-arena", landmarks_round), ("hill-arena", compass_round)):
        w = world(3, arena)
        w.keep_samples = True
        w.act(TeacherConfigured((), 0.0))
        lesson(Pilot(w), np.random.default_rng(5))
        gaps = [math.hypot(s.teacher.x - s.learner.x, s.teacher.y - s.learner.y)
                for s in w.samples]
        assert len(gaps) > 800
        assert max(gaps) <= FOLLOW_BOUND_CM == 80.0
        assert np.percentile(gaps, 95) <= 65.0
        assert np.mean(gaps) < 45.0


def test_a_driving_teacher_waits_for_a_learner_left_behind():
    w = world(1)
    w.keep_samples = True
    w.sim.learner.pose = Pose(70.0, 40.0, math.pi / 2)  # 70 cm behind the teacher
    w.act(TeacherConfigured((), 0.0))
    assert Pilot(w).go_to(70.0, 300.0) == "reached"
    gap = {s.tick: math.hypot(s.teacher.x - s.learner.x, s.teacher.y - s.learner.y)
           for s in w.samples}
    driven = [(e.tick, e.event.command) for e in w.log if isinstance(e.event, LeaderDriven)]
    assert [c for _, c in driven] == ["move", "stop", "move", "stop"]
    (_, _), (stopped, _), (resumed, _), _ = driven
    assert stopped == 0 and w.sim.teacher.pose.y > 290.0  # 70 cm > WAIT_AT: it waits at once
    assert gap[resumed - 1] <= RESUME_AT < min(g for t, g in gap.items() if t < resumed - 1)
    assert max(g for t, g in gap.items() if t >= resumed) <= WAIT_AT + 5.0


def test_the_world_runs_the_memory_fold_byte_for_byte():
    w = world(2)
    w.act(TeacherConfigured(("compass",), 0.0))
    compass_round(Pilot(w), np.random.default_rng(1), turns=2)
    folded = fold.fold(stored(w))
    assert folded.net.matrices_bytes() == w.net.matrices_bytes()
    assert w.net.connections(), "nothing was learned"


def test_same_seed_same_bytes_and_another_seed_other_bytes():
    def run(seed: int) -> tuple[list[str], bytes]:
        w = world(seed)
        w.act(TeacherConfigured(("compass",), 0.3))
        compass_round(Pilot(w), np.random.default_rng(seed), turns=2)
        return [f"{e.tick}:{encode(e.event)}" for e in w.log], w.net.matrices_bytes()

    assert run(4) == run(4)
    assert run(4) != run(5)


def test_replay_regenerates_the_stream_and_refuses_a_tampered_one():
    w = world(1)
    w.act(WordSpoken("turn-left", "human"))
    w.act(TimePassed(30))
    events = stored(w)
    assert [e.event for e in WheeledWorld.replay(events).log] == [e.event for e in events]
    tampered = list(events)
    at = next(n for n, e in enumerate(events) if isinstance(e.event, LearnerActed))
    tampered[at] = tampered[at]._replace(event=LearnerActed("motor:back", 1, 3))
    with pytest.raises(ReplayMismatchError):
        WheeledWorld.replay(tampered)


def test_the_transmitter_corrupts_the_stated_share_of_words_with_four_faults():
    rng = np.random.default_rng(0)
    pool = ("north", "east", "south", "west")
    faults = [transmit("north", pool, 100, 0.3, rng) for _ in range(4000)]
    corrupted = [f for f in faults if len(f) != 1 or f[0].fault]
    assert 0.27 < len(corrupted) / len(faults) < 0.33
    kinds = {f[-1].fault for f in corrupted}
    assert kinds == set(FAULTS)
    late = [f[0].tick for f in corrupted if f[0].fault == "late"]
    assert min(late) == 101 and max(late) == 105
    assert all(f == [(100, "north", "")] for f in (transmit("north", pool, 100, 0.0, rng)
                                                   for _ in range(50)))


@pytest.mark.parametrize("change, message", [
    ({"arena": {"width": 10, "height": 300}}, "field 'arena.width'"),
    ({"lamp": {"x": 50, "y": 50, "radius": 30, "colour": "red"}}, "field 'lamp.colour'"),
    ({"box": {"x": 380, "y": 100, "width": 40, "height": 40}}, "outside the arena"),
    ({"learner": {"x": 60, "y": 95}}, "overlap"),
    ({"hills": [{"x": 1, "y": 2, "height": 3, "top": 4}]}, r"field 'hills\[0\]\.flank'"),
])
def test_bad_arenas_are_refused_naming_the_field(change, message):
    base = settings_for("landmark-arena")["world"]
    with pytest.raises(ValidationError, match=message):
        parse_arena({**base, **change}, "mine.toml")
