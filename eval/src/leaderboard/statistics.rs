//! Statistics over all cells, rliable's way (SPEC §11; the estimators are in
//! [`crate::stats`]): per learner the IQM of final error and throws to ε over every
//! (scenario, preset, segment) cell with its stratified-bootstrap 95 % interval, the
//! probability of improvement between the top learners, and the performance profile.
//!
//! Aggregation over cells: the scores form rliable's runs × tasks matrix with one task per
//! (scenario, preset, segment) and one run per seed; the IQM is over all its entries and
//! the bootstrap resamples seeds within each task. Scores are not normalised per task:
//! both metrics have the same unit in every cell (mm, throws), so the pooled IQM is a
//! typical value over the whole run (a long segment weighs in with its own throw count;
//! trimming the outer quartiles bounds how far a few hard cells move it). Lower is
//! better for both.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Cell;
use crate::stats::{Better, iqm_ci, pooled_iqm, probability_of_improvement, seed_of};

/// Learners in the probability-of-improvement table (the top of the overall ranking).
pub const IMPROVEMENT_LEARNERS: usize = 4;

/// One learner's statistics over all its cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatisticsRow {
    /// Learner.
    pub learner: String,
    /// Tasks: (scenario, preset, segment) cells.
    pub tasks: usize,
    /// Scores: tasks × seeds.
    pub runs: usize,
    /// IQM of final error over all cells and seeds, mm.
    #[serde(
        default = "crate::metrics::nan",
        deserialize_with = "crate::metrics::f64_or_null"
    )]
    pub final_error_mm_iqm: f64,
    /// Its 95 % stratified-bootstrap interval [lo, hi], mm (NaN, null in JSON, with the
    /// statistics off).
    #[serde(
        default = "crate::metrics::nan2",
        deserialize_with = "crate::metrics::pair_or_null"
    )]
    pub final_error_mm_ci95: [f64; 2],
    /// IQM of throws to ε over all cells and seeds.
    #[serde(
        default = "crate::metrics::nan",
        deserialize_with = "crate::metrics::f64_or_null"
    )]
    pub throws_to_epsilon_iqm: f64,
    /// Its 95 % stratified-bootstrap interval [lo, hi].
    #[serde(
        default = "crate::metrics::nan2",
        deserialize_with = "crate::metrics::pair_or_null"
    )]
    pub throws_to_epsilon_ci95: [f64; 2],
}

/// Probability of improvement on final error between learners.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImprovementTable {
    /// The learners, best overall rank first.
    pub learners: Vec<String>,
    /// `probability[i][j]`: P(learner i has a smaller final error than learner j) on a
    /// random seed, averaged over the (scenario, preset, segment) cells both have (rliable's
    /// `probability_of_improvement` on the negated errors; ties count ½).
    pub probability: Vec<Vec<f64>>,
}

/// Per learner, its scores per (scenario, preset, segment): (task key, values).
type Tasks<'a> = Vec<((&'a str, &'a str, &'a str), &'a [f64])>;

fn tasks_of<'a>(cells: &'a [Cell], learner: &str, pick: fn(&Cell, usize) -> &[f64]) -> Tasks<'a> {
    cells
        .iter()
        .filter(|c| c.learner == learner)
        .flat_map(|c| {
            c.segments.iter().enumerate().map(move |(k, s)| {
                (
                    (c.scenario.as_str(), c.preset.as_str(), s.segment.as_str()),
                    pick(c, k),
                )
            })
        })
        .collect()
}

fn final_errors(c: &Cell, k: usize) -> &[f64] {
    &c.segments[k].final_error_mm_per_seed
}

fn throws(c: &Cell, k: usize) -> &[f64] {
    &c.segments[k].throws_to_epsilon_per_seed
}

/// The statistics rows of `learners` (in that order) over `cells`; `intervals = false`
/// skips the bootstrap. Learners run in parallel; each interval has its own generator,
/// so the rows do not depend on the thread count.
pub fn statistics_rows(learners: &[String], cells: &[Cell], intervals: bool) -> Vec<StatisticsRow> {
    learners
        .par_iter()
        .map(|name| {
            let estimate = |metric: &str, pick: fn(&Cell, usize) -> &[f64]| {
                let strata: Vec<&[f64]> = tasks_of(cells, name, pick)
                    .into_iter()
                    .map(|t| t.1)
                    .collect();
                let ci = if intervals {
                    iqm_ci(&strata, seed_of(&format!("{name}/{metric}"), &strata))
                } else {
                    [f64::NAN; 2]
                };
                (pooled_iqm(&strata), ci, strata)
            };
            let (fe, fe_ci, strata) = estimate("final_error_mm", final_errors);
            let (tt, tt_ci, _) = estimate("throws_to_epsilon", throws);
            StatisticsRow {
                learner: name.clone(),
                tasks: strata.len(),
                runs: cells
                    .iter()
                    .filter(|c| &c.learner == name)
                    .flat_map(|c| c.segments.iter().map(|s| s.seeds))
                    .sum(),
                final_error_mm_iqm: fe,
                final_error_mm_ci95: fe_ci,
                throws_to_epsilon_iqm: tt,
                throws_to_epsilon_ci95: tt_ci,
            }
        })
        .collect()
}

