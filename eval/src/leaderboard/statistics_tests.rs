//! Tests of [`super`]'s aggregate over cells of different lengths (issue 27): learners
//! whose cells differ must differ in it, and censoring must show as such.

use throwlab_agents::learners::LearnerClass;

use super::{mean_ranks, statistics_rows};
use crate::leaderboard::Cell;
use crate::metrics::{Reach, SegmentSummary};
use crate::stats::{iqm, pooled_iqm};

/// A one-segment summary of `length` throws whose throws to ε per seed are `throws`
/// (`length + 1`: never reached), final error `error` mm on every seed.
fn summary(length: usize, throws: &[f64], error: f64) -> SegmentSummary {
    let reached = throws.iter().filter(|&&t| t <= length as f64).count();
    SegmentSummary {
        segment: "goal".into(),
        seeds: throws.len(),
        throws_to_epsilon_median: crate::metrics::median(throws),
        throws_to_epsilon_p90: 0.0,
        throws_to_epsilon_iqm: iqm(throws),
        throws_to_epsilon_ci95: [f64::NAN; 2],
        success_rate: reached as f64 / throws.len() as f64,
        held_fraction_median: 0.0,
        first_throw_error_mm_median: f64::NAN,
        final_error_mm_median: error,
        final_error_mm_p90: error,
        final_error_mm_iqm: error,
        final_error_mm_ci95: [f64::NAN; 2],
        violations: 0,
        saturated_ticks_per_throw: 0.0,
        failed_throws: 0,
        update_micros_median: 0.0,
        budgets: Vec::new(),
        throws_to_epsilon_per_seed: throws
            .iter()
            .map(|&t| Reach { throws: t, length })
            .collect(),
        final_error_mm_per_seed: vec![error; throws.len()],
    }
}

fn cell(learner: &str, scenario: &str, segment: SegmentSummary) -> Cell {
    Cell {
        learner: learner.into(),
        learner_class: LearnerClass::BlackBox,
        scenario: scenario.into(),
        preset: "paper".into(),
        rank: 1,
        score_throws_to_epsilon: segment.throws_to_epsilon_median,
        score_final_error_mm: segment.final_error_mm_median,
        segments: vec![segment],
        training_throws: 0,
        settings: "reference".into(),
        coverage: String::new(),
        episode_millis: 0.0,
        per_seed: Vec::new(),
    }
}

/// The board's case: two black-box learners never reach ε in three 32-throw cells and
/// differ only in a 400-throw one (as spsa and cmaes on `budget`).
fn censored_board() -> Vec<Cell> {
    let never = [33.0; 8];
    let mut cells = Vec::new();
    for (learner, budget, error) in [("a", 150.0, 40.0), ("b", 300.0, 40.0)] {
        for sc in ["paper", "juggle", "storage"] {
            cells.push(cell(learner, sc, summary(32, &never, error)));
        }
        let long = [
            budget,
            budget + 10.0,
            budget - 10.0,
            401.0,
            budget,
            budget,
            budget,
            401.0,
        ];
        cells.push(cell(learner, "budget", summary(400, &long, error)));
    }
    cells
}

#[test]
fn learners_that_differ_in_a_cell_differ_in_the_aggregate() {
    let cells = censored_board();
    let names = vec!["a".to_owned(), "b".to_owned()];
    // The old aggregate, throws pooled raw: both land on the short cells' censoring value.
    let raw = |l: &str| {
        let v: Vec<&[f64]> = cells
            .iter()
            .filter(|c| c.learner == l)
            .map(|c| c.segments[0].final_error_mm_per_seed.as_slice())
            .collect();
        let t: Vec<Vec<f64>> = cells
            .iter()
            .filter(|c| c.learner == l)
            .map(|c| {
                c.segments[0]
                    .throws_to_epsilon_per_seed
                    .iter()
                    .map(|r| r.throws)
                    .collect()
            })
            .collect();
        let t: Vec<&[f64]> = t.iter().map(Vec::as_slice).collect();
        (pooled_iqm(&t), pooled_iqm(&v))
    };
    assert_eq!(raw("a"), raw("b"), "the raw pooled IQM ties them (the bug)");
    let rows = statistics_rows(&names, &cells, true);
    let (a, b) = (&rows[0], &rows[1]);
    // Censoring as such: 26 of 32 runs never reached ε, for both.
    assert_eq!(a.censored_share, 26.0 / 32.0);
    assert_eq!(a.censored_share, b.censored_share);
    // The IQM of the normalised scores is the censoring value 1 for both; the mean and
    // the mean rank tell them apart, in the right order.
    assert_eq!(a.throws_fraction_iqm, 1.0);
    assert_eq!(b.throws_fraction_iqm, 1.0);
    assert!(
        a.throws_fraction_mean < b.throws_fraction_mean,
        "{a:?} {b:?}"
    );
    assert!(a.mean_rank < b.mean_rank, "{a:?} {b:?}");
    // Tied in three cells (rank 1.5 each), 1 and 2 in the fourth.
    assert_eq!(a.mean_rank, (1.5 * 3.0 + 1.0) / 4.0);
    assert_eq!(b.mean_rank, (1.5 * 3.0 + 2.0) / 4.0);
    let [lo, hi] = a.throws_fraction_mean_ci95;
    assert!(lo <= a.throws_fraction_mean && a.throws_fraction_mean <= hi);
}

#[test]
fn normalised_scores_are_on_one_scale_whatever_the_length() {
    // Reaching ε at the same share of a short and a long segment scores the same.
    let short = Reach {
        throws: 8.0,
        length: 31,
    };
    let long = Reach {
        throws: 100.0,
        length: 399,
    };
    assert_eq!(short.fraction(), long.fraction());
    assert!(!short.censored());
    let never = Reach {
        throws: 33.0,
        length: 32,
    };
    assert!(never.censored() && never.fraction() == 1.0);
    let last = Reach {
        throws: 32.0,
        length: 32,
    };
    assert!(!last.censored() && last.fraction() < 1.0);
}

#[test]
fn mean_ranks_break_ties_by_final_error_and_share_exact_ties() {
    let never = [33.0; 4];
    let cells = vec![
        cell("a", "paper", summary(32, &never, 10.0)),
        cell("b", "paper", summary(32, &never, 20.0)),
        cell("c", "paper", summary(32, &never, 20.0)),
        cell("d", "paper", summary(32, &[5.0; 4], 90.0)),
    ];
    let ranks = mean_ranks(&cells);
    let r = |l: &str| ranks.iter().find(|x| x.0 == l).unwrap().1;
    assert_eq!((r("d"), r("a"), r("b"), r("c")), (1.0, 2.0, 3.5, 3.5));
    // Off the serialised summaries only: a board read back from JSON ranks the same.
    let back: Vec<Cell> = serde_json::from_str(&serde_json::to_string(&cells).unwrap()).unwrap();
    assert_eq!(mean_ranks(&back), ranks);
}
