"""stable-baselines3 recipes for throwlab in the rl-baselines3-zoo format, shared by
``sb3_compare.py`` (train and evaluate a recipe) and ``tune_sb3.py`` (find one with Optuna).

A recipe is one entry of ``bindings/hyperparams/<algo>.yml``, keyed by the gymnasium id
``throwlab/Throw-v0`` (random goals in G, the RL-ready defaults of issue 13), read the way
the zoo reads its files. The goal-conditioned recipes (:data:`GOAL_ALGOS`: ``sac-her`` in
``sac_her.yml``, ``td3-her`` in ``td3_her.yml``, issue 25) are keyed by
``throwlab/ThrowGoal-v0`` and train on a ``ThrowGoalVecEnv`` with ``MultiInputPolicy``:

| key | meaning |
|---|---|
| ``n_timesteps`` | training throws of the documented budget |
| ``n_envs`` | environments of the ``ThrowVecEnv`` |
| ``max_throws`` | throws per episode [throwlab's own key; 1 = one throw, one episode] |
| ``policy`` | ``MlpPolicy`` |
| ``policy_kwargs`` | a ``dict(...)`` expression (``log_std_init``, ``net_arch``) |
| ``learning_rate`` | a number, or ``lin_<x>`` for a linear schedule from x to 0 |
| ``noise_type``, ``noise_std`` | TD3's action noise (``normal``) |
| ``replay_buffer_class`` | ``HerReplayBuffer`` or ``throwlab.her``'s ``RegionHerReplayBuffer`` |
| ``replay_buffer_kwargs`` | a ``dict(...)`` expression (``n_sampled_goal``, ...) |
| anything else | passed to the SB3 constructor as is (``gamma``, ``n_steps``, ...) |

Evaluation (:func:`evaluate`): one deterministic throw at each of ``n`` goals drawn
uniformly in G by a vector env seeded with ``seed``; the metrics are the median and 90th
percentile of ‖e‖ (an unmeasured throw counts as an infinite error), the share of
unmeasured throws and the share of commands outside the actuator region h_M (eq. 14).
Training seeds and evaluation seeds never overlap: training env i of seed s is seeded
s + i (s < 10000), evaluation goals by 20000 (tuning) or 30000 (reported results).
"""

from __future__ import annotations

import ast
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

import throwlab

ENV_ID = "throwlab/Throw-v0"
ALGOS = ("ppo", "sac", "td3")
#: The goal-conditioned recipes (issue 25): algorithm -> its SB3 class name.
GOAL_ENV_ID = "throwlab/ThrowGoal-v0"
GOAL_ALGOS = ("sac-her", "td3-her")
#: Further recipes of a goal algorithm, by name -> the algorithm: ``sac-small`` is
#: ``sac_small.yml``, the sac-her study's best recipe overall (SAC on the goal form without
#: relabelling, 10,000 throws; issue 25). Trained, evaluated and ranked as ``sac-her`` is;
#: not a search space of ``tune_sb3.py``.
GOAL_VARIANTS = {"sac-small": "sac-her"}
#: Every recipe ``sb3_compare.py`` trains.
ALL_ALGOS = ALGOS + GOAL_ALGOS + tuple(GOAL_VARIANTS)
HYPERPARAMS_DIR = Path(__file__).resolve().parent.parent / "hyperparams"
#: Evaluation goals of the tuning (Optuna's objective).
TUNING_EVAL_SEED = 20_000
#: Evaluation goals of the reported results (``sb3_compare.py``); never used in tuning.
EVAL_SEED = 30_000
#: Training seeds of the tuning; the reported runs use 0, 1, 2, ...
TUNING_TRAIN_SEED = 1_000


class RecipeError(ValueError):
    """A hyper-parameter file or entry that cannot be used."""


def _literal(node: ast.AST) -> Any:
    """A literal or a ``dict(k=v, ...)`` call: the subset of Python the zoo's
    ``policy_kwargs`` strings use (without ``nn.*`` activation names)."""
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict":
        if node.args:
            raise RecipeError("dict(...) takes keyword arguments only")
        return {kw.arg: _literal(kw.value) for kw in node.keywords}
    if isinstance(node, ast.List):
        return [_literal(e) for e in node.elts]
    if isinstance(node, ast.Tuple):
        return tuple(_literal(e) for e in node.elts)
    if isinstance(node, ast.Dict):
        return {_literal(k): _literal(v) for k, v in zip(node.keys, node.values)}  # type: ignore[arg-type]
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_literal(node.operand)
    raise RecipeError(f"unsupported expression in policy_kwargs: {ast.dump(node)}")


