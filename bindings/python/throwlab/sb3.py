"""stable-baselines3 adapter: the native vector environment as an SB3 ``VecEnv``.

```python
from stable_baselines3 import PPO
from throwlab.sb3 import ThrowVecEnv

venv = ThrowVecEnv(num_envs=16, goals="random")
model = PPO("MlpPolicy", venv, n_steps=64, seed=0).learn(10_000)
```

SB3's semantics: an environment whose episode ended is reset within the same step; its
last observation is in ``infos[i]["terminal_observation"]``, ``infos[i]["TimeLimit.truncated"]``
tells a truncation from a termination, and ``infos[i]["episode"]`` holds the episode's
return ``r``, length ``l`` and time ``t`` (as SB3's Monitor writes it, so ``ep_rew_mean``
is logged without a VecMonitor; ``r`` sums the configured reward, by default in units of
ε). Every info also holds ``error_m`` (‖e‖ in m, or None; also as ``error_norm``) and
``reward_m`` (the metre reward −‖e‖, −1 without measurement); the full report of env i's
last throw is :meth:`ThrowVecEnv.report`. The defaults (the ``rl`` action box, scaled
observations, the ε reward) are the RL-ready ones of :class:`throwlab.ThrowEnv`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from ._options import (
    EnvOptions,
    NativeEnv,
    StepBuffers,
    check_index,
    exclusive,
    native_vec,
    resolve,
)
from .env import as_action, rust_seed
from .vector import native_seeds

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["ThrowVecEnv"]


class ThrowVecEnv(VecEnv, NativeEnv):
    """``num_envs`` throwing environments in Rust as a stable-baselines3 ``VecEnv``.

    Same keyword arguments as :class:`throwlab.ThrowEnv` (``render_mode`` and the frame size
    excepted). Seeding
    follows SB3: ``venv.seed(s)`` makes the next ``reset()`` seed env i with ``s + i``,
    drawn exactly as ``ThrowEnv.reset(seed=s + i)`` draws it; automatic resets continue
    each env's RNG stream (as ``ThrowEnv.reset()`` without a seed does).

    ``num_envs`` is 1..=:data:`throwlab.MAX_NUM_ENVS`. Threads and copies: one environment must not be stepped from two threads at once; a
    call while another thread is inside one raises :class:`throwlab.ConcurrentUseError`.
    ``copy.copy`` and ``copy.deepcopy`` give an independent environment (native state
    cloned); pickling raises ``TypeError``.
    """

    def __init__(self, num_envs: int = 1, **options: Unpack[EnvOptions]) -> None:
        self._use_lock = threading.Lock()
        resolved = resolve(type(self).__name__, options)
        self._native = native_vec(resolved.toml, num_envs, False)
        self.config: dict[str, Any] = resolved.config
        self.render_mode: str | None = None
        n = int(num_envs)
        self._buf = StepBuffers(n)
        self._episode_return = np.zeros(n, dtype=np.float64)
        self._episode_length = np.zeros(n, dtype=np.int64)
        self._actions: np.ndarray | None = None
        self._rng = np.random.default_rng()
        self._t0 = time.time()
        super().__init__(n, resolved.observation_space, resolved.action_space)

    # -- VecEnv API -------------------------------------------------------------------

    @exclusive
    def reset(self) -> np.ndarray:
        seeds = native_seeds(self._seeds, self.num_envs)
        b = self._buf
        for i, s in enumerate(seeds):
            if s is None and not b.seeded[i]:
                s = rust_seed(self._rng)
            self._native.reset_one(i, s)
            b.seeded[i] = True
        self._reset_seeds()
        self._reset_options()
        self._episode_return[:] = 0.0
        self._episode_length[:] = 0
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._native.observations_into(b.obs)
        return b.obs.copy()

    @exclusive
    def step_async(self, actions: np.ndarray) -> None:
        self._actions = as_action(actions, (self.num_envs, 3))

    @exclusive
    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        actions, self._actions = self._actions, None
        b = self._buf
        b.step(self._native, actions)
        self._episode_return += b.rewards
        self._episode_length += 1
        dones = b.terminated | b.truncated
        infos: list[dict[str, Any]] = [
            {"error_norm": float(e) if m else None, "error_m": float(e) if m else None,
             "reward_m": r}
            for e, m, r in zip(b.error_norm.tolist(), b.measured.tolist(), b.reward_m.tolist())
        ]
        obs = b.obs.copy()
        done_idx = np.flatnonzero(dones)
        if done_idx.size:
            self._end_episodes(done_idx, infos, lambda i: obs[i].copy())
            obs[done_idx] = b.obs[done_idx]
        return obs, b.rewards.astype(np.float32), dones.copy(), infos

    def _end_episodes(
        self, done_idx: Any, infos: list[dict[str, Any]], terminal: Callable[[int], Any]
    ) -> None:
        """SB3's end of episode for the envs ``done_idx``: ``terminal_observation``
        (``terminal(i)``), ``TimeLimit.truncated`` and the Monitor-style ``episode`` in their
        infos, then a native reset of each and its fresh observation in the buffer."""
        b = self._buf
        now = round(time.time() - self._t0, 6)
        for i in done_idx.tolist():
            infos[i]["terminal_observation"] = terminal(i)
            infos[i]["TimeLimit.truncated"] = bool(b.truncated[i] and not b.terminated[i])
            infos[i]["episode"] = {
                "r": float(self._episode_return[i]),
                "l": int(self._episode_length[i]),
                "t": now,
            }
            self._native.reset_one(i, None)
            self._episode_return[i] = 0.0
            self._episode_length[i] = 0
        self._native.observations_into(b.obs)

    def close(self) -> None:
        pass

    def report(self, index: int) -> dict[str, Any] | None:
        """The full report of env ``index``'s last throw (None after a reset)."""
        return self._native.report(check_index(index, self.num_envs))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        method = getattr(self, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def _indices(self, indices: VecEnvIndices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices) if isinstance(indices, Iterable) else [int(indices)]
