//! Tests of the leaderboard run.

use throwlab_agents::learners::build_learner;
use throwlab_agents::model::ModelParams;
use throwlab_env::NoisePreset;

use super::*;
use crate::leaderboard::{Thresholds, check};
use crate::scenario::ScenarioKind;

fn small() -> LeaderboardConfig {
    LeaderboardConfig {
        learners: vec!["model-inverse".into(), "newton-ilc".into()],
        scenarios: vec![ScenarioKind::Paper],
        presets: vec![NoisePreset::Paper],
        seeds: 2,
        ..LeaderboardConfig::default()
    }
}

#[test]
fn deterministic_and_ranked() {
    let a = run(&small()).expect("run");
    let b = run(&small()).expect("run");
    assert_eq!(untimed(&a), untimed(&b));
    assert_eq!(a.cells[0].learner, "newton-ilc");
    assert_eq!(a.cells[0].rank, 1);
    assert!(a.to_markdown().contains("| 1 | `newton-ilc` |"));
    assert_eq!(a.to_csv().lines().count(), 1 + 2 * 2);
    assert_eq!(a.figures().expect("figures").len(), 2); // errors, profile
}

/// The cells and costs without their timing fields.
fn untimed(board: &Leaderboard) -> (Vec<Cell>, Vec<LearnerCost>) {
    let cells = board
        .cells
        .iter()
        .map(|c| {
            let mut c = c.clone();
            c.episode_millis = 0.0;
            for s in &mut c.segments {
                s.update_micros_median = 0.0;
            }
            c
        })
        .collect();
    let costs = board
        .costs
        .iter()
        .map(|c| LearnerCost {
            total_seconds: 0.0,
            update_micros_median: 0.0,
            update_micros_mean: 0.0,
            ..c.clone()
        })
        .collect();
    (cells, costs)
}

#[test]
fn jobs_run_elsewhere_through_json_assemble_into_the_same_leaderboard() {
    let config = LeaderboardConfig {
        scenarios: vec![ScenarioKind::Paper, ScenarioKind::Generalize],
        presets: vec![NoisePreset::Paper, NoisePreset::Windy],
        ..small()
    };
    let direct = run(&config).expect("run");
    let plan = LeaderboardPlan::new(&config).expect("plan");
    assert_eq!(plan.jobs(), 2 * 2 * 2 * 2);
    let last = plan.job(plan.jobs() - 1).expect("last job");
    assert_eq!(
        (
            last.learner.as_str(),
            last.scenario.as_str(),
            last.preset.as_str(),
            last.seed
        ),
        ("newton-ilc", "generalize", "windy", 1)
    );
    assert!(plan.job(plan.jobs()).is_none());
    // Jobs run in reverse order, one at a time, and sent through JSON text.
    let mut results: Vec<EpisodeResult> = (0..plan.jobs())
        .rev()
        .map(|j| {
            let text = serde_json::to_string(&plan.run_job(j).expect("job")).unwrap();
            serde_json::from_str(&text).expect("parse")
        })
        .collect();
    results.reverse();
    let board = plan.assemble(results.clone(), 1.5, 7).expect("assemble");
    assert_eq!(untimed(&board), untimed(&direct));
    assert_eq!(board.overall, direct.overall);
    assert_eq!(board.threads, 7);
    assert!(board.wall_seconds >= 1.5);
    assert_eq!(board.curves.len(), direct.curves.len());
    // Raw bits of every logged float survive the round trip.
    let bits = |b: &[EpisodeResult]| -> Vec<u64> {
        b.iter()
            .flat_map(|r| r.log.throws.iter())
            .flat_map(|t| {
                [
                    t.reward.to_bits(),
                    t.error_norm.unwrap_or(f64::NAN).to_bits(),
                ]
            })
            .collect()
    };
    let fresh: Vec<EpisodeResult> = (0..plan.jobs()).map(|j| plan.run_job(j).unwrap()).collect();
    assert_eq!(bits(&results), bits(&fresh));
}

#[test]
fn results_that_are_not_the_plans_jobs_are_named_errors() {
    let plan = LeaderboardPlan::new(&small()).expect("plan");
    let results: Vec<EpisodeResult> = (0..plan.jobs()).map(|j| plan.run_job(j).unwrap()).collect();
    let short = plan.assemble(results[..3].to_vec(), 0.0, 1).unwrap_err();
    assert!(
        short.to_string().contains("3 results for 4 jobs"),
        "{short}"
    );
    let mut swapped = results.clone();
    swapped.swap(0, 1);
    let e = plan.assemble(swapped, 0.0, 1).unwrap_err().to_string();
    assert!(
        e.starts_with("result of job 0:") && e.contains("seed 1"),
        "{e}"
    );
    let mut cut = results;
    cut[2].log.throws.pop();
    let e = plan.assemble(cut, 0.0, 1).unwrap_err().to_string();
    assert!(e.contains("job 2") && e.contains("31 throws"), "{e}");
    let e = plan.run_job(4).unwrap_err().to_string();
    assert!(e.contains("jobs 0..4"), "{e}");
}

