"""The Rust learners of ``throwlab-agents`` from Python, for side-by-side comparisons.

- :class:`Learner`: one learner from the Rust registry, stepped by hand against a
  :class:`throwlab.ThrowEnv` (or anything else that reports a measured apex).
- :func:`run_scenario`: whole episodes of a learner on a scenario of SPEC §11, run by the
  Rust runner (parallel over seeds, the GIL released), as plain Python values.
- :func:`learner_names`, :func:`scenario_names`: what the registry knows.
- :func:`learner_settings`: the settings a learner runs with by default (its reference
  settings, or the committed tuned ones of ``eval/tuned/<scenario>/<learner>.toml``).

Every learner's knobs are data (``throwlab_agents::learners::settings``): pass
``settings={"a": 0.5}`` (any subset of the fields; the rest keep their reference values)
to :class:`Learner` or :func:`run_scenario`. A bad field or value raises
:class:`throwlab.InvalidConfigError` naming it.

Stepping a learner by hand reproduces ``run_scenario`` exactly when the environment's Rust
RNG gets the episode seed itself::

    env = throwlab.ThrowEnv(goals="paper", preset="paper")        # the "paper" scenario
    obs, _ = env.reset(options={"rust_seed": 3})
    learner = throwlab.Learner("virtual-goal")
    learner.reset(3)
    for i in range(32):
        goal = env.goal
        command = learner.propose(goal, obs, i)
        obs, reward, terminated, truncated, info = env.step_command(*command)
        learner.learn(goal, command, info["measured_apex"], i)
    # same commands and errors as run_scenario("virtual-goal", "paper", "paper", [3])
"""

from __future__ import annotations

import json
import math
import threading
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._native import InvalidActionError, InvalidConfigError
from ._options import U32_MAX, U64_MAX, check_int, exclusive
from .byo import PythonLearner, check_epsilon, check_learner, run_learner

__all__ = [
    "EPSILON",
    "Learner",
    "learner_names",
    "learner_settings",
    "run_scenario",
    "scenario_names",
]

#: The paper's goal tolerance ε, m (the default of :func:`run_scenario`).
EPSILON: float = _native.EPSILON


def learner_names() -> list[str]:
    """Names of the learners the Rust registry builds (``throwlab_agents::learners``)."""
    return _native.learner_names()


def scenario_names() -> list[str]:
    """Names of the scenarios of SPEC §11: paper, random-goal, juggle, storage, budget, generalize."""
    return _native.scenario_names()


def learner_settings(name: str, scenario: str | None = None) -> dict[str, Any]:
    """The settings ``name`` runs with by default: ``{"settings": {field: value, ...},
    "source": "reference" | "tuned: eval/tuned/<scenario>/<name>.toml"}``. With a
    ``scenario``, the committed tuned settings of the learner on it where there are
    some (as :func:`run_scenario` and ``throwlab leaderboard`` use them); otherwise the
    reference settings. ``settings`` is None for a learner without settings (``ppo``)."""
    result: dict[str, Any] = json.loads(
        _native.learner_settings(str(name), None if scenario is None else str(scenario))
    )
    return result


