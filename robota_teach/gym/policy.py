"""A learned hierarchy as a Gymnasium policy, and rollouts that agree with ``evaluate``.

The executor that runs a hierarchy (``core.khepera.selection.Executor``) drives its simulator
itself: it asks for the state and calls ``step``. :class:`HierarchyPolicy` turns that around.
The executor runs in a helper thread against a stand-in simulator; each ``step`` it makes hands
the primitive out as the policy's action and waits for the environment's next observation.
The two sides strictly take turns, so the executor makes exactly the choices it makes in
``evaluate``, on exactly the states the environment returns. When the competence ends by
itself (a task at its goal, a sequence done, a stall) the policy returns None and ``outcome``
says why.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from robota_teach.app.khepera_trials import step_caps
from robota_teach.core.khepera.competences import PRIMITIVES
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.khepera.selection import Executor


class _Abandoned(BaseException):
    """Ends the executor thread of a policy that was reset or closed (not an error)."""


class _StandIn:
    """The simulator the executor sees: the environment's latest observation, and a ``step``
    that hands the primitive to the policy's caller and waits for the next observation."""

    def __init__(self, state: tuple[float, ...]) -> None:
        self.state = state
        self.inbox: queue.Queue[tuple[tuple[float, ...], dict[str, Any]] | None] = queue.Queue()
        self.outbox: queue.Queue[tuple[str, Any]] = queue.Queue()

    def state_vector(self) -> tuple[float, ...]:
        return self.state

    def step(self, primitive: str, continuous: bool = False) -> tuple[Any, dict[str, Any]]:
        self.outbox.put(("act", primitive))
        reply = self.inbox.get()
        if reply is None:
            raise _Abandoned
        self.state, info = reply
        return self.state, info


class HierarchyPolicy:
    """``policy(observation, info) -> action`` (an index into ``PRIMITIVES``) or None when the
    competence has ended; ``outcome`` then says how (goal, done, stalled, steps)."""

    def __init__(self, hierarchy: Hierarchy, competence: str, max_steps: int,
                 continuous: bool = False, task_caps: dict[str, int] | None = None) -> None:
        """``task_caps``: the tasks' step caps in discrete steps, as ``evaluate`` gives them."""
        self.hierarchy = hierarchy
        self.competence = competence
        self.max_steps = max_steps
        self.continuous = continuous
        self.task_step_cap, self.task_caps = step_caps(continuous, task_caps)
        self.outcome: str | None = None
        self._stand_in: _StandIn | None = None
        self._thread: threading.Thread | None = None

    @classmethod
    def of(cls, env: Any) -> HierarchyPolicy:
        """The policy of the session a ``KheperaEnv`` was made for (its hierarchy, competence,
        budget and mode)."""
        inner = env.unwrapped
        if inner.hierarchy is None or inner.competence is None:
            raise ValueError("this environment was made without a session; give db= and "
                             "session= to gymnasium.make to run its hierarchy")
        return cls(inner.hierarchy, inner.competence, inner.budget, inner.continuous,
                   inner.judging.task_caps)

    def __call__(self, observation: Sequence[float] | np.ndarray,
                 info: dict[str, Any] | None = None) -> int | None:
        state = tuple(float(v) for v in observation)
        if self.outcome is not None:
            return None
        if self._stand_in is None:
            self._start(state)
        else:
            collided = bool((info or {}).get("collided", False))
            self._stand_in.inbox.put((state, {"collided": collided}))
        assert self._stand_in is not None
        kind, value = self._stand_in.outbox.get()
        if kind == "act":
            return PRIMITIVES.index(value)
        self._join()
        if kind == "error":
            raise value
        self.outcome = str(value)
        return None

    def reset(self) -> None:
        """Forget the running execution (call it with the environment's ``reset``)."""
        if self._stand_in is not None and self._thread is not None and self._thread.is_alive():
            self._stand_in.inbox.put(None)
        self._join()
        self.outcome = None

    close = reset

    def _start(self, state: tuple[float, ...]) -> None:
        stand_in = self._stand_in = _StandIn(state)

        def execute() -> None:
            try:
                trace = Executor(self.hierarchy, stand_in, self.max_steps, self.continuous,
                                 self.task_step_cap, task_caps=self.task_caps
                                 ).run(self.competence)
            except _Abandoned:
                return
            except Exception as exc:  # handed to the caller, raised there
                stand_in.outbox.put(("error", exc))
                return
            stand_in.outbox.put(("done", trace.reason))

        self._thread = threading.Thread(target=execute, name="hierarchy-policy", daemon=True)
        self._thread.start()

    def _join(self) -> None:
        if self._thread is not None:
            self._thread.join()
        self._thread = None
        self._stand_in = None


@dataclass
class Rollout:
    """One episode: the actions taken, every observation (the first from ``reset``), the
    rewards, how it ended and the criterion's verdict."""

    trial: int
    actions: list[int]
    observations: list[np.ndarray]
    rewards: list[float]
    infos: list[dict[str, Any]]
    outcome: str
    success: bool

    @property
    def primitives(self) -> list[str]:
        return [PRIMITIVES[a] for a in self.actions]

    @property
    def poses(self) -> list[tuple[float, float, float]]:
        """The pose before each step and after the last."""
        return [info["pose"] for info in self.infos]


def rollout(env: Any, policy: HierarchyPolicy, seed: int | None = None,
            trial: int | None = None) -> Rollout:
    """Run one episode of ``env`` with ``policy``: ``reset(seed=seed)`` (trial ``trial``, or
    the next one), then step until the episode ends or the competence does."""
    options = {"trial": trial} if trial is not None else None
    observation, info = env.reset(seed=seed, options=options)
    policy.reset()
    actions, observations, rewards, infos = [], [observation], [], [info]
    outcome = None
    try:
        while outcome is None:
            action = policy(observation, info)
            if action is None:
                outcome = policy.outcome or "done"
                break
            observation, reward, terminated, truncated, info = env.step(action)
            actions.append(action)
            observations.append(observation)
            rewards.append(float(reward))
            infos.append(info)
            if terminated:
                outcome = "settled"
            elif truncated:  # ended here, or would it have gone on? (as evaluate tells)
                outcome = "steps" if policy(observation, info) is not None else policy.outcome
    finally:
        policy.reset()
    success, _ = env.unwrapped.verdict(str(outcome))
    return Rollout(env.unwrapped.trial, actions, observations, rewards, infos, str(outcome),
                   bool(success))
