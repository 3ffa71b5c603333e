"""A trained SB3 policy as a Python learner (``throwlab.sb3_policy``, issue 25 item 4): the
learner shows the policy exactly the env's observation and throws exactly the env's
command for the policy's action (bit for bit: the same float32 observation, the same
native action-box mapping), so the Rust runner's paper episode equals ``sb3_compare.py``'s
own evaluation; spaces that do not match are typed errors; the policies go on the
leaderboard beside the Rust learners. Training budgets are tiny: these guard the
plumbing, not learning."""

from __future__ import annotations

import importlib.util
import json
import math
import pathlib
import subprocess
import sys
from types import ModuleType
from typing import Any

import numpy as np
import pytest

import throwlab
from conftest import optional

optional("torch")
optional("stable_baselines3")
optional("yaml")

from stable_baselines3 import PPO, SAC, HerReplayBuffer  # noqa: E402

from throwlab.goal_env import GoalReward  # noqa: E402
from throwlab.sb3 import ThrowVecEnv  # noqa: E402
from throwlab.sb3_goal import ThrowGoalVecEnv  # noqa: E402
from throwlab.sb3_policy import PolicySpaceError, SB3PolicyLearner  # noqa: E402

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(EXAMPLES))
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def ppo() -> Any:
    # trained a little so that its actions depend on every observation component
    model = PPO("MlpPolicy", ThrowVecEnv(8, goals="random", max_throws=4), n_steps=16,
                batch_size=64, gamma=0.0, seed=3, device="cpu")
    return model.learn(256)


@pytest.fixture(scope="module")
def sac_her() -> Any:
    venv = ThrowGoalVecEnv(4, goals="random", max_throws=4)
    model = SAC("MultiInputPolicy", venv, gamma=0.0, learning_starts=32, batch_size=32,
                replay_buffer_class=HerReplayBuffer,
                replay_buffer_kwargs={"goal_selection_strategy": "future", "n_sampled_goal": 2},
                policy_kwargs={"net_arch": [16, 16]}, seed=3, device="cpu")
    return model.learn(96)


def test_defaults_are_read_from_the_training_env(ppo: Any, sac_her: Any) -> None:
    flat = SB3PolicyLearner(ppo)
    assert flat.name == "sb3-ppo" and flat.learner_class == "rl"
    assert flat.training_throws == ppo.num_timesteps > 0
    assert flat.env_config["max_throws"] == 4 and not flat.zero_shot
    assert not flat.goal_conditioned
    goal = SB3PolicyLearner(sac_her, name="sb3-sac-her")
    assert goal.goal_conditioned and goal.training_throws == sac_her.num_timesteps
    assert SB3PolicyLearner(ppo, env_options={"max_throws": 1}).zero_shot


@pytest.mark.parametrize("zero_shot", [True, False])
def test_command_is_the_envs_for_random_goals_and_observations(
    ppo: Any, sac_her: Any, zero_shot: bool
) -> None:
    """For random goals (G grown by 2 cm) and random runner observations, the learner's
    command is bit for bit what the env throws for the policy's action on the observation
    the learner built, and that observation is the env's layout of the runner's."""
    rng = np.random.default_rng(7)
    for model in (ppo, sac_her):
        learner = SB3PolicyLearner(model, zero_shot=zero_shot)
        learner.reset(0)
        g_reward = GoalReward(learner.env_config)
        for _ in range(40):
            goal = (float(rng.uniform(0.08, 0.27)), float(rng.uniform(0.28, 0.38)))
            env = throwlab.ThrowEnv(goals="fixed", goal=goal, max_throws=4)
            first, _ = env.reset(seed=int(rng.integers(1 << 30)))
            runner = np.concatenate([
                first[:2].astype(np.float64),  # Rust's scaled goal (its f32 is the env's)
                rng.uniform(-20, 20, 2), rng.uniform(-1, 1, 3), [rng.integers(0, 4) / 4],
            ])
            want = runner.astype(np.float32)
            if zero_shot:
                want[2:] = first[2:]
            obs = learner.policy_observation(goal, runner)
            if learner.goal_conditioned:
                assert np.array_equal(obs["observation"], want[2:])
                assert np.array_equal(obs["desired_goal"], g_reward.to_goal(np.array(goal)))
                assert np.all(obs["achieved_goal"] == throwlab.NO_MEASUREMENT_GOAL)
            else:
                assert obs.dtype == np.float32 and np.array_equal(obs, want)
            action, _ = model.predict(obs, deterministic=True)
            command = learner.propose(goal, runner, 0)
            assert command == env.command_of(action)
            # and the env throws that command for that action (float32, as SB3 gives it)
            _, _, _, _, info = env.step(action)
            assert tuple(info["command"]) == command


