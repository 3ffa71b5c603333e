//! Tests of [`super`]: hand-built cells with known answers, then one small real run.

use throwlab_agents::learners::LearnerClass;
use throwlab_env::NoisePreset;

use super::*;
use crate::leaderboard::{LeaderboardConfig, run};
use crate::metrics::{GoalMetrics, SegmentSummary};
use crate::scenario::ScenarioKind;
use crate::stats;

/// A one-segment (`goal-1`) summary whose throws to ε per seed are `values`.
fn summary(values: &[f64]) -> SegmentSummary {
    SegmentSummary {
        segment: "goal-1".into(),
        seeds: values.len(),
        throws_to_epsilon_median: crate::metrics::median(values),
        throws_to_epsilon_p90: f64::NAN,
        throws_to_epsilon_iqm: stats::iqm(values),
        throws_to_epsilon_ci95: [f64::NAN; 2],
        success_rate: 1.0,
        held_fraction_median: 1.0,
        first_throw_error_mm_median: f64::NAN,
        final_error_mm_median: 1.0,
        final_error_mm_p90: 1.0,
        final_error_mm_iqm: 1.0,
        final_error_mm_ci95: [f64::NAN; 2],
        violations: 0,
        saturated_ticks_per_throw: 0.0,
        failed_throws: 0,
        update_micros_median: 0.0,
        budgets: Vec::new(),
        throws_to_epsilon_per_seed: values
            .iter()
            .map(|&throws| crate::metrics::Reach { throws, length: 32 })
            .collect(),
        final_error_mm_per_seed: Vec::new(),
    }
}

/// A paper / paper cell of `learner` with throws to ε `values[i]` on seed `first_seed + i`.
fn cell(learner: &str, class: LearnerClass, rank: usize, first_seed: u64, values: &[f64]) -> Cell {
    Cell {
        learner: learner.into(),
        learner_class: class,
        scenario: "paper".into(),
        preset: "paper".into(),
        rank,
        score_throws_to_epsilon: stats::iqm(values),
        score_final_error_mm: 1.0,
        segments: vec![summary(values)],
        training_throws: 0,
        settings: "reference".into(),
        coverage: String::new(),
        episode_millis: 0.0,
        per_seed: values
            .iter()
            .enumerate()
            .map(|(i, &v)| SeedThrows {
                seed: first_seed + i as u64,
                throws_to_epsilon: vec![v],
            })
            .collect(),
    }
}

const SEEDS: [u64; 8] = [0, 1, 2, 3, 4, 5, 6, 7];
const BASE: [f64; 8] = [2.0, 5.0, 3.0, 9.0, 4.0, 2.0, 7.0, 3.0];

fn paper() -> Vec<(String, String)> {
    vec![("paper".into(), "paper".into())]
}

#[test]
fn a_constant_per_seed_difference_of_3_gives_delta_3_with_interval_3_3() {
    let model_based = cell("mb", LearnerClass::ModelBased, 1, 0, &BASE);
    let plus_3: Vec<f64> = BASE.iter().map(|v| v + 3.0).collect();
    let model_free = cell("mf", LearnerClass::ModelFree, 2, 0, &plus_3);
    let d = paired_difference(
        &model_free.per_seed,
        &model_based.per_seed,
        0,
        &SEEDS,
        "t",
        true,
    )
    .expect("both cells have every seed");
    assert_eq!((d.iqm, d.ci95, d.seeds), (3.0, [3.0, 3.0], 8));
    // The other way round: −3.
    let d = paired_difference(
        &model_based.per_seed,
        &model_free.per_seed,
        0,
        &SEEDS,
        "t",
        true,
    )
    .unwrap();
    assert_eq!((d.iqm, d.ci95), (-3.0, [-3.0, -3.0]));
    // A seed one of them lacks: no pairs, no number.
    let with_99: Vec<u64> = SEEDS.iter().copied().chain([99]).collect();
    assert!(
        paired_difference(
            &model_free.per_seed,
            &model_based.per_seed,
            0,
            &with_99,
            "t",
            true
        )
        .is_none()
    );
    assert!(
        paired_difference(
            &model_free.per_seed,
            &model_based.per_seed,
            0,
            &[],
            "t",
            true
        )
        .is_none()
    );
    // Through the rows: the same numbers, beside the two IQMs.
    let rows = model_worth_rows(&paper(), &[model_based, model_free], &SEEDS, true);
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r.model_based.as_ref().unwrap().learner, "mb");
    assert_eq!(r.model_free.as_ref().unwrap().learner, "mf");
    assert_eq!(
        r.model_free.as_ref().unwrap().throws_to_epsilon_iqm,
        stats::iqm(&BASE) + 3.0
    );
    let d = r.model_free_minus_model_based.as_ref().unwrap();
    assert_eq!((d.iqm, d.ci95, d.seeds), (3.0, [3.0, 3.0], 8));
    assert!(r.black_box.is_none() && r.black_box_minus_model_based.is_none());
}

