"""The native Gymnasium vector environment :class:`ThrowVectorEnv`."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from ._native import InvalidConfigError
from ._options import (
    MAX_RENDER_SIZE,
    EnvOptions,
    NativeEnv,
    StepBuffers,
    check_index,
    check_int,
    exclusive,
    native_vec,
    resolve,
)
from .env import SEED_MAX, as_action, check_render_mode, rust_seed

if TYPE_CHECKING:
    from typing_extensions import Unpack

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
        first = check_int(seed, "seed", 0, SEED_MAX)
        seeds = [first + i for i in range(num_envs)]
    else:
        seeds = list(seed)
        if len(seeds) != num_envs:
            raise InvalidConfigError(
                f"got {len(seeds)} seeds for {num_envs} environments; pass one per environment"
            )
    return [
        None if s is None else rust_seed(seeding.np_random(check_int(s, "seed", 0, SEED_MAX))[0])
        for s in seeds
    ]


class ThrowVectorEnv(
    VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]], NativeEnv
):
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
    environments that threw in this step): ``measured`` (bool), ``error_m`` (‖e‖ in m, NaN
    when not measured; also as ``error_norm``), ``reward_m`` (the metre reward −‖e‖, −1
    without measurement, whatever the ``reward`` option), ``saturated_ticks`` (int64),
    ``outside_actuator_region`` (bool). The full report of env i's last throw is
    :meth:`report`. Spaces, action box, observation and reward are those of
    :class:`throwlab.ThrowEnv` (its docstring's tables).

    ``num_envs`` is 1..=:data:`throwlab.MAX_NUM_ENVS`. Threads and copies: one environment must not be stepped from two threads at once; a
    call while another thread is inside one raises :class:`throwlab.ConcurrentUseError`.
    ``copy.copy`` and ``copy.deepcopy`` give an independent environment (native state
    cloned); pickling raises ``TypeError``.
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
        render_width: int = 600,
        render_height: int = 400,
        **options: Unpack[EnvOptions],
    ) -> None:
        self._use_lock = threading.Lock()
        check_render_mode(render_mode)
        if render_mode == "rgb_array":
            options["record_trace"] = True
        render_width = check_int(render_width, "render_width", 1, MAX_RENDER_SIZE)
        render_height = check_int(render_height, "render_height", 1, MAX_RENDER_SIZE)
        resolved = resolve(type(self).__name__, options)
        self._native = native_vec(resolved.toml, num_envs, True)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.render_width = render_width
        self.render_height = render_height
        self.copy = copy
        self.config: dict[str, Any] = resolved.config
        self.single_observation_space = resolved.observation_space
        self.single_action_space = resolved.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._buf = StepBuffers(self.num_envs)

    @exclusive
    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets every environment (or those in ``options["reset_mask"]``); an int seed
        seeds env i with ``seed + i``, a list gives one seed (or None) per env."""
        if isinstance(seed, (int, np.integer)):
            super().reset(seed=check_int(seed, "seed", 0, SEED_MAX))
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
        b = self._buf
        for i, s in enumerate(seeds):
            if mask is not None and not mask[i]:
                continue
            if s is None and not b.seeded[i]:
                s = rust_seed(self.np_random)
            self._native.reset_one(i, s)
            b.seeded[i] = True
        self._native.observations_into(b.obs)
        return (b.obs.copy() if self.copy else b.obs), {}

    @exclusive
    def step(
        self, actions: Any
    ) -> tuple[NDArray[np.float32], NDArray[Any], NDArray[Any], NDArray[Any], dict[str, Any]]:
        b = self._buf
        b.step(self._native, as_action(actions, (self.num_envs, 3)))
        mask = b.thrown.copy()
        info: dict[str, Any] = {
            "measured": b.measured.copy(),
            "_measured": mask,
            "error_norm": b.error_norm.copy(),
            "_error_norm": mask,
            "error_m": b.error_norm.copy(),
            "_error_m": mask,
            "reward_m": b.reward_m.copy(),
            "_reward_m": mask,
            "saturated_ticks": b.saturated.copy(),
            "_saturated_ticks": mask,
            "outside_actuator_region": b.outside.copy(),
            "_outside_actuator_region": mask,
        }
        if self.copy:
            return (
                b.obs.copy(),
                b.rewards.copy(),
                b.terminated.copy(),
                b.truncated.copy(),
                info,
            )
        return b.obs, b.rewards, b.terminated, b.truncated, info

    def report(self, index: int) -> dict[str, Any] | None:
        """The full throw report of env ``index``'s last step (None if it did not throw)."""
        return self._native.report(check_index(index, self.num_envs))

    @exclusive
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
