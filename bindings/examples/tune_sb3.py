"""Tunes a stable-baselines3 recipe for throwlab with Optuna, as rl-baselines3-zoo does
(TPE sampler, median pruner on intermediate evaluations), and writes it in the zoo's
format to ``bindings/hyperparams/<algo>.yml``:

    python bindings/examples/tune_sb3.py --algo ppo --trials 40 --trial-throws 30000 \
        --budget 200000 [--sampler-seed 0] [--timeout S] [--storage sqlite:///s.db] \
        [--out bindings/hyperparams/ppo.yml]

The first trial is the hand recipe (``BASELINES``; with ``--no-hand-recipe`` the first line
of ``--enqueue``, e.g. an earlier study's choice); the study stops after ``--trials``
trials or once ``--timeout`` seconds have passed (the trial running then completes).
With ``--storage`` a study can be resumed; ``--trials 0`` only writes the best trial of
the stored study (e.g. after stopping it by hand).

Seeds: trial k trains with seed 1000 + k (env i of a ``ThrowVecEnv`` seeded 1000 + k + i)
and is scored on 256 deterministic throws at random goals of seed 20000; the reported
results (``sb3_compare.py``) train with seeds 0, 1, 2 and evaluate at the goals of seed
30000, so tuning never sees the evaluation goals. The objective is the median ‖e‖ (mm) of
those throws, an unmeasured throw counting as infinite, evaluated 4 times during the
trial (each a pruning point). γ = 0 is fixed, not searched: one throw is one episode, a
contextual bandit (SPEC §10).

The file written holds the best trial's hyper-parameters with ``n_timesteps`` set to
``--budget``, and a comment with the study (trials, sampler seed, best score, command);
``<out>.trials.csv`` beside it lists every trial.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import torch
from stable_baselines3.common.callbacks import BaseCallback

sys.path.insert(0, str(Path(__file__).resolve().parent))
import her_compare  # noqa: E402
import sb3_zoo  # noqa: E402

#: What can be tuned: the zoo's algorithms on ``Throw-v0`` and SAC and TD3 with hindsight
#: relabelling on ``ThrowGoal-v0`` (``sac-her``, ``td3-her``: recipes ``sac_her.yml``,
#: ``td3_her.yml``).
ALGOS = (*sb3_zoo.ALGOS, *sb3_zoo.GOAL_ALGOS)

NETS = {"small": "[64, 64]", "mid": "[128, 128]", "medium": "[256, 256]"}

#: The first trial of each study: the hand recipes (PPO: bindings/tests/test_rl_learns.py).
BASELINES: dict[str, dict[str, Any]] = {
    "ppo": {"net_arch": "small", "learning_rate": 1e-3, "lr_schedule": "constant",
            "log_std_init": -1.0, "n_envs": 16, "n_steps": 32, "batch_size": 256,
            "n_epochs": 10, "clip_range": 0.2},
    "sac": {"net_arch": "medium", "learning_rate": 3e-4, "lr_schedule": "constant",
            "n_envs": 16, "batch_size": 256, "gradient_steps": 1, "tau": 0.005,
            "ent_coef": "auto", "target_entropy": -3.0},
    "td3": {"net_arch": "medium", "learning_rate": 1e-3, "lr_schedule": "constant",
            "n_envs": 16, "batch_size": 256, "gradient_steps": 1, "tau": 0.005,
            "noise_std": 0.1, "policy_delay": 2},
    # sac_her.yml before its study (issue 25: sac.yml's SAC, 16 gradient steps per 8 throws).
    "sac-her": {"net_arch": "medium", "learning_rate": 1.07e-3, "lr_schedule": "linear",
                "batch_size": 512, "learning_starts": 1000, "gradient_steps": 16,
                "tau": 0.01, "target_entropy": -12.0, "buffer": "her", "n_sampled_goal": 4,
                "reward_clip": 20.0},
    # td3_her.yml before its study: td3.yml's TD3 with sac_her.yml's former HER and ratio.
    "td3-her": {"net_arch": "medium", "learning_rate": 2.96e-4, "lr_schedule": "constant",
                "batch_size": 512, "learning_starts": 1000, "gradient_steps": 16,
                "tau": 0.02, "noise_std": 0.1, "policy_delay": 2, "buffer": "her",
                "n_sampled_goal": 4, "reward_clip": 20.0},
}


def recipe_file(algo: str) -> str:
    """The recipe's file name in ``bindings/hyperparams``."""
    return f"{algo.replace('-', '_')}.yml"


