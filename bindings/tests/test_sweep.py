"""throwlab.sweep without Ray: the sharded leaderboard equals the Rust run, failed shards
are retried and reported, never dropped; the command line checks its arguments."""

from __future__ import annotations

import io
import json
import pickle
from pathlib import Path
from typing import Any

import pytest

import throwlab
from throwlab import _native, sweep
from throwlab.sweep import without_timing

LEARNERS = ["model-inverse", "newton-ilc", "spsa"]


@pytest.fixture(scope="module")
def plan() -> _native.LeaderboardPlan:
    return sweep.make_plan(LEARNERS, ["paper", "generalize"], ["paper", "windy"], 3)


def test_sharded_sweep_equals_the_rust_leaderboard(plan: _native.LeaderboardPlan) -> None:
    reference = without_timing(plan.run_local().to_json())
    for shard_size, workers in [(None, 2), (5, 3), (1, 1)]:
        board = sweep.run_sweep(plan, shard_size=shard_size, workers=workers, progress=None)
        assert without_timing(board.to_json()) == reference, (shard_size, workers)
        assert board.threads == workers
    assert reference["seeds"] == 3 and len(reference["cells"]) == 3 * 2 * 2


def test_shards_cover_every_job_once_in_order(plan: _native.LeaderboardPlan) -> None:
    shards = sweep.shards_of(plan)
    assert len(shards) == 3 * 2 * 2 and plan.jobs == 36
    assert [s.start for s in shards] == list(range(0, 36, 3))
    assert shards[-1].stop == 36
    assert shards[1].describe() == "shard 1 (model-inverse / paper / windy, seeds 0..2)"
    odd = sweep.shards_of(plan, 7)
    assert sum(s.episodes for s in odd) == 36 and odd[-1].episodes == 1
    assert "to newton-ilc" in odd[1].describe()
    with pytest.raises(throwlab.InvalidConfigError, match="shard_size = 0"):
        sweep.shards_of(plan, 0)


def test_the_plan_pickles_as_its_arguments(plan: _native.LeaderboardPlan) -> None:
    copy = pickle.loads(pickle.dumps(plan))
    assert copy.jobs == plan.jobs and copy.job(17) == plan.job(17)
    assert untimed_results(copy.run_jobs(4, 6)) == untimed_results(plan.run_jobs(4, 6))


def untimed_results(shard: bytes) -> list[dict[str, Any]]:
    """A shard's episode results without their timing (episode and update times)."""
    out = []
    for line in shard.decode().splitlines():
        result = json.loads(line)
        result.pop("seconds")
        for throw in result["log"]["throws"]:
            throw.pop("update_micros")
        out.append(result)
    return out


def test_a_failed_shard_is_retried_and_reported(plan: _native.LeaderboardPlan) -> None:
    failed: set[int] = set()

    def flaky(p: _native.LeaderboardPlan, start: int, stop: int) -> bytes:
        if start in (3, 9) and start not in failed:
            failed.add(start)
            raise RuntimeError(f"injected failure at job {start}")
        return p.run_jobs(start, stop)

    log = io.StringIO()
    board = sweep.run_sweep(plan, run_shard=flaky, progress=log)
    assert without_timing(board.to_json()) == without_timing(plan.run_local().to_json())
    text = log.getvalue()
    assert (
        "shard 1 (model-inverse / paper / windy, seeds 0..2) failed on attempt 1 of 3: "
        "RuntimeError: injected failure at job 3; retrying (2 of 3)"
    ) in text
    assert "injected failure at job 9" in text
    assert "12/12 shards, 36/36 episodes" in text


def test_a_shard_that_always_fails_fails_the_sweep(
    plan: _native.LeaderboardPlan, tmp_path: Path
) -> None:
    calls: list[int] = []

    def broken(p: _native.LeaderboardPlan, start: int, stop: int) -> bytes:
        if start == 6:
            calls.append(start)
            raise ValueError("this shard cannot run")
        return p.run_jobs(start, stop)

    log = io.StringIO()
    with pytest.raises(sweep.SweepError) as e:
        sweep.run_sweep(plan, run_shard=broken, retries=1, progress=log)
    assert calls == [6, 6]
    assert isinstance(e.value, throwlab.ThrowlabError)
    [(shard, error)] = e.value.failures
    assert shard.start == 6 and "this shard cannot run" in error
    assert "shard 2 (model-inverse / generalize / paper, seeds 0..2)" in str(e.value)
    assert "giving up" in log.getvalue()


