#!/usr/bin/env python3
"""Compare our SQP on the paper's eq. 19 with scipy's SLSQP on the same instances.

Input: a JSON list of instances (as written by `throwlab nlp-instances --out FILE`), each
holding the
virtual goal, u_prev, the weights, the model parameters and margins, whether the actuator
limit rows are on, the variable and row scales, and our solution u, objective and solve
time (µs).

Each instance is solved by `scipy.optimize.minimize(method="SLSQP")` from u_prev, on the
same scaled variables ũ = u / s and scaled h_M rows as ours, with hand-derived analytic
gradients (checked against central differences at the start of the run). The script
prints the median time ratio scipy / ours and checks that our objective is never worse
than scipy's by more than 1e-8 (prints the worst instance).

Usage: python slsqp_compare.py instances.json [--repeat 3] [--ftol 1e-14]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.optimize import minimize


class Eq19:
    """Eq. 19 of the paper on scaled variables z = u / s (SPEC §9)."""

    def __init__(self, inst: dict):
        p = inst["params"]
        self.l, self.g, self.mu = p["l"], p["g"], p["mu"]
        self.tau_max, self.thd_max, self.inertia = p["tau_max"], p["theta_dot_max"], p["inertia"]
        m = inst["margins"]
        self.alpha_max, self.beta_min = m["alpha_max"], m["beta_min"]
        self.ts_margin, self.t_min = m["theta_s_margin"], m["t_min"]
        self.limits = bool(inst["with_actuator_limits"])
        w = inst["weights"]
        self.wx, self.wy, self.wt = w["wx"], w["wy"], w["wt"]
        self.wu = np.asarray(w["wu"], dtype=float)
        self.goal = np.asarray(inst["goal"], dtype=float)
        self.s = np.asarray(inst["scale"], dtype=float)
        self.row_scale = np.asarray(inst["row_scale"], dtype=float)
        self.z_prev = np.asarray(inst["u_prev"], dtype=float) / self.s

    # --- model (natural units) -------------------------------------------------------
    def release(self, u):
        a, b, ts, t = u
        th = a * t**3 / 6 + b * t**2 / 2 + ts
        thd = a * t**2 / 2 + b * t
        thdd = a * t + b
        # d/du of (θ, θ̇, θ̈), u = (α, β, θs, t)
        dth = np.array([t**3 / 6, t**2 / 2, 1.0, thd])
        dthd = np.array([t**2 / 2, t, 0.0, thdd])
        dthdd = np.array([t, 1.0, 0.0, a])
        return th, thd, thdd, dth, dthd, dthdd

    def apex(self, u):
        """Apex (x, y) and its Jacobian wrt u (2 × 4)."""
        l, g = self.l, self.g
        th, thd, _, dth, dthd, _ = self.release(u)
        s, c = math.sin(th), math.cos(th)
        v = l * thd
        # x = l c − v² s c / g ; y = l s + v² c² / (2 g)
        x = l * c - v * v * s * c / g
        y = l * s + v * v * c * c / (2 * g)
        dx_dth = -l * s - v * v * (c * c - s * s) / g
        dx_dthd = -2 * l * l * thd * s * c / g
        dy_dth = l * c - v * v * c * s / g
        dy_dthd = l * l * thd * c * c / g
        jac = np.vstack([dx_dth * dth + dx_dthd * dthd, dy_dth * dth + dy_dthd * dthd])
        return np.array([x, y]), jac

    def h_t(self, u):
        """Throwing condition h_T (m/s²) and its gradient wrt u."""
        l, g, mu = self.l, self.g, self.mu
        th, thd, thdd, dth, dthd, dthdd = self.release(u)
        s, c = math.sin(th), math.cos(th)
        h = l * thdd + g * c + mu * (l * thd * thd - g * s)
        dh = (-g * s - mu * g * c) * dth + 2 * mu * l * thd * dthd + l * dthdd
        return h, dh

    def h_m(self, u):
        """Actuator rows h_M ≤ 0 (natural units, order of model::actuator_rows), Jacobian."""
        a, b, ts, t = u
        k = self.tau_max / (2 * self.thd_max * self.inertia)
        rows = [a - self.alpha_max, self.beta_min - b]
        jac = [[1, 0, 0, 0], [0, -1, 0, 0]]
        if self.limits:
            rows += [b - self.tau_max / self.inertia, a + k * b]
            jac += [[0, 1, 0, 0], [1, k, 0, 0]]
        rows += [
            ts + self.ts_margin,
            -ts - math.pi / 2 + self.ts_margin,
            self.t_min - t,
            -(a * t + 2 * b),
        ]
        jac += [[0, 0, 1, 0], [0, 0, -1, 0], [0, 0, 0, -1], [-t, -2, 0, -a]]
        return np.array(rows), np.array(jac, dtype=float)

    # --- NLP on scaled variables -----------------------------------------------------
    def objective(self, z):
        u = z * self.s
        ap, _ = self.apex(u)
        ex, ey = self.goal - ap
        r = u[1] / u[0]
        dz = z - self.z_prev
        return self.wx * ex * ex + self.wy * ey * ey + self.wt * r * r + float(self.wu @ (dz * dz))

    def gradient(self, z):
        u = z * self.s
        a, b = u[0], u[1]
        ap, jap = self.apex(u)
        ex, ey = self.goal - ap
        r = b / a
        gu = -2 * self.wx * ex * jap[0] - 2 * self.wy * ey * jap[1]
        gu = gu + 2 * self.wt * r * np.array([-b / (a * a), 1 / a, 0.0, 0.0])
        return gu * self.s + 2 * self.wu * (z - self.z_prev)

    def eq(self, z):
        return np.array([self.h_t(z * self.s)[0]])

    def eq_jac(self, z):
        return (self.h_t(z * self.s)[1] * self.s)[None, :]

    def ineq(self, z):  # scipy: fun(z) >= 0
        return -self.h_m(z * self.s)[0] * self.row_scale

    def ineq_jac(self, z):
        return -(self.h_m(z * self.s)[1] * self.s[None, :]) * self.row_scale[:, None]


def fd_check(prob: Eq19, z: np.ndarray) -> float:
    """Worst relative error of the analytic derivatives against central differences."""
    worst = 0.0
    pairs = [
        (lambda v: np.array([prob.objective(v)]), lambda v: prob.gradient(v)[None, :]),
        (prob.eq, prob.eq_jac),
        (prob.ineq, prob.ineq_jac),
    ]
    for f, jf in pairs:
        ja = jf(z)
        jn = np.zeros_like(ja)
        for i in range(z.size):
            h = 1e-6 * max(1.0, abs(z[i]))
            e = np.zeros_like(z)
            e[i] = h
            jn[:, i] = (f(z + e) - f(z - e)) / (2 * h)
        scale = np.maximum(1.0, np.abs(ja)) if f is not pairs[0][0] else np.maximum(1e-3, np.abs(ja))
        worst = max(worst, float(np.max(np.abs(ja - jn) / scale)))
    return worst


def solve_scipy(prob: Eq19, ftol: float, maxiter: int):
    cons = [
        {"type": "eq", "fun": prob.eq, "jac": prob.eq_jac},
        {"type": "ineq", "fun": prob.ineq, "jac": prob.ineq_jac},
    ]
    return minimize(
        prob.objective,
        prob.z_prev.copy(),
        jac=prob.gradient,
        constraints=cons,
        method="SLSQP",
        options={"ftol": ftol, "maxiter": maxiter},
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("instances", help="JSON file: a list of instances (or {'instances': [...]})")
    ap.add_argument("--repeat", type=int, default=3, help="timed solves per instance (median)")
    ap.add_argument("--ftol", type=float, default=1e-14, help="SLSQP ftol")
    ap.add_argument("--maxiter", type=int, default=200, help="SLSQP maxiter")
    ap.add_argument("--tol", type=float, default=1e-8, help="allowed excess of our objective")
    args = ap.parse_args()

    with open(args.instances) as f:
        data = json.load(f)
    if isinstance(data, dict):
        data = data["instances"]
    if not data:
        print("no instances", file=sys.stderr)
        return 2

    # Derivative check on the first instances, at the start and at our solution.
    worst_fd = 0.0
    for inst in data[:5]:
        prob = Eq19(inst)
        worst_fd = max(worst_fd, fd_check(prob, prob.z_prev), fd_check(prob, np.asarray(inst["u"]) / prob.s))
    print(f"analytic vs central-difference derivatives: worst rel error {worst_fd:.2e}")
    if worst_fd > 1e-5:
        print("derivative check FAILED", file=sys.stderr)
        return 1

    ratios, t_scipy, t_ours, excess = [], [], [], []
    fails, infeasible = 0, 0
    worst = None
    for k, inst in enumerate(data):
        prob = Eq19(inst)
        times = []
        res = None
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            res = solve_scipy(prob, args.ftol, args.maxiter)
            times.append((time.perf_counter() - t0) * 1e6)
        ts = float(np.median(times))
        if not res.success:
            fails += 1
        feas = max(abs(prob.eq(res.x)[0]), float(np.max(np.maximum(-prob.ineq(res.x), 0.0))))
        if feas > 1e-8:
            infeasible += 1
        # Our objective recomputed by this script at our u (ties the two definitions).
        ours_here = prob.objective(np.asarray(inst["u"]) / prob.s)
        if abs(ours_here - inst["objective"]) > 1e-12 * max(1.0, abs(ours_here)) + 1e-15:
            print(f"instance {k}: our objective {inst['objective']} != recomputed {ours_here}", file=sys.stderr)
            return 1
        # Compare only against feasible scipy points.
        d = inst["objective"] - res.fun if feas <= 1e-8 else -math.inf
        excess.append(d)
        if worst is None or d > worst[0]:
            worst = (d, k, inst["objective"], res.fun, res.message, feas)
        t_scipy.append(ts)
        t_ours.append(inst["solve_time_us"])
        ratios.append(ts / inst["solve_time_us"])

    n = len(data)
    bad = sum(1 for d in excess if d > args.tol)
    print(f"instances: {n} ({sum(1 for i in data if not i['with_actuator_limits'])} without actuator limits)")
    print(f"scipy SLSQP: median {np.median(t_scipy):.1f} µs, {fails} not successful, {infeasible} infeasible (>1e-8)")
    print(f"ours:        median {np.median(t_ours):.1f} µs, statuses {sorted({i['status'] for i in data})}")
    print(f"time ratio scipy/ours: median {np.median(ratios):.2f} (min {np.min(ratios):.2f}, max {np.max(ratios):.2f})")
    d, k, jo, js, msg, feas = worst
    print(f"objective ours - scipy: worst {d:+.3e} at instance {k} (ours {jo:.12e}, scipy {js:.12e}, '{msg}', feas {feas:.1e})")
    print(f"instances with ours > scipy + {args.tol:g}: {bad}")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
