"""The SB3 recipes of issue 13: ``bindings/hyperparams/*.yml`` (rl-baselines3-zoo format)
load and build their models, the Optuna tuner writes a file they can be read back from,
and ``sb3_compare.py --json`` ends with one JSON object holding the documented fields.
Training budgets here are tiny: these guard the plumbing; ``test_rl_learns.py`` guards
that learning happens."""

from __future__ import annotations

import csv
import importlib.util
import json
import pathlib
import subprocess
import sys
import warnings
from types import ModuleType
from typing import Any

import pytest

import throwlab
from conftest import optional

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def load(name: str) -> ModuleType:
    optional("torch")
    optional("stable_baselines3")
    optional("yaml")
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_policy_kwargs_are_parsed_without_eval() -> None:
    zoo = load("sb3_zoo")
    assert zoo.parse_policy_kwargs("dict(log_std_init=-1.5, net_arch=[64, 64])") == {
        "log_std_init": -1.5,
        "net_arch": [64, 64],
    }
    assert zoo.parse_policy_kwargs("dict(net_arch=dict(pi=[8], vf=[16]))") == {
        "net_arch": {"pi": [8], "vf": [16]}
    }
    for bad in ("__import__('os').system('true')", "[1, 2]", "dict(", "dict(a=nn.ReLU)"):
        with pytest.raises(zoo.RecipeError):
            zoo.parse_policy_kwargs(bad)


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_each_committed_recipe_builds_its_model_on_the_rl_defaults(algo: str) -> None:
    zoo = load("sb3_zoo")
    recipe = zoo.load_recipe(algo)
    # the documented budget of issue 13: at most 200k training throws
    assert 0 < float(recipe["n_timesteps"]) <= 200_000
    assert recipe["gamma"] == 0.0 and recipe["max_throws"] == 1
    model, budget = zoo.make_model(algo, recipe, seed=5)
    assert budget == int(float(recipe["n_timesteps"]))
    assert type(model).__name__ == algo.upper()
    assert model.gamma == 0.0
    # the env behind it has the RL-ready defaults (box `rl`, scaled observation)
    venv = model.get_env()
    defaults = throwlab.ThrowEnv().config
    for key in ("action_box", "observation", "reward", "reward_clip"):
        assert venv.config[key] == defaults[key], key
    assert venv.config["max_throws"] == 1
    result = zoo.evaluate(model, 8, seed=zoo.EVAL_SEED)
    assert result["eval_throws"] == 8 and len(result["errors_mm"]) == 8
    assert 0.0 <= result["miss_share"] <= 1.0


def test_unknown_algorithm_and_missing_entry_are_recipe_errors(tmp_path: pathlib.Path) -> None:
    zoo = load("sb3_zoo")
    with pytest.raises(zoo.RecipeError, match="unknown algorithm"):
        zoo.load_recipe("a2c")
    other = tmp_path / "ppo.yml"
    other.write_text("Pendulum-v1:\n  n_timesteps: 1000\n", encoding="utf-8")
    with pytest.raises(zoo.RecipeError, match="throwlab/Throw-v0"):
        zoo.load_recipe("ppo", other)


def run_tuner(algo: str, out: pathlib.Path, trials: int, trial_throws: int, budget: int,
              *extra: str) -> subprocess.CompletedProcess[str]:
    """``tune_sb3.py`` as a user runs it, writing ``out`` (its exit status checked)."""
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / "tune_sb3.py"), "--algo", algo, "--trials", str(trials),
         "--trial-throws", str(trial_throws), "--budget", str(budget), "--out", str(out),
         *extra],
        capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    return run


def test_tuner_writes_a_recipe_that_loads_back(tmp_path: pathlib.Path) -> None:
    load("sb3_zoo")
    optional("optuna")
    out = tmp_path / "ppo.yml"
    run_tuner("ppo", out, 2, 1024, 50_000)
    zoo = load("sb3_zoo")
    recipe = zoo.load_recipe("ppo", out)
    assert float(recipe["n_timesteps"]) == 50_000
    # trial 0 is the hand recipe; the written one is one of the two trials
    text = out.read_text(encoding="utf-8")
    assert "tune_sb3.py --algo ppo --trials 2" in text
    rows = (tmp_path / "ppo.yml.trials.csv").read_text(encoding="utf-8").splitlines()
    assert len(rows) == 3  # header + 2 trials