def env_id(algo: str) -> str:
    """The gymnasium id the recipe is keyed by."""
    return her_compare.ENV_ID if algo in sb3_zoo.GOAL_ALGOS else sb3_zoo.ENV_ID


def build(algo: str, recipe: dict[str, Any], seed: int) -> Any:
    """The untrained model of ``recipe`` with training seed ``seed``."""
    return sb3_zoo.make_model(algo, recipe, seed)[0]


def score(algo: str, model: Any, n: int = 256) -> float:
    """The tuning score: median ‖e‖ (mm) at ``n`` goals of the tuning evaluation seed."""
    evaluate = her_compare.evaluate if algo in sb3_zoo.GOAL_ALGOS else sb3_zoo.evaluate
    return float(evaluate(model, n, sb3_zoo.TUNING_EVAL_SEED)["median_error_mm"])


#: The goal algorithms' replay buffers: HER relabelling with any measured apex, HER relabelling only
#: with apexes in G (``throwlab.her.RegionHerReplayBuffer``), no relabelling.
HER_BUFFERS = {"her": "HerReplayBuffer", "her-G": "RegionHerReplayBuffer",
               "none": "DictReplayBuffer"}


def sample_her(trial: optuna.Trial, r: dict[str, Any], net: str, algo: str = "sac-her") -> None:
    """The goal algorithms' space: the update-to-data ratio, the start of learning and the
    relabelling searched (issue 25: the ratio and relabelling only in G were what helped),
    with SAC's target entropy (``sac-her``) or TD3's exploration noise and policy delay
    (``td3-her``, as in ``td3``'s space).

    Widened after the first study (18 trials of 2,000 throws, sac_small.yml's header), which
    found that learning from throw 100 (vs 1000) and 2 updates per throw mattered and put its
    best learning rate (2.58e-3) near the top of the range: ``learning_starts`` also 25 and
    50, ``gradient_steps`` also 24 (3 updates per throw; 32 with a learning rate of 2e-3
    diverged), the learning rate up to 4e-3 (3e-3 before; :func:`sample`). Every earlier
    choice is kept, so the space still holds the first study's trials."""
    buffer = trial.suggest_categorical("buffer", list(HER_BUFFERS))
    r.update(
        policy="MultiInputPolicy",
        n_envs=8,
        batch_size=trial.suggest_categorical("batch_size", [128, 256, 512]),
        buffer_size=100_000,
        learning_starts=trial.suggest_categorical("learning_starts",
                                                  [25, 50, 100, 250, 500, 1000]),
        train_freq=1,
        gradient_steps=trial.suggest_categorical("gradient_steps", [4, 8, 16, 24, 32]),
        tau=trial.suggest_categorical("tau", [0.005, 0.01, 0.02, 0.05]),
        policy_kwargs=f"dict(net_arch={net})",
        replay_buffer_class=HER_BUFFERS[buffer],
    )
    if algo == "td3-her":
        r["noise_type"] = "normal"
        r["noise_std"] = trial.suggest_categorical("noise_std", [0.02, 0.05, 0.1, 0.2])
        r["policy_delay"] = trial.suggest_categorical("policy_delay", [1, 2])
    else:
        r["ent_coef"] = "auto"
        r["target_entropy"] = trial.suggest_categorical("target_entropy", [-6.0, -12.0, -18.0])
    # The ε reward's clip (20 ε = 10 cm by default): early throws land far from every goal
    # asked, and a clip of 20 gives them all the same reward.
    clip = trial.suggest_categorical("reward_clip", [20.0, 100.0, 1000.0])
    if clip != 20.0:
        r["env_kwargs"] = f"dict(reward_clip={clip})"
    if buffer != "none":
        k = trial.suggest_categorical("n_sampled_goal", [1, 2, 4, 8])
        r["replay_buffer_kwargs"] = f"dict(goal_selection_strategy='future', n_sampled_goal={k})"


