"""stable-baselines3 adapter of the goal-conditioned form: :class:`ThrowGoalVecEnv`, the
native vector env as an SB3 ``VecEnv`` with dict observations, for ``MultiInputPolicy``
and ``HerReplayBuffer`` (its own module, so that :mod:`throwlab.sb3` stays as it is).

```python
from stable_baselines3 import SAC, HerReplayBuffer
from throwlab.sb3_goal import ThrowGoalVecEnv

venv = ThrowGoalVecEnv(num_envs=8, goals="random", max_throws=1)
model = SAC("MultiInputPolicy", venv, gamma=0.0, replay_buffer_class=HerReplayBuffer,
            replay_buffer_kwargs={"goal_selection_strategy": "future", "n_sampled_goal": 4})
```
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from . import _native
from ._options import exclusive
from .goal_env import (
    GOAL_DIM,
    NO_MEASUREMENT_GOAL,
    GoalObs,
    GoalReward,
    _GoalMethods,
    goal_observation_space,
)
from .sb3 import ThrowVecEnv

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from ._options import EnvOptions

__all__ = ["ThrowGoalVecEnv"]


class ThrowGoalVecEnv(_GoalMethods, ThrowVecEnv):
    """:class:`throwlab.sb3.ThrowVecEnv` in the goal-conditioned form of
    :class:`throwlab.ThrowGoalEnv`: observations are dicts of batched arrays
    (``observation`` (N, 6) float32, ``achieved_goal`` and ``desired_goal`` (N, 2)
    float64), rewards are ``compute_reward`` of each throw, and ``compute_reward`` is
    reachable as ``env_method("compute_reward", ...)``, as ``HerReplayBuffer`` calls it.

    Same keyword arguments, seeding, reset-on-done and infos as ``ThrowVecEnv``;
    ``terminal_observation`` is the dict of the last throw; every info also holds
    ``is_success`` (‖e‖ ≤ ``success_tolerance``; SB3 logs its rate).
    """

    def __init__(self, num_envs: int = 1, **options: Unpack[EnvOptions]) -> None:
        super().__init__(num_envs, **options)
        self.goal_reward = GoalReward(self.config)
        self.observation_space = goal_observation_space(self.observation_space)
        n = self.num_envs
        self._goals = np.zeros((n, GOAL_DIM))
        self._last_goals = np.zeros((n, GOAL_DIM))
        self._apexes = np.zeros((n, GOAL_DIM))

    def _read_goals(self) -> None:
        _native.vec_goals_into(self._native, self._goals, self._last_goals, self._apexes)

    def _dict(self, flat: NDArray[np.float32], achieved: NDArray[np.float64]) -> GoalObs:
        return {
            "observation": flat[:, GOAL_DIM:].copy(),
            "achieved_goal": achieved,
            "desired_goal": self.goal_reward.to_goal(self._goals),
        }

    @exclusive
    def reset(self) -> GoalObs:  # type: ignore[override]
        # ThrowVecEnv.reset without its lock (this call holds it)
        unlocked = getattr(ThrowVecEnv.reset, "__wrapped__")
        flat = cast(Callable[[ThrowVecEnv], np.ndarray], unlocked)(self)
        self._read_goals()
        return self._dict(flat, np.full((self.num_envs, GOAL_DIM), NO_MEASUREMENT_GOAL))

    @exclusive
    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        b = self._buf
        g = self.goal_reward
        b.step(self._native, actions)
        self._read_goals()
        achieved = g.achieved(self._apexes)
        rewards = g.reward_of(achieved, g.to_goal(self._last_goals))
        self._episode_return += rewards
        self._episode_length += 1
        dones = b.terminated | b.truncated
        tol = g.success_tolerance
        infos: list[dict[str, Any]] = [
            {"error_norm": float(e) if m else None, "error_m": float(e) if m else None,
             "reward_m": r, "is_success": bool(m and e <= tol)}
            for e, m, r in zip(b.error_norm.tolist(), b.measured.tolist(), b.reward_m.tolist())
        ]
        obs = self._dict(b.obs, achieved.copy())
        done_idx = np.flatnonzero(dones)
        if done_idx.size:
            self._end_episodes(
                done_idx, infos, lambda i: {k: v[i].copy() for k, v in obs.items()}
            )
            self._read_goals()
            fresh = self._dict(b.obs, achieved)
            fresh["achieved_goal"][done_idx] = NO_MEASUREMENT_GOAL
            for key in obs:
                obs[key][done_idx] = fresh[key][done_idx]
        return obs, rewards.astype(np.float32), dones.copy(), infos
