"""stable-baselines3's PPO, SAC and TD3 on throwlab, each with its recipe from
``bindings/hyperparams/<algo>.yml`` (rl-baselines3-zoo format, tuned with Optuna by
``tune_sb3.py``): trained on random goals in G, evaluated on 512 deterministic throws at
random goals never used in training or tuning, and on the paper scenario (32 throws, goal
switch at throw 18). ``--algo sac-her td3-her``: the goal-conditioned recipes
(``sac_her.yml``, ``td3_her.yml``: ``throwlab/ThrowGoal-v0``, ``MultiInputPolicy``, a HER
replay buffer), evaluated on the same goals and the same paper episodes in the goal form;
``--algo sac-small``: ``sac_small.yml``, the small-budget recipe (SAC on the goal form
without relabelling, ``sb3_zoo.GOAL_VARIANTS``).

    python bindings/examples/sb3_compare.py [--algo ppo sac td3 sac-her td3-her sac-small] \
        [--timesteps N] [--eval-throws 512] [--seeds 0 1 2] [--json] [--out rows.jsonl] \
        [--episodes episodes.jsonl] [--preset paper] [--hyperparams DIR] \
        [--rust-learners virtual-goal model-inverse ...] [--no-sb3] \
        [--save DIR | --load DIR] [--board DIR [--board-seeds 32] \
        [--board-learners NAME ...] [--board-presets paper] [--board-scenarios ...]]

``--save DIR`` writes each trained model as ``DIR/sb3-<algo>-seed<s>.zip``; ``--load DIR``
loads those instead of training (their ``training_throws`` are the saved ones).
``--algo-seeds sac=0`` trains (or loads) ``sac`` with seed 0 only, the others with
``--seeds``.

``--board DIR``: the trained agents on the leaderboard (issue 25): each ``sb3-<algo>`` runs
as a Python learner (``throwlab.sb3_policy.SB3PolicyLearner``, its training throws
counted; the model of its k-th training seed of n throws the episodes of board seeds
``s`` with ``s % n == k``) on every scenario of ``--board-scenarios`` (default
all, ``throwlab.scenario_names()``) under ``--board-presets`` (default ``paper``), seeds
0..``--board-seeds``, beside the Rust learners ``--board-learners`` (default every one of
``throwlab.learner_names()``), ranked by ``throwlab.leaderboard`` and written to DIR as
the Rust board writes it (leaderboard.md, .json, .csv, index.html, figures).

``--timesteps`` overrides the recipe's ``n_timesteps`` (its documented budget).
``--json``: the last output line is one JSON object, the pooled result of the first
``--algo`` over its seeds: ``median_error_mm``, ``p90_error_mm``, ``miss_share``,
``outside_actuator_share`` (commands outside h_M, eq. 14), ``training_throws`` (per
seed), ``wall_seconds`` (training, summed over seeds), ``paper_goal_errors_mm`` (zero-shot,
median of the first 10 throws at each paper goal, per seed), ``per_seed`` and, with several
``--algo``, ``algos`` (the same object for each). The evaluation goals are those of seed
30000 (``sb3_zoo.EVAL_SEED``); tuning uses seed 20000.

``--out FILE`` writes one JSON row per (learner, seed) and paper episode, one per line:

    {"learner": "sb3-ppo", "scenario": "paper", "preset": "paper", "seed": 0,
     "training_throws": 200000, "errors_mm": [...per throw, null if not measured...],
     "throws_to_eps": [...per goal segment, 1-based, null if never within eps...],
     "final_error_mm": [...per goal segment: median error of its last 10 throws...],
     "random_goals": {...the evaluation above, for SB3 rows...}}

``--rust-learners`` adds rows of the Rust learners (``throwlab.learner_names()``) in the
same schema, run by the Rust runner (``throwlab.run_scenario``; ``training_throws`` is what
the learner spent before the episode, 0 for the model-based ones). Every paper episode,
SB3 or Rust, seeds the env's Rust RNG with 10000 + seed (``reset(options={"rust_seed":
...})``, the runner's seeding), and the metrics are computed by the same function here.
``--no-sb3`` skips the SB3 training (Rust rows only).

``--episodes FILE`` also writes every paper episode, SB3 or Rust, as the Rust runner's
``EpisodeLog`` (one JSON object per line, per-throw records as ``run_scenario`` returns
them), which ``throwlab leaderboard --external FILE`` ranks beside the Rust learners with
the leaderboard's own metrics (``training_throws`` counted). The Rust learners' episodes
are renamed ``py-<name>`` there (the leaderboard runs its own ``<name>``, and classes
``py-<name>`` as ``<name>``). SB3 episodes carry ``"learner_class": "rl"`` (SPEC §10), and
their record's ``u`` is the command with the simulated release time (there is no model),
``delta_u`` the change of the scaled command.

The policies are goal-conditioned and do not learn during an evaluation. A recipe trained
on one-throw episodes (``max_throws: 1``) never saw an observation after a throw, so in the
paper episode each throw is shown the observation of a first throw at its goal (the last
error, last action and progress set to their reset values): zero-shot.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from typing import Any

import sys
from pathlib import Path

import numpy as np
import torch

import throwlab

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sb3_zoo  # noqa: E402

EPS_MM = 5.0
PAPER_SWITCH = 18  # 1-based throw of the second goal
EVAL_SEED_OFFSET = 10_000  # Rust seed of evaluation episode `seed`: 10000 + seed


# The scale s of SPEC §9 for the scaled command change (alpha, beta, theta_s).
U_SCALE = (4000.0, 18.0 / 0.074, math.pi / 2)


def throw_record(throw: int, info: dict[str, Any], reward: float, previous: Any) -> dict[str, Any]:
    """One throw in the Rust runner's `ThrowRecord` form, from the env's info dict."""
    alpha, beta, theta_s = info["command"]
    release = info["release"]
    delta_u = (
        0.0
        if previous is None
        else math.sqrt(
            sum(((a - b) / s) ** 2 for a, b, s in zip(info["command"], previous, U_SCALE))
        )
    )
    return {
        "throw": throw,
        "segment": "goal-1" if throw < PAPER_SWITCH else "goal-2",
        "goal": list(info["goal"]),
        "command": {"alpha": alpha, "beta": beta, "theta_s": theta_s},
        "u": [alpha, beta, theta_s, release["time"] if release else 0.0],
        "delta_u": delta_u,
        "status": info["status"],
        "measured_apex": None if info["measured_apex"] is None else list(info["measured_apex"]),
        # ‖e‖ as Rust computes it (f64::hypot), in metres whatever the reward's form
        "error_norm": info["error_m"],
        "reward": float(reward),
        "saturated_ticks": int(info["saturated_ticks"]),
        "violation": bool(info["outside_actuator_region"]),
        "update_micros": 0.0,
    }


def first_throw_view(obs: Any, first: Any) -> Any:
    """The observation of a first throw at ``obs``'s goal (``first``: the reset one), flat
    or goal form."""
    if isinstance(obs, dict):
        return {
            "observation": first["observation"].copy(),
            "achieved_goal": first["achieved_goal"].copy(),
            "desired_goal": obs["desired_goal"],
        }
    return np.concatenate([obs[:2], first[2:]])


def evaluate(
    model: Any, preset: str, seed: int, zero_shot: bool
) -> tuple[list[float | None], list[dict[str, Any]]]:
    """Errors (mm) and throw records of one evaluation episode on the paper scenario (in the
    goal form for a goal-conditioned model); ``zero_shot``: every throw sees the
    observation of a first throw at its goal."""
    cls = throwlab.ThrowGoalEnv if sb3_zoo.is_goal_model(model) else throwlab.ThrowEnv
    env = cls(preset=preset, goals="paper", max_throws=32)
    obs, _ = env.reset(options={"rust_seed": EVAL_SEED_OFFSET + seed})
    first = {k: v.copy() for k, v in obs.items()} if isinstance(obs, dict) else obs.copy()
    errors: list[float | None] = []
    records: list[dict[str, Any]] = []
    done = False
    previous = None
    while not done:
        if zero_shot:
            obs = first_throw_view(obs, first)
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        e = info["error"]
        errors.append(None if e is None else 1000.0 * math.hypot(*e))
        records.append(throw_record(len(records) + 1, info, float(reward), previous))
        previous = info["command"]
        done = terminated or truncated
    return errors, records


def episode_log(
    learner: str,
    preset: str,
    seed: int,
    training_throws: int,
    throws: list[dict[str, Any]],
    learner_class: str | None = None,
) -> dict[str, Any]:
    """An evaluation episode in the Rust runner's `EpisodeLog` form. `learner_class`
    (SPEC §10: "model-based", "model-free", "black-box" or "rl") tells the leaderboard how
    to group a learner it does not know; left out when None, as the runner leaves it out
    (a `py-<name>` Rust learner is classed by its name)."""
    log: dict[str, Any] = {
        "learner": learner,
        "scenario": "paper",
        "preset": preset,
        "seed": EVAL_SEED_OFFSET + seed,
        "training_throws": training_throws,
        "throws": throws,
    }
    if learner_class is not None:
        log["learner_class"] = learner_class
    return log


def segment_metrics(errors: list[float | None]) -> tuple[list[int | None], list[float | None]]:
    segments = [errors[: PAPER_SWITCH - 1], errors[PAPER_SWITCH - 1 :]]
    to_eps: list[int | None] = []
    final: list[float | None] = []
    for seg in segments:
        hit = next((i + 1 for i, e in enumerate(seg) if e is not None and e <= EPS_MM), None)
        to_eps.append(hit)
        # an unmeasured throw counts as the worst error of the window
        tail = [math.inf if e is None else e for e in seg[-10:]]
        m = statistics.median(tail) if tail else math.inf
        final.append(None if math.isinf(m) else m)
    return to_eps, final


def rust_rows(
    name: str, preset: str, seeds: list[int]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Rows and episode logs of the Rust learner `name` on the paper scenario, per seed."""
    episodes = throwlab.run_scenario(
        name, "paper", preset, [EVAL_SEED_OFFSET + s for s in seeds]
    )
    rows = []
    logs = []
    for seed, ep in zip(seeds, episodes):
        logs.append(
            episode_log(f"py-{name}", preset, seed, int(ep["training_throws"]), ep["throws"])
        )
        errors = [
            None if t["error_norm"] is None else 1000.0 * t["error_norm"] for t in ep["throws"]
        ]
        to_eps, final = segment_metrics(errors)
        rows.append(
            {
                "learner": name,
                "scenario": "paper",
                "preset": preset,
                "seed": seed,
                "training_throws": int(ep["training_throws"]),
                "errors_mm": errors,
                "throws_to_eps": to_eps,
                "final_error_mm": final,
            }
        )
    return rows, logs


