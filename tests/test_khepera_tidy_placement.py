"""Where the Tidy Up teachers put canisters and the robot, and when the copper teacher backs off.

Ground-truth helpers of the scripted teachers, checked against plain geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.sim import KheperaSim
from robota_teach.sim.khepera.teachers_base import random_pose
from robota_teach.sim.khepera.teachers_tidy import (
    BY_WALL_CM,
    CANISTER_CLEARANCE,
    CORNER_CM,
    OPEN_FLOOR_CM,
    ROBOT_CLEARANCE,
    SPOT_KINDS,
    spot_of_kind,
)
from robota_teach.sim.khepera.teachers_tidy_up import (
    BESIDE_GAP_CM,
    SIGHT_CM,
    backs_off,
    container_ahead,
    heading_short_of,
    pose_in_sight_of,
    sees,
    spot_beside,
)
from robota_teach.sim.khepera.world import Container, Pose, WorldObject, WorldSpec

BASKET = Container("basket", 10.0, 30.0, (1, 1, 1, 1))
CUPBOARD = Container("cupboard", 40.0, 10.0, (3, 1, 3))
MIDDLE = Pose(25.0, 20.0, 0.0)


def tidy_sim(robot: Pose = MIDDLE,
             objects: tuple[WorldObject, ...] = ()) -> KheperaSim:
    sim = KheperaSim(WorldSpec(50.0, 40.0, robot, objects=objects,
                               containers=(BASKET, CUPBOARD)))
    sim.reset(0)
    return sim


def rim_gaps(x: float, y: float, spec: WorldSpec) -> list[float]:
    """A canister at (x, y): the gaps from its rim to each wall, container and floor object."""
    r = B.OBJECT_RADIUS
    gaps = [x - r, y - r, spec.width - x - r, spec.height - y - r]
    gaps += [math.hypot(c.x - x, c.y - y) - B.CONTAINER_RADIUS - r for c in spec.containers]
    gaps += [math.hypot(o.x - x, o.y - y) - 2 * r for o in spec.objects]
    return gaps


@pytest.mark.parametrize("kind", SPOT_KINDS)
def test_spots_of_each_kind_lie_where_their_kind_says(kind: str) -> None:
    sim = tidy_sim()
    rng = np.random.default_rng(5)
    for _ in range(25):
        x, y = spot_of_kind(sim, rng, kind)
        walls = sorted((x, y, 50.0 - x, 40.0 - y))
        if kind == "open":
            assert walls[0] > OPEN_FLOOR_CM
        elif kind == "wall":
            assert walls[0] < BY_WALL_CM and walls[1] > OPEN_FLOOR_CM
        else:
            assert walls[1] < CORNER_CM
        assert min(rim_gaps(x, y, sim.spec)) >= CANISTER_CLEARANCE - 1e-6
        assert math.hypot(x - 25.0, y - 20.0) >= B.ROBOT_RADIUS + B.OBJECT_RADIUS + ROBOT_CLEARANCE


def test_a_spot_beside_the_basket_is_close_to_it_and_clear_of_the_rest() -> None:
    plastic = WorldObject("plastic-1", "plastic", 14.0, 19.0)
    sim = tidy_sim(objects=(plastic,))
    rng = np.random.default_rng(2)
    for _ in range(25):
        x, y = spot_beside(sim, rng, "basket")
        basket_gap = math.hypot(x - BASKET.x, y - BASKET.y) - B.CONTAINER_RADIUS - B.OBJECT_RADIUS
        assert basket_gap == pytest.approx(BESIDE_GAP_CM, abs=1e-2)
        assert min(rim_gaps(x, y, sim.spec)) >= CANISTER_CLEARANCE - 1e-2


@pytest.mark.parametrize(("distance", "turned_deg", "gap_cm", "expected"), [
    (11.0, 0.0, 6.0, True),     # rim 2.25 cm ahead
    (11.0, 50.0, 6.0, True),    # still within 60 degrees of the heading
    (11.0, 70.0, 6.0, False),   # off to the side
    (11.0, 180.0, 6.0, False),  # behind
    (16.0, 0.0, 6.0, False),    # rim 7.25 cm ahead
    (11.0, 0.0, 0.0, False),    # backing off switched off
])
def test_a_container_counts_as_ahead_only_close_and_in_front(
        distance: float, turned_deg: float, gap_cm: float, expected: bool) -> None:
    """The robot ``distance`` cm from the cupboard's centre, heading ``turned_deg`` away from
    it."""
    x, y = CUPBOARD.x - distance, CUPBOARD.y
    sim = tidy_sim(Pose(x, y, math.radians(turned_deg)))
    assert container_ahead(sim, gap_cm) is expected


def basket_between(x: float, y: float, basket: Container) -> bool:
    """Whether the basket's drum crosses the segment from (x, y) to the cupboard's centre."""
    dx, dy = CUPBOARD.x - x, CUPBOARD.y - y
    t = ((basket.x - x) * dx + (basket.y - y) * dy) / (dx * dx + dy * dy)
    t = min(max(t, 0.0), 1.0)
    return math.hypot(x + t * dx - basket.x, y + t * dy - basket.y) < B.CONTAINER_RADIUS


def test_a_look_round_starts_in_sight_of_the_cupboard_with_the_basket_not_between() -> None:
    basket = Container("basket", 26.0, 10.0, (1, 1, 1, 1))  # in line with the cupboard
    sim = KheperaSim(WorldSpec(50.0, 40.0, MIDDLE, containers=(basket, CUPBOARD)))
    sim.reset(0)
    rng = np.random.default_rng(2)
    in_range = [p for p in (random_pose(sim, rng, 2.0) for _ in range(400))
                if SIGHT_CM[0] <= math.hypot(CUPBOARD.x - p[0], CUPBOARD.y - p[1]) <= SIGHT_CM[1]]
    assert any(basket_between(x, y, basket) for x, y, _ in in_range)  # hidden poses exist
    for _ in range(60):
        x, y, _ = pose_in_sight_of(sim, rng, "cupboard")
        assert SIGHT_CM[0] <= math.hypot(CUPBOARD.x - x, CUPBOARD.y - y) <= SIGHT_CM[1]
        assert not basket_between(x, y, basket)


@pytest.mark.parametrize(("turned_deg", "expected"), [(0.0, True), (55.0, False)])
def test_the_copper_teacher_backs_off_only_with_a_bar_code_in_view(
        turned_deg: float, expected: bool) -> None:
    """The basket's rim 3 cm ahead: straight ahead the camera shows its bars; turned 55 degrees
    it is still ahead for ``container_ahead`` (60) but outside the camera's 36-degree view."""
    distance = B.CONTAINER_RADIUS + B.ROBOT_RADIUS + 3.0
    sim = tidy_sim(Pose(BASKET.x + distance, BASKET.y, math.radians(180.0 + turned_deg)))
    copper = WorldObject("copper-1", "copper", 0.0, 0.0)
    sim.place_object(copper, in_gripper=True)
    held = sim.carried_object()
    opt = {"back_off": 6.0, "deliver_copper": "MoveToCupDropObject",
           "deliver_plastic": "MoveToBasketDropObject"}
    assert container_ahead(sim, 6.0)
    assert bool(sim.state_vector()[4] > 0) is expected
    assert backs_off(sim, held, "turn_left", opt) is expected
    assert not backs_off(sim, held, "FindObject", opt)