def parse_policy_kwargs(text: str | dict[str, Any]) -> dict[str, Any]:
    """``"dict(log_std_init=-1, net_arch=[64, 64])"`` → a dict (no ``eval``)."""
    if isinstance(text, dict):
        return text
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as err:
        raise RecipeError(f"policy_kwargs is not an expression: {text!r}") from err
    value = _literal(tree.body)
    if not isinstance(value, dict):
        raise RecipeError(f"policy_kwargs must be a dict(...): {text!r}")
    return value


def algorithm(name: str) -> str:
    """The algorithm a recipe name trains: the name, or a variant's (:data:`GOAL_VARIANTS`)."""
    return GOAL_VARIANTS.get(name, name)


def is_goal(name: str) -> bool:
    """Whether the recipe ``name`` is goal-conditioned (``throwlab/ThrowGoal-v0``)."""
    return algorithm(name) in GOAL_ALGOS


def recipe_path(algo: str, folder: Path = HYPERPARAMS_DIR) -> Path:
    """``<folder>/<algo>.yml``, ``-`` written ``_`` (``sac-her`` -> ``sac_her.yml``)."""
    return folder / f"{algo.replace('-', '_')}.yml"


def load_recipe(algo: str, path: Path | None = None) -> dict[str, Any]:
    """The ``throwlab/Throw-v0`` entry of ``hyperparams/<algo>.yml`` (or of ``path``); for
    a goal recipe (:data:`GOAL_ALGOS`) the ``throwlab/ThrowGoal-v0`` entry."""
    import yaml

    if algo not in ALL_ALGOS:
        raise RecipeError(f"unknown algorithm {algo!r}: use one of {', '.join(ALL_ALGOS)}")
    path = path or recipe_path(algo)
    env_id = GOAL_ENV_ID if is_goal(algo) else ENV_ID
    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict) or env_id not in data:
        raise RecipeError(f"{path}: no entry {env_id!r}")
    return dict(data[env_id])


def learning_rate(value: Any) -> Any:
    """A number, or ``lin_<x>``: the zoo's linear schedule from x (progress 1) to 0."""
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value[4:])
        return lambda progress: progress * start
    return float(value)


def make_model(
    algo: str, recipe: dict[str, Any], seed: int, **env_options: Any
) -> tuple[Any, int]:
    """The SB3 model of ``recipe`` on a fresh ``ThrowVecEnv`` (random goals, seeded ``seed``)
    and the recipe's training throws."""
    from stable_baselines3.common.noise import NormalActionNoise

    from throwlab.sb3 import ThrowVecEnv

    goal = is_goal(algo)
    r = dict(recipe)
    timesteps = int(float(r.pop("n_timesteps")))
    n_envs = int(r.pop("n_envs", 1))
    max_throws = int(r.pop("max_throws", 1))
    policy = r.pop("policy", "MultiInputPolicy" if goal else "MlpPolicy")
    # rl-baselines3-zoo's env_kwargs: the env's keywords (e.g. reward_clip) as dict(...).
    env_options = {**parse_policy_kwargs(r.pop("env_kwargs", "dict()")), **env_options}
    if "policy_kwargs" in r:
        r["policy_kwargs"] = parse_policy_kwargs(r["policy_kwargs"])
    if "learning_rate" in r:
        r["learning_rate"] = learning_rate(r["learning_rate"])
    if goal:
        from throwlab.sb3_goal import ThrowGoalVecEnv

        r.update(replay_buffer(r.pop("replay_buffer_class", "HerReplayBuffer"),
                               r.pop("replay_buffer_kwargs", "dict()")))
        venv: Any = ThrowGoalVecEnv(
            n_envs, goals="random", max_throws=max_throws, **env_options
        )
    else:
        venv = ThrowVecEnv(n_envs, goals="random", max_throws=max_throws, **env_options)
    venv.seed(seed)
    noise_type = r.pop("noise_type", None)
    noise_std = float(r.pop("noise_std", 0.1))
    if noise_type is not None:
        if noise_type != "normal":
            raise RecipeError(f"noise_type {noise_type!r}: only 'normal' is supported")
        dim = venv.action_space.shape[0]
        r["action_noise"] = NormalActionNoise(np.zeros(dim), noise_std * np.ones(dim))
    model = model_class(algo)(policy, venv, seed=seed, device="cpu", verbose=0, **r)
    return model, timesteps


def model_class(algo: str) -> Any:
    """The SB3 class of a recipe (``sac-her`` is SAC with a HER buffer, ``sac-small`` SAC)."""
    import stable_baselines3 as sb3

    classes = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3, "sac-her": sb3.SAC,
               "td3-her": sb3.TD3}
    if algorithm(algo) not in classes:
        raise RecipeError(f"unknown algorithm {algo!r}: use one of {', '.join(ALL_ALGOS)}")
    return classes[algorithm(algo)]


