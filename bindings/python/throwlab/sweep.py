"""Leaderboard sweeps, on this machine or on a Ray cluster.

``python -m throwlab.sweep`` runs the leaderboard of SPEC §11 (every learner × scenario ×
preset × seed episode, the Rust runner, the same tables, statistics and figures as
``throwlab leaderboard``) with its episodes sharded over workers: threads of this process
by default, Ray tasks with ``--ray``::

    python -m throwlab.sweep --learners virtual-goal,newton-ilc,spsa \\
        --scenarios paper,generalize --presets paper --seeds 32 --out out/sweep
    python -m throwlab.sweep --ray --address auto ...     # a running cluster
    python -m throwlab.sweep --ray ...                    # a local one, started and stopped

Every episode is a pure function of (learner, scenario, preset, seed), so a sweep's
``leaderboard.json`` equals ``throwlab leaderboard``'s with the same arguments, cell for
cell, whatever ran it; only the timing fields differ (``wall_seconds``, ``threads``:
here the number of workers, the episode and update times). The Python API is
:func:`run_sweep`.

How it runs:

- One shard is one (learner, scenario, preset) with its seeds (``--shard-size`` jobs
  instead, if given); a shard runs its episodes one after another in Rust, the GIL
  released (``LeaderboardPlan.run_jobs``), and returns them as JSON lines whose floats
  come back bit for bit. On Ray, each shard is a task of one CPU; the plan travels as
  its arguments (it pickles as them) through the object store once.
- Progress goes to stderr: shards and episodes done, elapsed time and an estimate of the
  rest (``--quiet`` hides it).
- A shard that fails (an exception, a crashed Ray worker, a lost node) is reported on
  stderr with its learner, scenario, preset and seeds and run again, up to ``--retries``
  more times. A shard that still fails is never dropped: the sweep ends with a
  :class:`SweepError` naming every such shard (exit code 1) and writes nothing.

Exit codes of the command: 0 done (and ``--check`` passed), 1 a shard failed, a Python
learner (``--learner``) failed or a threshold was missed, 2 bad arguments.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from . import _native
from ._cli import bounded_int, output_folder, readable_file
from ._native import Leaderboard, LeaderboardPlan, ThrowlabError
from ._ray import import_ray
from .byo import load_learner, python_external

__all__ = [
    "DEFAULT_PRESETS",
    "DEFAULT_SEEDS",
    "MAX_WORKERS",
    "Shard",
    "SweepError",
    "main",
    "make_plan",
    "run_sweep",
    "shards_of",
    "without_timing",
]

#: The presets of a sweep when none are given (those of ``throwlab leaderboard``: the eval
#: crate's ``leaderboard::DEFAULT_PRESETS``).
DEFAULT_PRESETS: tuple[str, ...] = tuple(_native.DEFAULT_SWEEP_PRESETS)

#: Seeds per cell when none are given (``throwlab leaderboard``'s: ``DEFAULT_SEEDS``).
DEFAULT_SEEDS: int = _native.DEFAULT_SWEEP_SEEDS

#: The most threads a sweep without Ray runs (``--workers``, ``run_sweep(workers=...)``):
#: a shard is seconds of Rust work, so more threads than this only cost memory.
MAX_WORKERS = 1024

#: Runs jobs ``start..stop`` of a plan and returns their results (``run_jobs``'s bytes).
ShardRunner = Callable[[LeaderboardPlan, int, int], bytes]


class SweepError(ThrowlabError):
    """Shards of a sweep failed on every attempt; :attr:`failures` names them."""

    def __init__(self, failures: list[tuple[Shard, str]]) -> None:
        self.failures = failures
        lines = "; ".join(f"{s.describe()}: {error}" for s, error in failures)
        super().__init__(
            f"{len(failures)} shard(s) failed on every attempt, nothing was written: {lines}"
        )


@dataclass(frozen=True)
class Shard:
    """Jobs ``start..stop`` of a plan (``index``: its place in the sweep)."""

    index: int
    start: int
    stop: int
    first: tuple[str, str, str, int]
    last: tuple[str, str, str, int]

    @property
    def episodes(self) -> int:
        return self.stop - self.start

    def describe(self) -> str:
        """``shard 3 (spsa / paper / windy, seeds 0..31)``; a shard across cells names both ends."""
        (l0, s0, p0, seed0), (l1, s1, p1, seed1) = self.first, self.last
        if (l0, s0, p0) == (l1, s1, p1):
            return f"shard {self.index} ({l0} / {s0} / {p0}, seeds {seed0}..{seed1})"
        return (
            f"shard {self.index} ({l0} / {s0} / {p0} seed {seed0} to "
            f"{l1} / {s1} / {p1} seed {seed1})"
        )


def make_plan(
    learners: Sequence[str] | None = None,
    scenarios: Sequence[str] | None = None,
    presets: Sequence[str] | None = None,
    seeds: int = DEFAULT_SEEDS,
    *,
    learner_configs: Sequence[str | os.PathLike[str]] = (),
    reference_settings: bool = False,
    statistics: bool = True,
    external: Sequence[str | os.PathLike[str]] = (),
    external_episodes: Sequence[tuple[str, str]] = (),
) -> LeaderboardPlan:
    """The checked plan of a sweep: ``throwlab leaderboard``'s arguments and defaults.

    ``None`` means the default: every registered learner, every scenario, the presets
    :data:`DEFAULT_PRESETS`. ``learner_configs`` and ``external`` are files (a learner
    settings TOML each, an ``EpisodeLog`` JSON-lines file each); ``external_episodes``
    are such JSON lines as text, each with the name of its origin (e.g.
    :func:`throwlab.byo.python_external`'s, the episodes of Python learners). A bad
    argument raises :class:`throwlab.InvalidConfigError` naming it; an unreadable file
    ``OSError``.
    """
    return LeaderboardPlan(
        list(learners) if learners is not None else _native.learner_names(),
        list(scenarios) if scenarios is not None else _native.scenario_names(),
        list(presets) if presets is not None else list(DEFAULT_PRESETS),
        seeds,
        learner_configs=[(Path(p).read_text(), str(p)) for p in learner_configs],
        reference_settings=reference_settings,
        statistics=statistics,
        external=[(Path(p).read_text(), str(p)) for p in external] + list(external_episodes),
    )


def shards_of(plan: LeaderboardPlan, shard_size: int | None = None) -> list[Shard]:
    """The plan's jobs in shards of ``shard_size`` jobs (default: one (learner, scenario,
    preset) with all its seeds per shard), in job order."""
    size = plan.seeds if shard_size is None else shard_size
    if size < 1:
        raise _native.InvalidConfigError(f"shard_size = {size}; give at least 1 job per shard")
    out = []
    for index, start in enumerate(range(0, plan.jobs, size)):
        stop = min(start + size, plan.jobs)
        out.append(Shard(index, start, stop, plan.job(start), plan.job(stop - 1)))
    return out


def without_timing(leaderboard_json: str) -> dict[str, Any]:
    """``leaderboard.json``'s text as a dict without the fields that vary from run to run
    (wall time, workers, episode and update times): what two runs of the same arguments
    share exactly, whatever ran them."""
    board: dict[str, Any] = json.loads(leaderboard_json)
    board.pop("wall_seconds", None)
    board.pop("threads", None)
    for cell in board["cells"]:
        cell.pop("episode_millis", None)
        for segment in cell["segments"]:
            segment.pop("update_micros_median", None)
    for cost in board["costs"]:
        for key in ("total_seconds", "update_micros_median", "update_micros_mean"):
            cost.pop(key, None)
    return board


def _run_jobs(plan: LeaderboardPlan, start: int, stop: int) -> bytes:
    return plan.run_jobs(start, stop)


class _Progress:
    """Shards and episodes done on stderr: one rewritten line on a terminal, else a line
    about every 10 % (and at the end)."""

    def __init__(self, shards: list[Shard], stream: TextIO | None, where: str) -> None:
        self.total_shards = len(shards)
        self.total_episodes = sum(s.episodes for s in shards)
        self.shards = 0
        self.episodes = 0
        self.stream = stream
        self.tty = bool(stream is not None and stream.isatty())
        self.t0 = time.perf_counter()
        self.next_report = 0.1
        self.say(
            f"sweep: {self.total_episodes} episodes in {self.total_shards} shards on {where}"
        )

    def say(self, line: str) -> None:
        if self.stream is None:
            return
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(line + "\n")
        self.stream.flush()

    def done(self, shard: Shard) -> None:
        self.shards += 1
        self.episodes += shard.episodes
        if self.stream is None:
            return
        elapsed = time.perf_counter() - self.t0
        share = self.episodes / max(self.total_episodes, 1)
        eta = elapsed / share - elapsed if share > 0 else float("nan")
        line = (
            f"sweep: {self.shards}/{self.total_shards} shards, "
            f"{self.episodes}/{self.total_episodes} episodes, {elapsed:.1f} s, eta {eta:.0f} s"
        )
        if self.tty:
            self.stream.write("\r\033[K" + line)
            if self.shards == self.total_shards:
                self.stream.write("\n")
            self.stream.flush()
        elif share >= self.next_report or self.shards == self.total_shards:
            self.stream.write(line + "\n")
            self.stream.flush()
            self.next_report = share + 0.1


def run_sweep(
    plan: LeaderboardPlan,
    *,
    ray: bool = False,
    workers: int | None = None,
    shard_size: int | None = None,
    retries: int = 2,
    progress: TextIO | None = sys.stderr,
    run_shard: ShardRunner | None = None,
) -> Leaderboard:
    """Runs every job of ``plan`` in shards and returns the leaderboard.

    Parameters
    ----------
    plan:
        From :func:`make_plan`.
    ray:
        Run the shards as Ray tasks (one CPU each) on the cluster this process is
        connected to (``ray.init`` first; if it is not, ``ray.init()`` starts a local one,
        which Ray stops when this process ends). Else threads of this process.
    workers:
        Threads without Ray (default: the CPU count). With Ray the cluster's CPUs decide
        and this is ignored.
    shard_size:
        Jobs per shard; default one (learner, scenario, preset) with all its seeds.
    retries:
        Further attempts of a failed shard, each reported on ``progress``; 0..=10.
    progress:
        Where progress and failures are reported (``None``: nowhere).
    run_shard:
        What runs a shard (default ``plan.run_jobs(start, stop)``); a test hook for
        failures. With Ray it must pickle (a function defined in a function does).

    Raises
    ------
    SweepError
        Some shard failed on every attempt (it names them).
    throwlab.InvalidConfigError
        A bad ``workers``, ``shard_size`` or ``retries``.
    """
    if not (isinstance(retries, int) and 0 <= retries <= 10):
        raise _native.InvalidConfigError(f"retries = {retries!r}; give an integer in 0..=10")
    if workers is not None and (
        isinstance(workers, bool)
        or not isinstance(workers, int)
        or not 1 <= workers <= MAX_WORKERS
    ):
        raise _native.InvalidConfigError(
            f"workers = {workers!r}; give an integer in 1..={MAX_WORKERS} (MAX_WORKERS)"
        )
    shards = shards_of(plan, shard_size)
    runner = run_shard or _run_jobs
    t0 = time.perf_counter()
    if ray:
        results, used = _run_on_ray(plan, shards, runner, retries, progress)
    else:
        used = workers or os.cpu_count() or 1
        results = _run_on_threads(plan, shards, runner, retries, progress, used)
    return plan.assemble(
        [results[s.index] for s in shards], time.perf_counter() - t0, used
    )


def _report_failure(
    progress: _Progress, shard: Shard, attempt: int, retries: int, error: BaseException
) -> bool:
    """Reports a failed attempt; whether the shard gets another."""
    again = attempt <= retries
    what = f"retrying ({attempt + 1} of {retries + 1})" if again else "giving up"
    message = str(error).strip().splitlines()
    progress.say(
        f"sweep: {shard.describe()} failed on attempt {attempt} of {retries + 1}: "
        f"{type(error).__name__}: {message[-1] if message else ''}; {what}"
    )
    return again


def _run_on_threads(
    plan: LeaderboardPlan,
    shards: list[Shard],
    runner: ShardRunner,
    retries: int,
    stream: TextIO | None,
    workers: int,
) -> dict[int, bytes]:
    progress = _Progress(shards, stream, f"{workers} threads")
    results: dict[int, bytes] = {}
    failures: list[tuple[Shard, str]] = []
    attempts = {s.index: 1 for s in shards}
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        pending = {pool.submit(runner, plan, s.start, s.stop): s for s in shards}
        while pending:
            done, _ = concurrent.futures.wait(
                pending, return_when=concurrent.futures.FIRST_COMPLETED
            )
            for future in done:
                shard = pending.pop(future)
                error = future.exception()
                if error is None:
                    results[shard.index] = future.result()
                    progress.done(shard)
                elif _report_failure(progress, shard, attempts[shard.index], retries, error):
                    attempts[shard.index] += 1
                    pending[pool.submit(runner, plan, shard.start, shard.stop)] = shard
                else:
                    failures.append((shard, f"{type(error).__name__}: {error}"))
    if failures:
        raise SweepError(sorted(failures, key=lambda f: f[0].index))
    return results


def _ray() -> Any:
    return import_ray("ray", "default")


def _run_on_ray(
    plan: LeaderboardPlan,
    shards: list[Shard],
    runner: ShardRunner,
    retries: int,
    stream: TextIO | None,
) -> tuple[dict[int, bytes], int]:
    ray = _ray()
    if not ray.is_initialized():
        ray.init()
    cpus = int(ray.cluster_resources().get("CPU", 1))
    # Ray's own retries are off: every retry goes through _report_failure, so none is
    # silent, and a crashed worker (WorkerCrashedError) is retried like an exception.
    task = ray.remote(num_cpus=1, max_retries=0, retry_exceptions=False)(runner)
    plan_ref = ray.put(plan)
    progress = _Progress(shards, stream, f"a Ray cluster of {cpus} CPUs")
    results: dict[int, bytes] = {}
    failures: list[tuple[Shard, str]] = []
    attempts = {s.index: 1 for s in shards}
    pending = {task.remote(plan_ref, s.start, s.stop): s for s in shards}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            shard = pending.pop(ref)
            try:
                results[shard.index] = ray.get(ref)
                progress.done(shard)
            except Exception as error:  # a task's exception, a crashed worker, a lost node
                cause = getattr(error, "cause", None) or error
                if _report_failure(progress, shard, attempts[shard.index], retries, cause):
                    attempts[shard.index] += 1
                    pending[task.remote(plan_ref, shard.start, shard.stop)] = shard
                else:
                    failures.append((shard, f"{type(cause).__name__}: {cause}"))
    if failures:
        raise SweepError(sorted(failures, key=lambda f: f[0].index))
    return results, cpus


def _names(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m throwlab.sweep",
        description=(
            "The leaderboard (throwlab leaderboard's tables, statistics and figures), its "
            "episodes sharded over threads or, with --ray, Ray tasks."
        ),
    )
    p.add_argument("--ray", action="store_true", help="run the shards as Ray tasks")
    p.add_argument(
        "--address",
        help="Ray cluster to join (e.g. auto, or HEAD:6379); default: start a local one",
    )
    p.add_argument("--learners", type=_names, help="comma-separated; default: all")
    p.add_argument("--scenarios", type=_names, help="comma-separated; default: all")
    p.add_argument(
        "--presets", type=_names, help=f"comma-separated; default: {','.join(DEFAULT_PRESETS)}"
    )
    p.add_argument(
        "--seeds",
        type=bounded_int(1, _native.MAX_SWEEP_SEEDS, "MAX_SEEDS"),
        default=DEFAULT_SEEDS,
        help=f"seeds 0..N per cell (default {DEFAULT_SEEDS})",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("out/sweep"),
        help="output folder (leaderboard.md, .json, .csv, figures/, index.html)",
    )
    p.add_argument(
        "--learner-config",
        action="append",
        default=[],
        type=Path,
        help="a learner settings TOML, used on every scenario; repeatable",
    )
    p.add_argument(
        "--external",
        action="append",
        default=[],
        type=Path,
        help="episodes run elsewhere (EpisodeLog JSON lines); repeatable",
    )
    p.add_argument(
        "--learner",
        action="append",
        default=[],
        metavar="MODULE:CLASS",
        dest="python_learners",
        help=(
            "a Python learner (reset/propose/learn; throwlab.byo), built by calling CLASS "
            "with no arguments; its episodes are run first by the Rust runner in this "
            "process and ranked beside the Rust learners; repeatable"
        ),
    )
    p.add_argument(
        "--reference-settings",
        action="store_true",
        help="ignore the committed tuned settings (eval/tuned/)",
    )
    p.add_argument("--no-statistics", action="store_true", help="skip the bootstrap intervals")
    p.add_argument("--check", type=Path, help="thresholds file to check the results against")
    p.add_argument(
        "--shard-size",
        type=bounded_int(1, 2**63 - 1),
        help="jobs per shard (default: one cell's seeds)",
    )
    p.add_argument(
        "--workers",
        type=bounded_int(1, MAX_WORKERS, "MAX_WORKERS"),
        help=f"threads without --ray (default: CPU count; at most {MAX_WORKERS})",
    )
    p.add_argument(
        "--retries",
        type=bounded_int(0, 10),
        default=2,
        help="further attempts of a failed shard (0..=10)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.address is not None and not args.ray:
        parser.error("--address needs --ray")
    if args.workers is not None and args.ray:
        parser.error("--workers is for threads; with --ray the cluster's CPUs decide")
    # Every path is checked before any work (the Python learners' episodes included).
    for flag, files in (("--learner-config", args.learner_config), ("--external", args.external)):
        for f in files:
            if (problem := readable_file(f)) is not None:
                parser.error(f"argument {flag}: {problem}")
    if args.check is not None:
        if (problem := readable_file(args.check)) is not None:
            parser.error(f"argument --check: {problem}")
        try:
            _native.load_thresholds(args.check)
        except ThrowlabError as e:
            parser.error(f"argument --check: {e}")
    if (problem := output_folder(args.out)) is not None:
        parser.error(f"argument --out: {problem}")
    try:
        scenarios = args.scenarios or _native.scenario_names()
        presets = args.presets or list(DEFAULT_PRESETS)
        python_learners = [load_learner(spec) for spec in args.python_learners]
        if python_learners and not (isinstance(args.seeds, int) and args.seeds >= 1):
            raise _native.InvalidConfigError(f"--seeds = {args.seeds}; give at least 1")
        try:
            external_episodes = python_external(python_learners, scenarios, presets, args.seeds)
        except (_native.LearnerError, _native.InvalidActionError) as e:
            print(f"sweep failed: {e}", file=sys.stderr)
            return 1
        plan = make_plan(
            args.learners,
            scenarios,
            presets,
            args.seeds,
            learner_configs=args.learner_config,
            reference_settings=args.reference_settings,
            statistics=not args.no_statistics,
            external=args.external,
            external_episodes=external_episodes,
        )
        shards_of(plan, args.shard_size)
        if args.ray:
            ray = _ray()
            if not ray.is_initialized():
                ray.init(address=args.address, include_dashboard=False)
    except (_native.InvalidConfigError, OSError) as e:
        parser.error(str(e))
    except ThrowlabError as e:
        parser.error(str(e))
    try:
        board = run_sweep(
            plan,
            ray=args.ray,
            workers=args.workers,
            shard_size=args.shard_size,
            retries=args.retries,
            progress=None if args.quiet else sys.stderr,
        )
    except _native.InvalidConfigError as e:
        parser.error(str(e))
    except SweepError as e:
        print(f"sweep failed: {e}", file=sys.stderr)
        return 1
    board.write(args.out)
    scenario, preset = board.cells[0]
    print(f"{scenario} / {preset}, {plan.seeds} seeds:")
    print(board.markdown_cell_table(scenario, preset), end="")
    print(
        f"\n{board.episodes} episodes in {board.wall_seconds:.1f} s on {board.threads} "
        f"{'Ray CPUs' if args.ray else 'threads'}; wrote {args.out / 'leaderboard.md'}"
    )
    if args.check is not None:
        failures, command = board.check(args.check)
        if failures:
            for f in failures:
                print(f"threshold failed: {f}", file=sys.stderr)
            print(
                f"{len(failures)} threshold(s) of {args.check} failed; rerun with {command}",
                file=sys.stderr,
            )
            return 1
        print("thresholds: all learners pass")
    return 0


if __name__ == "__main__":
    sys.exit(main())