def test_a_short_look_round_starts_with_the_cupboard_just_left_of_the_view() -> None:
    """With ``look_turn`` the look-round's heading leaves the cupboard outside the camera's
    view, at most that many degrees beyond its left edge: a few turns left bring it in."""
    rng = np.random.default_rng(4)
    look_turn = 60.0
    most_turns = 0
    for _ in range(40):
        x, y, _ = pose_in_sight_of(tidy_sim(), rng, "cupboard")
        heading = heading_short_of(tidy_sim(), x, y, "cupboard", look_turn, rng)
        bearing = math.degrees(math.atan2(CUPBOARD.y - y, CUPBOARD.x - x) - heading)
        beyond = (bearing + 180.0) % 360.0 - 180.0 - math.degrees(B.CAMERA_FOV) / 2
        assert 0.0 <= beyond <= look_turn
        sim = tidy_sim(Pose(x, y, heading))
        assert not sees(sim, "cupboard")
        turns = 0
        while not sees(sim, "cupboard"):
            sim.step("turn_left")
            turns += 1
            assert turns <= look_turn / 5.0 + 2  # 5 degrees a turn, give or take wheel noise
        most_turns = max(most_turns, turns)
    assert most_turns > look_turn / 5.0 / 2  # the draws spread over the whole range