#: The replay buffers a goal recipe's ``replay_buffer_class`` may name.
BUFFERS = ("HerReplayBuffer", "RegionHerReplayBuffer", "DictReplayBuffer")


def replay_buffer(name: str, kwargs: str | dict[str, Any]) -> dict[str, Any]:
    """The SB3 arguments of a goal recipe's ``replay_buffer_class`` (:data:`BUFFERS`:
    ``HerReplayBuffer``, ``RegionHerReplayBuffer``: relabelled goals in G, or
    ``DictReplayBuffer``: no relabelling, no kwargs) and ``replay_buffer_kwargs``."""
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.buffers import DictReplayBuffer

    from throwlab.her import RegionHerReplayBuffer

    classes = {"HerReplayBuffer": HerReplayBuffer, "RegionHerReplayBuffer": RegionHerReplayBuffer,
               "DictReplayBuffer": DictReplayBuffer}
    if name not in classes:
        raise RecipeError(f"replay_buffer_class {name!r}: use one of {', '.join(BUFFERS)}")
    if name == "DictReplayBuffer":
        return {"replay_buffer_class": DictReplayBuffer}
    return {"replay_buffer_class": classes[name],
            "replay_buffer_kwargs": parse_policy_kwargs(kwargs)}


def is_goal_model(model: Any) -> bool:
    """Whether ``model`` is goal-conditioned (a dict observation space)."""
    from gymnasium import spaces

    return isinstance(getattr(model, "observation_space", None), spaces.Dict)


def vector_env(model: Any, n: int, **options: Any) -> Any:
    """The Gymnasium vector env of ``n`` throws for ``model``'s form (flat or goal)."""
    if is_goal_model(model):
        return throwlab.ThrowGoalVectorEnv(n, **options)
    return throwlab.ThrowVectorEnv(n, **options)


def evaluate(model: Any, n: int = 512, seed: int = EVAL_SEED, **env_options: Any) -> dict[str, Any]:
    """One deterministic throw at each of ``n`` random goals in G (see the module doc);
    ``errors_mm`` holds the n errors (inf: unmeasured)."""
    env = vector_env(model, n, goals="random", max_throws=1, **env_options)
    obs, _ = env.reset(seed=seed)
    action, _ = model.predict(obs, deterministic=True)
    _, _, _, _, info = env.step(action)
    errors = np.where(info["measured"], info["error_m"], np.inf) * 1000.0
    return {
        "median_error_mm": float(np.median(errors)),
        "p90_error_mm": float(np.percentile(errors, 90)),
        "miss_share": float(np.mean(~np.isfinite(errors))),
        "outside_actuator_share": float(np.mean(info["outside_actuator_region"])),
        "eval_throws": int(n),
        "errors_mm": errors,
    }


def evaluate_paper(model: Any, preset: str = "paper", seed: int = EVAL_SEED) -> list[float]:
    """Zero-shot error (mm) at the paper's two goals: the median of 10 deterministic throws
    at each (the policy does not learn during them; inf if unmeasured)."""
    out = []
    for goal in ((0.10, 0.30), (0.15, 0.35)):
        env = vector_env(model, 10, goals="fixed", goal=goal, max_throws=1, preset=preset)
        obs, _ = env.reset(seed=seed)
        action, _ = model.predict(obs, deterministic=True)
        _, _, _, _, info = env.step(action)
        errors = np.where(info["measured"], info["error_m"], np.inf) * 1000.0
        out.append(float(np.median(errors)))
    return out


def train_and_evaluate(
    algo: str,
    recipe: dict[str, Any],
    seed: int,
    timesteps: int | None = None,
    eval_throws: int = 512,
    eval_seed: int = EVAL_SEED,
) -> tuple[Any, dict[str, Any]]:
    """Trains ``recipe`` (for ``timesteps`` throws, or its ``n_timesteps``) and evaluates it."""
    model, budget = make_model(algo, recipe, seed)
    budget = budget if timesteps is None else int(timesteps)
    t0 = time.perf_counter()
    model.learn(total_timesteps=budget)
    wall = time.perf_counter() - t0
    result = evaluate(model, eval_throws, eval_seed)
    result.update(
        algo=algo,
        seed=seed,
        training_throws=int(model.num_timesteps),
        wall_seconds=round(wall, 2),
    )
    if not math.isfinite(result["median_error_mm"]):
        result["median_error_mm"] = None
    return model, result
