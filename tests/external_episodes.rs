//! External episodes (`throwlab leaderboard --external`, issue #11): a line that is not a
//! rankable episode is a typed error naming the line and the field, never a panic and
//! never a ranked row. A proptest mutates real episode logs at random; the regression
//! tests guard each reported defect. `THROWLAB_FUZZ_CASES` sets the number of proptest
//! cases (default 64). External learners are classed (SPEC §10, issue #23) by their
//! `learner_class` field or their name, else refused with a typed error.

use proptest::prelude::*;
use serde_json::Value;
use throwlab::agents::learners::{LearnerClass, build_learner};
use throwlab::agents::model::ModelParams;
use throwlab::env::NoisePreset;
use throwlab::eval::leaderboard::classes::external_classes;
use throwlab::eval::leaderboard::{
    LeaderboardConfig, LeaderboardError, MAX_SEEDS, parse_external_episodes, run,
};
use throwlab::eval::runner::Runner;
use throwlab::eval::scenario::{Scenario, ScenarioKind};

/// One real episode of `model-inverse` on paper / paper (seed 0 or 1), renamed, as a JSON
/// value; run once per test binary.
fn episode(seed: u64) -> Value {
    static EPISODES: std::sync::OnceLock<[Value; 2]> = std::sync::OnceLock::new();
    EPISODES.get_or_init(|| [run_episode(0), run_episode(1)])[seed as usize].clone()
}

fn run_episode(seed: u64) -> Value {
    let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
    let mut learner = build_learner("model-inverse", ModelParams::default()).unwrap();
    let mut log = Runner::new(ModelParams::default())
        .run_episode(&scenario, learner.as_mut(), seed, &mut [])
        .unwrap();
    log.learner = "ext-model-inverse".into();
    serde_json::to_value(&log).unwrap()
}

/// Two episodes as JSON lines, the second changed by `edit`.
fn lines_with(edit: impl FnOnce(&mut Value)) -> String {
    let first = episode(0);
    let mut second = episode(1);
    edit(&mut second);
    format!("{first}\n\n{second}\n")
}

/// The error of parsing `text`: must be `ExternalInvalid` on line 3 naming `field`.
fn invalid_on_line_3(text: &str, field: &str) -> String {
    let e = parse_external_episodes(text, "ext.jsonl").expect_err("an invalid episode");
    let LeaderboardError::ExternalInvalid { line, field: f, .. } = &e else {
        panic!("want ExternalInvalid naming {field}, got {e:?}");
    };
    assert_eq!(*line, 3, "{e}");
    assert!(f.contains(field), "want {field}: {e}");
    let message = e.to_string();
    assert!(
        message.starts_with("ext.jsonl, line 3: field `"),
        "{message}"
    );
    assert!(!message.contains('\n'), "{message}");
    message
}

/// A leaderboard of `model-inverse` on paper / paper, 1 seed, beside `external`.
fn one_seed_paper_run(
    external: Vec<throwlab::eval::leaderboard::ExternalEpisode>,
) -> LeaderboardConfig {
    LeaderboardConfig {
        learners: vec!["model-inverse".into()],
        scenarios: vec![ScenarioKind::Paper],
        presets: vec![NoisePreset::Paper],
        seeds: 1,
        external,
        ..LeaderboardConfig::default()
    }
}

#[test]
fn valid_external_episodes_parse() {
    let logs = parse_external_episodes(&lines_with(|_| {}), "ext.jsonl").expect("parse");
    assert_eq!(logs.len(), 2);
}

#[test]
fn external_negative_error_norm_is_rejected_naming_the_line() {
    let text = lines_with(|v| v["throws"][2]["error_norm"] = (-1.0).into());
    let m = invalid_on_line_3(&text, "throws[2].error_norm");
    assert!(m.contains(">= 0"), "{m}");
}

#[test]
fn external_unmeasured_error_norm_is_accepted() {
    let text = lines_with(|v| v["throws"][2]["error_norm"] = Value::Null);
    parse_external_episodes(&text, "ext.jsonl").expect("an absent error is unmeasured");
}

#[test]
fn external_duplicate_seed_is_rejected_naming_the_line() {
    let text = lines_with(|v| v["seed"] = 0.into());
    let m = invalid_on_line_3(&text, "seed");
    assert!(m.contains("line 1"), "{m}");
}

