#!/usr/bin/env python3
"""Our throw against MuJoCo's Euler rollout of the same arm, ball and PD servo (issue 28).

The same simulated throw, side by side in one process:

* **ours**: one ``paper`` throw of the command (``_native.ThrowEnv.bench_steps``, the
  throw stepped in Rust with no Python in the loop: the criterion bench ``throw/paper``'s
  work), and its true apex with the per-throw draws of μ and of the placement switched
  off (so that one number is the reference);
* **MuJoCo**: an MJCF model built here from the *same config* (``config_json`` of the
  preset: nothing is restated): the arm on a hinge (inertia, link mass at its centre of
  mass, viscous and Coulomb friction, hard stops), the beanbag as a sphere on two slide
  joints (it cannot roll, as SPEC §5's point mass does not) on the arm's surface
  (frictionless) against its wall (friction μ), the PD servo as an affine
  actuator ``τ = Kp (θd + Kd/Kp θ̇d) − Kp θ − Kd θ̇`` clipped to ±τmax, its set point held
  per control period (a zero-order hold, SPEC §4), quadratic drag on the ball (MuJoCo's
  ellipsoid fluid model with its blunt-drag coefficient set to ½ C_d, no lift), rolled
  out with ``integrator="Euler"`` by ``mujoco.rollout`` (C++, one thread, no Python per
  step) for the simulated time our throw covers: from the command's start to the end of
  the camera window after release (SPEC §6).

MuJoCo's servo here is *simpler* than ours (no encoder quantisation, no one-tick delay,
no current-loop lag, no back-EMF fall-off of the torque; SPEC §4), and its release is its
soft contact opening rather than the root of eq. 10: both make its rollout cheaper, not
dearer, so the ratio is, if anything, in MuJoCo's favour.

MuJoCo's step size is its own choice, so the script sweeps it: for each Euler step it
prints the time per throw, MuJoCo's apex and its distance from MuJoCo's apex at the
finest step (self-convergence) and from ours. Two ratios are reported:

* at the control period's step (1 ms; the coarsest step the 1 kHz servo allows, and the
  one issue 28's 1.42 ms matches): MuJoCo's cheapest rollout, though its apex there is
  centimetres from its own converged one. **The target is judged on this one.**
* at the coarsest step whose apex is within ``--converged-mm`` (1 mm) of MuJoCo's finest:
  the cheapest rollout accurate by MuJoCo's own standard (the fairer physics, the larger
  ratio).

Usage::

    python benches/peers/mujoco_compare.py [--steps 1e-3 5e-4 2e-4 1e-4 5e-5] \\
        [--repeat 20] [--our-throws 20000] [--json out.json]

Target (issue 28): ours at least 350× faster. The script reports whether it is met and
fails only on a broken run (CI runs it with small arguments, scripts/run-examples.sh).
Needs ``mujoco`` (pinned in benches/peers/requirements.txt).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable

import mujoco
import mujoco.rollout
import numpy as np

from throwlab import _native

#: The command thrown (α, β, θs): the criterion bench ``throw/paper``'s.
COMMAND = (-2400.0, 184.0, -0.1)
#: Issue 28's target: ours at least this many times faster than MuJoCo's rollout.
TARGET_RATIO = 350.0


def paper_sim() -> dict:
    """The ``paper`` preset's physical parameters, from Rust (``config_json``)."""
    return json.loads(_native.config_json(_native.preset_config("paper")))["sim"]


def reference_config() -> str:
    """The paper preset with the per-throw draws of μ and of the placement off, so that the
    true apex of one throw is the reference for the command (nothing else changes)."""
    overrides = {"sim": {"friction": {"mu_std": 0.0}, "object": {"placement_std": 0.0}}}
    return _native.resolve_config(None, json.dumps(overrides))


def our_reference() -> tuple[tuple[float, float], float]:
    """The reference true apex of the command and its release time (SPEC §5, §6)."""
    env = _native.ThrowEnv(reference_config())
    env.reset(seed=0)
    _, _, _, _, info = env.step_command(*COMMAND)
    if info["status"] != "measured":
        raise SystemExit(f"our reference throw failed: {info['status']}")
    return tuple(info["true_apex"]), float(info["release"]["time"])


def our_timer(throws: int) -> Callable[[], float]:
    """Seconds per ``paper`` throw of the command, stepped in Rust (one call: ``throws``
    throws in 16 batches, their median)."""
    timed = _native.ThrowEnv(_native.preset_config("paper"))
    timed.reset(seed=0)
    action = tuple(float(a) for a in timed.normalize_command(*COMMAND))
    return lambda: timed.bench_steps(action, throws)


