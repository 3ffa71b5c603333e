"""``throwlab.rllib``: the registered environment, the PPO recipe (SB3's hand recipe, trial 0
of the PPO study, in RLlib's terms) and a short PPO training on the local Ray cluster."""

from __future__ import annotations

import json
import math
import pathlib
import subprocess
import sys
from typing import Any

import numpy as np
import pytest
import yaml

import throwlab
import throwlab.rllib as tr

HYPERPARAMS = pathlib.Path(__file__).resolve().parent.parent / "hyperparams"
#: Evaluation goals of the reported results (``sb3_zoo.EVAL_SEED``).
EVAL_SEED = 30_000
#: Iterations of the short training (512 throws each, 15,360 in all).
TRAIN_ITERATIONS = 30
#: The model-alone floor: ``model-inverse``'s median error on random goals (docs/leaderboard, docs/sb3),
#: as measured on SPEC §7's G before issue #10 (today's smaller G: 54 mm, so this bound is
#: the stricter one).
MODEL_ALONE_FLOOR_MM = 36.0


def sb3_recipe() -> dict[str, Any]:
    """The hand recipe: trial 0 of the committed PPO study (``ppo.yml.trials.csv``, in
    tune_sb3.py's parameter names), with the task of the zoo file ``ppo.yml``."""
    import csv

    with open(HYPERPARAMS / "ppo.yml.trials.csv", encoding="utf-8", newline="") as f:
        trial0 = next(r for r in csv.DictReader(f) if r["trial"] == "0")
    with open(HYPERPARAMS / "ppo.yml", encoding="utf-8") as f:
        task = yaml.safe_load(f)["throwlab/Throw-v0"]
    assert trial0["lr_schedule"] == "constant" and trial0["net_arch"] == "small"
    return {
        "max_throws": task["max_throws"], "gamma": task["gamma"], "gae_lambda": task["gae_lambda"],
        "n_envs": int(trial0["n_envs"]), "n_steps": int(trial0["n_steps"]),
        "batch_size": int(trial0["batch_size"]), "n_epochs": int(trial0["n_epochs"]),
        "learning_rate": float(trial0["learning_rate"]), "clip_range": float(trial0["clip_range"]),
        "log_std_init": float(trial0["log_std_init"]), "net_arch": [64, 64],
    }


def greedy_errors_mm(policy: tr.Policy, n: int = 256) -> np.ndarray:
    """‖e‖ (mm; inf: unmeasured) of one greedy throw at each of n random goals of the
    evaluation seed, as ``sb3_zoo.evaluate`` measures it."""
    env = throwlab.ThrowVectorEnv(n, goals="random", max_throws=1)
    obs, _ = env.reset(seed=EVAL_SEED)
    action, _ = policy.predict(obs, deterministic=True)
    info = env.step(action)[4]
    return np.where(info["measured"], info["error_m"], np.inf) * 1000.0


# -- the environment ----------------------------------------------------------------------


