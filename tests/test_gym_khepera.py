"""RobotaTeach/Khepera-v0: passes Gymnasium's checker, same seed same rollout, and a learned
hierarchy run as a policy does exactly what ``evaluate`` did in the same trial."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import robota_teach as rt  # noqa: E402
import robota_teach.gym as rg  # noqa: E402
from robota_teach.core.khepera.events import RunFinished  # noqa: E402
from robota_teach.core.trajectory import Trajectory  # noqa: E402


def test_the_environment_passes_gymnasiums_checker() -> None:
    env = gym.make(rg.KHEPERA_ID)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        check_env(env.unwrapped)
    assert env.action_space == gym.spaces.Discrete(8)
    assert env.observation_space.shape == (11,)
    assert env.observation_space.dtype == np.float64
    assert env.unwrapped.criterion == "scared-of-light" and env.unwrapped.budget == 200


def random_rollout(env, seed: int, n: int) -> tuple[list, list[float], list]:
    obs, _ = env.reset(seed=seed)
    actions = np.random.default_rng(seed).integers(0, 8, size=n)
    seen, rewards, poses = [obs], [], []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(int(a))
        seen.append(obs)
        rewards.append(reward)
        poses.append(info["pose"])
        if terminated or truncated:
            break
    return seen, rewards, poses


def test_the_same_seed_gives_the_same_rollout() -> None:
    env = gym.make(rg.KHEPERA_ID)
    first = random_rollout(env, 11, 60)
    again = random_rollout(env, 11, 60)
    other = random_rollout(env, 12, 60)
    assert all(np.array_equal(a, b) for a, b in zip(first[0], again[0], strict=True))
    assert first[1:] == again[1:]
    assert not np.array_equal(first[0][0], other[0][0])


def test_resets_walk_through_the_trials_of_one_evaluation_seed() -> None:
    env = gym.make(rg.KHEPERA_ID)
    _, info0 = env.reset(seed=7)
    _, info1 = env.reset()
    _, again = env.reset(seed=7, options={"trial": 1})
    assert (info0["trial"], info1["trial"], again["trial"]) == (0, 1, 1)
    assert info1["sim_seed"] == again["sim_seed"] and info1["pose"] == again["pose"]
    assert info0["pose"] != info1["pose"]


def test_the_budget_truncates_and_the_last_step_carries_the_verdict() -> None:
    env = gym.make(rg.KHEPERA_ID, steps=5)
    env.reset(seed=1)
    for n in range(5):
        _, reward, terminated, truncated, info = env.step(1)  # backward
        assert not terminated and truncated == (n == 4)
    assert reward == (1.0 if info["success"] else 0.0)
    assert info["measures"]["lamp_off_seconds"] + info["measures"]["lamp_on_seconds"] > 0
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(8)


def kept_trials(db: rt.Database, session: str, trials: int, seed: int,
                competence: str | None = None) -> list[tuple[Trajectory, RunFinished]]:
    result = db.sessions[session].evaluate(competence, trials=trials, seed=seed, keep=True)
    out = []
    for name in result["kept"]:
        stream = db.sessions[name].events()
        finished = next(e.event for e in stream if isinstance(e.event, RunFinished))
        out.append((Trajectory.from_events(stream), finished))
    return out


def assert_agree(env, trial: int, seed: int, trajectory: Trajectory, finished) -> None:
    policy = rg.HierarchyPolicy.of(env)
    run = rg.rollout(env, policy, seed=seed, trial=trial)
    assert run.primitives == trajectory.primitives
    assert [tuple(o) for o in run.observations[:len(trajectory)]] == \
        [tuple(s) for s in trajectory.states]
    assert run.poses[:-1] == trajectory.poses and run.poses[-1] == trajectory.end_pose
    assert run.outcome == finished.reason
    assert run.success == finished.summary["success"]
    assert sum(run.rewards) == (1.0 if run.success and run.outcome in ("steps", "settled")
                                else 0.0)


@pytest.fixture(scope="module")
def lessons_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("gym") / "gym.db"
    with rt.open(path) as db:
        db.teach("scared-of-light", session="light")
        k = db.sessions.new("task", robot="khepera", world="obstacle-room", seed=3)
        k.learn_start("task", "Creep", k=1)
        k.mould("forward", times=3)
        k.goal()
        k.learn_stop()
    return path


def test_a_learned_behaviour_as_a_policy_repeats_evaluates_trials_exactly(lessons_db) -> None:
    with rt.open(lessons_db) as db:
        kept = kept_trials(db, "light", trials=3, seed=5)
    env = gym.make(rg.KHEPERA_ID, db=str(lessons_db), session="light")
    assert env.unwrapped.competence == "ScaredOfLight" and env.unwrapped.budget == 200
    for trial, (trajectory, finished) in enumerate(kept):
        assert len(trajectory) == 200 and finished.reason == "steps"
        assert_agree(env, trial, 5, trajectory, finished)
    env.close()


def test_a_task_that_reaches_its_goal_ends_the_policy_as_evaluate_ends_the_trial(
        lessons_db) -> None:
    with rt.open(lessons_db) as db:
        kept = kept_trials(db, "task", trials=4, seed=2, competence="Creep")
    reasons = {finished.reason for _, finished in kept}
    assert "goal" in reasons  # the policy returns None there, as the executor stops
    env = gym.make(rg.KHEPERA_ID, db=str(lessons_db), session="task", competence="Creep")
    for trial, (trajectory, finished) in enumerate(kept):
        assert_agree(env, trial, 2, trajectory, finished)
    env.close()


def test_a_policy_needs_a_session() -> None:
    with pytest.raises(ValueError, match="without a session"):
        rg.HierarchyPolicy.of(gym.make(rg.KHEPERA_ID))
