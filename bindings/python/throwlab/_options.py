"""What ``ThrowEnv``, ``ThrowVectorEnv`` and ``sb3.ThrowVecEnv`` share: the nine
configuration keywords (:class:`EnvOptions`), their resolution into a validated Rust
configuration with its spaces (:func:`resolve`), the native vector env
(:func:`native_vec`) and the preallocated arrays a batch step writes into
(:class:`StepBuffers`).

The configuration is resolved in Rust (``_native.resolve_config``); Python reads it back as
JSON and takes the observation bounds from Rust, so it parses no TOML.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from . import _native
from ._config import GoalsArg, build_config
from ._native import InvalidConfigError

if TYPE_CHECKING:  # typing.Unpack is Python 3.11+; only the type checker needs it
    from typing_extensions import Unpack

__all__ = ["EnvOptions", "Resolved", "StepBuffers", "native_vec", "resolve"]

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
    """The native vector env; ``num_envs`` must be an integer >= 1."""
    if not isinstance(num_envs, (int, np.integer)) or isinstance(num_envs, bool) or num_envs < 1:
        raise InvalidConfigError(f"num_envs must be an integer >= 1, got {num_envs!r}")
    return _native.VecThrowEnv(toml_text, int(num_envs), autoreset)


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
        self.saturated = np.zeros(n, dtype=np.int64)
        self.outside = np.zeros(n, dtype=np.bool_)
        self.seeded = np.zeros(n, dtype=np.bool_)

    def step(self, native: _native.VecThrowEnv, actions: NDArray[np.float64]) -> None:
        """Steps ``native`` with ``actions`` and fills every buffer but ``seeded``."""
        native.step_into(actions, self.obs, self.rewards, self.terminated, self.truncated)
        native.info_into(self.thrown, self.measured, self.error_norm, self.saturated, self.outside)
