"""The goal-conditioned form of the throwing environment (SPEC §7, issue 25):
:class:`ThrowGoalEnv` (``throwlab/ThrowGoal-v0``) and :class:`ThrowGoalVectorEnv`, in
Gymnasium-Robotics' ``GoalEnv`` convention, so that hindsight relabelling (SB3's
``HerReplayBuffer``) works unmodified. The stable-baselines3 ``VecEnv`` of the same form is
:class:`throwlab.sb3_goal.ThrowGoalVecEnv`.

:class:`GoalReward` holds the goal arithmetic all three share: the goal in the
observation's units, the vectorised ``compute_reward`` / ``compute_terminated`` /
``compute_truncated``, and the sentinel :data:`NO_MEASUREMENT_GOAL` of a throw without
measurement. The reward is the one ``throwlab.ThrowEnv`` computes in Rust
(``RewardMode::reward``), restated here on goals in the observation's units with the
native module's constants (``GOAL_TOLERANCE``, ``NO_MEASUREMENT_REWARD``,
``STANDARD_GOAL_REGION``) and the configuration's ``reward_clip``.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from . import _native
from ._native import GOAL_TOLERANCE, NO_MEASUREMENT_REWARD, STANDARD_GOAL_REGION, ThrowlabError
from ._options import EnvOptions, NativeEnv, exclusive
from .env import ThrowEnv
from .vector import ThrowVectorEnv

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = [
    "ACHIEVED_GOAL_BOUND",
    "GOAL_DIM",
    "NO_MEASUREMENT_GOAL",
    "GoalObs",
    "GoalReward",
    "InvalidGoalError",
    "ThrowGoalEnv",
    "ThrowGoalVectorEnv",
    "goal_observation_space",
]

#: Components of a goal (x, y).
GOAL_DIM = 2
#: ``achieved_goal`` of a throw without measurement (and before the first throw), in the
#: observation's units, both components [ours]. ``compute_reward`` gives the floor
#: (−``reward_clip``, or ``NO_MEASUREMENT_REWARD`` = −1 for the metre reward) whenever the
#: achieved or the desired goal is exactly this point, whatever the other goal: a throw
#: without measurement achieves nothing, even relabelled. Scaled, (−5, −5) is the apex
#: (−0.20, 0.18) m, 0.32 m from the nearest goal of G; raw, it is (−5, −5) m.
NO_MEASUREMENT_GOAL = -5.0
#: Bound of ``achieved_goal``'s components, in the observation's units [ours]: a measured
#: apex beyond it (scaled: 75 m × 30 m around G; never seen: the camera sees a few metres)
#: is clipped to it, so the space is finite (Gymnasium's checker); its reward is then the
#: clipped apex's (the floor for every ``reward_clip`` ≤ 15000 ε).
ACHIEVED_GOAL_BOUND = 1000.0

#: A goal-form observation: arrays under "observation", "achieved_goal", "desired_goal".
GoalObs = dict[str, Any]
F64 = NDArray[np.float64]


class InvalidGoalError(ThrowlabError, ValueError):
    """Goals that ``compute_reward`` (or ``compute_terminated``/``compute_truncated``)
    cannot take: not real numbers, a last axis other than 2, shapes that differ, or a value
    that is not finite."""


def as_goals(value: Any, name: str) -> F64:
    """``value`` as float64 goals of shape (..., 2), or :class:`InvalidGoalError`."""
    try:
        a = np.asarray(value)
    except Exception as e:  # noqa: BLE001 - anything numpy cannot convert is a bad goal
        raise InvalidGoalError(f"{name} is not an array of numbers: {e}") from e
    if a.dtype.kind not in "fiu":
        raise InvalidGoalError(f"{name} must hold real numbers, got dtype {a.dtype}")
    if a.ndim == 0 or a.shape[-1] != GOAL_DIM:
        raise InvalidGoalError(f"{name} must have shape (..., {GOAL_DIM}), got {a.shape}")
    g = np.asarray(a, dtype=np.float64)
    if not np.all(np.isfinite(g)):
        raise InvalidGoalError(f"{name} holds a value that is not finite")
    return g


class GoalReward:
    """The goal arithmetic of one resolved configuration (``env.config``).

    Goals are in the observation's units: with ``observation="scaled"`` (the default)
    mapped affinely onto [−1, 1] over G = ``STANDARD_GOAL_REGION`` (as Rust's
    ``GoalRegion::to_unit_square``, the same float operations), with ``"raw"`` in metres.
    ``compute_reward(achieved, desired)`` maps both back to metres, e = desired − achieved,
    and returns −min(‖e‖/ε, ``reward_clip``) (ε = ``GOAL_TOLERANCE``) or −‖e‖ for
    ``reward="metres"``; the floor where either goal is :data:`NO_MEASUREMENT_GOAL`.
    Raw goals give Rust's reward bit for bit; scaled ones differ by the rounding of the
    round trip through [−1, 1] (about 1e-16 m; tested ≤ 1e-9 in ε units).
    """

    def __init__(self, config: Mapping[str, Any]) -> None:
        self.scaled: bool = config["observation"] == "scaled"
        self.metres: bool = config["reward"] == "metres"
        self.reward_clip = float(config["reward_clip"])
        self.success_tolerance = float(config["success_tolerance"])
        self.terminate_on_success = bool(config["terminate_on_success"])
        (x0, x1), (y0, y1) = STANDARD_GOAL_REGION
        self._lo = np.array([x0, y0], dtype=np.float64)
        self._span = np.array([x1 - x0, y1 - y0], dtype=np.float64)
        #: The reward of a throw without measurement.
        self.floor = NO_MEASUREMENT_REWARD if self.metres else -self.reward_clip

    def to_goal(self, metres: Any) -> F64:
        """Goals in metres (..., 2) in the observation's units."""
        m = np.asarray(metres, dtype=np.float64)
        return 2.0 * (m - self._lo) / self._span - 1.0 if self.scaled else m.copy()

    def to_metres(self, goal: F64) -> F64:
        """Goals in the observation's units (..., 2) in metres."""
        return self._lo + (goal + 1.0) * self._span / 2.0 if self.scaled else goal

    def _checked(self, achieved: Any, desired: Any) -> tuple[F64, F64]:
        a = as_goals(achieved, "achieved_goal")
        d = as_goals(desired, "desired_goal")
        if a.shape != d.shape:
            raise InvalidGoalError(
                f"achieved_goal and desired_goal must have the same shape, got {a.shape} "
                f"and {d.shape}"
            )
        return a, d

    def _norm_and_unmeasured(self, a: F64, d: F64) -> tuple[F64, NDArray[np.bool_]]:
        e = self.to_metres(d) - self.to_metres(a)
        unmeasured = np.all(a == NO_MEASUREMENT_GOAL, axis=-1) | np.all(
            d == NO_MEASUREMENT_GOAL, axis=-1
        )
        return np.hypot(e[..., 0], e[..., 1]), unmeasured

    def reward_of(self, a: F64, d: F64) -> F64:
        """``compute_reward`` without the checks (goals already float64 (..., 2))."""
        norm, unmeasured = self._norm_and_unmeasured(a, d)
        r = -norm if self.metres else -np.minimum(norm / GOAL_TOLERANCE, self.reward_clip)
        return np.where(unmeasured, self.floor, r)

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> F64:
        """The reward of throws that reached ``achieved_goal`` when aiming at
        ``desired_goal`` (arrays of shape (..., 2), the same shape; any leading shape):
        float64 of the leading shape (0-d for one goal). ``info`` is ignored (any value:
        a dict, a list or array of them, None). Bad goals raise :class:`InvalidGoalError`."""
        a, d = self._checked(achieved_goal, desired_goal)
        return self.reward_of(a, d)

    def compute_terminated(
        self, achieved_goal: Any, desired_goal: Any, info: Any = None
    ) -> NDArray[np.bool_]:
        """Whether a throw at these goals ends the episode: ‖e‖ ≤ ``success_tolerance``
        when ``terminate_on_success`` is set, else false (bool of the leading shape)."""
        a, d = self._checked(achieved_goal, desired_goal)
        norm, unmeasured = self._norm_and_unmeasured(a, d)
        if not self.terminate_on_success:
            return np.zeros(norm.shape, dtype=np.bool_)
        return (norm <= self.success_tolerance) & ~unmeasured

    def compute_truncated(
        self, achieved_goal: Any, desired_goal: Any, info: Any = None
    ) -> NDArray[np.bool_]:
        """False (bool of the leading shape): no goal truncates; an episode is truncated
        by its throw count (``max_throws``), which ``step`` reports."""
        a, _ = self._checked(achieved_goal, desired_goal)
        return np.zeros(a.shape[:-1], dtype=np.bool_)

    def achieved(self, apex_m: F64) -> F64:
        """``achieved_goal`` of measured apexes in metres (..., 2); NaN rows (not
        measured) give :data:`NO_MEASUREMENT_GOAL`."""
        g = np.clip(self.to_goal(apex_m), -ACHIEVED_GOAL_BOUND, ACHIEVED_GOAL_BOUND)
        g[np.isnan(g)] = NO_MEASUREMENT_GOAL
        return g


