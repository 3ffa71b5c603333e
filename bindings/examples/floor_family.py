"""Scan the one-parameter family of commands that hit one goal, and the noise floor of each.

Three parameters (α, β, θs) and a two-dimensional goal leave a curve of commands that all
hit it. This walks that curve from a start command in steps of α, solving (β, θs) with
Newton's method on a noise-free copy of the world (μ, r_c and camera noise switched off),
and throws each member ``--throws`` times on the noisy preset: the share within ε of the
throws' own mean is the floor at that goal *for that command* (``throwlab floor`` measures
it for the command a learner converges to). Issue #10 used it to ask whether a perfect
learner could hold ε in the fast corner of G by choosing its command (README, noise
floor). Members beyond the torque row of h_M (β > τmax/I) are not walked into. With the
2^20-count encoder of before issue #10 (``--config docs/figures/floor/joint-encoder-2-20.toml``)
the throw is too jagged in the command for Newton's method (docs/site/noise-floor.md).

    python bindings/examples/floor_family.py --goal 0.30 0.42 \\
        --start -2647.34 241.616 -1.01453
"""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

import throwlab

TORQUE_LIMIT_BETA = 18.0 / 0.074  # τmax / I, rad/s² [paper, eq. 12]
TOLERANCE = 5e-4  # m: how close a member hits the goal in the noise-free world
QUIET = {
    "friction": {"mu_std": 0.0},
    "object": {"placement_std": 0.0},
    "camera": {"noise_std": 0.0},
}


def make_env(goal: tuple[float, float], config_file: str | None, quiet: bool) -> throwlab.ThrowEnv:
    sim: dict[str, Any] = dict(QUIET) if quiet else {}
    return throwlab.ThrowEnv(
        config_file=config_file,
        config={"sim": sim, "max_throws": 100_000, "goals": {"kind": "fixed", "goal": list(goal)}},
    )


def apex(env: throwlab.ThrowEnv, command: tuple[float, float, float]) -> np.ndarray | None:
    info = env.step_command(*command)[4]
    return None if info["measured_apex"] is None else np.asarray(info["measured_apex"])


def solve(env: throwlab.ThrowEnv, goal: np.ndarray, alpha: float, start: np.ndarray) -> np.ndarray | None:
    """(β, θs) that hit ``goal`` at this α to ``TOLERANCE``, or None (no measurement, no
    convergence, or a step outside the command domain or beyond the torque limit).

    With a quantised encoder the throw is a jagged function of the command below about
    0.1 rad/s² (docs/site/noise-floor.md), so this is Newton's method on central differences
    over ±0.5 rad/s² and ±2 mrad, with each step clipped to 1 rad/s² and 10 mrad."""
    u = start.astype(float).copy()
    half = np.array([0.5, 2e-3])
    clip = np.array([1.0, 1e-2])

    def inside(v: np.ndarray) -> bool:
        return 0.0 < v[0] <= TORQUE_LIMIT_BETA and -math.pi / 2 < v[1] < 0.0

    for _ in range(40):
        if not inside(u):
            return None
        a = apex(env, (alpha, u[0], u[1]))
        if a is None:
            return None
        if np.linalg.norm(a - goal) < TOLERANCE:
            return u
        jac = np.zeros((2, 2))
        for k in range(2):
            lo, hi = u.copy(), u.copy()
            lo[k] -= half[k]
            hi[k] += half[k]
            if not (inside(lo) and inside(hi)):
                hi, lo = u.copy(), lo if inside(lo) else u.copy()
            pa, pb = apex(env, (alpha, hi[0], hi[1])), apex(env, (alpha, lo[0], lo[1]))
            if pa is None or pb is None or hi[k] == lo[k]:
                return None
            jac[:, k] = (pa - pb) / (hi[k] - lo[k])
        step = np.linalg.solve(jac, a - goal)
        u = u - np.clip(step, -clip, clip)
    return None


def floor(env: throwlab.ThrowEnv, command: tuple[float, float, float], throws: int) -> tuple[float, float, float]:
    points = [p for p in (apex(env, command) for _ in range(throws)) if p is not None]
    if len(points) < 2:
        return 0.0, math.nan, math.nan
    a = np.asarray(points)
    within = np.linalg.norm(a - a.mean(axis=0), axis=1) <= throwlab.EPSILON
    sd = a.std(axis=0, ddof=1) * 1e3
    return float(within.sum()) / throws, float(sd[0]), float(sd[1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--goal", type=float, nargs=2, required=True, metavar=("X", "Y"))
    p.add_argument("--start", type=float, nargs=3, required=True, metavar=("ALPHA", "BETA", "THETA_S"),
                   help="a command that hits the goal (e.g. from throwlab floor's floor.csv)")
    p.add_argument("--config", default=None, help="an env TOML (as throwlab floor --config)")
    p.add_argument("--alpha-step", type=float, default=100.0, help="rad/s³ between members")
    p.add_argument("--members", type=int, default=12, help="members walked each way")
    p.add_argument("--throws", type=int, default=200)
    p.add_argument("--seed", type=int, default=7)
    args = p.parse_args()
    goal = np.asarray(args.goal)
    quiet = make_env(tuple(args.goal), args.config, quiet=True)
    quiet.reset(seed=0)
    noisy = make_env(tuple(args.goal), args.config, quiet=False)
    noisy.reset(seed=args.seed)
    rows = []
    for direction in (-1.0, 1.0):
        alpha, u = args.start[0], np.asarray(args.start[1:])
        if direction > 0:  # the start member was thrown on the way down
            alpha += args.alpha_step
        for _ in range(args.members):
            if alpha >= 0.0:
                break
            solved = solve(quiet, goal, alpha, u)
            if solved is None:
                break
            command = (alpha, float(solved[0]), float(solved[1]))
            rows.append((command, *floor(noisy, command, args.throws)))
            u = solved
            alpha += direction * args.alpha_step
    print(f"goal ({goal[0]:.3f}, {goal[1]:.3f}) m, {args.throws} throws per member")
    print(f"{'alpha':>9} {'beta':>8} {'theta_s':>8} {'peak rad/s':>10} {'share':>6} {'sd x mm':>8} {'sd y mm':>8}")
    for (a, b, t), share, sx, sy in sorted(rows):
        print(f"{a:9.1f} {b:8.2f} {t:8.4f} {b * b / (-2 * a):10.2f} {share:6.3f} {sx:8.2f} {sy:8.2f}")
    if rows:
        best = max(rows, key=lambda r: r[1])
        print(f"best share {best[1]:.3f} at command ({best[0][0]:.1f}, {best[0][1]:.2f}, {best[0][2]:.4f})")
    else:
        print("no member found: give a --start command that hits the goal")


if __name__ == "__main__":
    main()
