//! What the model is worth (SPEC §11, issue #23): per (scenario, preset) and goal
//! segment, how many more throws to ε the best learner without the model needs than the
//! best learner with it.
//!
//! * **Best of a class** ([`best_of_class`]): among the class's cells of the (scenario,
//!   preset) that have every seed of the run (0..seeds; an external learner on other
//!   seeds cannot be paired and is left out here, it stays in the tables), the one with
//!   the lowest IQM of throws to ε on that segment (the cell tables' column; a segment
//!   never reaching ε counts as its length + 1, as everywhere, [`crate::metrics`]); ties
//!   go to the better rank. `model-inverse` is model-based and can be chosen, but as the
//!   floor that never learns it does not win.
//! * **Δ** ([`paired_difference`]): per seed, the challenger's throws to ε minus the
//!   model-based learner's on the same seed (the same goals and noise: a paired
//!   difference), and over seeds their **IQM** (`scipy.stats.trim_mean(d, 0.25)`, the
//!   estimator of every other throws-to-ε number of the board, [`crate::stats`]: robust
//!   to the few seeds that never reach ε on a long segment). Δ is the IQM of the
//!   differences, not the difference of the two IQMs shown beside it. In a segment that
//!   holds several goals a seed's throws to ε is the mean over its goals, so that the
//!   seed stays the unit that is resampled.
//! * **95 % CI**: the percentile bootstrap of that IQM resampling seeds with their pairs
//!   kept, i.e. [`crate::stats::iqm_ci`] on the one stratum of per-seed differences,
//!   seeded by [`crate::stats::seed_of`] from the (scenario, preset, segment,
//!   comparison) label and the differences: the same episodes give the same bits.
//! * Two comparisons per row: **model-free − model-based** (what the model is worth
//!   against learners that see the 2-D apex) and **black-box − model-based** (against
//!   learners that see only ‖e‖). Positive Δ: the model saves throws. A class absent
//!   from the run (or without a learner on the run's seeds) leaves its best and its Δ
//!   `None` (null in JSON; the Markdown says which class is missing), never a number.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};
use throwlab_agents::learners::LearnerClass;

use super::{Cell, Leaderboard};
use crate::metrics::SegmentMetrics;
use crate::record::EpisodeLog;
use crate::stats::{iqm, iqm_ci, seed_of};

/// One seed's throws to ε per segment of a cell (mean over goals in a segment that holds
/// several; unreached: length + 1).
#[derive(Debug, Clone, PartialEq)]
pub struct SeedThrows {
    /// The seed.
    pub seed: u64,
    /// Throws to ε per segment, in the cell's segment order.
    pub throws_to_epsilon: Vec<f64>,
}

/// The [`SeedThrows`] of each episode of a cell from its logs and their segment metrics
/// (same order).
pub fn seed_throws(logs: &[&EpisodeLog], metrics: &[Vec<SegmentMetrics>]) -> Vec<SeedThrows> {
    logs.iter()
        .zip(metrics)
        .map(|(log, segments)| SeedThrows {
            seed: log.seed,
            throws_to_epsilon: segments.iter().map(segment_throws_to_epsilon).collect(),
        })
        .collect()
}

/// Throws to ε of one episode's segment: unreached counts as length + 1; a segment that
/// holds several goals gives the mean over its goals.
fn segment_throws_to_epsilon(m: &SegmentMetrics) -> f64 {
    let one = |reached: Option<usize>, throws: usize| reached.unwrap_or(throws + 1) as f64;
    if m.goals.is_empty() {
        one(m.throws_to_epsilon, m.throws)
    } else {
        m.goals
            .iter()
            .map(|g| one(g.throws_to_epsilon, g.throws))
            .sum::<f64>()
            / m.goals.len() as f64
    }
}

/// The best learner of a class on one segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassBest {
    /// Learner.
    pub learner: String,
    /// Its IQM of throws to ε on the segment (the cell table's).
    pub throws_to_epsilon_iqm: f64,
}

/// A paired difference of throws to ε over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairedDifference {
    /// IQM of the per-seed differences (challenger − model-based), throws.
    pub iqm: f64,
    /// Its 95 % paired-bootstrap interval [lo, hi] (NaN, null in JSON, with the
    /// statistics off).
    #[serde(
        default = "crate::metrics::nan2",
        deserialize_with = "crate::metrics::pair_or_null"
    )]
    pub ci95: [f64; 2],
    /// Seeds paired.
    pub seeds: usize,
}

/// What the model is worth on one (scenario, preset, segment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelWorthRow {
    /// Scenario.
    pub scenario: String,
    /// Preset.
    pub preset: String,
    /// Goal segment.
    pub segment: String,
    /// The best model-based learner (`None`: none in the run).
    pub model_based: Option<ClassBest>,
    /// The best model-free learner (`None`: none in the run).
    pub model_free: Option<ClassBest>,
    /// The best black-box learner (`None`: none in the run).
    pub black_box: Option<ClassBest>,
    /// Δ = model-free − model-based throws to ε (`None` without both).
    pub model_free_minus_model_based: Option<PairedDifference>,
    /// Δ = black-box − model-based throws to ε (`None` without both).
    pub black_box_minus_model_based: Option<PairedDifference>,
}

