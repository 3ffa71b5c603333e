"""stable-baselines3 trains on the native vector env through the adapter."""

from __future__ import annotations

import math
import warnings

import numpy as np

from conftest import optional

optional("torch")  # the minimal-dependency run skips this module
optional("stable_baselines3")
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecEnv  # noqa: E402

from throwlab.sb3 import ThrowVecEnv  # noqa: E402


def test_adapter_semantics() -> None:
    venv = ThrowVecEnv(3, max_throws=2)
    assert isinstance(venv, VecEnv)
    assert venv.render_mode is None
    venv.seed(0)
    obs = venv.reset()
    assert obs.shape == (3, 8) and obs.dtype == np.float32
    venv.step_async(np.zeros((3, 3), dtype=np.float32))
    obs, rew, dones, infos = venv.step_wait()
    assert not dones.any() and rew.dtype == np.float32
    venv.step_async(np.zeros((3, 3), dtype=np.float32))
    obs, rew, dones, infos = venv.step_wait()
    assert dones.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        assert info["terminal_observation"][7] == 1.0
        assert obs[i][7] == 0.0  # already reset in the same step
        assert info["episode"]["l"] == 2 and math.isfinite(info["episode"]["r"])
    assert venv.env_is_wrapped(object) == [False] * 3
    assert venv.get_attr("render_mode") == [None] * 3


def test_short_ppo_run_has_finite_metrics() -> None:
    torch.manual_seed(0)
    torch.set_num_threads(1)
    venv = ThrowVecEnv(8, goals="random", max_throws=16)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = PPO(
            "MlpPolicy", venv, n_steps=64, batch_size=128, n_epochs=2, seed=0, verbose=0, device="cpu"
        )
        model.learn(total_timesteps=512)
    assert model.num_timesteps >= 512
    values = model.logger.name_to_value
    assert len(model.ep_info_buffer) > 0
    assert all(math.isfinite(ep["r"]) for ep in model.ep_info_buffer)
    for p in model.policy.parameters():
        assert torch.isfinite(p).all()
    for key, v in values.items():
        if isinstance(v, float):
            assert math.isfinite(v), key
    obs = venv.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (8, 3) and np.all(np.abs(action) <= 1)
