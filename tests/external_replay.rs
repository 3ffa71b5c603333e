//! External episodes are replayed, not trusted (issue #24): every reproducer of the issue
//! is refused with a typed error naming the input, line, throw and field; the committed
//! `docs/sb3/episodes.jsonl` replays exactly; and a mutation fuzz (one plausible lie in
//! one field of one throw of a real episode) asserts that the leaderboard's own gate,
//! [`LeaderboardPlan::new`], refuses every lie and never ranks one. `THROWLAB_FUZZ_CASES`
//! sets the number of mutation cases (default 4,000; CI runs 100,000); the count and time
//! are printed.

use std::time::Instant;

use serde_json::Value;
use throwlab::agents::learners::build_learner;
use throwlab::agents::model::ModelParams;
use throwlab::env::{NoisePreset, ThrowStatus};
use throwlab::eval::leaderboard::{
    ExternalEpisode, LeaderboardConfig, LeaderboardError, LeaderboardPlan, parse_external_episodes,
    run,
};
use throwlab::eval::record::EpisodeLog;
use throwlab::eval::runner::Runner;
use throwlab::eval::scenario::{Scenario, ScenarioKind};

/// `model-inverse`'s real episodes on paper / paper, seeds 0 and 1, named `ext-model-inverse`.
fn episodes() -> &'static [EpisodeLog; 2] {
    static E: std::sync::OnceLock<[EpisodeLog; 2]> = std::sync::OnceLock::new();
    E.get_or_init(|| {
        let one = |seed| {
            let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
            let mut learner = build_learner("model-inverse", ModelParams::default()).unwrap();
            let mut log = Runner::new(ModelParams::default())
                .run_episode(&scenario, learner.as_mut(), seed, &mut [])
                .unwrap();
            log.learner = "ext-model-inverse".into();
            log
        };
        [one(0), one(1)]
    })
}

/// A 2-seed paper / paper run of `model-inverse` beside `external`.
fn config(external: Vec<ExternalEpisode>) -> LeaderboardConfig {
    LeaderboardConfig {
        learners: vec!["model-inverse".into()],
        scenarios: vec![ScenarioKind::Paper],
        presets: vec![NoisePreset::Paper],
        seeds: 2,
        statistics: false,
        external,
        ..LeaderboardConfig::default()
    }
}

/// The error of the run of both episodes as a file `ext.jsonl`, the second edited as JSON.
fn error_with(edit: impl FnOnce(&mut Value)) -> LeaderboardError {
    let [a, b] = episodes();
    let mut second = serde_json::to_value(b).unwrap();
    edit(&mut second);
    let text = format!("{}\n{second}\n", serde_json::to_string(a).unwrap());
    match parse_external_episodes(&text, "ext.jsonl") {
        Err(e) => e,
        Ok(external) => LeaderboardPlan::new(&config(external)).expect_err("a forged episode"),
    }
}

/// `e` is an `ExternalMismatch` on line 2 at `throw` naming `field`; its message.
fn mismatch(e: LeaderboardError, throw: usize, field: &str) -> String {
    let m = e.to_string();
    match &e {
        LeaderboardError::ExternalMismatch(x) => {
            assert_eq!((x.line, x.throw), (2, throw), "{m}");
            assert_eq!(x.field, field, "{m}");
        }
        other => panic!("want ExternalMismatch, got {other:?}"),
    }
    assert!(m.starts_with("ext.jsonl, line 2: "), "{m}");
    m
}

#[test]
fn honest_external_episodes_replay_and_rank() {
    let external = episodes()
        .iter()
        .enumerate()
        .map(|(i, l)| ExternalEpisode::new(l.clone(), i + 1))
        .collect();
    let board = run(&config(external)).expect("honest episodes rank");
    // The same episodes as model-inverse's own: the same cell.
    let (a, b) = (
        board.cell("ext-model-inverse", "paper", "paper").unwrap(),
        board.cell("model-inverse", "paper", "paper").unwrap(),
    );
    for (x, y) in a.segments.iter().zip(&b.segments) {
        // Everything but the timing (update µs).
        assert_eq!(x.final_error_mm_per_seed, y.final_error_mm_per_seed);
        assert_eq!(x.throws_to_epsilon_per_seed, y.throws_to_epsilon_per_seed);
        assert_eq!(
            (x.violations, x.failed_throws),
            (y.violations, y.failed_throws)
        );
    }
    assert!(a.coverage.is_empty());
}

#[test]
fn external_zero_error_beside_a_far_apex_is_refused() {
    let m = mismatch(
        error_with(|v| {
            for t in v["throws"].as_array_mut().unwrap() {
                let g = t["goal"].clone();
                t["measured_apex"] = serde_json::json!([g[0].as_f64().unwrap() + 0.036, g[1]]);
                t["error_norm"] = 0.0.into();
            }
        }),
        1,
        "throws[0].measured_apex",
    );
    assert!(m.contains("does not replay"), "{m}");
}

