//! Metrics of SPEC §11, per goal segment of one episode and aggregated over seeds.
//!
//! Per segment: throws to ε (1-based index in the segment of the first throw with
//! ‖e‖ ≤ ε), held fraction (share of the later throws of the segment with ‖e‖ ≤ ε),
//! final error (median ‖e‖ of the segment's last 10 measured throws, mm), violations
//! (commands outside h_M), saturated ticks, failed throws (no measurement) and the median
//! learner update time (µs). Over seeds: median and p90, and the success rate (share of
//! seeds that reached ε in the segment), and the IQM with its 95 % stratified-bootstrap
//! interval of throws to ε and final error ([`crate::stats`], rliable's method). A
//! segment that never reaches ε counts as `len + 1` throws in the median, p90 and IQM of
//! throws to ε, and held fraction 0.
//!
//! A segment that holds several goals (`juggle`'s `alternate`, `storage`'s `in-turn`,
//! `generalize`'s `learn` and `unseen`) counts throws to ε and the held fraction per goal
//! ([`GoalMetrics`]: 1-based within that goal's throws of the segment, the held fraction
//! over that goal's later throws), and over seeds takes their median over goals and seeds
//! (the success rate is then the share of (seed, goal) pairs that reached ε) \[issue #14\].
//!
//! First-throw error \[issue #14\]: ‖e‖ (mm) of the first throw at each goal that is new in
//! the episode (not thrown at before), per segment; over seeds the median over the new
//! goals of every seed ([`SegmentSummary::first_throw_error_mm_median`]; NaN, null in JSON,
//! for a segment without a new goal, e.g. `alternate`). An unmeasured first throw is left
//! out (it is counted among the failed throws).
//!
//! The `budget` scenario adds, per budget B of [`BUDGETS`], the error at B (median ‖e‖
//! of the measured throws B − 4 … B, 1-based, mm) and over seeds its median, IQM with
//! interval, and the share of seeds that reached ε within B throws
//! ([`BudgetSummary`]).

use serde::{Deserialize, Serialize};

use crate::record::{EpisodeLog, within};
use crate::scenario::{BUDGETS, Scenario, ScenarioKind};
use crate::stats::{iqm, iqm_ci, seed_of};

/// The paper's goal tolerance ε, m: [`throwlab_env::GOAL_TOLERANCE`], the env's default
/// `success_tolerance`.
pub const EPSILON: f64 = throwlab_env::GOAL_TOLERANCE;

/// Metrics of one goal of a segment that holds several goals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GoalMetrics {
    /// The goal, m.
    pub goal: [f64; 2],
    /// Throws at this goal in the segment.
    pub throws: usize,
    /// 1-based index among this goal's throws of the first within ε, if any.
    pub throws_to_epsilon: Option<usize>,
    /// Share of this goal's later throws within ε (`None` without success or with no later
    /// throw).
    pub held_fraction: Option<f64>,
}

/// Metrics of one segment of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentMetrics {
    /// Segment name.
    pub segment: String,
    /// Throws in the segment.
    pub throws: usize,
    /// 1-based index of the first throw within ε, if any.
    pub throws_to_epsilon: Option<usize>,
    /// Share of the throws after that one within ε (`None` without success or with no
    /// later throw).
    pub held_fraction: Option<f64>,
    /// Median ‖e‖ of the last 10 measured throws, mm.
    pub final_error_mm: Option<f64>,
    /// Commands outside the actuator region.
    pub violations: usize,
    /// Sum of saturated servo ticks.
    pub saturated_ticks: u64,
    /// Throws without measurement.
    pub failed_throws: usize,
    /// Median learner update time, µs.
    pub median_update_micros: f64,
    /// Error at each budget B of [`BUDGETS`] that fits the segment: median ‖e‖ over the
    /// measured throws B − 4 … B (1-based), mm (`None` if none of them was measured).
    /// Only for the `budget` scenario; empty (and absent from JSON) elsewhere.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub error_at_budget_mm: Vec<(usize, Option<f64>)>,
    /// Per goal, in order of first appearance, when the segment holds several goals
    /// (empty, and absent from JSON, when it holds one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub goals: Vec<GoalMetrics>,
    /// ‖e‖ of the first throw at each goal new in the episode that the segment starts,
    /// mm (measured first throws only; empty when the segment starts no new goal).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub first_throw_errors_mm: Vec<f64>,
}

