"""Hindsight experience replay works on the goal-conditioned form (issue 25, part 4): SB3's
SAC with its unmodified ``HerReplayBuffer`` on ``ThrowGoalVecEnv`` (the first recipe of
``bindings/hyperparams/sac_her.yml``, before its studies: sac.yml's SAC, 16 gradient steps
per 8 throws, 'future' relabelling, one throw per episode), trained briefly on random goals
in G, throws clearly better than the model alone.

The model-alone floor is ~54 mm over G (the ``model-inverse`` learner: 54.1 mm median on
the random-goal scenario; ``test_rl_learns.py``'s ``MODEL_FLOOR``). The budget here is
small, to fit a minute: 2,000 throws (1,500 learned from, 16 gradient steps per 8 throws)
on a smaller net (128 × 128) and batch (256) than the recipe's. Measured (2-core reference
machine, training seed 0, 256 goals of seed 10000): median 9.6 mm, p90 15.0 mm, no misses,
21 s of training. A relabelling that gave wrong rewards (``compute_reward`` disagreeing
with the step's reward, goals in the wrong units) keeps the median near or above the
floor. The other tests here check the recipe file and ``RegionHerReplayBuffer`` without
training.
"""

from __future__ import annotations

import importlib.util
import pathlib
import time
from types import ModuleType

import numpy as np
import pytest

import throwlab
from conftest import optional

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"

#: The model-alone floor over G, m (model-inverse, random-goal scenario: 54.1 mm).
MODEL_FLOOR = 0.054
#: What "clearly below the floor" means here, m (measured 9.6 mm: see the module doc).
THRESHOLD = 0.025
TRAINING_THROWS = 2_000
TRAINING_SEED = 0
EVAL_SEED = 10_000  # disjoint from the training env seeds (0..8)
EVAL_GOALS = 256


def test_sac_with_her_learns_below_the_model_floor() -> None:
    sb3 = optional("stable_baselines3")
    torch = optional("torch")
    from throwlab.sb3_goal import ThrowGoalVecEnv

    torch.set_num_threads(1)
    venv = ThrowGoalVecEnv(8, goals="random", max_throws=1)
    venv.seed(TRAINING_SEED)
    model = sb3.SAC(
        "MultiInputPolicy",
        venv,
        gamma=0.0,
        learning_rate=lambda progress: 1.07e-3 * progress,
        batch_size=256,
        buffer_size=TRAINING_THROWS,
        learning_starts=500,
        train_freq=1,
        gradient_steps=16,
        tau=0.01,
        target_entropy=-12.0,
        policy_kwargs={"net_arch": [128, 128]},
        replay_buffer_class=sb3.HerReplayBuffer,
        replay_buffer_kwargs={"goal_selection_strategy": "future", "n_sampled_goal": 4},
        seed=TRAINING_SEED,
        device="cpu",
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=TRAINING_THROWS)
    wall = time.perf_counter() - t0

    evaluation = throwlab.ThrowGoalVectorEnv(EVAL_GOALS, goals="random", max_throws=1)
    obs, _ = evaluation.reset(seed=EVAL_SEED)
    action, _ = model.predict(obs, deterministic=True)
    _, _, _, _, info = evaluation.step(action)
    errors = np.where(info["measured"], info["error_m"], np.inf)
    median = float(np.median(errors))
    print(
        f"SAC+HER {TRAINING_THROWS} throws in {wall:.0f} s: median {1000 * median:.1f} mm, "
        f"p90 {1000 * np.percentile(errors, 90):.1f} mm, misses {np.mean(~np.isfinite(errors)):.3f}"
    )
    assert median < THRESHOLD < MODEL_FLOOR, f"median {1000 * median:.1f} mm"
    assert np.mean(np.isfinite(errors)) > 0.95


def her_compare() -> ModuleType:
    for module in ("torch", "stable_baselines3", "yaml"):
        optional(module)
    spec = importlib.util.spec_from_file_location("her_compare", EXAMPLES / "her_compare.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("her, region", [("future", "all"), ("episode", "G"), ("none", "all")])
def test_the_sac_her_recipe_builds_its_model(her: str, region: str) -> None:
    compare = her_compare()
    recipe = compare.load_recipe()
    assert recipe["gamma"] == 0.0 and recipe["max_throws"] == 1
    # the full-budget study's choice: 24 gradient steps per 8 throws, 'future', 2 goals
    assert recipe["gradient_steps"] == 24 and recipe["n_envs"] == 8
    assert recipe["replay_buffer_class"] == "HerReplayBuffer"
    model, budget = compare.make_model(recipe, seed=3, her=her, region=region)
    assert budget == 10_000 and model.gradient_steps == 24
    buffer = type(model.replay_buffer).__name__
    if her == "none":
        assert buffer == "DictReplayBuffer"
    else:
        assert buffer == ("RegionHerReplayBuffer" if region == "G" else "HerReplayBuffer")
        assert model.replay_buffer.goal_selection_strategy.name == her.upper()
        assert model.replay_buffer.n_sampled_goal == 2  # the study's choice
    model.learn(16)  # two steps of 8 envs: the plumbing runs
    result = compare.evaluate(model, 8)
    assert result["eval_throws"] == 8 and len(result["errors_mm"]) == 8


def test_region_her_relabels_only_with_goals_in_g() -> None:
    sb3 = optional("stable_baselines3")
    from throwlab.her import RegionHerReplayBuffer
    from throwlab.sb3_goal import ThrowGoalVecEnv

    venv = ThrowGoalVecEnv(8, goals="random", max_throws=1)
    venv.seed(0)
    model = sb3.SAC(
        "MultiInputPolicy", venv, gamma=0.0, learning_starts=10_000, seed=0, device="cpu",
        replay_buffer_class=RegionHerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "final"},
    )
    model.learn(800)  # uniformly random actions: few land in G, some are not measured
    buffer = model.replay_buffer
    assert isinstance(buffer, RegionHerReplayBuffer)
    np.random.seed(0)
    batch = buffer.sample(2_000)
    desired = batch.observations["desired_goal"].numpy()
    achieved = batch.next_observations["achieved_goal"].numpy()
    # SB3 puts the real samples first, then the int(her_ratio * n) relabelled ones
    virtual = slice(2_000 - int(buffer.her_ratio * 2_000), None)
    # every goal in the batch is in G: the real ones by construction, the relabelled ones
    # by the buffer
    assert np.all(np.abs(desired) <= 1.0)
    # a relabelled sample reached its goal (reward 0); the others kept their own goal
    reached = np.all(desired[virtual] == achieved[virtual], axis=1)
    assert 0.0 < reached.mean() < 0.3, reached.mean()
    assert buffer.relabelled_share == pytest.approx(reached.mean(), abs=1e-12)
    np.testing.assert_array_equal(batch.rewards.numpy()[virtual, 0][reached], 0.0)
    assert not np.any(np.all(desired[: virtual.start] == achieved[: virtual.start], axis=1))
    with pytest.raises(throwlab.InvalidConfigError):
        RegionHerReplayBuffer(
            100, venv.observation_space, venv.action_space, env=venv, goal_box=((1, -1), (0, 1))
        )
