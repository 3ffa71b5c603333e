"""The Rust learners from Python: stepped by hand against ThrowEnv, and run_scenario."""

from __future__ import annotations

import math

import numpy as np
import pytest

import throwlab

SEED = 3


def step_by_hand(
    name: str, seed: int, *, normalized: bool = False
) -> tuple[list[tuple[float, float, float]], list[float | None], list[str]]:
    """One paper episode of learner `name` driven from Python: commands, ‖e‖, statuses."""
    env = throwlab.ThrowEnv(goals="paper", preset="paper")
    obs, _ = env.reset(options={"rust_seed": seed})
    learner = throwlab.Learner(name, env=env)
    learner.reset(seed)
    commands, errors, statuses = [], [], []
    done, i = False, 0
    while not done:
        goal = env.goal
        if normalized:
            action = learner.propose_normalized(goal, obs, i)
            assert env.action_space.contains(action)
            obs, reward, terminated, truncated, info = env.step(action)
        else:
            command = learner.propose(goal, obs, i)
            assert command.dtype == np.float64 and command.shape == (3,)
            obs, reward, terminated, truncated, info = env.step_command(*command)
            assert info["command"] == tuple(command)
        learner.learn(goal, info["command"], info["measured_apex"], i)
        commands.append(info["command"])
        e = info["error"]
        # ‖e‖ as Rust computes it (f64::hypot; Python's math.hypot may differ in the last bit)
        errors.append(info["error_m"])
        if e is not None:
            assert math.isclose(info["error_m"], math.hypot(*e), rel_tol=1e-12)
            assert info["reward_m"] == -info["error_m"]
            # the default ε reward, bit for bit
            assert reward == -min(info["error_m"] / throwlab.GOAL_TOLERANCE, throwlab.REWARD_CLIP)
        statuses.append(info["status"])
        done = terminated or truncated
        i += 1
    return commands, errors, statuses


def test_learner_names_come_from_the_registry() -> None:
    names = throwlab.learner_names()
    assert {"virtual-goal", "virtual-goal-nolimits", "model-inverse"} <= set(names)
    assert len(names) == len(set(names))
    assert throwlab.scenario_names() == [
        "paper",
        "random-goal",
        "juggle",
        "storage",
        "budget",
        "generalize",
    ]
    for name in names:
        assert throwlab.Learner(name).name == name


def test_step_by_hand_equals_run_scenario_exactly() -> None:
    commands, errors, statuses = step_by_hand("virtual-goal", SEED)
    (episode,) = throwlab.run_scenario("virtual-goal", "paper", "paper", [SEED])
    assert episode["seed"] == SEED and episode["learner"] == "virtual-goal"
    throws = episode["throws"]
    assert len(throws) == len(commands) == 32
    for t, c, e, s in zip(throws, commands, errors, statuses):
        rc = t["command"]
        assert (rc["alpha"], rc["beta"], rc["theta_s"]) == c
        assert t["error_norm"] == e
        assert t["status"] == s


@pytest.mark.parametrize("seed", range(6))
def test_virtual_goal_reaches_5_mm_within_12_throws_on_the_first_goal(seed: int) -> None:
    _, errors, _ = step_by_hand("virtual-goal", seed)
    first_goal = errors[:12]
    assert any(e is not None and e < 0.005 for e in first_goal), first_goal


def test_propose_normalized_is_the_clipped_env_action() -> None:
    env = throwlab.ThrowEnv(goals="paper")
    obs, _ = env.reset(options={"rust_seed": 0})
    learner = throwlab.Learner("virtual-goal", env=env)
    learner.reset(0)
    raw = learner.propose(env.goal, obs, 0)
    learner.reset(0)
    a = learner.propose_normalized(env.goal, obs, 0)
    assert a.dtype == np.float32 and a.shape == (3,)
    expected = np.clip(env.normalize_command(*raw), -1.0, 1.0).astype(np.float32)
    np.testing.assert_array_equal(a, expected)
    assert learner.action_box == (
        tuple(env.config["action_box"]["alpha"]),
        tuple(env.config["action_box"]["beta"]),
        tuple(env.config["action_box"]["theta_s"]),
    )
    # the whole episode through the normalised mapping still learns the goal
    _, errors, _ = step_by_hand("virtual-goal", SEED, normalized=True)
    assert min(e for e in errors[:17] if e is not None) < 0.01


