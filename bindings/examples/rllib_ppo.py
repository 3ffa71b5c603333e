"""RLlib PPO on throwlab with an SB3 recipe (``throwlab.rllib.ppo_config``; ``--recipe
tuned``, the default, is ``ppo.yml``'s with its learning rate falling to 0 at
``--timesteps``, ``--recipe hand`` the hand recipe of issue 13):
trains on random goals in G (one throw per episode) with ``--env-runners`` Ray actors,
measures the sampling throughput, and evaluates like ``sb3_compare.py``: one greedy throw
at each of 512 random goals of seed 30000 (``sb3_zoo.evaluate``), which training never
sees.

    python bindings/examples/rllib_ppo.py [--timesteps 200000] [--recipe tuned|hand] [--env-runners 2] \
        [--seed 0] [--address auto] [--num-cpus N] [--eval-throws 512] [--quiet]

``--address``: join a running Ray cluster (``ray start --head`` first; ``auto`` finds it)
instead of starting a local one with ``--num-cpus`` (default: the runners, at least 1).

Progress lines go to stdout every iteration (every 512 throws; ``--quiet``: every 10%).
The last line is one JSON object: ``median_error_mm`` and ``p90_error_mm`` (an unmeasured
throw counts as an infinite error; an error of inf is written as null), ``miss_share``,
``outside_actuator_share``, ``paper_goal_errors_mm`` (zero-shot, median of 10 greedy
throws at each paper goal, as ``sb3_compare.py``), ``training_throws`` (env steps sampled,
resets excluded), ``iterations``, ``wall_seconds`` (training, from the first ``train()``
call to the last), ``build_seconds`` (``build_algo``: starting the runners),
``throws_per_second`` (training_throws / wall_seconds: sampling and learning together),
``sample_throws_per_second`` (throws per second of the env runners' own sampling time,
``sample_seconds``: RLlib's ``env_runners/sample``, the mean over the runners),
``sampling_seconds`` and ``learner_seconds`` (the driver's time waiting for the samples
and in the learner update: RLlib's ``timers``),
``env_runners``, ``envs_per_runner``, ``seed``, ``ray``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import throwlab
import throwlab.rllib

sys.path.insert(0, str(Path(__file__).resolve().parent))
import learning_curves  # noqa: E402  (its checkpoints and CSV rows; needs no SB3)
import sb3_zoo  # noqa: E402  (the SB3 comparison's evaluation; needs no SB3)

MAX_TIMESTEPS = 100_000_000


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--timesteps", type=int, default=200_000, help="training throws")
    ap.add_argument("--recipe", choices=list(throwlab.rllib.RECIPES), default="tuned",
                    help="ppo.yml's tuned recipe (default) or the hand recipe")
    ap.add_argument("--env-runners", type=int, default=2, help="Ray env runner actors")
    ap.add_argument(
        "--envs-per-runner", type=int, help="environments per runner (default 16 // runners)"
    )
    ap.add_argument("--seed", type=int, default=0, help="training seed, 0..9999")
    ap.add_argument("--eval-throws", type=int, default=512)
    ap.add_argument("--address", help="Ray cluster address (e.g. auto, HEAD:6379)")
    ap.add_argument("--num-cpus", type=int, help="CPUs of the local Ray (no --address)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads of the learner")
    ap.add_argument("--quiet", action="store_true", help="progress every 10%% only")
    ap.add_argument(
        "--curve-out", type=Path,
        help="also score the greedy policy at learning_curves.py's checkpoints (the first "
        "iteration at or past each) and write them there as its curves-rllib-ppo.csv rows",
    )
    args = ap.parse_args(argv)
    if not 1 <= args.timesteps <= MAX_TIMESTEPS:
        ap.error(f"--timesteps must be in 1..={MAX_TIMESTEPS}")
    if not 0 <= args.env_runners <= 1024:
        ap.error("--env-runners must be in 0..=1024")
    per_runner = args.envs_per_runner
    if per_runner is not None and not 1 <= per_runner <= throwlab.MAX_NUM_ENVS:
        ap.error(f"--envs-per-runner must be in 1..={throwlab.MAX_NUM_ENVS}")
    if not 0 <= args.seed < 10_000:
        ap.error("--seed must be in 0..10000 (the evaluation goals use seed 30000)")
    # The evaluation is one vector env of --eval-throws environments.
    if not 1 <= args.eval_throws <= throwlab.MAX_NUM_ENVS:
        ap.error(f"--eval-throws must be in 1..={throwlab.MAX_NUM_ENVS}")
    if args.num_cpus is not None and not 1 <= args.num_cpus <= 4096:
        ap.error("--num-cpus must be in 1..=4096")
    if args.num_cpus is not None and args.address:
        ap.error("--num-cpus is for a local Ray; a cluster (--address) has its own CPUs")
    if not 1 <= args.threads <= 256:
        ap.error("--threads must be in 1..=256")
    return args


def finite(x: float, digits: int = 2) -> float | None:
    """``x`` rounded, or None if it is not finite (a time RLlib did not report, an error
    of inf where throws were not measured), so that the JSON line stays JSON."""
    return round(x, digits) if math.isfinite(x) else None


def train(args: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    """Builds the recipe and trains it for ``args.timesteps`` throws (at least)."""
    config = throwlab.rllib.ppo_config(
        args.env_runners, seed=args.seed, num_envs_per_env_runner=args.envs_per_runner,
        recipe=args.recipe, timesteps=args.timesteps,
    )
    t0 = time.perf_counter()
    algo = config.build_algo()
    build = time.perf_counter() - t0
    every = max(1, args.timesteps // 10) if args.quiet else 1
    throws = iterations = 0
    sample_time = sampling_time = learner_time = 0.0
    next_report = every
    points = learning_curves.checkpoints(args.timesteps) if args.curve_out else []
    curve: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    while throws < args.timesteps:
        result = algo.train()
        iterations += 1
        runners = result["env_runners"]
        throws = int(runners["num_env_steps_sampled_lifetime"])
        if points and throws >= points[0]:
            while points and throws >= points[0]:
                points.pop(0)
            scored = sb3_zoo.evaluate(throwlab.rllib.Policy.from_algorithm(algo),
                                      args.eval_throws, sb3_zoo.EVAL_SEED)
            curve.append(learning_curves.row("rllib-ppo", args.seed, throws, scored,
                                             time.perf_counter() - t0))
        sample_time += float(runners.get("sample", math.nan))
        timers = result.get("timers", {})
        sampling_time += float(timers.get("env_runner_sampling_timer", math.nan))
        learner_time += float(timers.get("learner_update_timer", math.nan))
        if throws >= next_report or throws >= args.timesteps:
            next_report = throws + every
            reward = runners.get("episode_return_mean", math.nan)
            elapsed = time.perf_counter() - t0
            print(
                f"iter {iterations:4d}  throws {throws:7d}  {elapsed:7.1f} s  "
                f"{throws / elapsed:6.0f} throws/s  mean reward {reward:7.2f} eps",
                flush=True,
            )
    wall = time.perf_counter() - t0
    if args.curve_out:
        learning_curves.write_rows(args.curve_out, curve)
    return algo, {
        "training_throws": throws,
        "iterations": iterations,
        "wall_seconds": round(wall, 2),
        "build_seconds": round(build, 2),
        "throws_per_second": round(throws / wall, 1),
        "sample_seconds": finite(sample_time),
        "sample_throws_per_second": (
            round(throws / sample_time, 1) if math.isfinite(sample_time) and sample_time else None
        ),
        "sampling_seconds": finite(sampling_time),
        "learner_seconds": finite(learner_time),
        "envs_per_runner": int(config.num_envs_per_env_runner),
    }


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    import ray
    import torch

    torch.set_num_threads(args.threads)
    if args.address:
        ray.init(address=args.address, include_dashboard=False)
    else:
        ray.init(num_cpus=args.num_cpus or max(1, args.env_runners), include_dashboard=False)
    try:
        algo, stats = train(args)
        policy = throwlab.rllib.Policy.from_algorithm(algo)
        result = sb3_zoo.evaluate(policy, args.eval_throws, sb3_zoo.EVAL_SEED)
        errors = result.pop("errors_mm")
        result["paper_goal_errors_mm"] = sb3_zoo.evaluate_paper(policy)
        algo.stop()
    finally:
        ray.shutdown()
    out = {
        "algo": "rllib-ppo",
        "median_error_mm": finite(result["median_error_mm"], 3),
        "p90_error_mm": finite(result["p90_error_mm"], 3),
        "miss_share": result["miss_share"],
        "outside_actuator_share": result["outside_actuator_share"],
        "eval_throws": result["eval_throws"],
        "paper_goal_errors_mm": [finite(e) for e in result["paper_goal_errors_mm"]],
        **stats,
        "env_runners": args.env_runners,
        "recipe": args.recipe,
        "seed": args.seed,
        "ray": ray.__version__,
    }
    print(
        f"rllib-ppo seed {args.seed}: {stats['training_throws']} throws in "
        f"{stats['wall_seconds']} s ({stats['throws_per_second']} throws/s, "
        f"{args.env_runners} env runners); median {out['median_error_mm']} mm, p90 "
        f"{out['p90_error_mm']} mm over {int(np.size(errors))} goals",
        flush=True,
    )
    print(json.dumps(out))


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