def pooled(results: list[dict[str, Any]], errors: list[np.ndarray]) -> dict[str, Any]:
    """The result over seeds: metrics of the pooled evaluation throws."""
    e = np.concatenate(errors)
    median = float(np.median(e))
    return {
        "algo": results[0]["algo"],
        "median_error_mm": median if math.isfinite(median) else None,
        "p90_error_mm": float(np.percentile(e, 90)),
        "miss_share": float(np.mean(~np.isfinite(e))),
        "outside_actuator_share": float(np.mean([r["outside_actuator_share"] for r in results])),
        "training_throws": results[0]["training_throws"],
        "wall_seconds": round(sum(r["wall_seconds"] for r in results), 1),
        "eval_throws": int(e.size),
        "seeds": [r["seed"] for r in results],
        "paper_goal_errors_mm": [r["paper_goal_errors_mm"] for r in results],
        "per_seed": results,
    }


def trained_model(
    algo: str, recipe: dict[str, Any], seed: int, args: argparse.Namespace
) -> tuple[Any, dict[str, Any]]:
    """The model of ``algo`` for ``seed`` (trained, or loaded with ``--load``) and its
    evaluation on the random goals (``sb3_zoo.train_and_evaluate``'s result)."""
    if args.load is None:
        model, result = sb3_zoo.train_and_evaluate(
            algo, recipe, seed, args.timesteps, args.eval_throws, sb3_zoo.EVAL_SEED
        )
    else:
        path = args.load / model_file(algo, seed)
        env = None
        if sb3_zoo.is_goal(algo):  # a HER buffer needs its env to load
            from throwlab.sb3_goal import ThrowGoalVecEnv

            env = ThrowGoalVecEnv(int(recipe.get("n_envs", 1)), goals="random",
                                  **policy_options(recipe))
        model = sb3_zoo.model_class(algo).load(path, env=env, device="cpu")
        result = sb3_zoo.evaluate(model, args.eval_throws, sb3_zoo.EVAL_SEED)
        result.update(algo=algo, seed=seed, training_throws=int(model.num_timesteps),
                      wall_seconds=0.0)
        if not math.isfinite(result["median_error_mm"]):
            result["median_error_mm"] = None
    if args.save is not None:
        args.save.mkdir(parents=True, exist_ok=True)
        model.save(args.save / model_file(algo, seed))
    return model, result


