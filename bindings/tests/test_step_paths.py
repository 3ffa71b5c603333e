"""ThrowEnv.step reads float32/float64 vectors in Rust and sends anything else through
``as_action``: every path gives the same throw; the info dict keeps its keys and order."""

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