def test_throwlab_imports_and_makes_envs_without_ray() -> None:
    code = (
        "import sys; sys.modules['ray'] = None\n"  # any `import ray` now fails
        "import throwlab, throwlab.rllib as tr\n"
        "env = tr.make_env({'preset': 'ideal'})\n"
        "assert env.config['max_throws'] == 1, env.config\n"
        "try:\n    tr.register()\nexcept throwlab.ThrowlabError as e:\n"
        "    assert 'ray[rllib]' in str(e), e\n    print('no ray')\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "no ray"


def test_make_env_has_the_rl_ready_defaults_and_the_recipe_task() -> None:
    env = tr.make_env({})
    assert isinstance(env, throwlab.ThrowEnv)
    assert env.config["max_throws"] == 1
    assert env.config["goals"]["kind"] == "random"
    defaults = throwlab.ThrowEnv()
    for key in ("action_box", "observation", "reward", "reward_clip", "preset"):
        assert env.config[key] == defaults.config[key], key
    assert env.config["observation"] == "scaled" and env.config["reward"] == "epsilon"
    # env_config overrides the defaults
    env = tr.make_env({"max_throws": 4, "preset": "windy"})
    assert env.config["max_throws"] == 4 and env.config["preset"] == "windy"


def test_vector_entry_point_gives_the_native_vector_env_with_distinct_seeds() -> None:
    a = tr.make_env({"num_envs": 8})
    b = tr.make_env({"num_envs": 8})
    assert isinstance(a, throwlab.ThrowVectorEnv) and a.num_envs == 8
    # RLlib seeds env runner w with seed + w: runners 1 and 2 must not share sub-env seeds
    # (with Gymnasium's seed + i they would share 7 of 8, hence 7 goals).
    obs_a, _ = a.reset(seed=1)
    obs_b, _ = b.reset(seed=2)
    goals_a = {tuple(g) for g in np.round(obs_a[:, :2], 6).tolist()}
    goals_b = {tuple(g) for g in np.round(obs_b[:, :2], 6).tolist()}
    assert len(goals_a) == len(goals_b) == 8
    assert not goals_a & goals_b
    # and a reset with the same seed repeats itself
    obs_a2, _ = tr.make_env({"num_envs": 8}).reset(seed=1)
    np.testing.assert_array_equal(obs_a, obs_a2)


@pytest.mark.parametrize(
    "env_config, names",
    [
        ({"bogus": 1}, ["'bogus'"]),
        ({"max_throw": 3, "preset": "paper", "gamma": 0}, ["'gamma'", "'max_throw'"]),
    ],
)
def test_unknown_env_config_keys_raise_the_typed_error_naming_them(
    env_config: dict[str, Any], names: list[str]
) -> None:
    with pytest.raises(throwlab.InvalidConfigError) as err:
        tr.make_env(env_config)
    for name in names:
        assert name in str(err.value)
    assert "preset" not in str(err.value).split(";")[0]  # only the bad keys are named first
    # the recipe checks its env_config before any Ray actor starts
    with pytest.raises(throwlab.InvalidConfigError, match=names[0]):
        tr.ppo_config(env_config=env_config)


def test_bad_env_config_values_and_recipe_arguments_raise_the_typed_error() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="max_throws"):
        tr.make_env({"max_throws": 0})
    with pytest.raises(throwlab.InvalidConfigError, match="preset"):
        tr.ppo_config(env_config={"preset": "stormy"})
    with pytest.raises(throwlab.InvalidConfigError, match="num_env_runners"):
        tr.ppo_config(num_env_runners=-1)
    with pytest.raises(throwlab.InvalidConfigError, match="num_envs_per_env_runner"):
        tr.ppo_config(num_envs_per_env_runner=0)
    with pytest.raises(throwlab.InvalidConfigError, match="env_config"):
        tr.make_env(["preset"])  # type: ignore[arg-type]
    with pytest.raises(throwlab.InvalidConfigError, match="num_envs"):
        tr.ppo_config(env_config={"num_envs": 4})


# -- the recipe ---------------------------------------------------------------------------


def test_recipe_constants_are_the_sb3_hand_recipe() -> None:
    sb3 = sb3_recipe()
    r = tr.PPO_RECIPE
    for key in ("n_envs", "n_steps", "batch_size", "n_epochs", "learning_rate", "gamma",
                "gae_lambda", "clip_range", "log_std_init"):
        assert r[key] == pytest.approx(float(sb3[key])), key
    assert tr.ENV_DEFAULTS["max_throws"] == sb3["max_throws"]
    assert r["net_arch"] == sb3["net_arch"]


