"""Two builds of the native module, side by side in one process (a script, not a test).

    python bindings/bench/compare_builds.py A.so B.so [--seconds 2] [--preset paper] [--new-bits]

On a shared machine a build's speed moves by tens of percent from one minute to the next
(`docs/site/speed.md`), so two builds timed in two processes compare two moments, not two
builds. Here both are loaded into the same interpreter (each copied to a file of its own,
so that two paths to one file are still two modules), one ``ThrowEnv`` from each, and
their steps are timed in interleaved rounds of short batches (``step_overhead.interleaved``):
a disturbance slows both alike, and the median of the per-round ratios is the figure. It
times two things per build:

* ``step``: one Python ``ThrowEnv.step`` with the default (full) info: the native method
  that ``throwlab.ThrowEnv.step`` is bound to, and what ``step_overhead.py`` times;
* ``rust``: the throw in Rust alone (``bench_steps``, 64 throws per call).

Both envs throw the same action from the same seed, so the script also checks that the
builds give the same observations, rewards and infos over the first throws (a build
setting must not change the bits) and exits 1 if they do not; ``--new-bits`` times them
anyway, for a change of code that means to change the bits. Both envs are built from the
installed package's config of the preset, every field written out: what differs is the
code, not a default, and the two builds must read the same config fields.

Build a variant with, for example, ``CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 maturin develop
--release -m bindings/Cargo.toml`` and copy ``bindings/python/throwlab/_native*.so`` aside
before building the other (or ``maturin build`` a wheel of another checkout and take the
``.so`` out of it). Measured with it: one codegen unit instead of 16 made a step 2-4 %
slower (``bindings/Cargo.toml``). CI runs it with the installed module against itself (an
A/A run).
"""

from __future__ import annotations

import argparse
import importlib.machinery
import importlib.util
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

import numpy as np

import throwlab

sys.path.insert(0, str(Path(__file__).resolve().parent))
from step_overhead import MAX_THROWS, interleaved  # noqa: E402

#: Throws compared bit for bit before the timing.
CHECKED_THROWS = 200
#: Throws per `bench_steps` call.
RUST_BATCH = 64


def load(path: Path, copy_dir: Path, index: int) -> ModuleType:
    """The native module at `path`, loaded from a copy of its own."""
    copy = copy_dir / f"build{index}" / path.name
    copy.parent.mkdir()
    shutil.copyfile(path, copy)
    loader = importlib.machinery.ExtensionFileLoader("_native", str(copy))
    spec = importlib.util.spec_from_file_location("_native", str(copy), loader=loader)
    if spec is None:
        raise SystemExit(f"compare_builds: {path} is not an extension module")
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def same_bits(envs: list, action: np.ndarray) -> bool:
    """Whether every env gives the same steps for `CHECKED_THROWS` throws of `action`."""
    for _ in range(CHECKED_THROWS):
        first, *rest = [env.step(action) for env in envs]
        for other in rest:
            if not (
                np.array_equal(first[0], other[0])
                and repr(first[1:]) == repr(other[1:])
            ):
                return False
    return True


def step(env, action: np.ndarray) -> None:
    """One step, starting the next episode when this one is truncated."""
    if env.step(action)[3]:
        env.reset(None)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("builds", nargs=2, type=Path, help="the two native modules (.so)")
    ap.add_argument("--seconds", type=float, default=2.0, help="timing per function")
    ap.add_argument("--preset", default="paper")
    ap.add_argument(
        "--new-bits",
        action="store_true",
        help="time the builds even if their steps differ (a change meant to change the bits)",
    )
    args = ap.parse_args()
    for path in args.builds:
        if not path.is_file():
            raise SystemExit(f"compare_builds: no such file: {path}")

    reference = throwlab.ThrowEnv(
        preset=args.preset, goals="random", max_throws=MAX_THROWS
    )
    toml = reference.config_toml
    action = np.array(reference.normalize_command(-2400.0, 184.0, -0.1), dtype=np.float32)
    rust_action = tuple(float(x) for x in action)
    with tempfile.TemporaryDirectory() as tmp:
        modules = [load(p, Path(tmp), i) for i, p in enumerate(args.builds)]
        checked = [m.ThrowEnv(toml) for m in modules]
        for env in checked:
            env.reset(0)
        if same_bits(checked, action):
            print(f"the same bits over {CHECKED_THROWS} throws")
        elif args.new_bits:
            print(f"different bits within {CHECKED_THROWS} throws (--new-bits: timed anyway)")
        else:
            print("compare_builds: the two builds give different steps (--new-bits times them)")
            sys.exit(1)
        envs = [m.ThrowEnv(toml) for m in modules]
        for env in envs:
            env.reset(0)
        fns = [lambda e=e: step(e, action) for e in envs]
        fns += [lambda e=e: e.bench_steps(rust_action, RUST_BATCH) for e in envs]
        samples = [np.array(s) for s in interleaved(fns, args.seconds)]
    step_a, step_b, rust_a, rust_b = samples
    rust_a, rust_b = rust_a / RUST_BATCH, rust_b / RUST_BATCH
    for name, a, b in (("step", step_a, step_b), ("rust", rust_a, rust_b)):
        print(
            f"{name}: A {np.median(a) * 1e6:.3f} us, B {np.median(b) * 1e6:.3f} us, "
            f"B/A {np.median(b / a):.3f} (median of {len(a)} rounds; "
            f"quartiles {np.quantile(b / a, 0.25):.3f}-{np.quantile(b / a, 0.75):.3f})"
        )


if __name__ == "__main__":
    main()