#[test]
fn external_duplicates_across_files_are_rejected() {
    let one = parse_external_episodes(&format!("{}\n", episode(0)), "a.jsonl").unwrap();
    let mut external = one.clone();
    external.extend(one);
    let config = one_seed_paper_run(external);
    match run(&config) {
        Err(LeaderboardError::ExternalInvalid {
            line: 1,
            field,
            reason,
            ..
        }) => {
            assert_eq!(field, "seed");
            assert!(reason.contains("a.jsonl, line 1"), "{reason}");
        }
        other => panic!("want a duplicate error, got {other:?}"),
    }
}

#[test]
fn external_training_throws_are_counted_in_the_cost_table() {
    let mut first = episode(0);
    first["training_throws"] = 200_192.into();
    let mut second = episode(1);
    second["training_throws"] = 200_192.into();
    let external = parse_external_episodes(&format!("{first}\n{second}\n"), "a.jsonl").unwrap();
    let config = LeaderboardConfig {
        seeds: 2,
        ..one_seed_paper_run(external)
    };
    let board = run(&config).unwrap();
    let cost = |name: &str| {
        board
            .costs
            .iter()
            .find(|c| c.learner == name)
            .unwrap()
            .clone()
    };
    // the agent's budget (one per learner, issue #24), and none for the model-based learner
    assert_eq!(cost("ext-model-inverse").training_throws, 200_192);
    assert_eq!(cost("model-inverse").training_throws, 0);
    assert!(
        board
            .to_markdown()
            .contains("| `ext-model-inverse` | 2 | 64 | 200192 |"),
        "{}",
        board.to_markdown()
    );
}

#[test]
fn external_bad_learner_names_are_rejected_naming_the_line() {
    for name in ["", "  ", "a|b", "a\nb", "tick`", "bell\u{7}"] {
        let text = lines_with(|v| v["learner"] = name.into());
        invalid_on_line_3(&text, "learner");
    }
}

#[test]
fn external_throws_out_of_order_are_rejected_naming_the_line() {
    let text = lines_with(|v| v["throws"][1]["throw"] = 7.into());
    invalid_on_line_3(&text, "throws[1].throw");
}

#[test]
fn external_non_finite_values_are_rejected() {
    // JSON has no NaN or infinity: out-of-range numbers are not episodes.
    let text = lines_with(|_| {}).replacen("\"reward\":", "\"reward\":1e999,\"x\":", 1);
    assert!(matches!(
        parse_external_episodes(&text, "ext.jsonl"),
        Err(LeaderboardError::ExternalNotAnEpisode { line: 1, .. })
    ));
}

/// The run of `one_seed_paper_run` beside `model-inverse`'s seed-0 episode named `name`,
/// its episode edited by `edit`.
fn run_beside(
    name: &str,
    edit: impl Fn(&mut Value),
) -> Result<throwlab::eval::leaderboard::Leaderboard, LeaderboardError> {
    let mut v = episode(0);
    v["learner"] = name.into();
    edit(&mut v);
    let external = parse_external_episodes(&format!("{v}\n"), "a.jsonl")?;
    run(&one_seed_paper_run(external))
}

#[test]
fn external_learner_without_a_class_is_a_typed_error_asking_for_learner_class() {
    match run_beside("my-agent", |_| {}) {
        Err(e @ LeaderboardError::ExternalUnclassed { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("`my-agent`") && m.contains("\"learner_class\""),
                "{m}"
            );
        }
        other => panic!("want ExternalUnclassed, got {other:?}"),
    }
    // A class that is not one: not an episode, naming the line.
    let e = run_beside("my-agent", |v| v["learner_class"] = "robot".into()).unwrap_err();
    assert!(
        matches!(e, LeaderboardError::ExternalNotAnEpisode { line: 1, .. }),
        "{e:?}"
    );
}

#[test]
fn external_learner_class_field_places_it_in_its_class() {
    let board = run_beside("my-agent", |v| v["learner_class"] = "model-free".into()).unwrap();
    let cell = board.cell("my-agent", "paper", "paper").unwrap();
    assert_eq!(cell.learner_class, LearnerClass::ModelFree);
    // On the run's seed 0: it is the best model-free learner, paired with model-inverse.
    let row = board.model_worth_row("paper", "paper", "goal-1").unwrap();
    assert_eq!(row.model_free.as_ref().unwrap().learner, "my-agent");
    let d = row.model_free_minus_model_based.as_ref().unwrap();
    // The same episode as model-inverse's seed 0: no difference.
    assert_eq!((d.iqm, d.ci95, d.seeds), (0.0, [0.0, 0.0], 1));
    assert!(board.to_csv().contains("my-agent,model-free,paper,paper,"));
    // The field wins over the name.
    let board = run_beside("ext-newton-ilc", |v| v["learner_class"] = "rl".into()).unwrap();
    let cell = board.cell("ext-newton-ilc", "paper", "paper").unwrap();
    assert_eq!(cell.learner_class, LearnerClass::Rl);
}