def _settings_json(settings: Mapping[str, Any] | None) -> str | None:
    if settings is None:
        return None
    if not isinstance(settings, Mapping):
        raise InvalidConfigError(
            f"settings must be a dict of the learner's fields, got {type(settings).__name__}"
        )
    clean: dict[str, Any] = {}
    for key, value in settings.items():
        if not isinstance(key, str):
            raise InvalidConfigError(f"settings keys must be field names (str), got {key!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise InvalidConfigError(f"settings[{key!r}] = {value!r} is not finite")
        if isinstance(value, (np.integer, np.floating)):
            value = value.item()
        clean[key] = value
    try:
        return json.dumps(clean, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InvalidConfigError(f"settings: {e}") from e


def _numbers(v: Any, n: int) -> tuple[float, ...]:
    """``v`` as ``n`` floats; TypeError or ValueError if it is not ``n`` real numbers (a
    bool or a string is not one). Finiteness and range are checked in Rust."""
    if isinstance(v, (str, bytes)):
        raise TypeError("a string is not a sequence of numbers")
    items = list(v)
    if len(items) != n:
        raise ValueError(f"{len(items)} components")
    for c in items:
        if isinstance(c, (bool, np.bool_, str, bytes)):
            raise TypeError(f"{type(c).__name__} is not a number")
    return tuple(float(c) for c in items)


def _pair(v: Any, what: str) -> tuple[float, float]:
    try:
        x, y = _numbers(v, 2)
    except (TypeError, ValueError) as e:
        raise InvalidConfigError(
            f"{what} must be an (x, y) pair of numbers, got {_short(v)}"
        ) from e
    return x, y


def _observation(observation: ArrayLike | None) -> NDArray[np.float64] | None:
    """``observation`` as a float64 array of its own shape (shape and finiteness are
    checked in Rust); InvalidActionError if it is not an array of numbers."""
    if observation is None:
        return None
    mask: Any = getattr(observation, "mask", None)
    if isinstance(observation, np.ma.MaskedArray) and np.any(mask):
        raise InvalidActionError("observation has masked elements; give 8 finite numbers")
    try:
        return np.ascontiguousarray(observation, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise InvalidActionError(
            f"observation must be an array of 8 finite numbers, got {_short(observation)}"
        ) from e


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else f"{text[:80]}… ({len(text)} characters)"


def _throw_index(throw_index: int | None) -> int | None:
    return None if throw_index is None else check_int(throw_index, "throw_index", 0, U32_MAX)


def _config_toml_of(env: Any) -> str:
    """The configuration TOML of ``env`` (a :class:`throwlab.ThrowEnv`, possibly
    wrapped), or InvalidConfigError naming ``env``."""
    toml = getattr(getattr(env, "unwrapped", None), "config_toml", None)
    if not isinstance(toml, str):
        raise InvalidConfigError(
            f"env must be a throwlab.ThrowEnv (or a wrapper of one) whose action box "
            f"propose_normalized maps onto, got {type(env).__name__}"
        )
    return toml


#: The most seeds one :func:`run_scenario` call runs.
MAX_SEEDS = 100_000


class Learner:
    """One Rust learner (``throwlab_agents::learners::build_learner(name, ModelParams::default())``).

    ``name`` is one of :func:`learner_names` (an unknown name raises
    :class:`throwlab.InvalidConfigError` listing them). ``settings`` (optional) sets some
    of its fields (see :func:`learner_settings`); without it the learner has its
    reference settings (a hand-stepped learner knows no scenario, so no tuned file
    applies: pass ``settings=learner_settings(name, scenario)["settings"]`` for those).
    ``env`` (optional) is the
    :class:`throwlab.ThrowEnv` whose action box :meth:`propose_normalized` maps onto (the
    default box otherwise).

    A learner sees only what a real robot would: the goal, the observation, and after the
    throw the command and the measured apex (or None). ``throw_index`` (0-based) defaults
    to the number of :meth:`learn` calls since the last :meth:`reset`.

    Input is checked before the learner sees it, and a refused call leaves it unchanged:
    a goal or measured apex that is not a pair of finite numbers within ±10 m
    (``MAX_GOAL_COORDINATE``) raises :class:`throwlab.InvalidConfigError`; an observation
    that is not 8 finite numbers of shape (8,) (a masked element included), and a
    learnt command outside the command domain (α < 0, β > 0, −π/2 < θs < 0, finite)
    :class:`throwlab.InvalidActionError`; each names the argument. An ``env`` that is not
    a ``ThrowEnv`` (or a wrapper of one) raises :class:`throwlab.InvalidConfigError`.

    One learner must not be used from two threads at once (a call while another thread is
    inside one raises :class:`throwlab.ConcurrentUseError`); it cannot be copied or pickled
    (``TypeError``).
    """

    def __copy__(self) -> Learner:
        raise TypeError(
            "a Learner cannot be copied (its state is native): build another "
            "Learner(name) and replay its throws"
        )

    def __deepcopy__(self, memo: dict[int, Any]) -> Learner:
        return self.__copy__()

    def __reduce_ex__(self, protocol: Any) -> Any:
        raise TypeError("a Learner cannot be pickled (its state is native)")

    def __init__(
        self, name: str, *, env: Any = None, settings: Mapping[str, Any] | None = None
    ) -> None:
        self._use_lock = threading.Lock()
        config_toml = None if env is None else _config_toml_of(env)
        self._native = _native.Learner(str(name), config_toml, _settings_json(settings))

    def __repr__(self) -> str:
        return f"throwlab.Learner({self.name!r})"

    @property
    def name(self) -> str:
        """The registry name."""
        return self._native.name

    @property
    def training_throws(self) -> int:
        """Throws spent before the episode (training throws of a policy; 0 otherwise)."""
        return self._native.training_throws

    @property
    def learned(self) -> int:
        """Outcomes learned since the last reset."""
        return self._native.learned

    @property
    def trajectory_parameter(self) -> tuple[float, float, float, float] | None:
        """The current u = (α, β, θs, t_t) of a model-based learner, else None."""
        return self._native.trajectory_parameter

    @property
    def action_box(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """The (min, max) of α, β, θs that :meth:`propose_normalized` maps onto."""
        return self._native.action_box

    @exclusive
    def reset(self, seed: int = 0) -> None:
        """Starts a new episode; the learner forgets what it learned."""
        self._native.reset(check_int(seed, "seed", 0, U64_MAX))

    @exclusive
    def propose(
        self,
        goal: Sequence[float],
        observation: ArrayLike | None = None,
        throw_index: int | None = None,
    ) -> NDArray[np.float64]:
        """The raw command (α, β, θs) for the next throw at ``goal``, float64 (3,); throw
        it with ``ThrowEnv.step_command(*command)``. ``observation`` is the env's
        observation (8 values; zeros when None)."""
        return self._native.propose(_pair(goal, "goal"), _observation(observation), _throw_index(throw_index))

    @exclusive
    def propose_normalized(
        self,
        goal: Sequence[float],
        observation: ArrayLike | None = None,
        throw_index: int | None = None,
    ) -> NDArray[np.float32]:
        """The next command as the env's normalised action (``ActionBox::to_normalized``,
        clipped to [-1, 1]), float32 (3,): an element of the env's ``action_space``."""
        return self._native.propose_normalized(
            _pair(goal, "goal"), _observation(observation), _throw_index(throw_index)
        )

    @exclusive
    def learn(
        self,
        goal: Sequence[float],
        command: Sequence[float],
        measured_apex: Sequence[float] | None,
        throw_index: int | None = None,
    ) -> None:
        """Learns from a throw: the goal it aimed at, the command thrown (α, β, θs; e.g.
        ``info["command"]``) and the measured apex (``info["measured_apex"]``, None
        without a measurement)."""
        try:
            a, b, t = _numbers(command, 3)
        except (TypeError, ValueError) as e:
            raise InvalidConfigError(
                f"command must be (alpha, beta, theta_s), three numbers, got {_short(command)}"
            ) from e
        apex = None if measured_apex is None else _pair(measured_apex, "measured_apex")
        self._native.learn(_pair(goal, "goal"), (a, b, t), apex, _throw_index(throw_index))


def run_scenario(
    learner: str | PythonLearner,
    scenario: str = "paper",
    preset: str = "paper",
    seeds: Iterable[int] = (0,),
    epsilon: float = EPSILON,
    *,
    settings: Mapping[str, Any] | None = None,
    tuned: bool = True,
) -> list[dict[str, Any]]:
    """Episodes of ``learner`` on ``scenario`` under the noise ``preset``, one per seed, run
    by the Rust runner (``Runner::run_seeds``: in parallel, the GIL released; results in
    seed order and independent of the thread count).

    ``learner`` is a registry name (:func:`learner_names`) or a Python learner: any
    object with ``reset(seed)``, ``propose(goal, observation, throw_index) -> (alpha,
    beta, theta_s)`` and ``learn(goal, command, measured_apex, throw_index)``
    (:mod:`throwlab.byo`), run by the same runner (``Runner::run_episode``, one seed
    after another on the same object) with the same env seeds, records and metrics. An
    exception in one of its methods raises :class:`throwlab.LearnerError` (the exception
    as its ``__cause__``) and a command that is not one :class:`throwlab.InvalidActionError`,
    both naming the learner, the throw and the seed; nothing is returned then.

    Each episode is a dict of plain Python values, the Rust ``EpisodeLog`` as JSON has it
    (``learner``, ``scenario``, ``preset``, ``seed``, ``training_throws``, ``throws``) plus
    ``metrics``. Each throw: ``throw`` (1-based), ``segment``, ``goal`` [x, y],
    ``command`` {alpha, beta, theta_s}, ``u`` [α, β, θs, t_t], ``delta_u``, ``status``,
    ``measured_apex`` ([x, y] or None), ``error_norm`` (m or None), ``reward``,
    ``saturated_ticks``, ``violation``, ``update_micros``. ``metrics``: one dict per goal
    segment (``segment``, ``throws``, ``throws_to_epsilon``, ``held_fraction``,
    ``final_error_mm``, ``violations``, ``saturated_ticks``, ``failed_throws``,
    ``median_update_micros``) at tolerance ``epsilon`` (m, in ``throwlab.byo.EPSILON_RANGE``).

    ``settings`` sets some of the learner's fields; without it the learner runs with the
    committed tuned settings of the scenario where there are some and ``tuned`` is true
    (as ``throwlab leaderboard`` does), else its reference settings. Neither applies to a
    Python learner (``settings`` with one raises :class:`throwlab.InvalidConfigError`).

    Unknown learner, scenario or preset names raise :class:`throwlab.InvalidConfigError`
    naming the allowed ones; so do bad ``seeds`` (not integers in [0, 2**64), a bool,
    repeated, None, none at all) and a bad ``epsilon`` (0, negative, NaN, inf, outside
    ``throwlab.byo.EPSILON_RANGE``, a bool, a str), before any work. Episode seed ``s`` seeds the env's Rust RNG with ``s``
    itself: ``ThrowEnv.reset(options={"rust_seed": s})`` reproduces it.
    """
    seed_list = _seed_list(seeds)
    eps = check_epsilon(epsilon)
    if not isinstance(learner, str):
        if settings is not None:
            raise InvalidConfigError(
                "settings apply to a Rust learner (a registry name); a Python learner "
                "configures itself"
            )
        return run_learner(learner, str(scenario), str(preset), seed_list, eps)
    return _native.run_scenario(
        str(learner),
        str(scenario),
        str(preset),
        seed_list,
        eps,
        _settings_json(settings),
        bool(tuned),
    )


def _seed_list(seeds: Iterable[int]) -> list[int]:
    """``seeds`` as a list of distinct integers in [0, 2**64); else InvalidConfigError."""
    if seeds is None or isinstance(seeds, (str, bytes)) or not isinstance(seeds, Iterable):
        raise InvalidConfigError(
            f"seeds must be an iterable of integers in [0, 2**64), got {seeds!r}"
        )
    seed_list: list[int] = []
    seen: set[int] = set()
    for s in seeds:
        if len(seed_list) == MAX_SEEDS:
            raise InvalidConfigError(f"seeds: at most {MAX_SEEDS} seeds (MAX_SEEDS) per call")
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or not (
            0 <= s <= np.iinfo(np.uint64).max
        ):
            raise InvalidConfigError(f"seeds must be integers in [0, 2**64), got {s!r}")
        if int(s) in seen:
            raise InvalidConfigError(f"seeds: seed {int(s)} is given twice; give each seed once")
        seen.add(int(s))
        seed_list.append(int(s))
    if not seed_list:
        raise InvalidConfigError("seeds is empty; give at least one seed")
    return seed_list
