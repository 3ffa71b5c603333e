"""``throwlab.peers``: off-the-shelf ask/tell optimisers as Python learners, on the Rust
black-box learners' terms (prior, scaled command, projection onto F, loss; from Rust), and
``bindings/examples/peers_compare.py`` in its quick mode."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import throwlab
from conftest import optional

for _module in ("cma", "nevergrad", "optuna", "cmaes", "skopt"):
    optional(_module)

from throwlab import peers  # noqa: E402

GOALS = [(0.10, 0.30), (0.15, 0.35), (0.25, 0.36)]
SMALL: dict[str, dict[str, Any]] = {"skopt-gp": {"calls": 6}}


def test_the_command_space_is_the_rust_learners() -> None:
    space = throwlab._native.CommandSpace()
    for goal in GOALS:
        z0 = space.prior_z(goal)
        assert space.contains(z0)
        # The prior is a fresh model-inverse learner's first command (z = command / scale).
        inverse = throwlab.Learner("model-inverse")
        command = tuple(float(c) for c in inverse.propose(goal))
        assert space.to_z(command) == pytest.approx(z0, rel=1e-12)
        assert space.command(z0) == pytest.approx(command, rel=1e-12)
    rng = np.random.default_rng(3)
    for z in rng.uniform(-3.0, 1.5, size=(200, 3)).tolist() + [[math.nan, math.inf, -math.inf]]:
        p = space.project(tuple(z))
        assert space.contains(p)
        assert space.project(p) == pytest.approx(p, abs=1e-12)
        alpha, beta, theta_s = space.command(tuple(z))
        assert alpha < 0 < beta and -math.pi / 2 < theta_s < 0
    assert space.scale == pytest.approx((4000.0, 18.0 / 0.074, math.pi / 2))
    assert space.loss((0.1, 0.3), None) == peers.FAILED_LOSS == 0.25
    assert space.loss((0.1, 0.3), (0.11, 0.28)) == pytest.approx(0.01**2 + 0.02**2)
    assert space.loss((0.1, 0.3), (5.0, 5.0)) == peers.FAILED_LOSS


def commands(episode: dict[str, Any]) -> list[tuple[float, float, float]]:
    return [(t["command"]["alpha"], t["command"]["beta"], t["command"]["theta_s"]) for t in episode["throws"]]


@pytest.mark.parametrize("name", list(peers.PEERS))
def test_every_peer_is_deterministic_and_throws_inside_the_actuator_region(name: str) -> None:
    first = throwlab.run_scenario(peers.make_peer(name, SMALL.get(name)), "paper", "paper", [0, 1])
    again = throwlab.run_scenario(peers.make_peer(name, SMALL.get(name)), "paper", "paper", [0, 1])
    assert [commands(e) for e in first] == [commands(e) for e in again]
    assert commands(first[0]) != commands(first[1]), "the seed reaches the optimiser"
    for e in first:
        assert e["learner"] == name
        assert all(not t["violation"] for t in e["throws"])
    if name in ("optuna-tpe", "optuna-cmaes", "skopt-gp"):
        # These start at the prior: the first throw of each goal is its cold model-inverse
        # command (the Rust black-box learners' start; the model-inverse learner itself
        # warm-starts at the second goal).
        (native,) = throwlab.run_scenario("model-inverse", "paper", "paper", [0])
        assert commands(first[0])[0] == pytest.approx(commands(native)[0], rel=1e-12)
        space = throwlab._native.CommandSpace()
        prior = space.command(space.prior_z((0.15, 0.35)))
        assert commands(first[0])[17] == pytest.approx(prior, rel=1e-12)


class Recording:
    """An AskTell that asks 0 and records what it is told."""

    made: list[int] = []

    def __init__(self, seed: int) -> None:
        Recording.made.append(seed)
        self.told: list[tuple[Any, Any, float]] = []

    def ask(self) -> Any:
        return np.array([5.0, 5.0, 5.0])  # far outside F: the projection is thrown

    def tell(self, asked: Any, thrown: Any, loss: float) -> None:
        self.told.append((asked, thrown, loss))


def test_one_optimiser_per_goal_told_the_projected_point_and_the_loss() -> None:
    Recording.made = []
    learner = peers.AskTellLearner("recording", Recording)
    (episode,) = throwlab.run_scenario(learner, "paper", "paper", [4])
    assert len(Recording.made) == 2 and len(set(Recording.made)) == 2, "one per goal, own seeds"
    space = throwlab._native.CommandSpace()
    for (opt, z0), goal in zip(learner._slots.values(), [(0.10, 0.30), (0.15, 0.35)]):
        assert np.allclose(z0, space.prior_z(goal))
        asked, thrown, loss = opt.told[0]  # type: ignore[attr-defined]
        assert space.contains(tuple(np.add(z0, thrown)), 1e-12)
        assert not np.allclose(asked, thrown)
    losses = [loss for opt, _ in learner._slots.values() for *_, loss in opt.told]  # type: ignore[attr-defined]
    norms = [t["error_norm"] for t in episode["throws"]]
    expected = [peers.FAILED_LOSS if e is None else min(e * e, peers.FAILED_LOSS) for e in norms]
    assert sorted(losses) == pytest.approx(sorted(expected), rel=1e-9)


def test_bad_peer_names_and_settings_are_named() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="unknown peer `nope`"):
        peers.make_peer("nope")
    with pytest.raises(throwlab.InvalidConfigError, match="no setting `gain`"):
        peers.make_peer("pycma", {"gain": 1.0})


def test_peers_compare_quick_mode_writes_the_leaderboard(tmp_path: Path) -> None:
    script = Path(__file__).resolve().parents[1] / "examples" / "peers_compare.py"
    out = tmp_path / "peers"
    r = subprocess.run(
        [sys.executable, str(script), "--seeds", "2", "--quick", "--peers", "pycma,optuna-tpe",
         "--workers", "1", "--out", str(out)],
        capture_output=True, text=True, timeout=600,
    )
    assert r.returncode == 0, r.stderr
    table = (out / "leaderboard.md").read_text()
    for name in ["pycma", "optuna-tpe", "spsa", "fdsa", "cmaes", "cem", "pgpe"]:
        assert f"`{name}`" in table
    board = json.loads((out / "leaderboard.json").read_text())
    assert set(board["external_learners"]) == {"pycma", "optuna-tpe"}
    with open(out / "tuning.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["peer"] for r in rows} == {"pycma", "optuna-tpe"}
    readme = (out / "README.md").read_text()
    assert "cma 4.6.0" in readme and "optuna 5.1.0" in readme
