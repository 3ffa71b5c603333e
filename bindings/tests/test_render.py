"""rgb_array frames come from the Rust renderer."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import throwlab


def test_rgb_array_frame() -> None:
    env = gym.make("throwlab/ThrowPaper-v0", render_mode="rgb_array", render_width=320, render_height=240)
    env.reset(seed=0)
    env.step(np.zeros(3, dtype=np.float32))
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.dtype == np.uint8 and frame.shape == (240, 320, 3)
    assert frame.min() < 128 < frame.max()  # something is drawn on white


def test_render_needs_a_trace() -> None:
    env = throwlab.ThrowEnv(record_trace=False)
    env.reset(seed=0)
    env.step(np.zeros(3))
    with pytest.warns(UserWarning):
        assert env.render() is None
    with pytest.raises(throwlab.ThrowlabError, match="record_trace"):
        env.render_svg()


def test_svg_and_bad_frame_size() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="render_width"):
        throwlab.ThrowEnv(render_mode="rgb_array", render_width=0)
    env = throwlab.ThrowEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(3))
    assert env.render_svg().lstrip().startswith("<svg")
    with pytest.raises(throwlab.InvalidConfigError, match="frame size"):
        env._env.render_rgb(0, 400)


def test_vector_render() -> None:
    envs = throwlab.ThrowVectorEnv(2, render_mode="rgb_array", render_width=64, render_height=48)
    envs.reset(seed=0)
    envs.step(np.zeros((2, 3)))
    frames = envs.render()
    assert frames is not None and len(frames) == 2
    assert all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in frames)
