"""PPO and SAC from stable-baselines3 on throwlab: trained on random goals from G, evaluated
on the paper scenario (32 throws, goal switch at throw 18).

    python bindings/examples/sb3_compare.py --out sb3.jsonl [--seeds 0 1 2] \
        [--ppo-throws 200000] [--sac-throws 20000] [--preset paper] \
        [--rust-learners virtual-goal model-inverse ...] [--no-sb3]

Writes one JSON row per (learner, seed), one per line:

    {"learner": "sb3-ppo", "scenario": "paper", "preset": "paper", "seed": 0,
     "training_throws": 200000, "errors_mm": [...per throw, null if not measured...],
     "throws_to_eps": [...per goal segment, 1-based, null if never within eps...],
     "final_error_mm": [...per goal segment: median error of its last 10 throws...]}

``--rust-learners`` adds rows of the Rust learners (``throwlab.learner_names()``) in the
same schema, run by the Rust runner (``throwlab.run_scenario``; ``training_throws`` is what
the learner spent before the episode, 0 for the model-based ones). Every evaluation episode,
SB3 or Rust, seeds the env's Rust RNG with 10000 + seed (``reset(options={"rust_seed":
...})``, the runner's seeding), and the metrics are computed by the same function here.
``--no-sb3`` skips the SB3 training (Rust rows only).

``--episodes FILE`` also writes every evaluation episode, SB3 or Rust, as the Rust runner's
``EpisodeLog`` (one JSON object per line, per-throw records as ``run_scenario`` returns
them), which ``throwlab leaderboard --external FILE`` ranks beside the Rust learners with
the leaderboard's own metrics. The Rust learners' episodes are renamed ``py-<name>`` there
(the leaderboard runs its own ``<name>``); for SB3 episodes the record's ``u`` is the
command with the simulated release time (there is no model), and ``delta_u`` the change
of the scaled command.

The policies are goal-conditioned: the observation holds the goal and the last error, so a
policy can correct itself within an episode, but it does not learn during the evaluation.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO, SAC

import throwlab
from throwlab.sb3 import ThrowVecEnv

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


def evaluate(model: Any, preset: str, seed: int) -> tuple[list[float | None], list[dict[str, Any]]]:
    """Errors (mm) and throw records of one evaluation episode on the paper scenario."""
    env = throwlab.ThrowEnv(preset=preset, goals="paper", max_throws=32)
    obs, _ = env.reset(options={"rust_seed": EVAL_SEED_OFFSET + seed})
    errors: list[float | None] = []
    records: list[dict[str, Any]] = []
    done = False
    previous = None
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        e = info["error"]
        errors.append(None if e is None else 1000.0 * math.hypot(*e))
        records.append(throw_record(len(records) + 1, info, float(reward), previous))
        previous = info["command"]
        done = terminated or truncated
    return errors, records


def episode_log(
    learner: str, preset: str, seed: int, training_throws: int, throws: list[dict[str, Any]]
) -> dict[str, Any]:
    """An evaluation episode in the Rust runner's `EpisodeLog` form."""
    return {
        "learner": learner,
        "scenario": "paper",
        "preset": preset,
        "seed": EVAL_SEED_OFFSET + seed,
        "training_throws": training_throws,
        "throws": throws,
    }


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


def train(learner: str, preset: str, seed: int, throws: int) -> Any:
    torch.manual_seed(seed)
    if learner == "sb3-ppo":
        venv = ThrowVecEnv(8, preset=preset, goals="random", max_throws=16)
        venv.seed(seed)
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, seed=seed, device="cpu")
    else:
        venv = ThrowVecEnv(4, preset=preset, goals="random", max_throws=16)
        venv.seed(seed)
        model = SAC(
            "MlpPolicy", venv, learning_starts=min(1000, throws // 4), seed=seed, device="cpu"
        )
    model.learn(total_timesteps=throws)
    return model


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", required=True, help="JSON-lines file to write")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--ppo-throws", type=int, default=200_000)
    ap.add_argument("--sac-throws", type=int, default=20_000)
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
    ap.add_argument("--no-sb3", action="store_true", help="skip PPO and SAC")
    ap.add_argument(
        "--episodes",
        help="also write every evaluation episode as an EpisodeLog JSON line "
        "(for `throwlab leaderboard --external`)",
    )
    args = ap.parse_args()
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
    sb3 = () if args.no_sb3 else (("sb3-ppo", args.ppo_throws), ("sb3-sac", args.sac_throws))
    for learner, budget in sb3:
        for seed in args.seeds:
            t0 = time.perf_counter()
            model = train(learner, args.preset, seed, budget)
            errors, records = evaluate(model, args.preset, seed)
            logs.append(episode_log(learner, args.preset, seed, int(model.num_timesteps), records))
            to_eps, final = segment_metrics(errors)
            row = {
                "learner": learner,
                "scenario": "paper",
                "preset": args.preset,
                "seed": seed,
                "training_throws": int(model.num_timesteps),
                "errors_mm": errors,
                "throws_to_eps": to_eps,
                "final_error_mm": final,
            }
            rows.append(row)
            print(
                f"{learner} seed {seed}: {row['training_throws']} throws in "
                f"{time.perf_counter() - t0:.1f} s, throws_to_eps {to_eps}, "
                f"final_error_mm {[None if f is None else round(f, 1) for f in final]}",
                flush=True,
            )
    with open(args.out, "w", encoding="utf-8") as f:
        for row in rows:
            f.write(json.dumps(row) + "\n")
    print(f"wrote {len(rows)} rows to {args.out}")
    if args.episodes:
        with open(args.episodes, "w", encoding="utf-8") as f:
            for log in logs:
                f.write(json.dumps(log) + "\n")
        print(f"wrote {len(logs)} episodes to {args.episodes}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