#[test]
fn differences_of_both_signs_give_an_interval_that_straddles_zero() {
    let differences = [-4.0, 3.0, -2.0, 1.0, -1.0, 2.0, -3.0, 4.0];
    let challenger: Vec<f64> = BASE.iter().zip(differences).map(|(b, d)| b + d).collect();
    let model_based = cell("mb", LearnerClass::ModelBased, 1, 0, &BASE);
    let black_box = cell("bb", LearnerClass::BlackBox, 2, 0, &challenger);
    let d = paired_difference(
        &black_box.per_seed,
        &model_based.per_seed,
        0,
        &SEEDS,
        "t",
        true,
    )
    .unwrap();
    assert_eq!(d.iqm, stats::iqm(&differences));
    assert_eq!(d.iqm, 0.0);
    assert!(d.ci95[0] < 0.0 && 0.0 < d.ci95[1], "{:?}", d.ci95);
    // The paired interval is the bootstrap of the differences, not of the two samples.
    let strata: [&[f64]; 1] = [&differences];
    assert_eq!(d.ci95, stats::iqm_ci(&strata, stats::seed_of("t", &strata)));
    // Without the statistics: the IQM stays, the interval is NaN.
    let off = paired_difference(
        &black_box.per_seed,
        &model_based.per_seed,
        0,
        &SEEDS,
        "t",
        false,
    )
    .unwrap();
    assert_eq!(off.iqm, 0.0);
    assert!(off.ci95.iter().all(|v| v.is_nan()));
}

