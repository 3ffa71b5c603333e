"""Tuning a learner's settings on held-out seeds, here or on Ray Tune.

``python -m throwlab.tune`` is ``throwlab tune`` (random search with successive halving,
``eval/src/tune.rs``: the same search space, sampler, seeds, rungs and score) with the
trials run by Ray Tune under ``--ray``, so that a cluster can run what one machine
cannot::

    python -m throwlab.tune --learner cmaes --scenario budget --trials 64 \\
        --seeds 1000..1031 --out eval/tuned/budget/cmaes.toml
    python -m throwlab.tune --ray --address auto --learner cmaes ...

It writes the same two files as ``throwlab tune``: the settings file (TOML, with its
tuning record) and ``<name>.trials.csv`` beside it. The algorithm stays in Rust
(:func:`tune`); Ray Tune executes each rung: one Ray Tune experiment per rung, one trial
per candidate settings (``param_space = {"trial": grid_search(...)}``, one CPU each),
each trial scoring its settings on the rung's seeds (``tune_evaluate``, the GIL released)
and reporting ``score``, ``throws_to_epsilon_iqm`` and ``final_error_mm_iqm``. Every
episode is a pure function of (settings, seed), so the chosen settings and every trial's
score equal ``throwlab tune``'s for the same arguments; only the file's header and its
recorded ``command`` name the command that wrote it.

A trial that fails is retried by Ray Tune (``FailureConfig(max_failures=retries)``); one
that fails on every attempt fails the tuning with a :class:`TuneTrialError` naming it:
no trial is dropped, nothing is written.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from . import _native
from ._cli import U64_MAX, bounded_int, output_file
from ._native import ThrowlabError
from ._ray import import_ray

__all__ = ["TUNING_SEEDS", "TuneTrialError", "main", "ray_tune_executor", "tune"]

#: The seeds the project tunes on (both included), disjoint from the evaluation seeds
#: (``_native.EVALUATION_SEEDS``): the eval crate's ``tune::TUNING_SEEDS``, as ``throwlab
#: tune`` uses them.
TUNING_SEEDS: tuple[int, int] = _native.TUNING_SEEDS
_SEEDS_TEXT = f"{TUNING_SEEDS[0]}..{TUNING_SEEDS[1]}"

#: Runs one rung: (trial number, settings JSON) pairs and the seeds → one
#: (throws_to_epsilon_iqm, final_error_mm_iqm, score) per trial, in order.
Executor = Callable[[list[tuple[int, str]], list[int]], list[tuple[float, float, float]]]


class TuneTrialError(ThrowlabError):
    """Trials of a Ray Tune rung failed on every attempt."""


def ray_tune_executor(
    learner: str,
    scenario: str,
    preset: str,
    *,
    storage: str | None = None,
    retries: int = 2,
    verbose: int = 0,
) -> Executor:
    """The executor that runs each rung as a Ray Tune experiment (see the module doc).

    ``storage``: Ray Tune's ``storage_path`` (its experiment folders; default a temporary
    folder, removed afterwards). The Ray cluster is the one this process is connected to
    (``ray.init`` first; Ray Tune starts a local one otherwise).
    """
    tune_module = _ray_tune()
    rung_number = [0]

    def run_rung(batch: list[tuple[int, str]], seeds: list[int]) -> list[tuple[float, float, float]]:
        settings = dict(batch)
        rung = rung_number[0]
        rung_number[0] += 1

        def trial(config: dict[str, Any]) -> None:
            tte, fin, score = _native.tune_evaluate(
                learner, scenario, preset, settings[config["trial"]], seeds, threads=1
            )
            tune_module.report(
                {"score": score, "throws_to_epsilon_iqm": tte, "final_error_mm_iqm": fin}
            )

        with tempfile.TemporaryDirectory(prefix="throwlab-tune-") as scratch:
            tuner = tune_module.Tuner(
                tune_module.with_resources(trial, {"cpu": 1}),
                param_space={"trial": tune_module.grid_search([t for t, _ in batch])},
                # One actor per CPU runs trial after trial: starting an actor per trial cost
                # ~1 s each on the 2-core machine, more than a trial's own work.
                tune_config=tune_module.TuneConfig(
                    metric="score", mode="min", reuse_actors=True
                ),
                run_config=tune_module.RunConfig(
                    name=f"{learner}-{scenario}-{preset}-rung-{rung}",
                    storage_path=str(Path(storage).resolve()) if storage else scratch,
                    failure_config=tune_module.FailureConfig(max_failures=retries),
                    verbose=verbose,
                ),
            )
            grid = tuner.fit()
            scores: dict[int, tuple[float, float, float]] = {}
            failed: list[str] = []
            for result in grid:
                t = int(result.config["trial"])
                if result.error is not None:
                    cause = getattr(result.error, "cause", None) or result.error
                    lines = str(cause).strip().splitlines()
                    last = lines[-1] if lines else ""
                    failed.append(f"trial {t}: {type(cause).__name__}: {last}")
                    continue
                m = result.metrics or {}
                scores[t] = (
                    float(m["throws_to_epsilon_iqm"]),
                    float(m["final_error_mm_iqm"]),
                    float(m["score"]),
                )
        reported = set(scores) | {int(f.split(":")[0].split()[1]) for f in failed}
        failed += [f"trial {t}: no result" for t, _ in batch if t not in reported]
        if failed:
            raise TuneTrialError(
                f"rung {rung}: {len(failed)} trial(s) failed after {retries} retries: "
                + "; ".join(failed)
            )
        return [scores[t] for t, _ in batch]

    return run_rung


def _ray_tune() -> Any:
    return import_ray("ray.tune", "tune")


def tune(
    learner: str,
    scenario: str = _native.DEFAULT_TUNE_SCENARIO,
    preset: str = _native.DEFAULT_TUNE_PRESET,
    trials: int = _native.DEFAULT_TRIALS,
    seeds: tuple[int, int] = TUNING_SEEDS,
    sampler_seed: int = _native.DEFAULT_SAMPLER_SEED,
    *,
    executor: Executor | None = None,
    out: str | Path | None = None,
    command: str | None = None,
) -> dict[str, Any]:
    """Tunes ``learner`` (``throwlab tune``'s method) and writes the result files.

    ``executor``: what runs each rung (:func:`ray_tune_executor`, or ``None``: Rust, on
    this machine). ``out``: the settings file to write (and ``<stem>.trials.csv``
    beside it; its folder is created, and a path that cannot be written is refused
    before the tuning); ``None`` writes nothing. ``command`` is recorded in the file as the
    command that made it. Returns ``tune_run``'s dict (``settings_file``, ``trials_csv``,
    ``best``, ``reference``, ``trials``, ``tuning_throws``). Bad arguments raise
    :class:`throwlab.InvalidConfigError` naming them.
    """
    path = Path(out) if out is not None else None
    if path is not None:
        # Checked before the tuning; the API creates the file's folder (the command line
        # does not, for a path the user gave: `main`).
        if not path.is_dir():
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise _native.InvalidConfigError(
                    f"out: cannot create {path.parent}: {e.strerror or e}"
                ) from e
        if (problem := output_file(path)) is not None:
            raise _native.InvalidConfigError(f"out: {problem}")
    csv_name = path.with_suffix(".trials.csv").name if path else f"{learner}.trials.csv"
    writer = "`python -m throwlab.tune --ray`" if executor else "`python -m throwlab.tune`"
    result: dict[str, Any] = _native.tune_run(
        learner,
        scenario,
        preset,
        trials,
        seeds,
        sampler_seed,
        executor,
        writer=writer,
        trials_csv_name=csv_name,
        command=command,
    )
    if path is not None:
        path.write_text(result["settings_file"])
        path.with_suffix(".trials.csv").write_text(result["trials_csv"])
    return result


def _seed_range(text: str) -> tuple[int, int]:
    first, sep, last = text.partition("..")
    try:
        if not sep:
            raise ValueError
        a, b = int(first), int(last.removeprefix("="))
    except ValueError:
        shown = repr(text) if len(text) <= 80 else f"{text[:80]!r}… ({len(text)} characters)"
        raise argparse.ArgumentTypeError(
            f"{shown} is not a seed range A..B (both included), e.g. {_SEEDS_TEXT}"
        ) from None
    for seed in (a, b):
        if not 0 <= seed <= U64_MAX:
            raise argparse.ArgumentTypeError(
                f"seed {seed} is out of range; seeds are integers in 0..=2^64-1"
            )
    if b < a:
        raise argparse.ArgumentTypeError(f"{a}..{b}: the last seed is below the first")
    return a, b


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m throwlab.tune",
        description="throwlab tune (random search with successive halving); --ray runs the "
        "trials on Ray Tune.",
    )
    p.add_argument("--ray", action="store_true", help="run the trials on Ray Tune")
    p.add_argument("--address", help="Ray cluster to join (e.g. auto); default: a local one")
    p.add_argument("--learner", required=True, help=", ".join(_native.tunable_names()))
    p.add_argument(
        "--scenario",
        default=_native.DEFAULT_TUNE_SCENARIO,
        help=f"default {_native.DEFAULT_TUNE_SCENARIO}",
    )
    p.add_argument(
        "--preset", default=_native.DEFAULT_TUNE_PRESET, help=f"default {_native.DEFAULT_TUNE_PRESET}"
    )
    p.add_argument(
        "--trials",
        type=bounded_int(1, _native.MAX_TRIALS, "MAX_TRIALS"),
        default=_native.DEFAULT_TRIALS,
        help=f"trials (trial 0 is the reference; default {_native.DEFAULT_TRIALS}, at most "
        f"{_native.MAX_TRIALS})",
    )
    p.add_argument("--seeds", type=_seed_range, default=TUNING_SEEDS, help=f"A..B, default {_SEEDS_TEXT}")
    p.add_argument(
        "--sampler-seed", type=bounded_int(0, U64_MAX), default=_native.DEFAULT_SAMPLER_SEED
    )
    p.add_argument("--out", type=Path, help="default eval/tuned/<scenario>/<learner>.toml")
    p.add_argument("--storage", help="Ray Tune storage_path (default: a temporary folder)")
    p.add_argument(
        "--retries",
        type=bounded_int(0, 10),
        help="Ray Tune attempts after a failure, 0..=10 (default 2; needs --ray)",
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code (2: bad arguments, 1: failed trials)."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.address is not None and not args.ray:
        parser.error("--address needs --ray")
    for flag, value in (("--storage", args.storage), ("--retries", args.retries)):
        if value is not None and not args.ray:
            parser.error(f"{flag} needs --ray (it configures Ray Tune)")
    retries = 2 if args.retries is None else args.retries
    if args.out is not None:
        out = args.out
    else:
        # The default file's folder (in the repository) is created; a given one's is not.
        # Its names are checked first: no folder is made for a scenario that is not one.
        for flag, name, names in (
            ("--scenario", args.scenario, _native.scenario_names()),
            ("--learner", args.learner, _native.learner_names()),
        ):
            if name not in names:
                parser.error(f"argument {flag}: unknown {flag[2:]} {name[:80]!r}; use one of "
                             + ", ".join(names))
        out = Path(f"eval/tuned/{args.scenario}/{args.learner}.toml")
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            parser.error(f"argument --out: cannot create {out.parent}: {e.strerror or e}")
    if (problem := output_file(out)) is not None:
        parser.error(f"argument --out: {problem}")
    shown = ["python", "-m", "throwlab.tune", *(sys.argv[1:] if argv is None else argv)]
    executor = None
    try:
        if args.ray:
            _ray_tune()
            ray = import_ray("ray", "tune")
            if not ray.is_initialized():
                ray.init(address=args.address, include_dashboard=False)
            executor = ray_tune_executor(
                args.learner, args.scenario, args.preset, storage=args.storage, retries=retries
            )
        result = tune(
            args.learner,
            args.scenario,
            args.preset,
            args.trials,
            args.seeds,
            args.sampler_seed,
            executor=executor,
            out=out,
            command=shlex.join(shown),
        )
    except _native.InvalidConfigError as e:
        parser.error(str(e))
    except TuneTrialError as e:
        print(f"tuning failed: {e}", file=sys.stderr)
        return 1
    except ThrowlabError as e:
        parser.error(str(e))
    best, ref = result["best"], result["reference"]

    def fmt(r: dict[str, Any]) -> str:
        return (
            f"score {r['score']:.3f}, throws to ε IQM {r['throws_to_epsilon_iqm']:.1f}, "
            f"final error IQM {r['final_error_mm_iqm']:.2f} mm"
        )

    print(
        f"{args.learner} on {args.scenario} / {args.preset}, {args.trials} trials, seeds "
        f"{args.seeds[0]}..{args.seeds[1]}: chosen trial {best['trial']} — {fmt(best)} "
        f"(reference: {fmt(ref)}); {result['tuning_throws']} throws"
        + ("" if math.isfinite(best["score"]) else " (no finite score)")
    )
    print(f"wrote {out} and {out.with_suffix('.trials.csv')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
