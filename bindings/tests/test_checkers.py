"""Gymnasium's and stable-baselines3's environment checkers pass with no warning at all."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import throwlab

from conftest import optional

IDS = ["throwlab/Throw-v0", "throwlab/ThrowPaper-v0"]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_gymnasium_check_env(env_id: str, render_mode: str | None) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, render_mode=render_mode)
        gym_check_env(env.unwrapped)
        env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id: str) -> None:
    sb3_check_env = optional("stable_baselines3.common.env_checker").check_env
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(gym.make(env_id).unwrapped, warn=True)
        sb3_check_env(throwlab.ThrowEnv(goals="fixed", goal=(0.2, 0.35)), warn=True)


def test_made_env_runs_a_whole_episode_under_the_passive_checker() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make("throwlab/ThrowPaper-v0")
        obs, info = env.reset(seed=0)
        assert obs in env.observation_space
        steps = 0
        truncated = terminated = False
        while not (truncated or terminated):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            assert isinstance(reward, float) and type(terminated) is bool and type(truncated) is bool
            steps += 1
        assert steps == 32 and truncated and not terminated


def test_spaces_are_finite_float32_and_actions_normalised() -> None:
    env = throwlab.ThrowEnv()
    for space in (env.observation_space, env.action_space):
        assert isinstance(space, gym.spaces.Box)
        assert space.dtype == np.float32
        assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    assert env.observation_space.shape == (throwlab.OBS_DIM,)
    assert env.action_space.shape == (throwlab.ACTION_DIM,)


def test_info_is_plain_python_values() -> None:
    env = throwlab.ThrowEnv(goals="fixed", goal=(0.12, 0.31))
    env.reset(seed=3)
    # the model's check value u = (-2400, 184, -0.1) as a normalised action
    action = np.array(env.normalize_command(-2400.0, 184.0, -0.1), dtype=np.float32)
    obs, reward, terminated, truncated, info = env.step(action)
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert info["status"] == "measured"
    for key in ("measured_apex", "error", "true_apex", "goal", "command"):
        assert isinstance(info[key], tuple) and all(type(v) is float for v in info[key])
    assert info["goal"] == (0.12, 0.31)
    assert abs(info["error_m"] - np.hypot(*info["error"])) < 1e-12
    assert type(info["error_m"]) is float and info["reward_m"] == -info["error_m"]
    # the default reward is in units of ε, clipped at REWARD_CLIP
    assert reward == -min(info["error_m"] / throwlab.GOAL_TOLERANCE, throwlab.REWARD_CLIP)
    assert isinstance(info["release"], dict) and set(info["release"]) >= {
        "time", "angle", "angular_velocity", "angular_acceleration", "position", "velocity"
    }
    assert type(info["friction"]) is float
    assert type(info["saturated_ticks"]) is int and type(info["camera_frames"]) is int
    assert type(info["outside_actuator_region"]) is bool
    np.testing.assert_allclose(info["command"], (-2400.0, 184.0, -0.1), rtol=1e-6)  # float32 action


@pytest.mark.parametrize(
    "reward_kwargs,expected",
    [({}, -throwlab.REWARD_CLIP), ({"reward_clip": 7.5}, -7.5), ({"reward": "metres"}, -1.0)],
)
def test_throw_without_measurement_gets_the_documented_reward(
    reward_kwargs: dict, expected: float
) -> None:
    # the wide box's weakest, flattest throw: the object never reaches the camera's view
    env = throwlab.ThrowEnv(action_box="wide", **reward_kwargs)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.array([1.0, -1.0, 1.0], dtype=np.float32))
    np.testing.assert_allclose(info["command"], (-400.0, 20.0, -0.02), rtol=1e-12)
    assert info["status"] != "measured"
    assert reward == expected
    assert info["reward_m"] == throwlab.NO_MEASUREMENT_REWARD == -1.0
    assert info["measured_apex"] is None and info["error"] is None and info["error_m"] is None


def test_docstring_has_the_classic_control_tables() -> None:
    doc = throwlab.ThrowEnv.__doc__ or ""
    for section in (
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
    ):
        assert section in doc