#: An enqueued PPO setting (n_steps 16; the hand recipe, trial 0, has 32).
WARM_PPO = {"net_arch": "mid", "learning_rate": 7e-4, "lr_schedule": "linear",
            "log_std_init": -2.0, "n_envs": 8, "n_steps": 16, "batch_size": 128,
            "n_epochs": 5, "clip_range": 0.3}


def test_tuner_warm_starts_and_rescores_on_more_tuning_seeds(tmp_path: pathlib.Path) -> None:
    load("sb3_zoo")
    optional("optuna")
    out = tmp_path / "ppo.yml"
    enqueue = tmp_path / "enqueue.jsonl"
    enqueue.write_text(json.dumps(WARM_PPO) + "\n", encoding="utf-8")
    run_tuner("ppo", out, 2, 1024, 50_000,
              "--enqueue", str(enqueue), "--rescore", "2", "--parallel", "1")
    rows = list(csv.DictReader(
        (tmp_path / "ppo.yml.trials.csv").read_text(encoding="utf-8").splitlines()
    ))
    # trial 0: the hand recipe; trial 1: the enqueued setting, as given
    assert rows[0]["learning_rate"] == "0.001" and rows[0]["log_std_init"] == "-1.0"
    assert rows[1]["net_arch"] == "mid" and float(rows[1]["learning_rate"]) == 7e-4
    rescored = list(csv.DictReader(
        (tmp_path / "ppo.yml.rescore.csv").read_text(encoding="utf-8").splitlines()
    ))
    # each of the 2 trials: its own seed and the two rescore seeds
    assert sorted(int(r["training_seed"]) for r in rescored) == [1000, 1001, 1100, 1100, 1101, 1101]
    means = {}
    for r in rescored:
        means.setdefault(r["trial"], []).append(float(r["score_mm"]))
    chosen = min(means, key=lambda t: sum(means[t]) / 3)
    text = out.read_text(encoding="utf-8")
    assert "--rescore 2" in text and "mean of three seeds" in text
    assert f"best trial {chosen}:" in text
    recipe = load("sb3_zoo").load_recipe("ppo", out)
    if chosen == "1":
        assert recipe["learning_rate"] == "lin_0.0007"
    else:
        assert float(recipe["learning_rate"]) == 1e-3


def test_rescore_where_rescores_and_chooses_only_the_trials_it_names(
    tmp_path: pathlib.Path,
) -> None:
    """``--rescore-where n_steps=16`` on a stored study: only the enqueued trial (n_steps
    16; the hand recipe, trial 0, has 32) is rescored and chosen, whichever scored better;
    a malformed filter, one without --rescore and one no trial has are refused."""
    load("sb3_zoo")
    optional("optuna")
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    enqueue = tmp_path / "enqueue.jsonl"
    enqueue.write_text(json.dumps(WARM_PPO) + "\n", encoding="utf-8")
    run_tuner("ppo", tmp_path / "all.yml", 2, 1024, 50_000, "--storage", storage,
              "--enqueue", str(enqueue))
    out = tmp_path / "ppo.yml"
    run_tuner("ppo", out, 0, 1024, 50_000, "--storage", storage, "--rescore", "1",
              "--rescore-where", "n_steps=16", "--parallel", "1")
    rescored = list(csv.DictReader(
        (tmp_path / "ppo.yml.rescore.csv").read_text(encoding="utf-8").splitlines()
    ))
    assert [(r["trial"], r["training_seed"]) for r in rescored] == [
        ("1", "1001"), ("1", "1100"), ("1", "1101")]
    text = out.read_text(encoding="utf-8")
    assert "best trial 1:" in text and "--rescore-where n_steps=16" in text
    assert "with n_steps in {16}" in text
    assert load("sb3_zoo").load_recipe("ppo", out)["n_steps"] == 16
    for bad, code, message in (
        (["--rescore", "1", "--rescore-where", "n_steps"], 2, "PARAM=V"),
        (["--rescore-where", "n_steps=16"], 2, "needs --rescore"),
        (["--rescore", "1", "--rescore-where", "n_steps=7"], 1, "no complete trial"),
    ):
        run = subprocess.run(
            [sys.executable, str(EXAMPLES / "tune_sb3.py"), "--algo", "ppo", "--trials", "0",
             "--trial-throws", "1024", "--storage", storage, "--out",
             str(tmp_path / "bad.yml"), "--parallel", "1", *bad],
            capture_output=True, text=True, timeout=300,
        )
        assert run.returncode == code and message in run.stderr, (bad, run.stderr[-500:])
    assert not (tmp_path / "bad.yml").exists()


