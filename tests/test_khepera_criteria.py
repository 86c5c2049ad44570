"""The success criteria on hand-made trajectories: no teacher, no memory, no simulator."""

from __future__ import annotations

import math

import pytest

from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.criteria import (
    CRITERIA,
    MIN_SPEED_CM_S,
    copper_placed,
    describe_criteria,
    goal_without_collision,
    judge,
    no_collision,
    parse_criterion,
    scared_of_light,
    tidy_placed,
    tidy_up,
    tidy_up_copper,
)
from robota_teach.core.khepera.ground_truth import GroundTruth, GroundTruthStep

TICKS = 3  # a discrete move lasts 3 ticks of 50 ms


def straight(n: int, lamp_on: bool, cm: float = 1.0, heading: float = 0.0,
             x: float = 10.0, y: float = 30.0, bump_at: int | None = None,
             turn_every: int = 0) -> GroundTruth:
    """``n`` steps moving ``cm`` along ``heading`` (negative: backwards), turning in place
    every ``turn_every``-th step, with a bump at step ``bump_at``."""
    steps = []
    for i in range(n):
        if turn_every and i % turn_every == turn_every - 1:
            steps.append(GroundTruthStep("turn_left", x, y, heading, lamp_on, TICKS))
            continue
        x += cm * math.cos(heading)
        y += cm * math.sin(heading)
        bumped = i == bump_at
        steps.append(GroundTruthStep("forward" if cm > 0 else "backward", x, y, heading, lamp_on,
                                    TICKS, blocked=bumped, bumped=bumped))
    return GroundTruth((10.0, 30.0, heading), steps=tuple(steps), outcome="steps")


# ---------------------------------------------------------------------- Scared of Light
def test_forward_with_the_lamp_off_and_backward_with_it_on_succeed() -> None:
    assert scared_of_light(straight(200, lamp_on=False, cm=1.0)).success
    assert scared_of_light(straight(200, lamp_on=True, cm=-1.0)).success


def test_the_wrong_direction_fails_scared_of_light() -> None:
    on_forward = scared_of_light(straight(200, lamp_on=True, cm=1.0))
    off_backward = scared_of_light(straight(200, lamp_on=False, cm=-1.0))
    assert not on_forward.success and "lamp on" in on_forward.reason
    assert not off_backward.success and "lamp off" in off_backward.reason
    assert on_forward.measures["lamp_on_wrong_cm"] == pytest.approx(200.0)


def test_a_single_collision_fails_scared_of_light() -> None:
    verdict = scared_of_light(straight(200, lamp_on=True, cm=-1.0, bump_at=50))
    assert not verdict.success
    assert verdict.reason.split(";")[0] == "1 collision"
    assert verdict.measures["collisions"] == 1.0


def test_turning_in_place_is_not_moving_the_way_the_lamp_says() -> None:
    spin = GroundTruth((10.0, 30.0, 0.0), steps=tuple(
        GroundTruthStep("turn_left", 10.0, 30.0, 0.087 * i, True, TICKS) for i in range(200)))
    assert not scared_of_light(spin).success


def test_scared_of_light_needs_a_net_speed_and_little_wrong_way_travel() -> None:
    seconds = 200 * TICKS * 0.05
    # Avoiding takes steps: a turn every 4th step still makes 150 cm in 30 s.
    assert scared_of_light(straight(200, lamp_on=False, turn_every=4)).success
    # Just below the required net speed fails.
    slow = (MIN_SPEED_CM_S * seconds - 2.0) / 200
    assert not scared_of_light(straight(200, lamp_on=False, cm=slow)).success
    # Going back and forth: 120 cm forward, 20 cm backward is too much the wrong way.
    wobble = straight(120, lamp_on=False).steps
    x = wobble[-1].x
    back = tuple(GroundTruthStep("backward", x - i - 1, 30.0, 0.0, False, TICKS)
                 for i in range(20))
    verdict = scared_of_light(GroundTruth((10.0, 30.0, 0.0), steps=wobble + back))
    assert not verdict.success and "wrong way" in verdict.reason


def test_both_lamp_states_are_judged_when_the_lamp_is_switched() -> None:
    off = straight(100, lamp_on=False).steps
    x = off[-1].x
    on_back = tuple(GroundTruthStep("backward", x - i - 1, 30.0, 0.0, True, TICKS)
                    for i in range(100))
    on_fwd = tuple(GroundTruthStep("forward", x + i + 1, 30.0, 0.0, True, TICKS)
                   for i in range(100))
    assert scared_of_light(GroundTruth((10.0, 30.0, 0.0), steps=off + on_back)).success
    assert not scared_of_light(GroundTruth((10.0, 30.0, 0.0), steps=off + on_fwd)).success


def test_a_lamp_state_too_short_to_judge_is_left_out_but_not_an_empty_run() -> None:
    long_off = straight(200, lamp_on=False).steps
    blip = tuple(GroundTruthStep("forward", 300.0 + i, 30.0, 0.0, True, TICKS) for i in range(5))
    assert scared_of_light(GroundTruth((10.0, 30.0, 0.0), steps=long_off + blip)).success
    assert not scared_of_light(GroundTruth((10.0, 30.0, 0.0))).success


