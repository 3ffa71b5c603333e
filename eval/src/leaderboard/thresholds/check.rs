//! The check of a finished leaderboard against [`Thresholds`]: every learner, row by
//! row, on the thresholds' scenario and on each of its per-scenario tables.

use std::fmt;

use super::{LearnerThresholds, Metric, ThresholdRow, Thresholds};
use crate::leaderboard::Leaderboard;

/// One row that a learner's metric fell past, or a learner that could not be checked.
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdFailure {
    /// Learner.
    pub learner: String,
    /// The row's metric; `None` when the learner has no table or the run lacks the
    /// thresholds' cell.
    pub metric: Option<Metric>,
    /// Segment, where the row is per segment.
    pub segment: Option<String>,
    /// Measured value (NaN without a metric).
    pub value: f64,
    /// The limit (NaN without a metric).
    pub limit: f64,
    /// Explanation.
    pub message: String,
}

impl fmt::Display for ThresholdFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Checks every learner of the run in the thresholds' (scenario, preset) cell, row by
/// row. A learner of the run without a thresholds table fails (every learner must have
/// one); tables of learners that were not run are ignored. Returns every failure, empty
/// when all pass.
pub fn check(board: &Leaderboard, thresholds: &Thresholds) -> Vec<ThresholdFailure> {
    let (sc, pr) = (&thresholds.check.scenario, &thresholds.check.preset);
    let mut out = Vec::new();
    for learner in &board.learners {
        let Some(limits) = thresholds.learners.get(learner) else {
            out.push(unchecked(
                learner,
                format!(
                    "learner `{learner}` has no table [learners.{learner}] in the thresholds file"
                ),
            ));
            continue;
        };
        check_cell(board, learner, limits, sc, pr, &mut out);
        for (scenario, scenario_limits) in &limits.scenario {
            check_cell(board, learner, scenario_limits, scenario, pr, &mut out);
        }
    }
    out
}

fn unchecked(learner: &str, message: String) -> ThresholdFailure {
    ThresholdFailure {
        learner: learner.into(),
        metric: None,
        segment: None,
        value: f64::NAN,
        limit: f64::NAN,
        message,
    }
}

/// Checks `limits` on the cell of `learner` on `sc` / `pr`, pushing the failures.
fn check_cell(
    board: &Leaderboard,
    learner: &str,
    limits: &LearnerThresholds,
    sc: &str,
    pr: &str,
    out: &mut Vec<ThresholdFailure>,
) {
    let Some(cell) = board.cell(learner, sc, pr) else {
        out.push(unchecked(
            learner,
            format!("the thresholds are for {sc} / {pr}, which this run did not include"),
        ));
        return;
    };
    let mut fail = |row: &ThresholdRow, segment: Option<&str>, value: f64| {
        if row.admits(value) {
            return;
        }
        let at = segment
            .map(|s| format!(" in segment {s}"))
            .unwrap_or_default();
        out.push(ThresholdFailure {
            learner: learner.to_owned(),
            metric: Some(row.metric),
            segment: segment.map(Into::into),
            value,
            limit: row.limit,
            message: format!(
                "learner `{learner}` fails `{}` on {sc} / {pr}{at}: measured {value:.3}, limit {} {}",
                row.metric,
                row.bound().relation(),
                row.limit
            ),
        });
    };
    for g in &cell.segments {
        for row in limits.for_segment(&g.segment) {
            fail(&row, Some(&g.segment), row.metric.of_segment(g));
        }
    }
    for row in limits.totals() {
        let total = cell.segments.iter().map(|g| row.metric.of_segment(g)).sum();
        fail(row, None, total);
    }
}
