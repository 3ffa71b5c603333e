"""ThrowEnv.step reads float32/float64 vectors from their buffer and converts anything else
in Rust (``_native.as_action``): every path gives the same throw, no Python code of
throwlab runs; the info dict keeps its keys and order."""
from __future__ import annotations

import numpy as np

import throwlab

KEYS = [
    "status", "goal", "measured_apex", "error", "true_apex", "release", "friction",
    "object_center_radius", "wind", "max_tracking_error", "saturated_ticks",
    "outside_actuator_region", "camera_frames", "command", "error_m", "reward_m",
]  # fmt: skip


def throw(action: object) -> tuple:
    env = throwlab.ThrowEnv(goals="paper")
    env.reset(options={"rust_seed": 5})
    return env.step(action)


def test_every_action_form_gives_the_same_throw() -> None:
    a = [0.25, -0.125, 0.5]  # exact in float16 and float32
    ref = throw(np.array(a, dtype=np.float64))
    strided = np.zeros(6)
    strided[::2] = a
    for form in (
        np.array(a, dtype=np.float32),
        a,
        tuple(a),
        strided[::2],  # not contiguous
        np.array(a, dtype=np.float16),
        np.array(a, dtype=">f8"),  # big-endian
    ):
        out = throw(form)
        np.testing.assert_array_equal(out[0], ref[0])
        assert out[1:] == ref[1:]
    assert list(ref[4]) == KEYS
    assert list(ref[4]["release"]) in (
        [],
        ["time", "angle", "angular_velocity", "angular_acceleration", "position", "velocity"],
    )


def test_infos_are_fresh_dicts() -> None:
    env = throwlab.ThrowEnv(goals="paper")
    env.reset(options={"rust_seed": 5})
    a = np.zeros(3, dtype=np.float32)
    i1 = env.step(a)[4]
    i1["status"] = "mine"
    i1["release"]["extra"] = 1
    i2 = env.step(a)[4]
    assert i2["status"] != "mine" and "extra" not in i2["release"]


def test_bench_steps_times_the_rust_throw() -> None:
    env = throwlab.ThrowEnv(goals="random", max_throws=3)
    env.reset(seed=0)
    s = env._env.bench_steps((0.0, 0.0, 0.0), 32)
    assert 0.0 < s < 0.1


def test_int_forms_give_the_same_throw_as_their_floats() -> None:
    ref = throw(np.array([1.0, 0.0, -1.0]))
    for form in (
        [1, 0, -1],
        np.array([1, 0, -1], dtype=np.int8),
        np.array([1, 0, -1], dtype=np.int64),
        np.array([1, 0, -1], dtype=">i2"),  # big-endian: through numpy's astype
    ):
        out = throw(form)
        np.testing.assert_array_equal(out[0], ref[0])
        assert out[1:] == ref[1:]
    np.testing.assert_array_equal(
        throw(np.array([1, 0, 1], dtype=np.uint16))[0], throw(np.array([1.0, 0.0, 1.0]))[0]
    )


def test_the_native_step_calls_no_python_of_throwlab(monkeypatch) -> None:
    # Every form that is not a plain float vector is converted in Rust: with the Python
    # helper gone, step and command_of still take a list, a tuple, an int array.
    import throwlab.env

    def gone(*_: object) -> None:
        raise AssertionError("throwlab.env.as_action was called")

    monkeypatch.setattr(throwlab.env, "as_action", gone)
    env = throwlab.ThrowEnv(goals="paper")
    env.reset(options={"rust_seed": 5})
    for form in ([0.25, -0.125, 0.5], (0, 0, 0), np.zeros(3, dtype=np.int64), np.zeros(6)[::2]):
        env.step(form)
        env.command_of(form)


def test_as_action_returns_float64_of_the_shape_and_names_what_is_wrong() -> None:
    import pytest

    from throwlab.env import as_action

    a = np.zeros((2, 3))
    assert as_action(a, (2, 3)) is a  # already float64 and C-contiguous: not copied
    out = as_action([[1, 2, 3], [4, 5, 6]], (2, 3))
    assert out.dtype == np.float64 and out.flags.c_contiguous and out.tolist() == [[1, 2, 3], [4, 5, 6]]
    f = np.asfortranarray(np.arange(6.0).reshape(2, 3))
    np.testing.assert_array_equal(as_action(f, (2, 3)), f)
    assert as_action(f, (2, 3)).flags.c_contiguous
    np.testing.assert_array_equal(as_action(np.arange(3, dtype=">i4"), (3,)), [0, 1, 2])
    for bad, message in (
        (np.zeros(3, dtype=bool), "got dtype bool"),
        ([True, False, True], "got dtype bool"),
        (np.zeros((3, 1)), r"shape \(3,\), got \(3, 1\)"),
        (np.float64(0.0), r"shape \(3,\), got \(\)"),
        (np.ma.masked_array(np.zeros(3), mask=[0, 0, 1]), r"action\[2\] is masked"),
        ([[0.0, 1.0], [0.0]], "not an array of numbers"),
    ):
        with pytest.raises(throwlab.InvalidActionError, match=message):
            as_action(bad, (3,))


def test_an_instances_step_is_the_native_method_and_copies_and_subclasses_keep_theirs() -> None:
    import copy

    a = np.array([0.25, -0.125, 0.5], dtype=np.float32)
    env = throwlab.ThrowEnv(goals="paper")
    # One call into Rust, no Python frame (issue 28): the bound native method itself.
    assert env.step.__self__ is env._env
    env.reset(options={"rust_seed": 5})
    twin = copy.deepcopy(env)
    assert twin.step.__self__ is twin._env and twin.step.__self__ is not env._env
    # The class's step (the forwarding method) and the instance's give the same throw, and
    # stepping the copy leaves the original's stream alone.
    via_class = throwlab.ThrowEnv.step(twin, a)
    via_instance = env.step(a)
    np.testing.assert_array_equal(via_class[0], via_instance[0])
    assert via_class[1:] == via_instance[1:]
    assert copy.copy(env).step.__self__ is not env._env

    calls = []

    class Logged(throwlab.ThrowEnv):
        def step(self, action):  # type: ignore[override]
            calls.append(action)
            return super().step(action)

    logged = Logged(goals="paper")
    assert "step" not in vars(logged)  # the override is kept
    logged.reset(options={"rust_seed": 5})
    out = logged.step(a)
    assert len(calls) == 1 and out[1:] == via_instance[1:]
    assert "step" not in vars(copy.deepcopy(logged))