def sample(algo: str, trial: optuna.Trial) -> dict[str, Any]:
    """One recipe of the search space of ``algo`` (the zoo's spaces, narrowed to a bandit)."""
    net = NETS[trial.suggest_categorical("net_arch", list(NETS))]
    # The goal algorithms' range reaches 4e-3 (sample_her's docstring: the sac-her study's
    # best was 2.58e-3).
    high = 4e-3 if algo in sb3_zoo.GOAL_ALGOS else 3e-3
    lr = trial.suggest_float("learning_rate", 1e-4, high, log=True)
    schedule = trial.suggest_categorical("lr_schedule", ["constant", "linear"])
    r: dict[str, Any] = {
        "policy": "MlpPolicy",
        "max_throws": 1,
        "gamma": 0.0,
        "learning_rate": f"lin_{lr:.3g}" if schedule == "linear" else float(f"{lr:.3g}"),
    }
    if algo == "ppo":
        log_std = trial.suggest_float("log_std_init", -3.0, -0.5)
        r.update(
            n_envs=trial.suggest_categorical("n_envs", [8, 16, 32]),
            n_steps=trial.suggest_categorical("n_steps", [16, 32, 64, 128]),
            batch_size=trial.suggest_categorical("batch_size", [128, 256, 512]),
            n_epochs=trial.suggest_categorical("n_epochs", [5, 10]),
            clip_range=trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3]),
            gae_lambda=1.0,
            policy_kwargs=f"dict(log_std_init={log_std:.3g}, net_arch={net})",
        )
        if r["batch_size"] > r["n_envs"] * r["n_steps"]:
            r["batch_size"] = r["n_envs"] * r["n_steps"]
    elif algo in sb3_zoo.GOAL_ALGOS:
        sample_her(trial, r, net, algo)
    else:
        r.update(
            n_envs=trial.suggest_categorical("n_envs", [8, 16, 32]),
            batch_size=trial.suggest_categorical("batch_size", [128, 256, 512]),
            buffer_size=100_000,
            learning_starts=1000,
            train_freq=1,
            gradient_steps=trial.suggest_categorical("gradient_steps", [1, 2]),
            tau=trial.suggest_categorical("tau", [0.005, 0.01, 0.02]),
            policy_kwargs=f"dict(net_arch={net})",
        )
        if algo == "sac":
            # Throwing to 5 mm needs σ ≈ 0.0025 in the strong direction of the action
            # (issue 13): SAC's default target entropy −dim(A) = −3 keeps σ near 0.1, so
            # lower targets and small fixed coefficients are in the space.
            r["ent_coef"] = trial.suggest_categorical(
                "ent_coef", ["auto", "auto_0.1", "0.001", "0.0001"]
            )
            if r["ent_coef"].startswith("auto"):
                r["target_entropy"] = trial.suggest_categorical(
                    "target_entropy", [-3.0, -6.0, -12.0]
                )
            else:
                r["ent_coef"] = float(r["ent_coef"])
        else:
            r["noise_type"] = "normal"
            r["noise_std"] = trial.suggest_categorical("noise_std", [0.02, 0.05, 0.1, 0.2])
            r["policy_delay"] = trial.suggest_categorical("policy_delay", [1, 2])
    return r


