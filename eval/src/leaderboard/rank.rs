//! Ranking (SPEC §11). Within a (scenario, preset): by the mean over segments of the
//! median throws to ε (a segment never reaching ε counts as len + 1), then by the mean
//! over segments of the median final error (a segment without one counts as 1000 mm). The
//! overall table ranks by the mean over cells of the same two scores.

use std::cmp::Ordering;

use throwlab_agents::learners::LearnerClass;

use super::{Cell, OverallRow};
use crate::metrics::SegmentSummary;
use crate::scenario::Scenario;

/// Final error, mm, that a segment without a measured final error counts as in the score.
const NO_FINAL_ERROR_MM: f64 = 1e3;

/// The scores of a cell from its segments: (mean median throws to ε, mean median final
/// error in mm).
pub fn cell_scores(segments: &[SegmentSummary]) -> (f64, f64) {
    let k = segments.len().max(1) as f64;
    let throws = segments
        .iter()
        .map(|s| s.throws_to_epsilon_median)
        .sum::<f64>()
        / k;
    let final_error = segments
        .iter()
        .map(|s| {
            if s.final_error_mm_median.is_finite() {
                s.final_error_mm_median
            } else {
                NO_FINAL_ERROR_MM
            }
        })
        .sum::<f64>()
        / k;
    (throws, final_error)
}

/// Order of two (throws to ε, final error mm) scores: fewer throws first, then the
/// smaller error.
pub fn by_score(a: (f64, f64), b: (f64, f64)) -> Ordering {
    a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1))
}

/// Sorts `items` by [`by_score`] of their `score` (stable: ties keep their order) and
/// gives each its 1-based rank with `set_rank`.
fn rank_by_score<T>(
    items: &mut [T],
    score: impl Fn(&T) -> (f64, f64),
    mut set_rank: impl FnMut(&mut T, usize),
) {
    items.sort_by(|a, b| by_score(score(a), score(b)));
    for (i, item) in items.iter_mut().enumerate() {
        set_rank(item, i + 1);
    }
}

/// The cells grouped by (scenario, preset) in the order of `scenarios`, each group
/// ranked by [`by_score`] (rank 1 = best; ties keep run order).
pub fn rank_cells(scenarios: &[Scenario], cells: &[Cell]) -> Vec<Cell> {
    let mut grouped = Vec::with_capacity(cells.len());
    for scenario in scenarios {
        let mut group: Vec<Cell> = cells
            .iter()
            .filter(|c| c.scenario == scenario.kind.name() && c.preset == scenario.preset.name())
            .cloned()
            .collect();
        rank_by_score(
            &mut group,
            |c| (c.score_throws_to_epsilon, c.score_final_error_mm),
            |c, rank| c.rank = rank,
        );
        grouped.extend(group);
    }
    grouped
}

/// The overall ranking of `learners` (of classes `classes`, same order) over their
/// ranked cells: means over cells of the cell scores, ranked by [`by_score`].
pub fn overall_rows(
    learners: &[String],
    classes: &[LearnerClass],
    cells: &[Cell],
) -> Vec<OverallRow> {
    let mut rows: Vec<OverallRow> = learners
        .iter()
        .zip(classes)
        .map(|(name, &learner_class)| {
            let mine: Vec<&Cell> = cells.iter().filter(|c| &c.learner == name).collect();
            let n = mine.len().max(1) as f64;
            let segs: Vec<&SegmentSummary> = mine.iter().flat_map(|c| c.segments.iter()).collect();
            OverallRow {
                rank: 0,
                learner: name.clone(),
                learner_class,
                throws_to_epsilon: mine.iter().map(|c| c.score_throws_to_epsilon).sum::<f64>() / n,
                success_rate: segs.iter().map(|s| s.success_rate).sum::<f64>()
                    / segs.len().max(1) as f64,
                final_error_mm: mine.iter().map(|c| c.score_final_error_mm).sum::<f64>() / n,
                violations: segs.iter().map(|s| s.violations).sum(),
                failed_throws: segs.iter().map(|s| s.failed_throws).sum(),
            }
        })
        .collect();
    rank_by_score(
        &mut rows,
        |r| (r.throws_to_epsilon, r.final_error_mm),
        |r, rank| r.rank = rank,
    );
    rows
}
