"""Issue 28: ``ThrowEnv(info=...)`` selects the keys of ``step``'s info ("full", the
default, "minimal" or a list of keys), refuses anything else with InvalidConfigError
naming it, keeps Gymnasium's checkers and vector envs content, and never changes an info
a caller kept; ``step`` is one native call that still refuses while the use lock is held."""

from __future__ import annotations

import copy
import threading
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import throwlab
from throwlab import _native

ACTION = np.array([0.1, -0.2, 0.3], dtype=np.float32)


def test_info_keys_are_the_native_constants() -> None:
    assert throwlab.INFO_KEYS == tuple(_native.INFO_KEYS)
    assert throwlab.INFO_MINIMAL == ("status", "error_m", "reward_m")
    assert set(throwlab.INFO_MINIMAL) <= set(throwlab.INFO_KEYS)
    assert len(set(throwlab.INFO_KEYS)) == len(throwlab.INFO_KEYS) == 16
    assert tuple(_native.INFO_LEVELS) == ("full", "minimal")


@pytest.mark.parametrize(
    ("info", "keys"),
    [
        ("full", throwlab.INFO_KEYS),
        ("minimal", ("status", "error_m", "reward_m")),
        (["error_m", "status"], ("status", "error_m")),  # the dict keeps INFO_KEYS's order
        (("release",), ("release",)),
        ([], ()),
    ],
)
def test_info_holds_the_selected_keys_with_the_full_values(info: Any, keys: tuple[str, ...]) -> None:
    full = throwlab.ThrowEnv(goals="random", max_throws=100)
    some = throwlab.ThrowEnv(goals="random", max_throws=100, info=info)
    assert some.info_keys == keys
    assert full.info_keys == throwlab.INFO_KEYS
    full.reset(seed=5)
    some.reset(seed=5)
    for a in (ACTION, np.array([1.0, 1.0, -1.0]), np.zeros(3, dtype=np.float32)):
        o1, r1, te1, tr1, i1 = full.step(a)
        o2, r2, te2, tr2, i2 = some.step(a)
        # Same throw: only the info's keys differ.
        assert np.array_equal(o1, o2) and r1 == r2 and te1 == te2 and tr1 == tr2
        assert type(i2) is dict and tuple(i2) == keys
        assert i2 == {k: i1[k] for k in keys}
        assert tuple(i1) == throwlab.INFO_KEYS


@pytest.mark.parametrize(
    ("bad", "named"),
    [
        ("fool", "'fool'|\"fool\""),
        ("Full", "Full"),
        (["status", "apex"], "apex"),
        (["status", "status"], "twice"),
        ([1], "1"),
        (3, "int 3"),
        ({"status"}, "set"),
    ],
)
def test_a_bad_info_option_raises_invalid_config_error_naming_it(bad: Any, named: str) -> None:
    with pytest.raises(throwlab.InvalidConfigError, match=named) as e:
        throwlab.ThrowEnv(info=bad)
    assert isinstance(e.value, throwlab.ThrowlabError)
    assert "info" in str(e.value) and "minimal" in str(e.value)


def test_gym_make_passes_info_and_the_checkers_stay_clean() -> None:
    for info in ("full", "minimal", []):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            env = gym.make("throwlab/ThrowPaper-v0", info=info)
            gym_check_env(env.unwrapped)
            env.reset(seed=0)
            for _ in range(3):
                env.step(env.action_space.sample())
            env.close()


@pytest.mark.parametrize("vector", [gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv])
def test_vector_envs_merge_minimal_infos(vector: Any) -> None:
    venv = vector([lambda: throwlab.ThrowEnv(goals="random", info="minimal") for _ in range(2)])
    try:
        venv.reset(seed=0)
        _, _, _, _, info = venv.step(np.stack([ACTION, -ACTION]))
        assert set(info) == {"status", "error_m", "reward_m"} | {
            f"_{k}" for k in ("status", "error_m", "reward_m")
        }
        assert info["reward_m"].shape == (2,)
    finally:
        venv.close()


def test_a_kept_info_never_changes_and_can_be_written() -> None:
    env = throwlab.ThrowEnv(goals="random", max_throws=100)
    env.reset(seed=1)
    info = env.step(ACTION)[4]
    kept = copy.deepcopy(info)
    info2 = env.step(-ACTION)[4]
    assert info2 is not info and info2["release"] is not info["release"]
    # What stable-baselines3 does: write into the infos it got.
    info2["terminal_observation"] = 0
    info2["release"]["time"] = -1.0
    env.step(ACTION)
    assert info == kept
    assert "terminal_observation" not in env.step(ACTION)[4]


def test_copies_keep_the_info_selection() -> None:
    env = throwlab.ThrowEnv(info=["status"])
    env.reset(seed=0)
    for clone in (copy.copy(env), copy.deepcopy(env)):
        assert clone.info_keys == ("status",)
        assert tuple(clone.step(ACTION)[4]) == ("status",)


def test_step_is_one_native_call_refused_while_the_use_lock_is_held() -> None:
    env = throwlab.ThrowEnv()
    env.reset(seed=0)
    errors: list[BaseException] = []

    def second() -> None:
        for call in (lambda: env.step(ACTION), lambda: env.step_command(-2400.0, 184.0, -0.1)):
            try:
                call()
            except BaseException as e:  # noqa: BLE001
                errors.append(e)

    with env._use_lock:
        assert env._use_lock.locked()
        throws = env.throws
        t = threading.Thread(target=second)
        t.start()
        t.join(10)
        assert env.throws == throws  # nothing stepped
    assert [type(e) for e in errors] == [throwlab.ConcurrentUseError] * 2
    assert all("two threads" in str(e) for e in errors)
    assert not env._use_lock.locked()
    env.step(ACTION)
    # A Python-level method refuses while the use lock is held, too.
    with env._use_lock, pytest.raises(throwlab.ConcurrentUseError, match="reset"):
        env.reset()