impl ModelWorthRow {
    /// The best of `class` in this row (`None` for a class the row does not compare, or
    /// absent from the run).
    pub fn best(&self, class: LearnerClass) -> Option<&ClassBest> {
        match class {
            LearnerClass::ModelBased => self.model_based.as_ref(),
            LearnerClass::ModelFree => self.model_free.as_ref(),
            LearnerClass::BlackBox => self.black_box.as_ref(),
            _ => None,
        }
    }

    /// One sentence for `class` (model-free or black-box) against model-based, e.g.
    /// "`secant-ilc` − `newton-ilc`: Δ = 3.0 [1.5, 4.5] throws to ε over 32 seeds", or
    /// what is missing.
    pub fn summary(&self, class: LearnerClass) -> String {
        let difference = match class {
            LearnerClass::ModelFree => self.model_free_minus_model_based.as_ref(),
            LearnerClass::BlackBox => self.black_box_minus_model_based.as_ref(),
            _ => None,
        };
        match (self.best(class), &self.model_based, difference) {
            (Some(c), Some(m), Some(d)) => format!(
                "`{}` − `{}`: Δ = {} throws to ε over {} seeds",
                c.learner,
                m.learner,
                value_and_interval(d),
                d.seeds
            ),
            _ => missing(class, self),
        }
    }
}

/// "x [lo, hi]" with one decimal, "x [–]" without an interval.
fn value_and_interval(d: &PairedDifference) -> String {
    if d.ci95.iter().all(|v| v.is_finite()) {
        format!("{:+.1} [{:+.1}, {:+.1}]", d.iqm, d.ci95[0], d.ci95[1])
    } else {
        format!("{:+.1} [–]", d.iqm)
    }
}

/// What a row lacks for the comparison of `class` against model-based.
fn missing(class: LearnerClass, row: &ModelWorthRow) -> String {
    let absent: Vec<String> = [class, LearnerClass::ModelBased]
        .into_iter()
        .filter(|c| row.best(*c).is_none())
        .map(|c| format!("`{c}`"))
        .collect();
    if absent.is_empty() {
        format!("{class} − model-based: not compared")
    } else {
        format!("no {} learner on the run's seeds", absent.join(" or "))
    }
}

/// The best learner of `class` on segment `k` of the ranked `group` (one (scenario,
/// preset)), among the cells that have every seed of `seeds`: the lowest IQM of throws
/// to ε, ties to the better rank.
pub fn best_of_class<'a>(
    group: &[&'a Cell],
    class: LearnerClass,
    k: usize,
    seeds: &[u64],
) -> Option<&'a Cell> {
    let mut best: Option<(&Cell, f64)> = None;
    for &c in group {
        let Some(segment) = c.segments.get(k) else {
            continue;
        };
        let covers = seeds
            .iter()
            .all(|s| c.per_seed.iter().any(|p| p.seed == *s));
        if c.learner_class != class || !covers || segment.throws_to_epsilon_iqm.is_nan() {
            continue;
        }
        let score = segment.throws_to_epsilon_iqm;
        if best.is_none_or(|(b, v)| score < v || (score == v && c.rank < b.rank)) {
            best = Some((c, score));
        }
    }
    best.map(|(c, _)| c)
}

/// The paired difference `challenger − baseline` of throws to ε on segment `k` over
/// `seeds` (each must be in both cells' [`SeedThrows`]; `None` otherwise or without
/// seeds): the IQM of the per-seed differences and, with `intervals`, its 95 %
/// bootstrap interval resampling the seeds (pairs kept), seeded from `label` and the
/// differences.
pub fn paired_difference(
    challenger: &[SeedThrows],
    baseline: &[SeedThrows],
    k: usize,
    seeds: &[u64],
    label: &str,
    intervals: bool,
) -> Option<PairedDifference> {
    let value = |cell: &[SeedThrows], seed: u64| {
        cell.iter()
            .find(|p| p.seed == seed)?
            .throws_to_epsilon
            .get(k)
            .copied()
    };
    let differences: Vec<f64> = seeds
        .iter()
        .map(|&s| Some(value(challenger, s)? - value(baseline, s)?))
        .collect::<Option<_>>()?;
    if differences.is_empty() {
        return None;
    }
    let strata: [&[f64]; 1] = [&differences];
    let ci95 = if intervals {
        iqm_ci(&strata, seed_of(label, &strata))
    } else {
        [f64::NAN; 2]
    };
    Some(PairedDifference {
        iqm: iqm(&differences),
        ci95,
        seeds: differences.len(),
    })
}

