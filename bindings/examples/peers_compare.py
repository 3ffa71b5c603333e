"""The optimisers users try first (pycma, nevergrad NGOpt, Optuna TPE and CmaEsSampler,
scikit-optimize GP-BO; ``throwlab.peers``) as leaderboard rows beside the Rust black-box
learners (spsa, fdsa, cmaes, cem, pgpe), on the ``budget`` and ``paper`` scenarios (preset
``paper``). Writes ``docs/leaderboard-peers``::

    python bindings/examples/peers_compare.py                      # the committed run
    python bindings/examples/peers_compare.py --seeds 2 --quick --out out/peers-quick

1. Tuning: each peer's initial step / box is chosen from a log-spaced grid on the
   ``budget`` scenario (``PRIMARY``; extended beyond an end while the best value is there,
   so that it is interior), then its second knob, if any, at that value (``SECONDARY``),
   tuning seeds 1000..1031 (skopt-gp: 1000..1007, its GP is slow), with the
   score of ``throwlab tune`` (eval/src/tune.rs: IQM of throws to ε / (len + 1) +
   max(IQM final error / ε, 1), lower is better; ties to the first grid point). Every
   grid point's score goes to ``tuning.csv``.
2. Evaluation: the chosen settings on seeds 0..N-1 of ``budget`` and ``paper``, run by
   the Rust runner (``throwlab.run_scenario``), ranked by the leaderboard as external
   rows beside the Rust learners (their committed tuned settings where there are some,
   as ``throwlab leaderboard`` runs them). The folder gets the leaderboard's own output
   and a README naming the versions and the chosen settings.

``--quick``: one grid point per peer, 2 tuning seeds, skopt-gp at 10 calls (for CI).
``--reuse-tuning FILE``: skip step 1 and take each peer's grid points and scores from a
``tuning.csv`` written before (the choice is made from it by the same rule), e.g. to
re-rank the peers after a Rust learner changed:
``python bindings/examples/peers_compare.py --reuse-tuning docs/leaderboard-peers/tuning.csv``.
Episodes run in ``--workers`` processes (default 2).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import importlib.metadata
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import throwlab
from throwlab.byo import episodes_jsonl
from throwlab.peers import PEERS, make_peer
from throwlab.sweep import make_plan, run_sweep

RUST = ["spsa", "fdsa", "cmaes", "cem", "pgpe"]
SCENARIOS = ["budget", "paper"]
PRESET = "paper"
#: Each peer's main knob (its initial step or box, scaled units): name -> (knob, log-spaced
#: grid, fixed settings). The optimum must be interior: while the best value is at an end of
#: the values tried, the next value beyond that end (the grid's ratio further) is tried, at
#: most EXTEND times per peer. Offsets that hit the budget goals lie 0.13-0.18 from the
#: prior, up to 0.16 per coordinate, so the boxes reach 0.4.
PRIMARY: dict[str, tuple[str, list[float], dict[str, Any]]] = {
    "pycma": ("sigma0", [0.02, 0.04, 0.08, 0.16, 0.32], {}),
    # Box and mutation step together (nevergrad's sigma: width / 3); its portfolio (PSO,
    # DE) starts with points spread over the box, so a wide box throws far from the prior.
    "nevergrad-ngopt": ("width", [0.0025, 0.005, 0.01, 0.04, 0.16], {}),
    "optuna-tpe": ("width", [0.05, 0.1, 0.2, 0.4], {}),
    # sigma0 in Optuna's [0, 1] box units (x step = sigma0 × 0.4).
    "optuna-cmaes": ("sigma0", [0.005, 0.01, 0.02, 0.05, 0.1], {"width": 0.2}),
    "skopt-gp": ("width", [0.04, 0.08, 0.16, 0.32], {"calls": 60}),
}
#: Each peer's second obvious knob, tried at the best main value: name -> (knob, values
#: beside the package's default).
SECONDARY: dict[str, tuple[str, list[Any]]] = {
    "pycma": ("popsize", [4, 14]),  # default 4 + ⌊3 ln 3⌋ = 7
    "nevergrad-ngopt": ("budget", [100, 1600]),  # the declared budget, default 400
    "optuna-tpe": ("n_startup_trials", [4, 25]),  # default 10
}
EXTEND = 2
TUNING_SEEDS = {name: 32 for name in PRIMARY} | {"skopt-gp": 8}
#: Rough seconds per tuning episode (the order jobs go to the workers: longest first).
COST = {"pycma": 1, "nevergrad-ngopt": 3, "optuna-tpe": 6, "optuna-cmaes": 2, "skopt-gp": 12}
#: The README's text after this line is written by hand and kept by a rerun.
KEEP = "<!-- written by hand below: kept by peers_compare.py -->"
PACKAGES = ["cma", "nevergrad", "optuna", "cmaes", "scikit-optimize", "scikit-learn", "numpy"]


def iqm(values: list[float]) -> float:
    """Interquartile mean (rliable's: the mean of the middle 50 %, trimmed 25 % each end)."""
    x = np.sort(np.asarray(values, dtype=np.float64))
    k = int(np.floor(0.25 * len(x)))
    return float(np.mean(x[k : len(x) - k])) if len(x) > 2 * k else float(np.mean(x))


def score(episodes: list[dict[str, Any]]) -> tuple[float, float, float]:
    """(score, IQM throws to ε, IQM final error mm) as ``throwlab tune`` scores a trial."""
    segments = len(episodes[0]["metrics"])
    total = tte_all = fin_all = 0.0
    for k in range(segments):
        ms = [e["metrics"][k] for e in episodes]
        n = ms[0]["throws"]
        tte = iqm([m["throws_to_epsilon"] or n + 1 for m in ms])
        fin = iqm([m["final_error_mm"] for m in ms])
        total += tte / (n + 1) + max(fin / (throwlab.EPSILON * 1e3), 1.0)
        tte_all, fin_all = tte_all + tte, fin_all + fin
    return total / segments, tte_all / segments, fin_all / segments


def run_job(job: tuple[str, dict[str, Any], str, list[int]]) -> tuple[list[dict[str, Any]], float]:
    """Episodes (with metrics) of one peer with ``settings`` on ``scenario``, and seconds."""
    name, settings, scenario, seeds = job
    t0 = time.perf_counter()
    episodes = throwlab.run_scenario(make_peer(name, settings), scenario, PRESET, seeds)
    return episodes, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", type=int, default=32, help="evaluation seeds 0..N (default 32)")
    p.add_argument("--quick", action="store_true", help="one grid point, 2 tuning seeds (CI)")
    p.add_argument("--out", type=Path, default=Path("docs/leaderboard-peers"))
    p.add_argument("--peers", default=",".join(PEERS), help="comma-separated; default all")
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    p.add_argument(
        "--reuse-tuning",
        type=Path,
        metavar="FILE",
        help="take the grid's scores from this tuning.csv instead of running the grid",
    )
    args = p.parse_args(argv)
    reused: list[dict[str, Any]] = []
    if args.reuse_tuning is not None:
        try:
            with open(args.reuse_tuning, newline="") as f:
                reused = list(csv.DictReader(f))
        except OSError as e:
            p.error(f"--reuse-tuning {args.reuse_tuning}: {e.strerror}")
        need = {"peer", "stage", "settings", "seeds", "score", "throws", "seconds",
                "throws_to_epsilon_iqm", "final_error_mm_iqm"}
        if not reused or not need <= set(reused[0]):
            p.error(f"--reuse-tuning {args.reuse_tuning}: not a tuning.csv (columns {sorted(need)})")
    peers = [n.strip() for n in args.peers.split(",") if n.strip()]
    unknown = [n for n in peers if n not in PEERS]
    if unknown or args.seeds < 1 or args.workers < 1:
        p.error(f"unknown peers {unknown} (use {', '.join(PEERS)})" if unknown else "give >= 1")
    tuning_seeds = {n: list(range(1000, 1000 + (2 if args.quick else TUNING_SEEDS[n]))) for n in peers}
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    chosen: dict[str, dict[str, Any]] = {}
    seconds: dict[str, float] = {}
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.workers) as pool:

        def tune(stage: str, points: dict[str, list[dict[str, Any]]]) -> None:
            jobs = [(n, s, "budget", tuning_seeds[n]) for n in points for s in points[n]]
            jobs.sort(key=lambda j: -COST[j[0]])  # stable: grid order within a peer
            for (name, settings, _, seeds), (episodes, sec) in zip(jobs, pool.map(run_job, jobs)):
                sc, tte, fin = score(episodes)
                rows.append(
                    {"peer": name, "stage": stage, "settings": json.dumps(settings, sort_keys=True),
                     "seeds": f"{seeds[0]}..{seeds[-1]}", "score": sc,
                     "throws_to_epsilon_iqm": tte, "final_error_mm_iqm": fin,
                     "throws": sum(len(e["throws"]) for e in episodes), "seconds": round(sec, 1)}
                )
                print(f"tune ({stage}) {name} {settings}: score {sc:.4f} (throws to eps IQM "
                      f"{tte:.1f}, final {fin:.2f} mm) in {sec:.0f} s", file=sys.stderr, flush=True)

        def at(name: str, value: Any) -> dict[str, Any]:
            knob, _, fixed = PRIMARY[name]
            settings = {**fixed, knob: value}
            if args.quick and name == "skopt-gp":
                settings["calls"] = 10
            return settings

        def primary_rows(name: str) -> list[tuple[float, dict[str, Any]]]:
            knob = PRIMARY[name][0]
            mine = [r for r in rows if r["peer"] == name and r["stage"] != "second"]
            return sorted((json.loads(r["settings"])[knob], r) for r in mine)

        values = {n: PRIMARY[n][1][:1] if args.quick else PRIMARY[n][1] for n in peers}
        if reused:
            for r in reused:
                if r["peer"] in peers:
                    rows.append(
                        {**r, "score": float(r["score"]), "throws": int(r["throws"]),
                         "throws_to_epsilon_iqm": float(r["throws_to_epsilon_iqm"]),
                         "final_error_mm_iqm": float(r["final_error_mm_iqm"]),
                         "seconds": float(r["seconds"])}
                    )
            missing = [n for n in peers if not any(r["peer"] == n for r in rows)]
            if missing:
                p.error(f"--reuse-tuning {args.reuse_tuning}: no rows for {missing}")
            for n in peers:
                first = next(r for r in rows if r["peer"] == n)
                lo, hi = (int(v) for v in first["seeds"].split(".."))
                tuning_seeds[n] = list(range(lo, hi + 1))
        else:
            tune("grid", {n: [at(n, v) for v in values[n]] for n in peers})
        for _ in range(0 if args.quick or reused else EXTEND):
            beyond: dict[str, list[dict[str, Any]]] = {}
            for name in peers:
                tried = primary_rows(name)
                best = min(range(len(tried)), key=lambda i: tried[i][1]["score"])
                (lo, _), (lo2, _), (hi2, _), (hi, _) = tried[0], tried[1], tried[-2], tried[-1]
                if best == 0:
                    beyond[name] = [at(name, float(f"{lo * lo / lo2:.3g}"))]
                elif best == len(tried) - 1:
                    beyond[name] = [at(name, float(f"{hi * hi / hi2:.3g}"))]
            if not beyond:
                break
            tune("extend", beyond)
        if not args.quick and not reused:
            second: dict[str, list[dict[str, Any]]] = {}
            for name in peers:
                if name in SECONDARY:
                    tried = primary_rows(name)
                    top = min((r for _, r in tried), key=lambda r: r["score"])
                    best = json.loads(top["settings"])
                    knob, vals = SECONDARY[name]
                    second[name] = [{**best, knob: v} for v in vals]
            tune("second", second)
        for name in peers:
            mine = [r for _, r in primary_rows(name)]
            mine += [r for r in rows if r["peer"] == name and r["stage"] == "second"]
            best = min(mine, key=lambda r: r["score"])  # min keeps the first of ties
            chosen[name] = json.loads(best["settings"])
        evaluation = list(range(args.seeds))
        jobs = [(n, chosen[n], s, evaluation) for n in peers for s in SCENARIOS]
        jobs.sort(key=lambda j: -COST[j[0]])
        external = []
        for (name, _, scenario, _), (episodes, sec) in zip(jobs, pool.map(run_job, jobs)):
            for e in episodes:  # the leaderboard's class of a learner (SPEC §10)
                e["learner_class"] = "black-box"
            external.append((episodes_jsonl(episodes), f"{name} on {scenario}"))
            seconds[f"{name}/{scenario}"] = sec
            print(f"evaluate {name} on {scenario}: {sec:.0f} s", file=sys.stderr, flush=True)
    plan = make_plan(RUST, SCENARIOS, [PRESET], args.seeds, external_episodes=external)
    board = run_sweep(plan, workers=args.workers, progress=None)
    args.out.mkdir(parents=True, exist_ok=True)
    board.write(args.out)
    with open(args.out / "tuning.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_readme(args, board, chosen, rows, tuning_seeds, seconds, time.perf_counter() - t0)
    for scenario in SCENARIOS:
        print(f"{scenario} / {PRESET}, {args.seeds} seeds:")
        print(board.markdown_cell_table(scenario, PRESET))
    print(f"wrote {args.out}")
    return 0


def write_readme(
    args: argparse.Namespace,
    board: Any,
    chosen: dict[str, dict[str, Any]],
    rows: list[dict[str, Any]],
    tuning_seeds: dict[str, list[int]],
    seconds: dict[str, float],
    wall: float,
) -> None:
    versions = []
    for package in PACKAGES:
        try:
            versions.append(f"{package} {importlib.metadata.version(package)}")
        except importlib.metadata.PackageNotFoundError:
            versions.append(f"{package} (not installed)")
    lines = [
        "# The optimisers users try first, beside the Rust black-box learners",
        "",
        f"Written by `python bindings/examples/peers_compare.py{' --quick' if args.quick else ''}"
        f" --seeds {args.seeds} --out {args.out}"
        f"{f' --reuse-tuning {args.reuse_tuning}' if args.reuse_tuning else ''}` in {wall:.0f} s "
        f"(Python {sys.version.split()[0]}; {', '.join(versions)}).",
        "",
        "The peers (`throwlab.peers`) run as Python learners by the Rust runner, on the same "
        "scenarios, env seeds and metrics as the Rust learners, and are ranked here as "
        "external rows (`leaderboard.md`, `.json`, `.csv`, figures). Each works per goal on "
        "the offset from the `model-inverse` prior in the scaled command z, every point "
        "projected onto F inside h_M in Rust, loss ‖e‖² with (0.5 m)² for a throw without "
        "measurement (as spsa, fdsa, cmaes, cem, pgpe). Rust learners: their committed "
        "tuned settings (eval/tuned/budget), reference settings on paper.",
        "",
        "| peer | chosen on `budget`, tuning seeds | settings | main knob: values tried "
        "(chosen in bold) | interior | second knob: values tried | tuning throws |",
        "|---|---|---|---|---|---|---:|",
    ]
    for name, settings in chosen.items():
        s = tuning_seeds[name]
        mine = [r for r in rows if r["peer"] == name]
        knob = PRIMARY[name][0]
        tried = sorted({json.loads(r["settings"])[knob] for r in mine})
        value = settings[knob]
        where = (
            "—" if len(tried) < 3
            else "no (low end)" if value == tried[0]
            else "no (high end)" if value == tried[-1] else "yes"
        )
        main = ", ".join(f"**{v:g}**" if v == value else f"{v:g}" for v in tried)
        if name in SECONDARY and any(r["stage"] == "second" for r in mine):
            knob2, vals = SECONDARY[name]
            picked = settings.get(knob2, "default")
            second = f"`{knob2}`: " + ", ".join(
                f"**{v}**" if v == picked else f"{v}" for v in ["default", *vals]
            )
        else:
            second = "—"
        throws = sum(int(r["throws"]) for r in mine)
        lines.append(
            f"| `{name}` | {s[0]}..{s[-1]} | `{json.dumps(settings, sort_keys=True)}` | "
            f"`{knob}`: {main} | {where} | {second} | {throws:,} |"
        )
    lines += [
        "",
        "Every grid point tried and its score: `tuning.csv` (the score of `throwlab tune`). "
        f"The main knob's grid is extended (by its ratio, at most {EXTEND} points) while the "
        "best value is at an end; the second knob is tried at the best main value. Tuning "
        "throws: all throws of all tuning episodes of the peer (the Rust learners' "
        "`tuning_throws` in eval/tuned/budget, e.g. 1,753,600 for `cmaes`: 256 trials of "
        "successive halving on 32 seeds).",
        "",
        f"Censored: `skopt-gp` fits its GP for its first `calls` "
        f"({chosen.get('skopt-gp', {}).get('calls', '-')}) "
        "throws of a goal only, then keeps throwing the best point it saw (its GP refit is "
        "too slow for 400 throws × 32 seeds here); on `paper` (17 and 15 throws per goal) "
        "that budget is never reached. "
        "NGOpt is given the declared budget of its settings (default 400) and the function "
        "declared noisy, whatever the scenario (a learner does not know the scenario's "
        "length). Optuna TPE is told the "
        "loss of the point it suggested; the throw is its projection onto F.",
        "",
        "Seconds per (peer, scenario) for all evaluation seeds: "
        + ", ".join(f"{k} {v:.0f}" for k, v in seconds.items())
        + ".",
        "",
    ]
    for scenario in SCENARIOS:
        lines += [f"## {scenario} / {PRESET}, {args.seeds} seeds", "",
                  board.markdown_cell_table(scenario, PRESET), ""]
    readme = args.out / "README.md"
    kept = ""
    if readme.exists() and KEEP in readme.read_text():
        kept = readme.read_text().split(KEEP, 1)[1]
    readme.write_text("\n".join(lines) + "\n" + KEEP + kept)


if __name__ == "__main__":
    sys.exit(main())