def test_results_of_other_jobs_are_refused(plan: _native.LeaderboardPlan) -> None:
    with pytest.raises(throwlab.ThrowlabError, match="36 jobs"):
        plan.assemble([plan.run_jobs(0, 3)], 0.0, 1)
    swapped = [plan.run_jobs(3, 6), plan.run_jobs(0, 3), plan.run_jobs(6, 36)]
    with pytest.raises(throwlab.ThrowlabError, match="result of job 0"):
        plan.assemble(swapped, 0.0, 1)
    with pytest.raises(throwlab.ThrowlabError, match="shard 0, line 1"):
        plan.assemble([b"{}\n"], 0.0, 1)
    with pytest.raises(IndexError, match="0..36"):
        plan.run_jobs(30, 40)
    with pytest.raises(IndexError):
        plan.job(36)


def test_bad_plans_name_what_is_wrong(tmp_path: Path) -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="unknown scenario `nope`"):
        sweep.make_plan(["spsa"], ["nope"], ["paper"], 2)
    with pytest.raises(throwlab.InvalidConfigError, match="nope"):
        sweep.make_plan(["nope"], ["paper"], ["paper"], 2)
    with pytest.raises(throwlab.InvalidConfigError, match="nothing to run"):
        sweep.make_plan(["spsa"], ["paper"], ["paper"], 0)
    with pytest.raises(throwlab.InvalidConfigError, match="tuning seeds"):
        sweep.make_plan(["spsa"], ["budget"], ["paper"], 2000)
    bad = tmp_path / "bad.toml"
    bad.write_text("[spsa]\nno_such_field = 1\n")
    with pytest.raises(throwlab.InvalidConfigError, match="no_such_field"):
        sweep.make_plan(["spsa"], ["paper"], ["paper"], 2, learner_configs=[bad])
    with pytest.raises(throwlab.InvalidConfigError, match="retries"):
        sweep.run_sweep(sweep.make_plan(["spsa"], ["paper"], ["paper"], 1), retries=-1)


def test_the_command_writes_the_leaderboard_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sweep"
    args = ["--learners", "model-inverse,newton-ilc", "--scenarios", "paper,generalize"]
    args += ["--presets", "paper", "--seeds", "2", "--out", str(out), "--quiet"]
    assert sweep.main(args) == 0
    printed = capsys.readouterr().out
    assert "paper / paper, 2 seeds:" in printed and "`newton-ilc`" in printed
    names = {p.name for p in out.iterdir()}
    assert {"leaderboard.md", "leaderboard.json", "leaderboard.csv", "figures"} <= names
    assert any(p.suffix == ".svg" for p in (out / "figures").iterdir())
    # The web page, through the same Rust writer: the board's JSON inside, figures inline.
    page = (out / "index.html").read_text()
    assert '<script type="application/json" id="board-data">' in page
    assert page.count("data:image/svg+xml;base64,") == len(list((out / "figures").iterdir()))
    reference = sweep.make_plan(["model-inverse", "newton-ilc"], ["paper", "generalize"], ["paper"], 2)
    assert without_timing((out / "leaderboard.json").read_text()) == without_timing(
        reference.run_local().to_json()
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--seeds", "0"], "argument --seeds: 0 is out of range"),
        (["--scenarios", "nope"], "unknown scenario"),
        (["--address", "auto"], "--address needs --ray"),
        (["--shard-size", "0"], "argument --shard-size"),
        (["--learner-config", "/no/such/file.toml"], "/no/such/file.toml is not an existing file"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as e:
        sweep.main(["--learners", "spsa", "--presets", "paper", *args])
    assert e.value.code == 2
    assert message in capsys.readouterr().err


def test_check_reports_thresholds(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    limits = tmp_path / "limits.toml"
    limits.write_text(
        '[check]\nscenario = "paper"\npreset = "paper"\n'
        "[learners.model-inverse]\nmax_final_error_mm_median = 0.001\n"
    )
    args = ["--learners", "model-inverse", "--scenarios", "paper", "--presets", "paper"]
    args += ["--seeds", "2", "--out", str(tmp_path / "o"), "--quiet", "--check", str(limits)]
    assert sweep.main(args) == 1
    err = capsys.readouterr().err
    assert "threshold failed" in err and "max_final_error_mm_median" in err
