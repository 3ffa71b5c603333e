"""The configuration is resolved in Rust: Python parses no TOML, and the observation bounds
come from Rust."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import throwlab
from throwlab import _native


def test_import_needs_no_toml_parser(tmp_path) -> None:
    # A clean Python 3.10 has no tomllib and need not have tomli: block both and build an
    # env from a config file in a fresh interpreter.
    p = tmp_path / "env.toml"
    p.write_text('preset = "ideal"\nmax_throws = 7\n[sim.object]\nmass = 0.07\n')
    script = textwrap.dedent(
        f"""
        import sys
        sys.modules["tomllib"] = None
        sys.modules["tomli"] = None
        import throwlab
        env = throwlab.ThrowEnv(config_file={str(p)!r}, goals="fixed", goal=(0.2, 0.35))
        venv = throwlab.ThrowVectorEnv(2, config_file={str(p)!r})
        assert env.config["max_throws"] == 7 and venv.config["max_throws"] == 7
        assert env.config["sim"]["object"]["mass"] == 0.07
        env.reset(seed=0)
        env.step([0.0, 0.0, 0.0])
        print("ok")
        """
    )
    r = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stdout + r.stderr


CONFIGS = [
    {},
    {"preset": "windy", "goals": "random"},
    {"goals": "fixed", "goal": (1.5, -2.0)},
    {"goals": "cycle", "goal": [(0.1, 0.3), (-1.25, 3.5)]},
    {"goals": {"kind": "sequence", "goals": [[0.1, 0.3], [2.0, -1.5]]}},
    {"goals": {"kind": "switch", "first": [0.1, 0.3], "second": [-3.0, 0.35], "switch_at": 4}},
    {"goals": {"kind": "random", "region": {"x": [-1.5, 0.3], "y": [0.3, 1.25]}}},
    {"preset": "ideal", "config": {"sim": {"object": {"mass": 0.06}}}, "max_throws": 5},
]


@pytest.mark.parametrize("kwargs", CONFIGS)
def test_observation_bounds_from_rust_are_the_spaces(kwargs: dict) -> None:
    env = throwlab.ThrowEnv(**kwargs)
    low, high = _native.observation_bounds(env.config_toml)
    assert low.dtype == np.float32 and high.dtype == np.float32
    assert low.shape == high.shape == (throwlab.OBS_DIM,)
    np.testing.assert_array_equal(low, env.observation_space.low)
    np.testing.assert_array_equal(high, env.observation_space.high)
    venv = throwlab.ThrowVectorEnv(2, **kwargs)
    np.testing.assert_array_equal(low, venv.single_observation_space.low)
    np.testing.assert_array_equal(high, venv.single_observation_space.high)
    # [-1, 1] widened to hold every goal of the schedule; [0, 1] for the episode fraction
    assert (low[:7] <= -1.0).all() and (high[:7] >= 1.0).all()
    assert low[7] == 0.0 and high[7] == 1.0
    assert np.isfinite(low).all() and np.isfinite(high).all()
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        assert obs in env.observation_space
        obs = env.step(np.zeros(3, dtype=np.float32))[0]


def test_observation_bounds_hold_every_goal() -> None:
    goals = [(0.1, 0.3), (-1.25, 3.5)]
    env = throwlab.ThrowEnv(goals="cycle", goal=goals, observation="raw")
    low, high = env.observation_space.low, env.observation_space.high
    assert (low[0], high[0]) == (np.float32(-1.25), np.float32(1.0))
    assert (low[1], high[1]) == (np.float32(-1.0), np.float32(3.5))
    # scaled (the default): the goals as scaled over G, (0.1, 0.3) -> (-1, -1)
    env = throwlab.ThrowEnv(goals="cycle", goal=goals)
    low, high = env.observation_space.low, env.observation_space.high
    (x0, x1), (y0, y1) = throwlab.STANDARD_GOAL_REGION
    far = (2.0 * (-1.25 - x0) / (x1 - x0) - 1.0, 2.0 * (3.5 - y0) / (y1 - y0) - 1.0)
    assert (low[0], high[0]) == (np.float32(far[0]), np.float32(1.0))
    assert (low[1], high[1]) == (np.float32(-1.0), np.float32(far[1]))
    obs, _ = env.reset(seed=0)
    assert obs in env.observation_space
    obs = env.step(np.zeros(3))[0]  # the next goal is the far one
    assert env.goal == goals[1] and obs in env.observation_space
    assert obs[0] == np.float32(far[0]) and obs[1] == np.float32(far[1])


@pytest.mark.parametrize("kwargs", CONFIGS)
def test_config_dict_is_the_resolved_toml(kwargs: dict) -> None:
    # The dict Python reads back as JSON is what the resolved TOML holds (behaviour kept
    # from when Python parsed the TOML itself).
    tomllib = pytest.importorskip("tomllib")  # the standard library from Python 3.11
    env = throwlab.ThrowEnv(**kwargs)
    assert env.config == tomllib.loads(env.config_toml)
    assert json.loads(_native.config_json(env.config_toml)) == env.config


def test_config_json_validates() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="max_throws"):
        _native.config_json("max_throws = 0\n")
    with pytest.raises(throwlab.InvalidConfigError, match="nonsense"):
        _native.observation_bounds("nonsense = 1\n")


def test_unknown_keyword_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="ThrowEnv.*max_throw"):
        throwlab.ThrowEnv(max_throw=3)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="ThrowVectorEnv.*bogus"):
        throwlab.ThrowVectorEnv(2, bogus=1)  # type: ignore[call-arg]
