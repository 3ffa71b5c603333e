//! Carrying what was learned to goals never thrown at (issue #14): the `generalize`
//! scenario's metrics, the transfer learners' gain over their base learners on unseen
//! goals, their contract (only measured apexes move what they carry) and determinism on
//! any thread count.

use throwlab::agents::learner::{Learner, ThrowContext, ThrowOutcome};
use throwlab::agents::learners::build_learner;
use throwlab::agents::model::ModelParams;
use throwlab::env::NoisePreset;
use throwlab::eval::metrics::{EPSILON, episode_metrics, summarize_with};
use throwlab::eval::record::EpisodeLog;
use throwlab::eval::runner::Runner;
use throwlab::eval::scenario::{Scenario, ScenarioKind, unseen_goals};

fn episode(name: &str, kind: ScenarioKind, seed: u64) -> EpisodeLog {
    let params = ModelParams::default();
    let scenario = Scenario::new(kind, NoisePreset::Paper);
    let mut learner = build_learner(name, params).unwrap();
    Runner::new(params)
        .run_episode(&scenario, learner.as_mut(), seed, &mut [])
        .unwrap()
}

fn bits(log: &EpisodeLog) -> Vec<[u64; 4]> {
    log.throws
        .iter()
        .map(|r| {
            [
                r.command.alpha.to_bits(),
                r.command.beta.to_bits(),
                r.command.theta_s.to_bits(),
                r.error_norm.map_or(0, f64::to_bits),
            ]
        })
        .collect()
}

/// Median first-throw error (mm) over the unseen goals of `seeds`.
fn unseen_first_throw_mm(name: &str, seeds: std::ops::Range<u64>) -> f64 {
    let scenario = Scenario::new(ScenarioKind::Generalize, NoisePreset::Paper);
    let per_seed: Vec<_> = seeds
        .map(|s| {
            episode_metrics(
                &scenario,
                &episode(name, ScenarioKind::Generalize, s),
                EPSILON,
            )
        })
        .collect();
    let summary = summarize_with(&per_seed, false);
    let unseen = summary.iter().find(|s| s.segment == "unseen").unwrap();
    unseen.first_throw_error_mm_median
}

#[test]
fn transfer_learners_start_unseen_goals_far_closer_than_their_base_learners() {
    for (transfer, base) in [
        ("virtual-goal-transfer", "virtual-goal"),
        ("newton-ilc-transfer", "newton-ilc"),
    ] {
        let t = unseen_first_throw_mm(transfer, 0..4);
        let b = unseen_first_throw_mm(base, 0..4);
        assert!(
            t < 0.4 * b && t < 20.0,
            "{transfer}: first throw {t:.1} mm at unseen goals, {base}: {b:.1} mm"
        );
    }
}

#[test]
fn generalize_counts_each_goal_on_its_own_and_reports_every_new_goal() {
    let scenario = Scenario::new(ScenarioKind::Generalize, NoisePreset::Paper);
    let log = episode("newton-ilc-transfer", ScenarioKind::Generalize, 5);
    let m = episode_metrics(&scenario, &log, EPSILON);
    assert_eq!(m[0].segment, "learn");
    assert_eq!(m[0].goals.len(), 3);
    assert!(m[0].goals.iter().all(|g| g.throws == 10));
    assert_eq!(m[1].goals.len(), 12);
    assert!(m[1].goals.iter().all(|g| g.throws == 6));
    // The unseen goals are the seed's, in order.
    let goals: Vec<[f64; 2]> = m[1].goals.iter().map(|g| g.goal).collect();
    assert_eq!(goals, unseen_goals(5));
    // One first-throw error per new goal, equal to that throw's error.
    assert_eq!(m[1].first_throw_errors_mm.len(), 12);
    let first_of_unseen = log.throws[30].error_norm.unwrap() * 1e3;
    assert_eq!(
        m[1].first_throw_errors_mm[0].to_bits(),
        first_of_unseen.to_bits()
    );
    // Over seeds the per-goal counts pool: 12 goals × 2 seeds.
    let s = summarize_with(&[m.clone(), m], false);
    assert_eq!(s[1].throws_to_epsilon_per_seed.len(), 24);
}

