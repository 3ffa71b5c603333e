//! The Markdown of the statistics over all cells ([`super::statistics`]): the table over
//! all cells, the probability of improvement and the performance profile.

use std::fmt::Write as _;

use super::Leaderboard;
use super::report::{PROFILE_STEM, PROFILE_TAUS_MM, f1, iqm_ci};

/// A share as a percentage with one decimal ("–" when missing).
pub(super) fn percent(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1} %", v * 100.0)
    } else {
        "–".into()
    }
}

/// "value [lo, hi]" with three decimals ("–" for what is missing): fractions of a segment,
/// where learners that are censored in most cells differ in the third.
pub(super) fn fraction_ci(v: f64, ci: [f64; 2]) -> String {
    let f2 = |x: f64| {
        if x.is_finite() {
            format!("{x:.3}")
        } else {
            "–".into()
        }
    };
    if ci.iter().all(|x| x.is_finite()) {
        format!("{} [{}, {}]", f2(v), f2(ci[0]), f2(ci[1]))
    } else {
        format!("{} [–]", f2(v))
    }
}

impl Leaderboard {
    /// The tables over all cells (rliable) and of the probability of improvement, with
    /// the performance profile.
    pub(super) fn markdown_statistics(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "## Over all cells (rliable)\n\n\
             Over every (scenario, preset, segment) cell and seed (per goal where a segment \
             holds several), rliable's way: each cell's scores are normalised before they \
             are pooled. *Throws to ε* is each run's throws to ε ÷ (segment length + 1), so \
             0.030 is the first throw of a 32-throw segment and exactly 1 means ε was never \
             reached (censored); *censored* is the share of such runs. Where most runs are \
             censored the IQM is 1.000 for every learner, so the mean (rliable's \
             `aggregate_mean`) is given too. *Mean rank*: in every cell the learners are \
             ranked by the IQM of throws to ε, then of the final error (ties share their \
             mean rank), averaged over the learner's cells (it depends on the learners of \
             the run). Final error keeps its unit, mm. Intervals: 95 % percentile \
             stratified bootstrap ({} resamples of the seeds within each cell, seeded: \
             deterministic). Lower is better in every column; the cell tables below give \
             the same per segment over its seeds.\n",
            crate::stats::BOOTSTRAP_RESAMPLES
        );
        let _ = writeln!(
            s,
            "| learner | cells | scores | censored | throws to ε ÷ (length + 1), IQM [95 % CI] | throws to ε ÷ (length + 1), mean [95 % CI] | mean rank | final error mm, IQM [95 % CI] |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---|---|---:|---|");
        for r in &self.overall_statistics {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                self.shown(&r.learner),
                r.tasks,
                r.runs,
                percent(r.censored_share),
                fraction_ci(r.throws_fraction_iqm, r.throws_fraction_iqm_ci95),
                fraction_ci(r.throws_fraction_mean, r.throws_fraction_mean_ci95),
                f1(r.mean_rank),
                iqm_ci(r.final_error_mm_iqm, r.final_error_mm_ci95),
            );
        }
        let t = &self.probability_of_improvement;
        if !t.learners.is_empty() {
            let _ = writeln!(
                s,
                "\n### Probability of improvement (final error)\n\n\
                 P(row has a smaller final error than column) on a random seed, averaged \
                 over the cells both have (rliable's `probability_of_improvement` on the \
                 negated errors; ties count ½), for the top {} learners of the overall \
                 ranking.\n",
                t.learners.len()
            );
            let _ = writeln!(
                s,
                "| P(row < column) | {} |",
                t.learners
                    .iter()
                    .map(|l| self.shown(l))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
            let _ = writeln!(s, "|---|{}", "---:|".repeat(t.learners.len()));
            for (l, row) in t.learners.iter().zip(&t.probability) {
                let cells: Vec<String> = row.iter().map(|p| format!("{p:.2}")).collect();
                let _ = writeln!(s, "| {} | {} |", self.shown(l), cells.join(" | "));
            }
        }
        let _ = writeln!(
            s,
            "\n### Performance profile\n\n\
             Share of episode segments (all cells and seeds) whose final error is ≤ τ, τ \
             from {} to {} mm on a log axis; a segment without a final error never counts.\
             \n\n![performance profile](figures/{PROFILE_STEM}.svg)\n",
            PROFILE_TAUS_MM.0, PROFILE_TAUS_MM.1
        );
    }
}