class Evaluations(BaseCallback):
    """Scores the policy at `checkpoints` training throws and reports to the trial."""

    def __init__(self, algo: str, trial: optuna.Trial, checkpoints: list[int]) -> None:
        super().__init__()
        self.algo = algo
        self.trial = trial
        self.checkpoints = checkpoints
        self.step = 0
        self.last = math.inf
        self.pruned = False

    def _on_step(self) -> bool:
        if self.step < len(self.checkpoints) and self.num_timesteps >= self.checkpoints[self.step]:
            self.last = score(self.algo, self.model)
            self.trial.report(min(self.last, 1e6), self.step)
            self.step += 1
            if self.trial.should_prune():
                self.pruned = True
                return False
        return True


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--algo", choices=ALGOS, required=True)
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--trial-throws", type=int, default=50_000)
    ap.add_argument("--budget", type=int, default=200_000, help="n_timesteps written")
    ap.add_argument("--sampler-seed", type=int, default=0)
    ap.add_argument("--out", type=Path, help="default: bindings/hyperparams/<algo>.yml")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--timeout", type=float, help="stop starting trials after this many seconds")
    ap.add_argument("--storage", help="Optuna storage URL (e.g. sqlite:///study.db) to resume")
    ap.add_argument(
        "--enqueue",
        type=Path,
        help="JSON-lines file of Optuna parameter sets to try after the hand recipe, in "
        "order (e.g. the best settings of a proxy study on the tuning seeds); a new study only",
    )
    ap.add_argument(
        "--no-hand-recipe",
        action="store_true",
        help="start with the --enqueue trials, not the hand recipe (BASELINES): the first "
        "line is trial 0, e.g. the recipe an earlier study chose",
    )
    ap.add_argument(
        "--rescore",
        type=int,
        metavar="K",
        help="after the study: train its K best trials again with the tuning seeds "
        f"{1_000 + 100} and {1_000 + 101} (--parallel processes) and choose by the mean "
        "score over the three seeds; one training seed per trial is noisy (the same recipe "
        "scores 3-7 mm on different seeds)",
    )
    ap.add_argument(
        "--rescore-where",
        metavar="PARAM=V[,V...]",
        help="rescore (and choose from) only the trials whose PARAM is one of the values, "
        "e.g. buffer=her,her-G: the best relabelling recipe of a study whose space also "
        "holds none",
    )
    ap.add_argument("--parallel", type=int, default=2, help="processes of --rescore")
    args = ap.parse_args()
    if args.rescore_where is not None:
        param, sep, values = args.rescore_where.partition("=")
        if not sep or not param or not values:
            ap.error(f"--rescore-where {args.rescore_where!r}: give PARAM=V[,V...]")
        if not args.rescore:
            ap.error("--rescore-where needs --rescore K")
        args.rescore_where = (param, values.split(","))
    if not 0 <= args.trials <= 1000 or not 1000 <= args.trial_throws <= 10_000_000:
        ap.error("--trials must be in 0..=1000 and --trial-throws in 1000..=10000000")
    if args.trials == 0 and not args.storage:
        ap.error("--trials 0 writes the best trial of a stored study: give --storage")
    if args.no_hand_recipe and not args.enqueue:
        ap.error("--no-hand-recipe needs --enqueue (the trials to start with)")
    torch.set_num_threads(args.threads)
    out = args.out or sb3_zoo.HYPERPARAMS_DIR / recipe_file(args.algo)
    checkpoints = [args.trial_throws * k // 4 for k in (1, 2, 3, 4)]

    def objective(trial: optuna.Trial) -> float:
        recipe = sample(args.algo, trial)
        recipe["n_timesteps"] = args.trial_throws
        seed = sb3_zoo.TUNING_TRAIN_SEED + trial.number
        model = build(args.algo, recipe, seed)
        callback = Evaluations(args.algo, trial, checkpoints)
        t0 = time.perf_counter()
        model.learn(total_timesteps=args.trial_throws, callback=callback)
        wall = round(time.perf_counter() - t0, 1)
        trial.set_user_attr("seed", seed)
        trial.set_user_attr("wall_s", wall)
        trial.set_user_attr("last_score_mm", callback.last)
        print(f"trial {trial.number}: {callback.last:.2f} mm"
              f"{' (pruned)' if callback.pruned else ''} in {wall} s {trial.params}",
              flush=True)
        if callback.pruned:
            raise optuna.TrialPruned()
        return callback.last

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=f"throwlab-{args.algo}",
        storage=args.storage,
        load_if_exists=True,
        direction="minimize",
        sampler=optuna.samplers.TPESampler(seed=args.sampler_seed, n_startup_trials=8),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=8, n_warmup_steps=1),
    )
    if not study.trials:
        # The first trial is the hand recipe (SPEC §10's γ = 0 and issue 13's log σ₀ = −1),
        # so the result is never worse than it on the tuning score (with --no-hand-recipe:
        # than the first enqueued trial).
        if not args.no_hand_recipe:
            study.enqueue_trial(BASELINES[args.algo])
        if args.enqueue:
            import json

            for line in args.enqueue.read_text(encoding="utf-8").splitlines():
                if line.strip():
                    study.enqueue_trial(json.loads(line))
    if args.trials > 0:
        study.optimize(objective, n_trials=args.trials, timeout=args.timeout)
    elif not any(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials):
        ap.error(f"the stored study throwlab-{args.algo} has no complete trial")
    trials = len(study.trials)
    best = study.best_trial
    best_score = float(best.value)
    rescored = ""
    if args.rescore:
        best, best_score, rescored = rescore(args, study, out)
    recipe = sample(args.algo, optuna.trial.FixedTrial(best.params))
    recipe = {"n_timesteps": float(args.budget), **recipe}
    write_recipe(out, args, recipe, best_score, best.number, trials, rescored)
    # Every trial of the study (a resumed study's earlier runs included).
    rows = [
        {"trial": t.number, "state": t.state.name,
         "score_mm": t.value if t.value is not None else (
             list(t.intermediate_values.values())[-1] if t.intermediate_values else None),
         "seed": t.user_attrs.get("seed"), "wall_s": t.user_attrs.get("wall_s"), **t.params}
        for t in study.trials
    ]
    with open(str(out) + ".trials.csv", "w", newline="", encoding="utf-8") as f:
        keys = list(dict.fromkeys(k for row in rows for k in row))
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    print(f"best trial {best.number}: {best.value:.2f} mm; wrote {out}")


