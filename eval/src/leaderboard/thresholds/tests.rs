//! The unit tests of `thresholds` (kept apart so the module reads as its code).

use super::*;
use crate::leaderboard::{Cell, Leaderboard};

fn segment(name: &str, throws_to_epsilon: f64, violations: usize) -> SegmentSummary {
    SegmentSummary {
        segment: name.into(),
        seeds: 8,
        throws_to_epsilon_median: throws_to_epsilon,
        throws_to_epsilon_p90: throws_to_epsilon + 2.0,
        throws_to_epsilon_iqm: throws_to_epsilon,
        throws_to_epsilon_ci95: [throws_to_epsilon; 2],
        success_rate: 1.0,
        held_fraction_median: 0.9,
        first_throw_error_mm_median: f64::NAN,
        final_error_mm_median: f64::NAN,
        final_error_mm_p90: f64::NAN,
        final_error_mm_iqm: f64::NAN,
        final_error_mm_ci95: [f64::NAN; 2],
        violations,
        saturated_ticks_per_throw: 0.0,
        failed_throws: 0,
        update_micros_median: 1.0,
        budgets: Vec::new(),
        throws_to_epsilon_per_seed: Vec::new(),
        final_error_mm_per_seed: Vec::new(),
    }
}

/// A board with one learner `a` on paper / paper: goal-1 reaches ε in 5 throws,
/// goal-2 in 9, with 1 and 2 violations and no final error.
fn board() -> Leaderboard {
    Leaderboard {
        seeds: 8,
        learners: vec!["a".into()],
        scenarios: vec!["paper".into()],
        presets: vec!["paper".into()],
        epsilon: 0.005,
        cells: vec![Cell {
            settings: "reference".into(),
            coverage: String::new(),
            learner: "a".into(),
            learner_class: throwlab_agents::learners::LearnerClass::ModelBased,
            scenario: "paper".into(),
            preset: "paper".into(),
            rank: 1,
            score_throws_to_epsilon: 7.0,
            score_final_error_mm: 1e3,
            segments: vec![segment("goal-1", 5.0, 1), segment("goal-2", 9.0, 2)],
            training_throws: 0,
            episode_millis: 0.0,
            per_seed: Vec::new(),
        }],
        overall: Vec::new(),
        overall_statistics: Vec::new(),
        probability_of_improvement: Default::default(),
        model_worth: Vec::new(),
        costs: Vec::new(),
        external_learners: Vec::new(),
        unverified_learners: Vec::new(),
        wall_seconds: 0.0,
        threads: 1,
        curves: Vec::new(),
        first_throws: Vec::new(),
    }
}

fn parse(rows: &str) -> Thresholds {
    Thresholds::from_toml_str(&format!("[check]\n[learners.a]\n{rows}")).expect("parse")
}

#[test]
fn keys_name_metrics_once() {
    for m in Metric::ALL {
        assert_eq!(Metric::from_toml_key(m.toml_key()), Some(m));
        let bound = if m.toml_key().starts_with("min_") {
            Bound::Min
        } else {
            Bound::Max
        };
        assert_eq!(m.bound(), bound, "{m}");
    }
    assert_eq!(
        CheckScope::default().command(THRESHOLDS_FILE),
        CHECK_COMMAND
    );
}

#[test]
fn rows_parse_from_toml() {
    let t = parse(
        "min_success_rate = 0.875\nmax_violations = 0\n\
         max_throws_to_epsilon_median = 9\n[learners.a.segment.goal-2]\n\
         max_throws_to_epsilon_median = 12.5\n",
    );
    let a = &t.learners["a"];
    let row = |metric, limit| ThresholdRow { metric, limit };
    assert_eq!(
        a.rows,
        [
            row(Metric::ThrowsToEpsilonMedian, 9.0),
            row(Metric::SuccessRate, 0.875),
            row(Metric::Violations, 0.0),
        ]
    );
    assert_eq!(a.rows[1].bound(), Bound::Min);
    assert_eq!(
        a.for_segment("goal-2"),
        [
            row(Metric::ThrowsToEpsilonMedian, 12.5),
            row(Metric::SuccessRate, 0.875)
        ]
    );
    assert_eq!(a.for_segment("goal-1")[0].limit, 9.0);
    assert_eq!(t.check, CheckScope::default());
}