#[test]
fn external_episodes_are_scored_like_the_runs_own() {
    // Write a run's episodes as JSON lines under another name, read them back as
    // external episodes: their cell must equal the original learner's cell.
    let plain = run(&small()).expect("run");
    let runner = Runner::new(ModelParams::default());
    let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
    let text: String = (0..2)
        .map(|seed| {
            let mut learner = build_learner("model-inverse", ModelParams::default()).unwrap();
            let mut log = runner
                .run_episode(&scenario, learner.as_mut(), seed, &mut [])
                .unwrap();
            log.learner = "ext-model-inverse".into();
            serde_json::to_string(&log).unwrap() + "\n"
        })
        .collect();
    let external = parse_external_episodes(&text, "test").expect("parse");
    let board = run(&LeaderboardConfig {
        external,
        ..small()
    })
    .expect("run");
    assert_eq!(
        board.external_learners,
        vec!["ext-model-inverse".to_owned()]
    );
    let ours = plain.cell("model-inverse", "paper", "paper").unwrap();
    let theirs = board.cell("ext-model-inverse", "paper", "paper").unwrap();
    let strip = |c: &Cell| {
        c.segments
            .iter()
            .map(|s| {
                let mut s = s.clone();
                s.update_micros_median = 0.0;
                s
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(ours), strip(theirs));
    assert_eq!(board.episodes(), 2 * 2 + 2);
    assert!(board.to_markdown().contains("`ext-model-inverse`"));
    // The thresholds check covers the run's own learners only.
    assert!(!board.learners.contains(&"ext-model-inverse".to_owned()));
}

#[test]
fn bad_external_episodes_are_named_errors() {
    let runner = Runner::new(ModelParams::default());
    let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
    let mut learner = build_learner("model-inverse", ModelParams::default()).unwrap();
    let log = runner
        .run_episode(&scenario, learner.as_mut(), 0, &mut [])
        .unwrap();
    let with = |f: &dyn Fn(&mut EpisodeLog)| {
        let mut l = log.clone();
        l.learner = "ext".into();
        f(&mut l);
        run(&LeaderboardConfig {
            external: vec![super::ExternalEpisode::new(l, 1)],
            ..small()
        })
        .map(|_| ())
        .unwrap_err()
        .to_string()
    };
    assert!(with(&|l| l.learner = "newton-ilc".into()).contains("like a learner of this run"));
    assert!(with(&|l| l.scenario = "juggle".into()).contains("does not include"));
    assert!(with(&|l| l.preset = "windy".into()).contains("--presets"));
    assert!(
        with(&|l| {
            l.throws.pop();
        })
        .contains("has 31 throws; the scenario has 32")
    );
    let e = parse_external_episodes("\n{\"learner\": 1}\n", "f.jsonl").unwrap_err();
    assert!(e.to_string().contains("f.jsonl, line 2"), "{e}");
}

#[test]
fn thresholds_parse_and_fail_with_names() {
    let board = run(&small()).expect("run");
    let t = Thresholds::from_toml_str(
        r#"
        [check]
        scenario = "paper"
        preset = "paper"
        [learners.newton-ilc]
        max_throws_to_epsilon_median = 30
        [learners.model-inverse]
        max_final_error_mm_median = 100.0
        [learners.model-inverse.segment.goal-2]
        max_final_error_mm_median = 1.0
        "#,
    )
    .expect("parse");
    let f = check(&board, &t);
    assert!(!f.is_empty());
    assert!(f.iter().all(|x| x.learner == "model-inverse"), "{f:?}");
    assert_eq!(f.len(), 1, "{f:?}");
    assert!(
        f[0].message.contains("model-inverse")
            && f[0].message.contains("max_final_error_mm_median")
    );
    assert!(f[0].message.contains("goal-2"));
    assert!(Thresholds::from_toml_str("[check]\n[learners.x]\nmax_typo = 1\n").is_err());
    let missing = Thresholds::from_toml_str("[check]\n").expect("parse");
    assert_eq!(check(&board, &missing).len(), 2);
}
