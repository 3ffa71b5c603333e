"""Fuzzing the Python API (issue #11): constructor keywords, actions and integer arguments
drawn at random from adversarial pools raise only InvalidConfigError, InvalidActionError or
TypeError, never a PanicException or another BaseException, and the interpreter survives.
``THROWLAB_FUZZ_CASES`` sets the number of random cases (default 150). The regression tests
below guard each reported defect."""

from __future__ import annotations

import copy
import os
import pickle
import random
import threading
from typing import Any

import numpy as np
import pytest

import throwlab

ALLOWED = (throwlab.InvalidConfigError, throwlab.InvalidActionError, TypeError)

INTS: list[Any] = [
    0, 1, 2, -1, -5, 10**7, 10**8, 2**31, 2**32, 2**62, 2**63, 2**64, -(2**63), 4097,
    True, 2.5, float("nan"), "3", None, [1],
]
FLOATS: list[Any] = [
    0.0, -0.0, 1.0, -1.0, 1e308, -1e308, 1e-300, -1e-300, float("nan"), float("inf"),
    float("-inf"), "x", None,
]
VALUES: list[Any] = INTS + FLOATS + [
    "", "paper", "random", {}, (0.1, 0.3), "wide", "rl", "raw", "scaled", "metres", "epsilon",
    {"alpha": [-1e300, 1.0]},
]
KEYWORDS = [
    "preset", "goals", "goal", "max_throws", "terminate_on_success", "success_tolerance",
    "record_trace", "render_width", "render_height", "action_box", "observation", "reward",
    "reward_clip", "bogus",
]


def cases() -> int:
    return int(os.environ.get("THROWLAB_FUZZ_CASES", "150"))


def attempt(f: Any, *args: Any, **kwargs: Any) -> Any:
    """Calls f; an allowed error is fine, any other BaseException fails the test."""
    try:
        return f(*args, **kwargs)
    except ALLOWED:
        return None
    except BaseException as e:  # noqa: BLE001 - the point: PanicException is a BaseException
        pytest.fail(f"{f.__qualname__}{args}{kwargs} raised {type(e).__name__}: {e}")


def random_action(rng: random.Random) -> Any:
    kind = rng.randrange(5)
    if kind == 0:
        return np.array([rng.choice(FLOATS[:11]) for _ in range(3)], dtype=np.float64)
    if kind == 1:
        return np.array([rng.uniform(-1.5, 1.5) for _ in range(3)], dtype=np.float32)
    if kind == 2:
        return [rng.choice(VALUES) for _ in range(rng.randrange(5))]
    if kind == 3:
        return rng.choice(VALUES)
    return np.zeros((rng.randrange(1, 3), rng.randrange(1, 5)))


def test_random_constructor_kwargs_and_actions_raise_only_documented_errors() -> None:
    rng = random.Random(11)
    n = cases()
    for _ in range(n):
        kwargs = {rng.choice(KEYWORDS): rng.choice(VALUES) for _ in range(rng.randrange(3))}
        env = attempt(throwlab.ThrowEnv, **kwargs)
        if env is None:
            env = throwlab.ThrowEnv()
        attempt(env.reset, seed=rng.choice(INTS))
        env.reset(seed=0)
        for _ in range(3):
            attempt(env.step, random_action(rng))
            if not env._env.is_active:
                env.reset()
        attempt(env.step_command, rng.choice(FLOATS), rng.choice(FLOATS), rng.choice(FLOATS))
        attempt(env.render_svg, rng.choice(INTS), rng.choice(INTS))
        vec = attempt(throwlab.ThrowVectorEnv, rng.choice(INTS), **kwargs)
        if vec is not None:
            attempt(vec.reset, seed=rng.choice(INTS))
            attempt(vec.step, random_action(rng))
            try:
                vec.report(rng.choice([0, -1, 5, 2**64]))
            except IndexError:
                pass  # documented: an index out of range
            except ALLOWED:
                pass
        learner = throwlab.Learner("model-inverse")
        attempt(learner.reset, rng.choice(INTS))
        attempt(learner.propose, (0.1, 0.3), None, rng.choice(INTS))
        attempt(learner.learn, (0.1, 0.3), (-1000.0, 100.0, -0.5), None, rng.choice(INTS))
    print(f"test_fuzz: {n} cases, 0 panics, 0 wrong types")


def test_vector_env_refuses_absurd_num_envs() -> None:
    for n in (10**7, 10**8, 2**62, 2**64, throwlab.MAX_NUM_ENVS + 1):
        with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
            throwlab.ThrowVectorEnv(n)


def test_sb3_vec_env_refuses_absurd_num_envs() -> None:
    sb3 = pytest.importorskip("throwlab.sb3", exc_type=ImportError)
    for n in (10**7, 2**62):
        with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
            sb3.ThrowVecEnv(n)


