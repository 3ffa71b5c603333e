//! The CI leaderboard (SPEC §11): the run of [`CHECK_COMMAND`] (8 seeds of every learner
//! on the paper, budget and generalize scenarios, paper preset, checked against [`THRESHOLDS_FILE`]), so that
//! `cargo test` fails when a learner regresses past its row.

use std::path::Path;

use throwlab::env::NoisePreset;
use throwlab::eval::leaderboard::{
    self, CHECK_COMMAND, LeaderboardConfig, THRESHOLDS_FILE, Thresholds,
};
use throwlab::eval::scenario::ScenarioKind;

#[test]
fn short_leaderboard_meets_thresholds() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(THRESHOLDS_FILE);
    let thresholds = Thresholds::load(&path).expect("thresholds file");
    let scenarios: Vec<ScenarioKind> = thresholds
        .check
        .all_scenarios()
        .iter()
        .map(|s| s.parse().expect("scenario"))
        .collect();
    let preset: NoisePreset = thresholds.check.preset.parse().expect("preset");
    let config = LeaderboardConfig {
        scenarios,
        presets: vec![preset],
        seeds: thresholds.check.seeds,
        ..LeaderboardConfig::default()
    };
    let board = leaderboard::run(&config).expect("leaderboard run");
    for name in &board.learners {
        assert!(
            thresholds.learners.contains_key(name),
            "no thresholds row for `{name}`"
        );
    }
    let failures = leaderboard::check(&board, &thresholds);
    assert!(
        failures.is_empty(),
        "leaderboard thresholds failed (reproduce with `{CHECK_COMMAND}`):\n{}\n\n{}",
        failures
            .iter()
            .map(|f| f.to_string())
            .collect::<Vec<_>>()
            .join("\n"),
        board
            .scenarios
            .iter()
            .map(|s| board.markdown_cell_table(s, preset.name()))
            .collect::<String>()
    );
}

#[test]
fn the_check_command_is_the_files_scope() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(THRESHOLDS_FILE);
    let thresholds = Thresholds::load(&path).expect("thresholds file");
    assert_eq!(thresholds.check.command(THRESHOLDS_FILE), CHECK_COMMAND);
    let text = std::fs::read_to_string(&path).expect("thresholds file");
    assert!(
        text.contains(CHECK_COMMAND),
        "the comment of {THRESHOLDS_FILE} must show `{CHECK_COMMAND}`"
    );
}
