//! Learner settings as data (issue #12): the reference settings built from data are the
//! registry's learners bit for bit; given settings change what a learner does; the
//! leaderboard applies the committed tuned settings, says so per cell, and refuses
//! evaluation seeds that include a file's tuning seeds; the `budget` scenario reports the
//! error at each budget.

use throwlab::agents::learners::settings::SpsaConfig;
use throwlab::agents::learners::{
    BuildError, LEARNER_NAMES, LearnerSettings, SettingsError, build_learner, build_learner_with,
};
use throwlab::agents::model::ModelParams;
use throwlab::env::NoisePreset;
use throwlab::eval::leaderboard::{LeaderboardConfig, LeaderboardError, run};
use throwlab::eval::metrics::{EPSILON, episode_metrics};
use throwlab::eval::record::EpisodeLog;
use throwlab::eval::runner::Runner;
use throwlab::eval::scenario::{BUDGETS, Scenario, ScenarioKind};
use throwlab::eval::tuned::{committed_tuned_files, tuned_settings};

fn bits(log: &EpisodeLog) -> Vec<[u64; 5]> {
    log.throws
        .iter()
        .map(|r| {
            [
                r.command.alpha.to_bits(),
                r.command.beta.to_bits(),
                r.command.theta_s.to_bits(),
                r.error_norm.map_or(0, f64::to_bits),
                u64::from(r.throw),
            ]
        })
        .collect()
}

fn episode(
    name: &str,
    settings: Option<&LearnerSettings>,
    kind: ScenarioKind,
    seed: u64,
) -> EpisodeLog {
    let params = ModelParams::default();
    let scenario = Scenario::new(kind, NoisePreset::Paper);
    let mut learner = build_learner_with(name, params, settings).unwrap();
    Runner::new(params)
        .run_episode(&scenario, learner.as_mut(), seed, &mut [])
        .unwrap()
}

#[test]
fn reference_settings_from_data_are_the_registry_learners_bit_for_bit() {
    let params = ModelParams::default();
    let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
    for name in LEARNER_NAMES.iter() {
        let reference = LearnerSettings::reference(name).unwrap();
        let a = episode(name, Some(&reference), ScenarioKind::Paper, 3);
        let mut learner = build_learner(name, params).unwrap();
        let b = Runner::new(params)
            .run_episode(&scenario, learner.as_mut(), 3, &mut [])
            .unwrap();
        assert_eq!(bits(&a), bits(&b), "{name}");
    }
}

#[test]
fn given_settings_change_the_learner_and_wrong_ones_are_refused() {
    let bold = throwlab::agents::learners::builtin::SPSA.settings(&SpsaConfig {
        a: 5.0,
        ..SpsaConfig::default()
    });
    let a = episode("spsa", Some(&bold), ScenarioKind::Paper, 0);
    let b = episode("spsa", None, ScenarioKind::Paper, 0);
    assert_ne!(bits(&a), bits(&b));
    let params = ModelParams::default();
    assert!(matches!(
        build_learner_with("cmaes", params, Some(&bold)),
        Err(BuildError::Settings(SettingsError::WrongLearner { .. }))
    ));
    let bad = throwlab::agents::learners::builtin::SPSA.settings(&SpsaConfig {
        max_step: -1.0,
        ..SpsaConfig::default()
    });
    let e = build_learner_with("spsa", params, Some(&bad))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("max_step"), "{e}");
    assert!(matches!(
        build_learner_with("nope", params, Some(&bold)),
        Err(BuildError::Unknown(_))
    ));
}

