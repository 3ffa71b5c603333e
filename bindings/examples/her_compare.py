"""SAC with and without hindsight experience replay (HER) on the goal-conditioned form
``throwlab/ThrowGoal-v0`` (issue 25), with the recipe of ``bindings/hyperparams/sac_her.yml``
(its full-budget study's choice: 24 gradient steps per 8 throws, 'future' with 2 sampled
goals; the file's header), evaluated as ``sb3_compare.py`` evaluates:
one deterministic throw at each of 512 random goals of seed 30000 (``sb3_zoo.EVAL_SEED``;
the same goals as ``sb3_compare.py``'s), median and 90th percentile of ‖e‖ (a throw
without measurement counts as infinite).

    python bindings/examples/her_compare.py [--her future|final|episode|none] \
        [--region all|G] [--timesteps N] [--gradient-steps N] [--max-throws N] \
        [--seeds 0 1] [--eval-throws 512] [--json]

``--her none``: the same recipe with a plain ``DictReplayBuffer`` (no relabelling).
``--region G``: ``throwlab.her.RegionHerReplayBuffer``, relabelled goals restricted to G
(others fall back to the transition's own goal). ``--json``: the last line is one JSON
object (``median_error_mm``, ``p90_error_mm``, ``miss_share``, ``training_throws``,
``wall_seconds``, ``per_seed``).

Measured with ``sac_her.yml``'s first recipe, before its studies (issue 25, 2026-12-22:
sac.yml's SAC with 16 gradient steps per 8 throws; training seed 0, 10,000 throws, 512
goals of seed 30000; 2-core machine shared with other runs, so wall times are loose; the
study's paired comparison of relabelling on today's recipe is in ``sac_her.yml``'s header):

| variant | median mm | p90 mm | misses | training s |
|---|---|---|---|---|
| ``--her none`` (DictReplayBuffer) | 4.28 | 10.60 | 0 | 1110 |
| ``--her future`` (HerReplayBuffer, 80 % relabelled) | 3.67 | 11.64 | 0 | 1376 |
| ``--her future --region G`` (RegionHerReplayBuffer, relabelled goals in G) | 2.46 | 6.55 | 0 | 738 |

One seed each (issue 25's numbers at this budget: 3.2 / p90 11.7 without, 2.5 / p90 6.0
with HER): plain HER helps the median a little and not the tail; relabelling only with
goals in G roughly halves the tail. Commands:

    nice -n 10 python bindings/examples/her_compare.py --her none --timesteps 10000 --seeds 0 --json
    nice -n 10 python bindings/examples/her_compare.py --her future --timesteps 10000 --seeds 0 --json
    nice -n 10 python bindings/examples/her_compare.py --her future --region G --timesteps 10000 --seeds 0 --json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml

import throwlab

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sb3_zoo  # noqa: E402

ENV_ID = "throwlab/ThrowGoal-v0"
RECIPE = sb3_zoo.HYPERPARAMS_DIR / "sac_her.yml"


def load_recipe(path: Path = RECIPE) -> dict[str, Any]:
    """The ``throwlab/ThrowGoal-v0`` entry of ``sac_her.yml``."""
    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict) or ENV_ID not in data:
        raise sb3_zoo.RecipeError(f"{path}: no entry {ENV_ID!r}")
    return dict(data[ENV_ID])


def make_model(
    recipe: dict[str, Any],
    seed: int,
    her: str | None = None,
    region: str | None = None,
    gradient_steps: int | None = None,
    max_throws: int | None = None,
) -> tuple[Any, int]:
    """``sb3_zoo.make_model("sac-her", ...)`` of ``recipe`` with these overrides: ``her`` a
    goal selection strategy, or ``"none"`` for no relabelling (``DictReplayBuffer``);
    ``region`` ``"G"`` to relabel only with goals in G (``RegionHerReplayBuffer``), ``"all"``
    with any; ``gradient_steps`` per 8 throws; ``max_throws`` per training episode."""
    r = dict(recipe)
    buffer = r.get("replay_buffer_class", "HerReplayBuffer")
    kwargs = sb3_zoo.parse_policy_kwargs(r.get("replay_buffer_kwargs", "dict()"))
    if her == "none":
        buffer = "DictReplayBuffer"
    elif her is not None:
        kwargs.setdefault("n_sampled_goal", 4)
        kwargs["goal_selection_strategy"] = her
        buffer = "HerReplayBuffer" if buffer == "DictReplayBuffer" else buffer
    if region is not None and buffer != "DictReplayBuffer":
        buffer = "RegionHerReplayBuffer" if region == "G" else "HerReplayBuffer"
    r["replay_buffer_class"] = buffer
    r["replay_buffer_kwargs"] = kwargs
    if gradient_steps is not None:
        r["gradient_steps"] = gradient_steps
    if max_throws is not None:
        r["max_throws"] = max_throws
    return sb3_zoo.make_model("sac-her", r, seed)


def evaluate(model: Any, n: int = 512, seed: int = sb3_zoo.EVAL_SEED) -> dict[str, Any]:
    """``sb3_zoo.evaluate`` on the goal form: one deterministic throw at each of ``n``
    random goals (those of ``ThrowVectorEnv(n).reset(seed=seed)``)."""
    env = throwlab.ThrowGoalVectorEnv(n, goals="random", max_throws=1)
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


def variant_name(model: Any) -> str:
    """``sac``, ``sac-her-<strategy>`` or ``sac-her-<strategy>-G`` for the model's buffer."""
    buffer = model.replay_buffer
    if not hasattr(buffer, "goal_selection_strategy"):
        return "sac"
    name = f"sac-her-{buffer.goal_selection_strategy.name.lower()}"
    return name + ("-G" if type(buffer).__name__ == "RegionHerReplayBuffer" else "")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--her", choices=("future", "final", "episode", "none"),
                    help="goal selection strategy, or none (default: the recipe's)")
    ap.add_argument("--region", choices=("all", "G"),
                    help="relabelled goals anywhere or only in G (default: the recipe's)")
    ap.add_argument("--timesteps", type=int, help="training throws (default: the recipe's)")
    ap.add_argument("--gradient-steps", type=int, help="per 8 throws (default: the recipe's)")
    ap.add_argument("--max-throws", type=int, help="throws per training episode")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--eval-throws", type=int, default=512)
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--json", action="store_true", help="last line: the result as JSON")
    args = ap.parse_args()
    if any(not 0 <= s < 10_000 for s in args.seeds):
        ap.error("--seeds must be in 0..10000 (the evaluation goals use seed 30000)")
    torch.set_num_threads(args.threads)
    recipe = load_recipe()
    results, errors = [], []
    name = "sac"
    for seed in args.seeds:
        model, budget = make_model(
            recipe, seed, args.her, args.region, args.gradient_steps, args.max_throws
        )
        name = variant_name(model)
        t0 = time.perf_counter()
        model.learn(total_timesteps=budget if args.timesteps is None else args.timesteps)
        wall = time.perf_counter() - t0
        result = evaluate(model, args.eval_throws)
        errors.append(result.pop("errors_mm"))
        result.update(
            seed=seed, training_throws=int(model.num_timesteps), wall_seconds=round(wall, 1)
        )
        results.append(result)
        print(
            f"{name} seed {seed}: {result['training_throws']} throws in {wall:.0f} s; median "
            f"{result['median_error_mm']:.2f} mm, p90 {result['p90_error_mm']:.2f} mm, misses "
            f"{result['miss_share']:.3f}",
            flush=True,
        )
    e = np.concatenate(errors)
    summary = {
        "algo": name,
        "median_error_mm": float(np.median(e)),
        "p90_error_mm": float(np.percentile(e, 90)),
        "miss_share": float(np.mean(~np.isfinite(e))),
        "training_throws": results[0]["training_throws"],
        "gradient_steps": args.gradient_steps or recipe["gradient_steps"],
        "wall_seconds": round(sum(r["wall_seconds"] for r in results), 1),
        "per_seed": results,
    }
    print(
        f"{name}: median {summary['median_error_mm']:.2f} mm, "
        f"p90 {summary['p90_error_mm']:.2f} mm"
    )
    if args.json:
        print(json.dumps(summary))


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
