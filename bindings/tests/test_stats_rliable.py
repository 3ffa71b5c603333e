"""The leaderboard's statistics (``throwlab_eval::stats``, SPEC §11) against the ``rliable``
package on the same episodes of Rust learners: the IQM exactly, the stratified-bootstrap
95 % interval within Monte-Carlo tolerance, the probability of improvement and the
performance profile exactly.

Scores are final errors in mm (lower is better) of a runs × tasks matrix, one run per seed
and one task per (preset, segment), as the leaderboard's overall table aggregates them.
rliable reads larger as better, so its probability of improvement and score distribution
get the negated errors.

Monte-Carlo tolerance: a bound of a percentile interval from B resamples has a standard
error of about sqrt(0.025 · 0.975 / B) / φ(1.96) ≈ 0.06 σ / sqrt(B / 2000) for an estimate
of spread σ, the interval being about 3.9 σ wide: ≈ 1.5 % of its width at B = 2000 (the
leaderboard's count), ≈ 0.3 % at 50 000 (rliable's default). The checks allow 8 % of the
width at 2000 resamples (5 standard errors) and 3 % with 50 000 on the Rust side.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import pytest

import throwlab
from throwlab import _native

from conftest import optional

# At import: the whole module skips in the minimal-dependency run (no rliable there).
rliable_metrics: Any = optional("rliable.metrics")
rliable_library: Any = optional("rliable.library")

SEEDS = list(range(16))
LEARNERS = ["newton-ilc", "model-inverse", "broyden-ilc"]
PRESETS = ["paper", "windy"]
RLIABLE_REPS = 20000


def final_errors(learner: str) -> np.ndarray:
    """Final error (mm) per seed × (preset, segment) of `learner` on the paper scenario."""
    columns = []
    for preset in PRESETS:
        episodes = throwlab.run_scenario(learner, "paper", preset, seeds=SEEDS)
        per_seed = [[m["final_error_mm"] for m in e["metrics"]] for e in episodes]
        assert all(v is not None for row in per_seed for v in row)
        columns.append(np.array(per_seed, dtype=np.float64))
    return np.hstack(columns)


@pytest.fixture(scope="module")
def scores() -> dict[str, np.ndarray]:
    return {name: final_errors(name) for name in LEARNERS}


def strata(matrix: np.ndarray) -> list[list[float]]:
    """The runs of each task (the columns of a runs × tasks matrix)."""
    return [list(map(float, col)) for col in matrix.T]


def rliable_interval(matrix: np.ndarray) -> tuple[float, float, float]:
    func: Callable[[np.ndarray], np.ndarray] = lambda x: np.array(  # noqa: E731
        [rliable_metrics.aggregate_iqm(x)]
    )
    # rliable's StratifiedBootstrap draws with numpy's global generator.
    np.random.seed(12345)
    point, interval = rliable_library.get_interval_estimates(
        {"x": matrix}, func, reps=RLIABLE_REPS
    )
    return float(point["x"][0]), float(interval["x"][0, 0]), float(interval["x"][1, 0])


def test_iqm_equals_rliable_aggregate_iqm(scores: dict[str, np.ndarray]) -> None:
    for name, m in scores.items():
        want = float(rliable_metrics.aggregate_iqm(m))
        got = _native.iqm_interval(strata(m), name)[0]
        assert abs(got - want) <= 1e-12 * max(1.0, abs(want)), (name, got, want)
        # One task (one leaderboard cell): its seeds only.
        one = m[:, :1]
        want1 = float(rliable_metrics.aggregate_iqm(one))
        assert abs(_native.iqm_interval(strata(one))[0] - want1) <= 1e-12 * max(1.0, want1)


@pytest.mark.parametrize("tasks", ["all", "one"])
def test_interval_agrees_with_rliable_within_monte_carlo_tolerance(
    scores: dict[str, np.ndarray], tasks: str
) -> None:
    for name, m in scores.items():
        if tasks == "one":
            m = m[:, :1]
        point, lo, hi = rliable_interval(m)
        width = hi - lo
        assert width > 0
        for resamples, tol in [(_native.BOOTSTRAP_RESAMPLES, 0.08), (50000, 0.03)]:
            r_point, r_lo, r_hi = _native.iqm_interval(strata(m), name, resamples)
            assert abs(r_point - point) <= 1e-12 * max(1.0, point)
            assert r_lo <= r_point <= r_hi
            assert abs(r_lo - lo) <= tol * width, (name, tasks, resamples, (r_lo, r_hi), (lo, hi))
            assert abs(r_hi - hi) <= tol * width, (name, tasks, resamples, (r_lo, r_hi), (lo, hi))
        # Deterministic: the same scores and label give the same interval bit for bit.
        assert _native.iqm_interval(strata(m), name) == _native.iqm_interval(strata(m), name)


def throws_fractions(learner: str) -> np.ndarray:
    """Throws to ε ÷ (segment length + 1) per seed × (preset, segment), 1 where ε was never
    reached: the leaderboard's normalised score over all cells."""
    columns = []
    for preset in PRESETS:
        episodes = throwlab.run_scenario(learner, "paper", preset, seeds=SEEDS)
        rows = [
            [(m["throws_to_epsilon"] or m["throws"] + 1) / (m["throws"] + 1) for m in e["metrics"]]
            for e in episodes
        ]
        columns.append(np.array(rows, dtype=np.float64))
    return np.hstack(columns)


@pytest.mark.parametrize("learner", ["model-inverse", "secant-ilc"])
def test_mean_of_normalised_throws_equals_rliable_aggregate_mean(learner: str) -> None:
    m = throws_fractions(learner)
    assert np.all((m > 0) & (m <= 1))
    want = float(rliable_metrics.aggregate_mean(m))
    func: Callable[[np.ndarray], np.ndarray] = lambda x: np.array(  # noqa: E731
        [rliable_metrics.aggregate_mean(x)]
    )
    np.random.seed(12345)
    point, interval = rliable_library.get_interval_estimates({"x": m}, func, reps=RLIABLE_REPS)
    lo, hi = float(interval["x"][0, 0]), float(interval["x"][1, 0])
    r_point, r_lo, r_hi = _native.mean_interval(strata(m), learner, 50000)
    assert abs(r_point - want) <= 1e-12 and abs(float(point["x"][0]) - want) <= 1e-12
    width = hi - lo
    if width == 0:  # every run censored (model-inverse): no spread on either side
        assert (r_lo, r_hi) == (lo, hi) == (want, want)
        return
    bounds = ((r_lo, r_hi), (lo, hi))
    assert abs(r_lo - lo) <= 0.03 * width and abs(r_hi - hi) <= 0.03 * width, bounds


def test_probability_of_improvement_equals_rliable(scores: dict[str, np.ndarray]) -> None:
    for x in LEARNERS:
        for y in LEARNERS:
            want = float(rliable_metrics.probability_of_improvement(-scores[x], -scores[y]))
            got = _native.probability_of_improvement(strata(scores[x]), strata(scores[y]))
            assert abs(got - want) <= 1e-12, (x, y, got, want)
            if x == y:
                assert got == 0.5


def test_performance_profile_equals_rliable_score_distribution(
    scores: dict[str, np.ndarray],
) -> None:
    taus = np.geomspace(0.5, 300.0, 41)
    for name, m in scores.items():
        flat = np.sort(m.ravel())
        # Off the scores, share ≤ τ equals rliable's share of -score > -τ.
        taus_off = [float(t) for t in taus if not np.any(flat == t)]
        want = rliable_library.score_distributions(-m, -np.array(taus_off))
        got = _native.performance_profile(list(map(float, flat)), taus_off)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=name)