#[test]
fn the_leaderboard_applies_tuned_settings_and_says_so() {
    let files = committed_tuned_files();
    let &(scenario, learner, path) = files
        .iter()
        .find(|f| f.1 == "cmaes")
        .expect("cmaes is tuned on budget (eval/tuned/budget/cmaes.toml)");
    let kind: ScenarioKind = scenario.parse().unwrap();
    let config = |tuned: bool| LeaderboardConfig {
        learners: vec![learner.to_owned(), "model-inverse".into()],
        scenarios: vec![kind],
        presets: vec![NoisePreset::Paper],
        seeds: 2,
        statistics: false,
        tuned,
        ..LeaderboardConfig::default()
    };
    let board = run(&config(true)).unwrap();
    let cell = board.cell(learner, scenario, "paper").unwrap();
    assert_eq!(cell.settings, format!("tuned: {path}"));
    assert_eq!(
        board
            .cell("model-inverse", scenario, "paper")
            .unwrap()
            .settings,
        "reference"
    );
    assert!(board.to_markdown().contains(path));
    // The tuned learner is not the reference one, episode by episode and cell by cell.
    let tuned = tuned_settings(learner, scenario).unwrap().file.settings;
    let direct = episode(learner, Some(&tuned), kind, 1);
    assert_ne!(bits(&direct), bits(&episode(learner, None, kind, 1)));
    let reference = run(&config(false)).unwrap();
    let reference_cell = reference.cell(learner, scenario, "paper").unwrap();
    assert_eq!(reference_cell.settings, "reference");
    assert_ne!(reference_cell.segments, cell.segments);
    let err = run(&LeaderboardConfig {
        seeds: 1010,
        ..config(true)
    })
    .unwrap_err();
    assert!(
        matches!(err, LeaderboardError::SeedsOverlapTuning { .. }),
        "{err}"
    );
}

#[test]
fn given_settings_are_checked_against_the_run() {
    let base = LeaderboardConfig {
        learners: vec!["spsa".into()],
        scenarios: vec![ScenarioKind::Paper],
        presets: vec![NoisePreset::Paper],
        seeds: 2,
        statistics: false,
        ..LeaderboardConfig::default()
    };
    let spsa = LearnerSettings::reference("spsa").unwrap();
    let cem = LearnerSettings::reference("cem").unwrap();
    let e = run(&LeaderboardConfig {
        settings: vec![spsa.clone(), spsa.clone()],
        ..base.clone()
    })
    .unwrap_err();
    assert!(matches!(e, LeaderboardError::DuplicateSettings(_)), "{e}");
    let e = run(&LeaderboardConfig {
        settings: vec![cem],
        ..base.clone()
    })
    .unwrap_err();
    assert!(matches!(e, LeaderboardError::SettingsOutsideRun(_)), "{e}");
    let board = run(&LeaderboardConfig {
        settings: vec![spsa],
        ..base
    })
    .unwrap();
    assert_eq!(
        board.cell("spsa", "paper", "paper").unwrap().settings,
        "given"
    );
}

#[test]
fn budget_metrics_report_the_error_at_every_budget() {
    let scenario = Scenario::new(ScenarioKind::Budget, NoisePreset::Paper);
    let log = episode("newton-ilc", None, ScenarioKind::Budget, 5);
    assert_eq!(log.throws.len(), 400);
    let m = episode_metrics(&scenario, &log, EPSILON);
    let budgets: Vec<usize> = m[0].error_at_budget_mm.iter().map(|b| b.0).collect();
    assert_eq!(budgets, BUDGETS);
    // The error at B is the median of throws B-4..B (1-based).
    for &(b, e) in &m[0].error_at_budget_mm {
        let mut w: Vec<f64> = log.throws[b - 5..b]
            .iter()
            .filter_map(|r| r.error_norm)
            .collect();
        w.sort_by(f64::total_cmp);
        assert_eq!(e, Some(w[w.len() / 2] * 1e3), "B = {b}");
    }
    // Other scenarios carry no budget errors.
    let p = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
    let lp = episode("newton-ilc", None, ScenarioKind::Paper, 5);
    assert!(
        episode_metrics(&p, &lp, EPSILON)
            .iter()
            .all(|s| s.error_at_budget_mm.is_empty())
    );
}
