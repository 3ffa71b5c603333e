//! Statistics over all cells, rliable's way (SPEC §11; the estimators are in
//! [`crate::stats`]): per learner, over every (scenario, preset, segment) cell, the
//! share of censored segments, throws to ε normalised per cell (IQM and mean with their
//! stratified-bootstrap 95 % intervals), the mean rank over cells and the IQM of the final
//! error; the probability of improvement between the top learners; the performance
//! profile.
//!
//! Aggregation over cells: the scores form rliable's runs × tasks matrix with one task per
//! (scenario, preset, segment) and one run per seed (per (seed, goal) in a segment that
//! holds several goals); the bootstrap resamples runs within each task.
//!
//! * **Throws to ε are normalised per task before they are pooled** (rliable normalises
//!   every task's scores before aggregating): each run scores its throws to ε over the
//!   segment's length + 1 ([`Reach::fraction`]), in (0, 1), exactly 1 when ε was never
//!   reached. Pooled raw, a 400-throw segment and a 10-throw one would mix their units
//!   and the IQM would land on a censoring value (the board showed 8.3 [8.3, 8.3] for
//!   six learners).
//! * **Censoring shown as such**: the share of runs that never reached ε. Where most runs
//!   are censored the IQM of the fractions is 1 for every learner, so the table also gives
//!   their mean (rliable's `aggregate_mean`), which every reached run moves.
//! * **Mean rank over cells**: in each task the run's learners are ranked by the IQM of
//!   throws to ε, then of the final error (the board's rule; ties share the mean of their
//!   ranks), and a learner's ranks are averaged over its tasks. It depends on which
//!   learners the run holds; it has no interval (ranks move jointly).
//! * **Final error** keeps its unit (mm in every cell); its IQM is pooled as it is.
//!
//! Lower is better for every column.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Cell;
use crate::metrics::Reach;
use crate::stats::{
    Better, iqm_ci, mean_ci, pooled_iqm, pooled_mean, probability_of_improvement, seed_of,
};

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
    /// Share of runs (seed × segment, or × goal) that never came within ε.
    #[serde(
        default = "crate::metrics::nan",
        deserialize_with = "crate::metrics::f64_or_null"
    )]
    pub censored_share: f64,
    /// IQM over all cells and runs of throws to ε ÷ (segment length + 1), censored at 1
    /// ([`Reach::fraction`]).
    #[serde(
        default = "crate::metrics::nan",
        deserialize_with = "crate::metrics::f64_or_null"
    )]
    pub throws_fraction_iqm: f64,
    /// Its 95 % stratified-bootstrap interval [lo, hi].
    #[serde(
        default = "crate::metrics::nan2",
        deserialize_with = "crate::metrics::pair_or_null"
    )]
    pub throws_fraction_iqm_ci95: [f64; 2],
    /// Mean over all cells and runs of the same fractions.
    #[serde(
        default = "crate::metrics::nan",
        deserialize_with = "crate::metrics::f64_or_null"
    )]
    pub throws_fraction_mean: f64,
    /// Its 95 % stratified-bootstrap interval [lo, hi].
    #[serde(
        default = "crate::metrics::nan2",
        deserialize_with = "crate::metrics::pair_or_null"
    )]
    pub throws_fraction_mean_ci95: [f64; 2],
    /// Mean over the learner's tasks of its rank among the run's learners in that task
    /// (1 = best; [`mean_ranks`]).
    #[serde(
        default = "crate::metrics::nan",
        deserialize_with = "crate::metrics::f64_or_null"
    )]
    pub mean_rank: f64,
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

fn tasks_of<'a>(cells: &'a [Cell], learner: &str) -> Tasks<'a> {
    cells
        .iter()
        .filter(|c| c.learner == learner)
        .flat_map(|c| {
            c.segments.iter().map(move |s| {
                (
                    (c.scenario.as_str(), c.preset.as_str(), s.segment.as_str()),
                    s.final_error_mm_per_seed.as_slice(),
                )
            })
        })
        .collect()
}