def test_native_vec_env_refuses_absurd_num_envs() -> None:
    from throwlab import _native

    toml = _native.preset_config("paper")
    for n in (0, -1, 10**8, 2**62):
        with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
            _native.VecThrowEnv(toml, n, True)


def test_negative_integers_are_invalid_config_not_overflow() -> None:
    learner = throwlab.Learner("model-inverse")
    with pytest.raises(throwlab.InvalidConfigError, match="seed"):
        learner.reset(-1)
    with pytest.raises(throwlab.InvalidConfigError, match="throw_index"):
        learner.propose((0.1, 0.3), throw_index=-1)
    with pytest.raises(throwlab.InvalidConfigError, match="throw_index"):
        learner.learn((0.1, 0.3), (-1000.0, 100.0, -0.5), None, throw_index=-1)
    with pytest.raises(throwlab.InvalidConfigError, match="render_width"):
        throwlab.ThrowEnv(render_width=-5)
    with pytest.raises(throwlab.InvalidConfigError, match="render_height"):
        throwlab.ThrowVectorEnv(2, render_height=-5)
    with pytest.raises(throwlab.InvalidConfigError, match="seed"):
        throwlab.ThrowEnv().reset(seed=-1)
    with pytest.raises(throwlab.InvalidConfigError, match="seed"):
        throwlab.ThrowVectorEnv(2).reset(seed=-3)


def test_render_of_size_zero_is_a_value_error() -> None:
    env = throwlab.ThrowEnv(record_trace=True)
    env.reset(seed=0)
    env.step(np.zeros(3, dtype=np.float32))
    with pytest.raises(throwlab.InvalidConfigError):
        env._env.render_rgb(0, 0)
    with pytest.raises(ValueError):
        env._env.render_rgb(0, 0)
    with pytest.raises(throwlab.InvalidConfigError, match="width"):
        env.render_svg(0, 0)


def test_concurrent_step_raises_documented_error() -> None:
    env = throwlab.ThrowEnv()
    env.reset(seed=0)
    errors: list[BaseException] = []

    def second() -> None:
        try:
            env.step(np.zeros(3, dtype=np.float32))
        except BaseException as e:  # noqa: BLE001
            errors.append(e)

    # The first thread is inside a call (it holds the env's use lock) while a second steps.
    with env._use_lock:
        t = threading.Thread(target=second)
        t.start()
        t.join(10)
    assert len(errors) == 1
    e = errors[0]
    assert isinstance(e, throwlab.ConcurrentUseError)
    assert isinstance(e, RuntimeError) and isinstance(e, throwlab.ThrowlabError)
    assert "two threads" in str(e)
    assert "two threads" in (throwlab.ConcurrentUseError.__doc__ or "")
    # The env still works after the refused call.
    env.step(np.zeros(3, dtype=np.float32))


def test_concurrent_steps_from_many_threads_never_race() -> None:
    env = throwlab.ThrowVectorEnv(4)
    env.reset(seed=0)
    outcomes: list[str] = []

    def worker() -> None:
        for _ in range(20):
            try:
                env.step(np.zeros((4, 3), dtype=np.float32))
                outcomes.append("ok")
            except throwlab.ConcurrentUseError:
                outcomes.append("busy")
            except BaseException as e:  # noqa: BLE001
                outcomes.append(f"{type(e).__name__}: {e}")

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert set(outcomes) <= {"ok", "busy"}, outcomes
    assert "ok" in outcomes


def test_copy_and_deepcopy_clone_the_native_env() -> None:
    env = throwlab.ThrowEnv()
    env.reset(seed=3)
    for copier in (copy.copy, copy.deepcopy):
        clone = copier(env)
        assert clone._env is not env._env
        a = np.array([0.1, -0.2, 0.3], dtype=np.float32)
        o1, r1, *_ = clone.step(a)
        o2, r2, *_ = env.step(a)
        assert r1 == r2 and np.array_equal(o1, o2)
        # Stepping the clone did not move the original: both were one throw in.
        assert clone.throws == env.throws
    vec = throwlab.ThrowVectorEnv(2)
    vec.reset(seed=1)
    for copier in (copy.copy, copy.deepcopy):
        vclone = copier(vec)
        assert vclone._native is not vec._native and vclone._buf is not vec._buf
        vclone.step(np.zeros((2, 3), dtype=np.float32))


def test_pickling_raises_documented_type_error() -> None:
    for obj in (throwlab.ThrowEnv(), throwlab.ThrowVectorEnv(2)):
        with pytest.raises(TypeError, match="cannot be pickled"):
            pickle.dumps(obj)
    learner = throwlab.Learner("model-inverse")
    for f in (copy.copy, copy.deepcopy, pickle.dumps):
        with pytest.raises(TypeError):
            f(learner)