def test_learner_defaults_and_state() -> None:
    learner = throwlab.Learner("model-inverse")
    assert repr(learner) == "throwlab.Learner('model-inverse')"
    assert learner.learned == 0 and learner.training_throws == 0
    c = learner.propose((0.1, 0.3))  # zeros as observation, throw_index = learned
    assert c[0] < 0 < c[1] and -math.pi / 2 < c[2] < 0
    learner.learn((0.1, 0.3), c, None)
    learner.learn((0.1, 0.3), c, (0.09, 0.29))
    assert learner.learned == 2
    u = learner.trajectory_parameter
    assert u is None or len(u) == 4
    learner.reset(1)
    assert learner.learned == 0


def test_run_scenario_records_and_metrics() -> None:
    episodes = throwlab.run_scenario("model-inverse", "juggle", "ideal", seeds=[0, 1])
    assert [e["seed"] for e in episodes] == [0, 1]
    for ep in episodes:
        assert ep["scenario"] == "juggle" and ep["preset"] == "ideal"
        assert len(ep["throws"]) == 32
        t = ep["throws"][0]
        assert t["throw"] == 1 and t["segment"] == "learn-a"
        assert isinstance(t["goal"], list) and isinstance(t["command"], dict)
        assert isinstance(t["status"], str) and isinstance(t["violation"], bool)
        assert [m["segment"] for m in ep["metrics"]] == ["learn-a", "learn-b", "alternate"]
        assert sum(m["throws"] for m in ep["metrics"]) == 32
    # deterministic, and seeds are independent of each other
    again = throwlab.run_scenario("model-inverse", "juggle", "ideal", seeds=[1])
    strip = lambda ep: [{k: v for k, v in t.items() if k != "update_micros"} for t in ep["throws"]]
    assert strip(again[0]) == strip(episodes[1])


def test_a_baseline_runs() -> None:
    baselines = [n for n in throwlab.learner_names() if not n.startswith(("virtual", "model"))]
    if not baselines:
        pytest.skip("no baselines in the registry")
    (ep,) = throwlab.run_scenario(baselines[0], "paper", "paper", [0])
    assert len(ep["throws"]) == 32


def test_unknown_names_raise_and_name_the_allowed_ones() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="virtual-goal"):
        throwlab.Learner("no-such-learner")
    with pytest.raises(throwlab.InvalidConfigError, match="virtual-goal"):
        throwlab.run_scenario("no-such-learner")
    with pytest.raises(throwlab.InvalidConfigError, match="random-goal"):
        throwlab.run_scenario("virtual-goal", "no-such-scenario")
    with pytest.raises(throwlab.InvalidConfigError, match="windy"):
        throwlab.run_scenario("virtual-goal", "paper", "no-such-preset")
    with pytest.raises(throwlab.InvalidConfigError, match="seeds"):
        throwlab.run_scenario("virtual-goal", seeds=[-1])
    with pytest.raises(throwlab.InvalidActionError, match="observation"):
        throwlab.Learner("virtual-goal").propose((0.1, 0.3), np.zeros(5))


def test_rust_seed_option() -> None:
    env = throwlab.ThrowEnv(goals="random")
    a, _ = env.reset(options={"rust_seed": 2**64 - 1})
    b, _ = env.reset(options={"rust_seed": 2**64 - 1})
    np.testing.assert_array_equal(a, b)
    for bad in (-1, 2**64, 1.5, True, "1"):
        with pytest.raises(throwlab.InvalidConfigError, match="rust_seed"):
            env.reset(options={"rust_seed": bad})
