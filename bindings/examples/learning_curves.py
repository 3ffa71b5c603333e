"""Learning curves of the RL agents (issue 25, item 3): each agent's median error over the
512 evaluation goals (seed 30000, ``sb3_zoo.EVAL_SEED``, never seen in training or tuning)
at log-spaced training budgets from 1,000 throws to its recipe's budget, per training
seed; one figure with a band over seeds; and per agent the training throws to reach a
median of 5 mm and of 2 mm over G, with the range over seeds. This is the RL analogue of
the ``budget`` scenario's "throws to ε".

    python bindings/examples/learning_curves.py [--agents sb3-ppo sb3-sac ...] \
        [--seeds 0 1 2] [--max-budget N] [--eval-throws 512] [--out docs/rl-curves] \
        [--ppo-compare target/release/examples/ppo_compare] [--plot-only] [--threads 1] \
        [--save DIR]

Agents (``AGENTS``): ``sb3-ppo``, ``sb3-sac``, ``sb3-td3`` (``hyperparams/<algo>.yml`` on
``Throw-v0``), ``sb3-sac-her`` and ``sb3-sac-small`` (``hyperparams/sac_her.yml``, ``sac_small.yml`` on
``ThrowGoal-v0``: the best HER recipe of the sac-her study at the full budget, and the
small-budget recipe without relabelling) and
``sb3-td3-her`` (``td3_her.yml``: TD3 with HER, the choice of its study at the full budget) and
``tch-ppo`` (our PPO, the Rust ``ppo_compare`` example built with the ``torch`` feature).
RLlib's PPO runs in its own venv (``bindings/requirements-ray.txt``): ``rllib_ppo.py
--seed S --curve-out DIR/curves-rllib-ppo-S.csv`` writes its rows (the same checkpoints,
scored after the first training iteration that reaches each), and ``--plot-only`` here
adds them to the summary.
The SB3 agents are scored during one training run per seed, when its throw count first
reaches each checkpoint below the budget (a recipe with a decaying learning rate is, at a
checkpoint, not what the same recipe trained to that budget would be: this is the usual
RL learning curve), and at the budget once training has ended: the model ``--save``
writes and the RL board ranks. (SB3 calls a callback after each env step and trains after
the step, so a callback at the budget scores the model before its last update: TD3 with
a constant rate moved 1.72 → 1.35 mm on seed 0 in those 2 gradient steps.) ``tch-ppo``
trains once per checkpoint with that budget (19 s for 200 k throws): its points are the
recipe run at that budget. Checkpoints: 1000 · 2^(k/2) throws (1 k,
1.4 k, 2 k, 2.8 k, 4 k, ...) below the budget, and the budget; ``--max-budget`` caps every
agent's budget (CI runs 2,000).

Output in ``--out``: ``curves-<agent>.csv`` (agent, seed, throws, median_mm, p90_mm,
miss_share, wall_s: training seconds so far), and from every such file in the folder
``curves.json`` (strict JSON, an infinite error as null; per agent: the curve's median
and range over seeds per checkpoint, and
``throws_to_5mm`` / ``throws_to_2mm``: per seed the first checkpoint whose median is at or
below, null if none, and their median and [min, max] over seeds), ``curves.md`` (the
table) and ``curves.svg`` (the figure). ``--plot-only`` rewrites those three from the CSV
files without training. An unmeasured throw counts as an infinite error.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sb3_zoo  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: The agents and what they train on: (kind, recipe algo or None). A goal agent's kind is
#: its ``sb3_zoo.GOAL_ALGOS`` algorithm and its recipe a file in ``hyperparams`` (the goal
#: recipes and their variants as ``sb3_zoo`` names them).
AGENTS: dict[str, tuple[str, str | None]] = {
    "sb3-ppo": ("sb3", "ppo"),
    "sb3-sac": ("sb3", "sac"),
    "sb3-td3": ("sb3", "td3"),
    **{f"sb3-{name}": (sb3_zoo.algorithm(name), sb3_zoo.recipe_path(name).name)
       for name in (*sb3_zoo.GOAL_ALGOS, *sb3_zoo.GOAL_VARIANTS)},
    "tch-ppo": ("tch", None),
}
#: The budget of ``tch-ppo``: ``ppo.yml``'s, which ``PpoConfig::default`` follows.
TCH_PPO_BUDGET = 200_192
#: The error levels the summary counts throws to, mm.
LEVELS_MM = (5.0, 2.0)
#: The model alone over G (``model-inverse``, the random-goal scenario), mm: the figure's
#: reference line.
MODEL_ALONE_MM = 54.1
FIRST_CHECKPOINT = 1_000
FIELDS = ("agent", "seed", "throws", "median_mm", "p90_mm", "miss_share", "wall_s")


def checkpoints(budget: int, first: int = FIRST_CHECKPOINT) -> list[int]:
    """1000 · 2^(k/2) (rounded) below ``budget``, then ``budget`` itself."""
    if budget < 1:
        raise ValueError(f"budget must be at least 1 throw, got {budget}")
    points, k = [], 0
    while round(first * 2 ** (k / 2)) < budget:
        points.append(round(first * 2 ** (k / 2)))
        k += 1
    return points + [budget]


def row(agent: str, seed: int, throws: int, result: dict[str, Any], wall: float) -> dict[str, Any]:
    """One CSV row from an evaluation (``sb3_zoo.evaluate``'s keys)."""
    return {
        "agent": agent, "seed": seed, "throws": int(throws),
        "median_mm": result["median_error_mm"], "p90_mm": result["p90_error_mm"],
        "miss_share": result["miss_share"], "wall_s": round(wall, 1),
    }


def sb3_curve(agent: str, seed: int, max_budget: int | None, eval_throws: int,
              save: Path | None = None) -> list[dict[str, Any]]:
    """One training run of an SB3 agent, scored at each checkpoint; with ``save``, the
    model at the end of its run is saved there as ``sb3-<agent without "sb3-">-seed<s>.zip``,
    which for every SB3 agent (``sb3-ppo``, ``-sac``, ``-td3``, ``-sac-her``, ``-sac-small``,
    ``-td3-her``) is the name ``sb3_compare.py --load`` reads for its ``--algo`` (the RL
    board)."""
    from stable_baselines3.common.callbacks import BaseCallback

    kind, algo = AGENTS[agent]
    assert algo is not None
    if kind in sb3_zoo.GOAL_ALGOS:
        import her_compare

        recipe = her_compare.load_recipe(sb3_zoo.HYPERPARAMS_DIR / algo)
        model, budget = sb3_zoo.make_model(kind, recipe, seed)
        evaluate: Callable[..., dict[str, Any]] = her_compare.evaluate
    else:
        model, budget = sb3_zoo.make_model(algo, sb3_zoo.load_recipe(algo), seed)
        evaluate = sb3_zoo.evaluate
    budget = budget if max_budget is None else min(budget, max_budget)
    points = checkpoints(budget)
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()

    def score(throws: int) -> None:
        wall = time.perf_counter() - t0
        rows.append(row(agent, seed, throws, evaluate(model, eval_throws, sb3_zoo.EVAL_SEED),
                        wall))
        print(f"{agent} seed {seed}: {throws} throws, median {rows[-1]['median_mm']:.2f} mm "
              f"({wall:.0f} s)", flush=True)

    class Checkpoints(BaseCallback):
        def _on_step(self) -> bool:
            # the budget's point is scored after learn(), on the trained model
            while len(points) > 1 and self.num_timesteps >= points[0]:
                points.pop(0)
                score(self.num_timesteps)
            return True

    model.learn(total_timesteps=budget, callback=Checkpoints())
    score(model.num_timesteps)
    if save is not None:
        save.mkdir(parents=True, exist_ok=True)
        model.save(save / f"sb3-{agent.removeprefix('sb3-')}-seed{seed}.zip")
    return rows


def tch_curve(binary: Path, seed: int, max_budget: int | None, eval_throws: int) -> list[dict[str, Any]]:
    """Our PPO trained once per checkpoint with that budget (``ppo_compare --json``)."""
    if not binary.is_file():
        raise SystemExit(
            f"{binary}: no ppo_compare binary; build it with `cargo build --release -p "
            "throwlab-agents --features torch --example ppo_compare` (scripts/test-torch.sh's "
            "environment) or give --ppo-compare"
        )
    budget = TCH_PPO_BUDGET if max_budget is None else min(TCH_PPO_BUDGET, max_budget)
    rows = []
    for throws in checkpoints(budget):
        t0 = time.perf_counter()
        out = subprocess.run(
            [str(binary), "--timesteps", str(throws), "--seed", str(seed),
             "--eval-throws", str(eval_throws), "--json"],
            check=True, capture_output=True, text=True,
        ).stdout
        wall = time.perf_counter() - t0
        result = json.loads(out.strip().splitlines()[-1])
        median = result["median_error_mm"]
        result["median_error_mm"] = math.inf if median is None else median
        p90 = result.get("p90_error_mm")
        result["p90_error_mm"] = math.inf if p90 is None else p90
        result.setdefault("miss_share", 0.0)
        rows.append(row("tch-ppo", seed, result.get("training_throws", throws), result, wall))
        print(f"tch-ppo seed {seed}: {throws} throws, median {rows[-1]['median_mm']:.2f} mm",
              flush=True)
    return rows


def write_rows(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)


def read_rows(folder: Path) -> list[dict[str, Any]]:
    rows = []
    for path in sorted(folder.glob("curves-*.csv")):
        with open(path, encoding="utf-8") as f:
            for r in csv.DictReader(f):
                rows.append({
                    "agent": r["agent"], "seed": int(r["seed"]), "throws": int(r["throws"]),
                    "median_mm": float(r["median_mm"]), "p90_mm": float(r["p90_mm"]),
                    "miss_share": float(r["miss_share"]), "wall_s": float(r["wall_s"]),
                })
    return rows


def throws_to(curve: list[dict[str, Any]], level_mm: float) -> int | None:
    """The first checkpoint of one seed's curve whose median is at or below ``level_mm``."""
    for r in sorted(curve, key=lambda r: r["throws"]):
        if r["median_mm"] <= level_mm:
            return int(r["throws"])
    return None


def interval(values: list[int | None]) -> dict[str, Any]:
    """Median and [min, max] over seeds; a seed that never reached the level counts as
    above every budget (the median is then null if half or more never did)."""
    big = [math.inf if v is None else v for v in values]
    med = statistics.median(big)
    return {
        "per_seed": values,
        "median": None if math.isinf(med) else med,
        "min": None if math.isinf(min(big)) else min(big),
        "max": None if math.isinf(max(big)) else max(big),
    }


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per agent: the curve (median and range over seeds at each checkpoint index) and the
    throws to each level."""
    out: dict[str, Any] = {}
    for agent in dict.fromkeys(r["agent"] for r in rows):
        mine = [r for r in rows if r["agent"] == agent]
        seeds = sorted({r["seed"] for r in mine})
        by_seed = {s: sorted((r for r in mine if r["seed"] == s), key=lambda r: r["throws"])
                   for s in seeds}
        n = min(len(c) for c in by_seed.values())
        curve = []
        for i in range(n):
            medians = [by_seed[s][i]["median_mm"] for s in seeds]
            curve.append({
                "throws": int(statistics.median(by_seed[s][i]["throws"] for s in seeds)),
                "median_mm": statistics.median(medians),
                "min_mm": min(medians), "max_mm": max(medians),
            })
        out[agent] = {
            "seeds": seeds,
            "curve": curve,
            **{f"throws_to_{level:g}mm": interval([throws_to(by_seed[s], level) for s in seeds])
               for level in LEVELS_MM},
            "final_median_mm": [by_seed[s][-1]["median_mm"] for s in seeds],
            "budget": max(r["throws"] for r in mine),
        }
    return out


def fmt_interval(x: dict[str, Any]) -> str:
    def k(v: Any) -> str:
        return "never" if v is None else f"{v / 1000:.1f} k"
    reached = sum(v is not None for v in x["per_seed"])
    return f"{k(x['median'])} [{k(x['min'])}, {k(x['max'])}] ({reached}/{len(x['per_seed'])} seeds)"


def write_table(summary: dict[str, Any], path: Path) -> None:
    lines = [
        "| agent | budget | seeds | median at budget, mm (per seed) | throws to 5 mm | throws to 2 mm |",
        "|---|---|---|---|---|---|",
    ]
    for agent, s in summary.items():
        finals = ", ".join(f"{v:.1f}" for v in s["final_median_mm"])
        lines.append(
            f"| {agent} | {s['budget']:,} | {', '.join(map(str, s['seeds']))} | {finals} | "
            f"{fmt_interval(s['throws_to_5mm'])} | {fmt_interval(s['throws_to_2mm'])} |"
        )
    path.write_text(
        "Throws to a median error over G (512 goals of seed 30000) at or below the level: the\n"
        "median over seeds [min, max], the first log-spaced checkpoint (1000 · 2^(k/2))\n"
        "that reached it. Written by `bindings/examples/learning_curves.py`.\n\n"
        + "\n".join(lines) + "\n",
        encoding="utf-8",
    )


def plot(summary: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for agent, s in summary.items():
        x = [p["throws"] for p in s["curve"]]
        line, = ax.plot(x, [p["median_mm"] for p in s["curve"]], marker="o", ms=3,
                        label=f"{agent} ({len(s['seeds'])} seeds)")
        ax.fill_between(x, [p["min_mm"] for p in s["curve"]], [p["max_mm"] for p in s["curve"]],
                        color=line.get_color(), alpha=0.2, lw=0)
    for level in LEVELS_MM:
        ax.axhline(level, color="grey", lw=0.8, ls="--")
    ax.axhline(MODEL_ALONE_MM, color="black", lw=0.8, ls=":", label="model alone (model-inverse)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("training throws")
    ax.set_ylabel("median ‖e‖ over 512 unseen goals in G, mm")
    ax.set_title("RL learning curves: median over seeds, band = min–max over seeds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    # A fixed hash salt and no date: the same rows give the same file.
    matplotlib.rcParams["svg.hashsalt"] = "throwlab"
    fig.savefig(path, metadata={"Date": None})
    plt.close(fig)


def finite_or_null(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None, for strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_or_null(v) for k, v in value.items()}
    if isinstance(value, list):
        return [finite_or_null(v) for v in value]
    return value


def report(folder: Path) -> dict[str, Any]:
    rows = read_rows(folder)
    if not rows:
        raise SystemExit(f"{folder}: no curves-*.csv to summarise")
    summary = summarise(rows)
    # Strict JSON: an error that is infinite (a checkpoint where every goal was missed) is
    # written as null.
    (folder / "curves.json").write_text(
        json.dumps(finite_or_null(summary), indent=1, allow_nan=False) + "\n", encoding="utf-8"
    )
    write_table(summary, folder / "curves.md")
    plot(summary, folder / "curves.svg")
    return summary


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agents", nargs="+", choices=list(AGENTS), default=list(AGENTS))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--max-budget", type=int, help="cap on every agent's training throws")
    ap.add_argument("--eval-throws", type=int, default=512)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "rl-curves")
    ap.add_argument("--ppo-compare", type=Path,
                    default=ROOT / "target" / "release" / "examples" / "ppo_compare")
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--plot-only", action="store_true", help="summarise the CSV files only")
    ap.add_argument("--save", type=Path,
                    help="save each SB3 model at the end of its run here (sb3_compare.py --load)")
    args = ap.parse_args(argv)
    if any(not 0 <= s < 10_000 for s in args.seeds) or len(set(args.seeds)) != len(args.seeds):
        ap.error("--seeds must be distinct and in 0..10000 (the evaluation goals use seed 30000)")
    if args.max_budget is not None and not FIRST_CHECKPOINT <= args.max_budget <= 10_000_000:
        ap.error(f"--max-budget must be in {FIRST_CHECKPOINT}..=10000000")
    if not 1 <= args.eval_throws <= 4096:
        ap.error("--eval-throws must be in 1..=4096 (one vector env)")
    most = (os.cpu_count() or 1) * 4
    if not 1 <= args.threads <= most:
        ap.error(f"--threads must be in 1..={most}")
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.plot_only:
        import torch

        torch.set_num_threads(args.threads)
        for agent in args.agents:
            rows = []
            for seed in args.seeds:
                if AGENTS[agent][0] == "tch":
                    rows += tch_curve(args.ppo_compare, seed, args.max_budget, args.eval_throws)
                else:
                    rows += sb3_curve(agent, seed, args.max_budget, args.eval_throws,
                                      args.save)
            write_rows(args.out / f"curves-{agent}.csv", rows)
    summary = report(args.out)
    print((args.out / "curves.md").read_text(encoding="utf-8"))
    print(json.dumps({a: {k: s[k] for k in ("throws_to_5mm", "throws_to_2mm")}
                      for a, s in summary.items()}))


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
