"""The native Gymnasium vector environment :class:`ThrowVectorEnv`."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from . import _native
from ._config import GoalsArg, build_config
from ._native import InvalidConfigError
from .env import as_action, check_render_mode, config_and_spaces, rust_seed

__all__ = ["ThrowVectorEnv", "native_seeds"]


def native_seeds(
    seed: int | Sequence[int | None] | None, num_envs: int
) -> list[int | None]:
    """Per-environment Rust seeds for a vector reset's ``seed``, drawn exactly as
    ``ThrowEnv.reset(seed=s)`` draws them, with env i seeded by ``seed + i`` (as
    Gymnasium's SyncVectorEnv does). ``None`` entries mean "continue the stream"."""
    if seed is None:
        seeds: list[int | None] = [None] * num_envs
    elif isinstance(seed, (int, np.integer)):
        seeds = [int(seed) + i for i in range(num_envs)]
    else:
        seeds = list(seed)
        if len(seeds) != num_envs:
            raise InvalidConfigError(
                f"got {len(seeds)} seeds for {num_envs} environments; pass one per environment"
            )
    return [None if s is None else rust_seed(seeding.np_random(int(s))[0]) for s in seeds]


def _native_vec(toml_text: str, num_envs: int, autoreset: bool) -> _native.VecThrowEnv:
    if not isinstance(num_envs, (int, np.integer)) or isinstance(num_envs, bool) or num_envs < 1:
        raise InvalidConfigError(f"num_envs must be an integer >= 1, got {num_envs!r}")
    return _native.VecThrowEnv(toml_text, int(num_envs), autoreset)


class ThrowVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """``num_envs`` :class:`throwlab.ThrowEnv` stepped in parallel in Rust (rayon), with the
    GIL released during the batch.

    Same keyword arguments as :class:`throwlab.ThrowEnv`. Autoreset is Gymnasium's
    ``NEXT_STEP`` mode: the step after an environment's episode ended resets it (its action
    is ignored, reward 0, both flags false). Results are identical to a
    ``SyncVectorEnv`` of ``ThrowEnv`` with the same seeds (env i is seeded with
    ``seed + i``).

    Observations are written by Rust into an array allocated once. With ``copy=False``
    ``step`` and ``reset`` return that array itself (overwritten by the next call); with
    ``copy=True`` (the default, as in Gymnasium) a copy.

    ``info`` holds per-environment arrays, each with its ``_key`` mask (true for the
    environments that threw in this step): ``measured`` (bool), ``error_norm`` (m, NaN when
    not measured), ``saturated_ticks`` (int64), ``outside_actuator_region`` (bool). The
    full report of env i's last throw is :meth:`report`.
    """

    metadata: dict[str, Any] = {
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": ["rgb_array"],
        "render_fps": 4,
    }

    def __init__(
        self,
        num_envs: int = 1,
        *,
        render_mode: str | None = None,
        copy: bool = True,
        preset: str | None = None,
        goals: GoalsArg = None,
        goal: Any = None,
        max_throws: int | None = None,
        terminate_on_success: bool | None = None,
        success_tolerance: float | None = None,
        record_trace: bool | None = None,
        config: Mapping[str, Any] | None = None,
        config_file: str | os.PathLike[str] | None = None,
        render_width: int = 600,
        render_height: int = 400,
    ) -> None:
        check_render_mode(render_mode)
        if render_mode == "rgb_array":
            record_trace = True
        toml_text = build_config(
            preset=preset,
            goals=goals,
            goal=goal,
            max_throws=max_throws,
            terminate_on_success=terminate_on_success,
            success_tolerance=success_tolerance,
            record_trace=record_trace,
            config=config,
            config_file=config_file,
        )
        self._native = _native_vec(toml_text, num_envs, True)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.render_width = int(render_width)
        self.render_height = int(render_height)
        self.copy = copy
        self.config: dict[str, Any]
        self.config, self.single_observation_space, self.single_action_space = (
            config_and_spaces(toml_text)
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        self._obs = np.zeros((n, _native.OBS_DIM), dtype=np.float32)
        self._rewards = np.zeros(n, dtype=np.float64)
        self._terminated = np.zeros(n, dtype=np.bool_)
        self._truncated = np.zeros(n, dtype=np.bool_)
        self._thrown = np.zeros(n, dtype=np.bool_)
        self._measured = np.zeros(n, dtype=np.bool_)
        self._error_norm = np.zeros(n, dtype=np.float64)
        self._saturated = np.zeros(n, dtype=np.int64)
        self._outside = np.zeros(n, dtype=np.bool_)
        self._seeded = np.zeros(n, dtype=np.bool_)

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets every environment (or those in ``options["reset_mask"]``); an int seed
        seeds env i with ``seed + i``, a list gives one seed (or None) per env."""
        if isinstance(seed, (int, np.integer)):
            super().reset(seed=int(seed))
        mask = None
        if options:
            unknown = set(options) - {"reset_mask"}
            if unknown:
                raise InvalidConfigError(f"unknown reset options {sorted(unknown)}")
            mask = np.asarray(options["reset_mask"], dtype=np.bool_)
            if mask.shape != (self.num_envs,):
                raise InvalidConfigError(
                    f"reset_mask must have shape ({self.num_envs},), got {mask.shape}"
                )
        seeds = native_seeds(seed, self.num_envs)
        for i, s in enumerate(seeds):
            if mask is not None and not mask[i]:
                continue
            if s is None and not self._seeded[i]:
                s = rust_seed(self.np_random)
            self._native.reset_one(i, s)
            self._seeded[i] = True
        self._native.observations_into(self._obs)
        return (self._obs.copy() if self.copy else self._obs), {}

    def step(
        self, actions: Any
    ) -> tuple[NDArray[np.float32], NDArray[Any], NDArray[Any], NDArray[Any], dict[str, Any]]:
        a = as_action(actions, (self.num_envs, 3))
        self._native.step_into(a, self._obs, self._rewards, self._terminated, self._truncated)
        self._native.info_into(
            self._thrown, self._measured, self._error_norm, self._saturated, self._outside
        )
        mask = self._thrown.copy()
        info: dict[str, Any] = {
            "measured": self._measured.copy(),
            "_measured": mask,
            "error_norm": self._error_norm.copy(),
            "_error_norm": mask,
            "saturated_ticks": self._saturated.copy(),
            "_saturated_ticks": mask,
            "outside_actuator_region": self._outside.copy(),
            "_outside_actuator_region": mask,
        }
        if self.copy:
            return (
                self._obs.copy(),
                self._rewards.copy(),
                self._terminated.copy(),
                self._truncated.copy(),
                info,
            )
        return self._obs, self._rewards, self._terminated, self._truncated, info

    def report(self, index: int) -> dict[str, Any] | None:
        """The full throw report of env ``index``'s last step (None if it did not throw)."""
        return self._native.report(index)

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode."
            )
            return None
        return tuple(
            self._native.render_rgb(i, self.render_width, self.render_height)
            for i in range(self.num_envs)
        )
