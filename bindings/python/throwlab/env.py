"""The Gymnasium environment :class:`ThrowEnv`: one step is one throw."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, SupportsFloat

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from . import _native
from ._native import InvalidActionError, InvalidConfigError
from ._options import (
    MAX_RENDER_SIZE,
    EnvOptions,
    NativeEnv,
    NativeLock,
    bind_native_methods,
    check_int,
    exclusive,
    forwards_to_native,
    resolve,
)

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["INFO_KEYS", "INFO_MINIMAL", "ThrowEnv", "as_action", "rust_seed"]

#: Every key of ``ThrowEnv.step``'s info (``info="full"``, the default), in dict order.
INFO_KEYS: tuple[str, ...] = tuple(_native.INFO_KEYS)
#: The keys of ``info="minimal"``: ``status``, ``error_m`` and ``reward_m``.
INFO_MINIMAL: tuple[str, ...] = tuple(_native.INFO_MINIMAL)

ObsArray = NDArray[np.float32]
#: The largest seed ``reset(seed=...)`` accepts.
SEED_MAX = 2**256


def rust_seed(rng: np.random.Generator) -> int:
    """A 64-bit seed for the Rust RNG, drawn from a NumPy generator."""
    return int(rng.integers(np.iinfo(np.uint64).max, dtype=np.uint64, endpoint=True))


def command3(alpha: Any, beta: Any, theta_s: Any) -> tuple[float, float, float]:
    """A raw command's three components as floats; one that is not a number raises
    :class:`InvalidActionError` naming it (range and finiteness are checked in Rust)."""
    out = []
    for name, v in (("alpha", alpha), ("beta", beta), ("theta_s", theta_s)):
        try:
            out.append(float(v))
        except (TypeError, ValueError):
            raise InvalidActionError(f"{name} must be a number, got {v!r}") from None
    return out[0], out[1], out[2]


def check_render_mode(render_mode: str | None) -> None:
    """Raises `InvalidConfigError` unless `render_mode` is None or 'rgb_array'."""
    if render_mode is not None and render_mode != "rgb_array":
        raise InvalidConfigError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")


def as_action(action: Any, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """``action`` as a C-contiguous float64 array of ``shape``, or InvalidActionError
    (a ``numpy.ma.MaskedArray`` with a masked element is refused: its data there means
    nothing; so is a dtype that is not float or int, e.g. bool). Converted and checked in
    Rust (``_native.as_action``), the same code that ``ThrowEnv.step`` runs."""
    return _native.as_action(action, shape)


class ThrowEnv(gym.Env[ObsArray, NDArray[np.float32]], NativeEnv):
    """A one-joint robot arm throws a beanbag at a goal apex; one step is one throw.

    The arm follows the paper's cubic trajectory under a PD servo with torque and speed
    limits (1 kHz), the object leaves when the friction-governed throwing condition holds,
    flies with drag, and a 1 kHz camera fits the apex. Simulated in Rust
    (``throwlab-env``); see SPEC §7.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``: a normalised command mapped affinely onto a physical
    box, chosen by ``action_box`` (SPEC §7; ``throwlab_env::spaces``):

    | Num | Action | ``"rl"`` box (default) | ``"wide"`` box | Unit |
    |-----|--------|------------------------|----------------|------|
    | 0 | α, jerk of the trajectory | [-4200, -1200] | [-8000, -400] | rad/s³ |
    | 1 | β, initial angular acceleration | [120, τmax/I ≈ 243.24] | [20, 400] | rad/s² |
    | 2 | θs, start angle | [-1.0, -0.001] | [-1.5, -0.02] | rad |

    ``"rl"`` [ours, issue 13] covers every command the model inverse [paper, eq. 19] gives
    for [0.10, 0.35] × [0.30, 0.42] m (G before issue 10 shrank it to [0.10, 0.25] ×
    [0.30, 0.36] m) grown by a 2 cm margin; its β
    stays within τmax/I [paper, eq. 12], and the speed row of the actuator region h_M
    [paper, eq. 14] cuts its corner of small |α| and large β (~19 % of the α–β rectangle).
    ``"wide"`` (the default before issue 13) reaches far beyond the actuator (β > τmax/I,
    peak speed > 4π rad/s). A mapping ``{"alpha": [lo, hi], "beta": ..., "theta_s": ...}``
    gives any box (missing ranges from ``"rl"``). Either way the physics decides what an
    infeasible command does (saturation, lag, a bad throw). A NaN, a component outside
    [-1, 1], a wrong shape or dtype raises :class:`throwlab.InvalidActionError` and leaves
    the environment unchanged.

    ## Observation Space

    ``Box(low, high, (8,), float32)``, in the form ``observation`` chooses:

    | Num | Observation | ``"scaled"`` (default) | ``"raw"`` |
    |-----|-------------|------------------------|-----------|
    | 0 | goal x of the next throw | [-1, 1] over G | m |
    | 1 | goal y of the next throw | [-1, 1] over G | m |
    | 2 | last error x, e = goal − measured apex [paper, eq. 17] (0 before the first measured throw) | e/ε (ε = 5 mm), in [-20, 20] | m, in [-1, 1] |
    | 3 | last error y | e/ε, in [-20, 20] | m, in [-1, 1] |
    | 4 | last normalised action[0] (0 before the first throw) | [-1, 1] | [-1, 1] |
    | 5 | last normalised action[1] | [-1, 1] | [-1, 1] |
    | 6 | last normalised action[2] | [-1, 1] | [-1, 1] |
    | 7 | fraction of the episode used, throws / max_throws | [0, 1] | [0, 1] |

    The goal's bounds are [-1, 1], widened to hold every goal of the schedule (a goal
    outside G scales outside [-1, 1]; a raw goal outside [-1, 1] m widens them too).
    ``"scaled"`` [ours] always scales by the standard G, whatever the schedule, so a goal
    has one observation under every schedule.

    ## Rewards

    In the form ``reward`` chooses:

    | ``reward`` | measured throw | throw without measurement |
    |------------|----------------|---------------------------|
    | ``"epsilon"`` (default) [ours] | −min(‖e‖/ε, ``reward_clip``), ε = 5 mm [paper] | −``reward_clip`` |
    | ``"metres"`` | −‖e‖, m | ``throwlab.NO_MEASUREMENT_REWARD`` = −1 |

    ``reward_clip`` defaults to ``throwlab.REWARD_CLIP`` = 20: a throw 10 cm off or worse
    gets −20, as a failed one (slipped, no release, out of view, ...) does. Whatever the
    form, ``info["error_m"]`` is ‖e‖ in m (None without measurement) and
    ``info["reward_m"]`` the metre reward.

    Why these defaults (issue 13; SB3 PPO on random goals, γ = 0, ``log_std_init=-1``,
    200k throws, median error of 512 deterministic throws): wide box, raw observations,
    metre reward 50 mm; scaled observations and ε reward 12.5 mm; and a box around the
    actuator region 7.2–7.5 mm.

    ## Starting State

    The arm is at rest at θs before every throw. ``reset`` draws the goal when the schedule
    is random and zeroes the error and command parts of the observation. With a seed,
    ``reset`` seeds the Rust RNG with a 64-bit number drawn from ``self.np_random``; without
    one, the Rust RNG continues its stream (the first reset ever draws a seed).
    ``reset(options={"rust_seed": n})`` seeds the Rust RNG with ``n`` itself (an integer in
    [0, 2**64)), as the Rust runner and :func:`throwlab.run_scenario` do with their seeds:
    ``env.reset(options={"rust_seed": 7})`` throws exactly like episode seed 7 of
    ``run_scenario`` (same scenario and preset). ``seed=`` may be given with it; it then
    only seeds ``np_random``.

    ## Episode End

    - Truncation: after ``max_throws`` throws (default 32).
    - Termination: never (a continuing task), unless ``terminate_on_success=True``; then a
      throw with ‖e‖ ≤ ``success_tolerance`` (ε = 5 mm) terminates.

    ## Information

    ``step``'s info is the throw report as plain Python values: ``status`` (``"measured"``,
    ``"slipped"``, ``"no-release"``, ``"joint-limit"``, ``"out-of-view"``, ``"bad-fit"``,
    ``"numerical-fault"``), ``measured_apex``, ``error``, ``true_apex`` ((x, y) tuples or
    None), ``release`` (dict of time, angle, angular_velocity, angular_acceleration,
    position, velocity; empty when the object was not released), ``friction``, ``saturated_ticks``,
    ``outside_actuator_region``, ``camera_frames``, ``goal``, ``command`` (α, β, θs),
    ``error_m`` (‖e‖ in m, or None) and ``reward_m`` (−‖e‖, or −1 without measurement:
    the metre reward whatever the ``reward`` option) and more analysis values (``wind``, ``max_tracking_error``, ``object_center_radius``).
    A learner that plays fair reads only ``measured_apex`` and ``error``.

    ``info`` selects the keys (issue 28): ``"full"`` (the default, every key of
    :data:`throwlab.INFO_KEYS`), ``"minimal"`` (:data:`throwlab.INFO_MINIMAL`: ``status``,
    ``error_m``, ``reward_m``) or a list of keys of ``INFO_KEYS``; anything else raises
    :class:`throwlab.InvalidConfigError` naming it. Each step returns a new ``dict``
    (keep it, or write into it as stable-baselines3 does: the next step does not touch
    it), built in Rust with only the selected values: the full report's ~36 Python objects
    cost ~1.1 µs a step on the 2-core machine, the minimal one's ~0.1 µs (a whole step
    ~10 µs). ``reset``'s info is ``{"goal": (x, y)}`` whatever ``info``.

    ## Arguments

    ```python
    import gymnasium as gym
    import throwlab
    env = gym.make("throwlab/ThrowPaper-v0", render_mode="rgb_array")
    env = throwlab.ThrowEnv(preset="windy", goals="fixed", goal=(0.2, 0.35), max_throws=10)
    env = throwlab.ThrowEnv(config={"sim": {"object": {"mass": 0.06}}})
    env = throwlab.ThrowEnv(config_file="my-env.toml")
    env = throwlab.ThrowEnv(action_box="wide", observation="raw", reward="metres")  # pre-13
    ```

    | Argument | Default | Meaning |
    |----------|---------|---------|
    | ``render_mode`` | None | ``"rgb_array"``: ``render()`` returns the last throw as uint8 (H, W, 3) |
    | ``preset`` | ``"paper"`` | noise preset: ideal, paper, windy, drift, noisy-camera |
    | ``goals`` | paper's switch | ``"paper"``, ``"random"`` (G), ``"fixed"``/``"cycle"`` with ``goal``, or a mapping |
    | ``goal`` | None | (x, y) for ``"fixed"``, a list of them for ``"cycle"`` |
    | ``max_throws`` | 32 | throws per episode |
    | ``terminate_on_success`` | False | terminate on ‖e‖ ≤ ``success_tolerance`` |
    | ``success_tolerance`` | 0.005 | ε, m |
    | ``record_trace`` | False | keep the last throw's trace (on for rendering) |
    | ``action_box`` | ``"rl"`` | ``"rl"``, ``"wide"`` or a mapping of ranges (see Action Space) |
    | ``observation`` | ``"scaled"`` | ``"scaled"`` or ``"raw"`` (see Observation Space) |
    | ``reward`` | ``"epsilon"`` | ``"epsilon"`` or ``"metres"`` (see Rewards) |
    | ``reward_clip`` | 20 | clip of the ε reward, in ε (0 < clip ≤ 1e6) |
    | ``config`` | None | any field of the Rust ``EnvConfig`` as nested dicts |
    | ``config_file`` | None | a TOML file with the same fields |
    | ``render_width``, ``render_height`` | 600, 400 | frame size in pixels |
    | ``info`` | ``"full"`` | keys of ``step``'s info: ``"full"``, ``"minimal"`` or a list (see Information) |

    Precedence: preset < config_file < config < the explicit keyword arguments. Bad values
    raise :class:`throwlab.InvalidConfigError` naming the field.

    Threads and copies: one environment must not be stepped from two threads at once; a
    call while another thread is inside one raises :class:`throwlab.ConcurrentUseError`.
    ``step`` is one call into Rust with no Python lock (the Rust side holds the use lock,
    :class:`throwlab._options.NativeLock`) and holds the GIL through the throw: a throw lasts
    microseconds, and a thread that gave the GIL up for so short a call would wait to take it
    back behind any busy Python thread (the convoy effect); :class:`throwlab.ThrowVectorEnv`
    steps many throws with the GIL released.
    ``copy.copy`` and ``copy.deepcopy`` give an independent environment (native state
    cloned); pickling raises ``TypeError``.

    ## Version History

    * v0: initial version. Issue 13 changed the defaults to the ``"rl"`` action box, scaled
      observations and the ε reward; ``action_box="wide", observation="raw",
      reward="metres"`` gives the earlier environment.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        render_width: int = 600,
        render_height: int = 400,
        info: str | Sequence[str] = "full",
        **options: Unpack[EnvOptions],
    ) -> None:
        check_render_mode(render_mode)
        if render_mode == "rgb_array":
            options["record_trace"] = True
        self.render_mode = render_mode
        self.render_width = check_int(render_width, "render_width", 1, MAX_RENDER_SIZE)
        self.render_height = check_int(render_height, "render_height", 1, MAX_RENDER_SIZE)
        resolved = resolve(type(self).__name__, options)
        self._env = _native.ThrowEnv(resolved.toml, info)
        # Held in Rust, so that `step` (no Python lock) sees it (see NativeLock).
        self._use_lock = NativeLock(self._env)
        bind_native_methods(self)
        #: The complete configuration (the Rust ``EnvConfig``) as a dict.
        self.config: dict[str, Any] = resolved.config
        self.observation_space = resolved.observation_space
        self.action_space = resolved.action_space
        self._rust_seeded = False

    @property
    def config_toml(self) -> str:
        """The complete configuration as TOML text (loadable with ``config_file=``)."""
        return self._env.config_toml

    @property
    def info_keys(self) -> tuple[str, ...]:
        """The keys of ``step``'s info (the ``info`` argument), in dict order."""
        return tuple(self._env.info_keys)

    @exclusive
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsArray, dict[str, Any]]:
        if seed is not None:
            seed = check_int(seed, "seed", 0, SEED_MAX)
        super().reset(seed=seed)
        rust = None
        if options:
            unknown = sorted(set(options) - {"rust_seed"})
            if unknown:
                raise InvalidConfigError(
                    f"unknown ThrowEnv.reset options {unknown}: the only option is 'rust_seed'"
                )
            rust = options["rust_seed"]
            if isinstance(rust, bool) or not isinstance(rust, (int, np.integer)) or not (
                0 <= rust <= np.iinfo(np.uint64).max
            ):
                raise InvalidConfigError(
                    f"options['rust_seed'] must be an integer in [0, 2**64), got {rust!r}"
                )
        if rust is not None:
            native_seed: int | None = int(rust)
            self._rust_seeded = True
        elif seed is not None or not self._rust_seeded:
            native_seed = rust_seed(self.np_random)
            self._rust_seeded = True
        else:
            native_seed = None
        obs = self._env.reset(native_seed)
        return obs, {"goal": self._env.goal}

    @forwards_to_native
    def step(
        self, action: Any
    ) -> tuple[ObsArray, SupportsFloat, bool, bool, dict[str, Any]]:
        # One native call and nothing else (issue 28): conversion and validation happen in
        # Rust (a float32/float64 vector is read directly; anything else as `as_action`
        # converts it), range and NaN checks are the Rust env's, and so is the use lock
        # (the native step refuses while another thread holds `_use_lock` or is inside a
        # native call), so no Python decorator or lock wraps it. An instance's `step` is
        # the native method itself, without this frame (`_options.bind_native_methods`);
        # this one runs where a subclass calls `super().step`.
        return self._env.step(action)

    def step_command(
        self, alpha: float, beta: float, theta_s: float
    ) -> tuple[ObsArray, float, bool, bool, dict[str, Any]]:
        """Throws the raw command (α, β, θs) instead of a normalised action (the command
        domain α < 0, β > 0, −π/2 < θs < 0 is checked; the action box is not)."""
        return self._env.step_command(*command3(alpha, beta, theta_s))

    def command_of(self, action: Any) -> tuple[float, float, float]:
        """The physical command (α, β, θs) of a normalised action."""
        return self._env.command_of(action)

    def normalize_command(
        self, alpha: float, beta: float, theta_s: float
    ) -> tuple[float, float, float]:
        """The normalised action of a physical command (may lie outside [-1, 1])."""
        return self._env.normalize_command(*command3(alpha, beta, theta_s))

    @property
    def goal(self) -> tuple[float, float]:
        """The goal of the next throw (x, y), m."""
        return self._env.goal

    @property
    def throws(self) -> int:
        """Throws made in this episode."""
        return self._env.throws

    @exclusive
    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                'Build the environment with render_mode="rgb_array".'
            )
            return None
        return self._env.render_rgb(self.render_width, self.render_height)

    @exclusive
    def render_svg(self, width: int = 800, height: int = 600) -> str:
        """The last throw as an SVG document (needs ``record_trace`` or a render mode)."""
        return self._env.render_svg(
            check_int(width, "width", 1, MAX_RENDER_SIZE),
            check_int(height, "height", 1, MAX_RENDER_SIZE),
        )