def _outward(bound: NDArray[np.float32], direction: float) -> F64:
    """float32 bounds as float64, moved one float32 step outward where they are not whole
    numbers (an f32 bound rounded inward would exclude the exact f64 goal)."""
    b = bound.astype(np.float32)
    moved = np.where(b == np.round(b), b, np.nextafter(b, np.float32(direction)))
    return moved.astype(np.float64)


def goal_observation_space(flat: spaces.Space[Any]) -> spaces.Dict:
    """The ``Dict`` space of the goal form of a Throw-v0 observation space ``flat``."""
    assert isinstance(flat, spaces.Box)
    low, high = flat.low, flat.high
    return spaces.Dict(
        {
            "observation": spaces.Box(low[GOAL_DIM:], high[GOAL_DIM:], dtype=np.float32),
            "achieved_goal": spaces.Box(
                -ACHIEVED_GOAL_BOUND, ACHIEVED_GOAL_BOUND, (GOAL_DIM,), dtype=np.float64
            ),
            "desired_goal": spaces.Box(
                _outward(low[:GOAL_DIM], -np.inf),
                _outward(high[:GOAL_DIM], np.inf),
                dtype=np.float64,
            ),
        }
    )


class _GoalMethods:
    """``compute_reward`` / ``compute_terminated`` / ``compute_truncated`` of an env that
    holds a :class:`GoalReward` as ``self.goal_reward``."""

    goal_reward: GoalReward

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> F64:
        """See :meth:`GoalReward.compute_reward`: equal to the step's reward."""
        return self.goal_reward.compute_reward(achieved_goal, desired_goal, info)

    def compute_terminated(
        self, achieved_goal: Any, desired_goal: Any, info: Any = None
    ) -> NDArray[np.bool_]:
        """See :meth:`GoalReward.compute_terminated`."""
        return self.goal_reward.compute_terminated(achieved_goal, desired_goal, info)

    def compute_truncated(
        self, achieved_goal: Any, desired_goal: Any, info: Any = None
    ) -> NDArray[np.bool_]:
        """See :meth:`GoalReward.compute_truncated`."""
        return self.goal_reward.compute_truncated(achieved_goal, desired_goal, info)