#[test]
fn external_goals_not_the_scenarios_are_refused() {
    mismatch(
        error_with(|v| v["throws"][0]["goal"] = serde_json::json!([5.0, 5.0])),
        1,
        "throws[0].goal",
    );
}

#[test]
fn external_measured_status_without_an_error_is_refused() {
    mismatch(
        error_with(|v| v["throws"][4]["error_norm"] = Value::Null),
        5,
        "throws[4].error_norm",
    );
}

#[test]
fn external_huge_alpha_without_a_violation_is_refused() {
    let m = mismatch(
        error_with(|v| {
            v["throws"][2]["command"]["alpha"] = 1e308.into();
            v["throws"][2]["violation"] = false.into();
        }),
        3,
        "throws[2].command",
    );
    assert!(m.contains("alpha"), "{m}");
    // A legal but huge negative α is thrown; its violation is the simulator's.
    mismatch(
        error_with(|v| v["throws"][2]["command"]["alpha"] = (-1e308).into()),
        3,
        "throws[2].status",
    );
}

#[test]
fn external_seed_outside_the_run_is_refused_unless_accepted() {
    let e = error_with(|v| v["seed"] = 40.into());
    assert!(
        matches!(
            e,
            LeaderboardError::ExternalSeedOutsideRun {
                seed: 40,
                line: 2,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("--external-any-seed"), "{e}");
}

#[test]
fn external_single_episode_beside_full_cells_says_its_coverage() {
    let [a, _] = episodes();
    let board = run(&config(vec![ExternalEpisode::new(a.clone(), 1)])).unwrap();
    let cell = board.cell("ext-model-inverse", "paper", "paper").unwrap();
    assert_eq!(cell.coverage, "1 of 2 seeds");
    let md = board.to_markdown();
    assert!(md.contains("`ext-model-inverse` ‡ (1 of 2 seeds)"), "{md}");
    assert!(md.contains("‡ some cells"), "{md}");
}

#[test]
fn external_training_throws_differing_per_episode_are_refused() {
    let e = error_with(|v| v["training_throws"] = 5.into());
    assert!(
        matches!(
            e,
            LeaderboardError::ExternalTrainingThrows {
                first: 0,
                other: 5,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("ext.jsonl, line 2"), "{e}");
}

#[test]
fn external_unknown_fields_are_refused() {
    for edit in [
        (|v: &mut Value| v["extra"] = 1.into()) as fn(&mut Value),
        |v| v["throws"][3]["extra"] = 1.into(),
        |v| v["throws"][3]["command"]["extra"] = 1.into(),
    ] {
        let e = error_with(edit);
        assert!(
            matches!(e, LeaderboardError::ExternalNotAnEpisode { line: 2, .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("unknown field `extra`"), "{e}");
    }
}

#[test]
fn external_huge_learner_names_and_lines_are_refused_by_size() {
    let e = error_with(|v| v["learner"] = "x".repeat(20 << 20).into());
    assert!(
        matches!(e, LeaderboardError::ExternalTooLarge { .. }),
        "{e:?}"
    );
    let m = e.to_string();
    assert!(m.contains("line 2") && m.contains("4194304"), "{m}");
    let e = error_with(|v| v["learner"] = "x".repeat(65).into());
    let m = e.to_string();
    assert!(m.contains("`learner`") && m.contains("at most 64"), "{m}");
    assert!(m.len() < 300, "{m}");
}

#[test]
fn external_unverified_episodes_are_rederived_and_marked() {
    // Another simulator version: the apex moved by a micrometre, the error with it.
    let [a, b] = episodes();
    let mut moved = b.clone();
    for t in &mut moved.throws {
        if let (Some(apex), Some(_)) = (&mut t.measured_apex, t.error_norm) {
            apex[0] += 1e-6;
            t.error_norm = Some((t.goal[0] - apex[0]).hypot(t.goal[1] - apex[1]));
        }
    }
    let external = vec![
        ExternalEpisode::new(a.clone(), 1),
        ExternalEpisode::new(moved.clone(), 2),
    ];
    let refused = LeaderboardPlan::new(&config(external.clone())).unwrap_err();
    assert!(
        matches!(refused, LeaderboardError::ExternalMismatch(_)),
        "{refused:?}"
    );
    let board = run(&LeaderboardConfig {
        unverified_external: true,
        ..config(external)
    })
    .expect("unverified episodes rank when asked");
    assert_eq!(board.unverified_learners, ["ext-model-inverse"]);
    let md = board.to_markdown();
    assert!(md.contains("`ext-model-inverse` †"), "{md}");
    assert!(md.contains("† unverified"), "{md}");
    // Even unverified, an error that does not follow from goal and apex is refused.
    moved.throws[3].error_norm = Some(0.0);
    let e = LeaderboardPlan::new(&LeaderboardConfig {
        unverified_external: true,
        ..config(vec![ExternalEpisode::new(moved, 1)])
    })
    .unwrap_err();
    assert!(e.to_string().contains("contradicts itself"), "{e}");
}

#[test]
fn committed_sb3_episodes_replay_exactly() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/sb3/episodes.jsonl");
    let external = throwlab::eval::leaderboard::read_external_episodes(path.as_ref()).unwrap();
    assert_eq!(external.len(), 15);
    for e in &external {
        let scenario = Scenario::new(
            e.log.scenario.parse().unwrap(),
            e.log.preset.parse().unwrap(),
        );
        throwlab::eval::verify::replay(&scenario, &e.log)
            .unwrap_or_else(|m| panic!("line {}: {} {m}", e.line, m.field()));
    }
    let plan = LeaderboardPlan::new(&LeaderboardConfig {
        external_any_seed: true,
        ..config(external)
    });
    assert!(plan.is_ok(), "{:?}", plan.err());
}

#[test]
fn an_episode_replays_only_on_the_arm_scheme_it_names() {
    // The committed SB3 episodes ran before issue 28's closed-form arm step and say
    // `"arm_scheme": "rk4"`; told the default scheme instead, the first of them is refused.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/sb3/episodes.jsonl");
    let external = throwlab::eval::leaderboard::read_external_episodes(path.as_ref()).unwrap();
    let mut log = external[0].log.clone();
    assert_eq!(log.arm_scheme, throwlab::env::ArmScheme::Rk4);
    let scenario = Scenario::new(log.scenario.parse().unwrap(), log.preset.parse().unwrap());
    log.arm_scheme = throwlab::env::ArmScheme::ClosedForm;
    let e = throwlab::eval::verify::replay(&scenario, &log).unwrap_err();
    assert_eq!(e.field(), "throws[0].measured_apex", "{e}");
    // And the runner's own episodes name the default, so they replay as they are.
    let own = &episodes()[0];
    assert_eq!(own.arm_scheme, throwlab::env::ArmScheme::ClosedForm);
    assert!(
        serde_json::to_string(own)
            .unwrap()
            .find("arm_scheme")
            .is_none()
    );
    throwlab::eval::verify::replay(&scenario, own).unwrap();
}

#[test]
fn duplicate_names_in_the_run_are_refused_before_any_work() {
    let base = config(Vec::new());
    for (config, argument, value) in [
        (
            LeaderboardConfig {
                learners: vec![
                    "model-inverse".into(),
                    "model-inverse".into(),
                    "newton-ilc".into(),
                ],
                ..base.clone()
            },
            "--learners",
            "model-inverse",
        ),
        (
            LeaderboardConfig {
                scenarios: vec![ScenarioKind::Paper, ScenarioKind::Paper],
                ..base.clone()
            },
            "--scenarios",
            "paper",
        ),
        (
            LeaderboardConfig {
                presets: vec![NoisePreset::Paper, NoisePreset::Paper],
                ..base.clone()
            },
            "--presets",
            "paper",
        ),
    ] {
        match LeaderboardPlan::new(&config) {
            Err(e @ LeaderboardError::Duplicate { .. }) => {
                let m = e.to_string();
                assert!(
                    m.starts_with(&format!("{argument} names `{value}` twice")),
                    "{m}"
                );
            }
            other => panic!("want Duplicate, got {other:?}"),
        }
    }
}

/// A tiny deterministic generator (SplitMix64) for the mutation fuzz.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    /// A plausible relative change: ±1 ULP up to ±1 %.
    fn nudge(&mut self, v: f64) -> f64 {
        match self.below(3) {
            0 => f64::from_bits(v.to_bits() ^ 1),
            1 => v * (1.0 + (self.below(1000) as f64 + 1.0) * 1e-9),
            _ => v * (1.0 - (self.below(1000) as f64 + 1.0) * 1e-5),
        }
    }
}

const STATUSES: [ThrowStatus; 4] = [
    ThrowStatus::Measured,
    ThrowStatus::BadFit,
    ThrowStatus::OutOfView,
    ThrowStatus::Slipped,
];

/// One plausible lie in `log`: one field of one throw (or the seed), changed so that the
/// episode still passes the form checks; returns the field's name.
fn lie(rng: &mut Rng, log: &mut EpisodeLog) -> &'static str {
    let len = log.throws.len() as u32;
    let i = rng.below(u64::from(len)) as usize;
    let t = &mut log.throws[i];
    match rng.below(11) {
        0 => {
            let a = t.measured_apex.get_or_insert(t.goal);
            let k = rng.below(2) as usize;
            a[k] = rng.nudge(a[k]);
            "measured_apex"
        }
        1 => {
            // A consistent forgery: apex, error and reward moved together.
            let a = t.measured_apex.get_or_insert(t.goal);
            a[0] = rng.nudge(a[0]);
            t.error_norm = Some((t.goal[0] - a[0]).hypot(t.goal[1] - a[1]));
            t.reward = -(t.error_norm.unwrap_or(0.0) / 0.005).min(20.0);
            "consistent apex"
        }
        2 => {
            t.error_norm = Some(match t.error_norm {
                Some(e) if rng.below(2) == 0 => rng.nudge(e),
                _ => 0.0,
            });
            "error_norm"
        }
        3 => {
            let s = STATUSES[rng.below(4) as usize];
            t.status = if s == t.status {
                ThrowStatus::NoRelease
            } else {
                s
            };
            "status"
        }
        4 => {
            t.violation = !t.violation;
            "violation"
        }
        5 => {
            let k = rng.below(2) as usize;
            t.goal[k] = rng.nudge(t.goal[k]);
            "goal"
        }
        6 => {
            let c = &mut t.command;
            match rng.below(3) {
                0 => c.alpha = rng.nudge(c.alpha),
                1 => c.beta = rng.nudge(c.beta),
                _ => c.theta_s = rng.nudge(c.theta_s),
            }
            "command"
        }
        7 => {
            t.reward = rng.nudge(t.reward);
            "reward"
        }
        8 => {
            t.saturated_ticks ^= 1 + rng.below(3) as u32;
            "saturated_ticks"
        }
        9 => {
            t.throw = t.throw % len + 1;
            "throw"
        }
        _ => {
            log.seed ^= 1;
            "seed"
        }
    }
}

/// Whether every measurement of `log` is what a fresh env throws for its commands and
/// seed (independently of `throwlab::eval::verify`).
fn is_true(log: &EpisodeLog) -> bool {
    let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
    let mut env = throwlab::env::ThrowEnv::new(scenario.env_for_seed(log.seed)).unwrap();
    env.reset(Some(log.seed));
    log.throws.iter().all(|t| {
        let goal = env.goal();
        let Ok(step) = env.step(t.command) else {
            return false;
        };
        let r = &step.report;
        format!(
            "{:?}",
            (goal, r.status, r.measured_apex, r.error_norm(), step.reward)
        ) == format!(
            "{:?}",
            (t.goal, t.status, t.measured_apex, t.error_norm, t.reward)
        ) && (r.saturated_ticks, r.outside_actuator_region) == (t.saturated_ticks, t.violation)
    })
}

fn cases() -> u64 {
    std::env::var("THROWLAB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4_000)
}

#[test]
fn forged_external_episodes_are_never_ranked() {
    let n = cases();
    let t0 = Instant::now();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    let (refused, true_commands): (u64, u64) = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|w| {
                s.spawn(move || {
                    let mut rng = Rng(0x5EED ^ w);
                    let (mut refused, mut true_commands) = (0, 0);
                    for case in (w..n).step_by(threads as usize) {
                        let k = rng.below(2) as usize;
                        let mut log = episodes()[k].clone();
                        let field = lie(&mut rng, &mut log);
                        let config = config(vec![ExternalEpisode::new(log, 1)]);
                        // The leaderboard's gate: a plan is what gets run and ranked.
                        match LeaderboardPlan::new(&config) {
                            // A command a ULP away may throw bit for bit the same: then the
                            // record is the truth, which an independent throw confirms.
                            Ok(_) if field == "command" => {
                                assert!(is_true(&config.external[0].log), "case {case}");
                                true_commands += 1;
                            }
                            Ok(_) => panic!("case {case}: a lie in `{field}` was accepted"),
                            Err(
                                LeaderboardError::ExternalMismatch(_)
                                | LeaderboardError::ExternalInvalid { .. },
                            ) => refused += 1,
                            Err(e) => panic!("case {case} (`{field}`): untyped refusal {e:?}"),
                        }
                    }
                    (refused, true_commands)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap())
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    });
    assert_eq!(refused + true_commands, n);
    println!(
        "forged_external_episodes_are_never_ranked: {n} cases, {refused} lies refused, 0 lies \
         accepted, {true_commands} changed commands that throw bit for bit the same (true, \
         accepted), {:.1} s on {threads} threads",
        t0.elapsed().as_secs_f64()
    );
}
