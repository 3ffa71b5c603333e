"""throwlab.tune on Ray Tune: the same tuning as `throwlab tune` (trials, scores, chosen
settings, files), and failed trials fail the tuning, naming them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from throwlab import _native
from throwlab import tune as tl_tune

SMALL = dict(learner="cmaes", scenario="paper", preset="paper", trials=6, seeds=(1000, 1007))


def test_ray_tune_gives_the_rust_tuning(ray_cluster: Any, tmp_path: Path) -> None:
    rust = tl_tune.tune(**SMALL, out=tmp_path / "rust" / "cmaes.toml")  # type: ignore[arg-type]
    executor = tl_tune.ray_tune_executor("cmaes", "paper", "paper", storage=str(tmp_path / "rt"))
    ray = tl_tune.tune(**SMALL, executor=executor, out=tmp_path / "ray" / "cmaes.toml")  # type: ignore[arg-type]
    assert ray["trials"] == rust["trials"]
    assert ray["best"] == rust["best"] and ray["tuning_throws"] == rust["tuning_throws"]
    assert (tmp_path / "ray" / "cmaes.trials.csv").read_text() == (
        tmp_path / "rust" / "cmaes.trials.csv"
    ).read_text()

    def body(text: str) -> list[str]:
        # Everything but the header's writer line and the recorded command.
        return [
            line
            for line in text.splitlines()
            if "Written by" not in line and not line.startswith("command =")
        ]

    ray_file = (tmp_path / "ray" / "cmaes.toml").read_text()
    assert body(ray_file) == body((tmp_path / "rust" / "cmaes.toml").read_text())
    assert "Written by `python -m throwlab.tune --ray`" in ray_file
    # One Ray Tune experiment per rung (6 trials on 8 seeds: rungs of 2, 4, 8 seeds).
    assert len(list((tmp_path / "rt").iterdir())) >= 3


def test_a_trial_that_always_fails_fails_the_tuning(ray_cluster: Any) -> None:
    executor = tl_tune.ray_tune_executor("cmaes", "paper", "paper", retries=0)
    with pytest.raises(tl_tune.TuneTrialError, match="trial 7: InvalidConfigError: settings_json: expected "):
        executor([(3, '{"cmaes": {}}'), (7, "not json")], [1000])
    assert issubclass(tl_tune.TuneTrialError, _native.ThrowlabError)
