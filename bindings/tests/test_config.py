"""Keyword arguments and config mappings/files reach every field of the Rust config."""

from __future__ import annotations

import numpy as np

import throwlab


def test_defaults_are_the_paper_setup() -> None:
    env = throwlab.ThrowEnv()
    assert env.config["preset"] == "paper"
    assert env.config["max_throws"] == 32
    assert env.config["goals"]["kind"] == "switch"
    assert env.reset(seed=0)[1]["goal"] == (0.10, 0.30)


def test_keyword_arguments() -> None:
    env = throwlab.ThrowEnv(
        preset="windy",
        goals="fixed",
        goal=(0.2, 0.35),
        max_throws=5,
        terminate_on_success=True,
        success_tolerance=0.01,
    )
    c = env.config
    assert c["preset"] == "windy" and c["sim"]["air"]["wind_std"] == 2.0
    assert c["goals"] == {"kind": "fixed", "goal": [0.2, 0.35]}
    assert c["max_throws"] == 5 and c["terminate_on_success"] is True
    assert c["success_tolerance"] == 0.01


def test_nested_config_and_precedence(tmp_path) -> None:
    p = tmp_path / "env.toml"
    p.write_text('preset = "ideal"\nmax_throws = 9\n[sim.object]\nmass = 0.07\n')
    env = throwlab.ThrowEnv(config_file=p)
    assert env.config["preset"] == "ideal" and env.config["max_throws"] == 9
    assert env.config["sim"]["object"]["mass"] == 0.07
    assert env.config["sim"]["servo"]["perfect_tracking"] is True  # from the ideal preset
    env = throwlab.ThrowEnv(config_file=p, config={"sim": {"object": {"mass": 0.06}}}, max_throws=4)
    assert env.config["sim"]["object"]["mass"] == 0.06
    assert env.config["sim"]["object"]["diameter"] == 0.05
    assert env.config["max_throws"] == 4
    # the resolved TOML round-trips
    q = tmp_path / "resolved.toml"
    q.write_text(env.config_toml)
    assert throwlab.ThrowEnv(config_file=q).config == env.config


def test_config_changes_the_physics() -> None:
    a = throwlab.ThrowEnv(preset="ideal", goals="fixed", goal=(0.12, 0.31))
    b = throwlab.ThrowEnv(
        preset="ideal", goals="fixed", goal=(0.12, 0.31), config={"sim": {"gravity": 9.0}}
    )
    action = np.array(a.normalize_command(-2400.0, 184.0, -0.1))
    a.reset(seed=0)
    b.reset(seed=0)
    ia, ib = a.step(action)[4], b.step(action)[4]
    assert ia["measured_apex"] != ib["measured_apex"]


def test_goal_schedules() -> None:
    env = throwlab.ThrowEnv(goals="cycle", goal=[(0.1, 0.3), (0.2, 0.4)])
    env.reset(seed=0)
    goals = []
    for _ in range(4):
        goals.append(env.goal)
        env.step(np.zeros(3))
    assert goals == [(0.1, 0.3), (0.2, 0.4), (0.1, 0.3), (0.2, 0.4)]
    env = throwlab.ThrowEnv(goals="random")
    (x0, x1), (y0, y1) = throwlab.STANDARD_GOAL_REGION
    seen = {env.reset(seed=s)[1]["goal"] for s in range(10)}
    assert len(seen) == 10
    assert all(x0 <= x <= x1 and y0 <= y <= y1 for x, y in seen)
    env = throwlab.ThrowEnv(goals={"kind": "switch", "first": [0.1, 0.3], "second": [0.2, 0.3], "switch_at": 2})
    env.reset(seed=0)
    env.step(np.zeros(3))
    assert env.goal == (0.2, 0.3)


def test_far_goals_widen_the_observation_bounds() -> None:
    env = throwlab.ThrowEnv(goals="fixed", goal=(1.5, -2.0))
    obs, _ = env.reset(seed=0)
    assert obs in env.observation_space
    assert env.observation_space.high[0] >= 1.5 and env.observation_space.low[1] <= -2.0


def test_terminate_on_success() -> None:
    env = throwlab.ThrowEnv(
        preset="ideal", goals="fixed", goal=(0.2, 0.35), terminate_on_success=True,
        success_tolerance=1.0,  # the largest accepted: 1 m
    )
    env.reset(seed=0)
    action = np.array(env.normalize_command(-2400.0, 184.0, -0.1))
    _, _, terminated, truncated, info = env.step(action)
    assert info["status"] == "measured" and terminated and not truncated


def test_installed_gymnasium_is_inside_the_declared_range() -> None:
    """pyproject.toml declares gymnasium >= 1.2, < 1.5; the two test runs pin its ends
    (requirements-test.txt: 1.4.0, requirements-min.txt: 1.2.2)."""
    import pathlib
    import re

    import gymnasium

    here = pathlib.Path(__file__).resolve().parents[1]
    declared = re.search(r'"gymnasium>=([0-9.]+),<([0-9.]+)"', (here / "pyproject.toml").read_text())
    assert declared is not None, "pyproject.toml must declare gymnasium>=LOW,<HIGH"

    def version(v: str) -> tuple[int, ...]:
        return tuple(int(x) for x in v.split(".")[:2])

    low, high = version(declared.group(1)), version(declared.group(2))
    assert low <= version(gymnasium.__version__) < high
    pins = {
        f: re.search(r"^gymnasium==([0-9.]+)", (here / f).read_text(), re.M)
        for f in ("requirements-test.txt", "requirements-min.txt")
    }
    ends = sorted(version(m.group(1)) for m in pins.values() if m is not None)
    assert ends[0] == low and ends[-1][0] == high[0] and ends[-1][1] == high[1] - 1, ends