#[test]
fn external_episodes_of_one_learner_with_two_classes_are_refused() {
    let mut first = episode(0);
    first["learner_class"] = "rl".into();
    let mut second = episode(1);
    second["learner_class"] = "black-box".into();
    let external = parse_external_episodes(&format!("{first}\n{second}\n"), "a.jsonl").unwrap();
    let config = LeaderboardConfig {
        seeds: 2,
        ..one_seed_paper_run(external)
    };
    match run(&config) {
        Err(e @ LeaderboardError::ExternalClassConflict { .. }) => {
            let m = e.to_string();
            assert!(m.contains("rl and black-box"), "{m}");
        }
        other => panic!("want ExternalClassConflict, got {other:?}"),
    }
}

#[test]
fn committed_sb3_episodes_are_classed_without_the_field() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/sb3/episodes.jsonl");
    let text = std::fs::read_to_string(path).expect("docs/sb3/episodes.jsonl");
    let external = parse_external_episodes(&text, path).expect("parse");
    let mut names: Vec<String> = Vec::new();
    for log in &external {
        if !names.contains(&log.log.learner) {
            names.push(log.log.learner.clone());
        }
    }
    let config = LeaderboardConfig {
        external,
        ..LeaderboardConfig::default()
    };
    let classes = external_classes(&config, &names).expect("every committed learner is classed");
    for (name, class) in names.iter().zip(classes) {
        let want = if name.starts_with("sb3-") {
            LearnerClass::Rl
        } else {
            assert!(name.starts_with("py-"), "{name}");
            LearnerClass::ModelBased
        };
        assert_eq!(class, want, "{name}");
    }
    assert!(names.iter().any(|n| n == "sb3-sac"), "{names:?}");
}

#[test]
fn leaderboard_refuses_seeds_beyond_the_limit_in_the_library() {
    let config = LeaderboardConfig {
        seeds: u64::MAX,
        ..LeaderboardConfig::default()
    };
    match run(&config) {
        Err(e @ LeaderboardError::TooManySeeds { .. }) => {
            assert!(e.to_string().contains(&MAX_SEEDS.to_string()), "{e}");
        }
        other => panic!("want TooManySeeds, got {other:?}"),
    }
}

/// A JSON value to put into a field: numbers of every sign and size, strings, nulls,
/// arrays, objects.
fn any_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        prop_oneof![
            Just(-1.0),
            Just(-1e-300),
            Just(1e308),
            Just(-0.0),
            any::<f64>().prop_filter("finite", |v| v.is_finite())
        ]
        .prop_map(Value::from),
        "[ -~\n|`]{0,6}".prop_map(Value::from),
        Just(serde_json::json!([1.0, -2.0])),
        Just(serde_json::json!({})),
    ]
}

fn config() -> ProptestConfig {
    let cases = std::env::var("THROWLAB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// A random field of a random throw (or of the episode) set to a random value: parsing
    /// never panics; the result is episodes that pass every check, or a typed error
    /// naming line 3.
    #[test]
    fn mutated_external_episodes_never_panic(
        top in any::<bool>(),
        throw in 0usize..40,
        key in prop::sample::select(vec![
            "learner", "scenario", "preset", "seed", "training_throws", "throws", "throw",
            "segment", "goal", "command", "u", "delta_u", "status", "measured_apex",
            "error_norm", "reward", "saturated_ticks", "violation", "update_micros",
            "learner_class",
        ]),
        value in any_value(),
    ) {
        let text = lines_with(|v| {
            let target = if top {
                v
            } else {
                let n = v["throws"].as_array().map_or(0, Vec::len).max(1);
                &mut v["throws"][throw % n]
            };
            if let Some(o) = target.as_object_mut() {
                o.insert(key.into(), value);
            }
        });
        match parse_external_episodes(&text, "ext.jsonl") {
            Ok(logs) => {
                prop_assert_eq!(logs.len(), 2);
                for log in &logs {
                    prop_assert!(throwlab::eval::leaderboard::check_episode(&log.log).is_ok());
                }
            }
            Err(LeaderboardError::ExternalInvalid { line, .. })
            | Err(LeaderboardError::ExternalNotAnEpisode { line, .. }) => prop_assert_eq!(line, 3),
            Err(other) => prop_assert!(false, "untyped error {other:?}"),
        }
    }
}