def model_file(algo: str, seed: int) -> str:
    """The file name of a saved model (``--save``, ``--load``)."""
    return f"sb3-{algo}-seed{seed}.zip"


def policy_options(recipe: dict[str, Any]) -> dict[str, Any]:
    """The env options a recipe's policy was trained with (``sb3_zoo.make_model``'s env:
    the RL defaults and the recipe's ``max_throws``)."""
    return {"max_throws": int(recipe.get("max_throws", 1))}


def write_board(
    out: Path, policies: list[tuple[str, list[Any], dict[str, Any]]], args: argparse.Namespace
) -> Any:
    """``throwlab.leaderboard`` of the trained policies (name, one model per training seed,
    env options) beside the Rust learners, written to ``out``."""
    from throwlab.sb3_policy import SB3PolicyLearner

    learners = [
        SB3PolicyLearner(models, name=name, env_options=options)
        for name, models, options in policies
    ]
    board = throwlab.leaderboard(
        args.board_learners,
        args.board_scenarios,
        args.board_presets,
        args.board_seeds,
        python_learners=learners,
        out=out,
    )
    print(f"board: {board.episodes} episodes in {board.wall_seconds:.1f} s, written to {out}")
    return board


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--algo", nargs="+", choices=sb3_zoo.ALL_ALGOS, default=list(sb3_zoo.ALGOS)
    )
    ap.add_argument("--timesteps", type=int, help="training throws (default: the recipe's)")
    ap.add_argument("--eval-throws", type=int, default=512)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--json", action="store_true", help="last line: the result as JSON")
    ap.add_argument("--out", help="JSON-lines file of rows to write")
    ap.add_argument("--hyperparams", type=Path, default=sb3_zoo.HYPERPARAMS_DIR,
                    help="folder of <algo>.yml recipes")
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument(
        "--rust-learners",
        nargs="*",
        default=[],
        choices=throwlab.learner_names(),
        metavar="NAME",
        help=f"also rows of these Rust learners (of {', '.join(throwlab.learner_names())})",
    )
    ap.add_argument("--no-sb3", action="store_true", help="skip the SB3 algorithms")
    ap.add_argument(
        "--episodes",
        help="also write every paper episode as an EpisodeLog JSON line "
        "(for `throwlab leaderboard --external`)",
    )
    ap.add_argument(
        "--algo-seeds", nargs="+", default=[], metavar="ALGO=S,S",
        help="training seeds of one --algo instead of --seeds (e.g. sac=0)",
    )
    ap.add_argument("--save", type=Path, help="folder to save each trained model in")
    ap.add_argument("--load", type=Path, help="folder of saved models: load, do not train")
    ap.add_argument("--board", type=Path, help="write a leaderboard of the agents here")
    ap.add_argument("--board-seeds", type=int, default=32, help="leaderboard seeds 0..N")
    ap.add_argument("--board-learners", nargs="*", choices=throwlab.learner_names(),
                    metavar="NAME", help="Rust learners on the board (default: all)")
    ap.add_argument("--board-presets", nargs="+", default=["paper"])
    ap.add_argument("--board-scenarios", nargs="+", choices=throwlab.scenario_names(),
                    help="default: every scenario")
    args = ap.parse_args()
    if args.board is not None and args.no_sb3:
        ap.error("--board ranks the SB3 agents: drop --no-sb3")
    if args.load is not None and args.timesteps is not None:
        ap.error("--timesteps trains; --load does not: give one of them")
    if args.board_seeds < 1:
        ap.error("--board-seeds must be at least 1")
    if args.timesteps is not None and not 1 <= args.timesteps <= 100_000_000:
        ap.error("--timesteps must be in 1..=100000000")
    # The evaluation is one vector env of --eval-throws environments.
    if not 1 <= args.eval_throws <= throwlab.MAX_NUM_ENVS:
        ap.error(f"--eval-throws must be in 1..={throwlab.MAX_NUM_ENVS}")
    algo_seeds: dict[str, list[int]] = {}
    for item in args.algo_seeds:
        algo, sep, seeds = item.partition("=")
        try:
            algo_seeds[algo] = [int(x) for x in seeds.split(",")]
        except ValueError:
            ap.error(f"--algo-seeds {item!r}: give ALGO=S,S,... with integer seeds")
        if not sep or algo not in args.algo:
            ap.error(f"--algo-seeds {item!r}: give ALGO=S,S,... for an ALGO of --algo")
    if any(not 0 <= s < 10_000 for s in args.seeds + sum(algo_seeds.values(), [])):
        ap.error("--seeds must be in 0..10000 (the evaluation goals use seed 30000)")
    torch.set_num_threads(args.threads)
    rows = []
    logs: list[dict[str, Any]] = []
    for name in args.rust_learners:
        name_rows, name_logs = rust_rows(name, args.preset, args.seeds)
        logs.extend(name_logs)
        for row in name_rows:
            rows.append(row)
            print(
                f"{name} seed {row['seed']}: throws_to_eps {row['throws_to_eps']}, "
                f"final_error_mm {[None if f is None else round(f, 1) for f in row['final_error_mm']]}",
                flush=True,
            )
    summaries = []
    policies: list[tuple[str, list[Any], dict[str, Any]]] = []
    for algo in [] if args.no_sb3 else args.algo:
        recipe = sb3_zoo.load_recipe(algo, sb3_zoo.recipe_path(algo, args.hyperparams))
        zero_shot = int(recipe.get("max_throws", 1)) == 1
        results, errors, models = [], [], []
        for seed in algo_seeds.get(algo, args.seeds):
            model, result = trained_model(algo, recipe, seed, args)
            models.append(model)
            errors.append(result.pop("errors_mm"))
            result["paper_goal_errors_mm"] = sb3_zoo.evaluate_paper(model, args.preset)
            results.append(result)
            learner = f"sb3-{algo}"
            paper_errors, records = evaluate(model, args.preset, seed, zero_shot)
            logs.append(
                episode_log(
                    learner, args.preset, seed, int(model.num_timesteps), records, "rl"
                )
            )
            to_eps, final = segment_metrics(paper_errors)
            rows.append(
                {
                    "learner": learner,
                    "scenario": "paper",
                    "preset": args.preset,
                    "seed": seed,
                    "training_throws": int(model.num_timesteps),
                    "errors_mm": paper_errors,
                    "throws_to_eps": to_eps,
                    "final_error_mm": final,
                    "random_goals": result,
                }
            )
            print(
                f"{learner} seed {seed}: {result['training_throws']} throws in "
                f"{result['wall_seconds']:.1f} s; random goals: median "
                f"{result['median_error_mm']} mm, p90 {result['p90_error_mm']:.1f} mm, "
                f"misses {result['miss_share']:.3f}, outside h_M "
                f"{result['outside_actuator_share']:.3f}; paper: throws_to_eps {to_eps}, "
                f"final_error_mm {[None if f is None else round(f, 1) for f in final]}",
                flush=True,
            )
        summaries.append(pooled(results, errors))
        policies.append((f"sb3-{algo}", models, policy_options(recipe)))
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            for row in rows:
                f.write(json.dumps(row) + "\n")
        print(f"wrote {len(rows)} rows to {args.out}")
    if args.episodes:
        with open(args.episodes, "w", encoding="utf-8") as f:
            for log in logs:
                f.write(json.dumps(log) + "\n")
        print(f"wrote {len(logs)} episodes to {args.episodes}")
    for summary in summaries:
        print(
            f"{summary['algo']}: median {summary['median_error_mm']} mm, p90 "
            f"{summary['p90_error_mm']:.1f} mm over {summary['eval_throws']} throws "
            f"({len(summary['seeds'])} seeds), misses {summary['miss_share']:.3f}",
            flush=True,
        )
    if args.board is not None:
        write_board(args.board, policies, args)
    if args.json and summaries:
        head = dict(summaries[0])
        if len(summaries) > 1:
            head["algos"] = {s["algo"]: s for s in summaries}
        print(json.dumps(head))


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
