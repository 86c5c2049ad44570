"""Behaviour of the Khepera simulator that teachers, lessons and evaluation rely on."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.sim.khepera import (
    PRIMITIVES,
    STATE_FEATURES,
    Container,
    KheperaSim,
    Obstacle,
    Pose,
    WorldObject,
    WorldSpec,
    builtin_worlds,
    dump_world_toml,
    load_world,
    parse_world_toml,
    plot_run,
    random_world,
)
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.camera import CameraFrame
from robota_teach.sim.khepera.perception import state_features

F = {name: i for i, name in enumerate(STATE_FEATURES)}


def empty_spec(**robot: float) -> WorldSpec:
    pose = Pose(robot.get("x", 40.0), robot.get("y", 30.0), robot.get("heading", 0.0))
    return WorldSpec(width=80.0, height=60.0, robot=pose)


def fresh(spec: WorldSpec | str = "tidy-room", seed: int = 7) -> KheperaSim:
    sim = KheperaSim(load_world(spec) if isinstance(spec, str) else spec)
    sim.reset(seed)
    return sim


def wander(steps: int, seed: int = 99) -> list[tuple[str, bool]]:
    """A forward-biased random plan, so the robot meets walls and obstacles."""
    rng = np.random.default_rng(seed)
    moves = ("forward",) * 5 + ("turn_left", "turn_right", "backward")
    return [(moves[i], bool(c)) for i, c in zip(rng.integers(len(moves), size=steps),
                                                 rng.integers(2, size=steps), strict=True)]


def rollout(seed: int, world: str = "light-room", steps: int = 500) -> list[bytes]:
    sim = fresh(world, seed)
    plan = wander(steps)
    plan[::25] = [(PRIMITIVES[4 + i % 4], False) for i in range(len(plan[::25]))]
    out = [sim.state_vector().tobytes()]
    for prim, cont in plan:
        state, _ = sim.step(prim, continuous=cont)
        out.append(state.tobytes() + repr(sim.pose).encode())
    return out


def test_same_seed_same_actions_give_byte_identical_state_vectors() -> None:
    for world in ("light-room", "tidy-room"):
        first, second = rollout(11, world), rollout(11, world)
        assert first == second
        assert rollout(12, world) != first  # the noise really depends on the seed


def test_state_vector_has_table_1_features_and_is_computed_from_sensors_alone() -> None:
    spec = replace(empty_spec(x=30.0, y=30.0, heading=0.0), lamp=(40.0, 50.0), lamp_on=True,
                   objects=(WorldObject("can", "copper", 36.0, 29.0),),
                   containers=(Container("basket", 70.0, 32.0, (1, 1, 1, 1)),))
    sim = fresh(spec)
    states = []
    for prim in ("turn_right", "lower_arm", "open_gripper", "forward", "close_gripper"):
        state, _ = sim.step(prim)
        states.append(state)
        assert state.shape == (len(STATE_FEATURES),)
        raw = sim.sensors()
        again = state_features(raw["ir_proximity"], raw["ir_ambient"],
                               CameraFrame([float(p) for p in raw["camera"]], [0.0] * 64,
                                           np.zeros(64), 0),
                               raw["arm_up"], raw["gripper_open"], raw["object_present"],
                               raw["resistivity"])
        assert np.array_equal(state, np.array(again))
        assert np.array_equal(state, sim.state_vector())
    # every feature was live on the way: the canister seen by the IR, then held
    live = np.array(states)
    assert live[3, F["repulsive_force"]] > 0 and live[4, F["repulsive_force"]] == 0
    assert (live[:, F["light_distance"]] < B.LIGHT_MAX_DISTANCE).all()
    assert (live[:, F["bars_seen"]] > 0).all()
    assert live[4, F["object_in_gripper"]] == 1.0 and live[4, F["resistivity"]] > 0


def test_discrete_primitives_move_one_cm_and_turn_five_degrees() -> None:
    moved, turned = [], []
    for seed in range(20):
        sim = fresh(empty_spec(), seed)
        before = sim.pose
        sim.step("forward")
        after = sim.pose
        moved.append(math.hypot(after.x - before.x, after.y - before.y))
        sim.step("turn_left")
        turned.append(math.degrees(sim.pose.heading - after.heading))
        sim.step("turn_right")
        sim.step("backward")
    assert all(0.9 < d < 1.1 for d in moved)
    assert all(4.5 < t < 5.5 for t in turned)
    assert abs(np.mean(moved) - 1.0) < 0.02 and abs(np.mean(turned) - 5.0) < 0.1
    assert len(set(moved)) > 1  # wheel noise is there


def test_continuous_motion_is_one_tick_at_cruise_speed() -> None:
    sim = fresh(empty_spec())
    x0 = sim.pose.x
    _, info = sim.step("forward", continuous=True)
    assert info["ticks"] == 1 and info["moving"]
    assert sim.pose.x - x0 == pytest.approx(B.CRUISE_SPEED * 0.05, rel=0.15)
    _, info = sim.step("raise_arm")
    assert not info["moving"]


def test_walls_stop_the_robot_and_count_one_collision_per_contact() -> None:
    sim = fresh(empty_spec(x=70.0, y=30.0, heading=0.0))
    hits = [sim.step("forward")[1]["collided"] for _ in range(15)]
    assert hits[0] is False and hits[-1] is True
    assert sim.pose.x <= 80.0 - B.ROBOT_RADIUS
    assert sim.pose.x > 80.0 - B.ROBOT_RADIUS - 0.05  # stopped at contact
    assert sim.collisions() == 1  # pushing on against the same wall is one bump
    for _ in range(3):
        sim.step("backward")
    for _ in range(5):
        sim.step("forward")
    assert sim.collisions() == 2


def test_ir_proximity_rises_near_a_wall() -> None:
    readings = []
    for gap in (20.0, 8.0, 4.0, 2.0, 0.5):
        sim = fresh(empty_spec(x=80.0 - B.ROBOT_RADIUS - gap, y=30.0, heading=0.0))
        readings.append(sim.sensors()["ir_proximity"])
    front = [r[2] + r[3] for r in readings]
    assert front[0] < 10 and front == sorted(front) and front[-1] > 1000
    assert all(r[6] < 10 and r[7] < 10 for r in readings)  # the rear sees nothing
    force = [fresh(empty_spec(x=80.0 - B.ROBOT_RADIUS - g)).state_vector()[0] for g in (20, 2)]
    assert force[0] == 0.0 and force[1] > 500


def test_ambient_light_falls_near_a_lit_lamp_and_not_when_off() -> None:
    spec = replace(empty_spec(x=10.0, y=30.0, heading=0.0), lamp=(70.0, 30.0), lamp_on=True)
    sim = fresh(spec)
    far = sim.sensors()["ir_ambient"]
    far_state = sim.state_vector()
    sim.move_robot(Pose(62.0, 30.0, 0.0))
    near = sim.sensors()["ir_ambient"]
    assert near[2] < far[2] - 150 and min(near) >= 0 and near[2] < 200
    assert sim.state_vector()[F["light_distance"]] < far_state[F["light_distance"]]
    assert abs(sim.state_vector()[F["light_angle"]]) < 0.2  # lamp dead ahead
    sim.set_lamp(False)
    dark = sim.sensors()["ir_ambient"]
    assert all(abs(v - B.AMBIENT_DARK) < 25 for v in dark)
    assert sim.state_vector()[F["light_distance"]] == B.LIGHT_MAX_DISTANCE


def test_light_angle_tracks_the_lamp_bearing() -> None:
    spec = replace(empty_spec(), lamp=(40.0, 30.0), lamp_on=True)
    sim = fresh(spec)
    for bearing_deg in (0, 45, 90, -60, 150):
        b = math.radians(bearing_deg)
        sim.move_robot(Pose(40.0 - 20 * math.cos(b), 30.0 - 20 * math.sin(b), 0.0))
        angle = sim.state_vector()[F["light_angle"]]
        assert abs(math.remainder(angle - b, 2 * math.pi)) < math.radians(25)


def _bars_facing(name: str, distance: float) -> np.ndarray:
    code = {"basket": (1, 1, 1, 1), "cupboard": (3, 1, 3)}[name]
    spec = replace(empty_spec(x=70.0 - distance, y=30.0),
                   containers=(Container(name, 70.0, 30.0, code),))
    state = fresh(spec).state_vector()
    return state[[F["bars_seen"], F["bar_size"], F["bar_std"]]]


def test_camera_sees_basket_and_cupboard_bars_differently() -> None:
    basket, cupboard = _bars_facing("basket", 30.0), _bars_facing("cupboard", 30.0)
    assert basket[0] == 4 and basket[2] < 1.0  # four equal thin bars
    assert cupboard[0] == 3 and cupboard[2] > 2.0  # wide-thin-wide
    assert cupboard[1] > basket[1]
    assert _bars_facing("basket", 20.0)[1] > basket[1]  # nearer looks bigger
    sim = fresh(replace(empty_spec(x=40.0, heading=math.pi),
                        containers=(Container("basket", 70.0, 30.0, (1, 1, 1, 1)),)))
    assert list(sim.state_vector()[4:7]) == [0.0, 0.0, 0.0]  # behind the robot: not seen


def _try_grasp(lateral: float) -> KheperaSim:
    spec = replace(empty_spec(x=30.0, y=30.0, heading=0.0),
                   objects=(WorldObject("can", "copper", 30.0 + 5.5, 30.0 + lateral),))
    sim = fresh(spec)
    sim.step("lower_arm")
    sim.step("open_gripper")
    sim.step("forward")
    sim.step("close_gripper")
    return sim


def test_grasp_succeeds_only_when_aligned() -> None:
    aligned = _try_grasp(0.0)
    assert aligned.carried_object() is not None
    state, _ = aligned.step("raise_arm")
    assert state[F["object_in_gripper"]] == 1.0 and state[F["arm_up"]] == 1.0
    assert 0.0 < state[F["resistivity"]] < 0.3  # copper: low
    off = _try_grasp(2.5)
    assert off.carried_object() is None
    assert off.state_vector()[F["object_in_gripper"]] == 0.0
    assert off.state_vector()[F["resistivity"]] == 0.0


def test_opening_at_a_container_puts_the_object_in_it() -> None:
    spec = replace(empty_spec(x=30.0, y=30.0, heading=0.0),
                   containers=(Container("basket", 30.0 + 9.0, 30.0, (1, 1, 1, 1)),))
    sim = fresh(spec)
    sim.place_object(WorldObject("can", "plastic", 0.0, 0.0), in_gripper=True)
    assert sim.state_vector()[F["resistivity"]] > 0.7  # plastic: high
    _, info = sim.step("open_gripper")
    assert info["dropped"] == "can"
    assert [o.id for o in sim.objects_in("basket")] == ["can"]
    assert sim.spec.contents == (("can", "basket"),)
    far = fresh(empty_spec())
    far.place_object(WorldObject("can", "plastic", 0.0, 0.0), in_gripper=True)
    far.step("open_gripper")
    assert [o.id for o in far.floor_objects()] == ["can"]


def test_removing_objects_and_containers_makes_their_features_constant() -> None:
    plan = [("turn_left", True)] * 180 + wander(600)  # a look all round, then a wander
    sim = fresh("tidy-room", seed=3)
    with_all = np.array([sim.step(prim, continuous=True)[0] for prim, _ in plan])
    assert np.ptp(with_all[:, F["bars_seen"]]) > 0.0  # the containers are seen on the way
    sim.reset(3)
    for obj in sim.spec.objects:
        sim.remove_object(obj.id)
    for container in sim.spec.containers:
        sim.remove_container(container.name)
    states = np.array([sim.step(prim, continuous=True)[0] for prim, _ in plan])
    for name in ("bars_seen", "bar_size", "bar_std", "object_in_gripper", "resistivity"):
        assert np.ptp(states[:, F[name]]) == 0.0, name
    assert np.ptp(states[:, F["repulsive_force"]]) > 0.0  # the walls are still seen


def test_unknown_primitive_lists_the_valid_ones() -> None:
    sim = fresh(empty_spec())
    with pytest.raises(ValidationError, match="turn_left.*close_gripper"):
        sim.step("fly")


def test_scaffolding_errors_are_clear() -> None:
    sim = fresh("tidy-room")
    with pytest.raises(NotFoundError):
        sim.remove_object("nope")
    with pytest.raises(NotFoundError):
        sim.objects_in("attic")
    with pytest.raises(ValidationError, match="overlaps"):
        sim.move_robot(Pose(-5.0, 10.0, 0.0))


@pytest.mark.parametrize("name", builtin_worlds())
def test_builtin_worlds_round_trip_through_dict_and_toml(name: str) -> None:
    spec = load_world(name)
    assert WorldSpec.from_dict(spec.to_dict()) == spec
    assert parse_world_toml(dump_world_toml(spec)) == spec
    sim = fresh(spec)
    sim.step("forward")
    snapshot = sim.spec  # mid-run world state round-trips too
    assert WorldSpec.from_dict(snapshot.to_dict()) == snapshot


BAD_WORLD = """[arena]
width = 80.0
height = 60.0

