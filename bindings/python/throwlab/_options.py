"""What ``ThrowEnv``, ``ThrowVectorEnv`` and ``sb3.ThrowVecEnv`` share: the thirteen
configuration keywords (:class:`EnvOptions`), their resolution into a validated Rust
configuration with its spaces (:func:`resolve`), the native vector env
(:func:`native_vec`) and the preallocated arrays a batch step writes into
(:class:`StepBuffers`).

The configuration is resolved in Rust (``_native.resolve_config``); Python reads it back as
JSON and takes the observation bounds from Rust, so it parses no TOML.
"""

from __future__ import annotations

import copy
import functools
import json
import operator
import os
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, TypedDict, TypeVar, cast

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from . import _native
from ._config import GoalsArg, build_config
from ._native import ConcurrentUseError, InvalidConfigError

if TYPE_CHECKING:  # typing.Unpack is Python 3.11+; only the type checker needs it
    from typing_extensions import Unpack

__all__ = [
    "MAX_NUM_ENVS",
    "MAX_RENDER_SIZE",
    "EnvOptions",
    "NATIVE_METHODS",
    "NativeEnv",
    "NativeLock",
    "Resolved",
    "StepBuffers",
    "bind_native_methods",
    "check_index",
    "check_int",
    "exclusive",
    "forwards_to_native",
    "native_vec",
    "resolve",
]

#: The most environments one vector env holds (``num_envs``); checked before allocating.
MAX_NUM_ENVS: int = _native.MAX_NUM_ENVS
#: The largest frame side (pixels) of ``render_width`` / ``render_height``.
MAX_RENDER_SIZE = 4096
U64_MAX = 2**64 - 1
U32_MAX = 2**32 - 1


def check_int(value: Any, name: str, low: int, high: int) -> int:
    """``value`` as an int in ``[low, high]``; anything else (a float, a string, a bool, an
    integer out of range) raises :class:`InvalidConfigError` naming ``name`` (never
    ``OverflowError``)."""
    try:
        if isinstance(value, bool):
            raise TypeError
        v = operator.index(value)
    except TypeError:
        raise InvalidConfigError(
            f"{name} must be an integer in [{low}, {high}], got {type(value).__name__} {value!r}"
        ) from None
    if not low <= v <= high:
        raise InvalidConfigError(f"{name} must be an integer in [{low}, {high}], got {v}")
    return v


def check_index(index: Any, num_envs: int) -> int:
    """``index`` as an environment index in ``[0, num_envs)``: a non-integer raises
    ``TypeError``, an integer out of range ``IndexError`` (never ``OverflowError``)."""
    if isinstance(index, bool):
        raise TypeError(f"index must be an integer, got {index!r}")
    i = operator.index(index)
    if not 0 <= i < num_envs:
        raise IndexError(f"environment index {i} is out of range for {num_envs} environments")
    return i


F = TypeVar("F", bound=Callable[..., Any])


def exclusive(method: F) -> F:
    """Runs ``method`` holding the env's use lock: a call while another thread is inside
    one raises :class:`ConcurrentUseError` instead of racing on the native state."""

    @functools.wraps(method)
    def guarded(self: Any, *args: Any, **kwargs: Any) -> Any:
        lock: UseLock = self._use_lock
        if not lock.acquire(blocking=False):
            raise ConcurrentUseError(
                f"{type(self).__name__}.{method.__name__}: this environment is in use by "
                "another thread; one env must not be stepped from two threads at once (give "
                "each thread its own env, or serialise the calls with a lock)"
            )
        try:
            return method(self, *args, **kwargs)
        finally:
            lock.release()

    return cast(F, guarded)


class UseLock(Protocol):
    """What :func:`exclusive` needs of an env's use lock (a ``threading.Lock`` has it)."""

    def acquire(self, blocking: bool = ..., timeout: float = ...) -> bool: ...

    def release(self) -> None: ...


class NativeLock:
    """The use lock of an env whose ``step`` is one native call (``ThrowEnv``): held in
    Rust (``_native.ThrowEnv._try_lock``), so that the native ``step``, which the Python
    class calls without taking a Python lock (a decorator and ``threading.Lock`` cost
    ~0.9 µs a step, half the binding's overhead, issue 28), refuses to run while a
    Python-level method (``reset``, ``render``, ...) holds it, and ``reset`` refuses while a
    step is inside Rust. Non-blocking: ``acquire`` returns False at once when it is held."""

    __slots__ = ("_native",)

    def __init__(self, native: _native.ThrowEnv) -> None:
        self._native = native

    def acquire(self, blocking: bool = False, timeout: float = -1) -> bool:
        return self._native._try_lock()

    def release(self) -> None:
        self._native._unlock()

    def locked(self) -> bool:
        return self._native._locked

    def __enter__(self) -> NativeLock:
        if not self.acquire():
            raise ConcurrentUseError(
                "this environment is in use by another thread; one env must not be used "
                "from two threads at once"
            )
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


#: Methods whose Python definition only forwards to the same method of ``self._env``:
#: :func:`bind_native_methods` puts the native bound method on the instance instead.
NATIVE_METHODS = ("step",)


def bind_native_methods(env: Any) -> None:
    """Makes each of :data:`NATIVE_METHODS` that ``type(env)`` does not override an
    attribute of ``env`` holding ``env._env``'s native bound method: ``env.step(a)`` is then
    one call into Rust with no Python frame (about 0.08 µs a step, issue 28). A subclass
    that overrides ``step`` keeps its own; :class:`NativeEnv`'s copies bind their own
    native env's."""
    base = type(env).__mro__
    for name in NATIVE_METHODS:
        # The class that defines `name` nearest to type(env) must be the one that forwards.
        owner = next((c for c in base if name in c.__dict__), None)
        if owner is not None and getattr(owner.__dict__[name], "_forwards_to_native", False):
            env.__dict__[name] = getattr(env.__dict__["_env"], name)


