//! The leaderboard's statistics (`throwlab_eval::stats`, rliable's estimators) for Python:
//! the IQM and the mean with their stratified-bootstrap intervals, the probability of improvement and the
//! performance profile, on scores given per task (stratum). Checked against the `rliable`
//! package by `bindings/tests/test_stats_rliable.py`.

use pyo3::prelude::*;
use throwlab_eval::stats::{self, BOOTSTRAP_RESAMPLES, Better};

fn slices(strata: &[Vec<f64>]) -> Vec<&[f64]> {
    strata.iter().map(Vec::as_slice).collect()
}

/// An aggregate of pooled scores and its bootstrap interval (seed, resamples → [lo, hi]).
type Aggregate = (fn(&[&[f64]]) -> f64, fn(&[&[f64]], u64, usize) -> [f64; 2]);

/// `(point, lo, hi)` of `aggregate` over `strata`, the GIL released: the one body of
/// [`iqm_interval`] and [`mean_interval`].
fn interval(
    py: Python<'_>,
    (point, ci): Aggregate,
    strata: &[Vec<f64>],
    label: &str,
    resamples: usize,
) -> (f64, f64, f64) {
    py.detach(|| {
        let s = slices(strata);
        let [lo, hi] = ci(&s, stats::seed_of(label, &s), resamples);
        (point(&s), lo, hi)
    })
}

/// The IQM of all scores pooled (rliable's `aggregate_iqm`) and its 95 % percentile
/// stratified-bootstrap interval (`resamples` resamples of each stratum's runs, the
/// generator seeded from `label` and the scores, as the leaderboard seeds it), as
/// `(iqm, lo, hi)`. `strata[k]` holds the runs of task k.
#[pyfunction]
#[pyo3(signature = (strata, label="", resamples=BOOTSTRAP_RESAMPLES))]
pub fn iqm_interval(
    py: Python<'_>,
    strata: Vec<Vec<f64>>,
    label: &str,
    resamples: usize,
) -> (f64, f64, f64) {
    let iqm: Aggregate = (stats::pooled_iqm, stats::iqm_ci_with);
    interval(py, iqm, &strata, label, resamples)
}

/// [`iqm_interval`] for the mean of all scores pooled (rliable's `aggregate_mean`), as
/// `(mean, lo, hi)`: the leaderboard's mean of normalised throws to ε over all cells.
#[pyfunction]
#[pyo3(signature = (strata, label="", resamples=BOOTSTRAP_RESAMPLES))]
pub fn mean_interval(
    py: Python<'_>,
    strata: Vec<Vec<f64>>,
    label: &str,
    resamples: usize,
) -> (f64, f64, f64) {
    let mean: Aggregate = (stats::pooled_mean, stats::mean_ci_with);
    interval(py, mean, &strata, label, resamples)
}

/// rliable's probability of improvement of X over Y, averaged over tasks (`x[k]`, `y[k]`:
/// the runs of task k); with `lower_is_better` a smaller score is the better one.
#[pyfunction]
#[pyo3(signature = (x, y, lower_is_better=true))]
pub fn probability_of_improvement(
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    lower_is_better: bool,
) -> f64 {
    let better = if lower_is_better {
        Better::Lower
    } else {
        Better::Higher
    };
    stats::probability_of_improvement(&slices(&x), &slices(&y), better)
}

/// The share of `values` at or below each τ of `taus`.
#[pyfunction]
pub fn performance_profile(values: Vec<f64>, taus: Vec<f64>) -> Vec<f64> {
    stats::performance_profile(&values, &taus)
}