def test_ppo_config_has_two_env_runners_and_the_sb3_hyper_parameters() -> None:
    sb3 = sb3_recipe()
    config = tr.ppo_config(seed=5, recipe="hand")
    assert config.num_env_runners == 2
    assert config.num_envs_per_env_runner * config.num_env_runners == sb3["n_envs"]
    assert config.train_batch_size_per_learner == sb3["n_envs"] * sb3["n_steps"] == 512
    # 256 throws per minibatch = 512 rows (one masked bootstrap row per one-throw episode)
    assert config.minibatch_size == 2 * sb3["batch_size"]
    assert config.num_epochs == sb3["n_epochs"]
    assert config.lr == pytest.approx(sb3["learning_rate"])
    assert config.gamma == sb3["gamma"] == 0.0
    assert config.lambda_ == sb3["gae_lambda"]
    assert config.clip_param == sb3["clip_range"]
    assert config.entropy_coeff == 0.0 and config.vf_loss_coeff == 0.5
    assert not config.use_kl_loss and math.isinf(config.vf_clip_param)
    assert config.grad_clip == 0.5 and config.grad_clip_by == "global_norm"
    assert config.seed == 5 and config.env == tr.DEFAULT_ENV_ID
    assert config.learner_class.__name__ == tr.LEARNER_CLASS_NAME
    assert config.learner_class is getattr(tr, tr.LEARNER_CLASS_NAME)
    spec = config.rl_module_spec
    assert spec.module_class.__name__ == tr.MODULE_CLASS_NAME
    mc = spec.model_config
    assert mc["fcnet_hiddens"] == [64, 64] and mc["fcnet_activation"] == "tanh"
    assert mc["free_log_std"] and not mc["vf_share_layers"]
    assert mc[tr.LOG_STD_INIT_KEY] == sb3["log_std_init"] == -1.0
    config.validate()
    # the runner count is a parameter, and the 16 envs are split over the runners
    one = tr.ppo_config(1)
    assert one.num_env_runners == 1 and one.num_envs_per_env_runner == 16
    # longer episodes: fewer masked rows per throw
    assert tr.ppo_config(0, env_config={"max_throws": 4}).minibatch_size == 256 + 64


def test_the_tuned_recipe_is_ppo_yml_with_its_schedule_over_the_budget() -> None:
    with open(HYPERPARAMS / "ppo.yml", encoding="utf-8") as f:
        tuned = yaml.safe_load(f)["throwlab/Throw-v0"]
    assert tuned["learning_rate"] == f"lin_{tr.PPO_TUNED_RECIPE['learning_rate']}"
    assert f"log_std_init={tr.PPO_TUNED_RECIPE['log_std_init']}" in tuned["policy_kwargs"]
    for key in ("n_envs", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda",
                "clip_range"):
        assert tr.PPO_TUNED_RECIPE[key] == pytest.approx(float(tuned[key])), key
    assert tr.DEFAULT_TIMESTEPS == int(tuned["n_timesteps"])
    config = tr.ppo_config(0, seed=2, timesteps=50_000)  # the default recipe
    # SB3's lin_0.00237 over 50k throws: lr(t) = 2.37e-3 (1 - t / 50000), 0 after
    assert config.lr == [[0, 2.37e-3], [50_000, 0.0]]
    module = config.get_rl_module_spec(env=tr.make_env({})).build()
    np.testing.assert_allclose(module.pi.log_std.detach().numpy(), -2.4, rtol=1e-6)
    assert tr.ppo_config(0).lr == [[0, 2.37e-3], [tr.DEFAULT_TIMESTEPS, 0.0]]
    with pytest.raises(throwlab.InvalidConfigError, match="recipe must be one of"):
        tr.ppo_config(0, recipe="zoo")
    with pytest.raises(throwlab.InvalidConfigError, match="timesteps"):
        tr.ppo_config(0, timesteps=0)