#[test]
fn the_same_cells_give_the_same_bits() {
    let noisy: Vec<f64> = BASE.iter().rev().map(|v| v * 1.7 + 0.3).collect();
    let cells = || {
        vec![
            cell("mb", LearnerClass::ModelBased, 1, 0, &BASE),
            cell("bb", LearnerClass::BlackBox, 2, 0, &noisy),
        ]
    };
    let a = model_worth_rows(&paper(), &cells(), &SEEDS, true);
    let b = model_worth_rows(&paper(), &cells(), &SEEDS, true);
    let bits = |rows: &[ModelWorthRow]| {
        let d = rows[0].black_box_minus_model_based.as_ref().unwrap();
        [d.iqm.to_bits(), d.ci95[0].to_bits(), d.ci95[1].to_bits()]
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
    let [lo, hi] = a[0].black_box_minus_model_based.as_ref().unwrap().ci95;
    assert!(lo < hi, "{lo} {hi}");
}

#[test]
fn the_best_of_a_class_is_the_lowest_iqm_among_cells_with_every_seed() {
    let worse: Vec<f64> = BASE.iter().map(|v| v + 1.0).collect();
    let better: Vec<f64> = BASE.iter().map(|v| v - 1.0).collect();
    let cells = vec![
        // Rank 1 on the cell score but a worse IQM on the segment than `mb-2`.
        cell("mb-1", LearnerClass::ModelBased, 1, 0, &worse),
        cell("mb-2", LearnerClass::ModelBased, 2, 0, &BASE),
        // Best IQM, but on other seeds (an external learner): cannot be paired.
        cell("py-mb", LearnerClass::ModelBased, 3, 10_000, &better),
        // Same IQM as `mb-2`, worse rank: the tie goes to `mb-2`.
        cell("mb-3", LearnerClass::ModelBased, 4, 0, &BASE),
        cell("rl", LearnerClass::Rl, 5, 0, &better),
        cell("bb", LearnerClass::BlackBox, 6, 0, &worse),
    ];
    let group: Vec<&Cell> = cells.iter().collect();
    let best = |class| best_of_class(&group, class, 0, &SEEDS).map(|c| c.learner.as_str());
    assert_eq!(best(LearnerClass::ModelBased), Some("mb-2"));
    assert_eq!(best(LearnerClass::BlackBox), Some("bb"));
    assert_eq!(best(LearnerClass::ModelFree), None);
    let rows = model_worth_rows(&paper(), &cells, &SEEDS, true);
    let r = &rows[0];
    let d = r.black_box_minus_model_based.as_ref().unwrap();
    assert_eq!((d.iqm, d.ci95), (1.0, [1.0, 1.0]));
    // No model-free learner: no number, and the text says so.
    assert!(r.model_free.is_none() && r.model_free_minus_model_based.is_none());
    assert_eq!(
        r.summary(LearnerClass::ModelFree),
        "no `model-free` learner on the run's seeds"
    );
    assert_eq!(
        r.summary(LearnerClass::BlackBox),
        "`bb` − `mb-2`: Δ = +1.0 [+1.0, +1.0] throws to ε over 8 seeds"
    );
    // Neither class to compare against: both missing, no panic.
    let lonely = model_worth_rows(&paper(), &cells[4..5], &SEEDS, true);
    assert!(lonely[0].model_based.is_none());
    assert_eq!(
        lonely[0].summary(LearnerClass::BlackBox),
        "no `black-box` or `model-based` learner on the run's seeds"
    );
    // A (scenario, preset) without cells gives no rows.
    assert!(
        model_worth_rows(&[("juggle".into(), "paper".into())], &cells, &SEEDS, true).is_empty()
    );
}

#[test]
fn a_seeds_throws_to_epsilon_counts_unreached_as_length_plus_1_and_averages_goals() {
    let metrics = |throws_to_epsilon: Option<usize>, goals: Vec<GoalMetrics>| SegmentMetrics {
        segment: "s".into(),
        throws: 14,
        throws_to_epsilon,
        held_fraction: None,
        final_error_mm: None,
        violations: 0,
        saturated_ticks: 0,
        failed_throws: 0,
        median_update_micros: 0.0,
        error_at_budget_mm: Vec::new(),
        goals,
        first_throw_errors_mm: Vec::new(),
    };
    assert_eq!(
        segment_throws_to_epsilon(&metrics(Some(4), Vec::new())),
        4.0
    );
    assert_eq!(segment_throws_to_epsilon(&metrics(None, Vec::new())), 15.0);
    let goal = |throws, reached| GoalMetrics {
        goal: [0.0, 0.0],
        throws,
        throws_to_epsilon: reached,
        held_fraction: None,
    };
    // Goals: 3 and unreached in 7 (8): mean 5.5.
    let two = metrics(Some(1), vec![goal(7, Some(3)), goal(7, None)]);
    assert_eq!(segment_throws_to_epsilon(&two), 5.5);
}

#[test]
fn a_run_reports_the_section_in_markdown_and_json() {
    let board = run(&LeaderboardConfig {
        learners: vec!["model-inverse".into(), "newton-ilc".into(), "spsa".into()],
        scenarios: vec![ScenarioKind::Paper],
        presets: vec![NoisePreset::Paper],
        seeds: 2,
        ..LeaderboardConfig::default()
    })
    .expect("run");
    assert_eq!(board.model_worth.len(), 2); // goal-1, goal-2
    let row = board.model_worth_row("paper", "paper", "goal-2").unwrap();
    assert_eq!(row.model_based.as_ref().unwrap().learner, "newton-ilc");
    assert_eq!(row.black_box.as_ref().unwrap().learner, "spsa");
    let d = row.black_box_minus_model_based.as_ref().unwrap();
    assert_eq!(d.seeds, 2);
    assert!(d.ci95[0] <= d.iqm && d.iqm <= d.ci95[1], "{d:?}");
    assert!(row.model_free_minus_model_based.is_none());
    let md = board.to_markdown();
    assert!(md.contains("## What the model is worth"), "{md}");
    assert!(
        md.contains("| paper / paper | goal-2 | `newton-ilc` ("),
        "{md}"
    );
    assert!(md.contains("– (no model-free learner)"), "{md}");
    let json = serde_json::to_value(&board).unwrap();
    let rows = json["model_worth"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert!(rows[1]["model_free_minus_model_based"].is_null());
    assert_eq!(rows[1]["black_box"]["learner"], "spsa");
    assert_eq!(json["cells"][0]["learner_class"], "model-based");
    let back: Leaderboard = serde_json::from_str(&json.to_string()).unwrap();
    assert_eq!(back.model_worth, board.model_worth);
}
