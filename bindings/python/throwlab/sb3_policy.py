"""Trained stable-baselines3 policies as Python learners (issue 25, item 4): a policy trained
on ``throwlab/Throw-v0`` (``ThrowVecEnv``, ``MlpPolicy``) or on the goal-conditioned
``throwlab/ThrowGoal-v0`` (``ThrowGoalVecEnv``, ``MultiInputPolicy``) runs on every scenario
of the Rust runner (:func:`throwlab.run_scenario`) and is ranked on the leaderboard
(:func:`throwlab.leaderboard`) beside the Rust learners, its training throws counted.

```python
import throwlab
from stable_baselines3 import PPO
from throwlab.sb3 import ThrowVecEnv
from throwlab.sb3_policy import SB3PolicyLearner

model = PPO("MlpPolicy", ThrowVecEnv(16, goals="random", max_throws=1), gamma=0.0)
model.learn(200_000)
learner = SB3PolicyLearner(model, name="sb3-ppo")
episodes = throwlab.run_scenario(learner, "budget", "paper", range(4))
```

What a throw sees (``propose``): exactly the observation the env shows the policy at that
throw, built from the runner's ``goal`` and ``observation`` (the scenario's env: the
default, scaled observation form of SPEC §7) and what the learner saw in ``learn``:

- **Throw-v0 policies**: the 8 components of ``ThrowEnv``'s observation as float32 (the
  env's cast of the Rust ``f64`` observation). With ``observation="scaled"`` (the default)
  the goal and error components are the runner's own (Rust's ``ObservationMode``
  arithmetic); with ``"raw"`` the goal is ``goal`` in m and the error e = goal − measured
  apex (clipped to ±``RAW_ERROR_CLIP``, Rust's arithmetic restated) from ``learn``.
- **ThrowGoal-v0 policies**: the dict of ``ThrowGoalEnv``: ``observation`` (the flat
  observation without its goal, float32), ``desired_goal`` (``GoalReward.to_goal`` of
  ``goal``, as the goal envs compute it) and ``achieved_goal`` (the last measured apex by
  ``GoalReward.achieved``; :data:`throwlab.NO_MEASUREMENT_GOAL` before the first throw and
  after a throw without measurement).
- **Zero-shot** (``zero_shot=True``, the default for a policy trained on one-throw episodes,
  ``max_throws=1``, as every committed recipe is): every throw is shown the observation of a
  first throw at its goal (error, last action and progress at their reset values, the
  sentinel ``achieved_goal``), the only observations such a policy ever saw;
  ``sb3_compare.py`` evaluates the same way. Otherwise the observation continues through the
  episode (last error, last normalised command and throws / the scenario's throws, as
  ``ThrowEnv(max_throws=<scenario throws>)`` shows them).

The action: ``model.predict(obs, deterministic=True)`` (SB3 clips it to the action space),
mapped onto the raw command (α, β, θs) by the native action box of the policy's env
(``ThrowEnv.command_of``: the function ``step`` uses), so the command equals, bit for bit,
the one the env throws for that action. The policy does not learn during an episode.

Errors: a model whose observation or action space is not the one its env options give
(another observation form, a wrong shape, a ``VecNormalize``-style space, a goal model given
flat options) raises :class:`PolicySpaceError` (an ``InvalidConfigError``) naming the space;
bad env options raise :class:`throwlab.InvalidConfigError`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from ._native import OBS_DIM, RAW_ERROR_CLIP, InvalidConfigError
from .env import ThrowEnv
from .goal_env import GOAL_DIM, NO_MEASUREMENT_GOAL, GoalReward, ThrowGoalEnv

__all__ = ["PolicySpaceError", "SB3PolicyLearner", "env_options_of"]

#: The env options that shape what a policy sees and does; read from a model's training
#: env (``ThrowVecEnv.config``) when none are given.
POLICY_OPTIONS: tuple[str, ...] = (
    "action_box", "observation", "reward", "reward_clip", "max_throws"
)
#: How close the runner's goal components must be to the scaled goal (a check that the
#: runner's observation is the scaled form; the two computations differ by rounding only,
#: and an observation given as float32 by float32 rounding, < 1e-7).
GOAL_CHECK_TOLERANCE = 1e-6


class PolicySpaceError(InvalidConfigError):
    """A model whose observation or action space differs from its env's (named)."""


