"""throwlab.sweep on a local Ray cluster: the same leaderboard as the Rust run, cell for
cell; a crashed worker or a raising task is retried and reported; the command joins a
running cluster with --address."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import throwlab
from throwlab import _native, sweep
from throwlab.sweep import without_timing


@pytest.fixture(scope="module")
def plan() -> _native.LeaderboardPlan:
    return sweep.make_plan(
        ["virtual-goal", "newton-ilc", "spsa"], ["paper", "generalize"], ["paper", "windy"], 3
    )


def test_sweep_on_ray_equals_the_rust_leaderboard(
    ray_cluster: Any, plan: _native.LeaderboardPlan
) -> None:
    log = io.StringIO()
    board = sweep.run_sweep(plan, ray=True, progress=log)
    assert without_timing(board.to_json()) == without_timing(plan.run_local().to_json())
    assert board.threads == 2  # the cluster's CPUs
    assert "on a Ray cluster of 2 CPUs" in log.getvalue()
    assert "12/12 shards, 36/36 episodes" in log.getvalue()
    # Shards of another size, across cells: the same cells again.
    odd = sweep.run_sweep(plan, ray=True, shard_size=7, progress=None)
    assert without_timing(odd.to_json()) == without_timing(board.to_json())


def test_a_crashed_worker_and_a_raising_task_are_retried_and_reported(
    ray_cluster: Any, plan: _native.LeaderboardPlan, tmp_path: Path
) -> None:
    marks = str(tmp_path)

    def flaky(p: _native.LeaderboardPlan, start: int, stop: int) -> bytes:
        # First attempt of shard 1: the worker process dies; of shard 4: an exception.
        mark = os.path.join(marks, f"attempted-{start}")
        if start in (3, 12) and not os.path.exists(mark):
            open(mark, "w").close()
            if start == 3:
                os._exit(1)
            raise RuntimeError("injected failure")
        return p.run_jobs(start, stop)

    log = io.StringIO()
    board = sweep.run_sweep(plan, ray=True, run_shard=flaky, progress=log)
    assert without_timing(board.to_json()) == without_timing(plan.run_local().to_json())
    text = log.getvalue()
    assert "shard 1 (virtual-goal / paper / windy, seeds 0..2) failed on attempt 1 of 3" in text
    assert "shard 4 (newton-ilc / paper / paper, seeds 0..2) failed on attempt 1 of 3" in text
    assert "RuntimeError: injected failure; retrying (2 of 3)" in text
    assert text.count("retrying") == 2


def test_a_shard_that_always_fails_fails_the_sweep_on_ray(
    ray_cluster: Any, plan: _native.LeaderboardPlan
) -> None:
    def broken(p: _native.LeaderboardPlan, start: int, stop: int) -> bytes:
        if start == 33:
            raise ValueError("this shard cannot run")
        return p.run_jobs(start, stop)

    with pytest.raises(sweep.SweepError, match="shard 11 .*this shard cannot run") as e:
        sweep.run_sweep(plan, ray=True, run_shard=broken, retries=1, progress=None)
    assert isinstance(e.value, throwlab.ThrowlabError)
    assert [s.index for s, _ in e.value.failures] == [11]


def test_the_command_joins_a_running_cluster(ray_cluster: Any, tmp_path: Path) -> None:
    address = ray_cluster["gcs_address"]
    out = tmp_path / "sweep"
    args = ["--ray", "--address", address, "--learners", "model-inverse,newton-ilc"]
    args += ["--scenarios", "paper", "--presets", "paper", "--seeds", "2", "--out", str(out)]
    r = subprocess.run(
        [sys.executable, "-m", "throwlab.sweep", *args],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "Ray CPUs" in r.stdout and "sweep: 2/2 shards" in r.stderr
    reference = sweep.make_plan(["model-inverse", "newton-ilc"], ["paper"], ["paper"], 2)
    assert without_timing((out / "leaderboard.json").read_text()) == without_timing(
        reference.run_local().to_json()
    )