def test_compare_json_line_has_the_documented_fields(tmp_path: pathlib.Path) -> None:
    load("sb3_zoo")
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / "sb3_compare.py"), "--algo", "ppo", "--timesteps",
         "512", "--eval-throws", "16", "--seeds", "0", "--json",
         "--episodes", str(tmp_path / "episodes.jsonl")],
        capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    last = json.loads(run.stdout.strip().splitlines()[-1])
    for key in ("median_error_mm", "p90_error_mm", "miss_share", "training_throws",
                "wall_seconds", "outside_actuator_share", "paper_goal_errors_mm"):
        assert key in last, key
    assert last["training_throws"] >= 512 and last["eval_throws"] == 16
    episode = json.loads((tmp_path / "episodes.jsonl").read_text().splitlines()[0])
    assert episode["learner"] == "sb3-ppo" and len(episode["throws"]) == 32
    assert episode["training_throws"] == last["training_throws"]


def test_compare_rejects_bad_arguments() -> None:
    load("sb3_zoo")
    for args in (["--timesteps", "0"], ["--eval-throws", "0"], ["--seeds", "20000"],
                 ["--algo", "a2c"]):
        run = subprocess.run(
            [sys.executable, str(EXAMPLES / "sb3_compare.py"), *args],
            capture_output=True, text=True, timeout=120,
        )
        assert run.returncode == 2, (args, run.stderr[-500:])


def test_tuner_writes_a_sac_her_recipe_that_builds_its_model(tmp_path: pathlib.Path) -> None:
    load("sb3_zoo")
    optional("optuna")
    out = tmp_path / "sac_her.yml"
    # one trial: sac_her.yml's former recipe, which starts learning at throw 1000 (a second,
    # sampled trial trains up to 900 throws at 4 updates per throw: 40 s)
    run_tuner("sac-her", out, 1, 1000, 10_000)
    compare = load("her_compare")
    recipe = compare.load_recipe(out)
    assert float(recipe["n_timesteps"]) == 10_000 and recipe["policy"] == "MultiInputPolicy"
    assert recipe["gamma"] == 0.0 and recipe["replay_buffer_class"] in load("sb3_zoo").BUFFERS
    model, budget = compare.make_model(recipe, seed=5)
    assert budget == 10_000 and model.gradient_steps == recipe["gradient_steps"]
    rows = list(csv.DictReader(
        (tmp_path / "sac_her.yml.trials.csv").read_text(encoding="utf-8").splitlines()
    ))
    # trial 0: sac_her.yml as it was before its study
    assert rows[0]["buffer"] == "her" and rows[0]["gradient_steps"] == "16"


def test_the_widened_sac_her_space_still_holds_the_first_studys_trials() -> None:
    hyperparams = load("sb3_zoo").HYPERPARAMS_DIR
    optuna = optional("optuna")
    tune = load("tune_sb3")
    dists: dict[str, Any] = {}

    class Record(optuna.trial.FixedTrial):  # keeps the distribution of every parameter
        def _suggest(self, name, distribution):  # type: ignore[no-untyped-def]
            dists[name] = distribution
            return super()._suggest(name, distribution)

    def inside(params: dict[str, object]) -> list[str]:
        """The parameters of ``params`` outside sac-her's space."""
        dists.clear()
        with warnings.catch_warnings():  # FixedTrial warns of a value outside the space
            warnings.simplefilter("ignore")
            tune.sample("sac-her", Record(params))
        return [k for k, v in params.items()
                if not dists[k]._contains(dists[k].to_internal_repr(v))]

    meta = {"trial", "state", "score_mm", "seed", "wall_s"}
    ints = {"batch_size", "learning_starts", "gradient_steps", "n_sampled_goal"}
    floats = {"learning_rate", "tau", "target_entropy", "reward_clip"}
    rows = list(csv.DictReader((hyperparams / "sac_her.yml.trials.csv").read_text(
        encoding="utf-8").splitlines()))
    assert len(rows) == 18
    for r in rows:
        params = {k: int(v) if k in ints else float(v) if k in floats else v
                  for k, v in r.items() if k not in meta and v != ""}
        assert inside(params) == [], r["trial"]
    # the new choices are in it; values outside it are not
    assert dists["learning_starts"].choices[:2] == (25, 50)
    assert 24 in dists["gradient_steps"].choices and dists["learning_rate"].high == 4e-3
    assert inside({**params, "learning_rate": 5e-3}) == ["learning_rate"]
    with pytest.raises(ValueError, match="75"):  # a choice not in the list
        tune.sample("sac-her", optuna.trial.FixedTrial({**params, "learning_starts": 75}))
    lines = (hyperparams / "sac_small.enqueue.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 3
    for line in lines:
        assert inside(json.loads(line)) == []


def test_the_tuner_refuses_no_hand_recipe_without_trials_to_start_with() -> None:
    optional("optuna")
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / "tune_sb3.py"), "--algo", "sac-her", "--trials", "1",
         "--no-hand-recipe"],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 2 and "--no-hand-recipe needs --enqueue" in run.stderr