def test_module_has_sb3_initialisation() -> None:
    import torch

    config = tr.ppo_config(0, seed=1, recipe="hand")
    module = config.get_rl_module_spec(env=tr.make_env({})).build()
    assert type(module) is getattr(tr, tr.MODULE_CLASS_NAME)
    np.testing.assert_allclose(module.pi.log_std.detach().numpy(), -1.0)
    mean_layer = [m for m in module.pi.modules() if isinstance(m, torch.nn.Linear)][-1]
    # orthogonal with gain 0.01: the rows are orthogonal with norm 0.01
    w = mean_layer.weight.detach().numpy()
    np.testing.assert_allclose(w @ w.T, 1e-4 * np.eye(3), atol=1e-9)
    assert not mean_layer.bias.detach().any()
    # the untrained greedy action is near the centre of the box for every observation
    obs = np.random.default_rng(0).uniform(-1, 1, (64, 8)).astype(np.float32)
    action, _ = tr.Policy(module).predict(obs)
    assert action.shape == (64, 3) and np.abs(action).max() < 0.1


def test_learner_standardises_advantages_over_the_throws_of_each_minibatch(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import torch
    from ray.rllib.algorithms.ppo.torch.ppo_torch_learner import PPOTorchLearner
    from ray.rllib.core.columns import Columns
    from ray.rllib.evaluation.postprocessing import Postprocessing

    seen: dict[str, Any] = {}

    def rllib_loss(self: Any, **kwargs: Any) -> Any:
        seen.update(kwargs)
        return torch.tensor(0.0)

    monkeypatch.setattr(PPOTorchLearner, "compute_loss_for_module", rllib_loss)
    cls = tr.learner_class()
    learner = object.__new__(cls)
    adv = torch.tensor([1.0, 2.0, 3.0, 40.0, -50.0])  # the last two: masked bootstrap rows
    mask = torch.tensor([True, True, True, False, False])
    batch = {Postprocessing.ADVANTAGES: adv, Columns.LOSS_MASK: mask}
    cls.compute_loss_for_module(learner, module_id="m", config=None, batch=batch, fwd_out={})
    out = seen["batch"][Postprocessing.ADVANTAGES]
    np.testing.assert_allclose(out[:3].numpy(), [-1.0, 0.0, 1.0], atol=1e-6)  # SB3's
    assert batch[Postprocessing.ADVANTAGES] is adv  # the caller's batch is left alone
    # without a mask: over all rows
    cls.compute_loss_for_module(
        learner, module_id="m", config=None, batch={Postprocessing.ADVANTAGES: adv[:3]},
        fwd_out={},
    )
    np.testing.assert_allclose(
        seen["batch"][Postprocessing.ADVANTAGES].numpy(), [-1.0, 0.0, 1.0], atol=1e-6
    )


def test_registered_env_steps_through_rllibs_env_runner() -> None:
    from ray.rllib.env.single_agent_env_runner import SingleAgentEnvRunner

    config = tr.ppo_config(0, seed=3, num_envs_per_env_runner=4, env_config={"preset": "ideal"})
    runner = SingleAgentEnvRunner(config=config)
    try:
        assert isinstance(runner.env.unwrapped, throwlab.ThrowVectorEnv)
        assert runner.num_envs == 4
        episodes = runner.sample(num_timesteps=40, random_actions=False)
        throws = sum(len(e) for e in episodes)
        assert throws >= 40
        done = [e for e in episodes if e.is_done]
        assert done and all(len(e) == 1 and e.is_truncated for e in done)
        rewards = np.concatenate([e.get_rewards() for e in episodes])
        assert np.all((rewards >= -20.0) & (rewards <= 0.0))
        # each throw's info (the vector env's, per sub-env) and its reward in units of eps
        infos = [e.get_infos(-1) for e in done]
        measured = [i for i in infos if i["measured"]]
        assert measured and len({round(i["error_m"], 9) for i in measured}) > 1
        for e, info in zip(done, infos):
            expected = (
                -min(info["error_m"] / throwlab.GOAL_TOLERANCE, 20.0)
                if info["measured"]
                else -20.0
            )
            assert e.get_rewards(-1) == pytest.approx(expected, rel=1e-5)
            assert info["reward_m"] == pytest.approx(
                -info["error_m"] if info["measured"] else -1.0
            )
    finally:
        runner.stop()


# -- training on the cluster --------------------------------------------------------------


def test_short_ppo_training_counts_throws_and_improves(ray_cluster: dict[str, Any]) -> None:
    import ray
    import torch

    assert ray.cluster_resources().get("CPU") == 2
    threads = torch.get_num_threads()
    # The learner runs in this process: one torch thread, so that it does not fight the two
    # env runners for the two cores (as rllib_ppo.py --threads 1).
    torch.set_num_threads(1)
    algo = tr.ppo_config(2, seed=0, recipe="hand").build_algo()
    try:
        policy = tr.Policy.from_algorithm(algo)
        before = greedy_errors_mm(policy)
        returns = []
        throws = episodes = 0
        for i in range(TRAIN_ITERATIONS):
            runners = algo.train()["env_runners"]
            throws = int(runners["num_env_steps_sampled_lifetime"])
            episodes = int(runners["num_episodes_lifetime"])
            assert throws == 512 * (i + 1)  # the recipe's rollout, exactly
            returns.append(float(runners["episode_return_mean"]))
        assert episodes == throws  # one throw per episode
        after = greedy_errors_mm(tr.Policy.from_algorithm(algo))
    finally:
        algo.stop()
        torch.set_num_threads(threads)
    # the exploring policy's mean reward rises (in units of eps, -20 is a miss of >= 10 cm)
    # (in 15k throws only a little: most throws still miss by >= 10 cm, clipped at -20)
    assert np.mean(returns[-3:]) > np.mean(returns[:3]) + 1.0, returns
    # and the greedy error on goals it never saw falls (seed 0 on the 2-core machine:
    # from 257 mm to 20.5 mm), below the model-alone floor of 36 mm
    assert np.median(after) < min(MODEL_ALONE_FLOOR_MM, np.median(before) / 4), (
        np.median(before),
        np.median(after),
    )


# -- the example --------------------------------------------------------------------------

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "rllib_ppo.py"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--timesteps", "0"], "--timesteps"),
        (["--env-runners", "-1"], "--env-runners"),
        (["--seed", "30000"], "--seed"),
        (["--eval-throws", "0"], "--eval-throws"),
        (["--address", "auto", "--num-cpus", "2"], "--num-cpus"),
    ],
)
def test_example_rejects_bad_arguments(args: list[str], message: str) -> None:
    r = subprocess.run(
        [sys.executable, str(EXAMPLE), *args], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2 and message in r.stderr, r.stderr


def test_example_joins_a_running_cluster_and_prints_its_result(
    ray_cluster: dict[str, Any], tmp_path: pathlib.Path
) -> None:
    # what docs/rllib.md does on several machines: the driver joins a cluster by address
    curve = tmp_path / "curves-rllib-ppo-3.csv"
    r = subprocess.run(
        [sys.executable, str(EXAMPLE), "--address", ray_cluster["address"], "--timesteps",
         "1000", "--env-runners", "1", "--eval-throws", "64", "--seed", "3",
         "--curve-out", str(curve)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-4000:]
    result = json.loads(r.stdout.strip().splitlines()[-1])
    assert result["training_throws"] == 1024  # two iterations of 512 throws
    assert result["env_runners"] == 1 and result["envs_per_runner"] == 16
    assert result["seed"] == 3 and result["eval_throws"] == 64
    assert result["throws_per_second"] > 0 and result["wall_seconds"] > 0
    assert result["recipe"] == "tuned"
    for key in ("median_error_mm", "p90_error_mm", "miss_share", "paper_goal_errors_mm"):
        assert key in result
    # learning_curves.py's checkpoint 1000 (the budget) is reached at the second iteration
    rows = curve.read_text(encoding="utf-8").splitlines()
    assert rows[0].startswith("agent,seed,throws,median_mm") and len(rows) == 2
    assert rows[1].startswith("rllib-ppo,3,1024,")
