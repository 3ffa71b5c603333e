//! The user's learner runs through the tuner and the leaderboard beside the built-ins.

use byo_learner::{NELDER_MEAD, NelderMeadSettings, demo, registry};
use throwlab_agents::learners::LearnerClass;
use throwlab_agents::learners::registry::RegistryError;
use throwlab_eval::tuned::parse_settings_file_in;

#[test]
fn the_custom_learner_is_tuned_and_ranked_with_its_class_and_settings() {
    let out = std::env::temp_dir().join(format!("byo-learner-test-{}", std::process::id()));
    let d = demo(&out, 4, 2).unwrap();
    let name = NELDER_MEAD.name;
    let board = &d.board;
    assert!(board.learners.iter().any(|l| l == name));
    let row = board.overall.iter().find(|r| r.learner == name).unwrap();
    assert_eq!(row.learner_class, LearnerClass::BlackBox);
    let budget = board.cell(name, "budget", "paper").unwrap();
    assert_eq!(budget.learner_class, LearnerClass::BlackBox);
    assert_eq!(budget.settings, format!("tuned: {}", d.tuned_file));
    assert_eq!(
        board.cell(name, "paper", "paper").unwrap().settings,
        "reference"
    );
    // The built-ins beside it keep theirs (cmaes is tuned on budget in the repository).
    assert_eq!(
        board.cell("cmaes", "budget", "paper").unwrap().settings,
        "tuned: eval/tuned/budget/cmaes.toml"
    );
    // The tuned file parses back through the registry, with its tuning record.
    let text = std::fs::read_to_string(&d.tuned_file).unwrap();
    let file = parse_settings_file_in(&registry(), &text, &d.tuned_file).unwrap();
    assert_eq!(file, d.tuning.chosen);
    let tuned: NelderMeadSettings = file.settings.typed().unwrap();
    assert!((0.002..=0.1).contains(&tuned.step), "{tuned:?}");
    assert_eq!(file.tuning.unwrap().seeds, [1000, 1003]);
    // JSON and Markdown carry it.
    let json = std::fs::read_to_string(out.join("leaderboard/leaderboard.json")).unwrap();
    assert!(json.contains("\"nelder-mead\""));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn its_settings_are_checked_and_its_name_is_taken_once() {
    let r = registry();
    let e = r
        .settings(NELDER_MEAD.name, serde_json::json!({"step": 3.0}))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`nelder-mead`") && e.contains("`step`"), "{e}");
    let e = r
        .settings(NELDER_MEAD.name, serde_json::json!({"stepp": 0.1}))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field"), "{e}");
    let mut again = (*r).clone();
    assert_eq!(
        again.register(NELDER_MEAD),
        Err(RegistryError::Duplicate("nelder-mead".into()))
    );
}