RESCORE_SEEDS = (sb3_zoo.TUNING_TRAIN_SEED + 100, sb3_zoo.TUNING_TRAIN_SEED + 101)

# The parameters whose choices are strings ("0.001" is one of SAC's ent_coef choices, not
# a number); every other parameter is an int where its cell has no point, else a float.
STRING_PARAMS = frozenset({"net_arch", "lr_schedule", "buffer", "ent_coef"})
RECORD_COLUMNS = ("trial", "state", "score_mm", "seed", "wall_s")


def trial_params(row: dict[str, str]) -> dict[str, Any]:
    """A row of ``<out>.trials.csv`` back as the trial's parameters, typed as the space
    draws them, so that ``sample(algo, FixedTrial(...))`` replays it; an empty cell (a
    parameter the trial did not draw) is left out."""
    params: dict[str, Any] = {}
    for name, cell in row.items():
        if name in RECORD_COLUMNS or cell == "":
            continue
        if name in STRING_PARAMS:
            params[name] = cell
        else:
            try:
                params[name] = int(cell)
            except ValueError:
                params[name] = float(cell)
    return params


def rescored_choice(trials_csv: Path, rescore_csv: Path) -> tuple[dict[str, str], list[float]]:
    """The trial a study's rescore chose (the lowest mean over its seeds in
    ``<out>.rescore.csv``, as :func:`rescore` chooses): its row of ``<out>.trials.csv``
    and its scores, its own seed's first."""
    scores: dict[str, list[float]] = {}
    with open(rescore_csv, encoding="utf-8") as f:
        for r in csv.DictReader(f):
            scores.setdefault(r["trial"], []).append(float(r["score_mm"]))
    chosen = min(scores, key=lambda t: sum(scores[t]) / len(scores[t]))
    with open(trials_csv, encoding="utf-8") as f:
        row = next(r for r in csv.DictReader(f) if r["trial"] == chosen)
    return row, scores[chosen]



def score_recipe(algo: str, params: dict[str, Any], seed: int, throws: int) -> float:
    """The tuning score (median mm at 256 goals of the tuning evaluation seed) of the
    recipe ``params`` trained ``throws`` throws with ``seed``."""
    torch.set_num_threads(1)
    recipe = sample(algo, optuna.trial.FixedTrial(params))
    recipe["n_timesteps"] = throws
    model = build(algo, recipe, seed)
    model.learn(total_timesteps=throws)
    return score(algo, model)