class ThrowGoalEnv(gym.Env[GoalObs, NDArray[np.float32]], _GoalMethods, NativeEnv):
    """:class:`throwlab.ThrowEnv` in the goal-conditioned form (Gymnasium-Robotics'
    ``GoalEnv`` convention, SPEC §7): one step is one throw; the observation is a dict.

    ## Action Space

    As ``ThrowEnv``: ``Box(-1, 1, (3,), float32)`` onto the ``action_box``.

    ## Observation Space

    ``Dict`` of three boxes:

    | Key | Space | Meaning |
    |-----|-------|---------|
    | ``observation`` | ``Box((6,), float32)`` | Throw-v0's observation without its goal: last error (2), last normalised action (3), fraction of the episode used (1) |
    | ``achieved_goal`` | ``Box(-1000, 1000, (2,), float64)`` | the last throw's measured apex in the goal's units (clipped to :data:`ACHIEVED_GOAL_BOUND`); :data:`NO_MEASUREMENT_GOAL` (−5, −5) without measurement and after ``reset`` |
    | ``desired_goal`` | ``Box((2,), float64)``, Throw-v0's goal bounds | the goal of the next throw: scaled to [−1, 1] over G (``observation="scaled"``) or in m (``"raw"``) |

    Why the goal is out of ``observation`` [ours]: a relabelled transition changes
    ``desired_goal`` only, so a goal inside ``observation`` would contradict it. The last
    error stays: it is relative to the episode's goal, so under relabelling it is stale in
    episodes of several throws (with ``max_throws=1``, the HER recipe, it is always 0).

    ## Rewards

    Throw-v0's (its table): −min(‖e‖/ε, ``reward_clip``) by default, −‖e‖ for
    ``reward="metres"``, the floor (−``reward_clip``, or −1) without measurement. The
    step's reward is ``compute_reward(achieved_goal, goal of that throw, info)``; the goal
    of the throw is the ``desired_goal`` shown before the step, and equals the returned one
    whenever the goal does not change within the episode (``ThrowGoal-v0``'s random
    goals, ``"fixed"``). ``compute_reward`` is vectorised over any leading shape and equals
    the Rust reward to ≤ 1e-9 ε (bit for bit with raw observations); ``info["error_m"]``
    is ‖e‖ in m as Rust computed it, ``info["reward_m"]`` the metre reward,
    ``info["is_success"]`` whether ‖e‖ ≤ ``success_tolerance``.

    ## Starting State

    As ``ThrowEnv`` (same seeding: ``reset(seed=s)`` throws bit for bit like
    ``ThrowEnv.reset(seed=s)``; ``options={"rust_seed": n}``); ``achieved_goal`` is the
    sentinel until the first measured throw.

    ## Episode End

    As ``ThrowEnv``: truncation after ``max_throws``; termination only with
    ``terminate_on_success`` (``compute_terminated`` reproduces it from the goals;
    ``compute_truncated`` is false: no goal truncates).

    ## Arguments

    Those of ``ThrowEnv`` (its table); ``gym.make("throwlab/ThrowGoal-v0")`` has random
    goals from G per episode. Bad values raise :class:`throwlab.InvalidConfigError`, bad
    actions :class:`throwlab.InvalidActionError`, bad goals to ``compute_reward``
    :class:`throwlab.InvalidGoalError`. Threads and copies as ``ThrowEnv``.

    ## Version History

    * v0: initial version (issue 25).
    """

    metadata: dict[str, Any] = ThrowEnv.metadata

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        render_width: int = 600,
        render_height: int = 400,
        **options: Unpack[EnvOptions],
    ) -> None:
        self._use_lock = threading.Lock()
        self._env = ThrowEnv(
            render_mode, render_width=render_width, render_height=render_height, **options
        )
        self.render_mode = render_mode
        #: The complete configuration (the Rust ``EnvConfig``) as a dict.
        self.config: dict[str, Any] = self._env.config
        self.goal_reward = GoalReward(self.config)
        self.action_space = self._env.action_space
        self.observation_space = goal_observation_space(self._env.observation_space)

    @property
    def config_toml(self) -> str:
        """The complete configuration as TOML text."""
        return self._env.config_toml

    @property
    def goal(self) -> tuple[float, float]:
        """The goal of the next throw (x, y), m."""
        return self._env.goal

    @property
    def throws(self) -> int:
        """Throws made in this episode."""
        return self._env.throws

    def _obs(self, flat: NDArray[np.float32], achieved: F64) -> GoalObs:
        return {
            "observation": flat[GOAL_DIM:].copy(),
            "achieved_goal": achieved,
            "desired_goal": self.goal_reward.to_goal(self._env.goal),
        }

    @exclusive
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[GoalObs, dict[str, Any]]:
        flat, info = self._env.reset(seed=seed, options=options)
        super().reset(seed=seed)
        return self._obs(flat, np.full(GOAL_DIM, NO_MEASUREMENT_GOAL)), info

    def _finish(
        self, out: tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]
    ) -> tuple[GoalObs, float, bool, bool, dict[str, Any]]:
        flat, _, terminated, truncated, info = out
        g = self.goal_reward
        apex = info["measured_apex"] if info["error"] is not None else (np.nan, np.nan)
        achieved = g.achieved(np.asarray(apex, dtype=np.float64))
        reward = float(g.reward_of(achieved, g.to_goal(info["goal"])))
        e = info["error_m"]
        info["is_success"] = e is not None and e <= g.success_tolerance
        return self._obs(flat, achieved), reward, terminated, truncated, info

    @exclusive
    def step(self, action: Any) -> tuple[GoalObs, float, bool, bool, dict[str, Any]]:
        return self._finish(self._env.step(action))

    @exclusive
    def step_command(
        self, alpha: float, beta: float, theta_s: float
    ) -> tuple[GoalObs, float, bool, bool, dict[str, Any]]:
        """Throws the raw command (α, β, θs), as ``ThrowEnv.step_command``."""
        return self._finish(self._env.step_command(alpha, beta, theta_s))

    def command_of(self, action: Any) -> tuple[float, float, float]:
        """The physical command (α, β, θs) of a normalised action."""
        return self._env.command_of(action)

    def render(self) -> NDArray[np.uint8] | None:
        return self._env.render()

    def render_svg(self, width: int = 800, height: int = 600) -> str:
        """The last throw as an SVG document (see ``ThrowEnv.render_svg``)."""
        return self._env.render_svg(width, height)


