"""Simulator checkpoints: a restored simulator goes on exactly as the original would have."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robota_teach.app import world_checkpoints as checkpoints
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.core.khepera.events import GoalMarked
from robota_teach.sim.khepera import PRIMITIVES, KheperaSim, WorldObject, load_world

ACTIONS = st.tuples(st.sampled_from(PRIMITIVES), st.booleans())


def through_json(data: dict) -> dict:
    return json.loads(json.dumps(data))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), world=st.sampled_from(["obstacle-room", "tidy-room"]),
       before=st.lists(ACTIONS, max_size=60), after=st.lists(ACTIONS, min_size=1, max_size=60))
def test_a_restored_simulator_continues_exactly(seed: int, world: str, before: list,
                                                after: list) -> None:
    spec = load_world(world)
    sim = KheperaSim(spec)
    sim.reset(seed=seed)
    for primitive, continuous in before:
        sim.step(primitive, continuous)
    twin = KheperaSim.from_state(spec, through_json(sim.to_state()))
    assert twin.to_state() == sim.to_state() and twin.sensors() == sim.sensors()
    for primitive, continuous in after:
        a, b = sim.step(primitive, continuous), twin.step(primitive, continuous)
        assert a[0].tolist() == b[0].tolist() and a[1] == b[1]
    assert twin.pose == sim.pose and twin.spec == sim.spec


def test_a_checkpoint_keeps_scaffolding_carried_objects_and_the_noise_block() -> None:
    spec = load_world("tidy-room")
    sim = KheperaSim(spec)
    sim.reset(seed=4)
    sim.place_object(WorldObject("held", "copper", 0.0, 0.0), in_gripper=True)
    sim.set_lamp(True, at=(10.0, 10.0))
    for _ in range(3000):  # past the first block of normals
        sim.step("turn_left", continuous=True)
    twin = KheperaSim.from_state(spec, through_json(sim.to_state()))
    assert twin.carried_object() == sim.carried_object()
    assert [twin.step("forward")[0].tolist() for _ in range(5)] == \
        [sim.step("forward")[0].tolist() for _ in range(5)]


@pytest.mark.parametrize("damage", [
    lambda s: s.pop("noise"),
    lambda s: s.update(format=99),
    lambda s: s.update(floor="nonsense"),
    lambda s: s["noise"].update(generator={"bit_generator": "MT19937"}),
])
def test_a_malformed_simulator_checkpoint_is_a_clear_error(damage) -> None:  # type: ignore[no-untyped-def]
    spec = load_world("empty")
    sim = KheperaSim(spec)
    sim.reset(seed=1)
    state = sim.to_state()
    damage(state)
    with pytest.raises(ValidationError, match="not a Khepera simulator checkpoint"):
        KheperaSim.from_state(spec, state)


def test_checkpoint_rows_are_decoded_with_their_digest_checked() -> None:
    event = StoredEvent(7, "k", 3, "GoalMarked", 1, 0, "", GoalMarked((0.0,) * 11))
    text = checkpoints.encode_checkpoint("khepera", event, {"a": [1, 2.5]})
    good = checkpoints.decode(7, text)
    assert (good.robot, good.version, good.world) == ("khepera", 3, {"a": [1, 2.5]})
    checkpoints.check_event(good, event)
    for bad, message in ((text.replace("2.5", "2.6"), "digest mismatch"),
                         ("{", "not JSON"), ('{"format":1}', "missing or mistyped"),
                         ("[]", "not a format-1")):
        with pytest.raises(checkpoints.CheckpointError, match=message):
            checkpoints.decode(7, bad)
    other = StoredEvent(7, "k", 3, "GoalMarked", 1, 0, "", GoalMarked((1.0,) * 11))
    with pytest.raises(checkpoints.CheckpointError, match="another event"):
        checkpoints.check_event(good, other)
