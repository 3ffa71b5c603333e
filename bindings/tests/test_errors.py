"""Bad inputs raise the documented exceptions and leave the environment unchanged."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import throwlab

from conftest import sb3_vec_env


def test_exception_hierarchy() -> None:
    assert issubclass(throwlab.InvalidActionError, throwlab.ThrowlabError)
    assert issubclass(throwlab.InvalidActionError, ValueError)
    assert issubclass(throwlab.InvalidConfigError, throwlab.ThrowlabError)
    assert issubclass(throwlab.InvalidConfigError, ValueError)
    assert issubclass(throwlab.ResetNeededError, throwlab.ThrowlabError)
    assert issubclass(throwlab.ResetNeededError, RuntimeError)
    assert issubclass(throwlab.ThrowlabError, Exception)


BAD_ACTIONS = [
    (np.array([np.nan, 0.0, 0.0]), r"action\[0\].*not finite"),
    (np.array([0.0, np.inf, 0.0]), r"action\[1\].*not finite"),
    (np.array([0.0, 0.0, -np.inf]), r"action\[2\].*not finite"),
    (np.array([1.5, 0.0, 0.0], dtype=np.float32), r"action\[0\].*\[-1, 1\]"),
    (np.array([0.0, 0.0, -1.0001]), r"action\[2\].*\[-1, 1\]"),
    (np.zeros(2), r"shape \(3,\)"),
    (np.zeros(4), r"shape \(3,\)"),
    (np.zeros((1, 3)), r"shape \(3,\)"),
    (np.float32(0.0), r"shape \(3,\)"),
    (np.array(["a", "b", "c"]), "dtype"),
    (np.array([0, 0, 0], dtype=object), "dtype"),
    (np.array([True, False, True]), "dtype"),
    (np.zeros(3, dtype=np.complex128), "dtype"),
    (None, "dtype"),
    ([0.0, "x", 0.0], "dtype"),
    ([[0.0], [0.0, 1.0]], "action"),
]


@pytest.mark.parametrize("action,match", BAD_ACTIONS)
def test_bad_action_raises_and_leaves_env_unchanged(action: object, match: str) -> None:
    env = throwlab.ThrowEnv(goals="random")
    twin = throwlab.ThrowEnv(goals="random")
    env.reset(seed=1)
    twin.reset(seed=1)
    good = np.array([0.1, -0.2, 0.3], dtype=np.float32)
    env.step(good)
    twin.step(good)
    with pytest.raises(throwlab.InvalidActionError, match=match):
        env.step(action)
    assert env.throws == twin.throws == 1
    a = env.step(good)
    b = twin.step(good)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1:] == b[1:]


def test_step_before_reset_and_after_the_end() -> None:
    env = throwlab.ThrowEnv(max_throws=1)
    with pytest.raises(throwlab.ResetNeededError, match="reset"):
        env.step(np.zeros(3))
    env.reset(seed=0)
    assert env.step(np.zeros(3))[3] is True
    with pytest.raises(throwlab.ResetNeededError):
        env.step(np.zeros(3))


def test_bad_raw_commands_name_the_field() -> None:
    env = throwlab.ThrowEnv()
    env.reset(seed=0)
    with pytest.raises(throwlab.InvalidActionError, match="alpha"):
        env.step_command(10.0, 184.0, -0.1)
    with pytest.raises(throwlab.InvalidActionError, match="beta"):
        env.step_command(-2400.0, -1.0, -0.1)
    with pytest.raises(throwlab.InvalidActionError, match="theta_s"):
        env.step_command(-2400.0, 184.0, float("nan"))
    assert env.throws == 0


@pytest.mark.parametrize("factory", ["vector", "sb3"])
def test_bad_batch_actions_raise_and_step_nothing(factory: str) -> None:
    n = 3
    envs: Any
    if factory == "vector":
        envs = throwlab.ThrowVectorEnv(n, goals="random")
        envs.reset(seed=0)
        twin = throwlab.ThrowVectorEnv(n, goals="random")
        twin.reset(seed=0)
        step = lambda e, a: e.step(a)[:2]  # noqa: E731
    else:
        ThrowVecEnv = sb3_vec_env()
        envs = ThrowVecEnv(n, goals="random")
        envs.seed(0)
        envs.reset()
        twin = ThrowVecEnv(n, goals="random")
        twin.seed(0)
        twin.reset()
        step = lambda e, a: e.step(a)[:2]  # noqa: E731
    bad = np.zeros((n, 3))
    bad[2, 1] = np.nan
    for action, match in [
        (bad, r"action\[1\]"),
        (np.full((n, 3), 2.0), r"\[-1, 1\]"),
        (np.zeros((n, 2)), "shape"),
        (np.zeros((n + 1, 3)), "shape"),
        (np.zeros(3 * n), "shape"),
        (np.zeros((n, 3), dtype=object), "dtype"),
        (np.full((n, 3), "x"), "dtype"),
    ]:
        with pytest.raises(throwlab.InvalidActionError, match=match):
            step(envs, action)
    good = np.full((n, 3), 0.25, dtype=np.float32)
    a, b = step(envs, good), step(twin, good)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])


BAD_CONFIGS = [
    (dict(config={"sim": {"object": {"mass": -1.0}}}), "object.mass"),
    (dict(config={"sim": {"object": {"mas": 1.0}}}), "mas"),
    (dict(config={"nonsense": 1}), "nonsense"),
    (dict(config={"sim": {"object": {"mass": "heavy"}}}), "mass"),
    (dict(config={"sim": {"object": {"mass": float("nan")}}}), "finite"),
    (dict(config={"sim": {"object": {"mass": None}}}), "null|None"),
    (dict(config=[1, 2]), "mapping"),
    (dict(preset="stormy"), "stormy"),
    (dict(goals="sideways"), "sideways"),
    (dict(goals="fixed"), "goal"),
    (dict(goals="fixed", goal=(float("nan"), 0.3)), "finite|goal"),
    (dict(goals="fixed", goal="far"), "goal"),
    (dict(goals={"kind": "cycle", "goals": [], "throws_per_goal": 1}), "at least one"),
    (dict(goals={"kind": "teleport"}), "teleport"),
    (dict(max_throws=0), "max_throws"),
    (dict(max_throws=-3), "max_throws|invalid"),
    (dict(success_tolerance=-0.1), "success_tolerance"),
    (dict(config={"action_box": {"beta": [-5.0, 10.0]}}), "action_box.beta"),
    (dict(action_box="narrow"), "action_box"),
    (dict(action_box=[1.0, 2.0]), "action_box"),
    (dict(action_box={"alpha": [-1000.0, -2000.0]}), "action_box.alpha"),
    (dict(config={"action_box": "narrow"}), "action_box"),
    (dict(observation="normalised"), "observation"),
    (dict(observation=3), "observation"),
    (dict(reward="mm"), "reward"),
    (dict(reward_clip=0.0), "reward_clip"),
    (dict(reward_clip=-2.0), "reward_clip"),
    (dict(reward_clip=float("inf")), "reward_clip|finite"),
    (dict(reward_clip="big"), "reward_clip"),
    (dict(config={"reward_clip": 1e7}), "reward_clip"),
    (dict(config_file="/nonexistent/throwlab.toml"), "cannot read"),
    (dict(render_mode="human"), "render_mode"),
]


@pytest.mark.parametrize("kwargs,match", BAD_CONFIGS)
def test_bad_config_raises_invalid_config_error(kwargs: dict, match: str) -> None:
    with pytest.raises(throwlab.InvalidConfigError, match=match):
        throwlab.ThrowEnv(**kwargs)
    if "render_mode" not in kwargs:
        with pytest.raises(throwlab.InvalidConfigError, match=match):
            throwlab.ThrowVectorEnv(2, **kwargs)
        ThrowVecEnv = sb3_vec_env()
        with pytest.raises(throwlab.InvalidConfigError, match=match):
            ThrowVecEnv(2, **kwargs)


def test_bad_toml_file(tmp_path) -> None:
    p = tmp_path / "bad.toml"
    p.write_text("max_throws = [\n")
    with pytest.raises(throwlab.InvalidConfigError, match="does not parse"):
        throwlab.ThrowEnv(config_file=p)


def test_bad_num_envs_and_reset_options() -> None:
    for n in (0, -1, 2.5, True):
        with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
            throwlab.ThrowVectorEnv(n)  # type: ignore[arg-type]
    envs = throwlab.ThrowVectorEnv(2)
    with pytest.raises(throwlab.InvalidConfigError, match="seeds"):
        envs.reset(seed=[1, 2, 3])
    with pytest.raises(throwlab.InvalidConfigError, match="options"):
        envs.reset(options={"bogus": 1})
    with pytest.raises(throwlab.InvalidConfigError, match="options"):
        throwlab.ThrowEnv().reset(options={"bogus": 1})
    with pytest.raises(IndexError):
        envs.report(5)


@pytest.mark.parametrize(
    ("config", "field"),
    [
        ({"sim": {"arm": {"inertia": math.nan}}}, "sim.arm.inertia"),
        ({"goals": {"kind": "fixed", "goal": [0.1, math.inf]}}, r"goals.goal\[1\]"),
        ({"reward_clip": np.float64(math.nan)}, "reward_clip"),
        ({"action_box": {"alpha": np.array([-1e3, math.nan])}}, r"action_box.alpha\[1\]"),
        ({"sim": {"arm": {"inertia": object()}}}, "sim.arm.inertia"),
    ],
)
def test_a_non_finite_python_config_override_names_its_field(config: dict, field: str) -> None:
    with pytest.raises(throwlab.InvalidConfigError, match=f"`{field}`"):
        throwlab.ThrowEnv(config=config)


@pytest.mark.parametrize("row", [0, 2, 3])
def test_a_bad_row_of_a_vector_action_names_its_env_index(row: int) -> None:
    env = throwlab.ThrowVectorEnv(4)
    env.reset(seed=0)
    for bad in (math.nan, 1.5):
        actions = np.zeros((4, 3), dtype=np.float32)
        actions[row, 1] = bad
        with pytest.raises(throwlab.InvalidActionError, match=rf"actions\[{row}\].*environment {row}"):
            env.step(actions)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_masked_action_element_is_refused(dtype: type) -> None:
    env = throwlab.ThrowEnv()
    env.reset(seed=0)
    masked = np.ma.masked_array(np.zeros(3, dtype=dtype), mask=[0, 1, 0])
    with pytest.raises(throwlab.InvalidActionError, match=r"action\[1\] is masked"):
        env.step(masked)
    assert env.throws == 0
    vec = throwlab.ThrowVectorEnv(2)
    vec.reset(seed=0)
    with pytest.raises(throwlab.InvalidActionError, match=r"action\[1, 2\] is masked"):
        vec.step(np.ma.masked_array(np.zeros((2, 3), dtype=dtype), mask=[[0, 0, 0], [0, 0, 1]]))
    # A MaskedArray with nothing masked is its data.
    env.step(np.ma.masked_array(np.zeros(3, dtype=dtype), mask=False))
    assert env.throws == 1
