"""``RobotaTeach/Robota-v0``: teaching the Robota doll, as a Gymnasium environment.

The agent is the demonstrator and the doll (its detectors and DRAMA network) is the
environment, so an agent learns to *teach*: which movements to show, when, and which key to
press, so that each key retrieves the sequence a lesson asks for.

- Actions: ``Discrete``, the demonstrator's acts in ``ACTS`` order: wait one tick (50 ms), wait
  ten ticks, press key 1..K, touch one of the five switches, show one of the four movements,
  tilt the doll to the other posture. Every act but a wait takes one tick, as on the command
  line.
- Observations: ``MultiBinary`` of every DRAMA unit's bit (``unit_names(K)`` order: infra-red
  receptors, switches, tilt, keys, motors) after the act: what the doll's detectors see and
  what its motors do.
- Reward: the change in the number of the lesson's items (default ``robota-sequences``: eight
  action sequences on keys) that the doll retrieves correctly, in order and with delays within
  a tick, scored exactly as ``evaluate`` scores a lesson. The episode terminates when every
  item is retrieved and is truncated after ``max_steps`` acts. ``info`` has the tick, the
  number of items retrieved and which.
- ``reset(seed=)`` starts a new doll; the doll's simulation is deterministic, so the same acts
  give the same observations and rewards.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from robota_teach.core.events import DomainEvent
from robota_teach.core.robota.evaluation import Goal, evaluate
from robota_teach.core.robota.events import (
    DemonstratorMoved,
    DollTilted,
    KeyPressed,
    SwitchTouched,
    TicksWaited,
)
from robota_teach.core.robota.lesson_format import Lesson, parse_lesson
from robota_teach.core.robota.units import MOVES, SWITCHES, unit_names
from robota_teach.core.session import SessionStarted


def acts_for(keys: int) -> tuple[tuple[str, Any], ...]:
    """The action table: (verb, argument) for each action index."""
    return (("wait", 1), ("wait", 10), *(("press", k) for k in range(1, keys + 1)),
            *(("touch", s) for s in SWITCHES), *(("show", m) for m in MOVES), ("tilt", None))


def lesson_of(lesson: str) -> Lesson:
    """A built-in Robota lesson by name, or a lesson file."""
    from robota_teach.app.lessons import find_lesson
    from robota_teach.core.errors import ValidationError

    header = find_lesson(lesson)
    if header.robot != "robota":
        raise ValidationError(f"lesson {header.name!r} teaches a {header.robot}, not a robota")
    return parse_lesson(Path(header.path).read_text(encoding="utf-8"), Path(header.path).name)


class RobotaEnv(gym.Env[np.ndarray, np.int64]):
    """The doll taught by an agent playing the demonstrator (see the module docstring)."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, lesson: str = "robota-sequences", max_steps: int = 2000) -> None:
        from robota_teach.app.robota import settings_for

        self.lesson = lesson_of(lesson)
        self.settings = settings_for(self.lesson.keys, self.lesson.drama)
        self.goals = [Goal(i.name, i.trigger, i.targets, i.delays, i.kind)
                      for i in self.lesson.items]
        self.units = unit_names(self.lesson.keys)
        self.acts = acts_for(self.lesson.keys)
        self.max_steps = max_steps
        self.action_space = spaces.Discrete(len(self.acts))
        self.observation_space = spaces.MultiBinary(len(self.units))
        self.world: Any = None
        self._steps = 0
        self._retrieved: list[str] = []
        self._digest = ""

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        from robota_teach.sim.robota.world import RobotaWorld

        super().reset(seed=seed)
        doll_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31))
        self.world = RobotaWorld(SessionStarted("gym", "robota", doll_seed,
                                                settings=dict(self.settings)))
        self._steps = 0
        self._retrieved, self._digest = [], ""
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.world is None:
            raise RuntimeError("call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        self.world.act(self._event(*self.acts[int(action)]))
        self._steps += 1
        before = len(self._retrieved)
        self._score()
        reward = float(len(self._retrieved) - before)
        terminated = len(self._retrieved) == len(self.goals)
        truncated = not terminated and self._steps >= self.max_steps
        return self._observation(), reward, terminated, truncated, self._info()

    def action_name(self, action: int) -> str:
        verb, arg = self.acts[action]
        return verb if arg is None else f"{verb} {arg}"

    def _event(self, verb: str, arg: Any) -> DomainEvent:
        if verb == "wait":
            return TicksWaited(int(arg))
        if verb == "press":
            return KeyPressed(int(arg))
        if verb == "touch":
            return SwitchTouched(str(arg))
        if verb == "show":
            return DemonstratorMoved(str(arg))
        posture = "horizontal" if self.world.body.posture == "vertical" else "vertical"
        return DollTilted(posture)

    def _score(self) -> None:
        """Which items the doll retrieves now (scored again only when the network changed)."""
        digest = self.world.net.matrices_digest()
        if digest != self._digest:
            self._digest = digest
            result = evaluate(self.world.net, self.lesson.keys, self.goals)
            self._retrieved = [item["item"] for item in result["items"] if item["correct"]]

    def _observation(self) -> np.ndarray:
        bits = self.world.detectors.bits
        return np.array([bits.get(u, 0) for u in self.units], dtype=np.int8)

    def _info(self) -> dict[str, Any]:
        return {"tick": self.world.clock, "step": self._steps,
                "retrieved": list(self._retrieved), "items": len(self.goals)}


__all__ = ["RobotaEnv", "acts_for", "lesson_of"]
