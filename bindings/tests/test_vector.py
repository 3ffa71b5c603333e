"""The native vector env: NEXT_STEP autoreset, info masks, buffers, GIL release."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import throwlab


def test_is_a_gymnasium_vector_env_with_batched_spaces() -> None:
    envs = throwlab.ThrowVectorEnv(4)
    assert isinstance(envs, VectorEnv)
    assert envs.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert envs.observation_space.shape == (4, 8) and envs.action_space.shape == (4, 3)
    obs, info = envs.reset(seed=0)
    assert obs in envs.observation_space and info == {}
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
    assert obs.dtype == np.float32 and rew.dtype == np.float64
    assert term.dtype == np.bool_ and trunc.dtype == np.bool_
    assert info["_error_norm"].all()
    np.testing.assert_array_equal(info["measured"], np.isfinite(info["error_norm"]))


def test_max_num_envs_is_the_vector_envs_own_bound() -> None:
    # MAX_NUM_ENVS is exported from the Rust vector env (issue 26): the bound it names is
    # accepted and one more is refused, by the native env and by the Python wrapper.
    assert throwlab.MAX_NUM_ENVS == throwlab._native.MAX_NUM_ENVS == 4096
    envs = throwlab.ThrowVectorEnv(throwlab.MAX_NUM_ENVS, max_throws=1)
    assert envs.num_envs == throwlab.MAX_NUM_ENVS
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (throwlab.MAX_NUM_ENVS, 8)
    envs.step(np.tile(envs.single_action_space.sample(), (throwlab.MAX_NUM_ENVS, 1)))
    envs.close()
    with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
        throwlab.ThrowVectorEnv(throwlab.MAX_NUM_ENVS + 1)
    with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
        throwlab._native.VecThrowEnv("", throwlab.MAX_NUM_ENVS + 1, True)


def test_next_step_autoreset() -> None:
    envs = throwlab.ThrowVectorEnv(2, max_throws=2)
    envs.reset(seed=0)
    a = np.zeros((2, 3))
    assert not envs.step(a)[3].any()
    obs, rew, term, trunc, info = envs.step(a)
    assert trunc.all() and not term.any()
    assert envs.report(0) is not None
    obs, rew, term, trunc, info = envs.step(a)  # the autoreset step
    np.testing.assert_array_equal(rew, 0.0)
    assert not (term | trunc).any()
    assert not info["_measured"].any()
    np.testing.assert_array_equal(obs[:, 2:], 0.0)  # error, command, fraction are reset
    assert envs.report(0) is None


def test_copy_false_returns_the_rust_written_buffer() -> None:
    envs = throwlab.ThrowVectorEnv(3, copy=False)
    obs0, _ = envs.reset(seed=0)
    obs1 = envs.step(np.zeros((3, 3)))[0]
    assert obs1 is obs0  # one preallocated array, written in place every step
    assert np.all(obs1[:, 7] == np.float32(1 / 32))
    copying = throwlab.ThrowVectorEnv(3)
    c0, _ = copying.reset(seed=0)
    assert copying.step(np.zeros((3, 3)))[0] is not c0


def test_float32_and_int_actions_are_accepted() -> None:
    envs = throwlab.ThrowVectorEnv(2)
    envs.reset(seed=0)
    r32 = envs.step(np.full((2, 3), 0.5, dtype=np.float32))[1]
    envs.reset(seed=0)
    r64 = envs.step(np.full((2, 3), 0.5))[1]
    np.testing.assert_array_equal(r32, r64)
    envs.step(np.zeros((2, 3), dtype=np.int64))
    envs.step([[0, 0, 0], [1, 1, 1]])


def test_gil_is_released_during_the_batch() -> None:
    envs = throwlab.ThrowVectorEnv(512)
    envs.reset(seed=0)
    actions = np.zeros((512, 3))
    ticks = 0
    stop = threading.Event()

    def counter() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0)

    t = threading.Thread(target=counter)
    t.start()
    try:
        before = ticks
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 0.3:
            envs.step(actions)
        during = ticks - before
    finally:
        stop.set()
        t.join()
    # with the GIL held for the whole batch, the counter thread would barely run
    assert during > 100, during