/// Throws to ε (1-based) and held fraction of a run of throws.
fn reach_and_hold(
    throws: &[&crate::record::ThrowRecord],
    epsilon: f64,
) -> (Option<usize>, Option<f64>) {
    let first = throws.iter().position(|r| within(r, epsilon));
    let held = first.and_then(|f| {
        let later = &throws[f + 1..];
        (!later.is_empty()).then(|| {
            later.iter().filter(|r| within(r, epsilon)).count() as f64 / later.len() as f64
        })
    });
    (first.map(|f| f + 1), held)
}

/// Error at a budget aggregated over seeds (the `budget` scenario).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetSummary {
    /// The budget B, throws.
    pub budget: usize,
    /// Median over seeds of the error at B, mm.
    pub error_mm_median: f64,
    /// Interquartile mean over seeds of the error at B, mm.
    #[serde(default = "nan", deserialize_with = "f64_or_null")]
    pub error_mm_iqm: f64,
    /// 95 % stratified-bootstrap interval of that IQM, mm.
    #[serde(default = "nan2", deserialize_with = "pair_or_null")]
    pub error_mm_ci95: [f64; 2],
    /// Share of seeds with a throw within ε among their first B throws.
    pub reached_share: f64,
}

/// Median of a slice (NaN-free input; empty gives NaN).
pub fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

