#!/usr/bin/env python3
"""Random search over PPO's hyper-parameters with our tch PPO as the fast proxy of SB3's
(issue 13): both are the same algorithm with the same initialisation and environment
defaults, and ours trains 200k throws in 10–75 s against SB3's 30–90 s (quiet 2-core
machine). Measured: the proxy does not rank settings as SB3 does (docs/sb3/README.md,
"Tuning PPO"); its study is kept as a record and as the warm start of
bindings/examples/tune_sb3.py's study (--enqueue).

    python3 agents/examples/tune_ppo.py --trials 24 --parallel 2 --out docs/sb3/tch-ppo-study.csv
    python3 agents/examples/tune_ppo.py --rescore 4 --parallel 2 --out docs/sb3/tch-ppo-study.csv

Each trial draws a setting (trial 0 is the hand recipe of issue 13),
trains `--timesteps` throws with seed 1000 + trial (never an evaluation seed) and is scored
by its median error on 256 deterministic throws at the goals of seed 20000 (the SB3
tuner's goals); the reported results use seeds 0, 1, 2 and the goals of seed 30000, which
neither training nor tuning sees. Needs the release `ppo_compare` example built with the
feature `torch` (the environment of scripts/test-torch.sh). Writes one CSV row per trial;
`--rescore K` trains the K best again with tuning seeds 1100 and 1101.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import json
import math
import random
import subprocess
import sys
from pathlib import Path

BINARY = Path(__file__).resolve().parents[2] / "target/release/examples/ppo_compare"

#: The hand recipe of issue 13 (bindings/hyperparams/ppo.yml before its full-budget study),
#: trial 0; every trial keeps the learning rate constant (``--constant-lr``), as the study did.
RECIPE = {
    "learning-rate": 1e-3,
    "log-std-init": -1.0,
    "num-envs": 16,
    "n-steps": 32,
    "minibatch": 256,
    "epochs": 10,
    "clip": 0.2,
    "hidden": 64,
}


def draw(rng: random.Random) -> dict[str, float | int]:
    """One setting of the search space [ours]: around the recipe, a decade of learning
    rate, σ₀ from e^-3 to e^-0.5, the batch shapes SB3's zoo searches. Keys are SB3's
    names in ``ppo_compare``'s spelling; ``n-steps`` is SB3's ``n_steps`` (throws per env
    and update), passed as ``--horizon 2·n`` (our horizon counts the reset steps)."""
    return {
        "learning-rate": float(f"{math.exp(rng.uniform(math.log(3e-4), math.log(3e-3))):.3g}"),
        "log-std-init": round(rng.uniform(-3.0, -0.5), 2),
        "num-envs": rng.choice([8, 16, 32]),
        "n-steps": rng.choice([16, 32, 64]),
        "minibatch": rng.choice([64, 128, 256, 512]),
        "epochs": rng.choice([5, 10, 20]),
        "clip": rng.choice([0.1, 0.2, 0.3]),
        "hidden": rng.choice([64, 128]),
    }


def run(setting: dict[str, float | int], seed: int, eval_seed: int, timesteps: int, throws: int) -> dict[str, object]:
    args = [str(BINARY), "--timesteps", str(timesteps), "--eval-throws", str(throws)]
    args += ["--seed", str(seed), "--eval-seed", str(eval_seed), "--json", "--constant-lr"]
    for k, v in setting.items():
        if k == "n-steps":
            # SB3's n_steps counts throws per env and update; our horizon counts steps,
            # and with one throw per episode every second step is a NEXT_STEP reset.
            args += ["--horizon", str(2 * int(v))]
        else:
            args += [f"--{k}", str(v)]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    result: dict[str, object] = json.loads(out.strip().splitlines()[-1])
    return result


def rescore(study: Path, k: int, parallel: int, timesteps: int) -> int:
    """Retrains the k best trials of ``study`` with tuning seeds 1100, 1101; writes
    ``<study stem>.rescore.csv`` (trial, seed, median) and prints the mean over the three."""
    with open(study, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["median_error_mm"] not in ("", "None")]
    rows.sort(key=lambda r: float(r["median_error_mm"]))
    top = rows[:k]

    def setting(r: dict[str, str]) -> dict[str, float | int]:
        return {key: (float(r[key]) if "." in r[key] or "e" in r[key] else int(r[key])) for key in RECIPE}

    jobs = [(r, seed) for r in top for seed in (1100, 1101)]
    with concurrent.futures.ThreadPoolExecutor(parallel) as pool:
        results = list(pool.map(lambda j: run(setting(j[0]), j[1], 20_000, timesteps, 256), jobs))
    out = study.with_suffix(".rescore.csv")
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "training_seed", "median_error_mm"])
        for r in top:
            w.writerow([r["trial"], 1000 + int(r["trial"]), r["median_error_mm"]])
        for (r, seed), res in zip(jobs, results):
            w.writerow([r["trial"], seed, res["median_error_mm"]])
    for r in top:
        scores = [float(r["median_error_mm"])] + [
            float(res["median_error_mm"]) if res["median_error_mm"] is not None else math.inf
            for (rr, _), res in zip(jobs, results) if rr is r
        ]
        print(f"trial {r['trial']}: {', '.join(f'{x:.2f}' for x in scores)} mm, mean {sum(scores) / 3:.2f}")
    return 0


def main() -> int:
    global BINARY
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=24)
    ap.add_argument("--parallel", type=int, default=2)
    ap.add_argument("--timesteps", type=int, default=200_000)
    ap.add_argument("--sampler-seed", type=int, default=0)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument(
        "--binary",
        type=Path,
        default=BINARY,
        help="the ppo_compare executable (default: the release build; CI: the dev build)",
    )
    ap.add_argument(
        "--evaluate",
        help="JSON of one setting: train it with seeds 0, 1, 2 and report at the goals of "
        "seed 30000 (512 throws) instead of searching",
    )
    ap.add_argument(
        "--rescore",
        type=int,
        metavar="K",
        help="instead of searching: retrain the K best trials of the --out study with the "
        "tuning seeds 1100 and 1101 (scored at the goals of seed 20000 as in the study) and "
        "write <out stem>.rescore.csv; the choice is the best mean over the three tuning seeds",
    )
    args = ap.parse_args()
    BINARY = args.binary
    if not BINARY.exists():
        ap.error(f"{BINARY} is missing: build the ppo_compare example with --features torch")
    if args.evaluate:
        setting = {**RECIPE, **json.loads(args.evaluate)}
        with concurrent.futures.ThreadPoolExecutor(args.parallel) as pool:
            results = list(pool.map(lambda s: run(setting, s, 30_000, args.timesteps, 512), [0, 1, 2]))
        for r in results:
            print(json.dumps(r))
        return 0
    if args.rescore:
        return rescore(args.out, args.rescore, args.parallel, args.timesteps)
    rng = random.Random(args.sampler_seed)
    settings = [RECIPE] + [draw(rng) for _ in range(args.trials - 1)]
    fields = ["trial", "median_error_mm", "p90_error_mm", "outside_actuator_share", "wall_seconds", *RECIPE]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w", newline="") as f, concurrent.futures.ThreadPoolExecutor(args.parallel) as pool:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        jobs = {pool.submit(run, s, 1000 + t, 20_000, args.timesteps, 256): (t, s) for t, s in enumerate(settings)}
        for job in concurrent.futures.as_completed(jobs):
            t, s = jobs[job]
            r = job.result()
            row = {"trial": t, **{k: r[k] for k in fields[1:5]}, **s}
            w.writerow(row)
            f.flush()
            print(json.dumps(row), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