#[test]
fn failing_rows_name_metric_key_and_segment() {
    let t = parse(
        "max_throws_to_epsilon_median = 8\nmin_held_fraction_median = 0.5\nmax_violations = 2\n",
    );
    let f = check(&board(), &t);
    assert_eq!(f.len(), 2, "{f:?}");
    assert_eq!(f[0].metric, Some(Metric::ThrowsToEpsilonMedian));
    assert_eq!(f[0].segment.as_deref(), Some("goal-2"));
    assert_eq!((f[0].value, f[0].limit), (9.0, 8.0));
    assert!(
        f[0].message
            .contains("fails `max_throws_to_epsilon_median` on paper / paper in segment goal-2")
            && f[0].message.contains("limit ≤ 8"),
        "{}",
        f[0]
    );
    // Totals are summed over segments: 3 violations > 2.
    assert_eq!(
        (f[1].metric, f[1].segment.as_deref()),
        (Some(Metric::Violations), None)
    );
    assert_eq!(f[1].value, 3.0);
    // A missing final error fails its row.
    let f = check(&board(), &parse("max_final_error_mm_median = 100\n"));
    assert_eq!(f.len(), 2);
    assert!(f.iter().all(|x| x.value.is_infinite()));
    // A learner without a table fails without a metric.
    let f = check(&board(), &Thresholds::from_toml_str("[check]\n").unwrap());
    assert_eq!((f.len(), f[0].metric), (1, None));
}

#[test]
fn per_scenario_tables_check_their_own_cell() {
    let t = parse(
        "max_violations = 5\n[learners.a.scenario.budget]\nmax_throws_to_epsilon_median = 3\n",
    );
    assert_eq!(t.learners["a"].scenario["budget"].rows.len(), 1);
    // The board has no budget cell: that table's check fails, naming the cell.
    let f = check(&board(), &t);
    assert_eq!(f.len(), 1, "{f:?}");
    assert!(f[0].message.contains("budget / paper"), "{}", f[0]);
    let e = Thresholds::from_toml_str(
        "[check]\nscenarios = []\n[learners.a.scenario.budget]\nmax_violations = 1\n",
    )
    .unwrap_err();
    assert!(
        matches!(e, ThresholdsError::ScenarioOutsideCheck { .. }),
        "{e}"
    );
    let e = Thresholds::from_toml_str(
        "[check]\n[learners.a.scenario.budget.scenario.paper]\nmax_violations = 1\n",
    )
    .unwrap_err();
    assert!(matches!(e, ThresholdsError::NestedScenario { .. }), "{e}");
}

#[test]
fn bad_keys_are_typed_errors() {
    let e = Thresholds::from_toml_str("[check]\n[learners.a]\nmax_typo = 1\n").unwrap_err();
    assert!(
        matches!(&e, ThresholdsError::UnknownKey { table, key } if table == "learners.a" && key == "max_typo"),
        "{e:?}"
    );
    assert!(e.to_string().contains("`max_typo`") && e.to_string().contains("min_success_rate"));
    let e = Thresholds::from_toml_str("[check]\n[learners.a.segment.goal-1]\nmax_violations = 1\n")
        .unwrap_err();
    assert!(matches!(e, ThresholdsError::TotalInSegment { .. }), "{e:?}");
    let e =
        Thresholds::from_toml_str("[check]\n[learners.a]\nmin_success_rate = \"x\"\n").unwrap_err();
    assert!(
        matches!(
            e,
            ThresholdsError::WrongType {
                found: "string",
                ..
            }
        ),
        "{e:?}"
    );
    let e = Thresholds::from_toml_str("[learners.a]\n").unwrap_err();
    assert!(matches!(e, ThresholdsError::Toml(_)), "{e:?}");
    let e = Thresholds::load(Path::new("/nonexistent/thresholds.toml")).unwrap_err();
    assert!(matches!(e, ThresholdsError::Read { .. }), "{e:?}");
}
