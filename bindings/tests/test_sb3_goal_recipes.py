"""The goal-conditioned SB3 recipes of issue 25 (``bindings/hyperparams/sac_her.yml``,
``td3_her.yml``) load through ``sb3_zoo`` and build HER models on ``ThrowGoalVecEnv``;
``sb3_compare.py --algo sac-her td3-her`` evaluates them on the same 512 goals and paper
episodes as the others (tiny budgets: plumbing, not learning)."""

from __future__ import annotations

import csv
import importlib.util
import json
import pathlib
from types import ModuleType

import pytest

import throwlab
from conftest import optional

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def zoo() -> ModuleType:
    optional("torch")
    optional("stable_baselines3")
    optional("yaml")
    spec = importlib.util.spec_from_file_location("sb3_zoo", EXAMPLES / "sb3_zoo.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("algo", ["sac-her", "td3-her"])
def test_goal_recipe_builds_a_her_model_on_the_goal_env(algo: str) -> None:
    z = zoo()
    from stable_baselines3 import HerReplayBuffer

    from throwlab.sb3_goal import ThrowGoalVecEnv

    assert z.recipe_path(algo).name == algo.replace("-", "_") + ".yml"
    recipe = z.load_recipe(algo)
    assert recipe["policy"] == "MultiInputPolicy" and recipe["gamma"] == 0.0
    # the studies' update-to-data ratios: sac_her.yml 24 gradient steps per 8 throws,
    # td3_her.yml 16
    assert recipe["gradient_steps"] == {"sac-her": 24, "td3-her": 16}[algo]
    assert recipe["n_envs"] == 8
    model, budget = z.make_model(algo, recipe, seed=2)
    assert budget == int(float(recipe["n_timesteps"]))
    assert type(model).__name__ == algo.split("-")[0].upper()
    assert isinstance(model.get_env(), ThrowGoalVecEnv)
    assert isinstance(model.replay_buffer, HerReplayBuffer) and z.is_goal_model(model)
    result = z.evaluate(model, 8)
    assert result["eval_throws"] == 8 and len(result["errors_mm"]) == 8
    assert len(z.evaluate_paper(model)) == 2


def test_a_goal_variant_is_its_own_file_trained_as_its_algorithm() -> None:
    """``sac-small`` (``sac_small.yml``) is SAC on the goal env with no relabelling, and
    ``sb3_compare.py`` accepts it as an ``--algo``; an unknown name is refused by name."""
    z = zoo()
    from stable_baselines3.common.buffers import DictReplayBuffer

    from throwlab.sb3_goal import ThrowGoalVecEnv

    assert z.algorithm("sac-small") == "sac-her" and z.algorithm("td3") == "td3"
    assert "sac-small" in z.ALL_ALGOS and z.is_goal("sac-small") and not z.is_goal("sac")
    assert z.recipe_path("sac-small").name == "sac_small.yml"
    recipe = z.load_recipe("sac-small")
    assert recipe["replay_buffer_class"] == "DictReplayBuffer"
    model, budget = z.make_model("sac-small", recipe, seed=2)
    assert type(model).__name__ == "SAC" and budget == 10_000
    assert isinstance(model.get_env(), ThrowGoalVecEnv)
    assert type(model.replay_buffer) is DictReplayBuffer
    with pytest.raises(z.RecipeError, match="'sac-big'"):
        z.load_recipe("sac-big")
    with pytest.raises(z.RecipeError, match="'sac-big'"):
        z.model_class("sac-big")


@pytest.mark.parametrize("algo, record", [("td3-her", "td3_her.study-10k"),
                                          ("sac-her", "sac_her.study-10k")])
def test_goal_recipe_is_its_studys_rescored_choice(algo: str, record: str) -> None:
    """td3_her.yml (sac_her.yml) is the trial of its full-budget study's
    ``<record>.rescore.csv`` with the lowest mean, as the tuner's sampler writes that
    trial's row of ``<record>.trials.csv``; the study began with its enqueued trials
    (``<algo>.enqueue.jsonl``: trial 0 the recipe before, for td3-her the short study's
    rescored choice, for sac-her sac_small.yml's recipe) and rescored relabelling trials
    only."""

    z = zoo()
    optuna = optional("optuna")
    spec = importlib.util.spec_from_file_location("tune_sb3", EXAMPLES / "tune_sb3.py")
    assert spec is not None and spec.loader is not None
    tune_sb3 = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tune_sb3)

    folder = EXAMPLES.parent / "hyperparams"
    row, scores = tune_sb3.rescored_choice(folder / f"{record}.trials.csv",
                                           folder / f"{record}.rescore.csv")
    assert len(scores) == 3
    chosen = row["trial"]
    params = tune_sb3.trial_params(row)
    sampled = tune_sb3.sample(algo, optuna.trial.FixedTrial(params))
    recipe = z.load_recipe(algo)
    for key, value in sampled.items():
        assert recipe[key] == value, key
    text = z.recipe_path(algo).read_text(encoding="utf-8")
    assert f"Chosen: trial {chosen}," in text
    assert float(recipe["n_timesteps"]) == 10_000 and params["buffer"] != "none"
    with open(folder / f"{record}.trials.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    enqueue = folder / f"{algo.replace('-', '_')}.enqueue.jsonl"
    enqueued = [json.loads(line) for line in enqueue.read_text(encoding="utf-8").splitlines()]
    for trial, given in enumerate(enqueued):
        assert tune_sb3.trial_params(rows[trial]) == given, trial
    if algo == "sac-her":
        small = z.load_recipe("sac-small")
        first = tune_sb3.sample(algo, optuna.trial.FixedTrial(enqueued[0]))
        assert all(small[key] == value for key, value in first.items())
    else:
        before, _ = tune_sb3.rescored_choice(folder / "td3_her.yml.trials.csv",
                                             folder / "td3_her.yml.rescore.csv")
        assert tune_sb3.trial_params(before) == enqueued[0]
    with open(folder / f"{record}.rescore.csv", encoding="utf-8") as f:
        rescored = {r["trial"] for r in csv.DictReader(f)}
    assert all(rows[int(r)]["buffer"] != "none" for r in rescored)


def test_goal_evaluation_uses_the_flat_evaluations_goals() -> None:
    """The goal form's 512 evaluation goals of seed 30000 are the flat form's."""
    z = zoo()
    flat, _ = throwlab.ThrowVectorEnv(16, goals="random", max_throws=1).reset(seed=z.EVAL_SEED)
    goal, _ = throwlab.ThrowGoalVectorEnv(16, goals="random", max_throws=1).reset(
        seed=z.EVAL_SEED
    )
    assert (goal["desired_goal"].astype("float32") == flat[:, :2]).all()


def test_bad_replay_buffer_and_unknown_algorithm_are_recipe_errors() -> None:
    z = zoo()
    with pytest.raises(z.RecipeError, match="replay_buffer_class"):
        z.replay_buffer("PrioritizedReplayBuffer", "dict()")
    with pytest.raises(z.RecipeError, match="unknown algorithm"):
        z.model_class("ddpg-her")