def replay(learner: SB3PolicyLearner, model: Any, zero_shot: bool, seed: int) -> None:
    """The runner's paper episode of ``learner`` equals, throw by throw, an env episode of
    the same seed where the policy sees the env's own observation (the first throw's view
    when ``zero_shot``): same observation, same command, same measured apex."""
    seen: list[tuple[Any, Any, Any]] = []

    class Recorder:
        name = learner.name
        learner_class = "rl"

        def reset(self, s: int) -> None:
            learner.reset(s)

        def propose(self, goal: Any, observation: Any, i: int) -> Any:
            command = learner.propose(goal, observation, i)
            seen.append((goal, observation.copy(), command))
            return command

        def learn(self, *args: Any) -> None:
            learner.learn(*args)

    [episode] = throwlab.run_scenario(Recorder(), "paper", "paper", [seed])
    goal_form = learner.goal_conditioned
    env: Any = (throwlab.ThrowGoalEnv if goal_form else throwlab.ThrowEnv)(
        goals="paper", max_throws=32
    )
    obs, _ = env.reset(options={"rust_seed": seed})
    first = {k: v.copy() for k, v in obs.items()} if goal_form else obs.copy()
    for (goal, runner_obs, command), record in zip(seen, episode["throws"]):
        flat = env._env._env.observation() if goal_form else obs
        # the runner's observation is the env's (its float32 cast), goal included
        assert np.array_equal(runner_obs.astype(np.float32), flat)
        if zero_shot:
            obs = (
                {"observation": first["observation"], "achieved_goal": first["achieved_goal"],
                 "desired_goal": obs["desired_goal"]}
                if goal_form else np.concatenate([obs[:2], first[2:]])
            )
        action, _ = model.predict(obs, deterministic=True)
        obs, _, _, _, info = env.step(action)
        assert tuple(info["command"]) == command
        assert record["error_norm"] == info["error_m"]


@pytest.mark.parametrize("zero_shot", [True, False])
def test_runner_episode_is_the_env_episode(ppo: Any, sac_her: Any, zero_shot: bool) -> None:
    for model in (ppo, sac_her):
        replay(SB3PolicyLearner(model, zero_shot=zero_shot), model, zero_shot, 10_003)


def test_paper_errors_equal_sb3_compare_evaluation(ppo: Any, sac_her: Any) -> None:
    compare = load("sb3_compare")
    for model in (ppo, sac_her):
        for zero_shot in (True, False):
            learner = SB3PolicyLearner(model, zero_shot=zero_shot)
            for seed in (0, 1):
                errors, _ = compare.evaluate(model, "paper", seed, zero_shot)
                [episode] = throwlab.run_scenario(
                    learner, "paper", "paper", [compare.EVAL_SEED_OFFSET + seed]
                )
                # sb3_compare's errors are math.hypot of the env's e = goal − apex (Rust's
                # f64::hypot may differ in the last bit): the same arithmetic on the records
                ours = [
                    None if t["measured_apex"] is None else 1000.0 * math.hypot(
                        t["goal"][0] - t["measured_apex"][0], t["goal"][1] - t["measured_apex"][1]
                    )
                    for t in episode["throws"]
                ]
                assert ours == errors
                rust = [None if t["error_norm"] is None else 1000.0 * t["error_norm"]
                        for t in episode["throws"]]
                assert rust == pytest.approx(errors, rel=1e-15, abs=0)


def test_spaces_that_do_not_match_are_typed_errors(ppo: Any, sac_her: Any) -> None:
    raw = PPO("MlpPolicy", ThrowVecEnv(2, goals="random", observation="raw"), n_steps=8,
              batch_size=16, device="cpu")
    with pytest.raises(PolicySpaceError, match="observation_space"):
        SB3PolicyLearner(raw, env_options={})
    SB3PolicyLearner(raw)  # its own env's options: raw, accepted
    with pytest.raises(throwlab.InvalidConfigError, match="observation_space"):
        SB3PolicyLearner(sac_her, env_options={"observation": "raw"})

    class Wrong:
        observation_space = ppo.action_space
        action_space = ppo.action_space

        def predict(self, obs: Any, deterministic: bool = True) -> Any:
            raise AssertionError("never called")

    with pytest.raises(PolicySpaceError, match=r"models\[1\].*observation_space"):
        SB3PolicyLearner([ppo, Wrong()])
    with pytest.raises(throwlab.InvalidConfigError, match="env_options"):
        SB3PolicyLearner(ppo, env_options={"preset": "windy"})
    with pytest.raises(throwlab.InvalidConfigError, match="at least one"):
        SB3PolicyLearner([])
    with pytest.raises(throwlab.InvalidConfigError, match="predict"):
        SB3PolicyLearner(object())