/// Linear-interpolation quantile q ∈ [0, 1] (empty gives NaN).
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Metrics of every segment of one episode.
pub fn episode_metrics(scenario: &Scenario, log: &EpisodeLog, epsilon: f64) -> Vec<SegmentMetrics> {
    scenario
        .segments
        .iter()
        .map(|seg| {
            let start = seg.start.min(log.throws.len());
            let throws = &log.throws[start..(seg.start + seg.len).min(log.throws.len())];
            let all: Vec<&crate::record::ThrowRecord> = throws.iter().collect();
            let (throws_to_epsilon, held_fraction) = reach_and_hold(&all, epsilon);
            let mut distinct: Vec<[f64; 2]> = Vec::new();
            for r in throws {
                if !distinct.contains(&r.goal) {
                    distinct.push(r.goal);
                }
            }
            let goals = if distinct.len() > 1 {
                distinct
                    .iter()
                    .map(|g| {
                        let mine: Vec<&crate::record::ThrowRecord> =
                            throws.iter().filter(|r| r.goal == *g).collect();
                        let (throws_to_epsilon, held_fraction) = reach_and_hold(&mine, epsilon);
                        GoalMetrics {
                            goal: *g,
                            throws: mine.len(),
                            throws_to_epsilon,
                            held_fraction,
                        }
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let earlier = &log.throws[..start];
            let first_throw_errors_mm = distinct
                .iter()
                .filter(|g| !earlier.iter().any(|r| r.goal == **g))
                .filter_map(|g| throws.iter().find(|r| r.goal == *g)?.error_norm)
                .map(|e| e * 1e3)
                .collect();
            let measured: Vec<f64> = throws.iter().filter_map(|r| r.error_norm).collect();
            let tail = &measured[measured.len().saturating_sub(10)..];
            let updates: Vec<f64> = throws.iter().map(|r| r.update_micros).collect();
            let error_at_budget_mm = if scenario.kind == ScenarioKind::Budget {
                BUDGETS
                    .iter()
                    .filter(|&&b| b <= throws.len())
                    .map(|&b| (b, error_at_budget(throws, b)))
                    .collect()
            } else {
                Vec::new()
            };
            SegmentMetrics {
                segment: seg.name.clone(),
                throws: throws.len(),
                throws_to_epsilon,
                held_fraction,
                final_error_mm: (!tail.is_empty()).then(|| median(tail) * 1e3),
                violations: throws.iter().filter(|r| r.violation).count(),
                saturated_ticks: throws.iter().map(|r| u64::from(r.saturated_ticks)).sum(),
                failed_throws: throws.iter().filter(|r| r.error_norm.is_none()).count(),
                median_update_micros: median(&updates),
                error_at_budget_mm,
                goals,
                first_throw_errors_mm,
            }
        })
        .collect()
}

/// Median ‖e‖ (mm) of the measured throws B − 4 … B (1-based) of `throws`.
fn error_at_budget(throws: &[crate::record::ThrowRecord], budget: usize) -> Option<f64> {
    let window: Vec<f64> = throws[budget.saturating_sub(5)..budget.min(throws.len())]
        .iter()
        .filter_map(|r| r.error_norm)
        .collect();
    (!window.is_empty()).then(|| median(&window) * 1e3)
}

/// A segment's metrics aggregated over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentSummary {
    /// Segment name.
    pub segment: String,
    /// Seeds aggregated.
    pub seeds: usize,
    /// Median throws to ε (unreached counts as len + 1).
    pub throws_to_epsilon_median: f64,
    /// p90 of throws to ε.
    pub throws_to_epsilon_p90: f64,
    /// Interquartile mean of throws to ε (unreached counts as len + 1).
    #[serde(default = "nan", deserialize_with = "f64_or_null")]
    pub throws_to_epsilon_iqm: f64,
    /// 95 % stratified-bootstrap interval [lo, hi] of that IQM (NaN, null in JSON, when
    /// the statistics were off).
    #[serde(default = "nan2", deserialize_with = "pair_or_null")]
    pub throws_to_epsilon_ci95: [f64; 2],
    /// Share of seeds that reached ε.
    pub success_rate: f64,
    /// Median held fraction (unreached counts as 0).
    pub held_fraction_median: f64,
    /// Median over the new goals of every seed of the first throw's ‖e‖, mm (NaN, null in
    /// JSON, when the segment starts no new goal).
    #[serde(default = "nan", deserialize_with = "f64_or_null")]
    pub first_throw_error_mm_median: f64,
    /// Median final error, mm.
    pub final_error_mm_median: f64,
    /// p90 final error, mm.
    pub final_error_mm_p90: f64,
    /// Interquartile mean of the final error, mm (seeds with a final error).
    #[serde(default = "nan", deserialize_with = "f64_or_null")]
    pub final_error_mm_iqm: f64,
    /// 95 % stratified-bootstrap interval [lo, hi] of that IQM, mm.
    #[serde(default = "nan2", deserialize_with = "pair_or_null")]
    pub final_error_mm_ci95: [f64; 2],
    /// Violations over all seeds.
    pub violations: usize,
    /// Mean saturated ticks per throw.
    pub saturated_ticks_per_throw: f64,
    /// Failed throws over all seeds.
    pub failed_throws: usize,
    /// Median over seeds of the median update time, µs.
    pub update_micros_median: f64,
    /// The error at each budget over seeds (the `budget` scenario; empty elsewhere).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub budgets: Vec<BudgetSummary>,
    /// Throws to ε per seed (per goal in a segment that holds several), with the length
    /// it is out of, for statistics over cells ([`Reach::fraction`]); not serialised.
    #[serde(skip)]
    pub throws_to_epsilon_per_seed: Vec<Reach>,
    /// Final error per seed that has one, mm; not serialised.
    #[serde(skip)]
    pub final_error_mm_per_seed: Vec<f64>,
}

/// Throws to ε of one seed's segment (or of one goal of it), with its length: the unit the
/// statistics over cells normalise (SPEC §11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// 1-based throw that first came within ε; `length + 1` when none did (censored).
    pub throws: f64,
    /// Throws in the segment (or at the goal).
    pub length: usize,
}

impl Reach {
    /// Whether ε was never reached (the value is the censoring value `length + 1`).
    pub fn censored(&self) -> bool {
        self.throws > self.length as f64
    }

    /// Throws to ε as a fraction of `length + 1`: in (0, 1), and exactly 1 when censored,
    /// so that segments of any length score on one scale (rliable's per-task
    /// normalisation before aggregating).
    pub fn fraction(&self) -> f64 {
        self.throws / (self.length + 1) as f64
    }
}

pub(crate) fn nan() -> f64 {
    f64::NAN
}

pub(crate) fn nan2() -> [f64; 2] {
    [f64::NAN; 2]
}

/// A number that JSON may hold as null (how serde_json writes NaN).
pub(crate) fn f64_or_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A pair of numbers, each of which (or the whole) may be null.
pub(crate) fn pair_or_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let p = Option::<[Option<f64>; 2]>::deserialize(d)?.unwrap_or([None; 2]);
    Ok(p.map(|v| v.unwrap_or(f64::NAN)))
}

/// Aggregates per-episode segment metrics (one `Vec` per seed, same segments), with the
/// bootstrap intervals.
pub fn summarize(per_seed: &[Vec<SegmentMetrics>]) -> Vec<SegmentSummary> {
    summarize_with(per_seed, true)
}