def env_options_of(model: Any) -> dict[str, Any]:
    """The :data:`POLICY_OPTIONS` of the env ``model`` was trained on (its
    ``get_env().config``, a ``ThrowVecEnv``'s), or ``{}`` when it has none (a loaded
    model)."""
    get_env = getattr(model, "get_env", None)
    env = get_env() if callable(get_env) else None
    config = getattr(env, "config", None)
    if not isinstance(config, Mapping):
        return {}
    return {k: config[k] for k in POLICY_OPTIONS if k in config}


def _box_mismatch(name: str, got: Any, want: spaces.Box) -> str | None:
    if not isinstance(got, spaces.Box):
        return f"{name} is {got!r}, the env's is {want!r}"
    if got.shape != want.shape or got.dtype != want.dtype:
        return f"{name} is {got!r}, the env's is {want!r}"
    if not (np.array_equal(got.low, want.low) and np.array_equal(got.high, want.high)):
        return f"{name} has bounds {got.low}..{got.high}, the env's {want.low}..{want.high}"
    return None


def _space_mismatch(model: Any, env: ThrowEnv | ThrowGoalEnv) -> str | None:
    """Why ``model``'s spaces are not ``env``'s (None when they are)."""
    obs, want = getattr(model, "observation_space", None), env.observation_space
    if isinstance(want, spaces.Dict):
        if not isinstance(obs, spaces.Dict) or set(obs.spaces) != set(want.spaces):
            return f"observation_space is {obs!r}, the goal env's is {want!r}"
        for key, sub in want.spaces.items():
            assert isinstance(sub, spaces.Box)
            why = _box_mismatch(f"observation_space[{key!r}]", obs.spaces[key], sub)
            if why:
                return why
    else:
        assert isinstance(want, spaces.Box)
        why = _box_mismatch("observation_space", obs, want)
        if why:
            return why
    assert isinstance(env.action_space, spaces.Box)
    return _box_mismatch("action_space", getattr(model, "action_space", None), env.action_space)


