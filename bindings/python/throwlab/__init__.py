"""throwlab: a one-joint throwing robot (Rust simulator) as Gymnasium environments.

- :class:`ThrowEnv`: one environment, one step is one throw (``gymnasium.Env``).
- :class:`ThrowVectorEnv`: N environments stepped in parallel in Rust
  (``gymnasium.vector.VectorEnv``, NEXT_STEP autoreset).
- :class:`Learner`, :func:`run_scenario`: the Rust learners (virtual-goal, model-inverse,
  the baselines; :func:`learner_names`) stepped by hand or run by the Rust runner on the
  scenarios of SPEC §11 (:func:`scenario_names`).
- Bring your own learner: :func:`run_scenario` also runs any Python object with
  ``reset``/``propose``/``learn`` (:mod:`throwlab.byo`) by the Rust runner, and
  :func:`leaderboard` ranks such learners beside the Rust ones.
- :class:`SB3PolicyLearner` (:mod:`throwlab.sb3_policy`): a trained stable-baselines3
  policy as such a learner, on every scenario and on the leaderboard (issue 25).
- :mod:`throwlab.sb3`: ``ThrowVecEnv``, the native vector env as a stable-baselines3
  ``VecEnv`` (import it explicitly; it needs stable-baselines3).

Registered ids: ``throwlab/Throw-v0`` (random goals from G per episode) and
``throwlab/ThrowPaper-v0`` (the paper's goal switch at throw 18); both have a
``vector_entry_point``, so ``gymnasium.make_vec(id, num_envs=64)`` gives the native vector
env.

Errors: every error is a :class:`ThrowlabError`; bad actions raise
:class:`InvalidActionError` and bad configurations :class:`InvalidConfigError` (both also
``ValueError``); ``step`` before ``reset`` raises :class:`ResetNeededError` (also
``RuntimeError``); a Python learner that raises gives a :class:`LearnerError` (its
exception as ``__cause__``). Every bad argument (a negative seed, ``num_envs`` beyond
:data:`MAX_NUM_ENVS`, a frame size of 0) is an :class:`InvalidConfigError` or
:class:`InvalidActionError` naming it, never an ``OverflowError`` or a crash.

Threads: one environment (or learner) must not be used from two threads at once; a call
while another thread is inside one raises :class:`ConcurrentUseError` (also
``RuntimeError``). Give each thread its own environment. Copies: ``copy.copy`` and
``copy.deepcopy`` of an environment give an independent one (same configuration, RNG state
and episode); pickling raises ``TypeError``; a :class:`Learner` cannot be copied or pickled
(``TypeError``).
"""

from __future__ import annotations

import gymnasium

from ._native import (
    ACTION_BOX_NAMES,
    ACTION_DIM,
    GOAL_TOLERANCE,
    NO_MEASUREMENT_REWARD,
    OBSERVATION_MODES,
    REWARD_CLIP,
    REWARD_MODES,
    OBS_DIM,
    MAX_NUM_ENVS,
    STANDARD_GOAL_REGION,
    ConcurrentUseError,
    InvalidActionError,
    InvalidConfigError,
    LearnerError,
    ResetNeededError,
    ThrowlabError,
)
from .byo import PythonLearner, leaderboard
from .env import INFO_KEYS, INFO_MINIMAL, ThrowEnv
from .goal_env import NO_MEASUREMENT_GOAL, InvalidGoalError, ThrowGoalEnv, ThrowGoalVectorEnv
from .sb3_policy import PolicySpaceError, SB3PolicyLearner
from .learners import (
    EPSILON,
    Learner,
    learner_names,
    learner_settings,
    run_scenario,
    scenario_names,
)
from .vector import ThrowVectorEnv

__all__ = [
    "ACTION_BOX_NAMES",
    "ACTION_DIM",
    "EPSILON",
    "GOAL_TOLERANCE",
    "INFO_KEYS",
    "INFO_MINIMAL",
    "MAX_NUM_ENVS",
    "NO_MEASUREMENT_GOAL",
    "NO_MEASUREMENT_REWARD",
    "OBSERVATION_MODES",
    "OBS_DIM",
    "REWARD_CLIP",
    "REWARD_MODES",
    "STANDARD_GOAL_REGION",
    "ConcurrentUseError",
    "InvalidActionError",
    "InvalidConfigError",
    "InvalidGoalError",
    "Learner",
    "LearnerError",
    "PolicySpaceError",
    "PythonLearner",
    "ResetNeededError",
    "SB3PolicyLearner",
    "ThrowEnv",
    "ThrowGoalEnv",
    "ThrowGoalVectorEnv",
    "ThrowVectorEnv",
    "ThrowlabError",
    "leaderboard",
    "learner_names",
    "learner_settings",
    "run_scenario",
    "scenario_names",
]

__version__ = "0.1.0"

_IDS = {
    "throwlab/Throw-v0": {"goals": "random"},
    "throwlab/ThrowPaper-v0": {"goals": "paper", "preset": "paper"},
}

for _id, _kwargs in _IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id,
            entry_point="throwlab.env:ThrowEnv",
            vector_entry_point="throwlab.vector:ThrowVectorEnv",
            kwargs=_kwargs,
            nondeterministic=False,
        )

# The goal-conditioned form (SPEC §7, issue 25): dict observations for HER.
if "throwlab/ThrowGoal-v0" not in gymnasium.registry:
    gymnasium.register(
        id="throwlab/ThrowGoal-v0",
        entry_point="throwlab.goal_env:ThrowGoalEnv",
        vector_entry_point="throwlab.goal_env:ThrowGoalVectorEnv",
        kwargs={"goals": "random"},
        nondeterministic=False,
    )