# -------------------------------------------------------------------------------- Tidy Up
PLASTIC_AND_COPPER = (("p1", "plastic"), ("p2", "plastic"), ("c1", "copper"))


def tidy(drops: list[tuple[str, str | None]], objects=PLASTIC_AND_COPPER) -> GroundTruth:
    steps = [GroundTruthStep("open_gripper", 5.0, 5.0, 0.0, False, 10, dropped=oid,
                            dropped_into=into) for oid, into in drops]
    return GroundTruth((5.0, 5.0, 0.0), objects, (), ("basket", "cupboard"), tuple(steps),
                      "settled")


def test_tidy_up_succeeds_with_every_plastic_object_in_the_basket() -> None:
    assert tidy_up(tidy([("p1", "basket"), ("p2", "basket")])).success
    assert tidy_up(tidy([("p1", "basket"), ("p2", "basket"), ("c1", "cupboard")])).success


def test_a_plastic_object_left_out_fails_tidy_up() -> None:
    verdict = tidy_up(tidy([("p1", "basket")]))
    assert not verdict.success and "p2 (floor)" in verdict.reason
    assert verdict.measures["plastic_in_basket"] == 1.0


def test_a_drop_outside_a_container_fails_tidy_up_even_if_picked_up_again() -> None:
    verdict = tidy_up(tidy([("p1", None), ("p1", "basket"), ("p2", "basket")]))
    assert not verdict.success and "let go outside a container: p1" in verdict.reason


def test_copper_in_the_basket_fails_tidy_up_and_plastic_in_the_cupboard_too() -> None:
    assert not tidy_up(tidy([("p1", "basket"), ("p2", "basket"), ("c1", "basket")])).success
    assert not tidy_up(tidy([("p1", "basket"), ("p2", "cupboard")])).success


def test_the_copper_extension_needs_copper_in_the_cupboard() -> None:
    assert tidy_up_copper(tidy([("p1", "basket"), ("p2", "basket"), ("c1", "cupboard")])).success
    left = tidy_up_copper(tidy([("p1", "basket"), ("p2", "basket")]))
    assert not left.success and "c1 (floor)" in left.reason
    in_basket = tidy_up_copper(tidy([("p1", "basket"), ("p2", "basket"), ("c1", "basket")]))
    assert not in_basket.success and "c1 (basket)" in in_basket.reason


def test_objects_already_in_a_container_at_the_start_count() -> None:
    traj = GroundTruth((5.0, 5.0, 0.0), (("p1", "plastic"),), (("p1", "basket"),), ("basket",))
    assert tidy_up(traj).success
    assert traj.final_contents() == {"p1": "basket"}


def test_placement_predicates_used_to_stop_a_run() -> None:
    objects = dict(PLASTIC_AND_COPPER)
    assert tidy_placed(objects, {"p1": "basket", "p2": "basket"})
    assert not tidy_placed(objects, {"p1": "basket", "p2": "basket", "c1": "basket"})
    assert not copper_placed(objects, {"p1": "basket", "p2": "basket"})
    assert copper_placed(objects, {"p1": "basket", "p2": "basket", "c1": "cupboard"})


# ------------------------------------------------------------------ hand-taught competences
def test_goal_without_collision_needs_the_goal_and_no_bump() -> None:
    clean = GroundTruth((0.0, 0.0, 0.0), steps=(GroundTruthStep("turn_left", 0, 0, 0.1, False),),
                       outcome="goal")
    assert goal_without_collision(clean).success
    bumped = GroundTruth((0.0, 0.0, 0.0), steps=(
        GroundTruthStep("forward", 0, 0, 0, False, blocked=True, bumped=True),), outcome="goal")
    assert not goal_without_collision(bumped).success
    capped = GroundTruth((0.0, 0.0, 0.0), outcome="steps")
    verdict = goal_without_collision(capped)
    assert not verdict.success and "'steps'" in verdict.reason


def test_no_collision_for_n_steps_counts_only_the_first_n() -> None:
    late_bump = straight(300, lamp_on=False, bump_at=250)
    assert no_collision(late_bump, 200).success
    assert not no_collision(late_bump, 300).success
    assert no_collision(late_bump, 200).measures["steps"] == 200.0
    stalled = GroundTruth((0.0, 0.0, 0.0), outcome="stalled")
    assert not no_collision(stalled, 100).success


def test_criteria_are_named_listed_and_parsed() -> None:
    assert list(CRITERIA) == ["scared-of-light", "tidy-up", "tidy-up-copper",
                              "goal-without-collision", "no-collision"]
    assert [c["name"] for c in describe_criteria()] == list(CRITERIA)
    choice = parse_criterion("no-collision:150")
    assert choice.steps == 150 and choice.name == "no-collision:150"
    late_bump = straight(300, lamp_on=False, bump_at=250)
    assert judge(choice, late_bump, 400).success  # N given: the budget does not matter
    assert not judge(parse_criterion("no-collision"), late_bump, 400).success
    for bad, message in (("tidy", "unknown criterion 'tidy': valid criteria are scared"),
                         ("tidy-up:3", "takes no parameter"),
                         ("no-collision:0", "between 1 and"),
                         ("no-collision:x", "between 1 and")):
        with pytest.raises(ValidationError, match=message):
            parse_criterion(bad)