class ThrowGoalVectorEnv(
    VectorEnv[GoalObs, NDArray[np.float32], NDArray[Any]], _GoalMethods, NativeEnv
):
    """``num_envs`` :class:`ThrowGoalEnv` stepped in parallel in Rust: the goal form of
    :class:`throwlab.ThrowVectorEnv` (same keyword arguments, seeding and ``NEXT_STEP``
    autoreset; ``gymnasium.make_vec("throwlab/ThrowGoal-v0", num_envs=64)`` gives it).

    Observations are dicts of batched arrays (``observation`` (N, 6) float32,
    ``achieved_goal`` and ``desired_goal`` (N, 2) float64), identical to a
    ``SyncVectorEnv`` of ``ThrowGoalEnv`` with the same seeds. The reward of env i is
    ``compute_reward`` of its throw (0 on its autoreset step, as Gymnasium's ``NEXT_STEP``
    mode has it; ``achieved_goal`` is then the sentinel). ``info`` is
    ``ThrowVectorEnv``'s plus ``is_success`` (bool, masked by ``_is_success``).
    """

    metadata: dict[str, Any] = ThrowVectorEnv.metadata

    def __init__(
        self,
        num_envs: int = 1,
        *,
        render_mode: str | None = None,
        render_width: int = 600,
        render_height: int = 400,
        **options: Unpack[EnvOptions],
    ) -> None:
        self._use_lock = threading.Lock()
        self._vec = ThrowVectorEnv(
            num_envs,
            render_mode=render_mode,
            render_width=render_width,
            render_height=render_height,
            **options,
        )
        n = self.num_envs = self._vec.num_envs
        self.render_mode = render_mode
        self.config: dict[str, Any] = self._vec.config
        self.goal_reward = GoalReward(self.config)
        self.single_action_space = self._vec.single_action_space
        self.action_space = self._vec.action_space
        self.single_observation_space = goal_observation_space(
            self._vec.single_observation_space
        )
        self.observation_space = batch_space(self.single_observation_space, n)
        self._goals = np.zeros((n, GOAL_DIM))
        self._last_goals = np.zeros((n, GOAL_DIM))
        self._apexes = np.zeros((n, GOAL_DIM))
        self._achieved = np.full((n, GOAL_DIM), NO_MEASUREMENT_GOAL)

    def _read_goals(self) -> None:
        _native.vec_goals_into(self._vec._native, self._goals, self._last_goals, self._apexes)

    def _obs(self, flat: NDArray[np.float32]) -> GoalObs:
        return {
            "observation": flat[:, GOAL_DIM:].copy(),
            "achieved_goal": self._achieved.copy(),
            "desired_goal": self.goal_reward.to_goal(self._goals),
        }

    @exclusive
    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[GoalObs, dict[str, Any]]:
        """As ``ThrowVectorEnv.reset`` (``options["reset_mask"]`` included)."""
        flat, info = self._vec.reset(seed=seed, options=options)
        if isinstance(seed, (int, np.integer)):
            super().reset(seed=int(seed))
        mask = None if not options else np.asarray(options["reset_mask"], dtype=np.bool_)
        self._read_goals()
        self._achieved[slice(None) if mask is None else mask] = NO_MEASUREMENT_GOAL
        return self._obs(flat), info

    @exclusive
    def step(
        self, actions: Any
    ) -> tuple[GoalObs, NDArray[np.float64], NDArray[Any], NDArray[Any], dict[str, Any]]:
        flat, rewards, terminated, truncated, info = self._vec.step(actions)
        self._read_goals()
        g = self.goal_reward
        thrown = info["_measured"]
        self._achieved = g.achieved(self._apexes)
        desired = g.to_goal(self._last_goals)
        desired[~thrown] = NO_MEASUREMENT_GOAL
        rewards = np.where(thrown, g.reward_of(self._achieved, desired), rewards)
        e = info["error_m"]
        close = np.nan_to_num(e, nan=np.inf) <= g.success_tolerance
        info["is_success"] = info["measured"] & close
        info["_is_success"] = thrown.copy()
        return self._obs(flat), rewards, terminated, truncated, info

    def report(self, index: int) -> dict[str, Any] | None:
        """The full throw report of env ``index``'s last step (None if it did not throw)."""
        return self._vec.report(index)

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        return self._vec.render()