/// The rows of every (scenario, preset) of `groups` (in that order) and each of its
/// segments, from the ranked `cells`, pairing over `seeds` (the run's seeds).
pub fn model_worth_rows(
    groups: &[(String, String)],
    cells: &[Cell],
    seeds: &[u64],
    intervals: bool,
) -> Vec<ModelWorthRow> {
    let mut rows = Vec::new();
    for (scenario, preset) in groups {
        let group: Vec<&Cell> = cells
            .iter()
            .filter(|c| &c.scenario == scenario && &c.preset == preset)
            .collect();
        let Some(first) = group.first() else {
            continue;
        };
        for (k, segment) in first.segments.iter().enumerate() {
            let best = |class| best_of_class(&group, class, k, seeds);
            let (based, free, black) = (
                best(LearnerClass::ModelBased),
                best(LearnerClass::ModelFree),
                best(LearnerClass::BlackBox),
            );
            let against_model = |challenger: Option<&Cell>, what: &str| {
                let (c, m) = (challenger?, based?);
                let label = format!("model-worth/{scenario}/{preset}/{}/{what}", segment.segment);
                paired_difference(&c.per_seed, &m.per_seed, k, seeds, &label, intervals)
            };
            let named = |c: Option<&Cell>| {
                c.map(|c| ClassBest {
                    learner: c.learner.clone(),
                    throws_to_epsilon_iqm: c.segments[k].throws_to_epsilon_iqm,
                })
            };
            rows.push(ModelWorthRow {
                scenario: scenario.clone(),
                preset: preset.clone(),
                segment: segment.segment.clone(),
                model_free_minus_model_based: against_model(free, "model-free"),
                black_box_minus_model_based: against_model(black, "black-box"),
                model_based: named(based),
                model_free: named(free),
                black_box: named(black),
            });
        }
    }
    rows
}

impl Leaderboard {
    /// What the model is worth on one (scenario, preset, segment), e.g.
    /// `board.model_worth_row("paper", "paper", "goal-2")` (the row the README quotes with
    /// [`ModelWorthRow::summary`]).
    pub fn model_worth_row(
        &self,
        scenario: &str,
        preset: &str,
        segment: &str,
    ) -> Option<&ModelWorthRow> {
        self.model_worth
            .iter()
            .find(|r| r.scenario == scenario && r.preset == preset && r.segment == segment)
    }

    /// The Markdown section "What the model is worth": one row per (scenario, preset,
    /// segment) with the best model-based, model-free and black-box learners, their
    /// IQMs of throws to ε and both Δ with their 95 % paired-bootstrap intervals.
    pub fn markdown_model_worth(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "## What the model is worth\n\n\
             Per (scenario, preset) and goal segment: the best learner of each class (lowest \
             IQM of throws to ε on the segment, among the learners with every seed \
             0..{seeds}), and Δ = its throws to ε minus those of the best `model-based` \
             learner, as the IQM over seeds of the per-seed paired differences (same seed: \
             same goals and noise; a segment never reaching ε counts as its length + 1, a \
             segment of several goals as the mean over its goals) with a 95 % paired \
             bootstrap interval ({} resamples of the seeds, pairs kept, seeded: \
             deterministic). Δ > 0: the model saves that many throws. `model-free` learners \
             see the measured apex, `black-box` ones only ‖e‖ (SPEC §10). Δ is the IQM of \
             the differences, not the difference of the two IQMs beside it.\n",
            crate::stats::BOOTSTRAP_RESAMPLES,
            seeds = self.seeds
        );
        let _ = writeln!(
            s,
            "| scenario / preset | segment | best model-based (IQM) | best model-free (IQM) | Δ model-free − model-based [95 % CI] | best black-box (IQM) | Δ black-box − model-based [95 % CI] | seeds |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---:|");
        let best = |b: &Option<ClassBest>, class: LearnerClass| match b {
            Some(b) => format!(
                "{} ({:.1})",
                self.shown(&b.learner),
                b.throws_to_epsilon_iqm
            ),
            None => format!("– (no {class} learner)"),
        };
        let delta = |d: &Option<PairedDifference>| match d {
            Some(d) => value_and_interval(d),
            None => "–".into(),
        };
        for r in &self.model_worth {
            let seeds = r
                .model_free_minus_model_based
                .as_ref()
                .or(r.black_box_minus_model_based.as_ref())
                .map_or(0, |d| d.seeds);
            let _ = writeln!(
                s,
                "| {} / {} | {} | {} | {} | {} | {} | {} | {} |",
                r.scenario,
                r.preset,
                r.segment,
                best(&r.model_based, LearnerClass::ModelBased),
                best(&r.model_free, LearnerClass::ModelFree),
                delta(&r.model_free_minus_model_based),
                best(&r.black_box, LearnerClass::BlackBox),
                delta(&r.black_box_minus_model_based),
                seeds
            );
        }
        s
    }
}

#[cfg(test)]
#[path = "model_worth_tests.rs"]
mod tests;
