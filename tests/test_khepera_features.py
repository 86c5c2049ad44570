"""The state vector against known geometry: signs and angles as docs/khepera-sim.md states them.

Expected values come from where things are, never from ``state_features`` itself, so a sign
flipped in the perception code (e.g. in the repulsive angle) fails here, in a fast test.
"""

from __future__ import annotations

import math

import pytest

from robota_teach.sim.khepera import STATE_FEATURES, KheperaSim, Obstacle, Pose, WorldSpec
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.perception import repulsive

F = {name: i for i, name in enumerate(STATE_FEATURES)}
LEFT, RIGHT, AHEAD, BEHIND = math.pi / 2, -math.pi / 2, 0.0, math.pi


def features(spec: WorldSpec, seed: int = 3) -> dict[str, float]:
    sim = KheperaSim(spec)
    state, _ = sim.reset(seed)
    return {name: float(state[i]) for name, i in F.items()}


def angle_gap(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2 * math.pi))


def box_at(bearing: float, gap: float = 1.5, x: float = 40.0, y: float = 30.0) -> Obstacle:
    """A 6 x 6 cm box whose near side is ``gap`` cm from the robot's rim at ``bearing``."""
    d = B.ROBOT_RADIUS + gap + 3.0
    cx, cy = x + d * math.cos(bearing), y + d * math.sin(bearing)
    return Obstacle(cx - 3.0, cy - 3.0, 6.0, 6.0)


@pytest.mark.parametrize(("where", "bearing"), [("left", LEFT), ("right", RIGHT),
                                                 ("ahead", AHEAD), ("behind", BEHIND)])
@pytest.mark.parametrize("heading", [0.0, 2.0])
def test_the_repulsive_angle_points_at_the_obstacle_plus_left(where: str, bearing: float,
                                                              heading: float) -> None:
    """Robot at (40, 30) facing ``heading``; a box on its left/right/ahead/behind."""
    spec = WorldSpec(80.0, 60.0, Pose(40.0, 30.0, heading),
                     obstacles=(box_at(heading + bearing),))
    f = features(spec)
    assert f["repulsive_force"] > 300
    assert angle_gap(f["repulsive_angle"], bearing) < math.radians(20), (where, f)
    if where == "left":
        assert f["repulsive_angle"] > 0
    if where == "right":
        assert f["repulsive_angle"] < 0


def test_a_wall_on_the_left_gives_a_positive_angle_and_on_the_right_a_negative_one() -> None:
    near_north = WorldSpec(80.0, 60.0, Pose(40.0, 60.0 - B.ROBOT_RADIUS - 1.0, 0.0))
    near_south = WorldSpec(80.0, 60.0, Pose(40.0, B.ROBOT_RADIUS + 1.0, 0.0))
    left, right = features(near_north), features(near_south)  # facing east: north is left
    # the 45-degree sensor on that side sees the wall too, pulling the bearing forward a little
    assert angle_gap(left["repulsive_angle"], LEFT) < math.radians(20)
    assert angle_gap(right["repulsive_angle"], RIGHT) < math.radians(20)
    assert left["repulsive_angle"] > 0 > right["repulsive_angle"]


def test_free_space_gives_exactly_zero_force_and_angle() -> None:
    f = features(WorldSpec(80.0, 60.0, Pose(40.0, 30.0, 1.0)))
    assert f["repulsive_force"] == 0.0 and f["repulsive_angle"] == 0.0


@pytest.mark.parametrize(("sensor", "expected"), [(0, LEFT), (5, RIGHT), (1, math.pi / 4),
                                                  (4, -math.pi / 4)])
def test_one_sensor_alone_gives_its_own_direction(sensor: int, expected: float) -> None:
    """KiKS order: 90, 45, 10, -10, -45, -90, -170, 170 degrees, + left."""
    readings = [0] * 8
    readings[sensor] = 500
    force, angle = repulsive(readings)
    assert force == pytest.approx(500.0)
    assert angle == pytest.approx(expected)


def test_the_two_front_sensors_give_dead_ahead_and_the_rear_pair_behind() -> None:
    front = [0, 0, 400, 400, 0, 0, 0, 0]
    rear = [0, 0, 0, 0, 0, 0, 400, 400]
    assert repulsive(front)[1] == pytest.approx(0.0)
    assert angle_gap(repulsive(rear)[1], BEHIND) < 1e-9


@pytest.mark.parametrize(("where", "bearing"), [("ahead", AHEAD), ("left", LEFT),
                                                 ("right", RIGHT), ("behind", BEHIND)])
def test_the_light_angle_is_the_lamp_bearing_plus_left(where: str, bearing: float) -> None:
    heading = 0.7
    lamp = (40.0 + 20.0 * math.cos(heading + bearing), 30.0 + 20.0 * math.sin(heading + bearing))
    spec = WorldSpec(80.0, 60.0, Pose(40.0, 30.0, heading), lamp=lamp, lamp_on=True)
    f = features(spec)
    assert angle_gap(f["light_angle"], bearing) < math.radians(20), (where, f)
    # the distance is estimated best when the lamp faces the six front sensors
    if where == "ahead":
        assert f["light_distance"] == pytest.approx(20.0, abs=4.0)
    assert f["light_distance"] < 40.0


def test_the_lamp_off_reads_as_no_light() -> None:
    spec = WorldSpec(80.0, 60.0, Pose(40.0, 30.0, 0.0), lamp=(50.0, 30.0), lamp_on=False)
    f = features(spec)
    assert f["light_distance"] == B.LIGHT_MAX_DISTANCE and f["light_angle"] == 0.0
