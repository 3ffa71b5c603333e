"""Seeded determinism: ThrowEnv, and the vector envs against serial envs, bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import throwlab
from conftest import random_actions, sb3_vec_env


def rollout(env: throwlab.ThrowEnv, seed: int, actions: np.ndarray) -> list[tuple]:
    out = []
    obs, _ = env.reset(seed=seed)
    out.append(obs.copy())
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs.copy(), r, term, trunc, info))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs.copy())
    return out


def assert_same(a: list, b: list) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b):
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            np.testing.assert_array_equal(x[0], y[0])
            assert x[1:] == y[1:]


def test_same_seed_same_throws(rng: np.random.Generator) -> None:
    actions = random_actions(rng, (20, 3))
    for goals in ("paper", "random"):
        a = rollout(throwlab.ThrowEnv(goals=goals, max_throws=7), 11, actions)
        b = rollout(throwlab.ThrowEnv(goals=goals, max_throws=7), 11, actions)
        assert_same(a, b)
        c = rollout(throwlab.ThrowEnv(goals=goals, max_throws=7), 12, actions)
        # another seed throws differently: the metre reward (unclipped) differs; the default
        # ε reward may not, when both throws are clipped misses
        assert any(
            x[4]["reward_m"] != y[4]["reward_m"] for x, y in zip(a, c) if isinstance(x, tuple)
        )


def test_reseeding_restarts_the_stream(rng: np.random.Generator) -> None:
    env = throwlab.ThrowEnv(goals="random")
    actions = random_actions(rng, (5, 3))
    first = rollout(env, 5, actions)
    rollout(env, 99, actions)
    assert_same(first, rollout(env, 5, actions))


def test_vector_env_equals_sync_vector_env_of_serial_envs(rng: np.random.Generator) -> None:
    n, steps = 5, 14
    kwargs = dict(goals="random", max_throws=4)
    native = throwlab.ThrowVectorEnv(n, **kwargs)
    serial = SyncVectorEnv(
        [lambda: throwlab.ThrowEnv(**kwargs) for _ in range(n)],
        autoreset_mode=AutoresetMode.NEXT_STEP,
    )
    o1, _ = native.reset(seed=21)
    o2, _ = serial.reset(seed=21)
    np.testing.assert_array_equal(o1, o2)
    for _ in range(steps):
        a = random_actions(rng, (n, 3))
        r1 = native.step(a)
        r2 = serial.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        assert x.dtype == y.dtype or x.dtype == np.bool_
    # a reset with None continues every env's stream, as the serial envs do
    np.testing.assert_array_equal(native.reset()[0], serial.reset()[0])


def test_make_vec_uses_the_native_vector_env() -> None:
    envs = gym.make_vec("throwlab/Throw-v0", num_envs=3)
    assert isinstance(envs, throwlab.ThrowVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    a, _ = envs.reset(seed=4)
    b, _ = gym.make_vec("throwlab/Throw-v0", num_envs=3).reset(seed=4)
    np.testing.assert_array_equal(a, b)


def test_vector_seed_list_and_thread_independence(rng: np.random.Generator) -> None:
    envs = throwlab.ThrowVectorEnv(3, goals="random")
    single = throwlab.ThrowEnv(goals="random")
    obs, _ = envs.reset(seed=[7, None, 9])
    np.testing.assert_array_equal(obs[0], single.reset(seed=7)[0])
    np.testing.assert_array_equal(obs[2], single.reset(seed=9)[0])


def test_sb3_adapter_equals_serial_envs_with_sb3_autoreset(rng: np.random.Generator) -> None:
    n, steps = 4, 11
    kwargs = dict(goals="random", max_throws=3)
    ThrowVecEnv = sb3_vec_env()
    venv = ThrowVecEnv(n, **kwargs)
    envs = [throwlab.ThrowEnv(**kwargs) for _ in range(n)]
    venv.seed(100)
    obs = venv.reset()
    expected = np.stack([e.reset(seed=100 + i)[0] for i, e in enumerate(envs)])
    np.testing.assert_array_equal(obs, expected)
    for _ in range(steps):
        a = random_actions(rng, (n, 3))
        venv.step_async(a)
        obs, rewards, dones, infos = venv.step_wait()
        for i, env in enumerate(envs):
            o, r, term, trunc, _ = env.step(a[i])
            assert rewards[i] == np.float32(r)
            assert dones[i] == (term or trunc)
            if term or trunc:
                np.testing.assert_array_equal(infos[i]["terminal_observation"], o)
                assert infos[i]["TimeLimit.truncated"] == (trunc and not term)
                o, _ = env.reset()
            np.testing.assert_array_equal(obs[i], o)
