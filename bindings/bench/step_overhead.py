"""Step overhead and vector throughput of the throwlab Python bindings (a script, not a test).

    python bindings/bench/step_overhead.py [--envs 256] [--seconds 2]

1. One ``ThrowEnv.step`` (a whole simulated throw, Rust) against one step of Gymnasium's
   ``Pendulum-v1`` (pure Python/NumPy), both unwrapped, in the same process, timed in
   interleaved rounds of ~5 ms batches (the median of the per-round ratios is the figure
   least moved by other load on the machine); the same with ``info="minimal"``; and the
   same throw stepped in Rust alone (``_native.ThrowEnv.bench_steps``), so that
   ``step - rust`` is the Python binding's overhead per step.
2. ``ThrowVectorEnv`` throughput with 256 envs, with ``copy=False`` (the Rust-written
   buffers) and ``copy=True``, and the SB3 adapter.

Targets (issue 28, on the 2-core machine): a Python step at most 0.6x a ``Pendulum-v1``
step, binding overhead at most 0.6 us, ``ThrowVectorEnv(256)`` at least 400,000 throws/s
on 2 threads. The script reports whether each is met; it fails on none (CI runs it with
small arguments to check that it runs, scripts/run-examples.sh).

Build in release mode first (``maturin develop --release -m bindings/Cargo.toml``).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import gymnasium as gym
import numpy as np

import throwlab

try:  # the SB3 adapter's row needs stable-baselines3 (the extra `sb3`)
    from throwlab.sb3 import ThrowVecEnv
except ImportError:
    ThrowVecEnv = None

#: The most throws of an episode, the bound of ``EnvConfig::max_throws`` (``MAX_THROWS``).
MAX_THROWS = 1_000_000
#: Issue 28's targets: step / Pendulum-v1 step, binding overhead (us), vector throws/s.
TARGET_RATIO = 0.6
TARGET_OVERHEAD_US = 0.6
TARGET_THROWS_PER_S = 400_000


def batch_size(fn, target: float = 0.005) -> int:
    """Calls per batch so that a batch lasts about `target` seconds."""
    n = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        if time.perf_counter() - t0 > target:
            return n
        n *= 2


def per_call(fn, seconds: float) -> float:
    """Median seconds per call over batches lasting about `seconds` in total."""
    n = batch_size(fn, 0.01)
    samples = []
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n)
    return float(np.median(samples))


def interleaved(fns, seconds: float) -> list[list[float]]:
    """Seconds per call of each function, in rounds that time one short batch of each in
    turn, so that load from elsewhere on the machine hits all of them alike."""
    sizes = [batch_size(fn) for fn in fns]
    samples: list[list[float]] = [[] for _ in fns]
    end = time.perf_counter() + seconds * len(fns)
    while time.perf_counter() < end:
        for fn, n, out in zip(fns, sizes, samples):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            out.append((time.perf_counter() - t0) / n)
    return samples


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", type=int, default=256)
    ap.add_argument("--seconds", type=float, default=2.0)
    args = ap.parse_args()
    rng = np.random.default_rng(0)

    # The longest episode the env allows (EnvConfig::max_throws <= MAX_THROWS = 10^6); a
    # long run (--seconds 2 steps it about 300,000 times) starts the next episode when one
    # is truncated, at the cost of one tuple index per step.
    env = throwlab.ThrowEnv(goals="random", max_throws=MAX_THROWS)
    env.reset(seed=0)

    def throw() -> None:
        if env.step(action)[3]:
            env.reset()

    minimal = throwlab.ThrowEnv(goals="random", max_throws=MAX_THROWS, info="minimal")
    minimal.reset(seed=0)

    def throw_minimal() -> None:
        if minimal.step(action)[3]:
            minimal.reset()

    action = np.array(env.normalize_command(-2400.0, 184.0, -0.1), dtype=np.float32)
    pendulum = gym.make("Pendulum-v1").unwrapped
    pendulum.reset(seed=0)
    p_action = np.array([0.5], dtype=np.float32)
    rust_env = throwlab.ThrowEnv(goals="random", max_throws=MAX_THROWS)
    rust_env.reset(seed=1)
    rust_action = tuple(float(x) for x in action)
    rust_batch = 64
    throw_samples, minimal_samples, pendulum_samples, rust_samples = interleaved(
        [
            throw,
            throw_minimal,
            lambda: pendulum.step(p_action),
            # 64 throws in one call, no Python per throw.
            lambda: rust_env.unwrapped._env.bench_steps(rust_action, rust_batch),
        ],
        args.seconds,
    )
    throw_s = float(np.median(throw_samples))
    minimal_s = float(np.median(minimal_samples))
    pendulum_s = float(np.median(pendulum_samples))
    rust_s = float(np.median(rust_samples)) / rust_batch
    # The ratio of each round's pair: the two batches ran back to back, so a disturbance
    # that slows one round slows both.
    round_ratio = float(np.median(np.array(throw_samples) / np.array(pendulum_samples)))

    n = args.envs
    actions = rng.uniform(-1, 1, size=(n, 3)).astype(np.float32)
    results = {}
    for copy in (False, True):
        venv = throwlab.ThrowVectorEnv(n, goals="random", copy=copy)
        venv.reset(seed=0)
        s = per_call(lambda: venv.step(actions), args.seconds)
        results[f"vector_copy_{copy}"] = n / s
    results["sb3_adapter"] = None
    if ThrowVecEnv is not None:
        sb3 = ThrowVecEnv(n, goals="random")
        sb3.seed(0)
        sb3.reset()
        s = per_call(lambda: sb3.step(actions), args.seconds)
        results["sb3_adapter"] = n / s

    report = {
        "cpus": os.cpu_count(),
        "throwenv_step_us": throw_s * 1e6,
        "pendulum_v1_step_us": pendulum_s * 1e6,
        "ratio_throw_over_pendulum": throw_s / pendulum_s,
        "ratio_median_of_rounds": round_ratio,
        "rounds": len(throw_samples),
        "rust_throw_only_us": rust_s * 1e6,
        "binding_overhead_us": (throw_s - rust_s) * 1e6,
        "throwenv_step_minimal_info_us": minimal_s * 1e6,
        "binding_overhead_minimal_info_us": (minimal_s - rust_s) * 1e6,
        "num_envs": n,
        "vector_throws_per_s_copy_false": results["vector_copy_False"],
        "vector_throws_per_s_copy_true": results["vector_copy_True"],
        "sb3_adapter_throws_per_s": results["sb3_adapter"],
        "target_ratio": TARGET_RATIO,
        "target_overhead_us": TARGET_OVERHEAD_US,
        "target_throws_per_s": TARGET_THROWS_PER_S,
    }
    print(f"ThrowEnv.step (one whole throw): {report['throwenv_step_us']:8.2f} us")
    print(f"Pendulum-v1 step:                {report['pendulum_v1_step_us']:8.2f} us")
    print(f"  ratio throw / pendulum step:   {report['ratio_throw_over_pendulum']:8.2f}")
    print(f"  median ratio of {len(throw_samples)} rounds:   {round_ratio:8.2f}")
    print(f"the throw in Rust alone:         {report['rust_throw_only_us']:8.2f} us")
    print(f"  binding overhead per step:     {report['binding_overhead_us']:8.2f} us")
    print(f"ThrowEnv.step, info=\"minimal\":   {report['throwenv_step_minimal_info_us']:8.2f} us")
    print(f"  binding overhead per step:     {report['binding_overhead_minimal_info_us']:8.2f} us")
    print(f"ThrowVectorEnv({n}) copy=False: {results['vector_copy_False']:10.0f} throws/s")
    print(f"ThrowVectorEnv({n}) copy=True:  {results['vector_copy_True']:10.0f} throws/s")
    if results["sb3_adapter"] is None:
        print(f"sb3 ThrowVecEnv({n}):           (stable-baselines3 is not installed)")
    else:
        print(f"sb3 ThrowVecEnv({n}):           {results['sb3_adapter']:10.0f} throws/s")

    def met(ok: bool) -> str:
        return "met" if ok else "NOT met"

    print(f"targets (issue 28, {os.cpu_count()} cores):")
    print(f"  step <= {TARGET_RATIO}x Pendulum-v1: {met(round_ratio <= TARGET_RATIO)}")
    print(
        f"  binding overhead <= {TARGET_OVERHEAD_US} us: "
        f"{met(report['binding_overhead_us'] <= TARGET_OVERHEAD_US)} (info=\"full\"), "
        f"{met(report['binding_overhead_minimal_info_us'] <= TARGET_OVERHEAD_US)} "
        '(info="minimal")'
    )
    ok = results["vector_copy_False"] >= TARGET_THROWS_PER_S
    print(f"  ThrowVectorEnv({n}) >= {TARGET_THROWS_PER_S:,} throws/s: {met(ok)}")
    print(json.dumps(report))


if __name__ == "__main__":
    main()
