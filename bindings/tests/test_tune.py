"""throwlab.tune without Ray: `throwlab tune`'s method from Python, with any executor of
the trials giving the same tuning; the command writes the same files; bad input is named."""

from __future__ import annotations

from pathlib import Path

import pytest

import throwlab
from throwlab import _native
from throwlab import tune as tl_tune

SMALL = dict(learner="spsa", scenario="paper", preset="paper", trials=5, seeds=(1000, 1003))


def test_a_python_executor_gives_the_rust_tuning(tmp_path: Path) -> None:
    rust = tl_tune.tune(**SMALL)  # type: ignore[arg-type]
    rungs: list[tuple[int, int]] = []

    def executor(
        batch: list[tuple[int, str]], seeds: list[int]
    ) -> list[tuple[float, float, float]]:
        rungs.append((len(batch), len(seeds)))
        scores = [
            _native.tune_evaluate("spsa", "paper", "paper", s, seeds) for _, s in reversed(batch)
        ]
        return scores[::-1]

    other = tl_tune.tune(**SMALL, executor=executor, out=tmp_path / "spsa.toml")  # type: ignore[arg-type]
    assert other["trials"] == rust["trials"] and other["best"] == rust["best"]
    assert other["trials_csv"] == rust["trials_csv"]
    assert rungs[0] == (5, 1) and rungs[1] == (2, 2)
    text = (tmp_path / "spsa.toml").read_text()
    assert text.startswith("# Settings of `spsa` tuned for the `paper` scenario on seeds 1000..1003")
    assert "[spsa]" in text and "[tuning]" in text
    assert (tmp_path / "spsa.trials.csv").read_text() == rust["trials_csv"]


def test_executor_errors_reach_the_caller() -> None:
    def short(batch: list[tuple[int, str]], seeds: list[int]) -> list[tuple[float, float, float]]:
        return []

    with pytest.raises(throwlab.ThrowlabError, match="0 scores for 5 trials in rung 0"):
        tl_tune.tune(**SMALL, executor=short)  # type: ignore[arg-type]

    class Interrupted(Exception):
        pass

    def raising(batch: list[tuple[int, str]], seeds: list[int]) -> list[tuple[float, float, float]]:
        raise Interrupted("stop")

    with pytest.raises(Interrupted):
        tl_tune.tune(**SMALL, executor=raising)  # type: ignore[arg-type]


def test_the_command_writes_the_settings_file_and_the_trials(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "t" / "cmaes.toml"
    out.parent.mkdir()  # a given file's folder is not created (as `throwlab tune`)
    args = ["--learner", "cmaes", "--scenario", "paper", "--trials", "4", "--seeds", "1000..1003"]
    assert tl_tune.main([*args, "--out", str(out)]) == 0
    assert "chosen trial" in capsys.readouterr().out
    text = out.read_text()
    assert "Written by `python -m throwlab.tune`" in text
    assert 'command = "python -m throwlab.tune --learner cmaes' in text
    assert len((tmp_path / "t" / "cmaes.trials.csv").read_text().splitlines()) == 1 + 4


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--learner", "virtual-goal"], "no search space"),
        (["--learner", "spsa", "--seeds", "0..31"], "overlap"),
        (["--learner", "spsa", "--seeds", "1000"], "not a seed range"),
        (["--learner", "spsa", "--trials", "0"], "argument --trials: 0 is out of range"),
        (["--learner", "spsa", "--scenario", "nope"], "unknown scenario"),
        (["--learner", "spsa", "--address", "auto"], "--address needs --ray"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as e:
        tl_tune.main([*args, "--out", str(tmp_path / "x.toml")])
    assert e.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.toml").exists()


def test_tune_evaluate_refuses_bad_settings() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="not of `spsa`"):
        _native.tune_evaluate("spsa", "paper", "paper", '{"cmaes": {}}', [1000])
    with pytest.raises(throwlab.InvalidConfigError, match="threads"):
        _native.tune_evaluate("spsa", "paper", "paper", '{"spsa": {}}', [1000], threads=0)


def test_the_defaults_are_the_rust_cli_s() -> None:
    # One source (issue 26): the eval crate's constants, through _native.
    import inspect

    from throwlab import _native, sweep, tune

    p = inspect.signature(tune.tune).parameters
    assert (p["scenario"].default, p["preset"].default, p["trials"].default) == (
        _native.DEFAULT_TUNE_SCENARIO, _native.DEFAULT_TUNE_PRESET, _native.DEFAULT_TRIALS
    )
    assert p["seeds"].default == tune.TUNING_SEEDS == _native.TUNING_SEEDS
    first, last = tune.TUNING_SEEDS
    start, end = _native.EVALUATION_SEEDS
    assert first <= last and (last < start or first >= end)
    assert sweep.DEFAULT_SEEDS == _native.DEFAULT_SWEEP_SEEDS == end - start
    for preset in sweep.DEFAULT_PRESETS:
        _native.preset_config(preset)  # a known preset
    assert set(_native.tunable_names()) < set(_native.learner_names())
    args = tune._parser().parse_args(["--learner", "cmaes"])
    assert (args.scenario, args.trials, args.seeds) == (
        _native.DEFAULT_TUNE_SCENARIO, _native.DEFAULT_TRIALS, _native.TUNING_SEEDS
    )
