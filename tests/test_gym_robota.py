"""RobotaTeach/Robota-v0: passes Gymnasium's checker, is deterministic, and rewards exactly the
lesson items the doll has learned to retrieve."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import robota_teach.gym as rg  # noqa: E402


def act(env, name: str):
    names = [env.unwrapped.action_name(i) for i in range(env.action_space.n)]
    return env.step(names.index(name))


def test_the_environment_passes_gymnasiums_checker() -> None:
    env = gym.make(rg.ROBOTA_ID)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    assert env.action_space == gym.spaces.Discrete(2 + 8 + 5 + 4 + 1)
    assert env.observation_space == gym.spaces.MultiBinary(23)
    assert env.unwrapped.units[0] == "ir:chest_left" and env.unwrapped.units[-1] == \
        "motor:head_right"


def test_teaching_key_1_its_sequence_earns_one_item() -> None:
    env = gym.make(rg.ROBOTA_ID)
    obs, info = env.reset(seed=0)
    assert info == {"tick": 0, "step": 0, "retrieved": [], "items": 8}
    on = dict(zip(env.unwrapped.units, obs, strict=True))
    assert on["tilt:vertical"] == 1 and sum(obs) == 1
    rewards = []
    for name in ("show hand-left", "wait 10", "show hand-right", "wait 10", "press 1"):
        obs, reward, terminated, truncated, info = act(env, name)
        rewards.append(reward)
    assert rewards == [0.0, 0.0, 0.0, 0.0, 1.0]  # lesson item 1: both hands, 0.5 s apart
    assert info["retrieved"] == ["sequence 1"] and info["tick"] == 23
    assert dict(zip(env.unwrapped.units, obs, strict=True))["key:1"] == 1
    assert not terminated and not truncated
    obs, reward, *_ = act(env, "press 2")  # key 2 with nothing shown before it: no item
    assert reward == 0.0


def test_the_same_seed_and_acts_give_the_same_episode() -> None:
    env = gym.make(rg.ROBOTA_ID, max_steps=40)

    def episode(seed: int) -> list:
        obs, _ = env.reset(seed=seed)
        seen = [obs]
        for a in np.random.default_rng(seed).integers(0, env.action_space.n, size=40):
            obs, reward, terminated, truncated, info = env.step(int(a))
            seen.append((obs.tobytes(), reward, info["tick"]))
            if terminated or truncated:
                break
        assert truncated
        return seen

    first, again = episode(4), episode(4)
    assert first[1:] == again[1:] and np.array_equal(first[0], again[0])


def test_a_khepera_lesson_is_refused() -> None:
    from robota_teach.core.errors import ValidationError

    with pytest.raises(ValidationError, match="teaches a khepera"):
        gym.make(rg.ROBOTA_ID, lesson="scared-of-light")