def mjcf(sim: dict, timestep: float) -> str:
    """The arm, ball and servo as MJCF. MuJoCo's z is our y (up), its x ours; the hinge
    turns about −y so that θ > 0 lifts the tip (SPEC §2)."""
    arm, motor, servo, obj = sim["arm"], sim["motor"], sim["servo"], sim["object"]
    air, fric = sim["air"], sim["friction"]
    l, wall = arm["radius"], arm["wall_height"]
    r = obj["diameter"] / 2
    # The total inertia about the joint includes the link mass at its centre of mass.
    i_joint = arm["inertia"] - arm["link_mass"] * arm["link_center_of_mass"] ** 2
    if i_joint <= 0:
        raise SystemExit("the arm's inertia is below its link mass's share")
    i_ball = 0.4 * obj["mass"] * r * r
    kp, kd, tmax = servo["kp"], servo["kd"], motor["torque_max"]
    no_drag = 'fluidshape="ellipsoid" fluidcoef="0 0 0 0 0"'
    return f"""
<mujoco model="throwlab-arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep!r}" integrator="Euler" gravity="0 0 {-sim['gravity']!r}"
          density="{air['density']!r}" viscosity="0"/>
  <worldbody>
    <body name="arm">
      <joint name="shoulder" type="hinge" axis="0 -1 0" damping="{arm['viscous_friction']!r}"
             frictionloss="{arm['coulomb_friction']!r}"
             range="{arm['lower_stop']!r} {arm['upper_stop']!r}"/>
      <inertial pos="{arm['link_center_of_mass']!r} 0 0" mass="{arm['link_mass']!r}"
                diaginertia="{i_joint / 100!r} {i_joint!r} {i_joint!r}"/>
      <geom name="surface" type="box" pos="{l / 2!r} 0 -0.005" size="{l / 2!r} 0.03 0.005"
            condim="1" friction="0 0 0" {no_drag}/>
      <geom name="wall" type="box" pos="{l + 0.005!r} 0 {wall / 2!r}"
            size="0.005 0.03 {wall / 2!r}" condim="3" friction="{fric['mu_nominal']!r} 0 0"
            {no_drag}/>
    </body>
    <body name="ball">
      <joint name="ball_x" type="slide" axis="1 0 0"/>
      <joint name="ball_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{obj['mass']!r}"
                diaginertia="{i_ball!r} {i_ball!r} {i_ball!r}"/>
      <geom type="sphere" size="{r!r}" condim="1" friction="0 0 0" fluidshape="ellipsoid"
            fluidcoef="{air['drag_coefficient'] / 2!r} 0 0 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <general joint="shoulder" gainprm="{kp!r}" biastype="affine" biasprm="0 {-kp!r} {-kd!r}"
             forcerange="{-tmax!r} {tmax!r}"/>
  </actuator>
</mujoco>"""