/// The probability-of-improvement table on final error of `learners` (at most
/// [`IMPROVEMENT_LEARNERS`] of them are given by the caller).
pub fn improvement_table(learners: &[String], cells: &[Cell]) -> ImprovementTable {
    let tasks: Vec<Tasks<'_>> = learners
        .iter()
        .map(|l| tasks_of(cells, l, final_errors))
        .collect();
    let probability = tasks
        .iter()
        .map(|x| {
            tasks
                .iter()
                .map(|y| {
                    // The tasks both have, in x's order.
                    let (xs, ys): (Vec<&[f64]>, Vec<&[f64]>) = x
                        .iter()
                        .filter_map(|(key, a)| {
                            y.iter().find(|(k, _)| k == key).map(|(_, b)| (*a, *b))
                        })
                        .unzip();
                    probability_of_improvement(&xs, &ys, Better::Lower)
                })
                .collect()
        })
        .collect();
    ImprovementTable {
        learners: learners.to_vec(),
        probability,
    }
}

/// Every (cell, segment, seed) final error of `learner` in mm, a seed without one as +∞
/// (never within any τ): the scores of the performance profile.
pub fn profile_scores(cells: &[Cell], learner: &str) -> Vec<f64> {
    cells
        .iter()
        .filter(|c| c.learner == learner)
        .flat_map(|c| c.segments.iter())
        .flat_map(|s| {
            let missing = s.seeds.saturating_sub(s.final_error_mm_per_seed.len());
            s.final_error_mm_per_seed
                .iter()
                .copied()
                .chain(std::iter::repeat_n(f64::INFINITY, missing))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use throwlab_env::NoisePreset;

    use crate::leaderboard::{LeaderboardConfig, run};
    use crate::scenario::ScenarioKind;

    fn small(statistics: bool) -> LeaderboardConfig {
        LeaderboardConfig {
            learners: vec!["model-inverse".into(), "newton-ilc".into()],
            scenarios: vec![ScenarioKind::Paper],
            presets: vec![NoisePreset::Paper],
            seeds: 4,
            statistics,
            ..LeaderboardConfig::default()
        }
    }

    #[test]
    fn json_carries_the_statistics_deterministically_on_any_thread_count() {
        let a = run(&small(true)).expect("run");
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = one.install(|| run(&small(true))).expect("run");
        let json = serde_json::to_value(&a).unwrap();
        let seg = &json["cells"][0]["segments"][0];
        for key in [
            "throws_to_epsilon_median",
            "throws_to_epsilon_iqm",
            "throws_to_epsilon_ci95",
            "final_error_mm_median",
            "final_error_mm_iqm",
            "final_error_mm_ci95",
        ] {
            assert!(!seg[key].is_null(), "{key}: {seg}");
        }
        assert_eq!(seg["final_error_mm_ci95"].as_array().unwrap().len(), 2);
        for (x, y) in a.cells.iter().zip(&b.cells) {
            for (s, t) in x.segments.iter().zip(&y.segments) {
                assert_eq!(s.final_error_mm_ci95, t.final_error_mm_ci95);
                assert_eq!(s.throws_to_epsilon_ci95, t.throws_to_epsilon_ci95);
                let [lo, hi] = s.final_error_mm_ci95;
                assert!(
                    lo <= s.final_error_mm_iqm && s.final_error_mm_iqm <= hi,
                    "{s:?}"
                );
            }
        }
        assert_eq!(a.overall_statistics, b.overall_statistics);
        assert_eq!(a.overall_statistics.len(), 2);
        assert_eq!(a.overall_statistics[0].learner, a.overall[0].learner);
        let p = &a.probability_of_improvement;
        assert_eq!(p.learners.len(), 2);
        assert_eq!(p.probability[0][0], 0.5);
        assert!((p.probability[0][1] + p.probability[1][0] - 1.0).abs() < 1e-12);
        let md = a.to_markdown();
        assert!(md.contains("Over all cells (rliable)") && md.contains("P(row < column)"));
        assert!(md.contains("figures/performance_profile.svg"));
        // Read back from JSON: the same statistics.
        let back: crate::leaderboard::Leaderboard =
            serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
        assert_eq!(
            back.cells[0].segments[0].final_error_mm_ci95,
            a.cells[0].segments[0].final_error_mm_ci95
        );
        // Off: the intervals are null, the rest is unchanged.
        let off = run(&small(false)).expect("run");
        let seg = &serde_json::to_value(&off).unwrap()["cells"][0]["segments"][0];
        assert!(seg["final_error_mm_ci95"][0].is_null());
        assert_eq!(
            off.cells[0].segments[0].final_error_mm_median,
            a.cells[0].segments[0].final_error_mm_median
        );
        let back: crate::leaderboard::Leaderboard =
            serde_json::from_str(&serde_json::to_string(&off).unwrap()).unwrap();
        assert!(back.cells[0].segments[0].final_error_mm_ci95[0].is_nan());
    }
}