/// Regression (issue #14): in `juggle`'s `alternate` segment goal A is thrown at every
/// other throw; throws to ε count within each goal's throws, not the segment's, and a
/// segment without a new goal has no first-throw error.
#[test]
fn alternating_goals_are_counted_within_their_own_throws() {
    let scenario = Scenario::new(ScenarioKind::Juggle, NoisePreset::Paper);
    let mut log = episode("model-inverse", ScenarioKind::Juggle, 0);
    // Goal A (throws 21, 23, ...) within ε from its 2nd throw on; goal B never.
    for (k, r) in log.throws[20..].iter_mut().enumerate() {
        r.error_norm = Some(if k % 2 == 0 && k >= 2 { 0.001 } else { 0.05 });
    }
    let m = episode_metrics(&scenario, &log, EPSILON);
    let alt = &m[2];
    assert_eq!(alt.segment, "alternate");
    assert_eq!(
        alt.throws_to_epsilon,
        Some(3),
        "segment-wide: the 3rd throw"
    );
    assert_eq!(alt.goals.len(), 2);
    assert_eq!(alt.goals[0].throws_to_epsilon, Some(2));
    assert_eq!(alt.goals[0].held_fraction, Some(1.0));
    assert_eq!(alt.goals[1].throws_to_epsilon, None);
    assert!(alt.first_throw_errors_mm.is_empty());
    let s = summarize_with(&[m], false);
    assert_eq!(s[2].throws_to_epsilon_median, (2.0 + 7.0) / 2.0);
    assert_eq!(s[2].success_rate, 0.5);
    assert!(s[2].first_throw_error_mm_median.is_nan());
    // learn-b's first throw is at a new goal.
    let b = log.throws[10].error_norm.unwrap() * 1e3;
    assert_eq!(s[1].first_throw_error_mm_median.to_bits(), b.to_bits());
}

#[test]
fn transfer_episodes_are_the_same_bits_on_any_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                use rayon::prelude::*;
                (0..4u64)
                    .into_par_iter()
                    .map(|s| {
                        let name = if s % 2 == 0 {
                            "virtual-goal-transfer"
                        } else {
                            "newton-ilc-transfer"
                        };
                        bits(&episode(name, ScenarioKind::Generalize, s))
                    })
                    .collect::<Vec<_>>()
            })
    };
    assert_eq!(run(1), run(3));
}

/// The contract: a learner carries only what measured apexes taught it. With every throw
/// at the first goal unmeasured, the first command at a second goal is what a fresh
/// learner throws there.
#[test]
fn unmeasured_throws_carry_nothing_to_a_new_goal() {
    let params = ModelParams::default();
    let obs = [0.0; throwlab::env::env::OBS_DIM];
    let ctx = |i: u32, goal: [f64; 2]| ThrowContext {
        throw_index: i,
        goal,
        observation: obs,
    };
    let (a, b) = ([0.12, 0.31], [0.24, 0.35]);
    for name in ["virtual-goal-transfer", "newton-ilc-transfer"] {
        let mut l: Box<dyn Learner> = build_learner(name, params).unwrap();
        l.reset(0);
        for i in 0..5 {
            let c = l.propose(&ctx(i, a));
            l.learn(&ThrowOutcome {
                throw_index: i,
                goal: a,
                command: c,
                measured_apex: None,
                error: None,
            });
        }
        let carried = l.propose(&ctx(5, b));
        let mut fresh = build_learner(name, params).unwrap();
        fresh.reset(0);
        let cold = fresh.propose(&ctx(0, b));
        // virtual-goal-transfer solves a new goal cold; newton-ilc-transfer starts at the
        // prior: both equal a fresh learner's first command when nothing was measured.
        assert_eq!(
            [carried.alpha, carried.beta, carried.theta_s].map(f64::to_bits),
            [cold.alpha, cold.beta, cold.theta_s].map(f64::to_bits),
            "{name}"
        );
    }
}