def rescore(
    args: argparse.Namespace, study: optuna.Study, out: Path
) -> tuple[optuna.trial.FrozenTrial, float, str]:
    """The best of the study's ``args.rescore`` best trials (those of ``--rescore-where``
    only, when given) by the mean tuning score over their own seed and
    :data:`RESCORE_SEEDS`; writes ``<out>.rescore.csv``."""
    import concurrent.futures
    import multiprocessing

    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if args.rescore_where is not None:
        param, values = args.rescore_where
        done = [t for t in done if str(t.params.get(param)) in values]
        if not done:
            raise SystemExit(f"--rescore-where {param}={','.join(values)}: no complete trial "
                             "of the study has it")
    top = sorted(done, key=lambda t: float(t.value))[: args.rescore]
    jobs = [(t, seed) for t in top for seed in RESCORE_SEEDS]
    with concurrent.futures.ProcessPoolExecutor(
        args.parallel, mp_context=multiprocessing.get_context("spawn")
    ) as pool:
        scores = list(pool.map(
            score_recipe, [args.algo] * len(jobs), [t.params for t, _ in jobs],
            [s for _, s in jobs], [args.trial_throws] * len(jobs),
        ))
    means = {}
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(str(out) + ".rescore.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["trial", "training_seed", "score_mm"])
        for t in top:
            own = [float(t.value)] + [x for (tt, _), x in zip(jobs, scores) if tt is t]
            w.writerow([t.number, t.user_attrs.get("seed"), t.value])
            for (tt, seed), x in zip(jobs, scores):
                if tt is t:
                    w.writerow([t.number, seed, x])
            means[t.number] = sum(own) / len(own)
            print(f"trial {t.number}: {', '.join(f'{x:.2f}' for x in own)} mm, "
                  f"mean {means[t.number]:.2f}", flush=True)
    chosen = min(top, key=lambda t: means[t.number])
    where = ("" if args.rescore_where is None else
             f" with {args.rescore_where[0]} in {{{', '.join(args.rescore_where[1])}}}")
    note = (f"# Rescored: the {len(top)} best trials{where}, also trained with seeds "
            f"{RESCORE_SEEDS[0]} and {RESCORE_SEEDS[1]}; chosen by the mean over the three "
            f"seeds ({out.name}.rescore.csv).\n")
    return chosen, means[chosen.number], note


def write_recipe(out: Path, args: argparse.Namespace, recipe: dict[str, Any],
                 score: float, number: int, trials: int, rescored: str = "") -> None:
    import yaml

    command = (f"python bindings/examples/tune_sb3.py --algo {args.algo} --trials {args.trials}"
               f" --trial-throws {args.trial_throws} --budget {args.budget}"
               f" --sampler-seed {args.sampler_seed}"
               + (f" --timeout {args.timeout:g}" if args.timeout else "")
               + (f" --enqueue {args.enqueue}" if args.enqueue else "")
               + (" --no-hand-recipe" if args.no_hand_recipe else "")
               + (f" --rescore {args.rescore}" if args.rescore else "")
               + (f" --rescore-where {args.rescore_where[0]}={','.join(args.rescore_where[1])}"
                  if args.rescore_where else ""))
    header = (
        f"# {args.algo.upper()} on throwlab (rl-baselines3-zoo format), tuned with Optuna:\n"
        f"#   {command}\n"
        f"# {trials} trials of {args.trial_throws} throws (TPE, median pruner), training\n"
        f"# seeds {sb3_zoo.TUNING_TRAIN_SEED}+trial, scored on 256 throws at the goals of seed\n"
        f"# {sb3_zoo.TUNING_EVAL_SEED}; best trial {number}: median {score:.2f} mm"
        f"{' (mean of three seeds)' if rescored else ''}.\n"
        + rescored +
        f"# n_timesteps is the documented budget; results: sb3_compare.py --algo {args.algo}.\n"
    )
    body = yaml.safe_dump({env_id(args.algo): recipe}, sort_keys=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(header + body, encoding="utf-8")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
