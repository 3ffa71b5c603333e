"""The RL options of issue 13 (action box, observation form, reward form) from Python: the
same defaults and options as the Rust env, reachable from keywords, ``config`` and TOML,
and the values Python sees equal the Rust formulas bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

import throwlab

from conftest import random_actions, sb3_vec_env

RL_BOX = {"alpha": [-4200.0, -1200.0], "beta": [120.0, 18.0 / 0.074], "theta_s": [-1.0, -0.001]}
WIDE_BOX = {"alpha": [-8000.0, -400.0], "beta": [20.0, 400.0], "theta_s": [-1.5, -0.02]}
EPS = throwlab.GOAL_TOLERANCE


def test_names_and_constants_come_from_rust() -> None:
    assert throwlab.ACTION_BOX_NAMES == ["rl", "wide"]
    assert throwlab.OBSERVATION_MODES == ["raw", "scaled"]
    assert throwlab.REWARD_MODES == ["metres", "epsilon"]
    assert throwlab.REWARD_CLIP == 20.0 and EPS == 0.005 == throwlab.EPSILON


def all_envs(**kwargs: object) -> list[object]:
    return [
        throwlab.ThrowEnv(**kwargs),
        throwlab.ThrowVectorEnv(2, **kwargs),
        sb3_vec_env()(2, **kwargs),
    ]


def test_defaults_are_the_rl_ones_in_every_env() -> None:
    for env in all_envs():
        c = env.config  # type: ignore[attr-defined]
        assert c["action_box"] == RL_BOX
        assert c["observation"] == "scaled" and c["reward"] == "epsilon"
        assert c["reward_clip"] == throwlab.REWARD_CLIP
    env = throwlab.ThrowEnv(goals="random")
    space = env.observation_space
    np.testing.assert_array_equal(space.low, [-1, -1, -20, -20, -1, -1, -1, 0])
    np.testing.assert_array_equal(space.high, [1, 1, 20, 20, 1, 1, 1, 1])


def test_the_old_forms_by_name_from_keywords_config_and_toml(tmp_path) -> None:
    old = dict(action_box="wide", observation="raw", reward="metres")
    p = tmp_path / "old.toml"
    p.write_text('action_box = "wide"\nobservation = "raw"\nreward = "metres"\n')
    for env in all_envs(**old) + all_envs(config=old) + all_envs(config_file=p):
        c = env.config  # type: ignore[attr-defined]
        assert c["action_box"] == WIDE_BOX
        assert c["observation"] == "raw" and c["reward"] == "metres"
    env = throwlab.ThrowEnv(goals="random", **old)
    np.testing.assert_array_equal(env.observation_space.low[2:4], [-1, -1])
    # a mapping overrides the ranges it names; keywords win over the file
    env = throwlab.ThrowEnv(config_file=p, action_box={"theta_s": [-0.9, -0.1]}, reward_clip=5)
    assert env.config["action_box"] == {**WIDE_BOX, "theta_s": [-0.9, -0.1]}
    assert env.config["reward_clip"] == 5.0 and env.config["reward"] == "metres"
    env = throwlab.ThrowEnv(action_box={"alpha": [-3000.0, -1000.0]})
    assert env.config["action_box"] == {**RL_BOX, "alpha": [-3000.0, -1000.0]}
    # the resolved TOML round-trips
    q = tmp_path / "resolved.toml"
    q.write_text(env.config_toml)
    assert throwlab.ThrowEnv(config_file=q).config == env.config


def test_normalised_actions_map_onto_the_chosen_box() -> None:
    for name, box in (("rl", RL_BOX), ("wide", WIDE_BOX)):
        env = throwlab.ThrowEnv(action_box=name)
        assert env.command_of(np.array([-1.0, 1.0, -1.0])) == (
            box["alpha"][0],
            box["beta"][1],
            box["theta_s"][0],
        )


def scaled_goal(g: tuple[float, float]) -> list[float]:
    (x0, x1), (y0, y1) = throwlab.STANDARD_GOAL_REGION
    return [2.0 * (g[0] - x0) / (x1 - x0) - 1.0, 2.0 * (g[1] - y0) / (y1 - y0) - 1.0]


def test_observation_and_reward_equal_the_rust_formulas_bit_for_bit() -> None:
    # The same float64 operations as throwlab_env::spaces, then float32 as the env hands
    # the observation out: every component must match exactly.
    for kwargs in ({}, {"reward_clip": 3.0}, {"observation": "raw", "reward": "metres"}):
        env = throwlab.ThrowEnv(goals="random", max_throws=6, **kwargs)
        scaled = env.config["observation"] == "scaled"
        c = env.config["reward_clip"]
        rng = np.random.default_rng(5)
        measured = 0
        for seed in range(3):
            obs, info = env.reset(seed=seed)
            g = info["goal"]
            expect_goal = scaled_goal(g) if scaled else list(g)
            assert obs[:2].tobytes() == np.array(expect_goal, dtype=np.float32).tobytes()
            last_error = np.zeros(2, dtype=np.float32)
            for _ in range(6):
                obs, reward, _, _, info = env.step(random_actions(rng, (3,)))
                e = info["error"]
                if e is None:
                    assert reward == (-c if scaled else -1.0)
                    assert info["reward_m"] == -1.0
                else:
                    measured += 1
                    n = info["error_m"]
                    assert reward == (-min(n / EPS, c) if scaled else -n)
                    assert info["reward_m"] == -n
                    lim = throwlab._native.SCALED_ERROR_CLIP if scaled else 1.0
                    s = EPS if scaled else 1.0
                    last_error = np.array(
                        [min(max(e[0] / s, -lim), lim), min(max(e[1] / s, -lim), lim)],
                        dtype=np.float32,
                    )
                assert obs[2:4].tobytes() == last_error.tobytes()
                assert obs[:2].tobytes() == np.array(expect_goal, dtype=np.float32).tobytes()
                assert obs in env.observation_space
        assert measured >= 4, kwargs


def test_python_and_rust_runners_agree_bit_for_bit() -> None:
    # The Rust runner (run_scenario) and a Python loop over ThrowEnv with the same learner
    # and seed: the same rewards (ε form, the default in both), bit for bit.
    seed = 4
    (episode,) = throwlab.run_scenario("virtual-goal", "paper", "paper", [seed])
    env = throwlab.ThrowEnv(goals="paper", preset="paper")
    obs, _ = env.reset(options={"rust_seed": seed})
    learner = throwlab.Learner("virtual-goal", env=env)
    learner.reset(seed)
    for i, t in enumerate(episode["throws"]):
        goal = env.goal
        obs, reward, _, _, info = env.step_command(*learner.propose(goal, obs, i))
        learner.learn(goal, info["command"], info["measured_apex"], i)
        assert np.float64(reward).tobytes() == np.float64(t["reward"]).tobytes()
        assert t["error_norm"] == info["error_m"]
        if info["error_m"] is not None:
            assert t["reward"] == -min(info["error_m"] / EPS, throwlab.REWARD_CLIP)


def test_vector_envs_report_metres_and_equal_the_single_env() -> None:
    ThrowVecEnv = sb3_vec_env()
    n = 3
    rng = np.random.default_rng(9)
    actions = [random_actions(rng, (n, 3)) for _ in range(5)]
    vec = throwlab.ThrowVectorEnv(n, goals="random", max_throws=4)
    sb3 = ThrowVecEnv(n, goals="random", max_throws=4)
    singles = [throwlab.ThrowEnv(goals="random", max_throws=4) for _ in range(n)]
    vobs, _ = vec.reset(seed=10)
    sb3.seed(10)
    sobs = sb3.reset()
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=10 + i)
        assert o.tobytes() == vobs[i].tobytes() == sobs[i].tobytes()
    for a in actions[:3]:  # within the episode (no autoreset)
        vobs, vrew, _, _, vinfo = vec.step(a)
        sb3.step_async(a)
        sobs, srew, _, sinfos = sb3.step_wait()
        for i, e in enumerate(singles):
            o, r, _, _, info = e.step(a[i])
            assert o.tobytes() == vobs[i].tobytes() == sobs[i].tobytes()
            assert np.float64(r).tobytes() == vrew[i].tobytes()
            assert srew[i] == np.float32(r)
            assert vinfo["reward_m"][i] == info["reward_m"] == sinfos[i]["reward_m"]
            if info["error_m"] is None:
                assert np.isnan(vinfo["error_m"][i]) and sinfos[i]["error_m"] is None
            else:
                assert vinfo["error_m"][i] == info["error_m"] == sinfos[i]["error_m"]


def test_bad_option_leaves_an_existing_env_unchanged() -> None:
    env = throwlab.ThrowEnv(goals="random")
    obs, _ = env.reset(seed=1)
    with pytest.raises(throwlab.InvalidConfigError, match="reward_clip"):
        throwlab.ThrowEnv(goals="random", reward_clip=-1.0)
    with pytest.raises(throwlab.InvalidConfigError, match="observation"):
        throwlab.ThrowEnv(goals="random", observation="mm")
    twin = throwlab.ThrowEnv(goals="random")
    assert twin.reset(seed=1)[0].tobytes() == obs.tobytes()
    a = np.array([0.1, 0.2, -0.3], dtype=np.float32)
    assert env.step(a)[0].tobytes() == twin.step(a)[0].tobytes()