[robot]
x = 40.0
y = 30.0

[[objects]]
id = "a"
material = "plastic"
x = 10.0
y = 10.0

[[objects]]
id = "b"
material = "wood"
x = 20.0
y = 10.0
"""


def test_the_builtin_worlds_are_there() -> None:
    assert {"empty", "light-room", "obstacle-room", "tidy-room", "tidy-small"} <= set(
        builtin_worlds())


def test_world_validation_error_names_field_and_line() -> None:
    with pytest.raises(ValidationError, match=r"line 17: field 'objects\[1\]\.material'"):
        parse_world_toml(BAD_WORLD, source="bad.toml")
    with pytest.raises(ValidationError, match=r"line 7: field 'robot.y'"):
        parse_world_toml(BAD_WORLD.replace("y = 30.0", "y = 99.0"))
    with pytest.raises(NotFoundError):
        load_world("no-such-world")


def test_random_world_is_seeded_and_valid() -> None:
    a = random_world("tidy-room", np.random.default_rng(4))
    b = random_world("tidy-room", np.random.default_rng(4))
    assert a == b
    assert a != random_world("tidy-room", np.random.default_rng(5))
    lamps = {random_world("light-room", np.random.default_rng(s)).lamp_on for s in range(20)}
    assert lamps == {True, False}
    assert random_world("light-room", np.random.default_rng(0), lamp_on=False).lamp_on is False
    for seed in range(20):
        fresh(random_world("tidy-room", np.random.default_rng(seed)))  # start pose is free
    with pytest.raises(ValidationError, match="unknown random_world option"):
        random_world("tidy-room", np.random.default_rng(0), colour="red")


def test_plot_run_writes_an_image(tmp_path: object) -> None:
    import pathlib

    out = pathlib.Path(str(tmp_path)) / "run.png"
    sim = fresh("tidy-room")
    path = [sim.pose]
    for _ in range(5):
        sim.step("forward")
        path.append(sim.pose)
    plot_run(sim.spec, path, str(out), title="five steps")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_continuous_motion_keeps_going_until_another_command() -> None:
    sim = fresh(empty_spec())
    sim.step("forward", continuous=True)
    x1 = sim.pose.x
    _, info = sim.advance()
    assert info["moving"] and sim.pose.x > x1 + 0.3
    sim.step("forward")  # a discrete command ends with the wheels stopped
    x2 = sim.pose.x
    _, info = sim.advance()
    assert not info["moving"] and sim.pose.x == x2


def test_arm_and_gripper_act_only_if_not_already() -> None:
    sim = fresh(empty_spec())
    _, info = sim.step("raise_arm")  # the arm starts up
    assert info["ticks"] == 1
    _, info = sim.step("lower_arm")
    assert info["ticks"] == B.ACTUATOR_TICKS
    state, info = sim.step("lower_arm")
    assert info["ticks"] == 1 and state[F["arm_up"]] == 0.0
    _, info = sim.step("forward")
    assert info["ticks"] == 3  # 1 cm at 8 cm/s, in 50 ms ticks


def test_canisters_block_the_body_and_obstacles_hide_containers() -> None:
    spec = replace(empty_spec(x=20.0, y=30.0),
                   objects=(WorldObject("can", "plastic", 30.0, 30.0),))
    sim = fresh(spec)
    for _ in range(12):
        sim.step("forward")
    assert sim.pose.x <= 30.0 - B.OBJECT_RADIUS - B.ROBOT_RADIUS + 1e-9
    assert sim.collisions() == 1
    basket = Container("basket", 70.0, 30.0, (1, 1, 1, 1))
    open_view = replace(empty_spec(x=30.0), containers=(basket,))
    assert fresh(open_view).state_vector()[F["bars_seen"]] == 4
    blocked = replace(open_view, obstacles=(Obstacle(45.0, 25.0, 4.0, 10.0),))
    assert fresh(blocked).state_vector()[F["bars_seen"]] == 0


def test_reset_returns_to_the_initial_world() -> None:
    sim = fresh("tidy-room")
    start = sim.spec
    sim.remove_object("plastic-1")
    sim.set_lamp(True)
    sim.move_robot(Pose(20.0, 20.0, 1.0))
    sim.reset(7)
    assert sim.spec == start and sim.tick == 0


def test_lamp_scaffolding_needs_a_lamp() -> None:
    sim = fresh(empty_spec())
    with pytest.raises(ValidationError, match="no lamp"):
        sim.set_lamp(True)
    sim.set_lamp(True, at=(60.0, 30.0))
    assert sim.state_vector()[F["light_distance"]] < B.LIGHT_MAX_DISTANCE


def test_world_files_reject_syntax_errors_and_unknown_keys() -> None:
    with pytest.raises(ValidationError, match="invalid TOML"):
        parse_world_toml("[arena\nwidth = 1")
    text = BAD_WORLD.replace('material = "wood"', 'material = "copper"\ncolour = "red"')
    with pytest.raises(ValidationError, match=r"line 18: field 'objects\[1\]\.colour': unknown"):
        parse_world_toml(text)
    with pytest.raises(ValidationError, match=r"field 'arena': missing"):
        WorldSpec.from_dict({"robot": {"x": 1.0, "y": 1.0}})
    degrees = parse_world_toml(BAD_WORLD.replace('"wood"', '"copper"').replace(
        "y = 30.0", "y = 30.0\nheading_deg = 90.0"))
    assert degrees.robot.heading == pytest.approx(math.pi / 2)


def test_a_refused_placement_leaves_the_world_unchanged() -> None:
    sim = fresh("tidy-room")
    before = sim.spec
    robot = sim.pose
    with pytest.raises(ValidationError, match="overlap the robot"):
        sim.place_object(WorldObject("plastic-1", "plastic", robot.x + 1.0, robot.y))
    with pytest.raises(ValidationError, match="outside the arena"):
        sim.place_object(WorldObject("plastic-1", "plastic", -5.0, 10.0))
    assert sim.spec == before
