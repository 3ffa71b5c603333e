"""Issue 24 item 6: ``python -m throwlab.sweep`` and ``python -m throwlab.tune`` check
every argument before any work and refuse a bad one as argparse does (exit 2, one
message naming the flag), never with a traceback (``OverflowError``) or after the run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import throwlab
from throwlab import sweep
from throwlab import tune as tl_tune

BASE_SWEEP = ["--learners", "spsa", "--scenarios", "paper", "--presets", "paper", "--quiet"]
BASE_TUNE = ["--learner", "spsa", "--scenario", "paper", "--trials", "3", "--seeds", "1000..1001"]


@pytest.fixture
def no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fails the test if the command starts any work (an episode, a tuning)."""

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("work started before the arguments were checked")

    monkeypatch.setattr(sweep, "run_sweep", refuse)
    monkeypatch.setattr(sweep, "python_external", refuse)
    monkeypatch.setattr(tl_tune._native, "tune_run", refuse)


def _exit_2(main: Any, argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "usage:" in err
    return err


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (["--seeds", "-1"], "--seeds"),
        (["--seeds", "0"], "--seeds"),
        (["--seeds", "1" * 20], "--seeds"),
        (["--seeds", "100001"], "--seeds"),
        (["--seeds", "nan"], "--seeds"),
        (["--workers", "100000"], "--workers"),
        (["--workers", "0"], "--workers"),
        (["--workers", "-3"], "--workers"),
        (["--shard-size", "-1"], "--shard-size"),
        (["--shard-size", "9" * 30], "--shard-size"),
        (["--retries", "11"], "--retries"),
        (["--retries", "-1"], "--retries"),
        (["--check", "/nonexistent"], "--check"),
        (["--out", "/proc/x"], "--out"),
        (["--external", "/nonexistent.jsonl"], "--external"),
        (["--learner-config", "/nonexistent.toml"], "--learner-config"),
        (["--ray", "--workers", "4"], "--workers"),
    ],
)
def test_sweep_refuses_bad_arguments_before_any_work(
    args: list[str], flag: str, no_work: None, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = ["--out", str(tmp_path / "out")] if "--out" not in args else []
    err = _exit_2(sweep.main, [*BASE_SWEEP, *out, *args], capsys)
    assert flag in err
    assert not (tmp_path / "out").exists()


def test_sweep_out_that_is_a_file_or_holds_a_malformed_check_is_refused_before_any_work(
    no_work: None, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("")
    err = _exit_2(sweep.main, [*BASE_SWEEP, "--out", str(a_file)], capsys)
    assert "argument --out" in err and "not a folder" in err
    bad = tmp_path / "limits.toml"
    bad.write_text("[check\n")
    err = _exit_2(sweep.main, [*BASE_SWEEP, "--out", str(tmp_path / "o"), "--check", str(bad)], capsys)
    assert "argument --check" in err
    assert not (tmp_path / "o").exists()


def test_sweep_workers_are_bounded_in_the_api_too() -> None:
    plan = sweep.make_plan(["spsa"], ["paper"], ["paper"], 1)
    for workers in (0, sweep.MAX_WORKERS + 1, True, 1.5):
        with pytest.raises(throwlab.InvalidConfigError, match="workers"):
            sweep.run_sweep(plan, workers=workers, progress=None)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (["--trials", "-3"], "--trials"),
        (["--trials", "0"], "--trials"),
        (["--trials", "1" * 20], "--trials"),
        (["--trials", "4097"], "--trials"),
        (["--seeds=-5..10"], "--seeds"),
        (["--seeds", "1000..99999999999999999999"], "--seeds"),
        (["--seeds", "1031..1000"], "--seeds"),
        (["--sampler-seed", "-1"], "--sampler-seed"),
        (["--sampler-seed", "18446744073709551616"], "--sampler-seed"),
        (["--retries", "3"], "--retries"),
        (["--retries", "-1"], "--retries"),
        (["--storage", "/tmp/x"], "--storage"),
        (["--out", "/proc/x/y.toml"], "--out"),
        (["--out", "/nonexistent/x.toml"], "--out"),
    ],
)
def test_tune_refuses_bad_arguments_before_any_work(
    args: list[str], flag: str, no_work: None, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = ["--out", str(tmp_path / "x.toml")] if "--out" not in args else []
    err = _exit_2(tl_tune.main, [*BASE_TUNE, *out, *args], capsys)
    assert flag in err
    assert not (tmp_path / "x.toml").exists()
    assert not Path("/nonexistent").exists()


def test_tune_out_that_is_a_folder_is_refused_before_any_work(
    no_work: None, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    err = _exit_2(tl_tune.main, [*BASE_TUNE, "--out", str(tmp_path)], capsys)
    assert "argument --out" in err and "is a folder" in err
    with pytest.raises(throwlab.InvalidConfigError, match="out"):
        tl_tune.tune("spsa", "paper", out=tmp_path)
    (tmp_path / "file").write_text("")
    with pytest.raises(throwlab.InvalidConfigError, match="out: cannot create"):
        tl_tune.tune("spsa", "paper", out=tmp_path / "file" / "x.toml")


def test_tune_default_out_folder_is_not_made_for_an_unknown_scenario(
    no_work: None, capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    err = _exit_2(tl_tune.main, ["--learner", "spsa", "--scenario", "../../escape"], capsys)
    assert "argument --scenario" in err
    assert not (tmp_path / "eval").exists()