def test_raw_policy_sees_raw_goal_and_error() -> None:
    model = PPO("MlpPolicy", ThrowVecEnv(2, goals="random", observation="raw", max_throws=4),
                n_steps=8, batch_size=16, device="cpu", seed=1)
    learner = SB3PolicyLearner(model)
    assert not learner.scaled and not learner.zero_shot
    replay_raw = throwlab.ThrowEnv(goals="paper", max_throws=32, observation="raw")
    obs, _ = replay_raw.reset(options={"rust_seed": 5})
    learner.reset(5)
    [episode] = throwlab.run_scenario(learner, "paper", "paper", [5])
    learner.reset(5)
    for record in episode["throws"]:
        goal = tuple(record["goal"])
        scaled = throwlab.ThrowEnv(goals="fixed", goal=goal).reset(seed=0)[0]
        runner = np.concatenate([scaled[:2], obs[2:4] / throwlab.GOAL_TOLERANCE, obs[4:]])
        assert np.array_equal(learner.policy_observation(goal, runner), obs)
        command = learner.propose(goal, runner.astype(np.float64), 0)
        obs, _, _, _, info = replay_raw.step_command(*command)
        learner.learn(goal, command, info["measured_apex"], 0)
        assert record["error_norm"] == info["error_m"]


def test_policies_on_the_leaderboard(ppo: Any, sac_her: Any, tmp_path: pathlib.Path) -> None:
    second = PPO("MlpPolicy", ThrowVecEnv(8, goals="random", max_throws=4), n_steps=16,
                 batch_size=64, gamma=0.0, seed=4, device="cpu").learn(128)
    learners = [SB3PolicyLearner([ppo, second]), SB3PolicyLearner(sac_her, name="sb3-sac-her")]
    board = throwlab.leaderboard(["model-inverse"], ["paper", "budget"], ["paper"], 2,
                                 python_learners=learners, out=tmp_path)
    data = json.loads((tmp_path / "leaderboard.json").read_text())
    text = json.dumps(data)
    for name in ("sb3-ppo", "sb3-sac-her", "model-inverse"):
        assert name in text
    assert board.episodes == 3 * 2 * 2
    assert (tmp_path / "index.html").exists() and (tmp_path / "leaderboard.md").exists()
    md = (tmp_path / "leaderboard.md").read_text()
    assert "`sb3-ppo` | rl" in md
    assert str(ppo.num_timesteps) in md  # training throws counted (cost table)


def test_compare_board_and_her_recipes_end_to_end(tmp_path: pathlib.Path) -> None:
    """``sb3_compare.py --board`` with tiny training, then ``--load`` of the saved models;
    ``--algo sac-her td3-her`` train the goal recipes (past learning_starts)."""
    board = tmp_path / "board"
    args = [sys.executable, str(EXAMPLES / "sb3_compare.py"), "--algo", "ppo", "td3-her",
            "--timesteps", "1040", "--eval-throws", "8", "--seeds", "0", "--json",
            "--algo-seeds", "td3-her=1",
            "--save", str(tmp_path / "models"), "--board", str(board), "--board-seeds", "2",
            "--board-learners", "model-inverse", "--board-scenarios", "paper", "random-goal"]
    run = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    last = json.loads(run.stdout.strip().splitlines()[-1])
    assert set(last["algos"]) == {"ppo", "td3-her"}
    assert last["algos"]["td3-her"]["eval_throws"] == 8
    md = (board / "leaderboard.md").read_text()
    assert "`sb3-ppo`" in md and "`sb3-td3-her`" in md and "`model-inverse`" in md
    assert (tmp_path / "models" / "sb3-td3-her-seed1.zip").exists()
    assert last["algos"]["td3-her"]["seeds"] == [1]
    loaded = subprocess.run(
        [sys.executable, str(EXAMPLES / "sb3_compare.py"), "--algo", "ppo", "td3-her",
         "--eval-throws", "8", "--seeds", "0", "--algo-seeds", "td3-her=1", "--json",
         "--load", str(tmp_path / "models")],
        capture_output=True, text=True, timeout=300,
    )
    assert loaded.returncode == 0, loaded.stderr[-3000:]
    again = json.loads(loaded.stdout.strip().splitlines()[-1])
    for algo in ("ppo", "td3-her"):
        a, b = last["algos"][algo], again["algos"][algo]
        assert a["median_error_mm"] == b["median_error_mm"]
        assert a["paper_goal_errors_mm"] == b["paper_goal_errors_mm"]
        assert a["training_throws"] == b["training_throws"]


@pytest.mark.parametrize("bad", [["--algo-seeds", "sac=0"], ["--load", ".", "--timesteps", "8"]])
def test_compare_rejects_arguments_that_contradict(bad: list[str]) -> None:
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / "sb3_compare.py"), "--algo", "ppo", *bad],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 2 and bad[0] in run.stderr, run.stderr[-500:]