def test_tuner_writes_a_td3_her_recipe_that_builds_its_model(tmp_path: pathlib.Path) -> None:
    zoo = load("sb3_zoo")
    optional("optuna")
    out = tmp_path / "td3_her.yml"
    # one trial: td3_her.yml as it stands, which starts learning at throw 1000
    run_tuner("td3-her", out, 1, 1000, 10_000)
    recipe = zoo.load_recipe("td3-her", out)
    # trial 0 is the hand recipe (td3_her.yml before its study), the one trial written
    tune = load("tune_sb3")
    fixed = optional("optuna").trial.FixedTrial(tune.BASELINES["td3-her"])
    hand = tune.sample("td3-her", fixed)
    for key in ("learning_rate", "batch_size", "learning_starts", "gradient_steps", "tau",
                "noise_std", "policy_delay", "replay_buffer_class", "replay_buffer_kwargs"):
        assert recipe[key] == hand[key], key
    assert hand["learning_rate"] == 2.96e-4 and hand["replay_buffer_class"] == "HerReplayBuffer"
    assert float(recipe["n_timesteps"]) == 10_000 and "target_entropy" not in recipe
    model, budget = zoo.make_model("td3-her", recipe, 5)
    assert budget == 10_000 and type(model).__name__ == "TD3"
    assert model.gradient_steps == 16 and model.policy_delay == 2


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_the_full_budget_study_started_from_the_old_recipe_and_chose_the_committed_one(
    algo: str,
) -> None:
    """The study at 100k throws per trial (``--enqueue ... --no-hand-recipe``, the
    header of ``<algo>.yml``): its trial 0 is ``<algo>.enqueue.jsonl`` (the recipe of the
    short study before it, so the new study is never worse than that on the tuning
    score), and the committed ``<algo>.yml`` is the trial its rescore chose, by the lowest
    mean over the three training seeds of ``<algo>.study-100k.rescore.csv``."""
    zoo = load("sb3_zoo")
    optuna = optional("optuna")
    tune = load("tune_sb3")
    hyperparams = zoo.HYPERPARAMS_DIR
    lines = (hyperparams / f"{algo}.enqueue.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 1
    rows = list(csv.DictReader(
        (hyperparams / f"{algo}.study-100k.trials.csv").read_text(encoding="utf-8").splitlines()
    ))
    assert rows[0]["trial"] == "0" and rows[0]["state"] == "COMPLETE"
    for key, value in json.loads(lines[0]).items():
        assert rows[0][key] == str(value), key
    row, scores = tune.rescored_choice(hyperparams / f"{algo}.study-100k.trials.csv",
                                       hyperparams / f"{algo}.study-100k.rescore.csv")
    assert len(scores) == 3 and float(row["score_mm"]) == scores[0]
    recipe = tune.sample(algo, optuna.trial.FixedTrial(tune.trial_params(row)))
    committed = zoo.load_recipe(algo, hyperparams / f"{algo}.yml")
    assert set(recipe) == set(committed) - {"n_timesteps"}
    for key, value in recipe.items():
        assert str(committed[key]) == str(value), key
    assert float(committed["n_timesteps"]) == 100_000