def set_points(sim: dict, timestep: float, nstep: int) -> np.ndarray:
    """The actuator's control per MuJoCo step: θd + Kd/Kp θ̇d of the cubic (eq. 1–6, SPEC
    §3, with the mirrored return and the hold), held per control period."""
    a, b, ts = COMMAND
    servo = sim["servo"]
    period = servo["control_period"]
    t = np.arange(nstep) * timestep
    tick = np.floor(t / period + 1e-9) * period
    t_stop = -2.0 * b / a

    def cubic(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return a * s**3 / 6 + b * s**2 / 2 + ts, a * s**2 / 2 + b * s

    th, thd = cubic(np.minimum(tick, t_stop))
    back = (tick > t_stop) & (tick < 2 * t_stop)
    th_b, thd_b = cubic(2 * t_stop - tick)
    th = np.where(back, th_b, th)
    thd = np.where(back, -thd_b, thd)
    hold = tick >= 2 * t_stop
    th = np.where(hold, ts, th)
    thd = np.where(hold, 0.0, thd)
    return (th + servo["kd"] / servo["kp"] * thd).reshape(1, nstep, 1)


class MujocoThrow:
    """MuJoCo's rollout of the command at one Euler step over ``duration`` seconds."""

    def __init__(self, sim: dict, timestep: float, duration: float) -> None:
        self.timestep = timestep
        self.model = mujoco.MjModel.from_xml_string(mjcf(sim, timestep))
        self.data = mujoco.MjData(self.model)
        ts = COMMAND[2]
        # The arm at θs, the ball at its place on the arm (SPEC §2), both at rest.
        self.data.qpos[0] = ts
        rc, hc = sim["object"]["center_radius"], sim["object"]["center_height"]
        self.data.qpos[1:3] = [rc * math.cos(ts) - hc * math.sin(ts),
                               rc * math.sin(ts) + hc * math.cos(ts)]
        mujoco.mj_forward(self.model, self.data)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.state0 = np.empty((1, mujoco.mj_stateSize(self.model, spec)))
        mujoco.mj_getState(self.model, self.data, self.state0[0], spec)
        self.nstep = int(math.ceil(duration / timestep))
        self.control = set_points(sim, timestep, self.nstep)
        self.state = np.empty((1, self.nstep, self.state0.shape[1]))

    def run(self) -> float:
        """One rollout; its wall time, s."""
        t0 = time.perf_counter()
        mujoco.rollout.rollout(self.model, self.data, self.state0, self.control,
                               state=self.state, nstep=self.nstep)
        return time.perf_counter() - t0

    def apex(self) -> tuple[tuple[float, float], bool]:
        """The ball's apex in the last rollout (the parabola through the three samples
        around the highest) and whether the ball left the arm."""
        # FULLPHYSICS: time, qpos (hinge, ball x, ball z), ...
        x, z = self.state[0, :, 2], self.state[0, :, 3]
        k = int(np.argmax(z))
        apex = (float(x[k]), float(z[k]))
        if 0 < k < self.nstep - 1:
            den = z[k - 1] - 2 * z[k] + z[k + 1]
            if den < 0:
                s = 0.5 * (z[k - 1] - z[k + 1]) / den
                apex = (float(x[k] + s * 0.5 * (x[k + 1] - x[k - 1])),
                        float(z[k] - 0.25 * (z[k - 1] - z[k + 1]) * s))
        return apex, bool(z[-1] < z[k] - 1e-3)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=float, nargs="+", default=[1e-3, 5e-4, 2e-4, 1e-4, 5e-5],
                    help="MuJoCo Euler step sizes, s")
    ap.add_argument("--repeat", type=int, default=20,
                    help="interleaved rounds (ours, then each MuJoCo rollout once)")
    ap.add_argument("--our-throws", type=int, default=20_000, help="our throws timed")
    ap.add_argument("--converged-mm", type=float, default=1.0,
                    help="an apex within this of MuJoCo's finest counts as converged")
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    if not all(1e-6 <= s <= 1e-2 for s in args.steps):
        ap.error("--steps must lie in [1e-6, 1e-2] s")
    if not 1 <= args.repeat <= 10_000 or not 16 <= args.our_throws <= 10_000_000:
        ap.error("--repeat must be in 1..=10000 and --our-throws in 16..=10000000")
    if not args.converged_mm > 0:
        ap.error("--converged-mm must be positive")

    sim = paper_sim()
    ours_apex, release = our_reference()
    cam = sim["camera"]
    duration = release + cam["start_delay"] + cam["window"]
    throws = [MujocoThrow(sim, s, duration) for s in sorted(args.steps)]
    ours = our_timer(args.our_throws)
    # Interleaved rounds: each round times ours, then every MuJoCo rollout; a ratio is the
    # median over rounds of the round's ratio (the figure least moved by other load).
    ours_s, seconds = [], [[] for _ in throws]
    for _ in range(args.repeat):
        ours_s.append(ours())
        for t, out in zip(throws, seconds):
            out.append(t.run())
    rows = []
    for t, secs in zip(throws, seconds):
        apex, left = t.apex()
        rows.append({"timestep": t.timestep, "steps": t.nstep, "seconds": float(np.median(secs)),
                     "ratio": float(np.median(np.array(secs) / np.array(ours_s))),
                     "apex": apex, "ball_left_the_arm": left})
    ours_med = float(np.median(ours_s))
    finest = rows[0]["apex"]
    print(f"MuJoCo {mujoco.__version__}, Euler, one thread; {duration * 1e3:.0f} ms simulated "
          f"(release at {release * 1e3:.1f} ms + the camera window); {args.repeat} rounds")
    print(f"ours: {ours_med * 1e6:.2f} us per paper throw, true apex "
          f"({ours_apex[0]:.4f}, {ours_apex[1]:.4f}) m")
    print("| Euler step | steps | MuJoCo per throw | ratio to ours | apex, m | from finest, mm "
          "| from ours, mm |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        r["from_finest_mm"] = 1e3 * math.dist(r["apex"], finest)
        r["from_ours_mm"] = 1e3 * math.dist(r["apex"], ours_apex)
        print(f"| {r['timestep']:g} s | {r['steps']} | {r['seconds'] * 1e3:.3f} ms | "
              f"{r['ratio']:.0f}x | ({r['apex'][0]:.4f}, {r['apex'][1]:.4f}) | "
              f"{r['from_finest_mm']:.2f} | {r['from_ours_mm']:.2f} |")
    if not all(r["ball_left_the_arm"] for r in rows):
        print("mujoco_compare: the ball never left the arm in some rollout", file=sys.stderr)
        return 1
    converged = [r for r in rows if r["from_finest_mm"] <= args.converged_mm]
    conv = max(converged, key=lambda r: r["timestep"])
    period = sim["servo"]["control_period"]
    cheapest = [r for r in rows if abs(r["timestep"] - period) <= 1e-12]
    print(f"the coarsest step within {args.converged_mm:g} mm of MuJoCo's finest, "
          f"{conv['timestep']:g} s: {conv['ratio']:.0f}x ours")
    head = cheapest[0] if cheapest else None
    if head is None:
        print(f"the control period's step ({period:g} s) was not among --steps: "
              "the target is not judged")
    else:
        met = "met" if head["ratio"] >= TARGET_RATIO else "NOT met"
        print(f"at the control period's step, {period:g} s: {head['ratio']:.0f}x ours "
              f"(target >= {TARGET_RATIO:.0f}x: {met})")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"mujoco": mujoco.__version__, "command": COMMAND,
                       "ours_seconds": ours_med, "ours_apex": ours_apex,
                       "simulated_seconds": duration, "rows": rows,
                       "converged_timestep": conv["timestep"], "converged_ratio": conv["ratio"],
                       "control_period_ratio": head["ratio"] if head else None},
                      f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