class SB3PolicyLearner:
    """A trained SB3 policy (or one per training seed) as a learner of the byo protocol
    (:mod:`throwlab.byo`): ``reset`` / ``propose`` / ``learn``, ``name``,
    ``training_throws`` and ``learner_class = "rl"``.

    ``models``: one SB3 model (``predict(obs, deterministic=True)``) or several, all of one
    form; episode seed s throws with ``models[s % len(models)]`` (several training seeds
    ranked as one learner). ``env_options``: the options of the training env (those of
    :data:`POLICY_OPTIONS`, e.g. ``action_box="rl", max_throws=1``); by default read from
    the first model's env (:func:`env_options_of`), else the RL defaults of ``ThrowEnv``.
    Whether the policy is goal-conditioned follows its observation space (a ``Dict``).
    ``name`` defaults to ``"sb3-<algorithm>"``, ``training_throws`` to the largest
    ``num_timesteps`` of the models, ``zero_shot`` (see the module doc) to
    ``max_throws == 1``.
    """

    learner_class = "rl"

    def __init__(
        self,
        models: Any,
        *,
        name: str | None = None,
        training_throws: int | None = None,
        zero_shot: bool | None = None,
        env_options: Mapping[str, Any] | None = None,
    ) -> None:
        self.models: list[Any] = list(models) if isinstance(models, Sequence) else [models]
        if not self.models:
            raise InvalidConfigError("models: give at least one SB3 model")
        options = (
            dict(env_options) if env_options is not None else env_options_of(self.models[0])
        )
        unknown = sorted(set(options) - set(POLICY_OPTIONS))
        if unknown:
            raise InvalidConfigError(
                f"env_options {unknown}: a policy's env options are {', '.join(POLICY_OPTIONS)}"
            )
        goal = isinstance(getattr(self.models[0], "observation_space", None), spaces.Dict)
        self.goal_conditioned: bool = goal
        self._env: ThrowEnv | ThrowGoalEnv = (
            ThrowGoalEnv(goals="random", **options)
            if goal
            else ThrowEnv(goals="random", **options)
        )
        for i, model in enumerate(self.models):
            if not callable(getattr(model, "predict", None)):
                raise InvalidConfigError(
                    f"models[{i}]: a {type(model).__name__} has no callable `predict`; give "
                    "trained stable-baselines3 models"
                )
            why = _space_mismatch(model, self._env)
            if why:
                raise PolicySpaceError(
                    f"models[{i}] ({type(model).__name__}): {why}; give the env_options it "
                    f"was trained with ({'ThrowGoal-v0' if goal else 'Throw-v0'} form)"
                )
        config = self._env.config
        self.scaled: bool = config["observation"] == "scaled"
        self.goal_reward = GoalReward(config)
        self.zero_shot: bool = int(config["max_throws"]) == 1 if zero_shot is None else zero_shot
        self.name: str = name or f"sb3-{type(self.models[0]).__name__.lower()}"
        self.training_throws: int = (
            max(int(getattr(m, "num_timesteps", 0)) for m in self.models)
            if training_throws is None
            else training_throws
        )
        self._model = self.models[0]
        self._error = np.zeros(GOAL_DIM)
        self._achieved = np.full(GOAL_DIM, NO_MEASUREMENT_GOAL)

    @property
    def env_config(self) -> dict[str, Any]:
        """The configuration of the policy's env (its action box maps the actions)."""
        return self._env.config

    def reset(self, seed: int) -> None:
        self._model = self.models[int(seed) % len(self.models)]
        self._error = np.zeros(GOAL_DIM)
        self._achieved = np.full(GOAL_DIM, NO_MEASUREMENT_GOAL)

    def flat_observation(
        self, goal: tuple[float, float], observation: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The env's 8-component observation (float64, before the env's float32 cast) of
        this throw, from the runner's ``goal`` and ``observation``."""
        o = np.asarray(observation, dtype=np.float64)
        if o.shape != (OBS_DIM,):
            raise InvalidConfigError(f"observation must have shape ({OBS_DIM},), got {o.shape}")
        g = np.asarray(goal, dtype=np.float64)
        x = np.zeros(OBS_DIM)
        if self.scaled:
            # the runner's goal components are Rust's scaled goal; checked against ours
            if not np.allclose(
                o[:GOAL_DIM], self.goal_reward.to_goal(g), rtol=0.0, atol=GOAL_CHECK_TOLERANCE
            ):
                raise InvalidConfigError(
                    f"the runner's observation {o[:GOAL_DIM]} does not hold goal {tuple(g)} "
                    "in the scaled form; SB3PolicyLearner reads the scenarios' scaled "
                    "observation"
                )
            x[:GOAL_DIM] = o[:GOAL_DIM]
        else:
            x[:GOAL_DIM] = g
        if not self.zero_shot:
            x[GOAL_DIM : 2 * GOAL_DIM] = o[GOAL_DIM : 2 * GOAL_DIM] if self.scaled else self._error
            x[2 * GOAL_DIM :] = o[2 * GOAL_DIM :]
        return x

    def policy_observation(
        self, goal: tuple[float, float], observation: NDArray[np.float64]
    ) -> Any:
        """What the policy is shown at this throw: the env's float32 observation, or the
        goal env's dict (see the module doc)."""
        x = self.flat_observation(goal, observation)
        flat = x.astype(np.float32)
        if not self.goal_conditioned:
            return flat
        achieved = (
            np.full(GOAL_DIM, NO_MEASUREMENT_GOAL) if self.zero_shot else self._achieved.copy()
        )
        return {
            "observation": flat[GOAL_DIM:].copy(),
            "achieved_goal": achieved,
            "desired_goal": self.goal_reward.to_goal(np.asarray(goal, dtype=np.float64)),
        }

    def action(self, goal: tuple[float, float], observation: NDArray[np.float64]) -> Any:
        """The policy's normalised action at this throw (float32, in [-1, 1])."""
        obs = self.policy_observation(goal, observation)
        action, _ = self._model.predict(obs, deterministic=True)
        return action

    def command_of(self, action: Any) -> tuple[float, float, float]:
        """The raw command of a normalised action, by the env's action box (as ``step``)."""
        return self._env.command_of(np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0))

    def propose(
        self, goal: tuple[float, float], observation: NDArray[np.float64], throw_index: int
    ) -> tuple[float, float, float]:
        return self.command_of(self.action(goal, observation))

    def learn(
        self,
        goal: tuple[float, float],
        command: tuple[float, float, float],
        measured_apex: tuple[float, float] | None,
        throw_index: int,
    ) -> None:
        if measured_apex is None:
            self._achieved = np.full(GOAL_DIM, NO_MEASUREMENT_GOAL)
            return  # the env keeps the last error of a throw without measurement
        apex = np.asarray(measured_apex, dtype=np.float64)
        self._achieved = self.goal_reward.achieved(apex)
        e = np.array([goal[0] - apex[0], goal[1] - apex[1]])
        self._error = np.clip(e, -RAW_ERROR_CLIP, RAW_ERROR_CLIP)
