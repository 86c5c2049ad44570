"""``RobotaTeach/Khepera-v0``: the simulated Khepera as a Gymnasium environment.

- Actions: ``Discrete(8)``, the primitives in ``PRIMITIVES`` order (forward, backward,
  turn_right, turn_left, raise_arm, lower_arm, open_gripper, close_gripper), discrete steps
  (1 cm, 5 degrees) unless ``continuous=True``.
- Observations: ``Box`` of the 11 named state features (``KHEPERA_FEATURES`` order), float64:
  exactly the state vector a memory table reads.
- Episodes are evaluation trials. ``reset(seed=s)`` starts trial 0 of an evaluation with seed
  ``s``; every later ``reset()`` the next trial; ``options={"trial": i}`` picks one. Trial
  ``i`` draws its world and simulator seed from ``(s, i)`` exactly as ``evaluate --seed s``
  does, so episode ``i`` is ``evaluate``'s trial ``i``.
- The criterion decides reward and end: the episode terminates when the run reaches the
  criterion's placement (Tidy Up: every object where it belongs), as ``evaluate`` stops it, and
  is truncated at the evaluation's step budget. The reward is 0 until the last step, which
  earns 1 if the criterion judges the run a success. ``info`` carries the primitive, whether
  it was blocked, the collisions so far, pose and tick, and at the end ``success`` and what
  the criterion measured.

With ``db`` and ``session`` the environment takes the session's evaluation settings (world
template, criterion, budget) and offers its learned hierarchy to :class:`HierarchyPolicy`.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from robota_teach.core.khepera.competences import PRIMITIVES, STATE_FEATURES
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.gym._trials import Judging, judging_for, session_judging
from robota_teach.sim.khepera import body as B

FEATURE_BOUNDS: dict[str, tuple[float, float]] = {
    "repulsive_force": (0.0, 8.0 * B.IR_MAX),  # the IR vector's length: 8 sensors at most
    "repulsive_angle": (-math.pi, math.pi),
    "light_distance": (0.0, B.LIGHT_MAX_DISTANCE),
    "light_angle": (-math.pi, math.pi),
    "bars_seen": (0.0, B.CAMERA_PIXELS / 2),
    "bar_size": (0.0, float(B.CAMERA_PIXELS)),
    "bar_std": (0.0, B.CAMERA_PIXELS / 2),
    "arm_up": (0.0, 1.0),
    "gripper_open": (0.0, 1.0),
    "object_in_gripper": (0.0, 1.0),
    "resistivity": (0.0, 1.0),
}


class KheperaEnv(gym.Env[np.ndarray, np.int64]):
    """The Khepera in evaluation trials (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, db: str | None = None, session: str | None = None,
                 competence: str | None = None, criterion: str | None = None,
                 steps: int | None = None, template: str | None = None,
                 continuous: bool = False, render_mode: str | None = None) -> None:
        self.hierarchy: Hierarchy | None = None
        self.competence: str | None = None
        self._store: Any = None
        if session is not None:
            from robota_teach.app.database import open_store

            self._store = open_store(db or "robota-teach.db", create=False)
            self.hierarchy, self.competence, self.judging = session_judging(
                self._store, session, competence, criterion, steps, continuous)
        else:
            self.judging = judging_for(criterion, steps, template, continuous=continuous)
        self.session = session
        self.continuous = continuous
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(len(PRIMITIVES))
        low, high = zip(*(FEATURE_BOUNDS[f] for f in STATE_FEATURES), strict=True)
        self.observation_space = spaces.Box(np.array(low), np.array(high), dtype=np.float64)
        self.evaluation_seed: int | None = None
        self.trial = -1
        self._world: Any = None
        self._spec: Any = None
        self._steps = 0

    @property
    def budget(self) -> int:
        return self.judging.budget

    @property
    def criterion(self) -> str:
        return self.judging.criterion

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.evaluation_seed, self.trial = int(seed), -1
        elif self.evaluation_seed is None:
            self.evaluation_seed, self.trial = int(self.np_random.integers(2**31)), -1
        trial = (options or {}).get("trial")
        self.trial = self.trial + 1 if trial is None else int(trial)
        self._spec, sim_seed = self.judging.trial(self.evaluation_seed, self.trial)
        self._world = self.judging.world(self._spec, sim_seed)
        self._steps = 0
        info = {"trial": self.trial, "evaluation_seed": self.evaluation_seed,
                "sim_seed": sim_seed, **self._where()}
        return self._observation(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._world is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        primitive = PRIMITIVES[int(action)]
        _, step_info = self._world.step(primitive, continuous=self.continuous)
        self._steps += 1
        terminated = self.judging.placed(self._world)
        truncated = not terminated and self._steps >= self.budget
        info: dict[str, Any] = {"primitive": primitive,
                                "collided": bool(step_info.get("collided", False)),
                                "collisions": self._world.sim.collisions(), **self._where()}
        reward = 0.0
        if terminated or truncated:
            success, measures = self.verdict("settled" if terminated else "steps")
            info.update(success=success, measures=measures)
            reward = 1.0 if success else 0.0
        return self._observation(), reward, terminated, truncated, info

    def verdict(self, outcome: str = "steps") -> tuple[bool, dict[str, float]]:
        """The criterion's verdict on the episode so far (as ``evaluate`` would judge a trial
        that ended here by ``outcome``: goal, done, steps, stalled or settled)."""
        return self.judging.verdict(self._world, outcome)

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array" or self._world is None:
            return None
        import matplotlib.pyplot as plt

        from robota_teach.sim.khepera.plot import draw_run

        fig = draw_run(self._world.sim.spec, self._world.path, start=self._spec,
                       ticks=self._world.ticks, title=f"trial {self.trial}, step {self._steps}")
        fig.canvas.draw()
        image = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
        plt.close(fig)
        return image

    def close(self) -> None:
        if self._store is not None:
            self._store.close()
            self._store = None

    def _observation(self) -> np.ndarray:
        return np.array(self._world.state_vector(), dtype=np.float64)

    def _where(self) -> dict[str, Any]:
        pose = self._world.sim.pose
        return {"pose": (pose.x, pose.y, pose.heading), "tick": int(self._world.sim.tick),
                "step": self._steps}


__all__ = ["FEATURE_BOUNDS", "Judging", "KheperaEnv"]