def forwards_to_native(method: F) -> F:
    """Marks a method as a pure forward to ``self._env``'s method of the same name (see
    :func:`bind_native_methods`)."""
    method._forwards_to_native = True  # type: ignore[attr-defined]
    return method


class NativeEnv:
    """Copying and pickling of an environment that holds native state: ``copy.copy`` and
    ``copy.deepcopy`` both give an independent environment (the native envs cloned: same
    configuration, RNG state and episode; nothing shared); pickling raises ``TypeError``.
    Subclasses create ``self._use_lock`` first in ``__init__`` (see :func:`exclusive`; a
    :class:`NativeLock` of ``self._env`` right after creating it)."""

    _use_lock: UseLock

    def __copy__(self) -> Any:
        return self.__deepcopy__({})

    def __deepcopy__(self, memo: dict[int, Any]) -> Any:
        new = object.__new__(type(self))
        memo[id(self)] = new
        for key, value in self.__dict__.items():
            if key != "_use_lock" and key not in NATIVE_METHODS:
                new.__dict__[key] = copy.deepcopy(value, memo)
        bind_native_methods(new)
        # A fresh use lock, of the copy's own native env for a NativeLock.
        lock = self.__dict__.get("_use_lock")
        new.__dict__["_use_lock"] = (
            NativeLock(new.__dict__["_env"]) if isinstance(lock, NativeLock) else threading.Lock()
        )
        return new

    def __reduce_ex__(self, protocol: Any) -> Any:
        raise TypeError(
            f"{type(self).__name__} cannot be pickled (its state is native); copy.copy or "
            "copy.deepcopy it in this process, or rebuild it from its configuration "
            "(config_toml) and seed"
        )

Float32Space = spaces.Space[NDArray[np.float32]]


class EnvOptions(TypedDict, total=False):
    """The configuration keywords of every throwlab environment (all optional; see the
    ``ThrowEnv`` docstring's table and ``_config.build_config`` for the precedence)."""

    preset: str | None
    goals: GoalsArg
    goal: Any
    max_throws: int | None
    terminate_on_success: bool | None
    success_tolerance: float | None
    record_trace: bool | None
    action_box: str | Mapping[str, Any] | None
    observation: str | None
    reward: str | None
    reward_clip: float | None
    config: Mapping[str, Any] | None
    config_file: str | os.PathLike[str] | None


OPTION_NAMES = frozenset(EnvOptions.__annotations__)


@dataclass(frozen=True)
class Resolved:
    """A validated configuration: the TOML text the native envs are built from, the same as
    a dict, and one environment's spaces (float32 boxes: the observation's finite bounds
    from Rust, actions in [-1, 1]^3)."""

    toml: str
    config: dict[str, Any]
    observation_space: Float32Space
    action_space: Float32Space


def resolve(owner: str, options: Mapping[str, Any]) -> Resolved:
    """Resolves the keywords ``options`` given to ``owner`` (a class name, for the error of
    an unknown keyword)."""
    unknown = sorted(set(options) - OPTION_NAMES)
    if unknown:
        raise TypeError(f"{owner}() got unexpected keyword argument(s) {', '.join(unknown)}")
    toml_text = build_config(**options)
    config = json.loads(_native.config_json(toml_text))
    low, high = _native.observation_bounds(toml_text)
    return Resolved(
        toml=toml_text,
        config=config,
        observation_space=spaces.Box(low, high, dtype=np.float32),
        action_space=spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32),
    )


def native_vec(toml_text: str, num_envs: int, autoreset: bool) -> _native.VecThrowEnv:
    """The native vector env; ``num_envs`` must be an integer in 1..=:data:`MAX_NUM_ENVS`
    (checked before anything is allocated)."""
    n = check_int(num_envs, "num_envs", 1, MAX_NUM_ENVS)
    return _native.VecThrowEnv(toml_text, n, autoreset)


class StepBuffers:
    """The arrays a batch step of ``n`` native envs writes into, allocated once:
    observations, rewards and flags (``step_into``), the per-env facts (``info_into``) and
    whether each env's RNG was seeded yet."""

    def __init__(self, n: int) -> None:
        self.obs = np.zeros((n, _native.OBS_DIM), dtype=np.float32)
        self.rewards = np.zeros(n, dtype=np.float64)
        self.terminated = np.zeros(n, dtype=np.bool_)
        self.truncated = np.zeros(n, dtype=np.bool_)
        self.thrown = np.zeros(n, dtype=np.bool_)
        self.measured = np.zeros(n, dtype=np.bool_)
        self.error_norm = np.zeros(n, dtype=np.float64)
        self.reward_m = np.zeros(n, dtype=np.float64)
        self.saturated = np.zeros(n, dtype=np.int64)
        self.outside = np.zeros(n, dtype=np.bool_)
        self.seeded = np.zeros(n, dtype=np.bool_)

    def step(self, native: _native.VecThrowEnv, actions: NDArray[np.float64]) -> None:
        """Steps ``native`` with ``actions`` and fills every buffer but ``seeded``."""
        native.step_into(actions, self.obs, self.rewards, self.terminated, self.truncated)
        native.info_into(self.thrown, self.measured, self.error_norm, self.saturated, self.outside)
        # The metre reward, whatever the configured form (as the Rust env's
        # `Step::reward_metres`): -‖e‖, or NO_MEASUREMENT_REWARD without measurement.
        np.negative(self.error_norm, out=self.reward_m)
        self.reward_m[~self.measured] = _native.NO_MEASUREMENT_REWARD
