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
    pub final_error_mm_iqm: f64,
    /// Its 95 % stratified-bootstrap interval [lo, hi], mm (NaN, null in JSON, with the
    /// statistics off).
    pub final_error_mm_ci95: [f64; 2],
    /// IQM of throws to ε over all cells and seeds.
    pub throws_to_epsilon_iqm: f64,
    /// Its 95 % stratified-bootstrap interval [lo, hi].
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