/// [`summarize`]; `intervals = false` skips the bootstrap (the intervals are NaN, the
/// IQMs are still computed). Each interval's generator is seeded from the segment name,
/// the metric and the scores ([`seed_of`]): the same episodes give the same intervals.
pub fn summarize_with(per_seed: &[Vec<SegmentMetrics>], intervals: bool) -> Vec<SegmentSummary> {
    let Some(first) = per_seed.first() else {
        return Vec::new();
    };
    (0..first.len())
        .map(|k| {
            let m: Vec<&SegmentMetrics> = per_seed.iter().map(|s| &s[k]).collect();
            // (throws, throws to ε, held) per seed, or per (seed, goal) in a segment that
            // holds several goals.
            let units: Vec<(usize, Option<usize>, Option<f64>)> = m
                .iter()
                .flat_map(|s| {
                    if s.goals.is_empty() {
                        vec![(s.throws, s.throws_to_epsilon, s.held_fraction)]
                    } else {
                        s.goals
                            .iter()
                            .map(|g| (g.throws, g.throws_to_epsilon, g.held_fraction))
                            .collect()
                    }
                })
                .collect();
            let tte: Vec<f64> = units
                .iter()
                .map(|&(n, t, _)| t.unwrap_or(n + 1) as f64)
                .collect();
            let held: Vec<f64> = units
                .iter()
                .map(|&(n, t, h)| h.unwrap_or(if t == Some(n) { 1.0 } else { 0.0 }))
                .collect();
            let first_errors: Vec<f64> = m
                .iter()
                .flat_map(|s| s.first_throw_errors_mm.iter().copied())
                .collect();
            let fin: Vec<f64> = m.iter().filter_map(|s| s.final_error_mm).collect();
            let throws: usize = m.iter().map(|s| s.throws).sum();
            let ci = |metric: &str, v: &[f64]| {
                if intervals {
                    let label = format!("{}/{metric}", first[k].segment);
                    iqm_ci(&[v], seed_of(&label, &[v]))
                } else {
                    [f64::NAN; 2]
                }
            };
            SegmentSummary {
                segment: first[k].segment.clone(),
                seeds: m.len(),
                throws_to_epsilon_median: median(&tte),
                throws_to_epsilon_p90: quantile(&tte, 0.9),
                throws_to_epsilon_iqm: iqm(&tte),
                throws_to_epsilon_ci95: ci("throws_to_epsilon", &tte),
                success_rate: units.iter().filter(|u| u.1.is_some()).count() as f64
                    / units.len().max(1) as f64,
                held_fraction_median: median(&held),
                first_throw_error_mm_median: median(&first_errors),
                final_error_mm_median: median(&fin),
                final_error_mm_p90: quantile(&fin, 0.9),
                final_error_mm_iqm: iqm(&fin),
                final_error_mm_ci95: ci("final_error_mm", &fin),
                violations: m.iter().map(|s| s.violations).sum(),
                saturated_ticks_per_throw: m.iter().map(|s| s.saturated_ticks).sum::<u64>() as f64
                    / throws.max(1) as f64,
                failed_throws: m.iter().map(|s| s.failed_throws).sum(),
                update_micros_median: median(
                    &m.iter().map(|s| s.median_update_micros).collect::<Vec<_>>(),
                ),
                budgets: budget_summaries(&m, &tte, &ci),
                throws_to_epsilon_per_seed: units
                    .iter()
                    .zip(&tte)
                    .map(|(&(length, _, _), &throws)| Reach { throws, length })
                    .collect(),
                final_error_mm_per_seed: fin,
            }
        })
        .collect()
}

fn budget_summaries(
    m: &[&SegmentMetrics],
    tte: &[f64],
    ci: &dyn Fn(&str, &[f64]) -> [f64; 2],
) -> Vec<BudgetSummary> {
    let Some(first) = m.first() else {
        return Vec::new();
    };
    first
        .error_at_budget_mm
        .iter()
        .enumerate()
        .map(|(j, &(budget, _))| {
            let errors: Vec<f64> = m
                .iter()
                .filter_map(|s| s.error_at_budget_mm.get(j).and_then(|e| e.1))
                .collect();
            BudgetSummary {
                budget,
                error_mm_median: median(&errors),
                error_mm_iqm: iqm(&errors),
                error_mm_ci95: ci(&format!("error_at_{budget}_mm"), &errors),
                reached_share: tte.iter().filter(|&&t| t <= budget as f64).count() as f64
                    / tte.len().max(1) as f64,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0, 3.0, 4.0]), 2.5);
        assert!((quantile(&[0.0, 10.0], 0.9) - 9.0).abs() < 1e-12);
        assert!(median(&[]).is_nan());
    }
}