/// Per learner of `cells` (in order of first appearance), its mean rank over its
/// (scenario, preset, segment) tasks: in each task the learners are ordered by the IQM
/// of throws to ε, then by the IQM of the final error (a missing one last), ties sharing
/// the mean of their ranks. Uses the serialised summaries only, so a board read back from
/// JSON gives the same.
pub fn mean_ranks(cells: &[Cell]) -> Vec<(String, f64)> {
    let mut learners: Vec<&str> = Vec::new();
    // Per task: (learner index, IQM of throws to ε, IQM of final error) of each learner.
    type Entry = (usize, f64, f64);
    type Task<'a> = ((&'a str, &'a str, &'a str), Vec<Entry>);
    let mut tasks: Vec<Task<'_>> = Vec::new();
    for c in cells {
        let l = match learners.iter().position(|n| *n == c.learner) {
            Some(i) => i,
            None => {
                learners.push(&c.learner);
                learners.len() - 1
            }
        };
        for s in &c.segments {
            let key = (c.scenario.as_str(), c.preset.as_str(), s.segment.as_str());
            let entry = (l, s.throws_to_epsilon_iqm, s.final_error_mm_iqm);
            match tasks.iter_mut().find(|t| t.0 == key) {
                Some(t) => t.1.push(entry),
                None => tasks.push((key, vec![entry])),
            }
        }
    }
    let last = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let mut sums = vec![(0.0, 0usize); learners.len()];
    for (_, mut entries) in tasks {
        let key = |e: &(usize, f64, f64)| (last(e.1), last(e.2));
        entries.sort_by(|a, b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        });
        let mut i = 0;
        while i < entries.len() {
            let mut j = i + 1;
            while j < entries.len() && key(&entries[j]) == key(&entries[i]) {
                j += 1;
            }
            // Ranks i + 1 ..= j share their mean.
            let rank = (i + 1 + j) as f64 / 2.0;
            for e in &entries[i..j] {
                sums[e.0].0 += rank;
                sums[e.0].1 += 1;
            }
            i = j;
        }
    }
    learners
        .iter()
        .zip(sums)
        .map(|(l, (sum, n))| ((*l).to_owned(), sum / n.max(1) as f64))
        .collect()
}

/// The statistics rows of `learners` (in that order) over `cells`; `intervals = false`
/// skips the bootstrap. Learners run in parallel; each interval has its own generator,
/// so the rows do not depend on the thread count.
pub fn statistics_rows(learners: &[String], cells: &[Cell], intervals: bool) -> Vec<StatisticsRow> {
    let ranks = mean_ranks(cells);
    learners
        .par_iter()
        .map(|name| {
            let mine: Vec<&Cell> = cells.iter().filter(|c| &c.learner == name).collect();
            let reaches: Vec<&[Reach]> = mine
                .iter()
                .flat_map(|c| {
                    c.segments
                        .iter()
                        .map(|s| s.throws_to_epsilon_per_seed.as_slice())
                })
                .collect();
            let fractions: Vec<Vec<f64>> = reaches
                .iter()
                .map(|r| r.iter().map(Reach::fraction).collect())
                .collect();
            let fractions: Vec<&[f64]> = fractions.iter().map(Vec::as_slice).collect();
            let errors: Vec<&[f64]> = tasks_of(cells, name).into_iter().map(|t| t.1).collect();
            let units = reaches.iter().map(|r| r.len()).sum::<usize>();
            let censored = reaches
                .iter()
                .flat_map(|r| r.iter())
                .filter(|r| r.censored());
            let ci = |metric: &str, strata: &[&[f64]], f: fn(&[&[f64]], u64) -> [f64; 2]| {
                if intervals {
                    f(strata, seed_of(&format!("{name}/{metric}"), strata))
                } else {
                    [f64::NAN; 2]
                }
            };
            StatisticsRow {
                learner: name.clone(),
                tasks: errors.len(),
                runs: mine
                    .iter()
                    .flat_map(|c| c.segments.iter().map(|s| s.seeds))
                    .sum(),
                final_error_mm_iqm: pooled_iqm(&errors),
                final_error_mm_ci95: ci("final_error_mm", &errors, iqm_ci),
                censored_share: if units == 0 {
                    f64::NAN
                } else {
                    censored.count() as f64 / units as f64
                },
                throws_fraction_iqm: pooled_iqm(&fractions),
                throws_fraction_iqm_ci95: ci("throws_fraction", &fractions, iqm_ci),
                throws_fraction_mean: pooled_mean(&fractions),
                throws_fraction_mean_ci95: ci("throws_fraction_mean", &fractions, mean_ci),
                mean_rank: ranks
                    .iter()
                    .find(|r| &r.0 == name)
                    .map_or(f64::NAN, |r| r.1),
            }
        })
        .collect()
}

/// The probability-of-improvement table on final error of `learners` (at most
/// [`IMPROVEMENT_LEARNERS`] of them are given by the caller).
pub fn improvement_table(learners: &[String], cells: &[Cell]) -> ImprovementTable {
    let tasks: Vec<Tasks<'_>> = learners.iter().map(|l| tasks_of(cells, l)).collect();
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

#[cfg(test)]
#[path = "statistics_tests.rs"]
mod separation_tests;
