//! The paper's experiment (Section IV) in simulation, 16 seeds, `paper` preset and
//! scenario (SPEC §11, issue "The paper's learner"). Each test states what our physics
//! shows; where it differs from the paper, the test says so and guards our number.

use throwlab::agents::learners::build_learner;
use throwlab::agents::model::ModelParams;
use throwlab::env::{GoalSchedule, NoisePreset};
use throwlab::eval::metrics::{EPSILON, SegmentSummary, episode_metrics, summarize};
use throwlab::eval::record::EpisodeLog;
use throwlab::eval::runner::Runner;
use throwlab::eval::scenario::{Scenario, ScenarioKind};

const SEEDS: u64 = 16;

fn run(learner: &str, scenario: &Scenario) -> (Vec<EpisodeLog>, Vec<SegmentSummary>) {
    let params = ModelParams::default();
    let seeds: Vec<u64> = (0..SEEDS).collect();
    let logs = Runner::new(params)
        .run_seeds(scenario, || build_learner(learner, params).unwrap(), &seeds)
        .unwrap();
    let per_seed: Vec<_> = logs
        .iter()
        .map(|l| episode_metrics(scenario, l, EPSILON))
        .collect();
    (logs, summarize(&per_seed))
}

/// Commands outside h_M, over every throw of every seed.
fn violations(logs: &[EpisodeLog]) -> usize {
    logs.iter()
        .flat_map(|l| &l.throws)
        .filter(|r| r.violation)
        .count()
}

fn paper() -> Scenario {
    Scenario::new(ScenarioKind::Paper, NoisePreset::Paper)
}

#[test]
fn virtual_goal_reaches_epsilon_like_the_paper_holds_it_and_never_leaves_the_actuator_region() {
    let (logs, s) = run("virtual-goal", &paper());
    // Paper: 8th throw for goal 1, 6th counting the switch throw for goal 2.
    assert!(s[0].throws_to_epsilon_median <= 10.0, "goal 1: {:?}", s[0]);
    assert!(s[1].throws_to_epsilon_median <= 8.0, "goal 2: {:?}", s[1]);
    assert_eq!(s[0].success_rate, 1.0);
    assert_eq!(s[1].success_rate, 1.0);
    // Paper: every one of the 10 further throws held, at both goals. The `paper` preset's
    // friction and placement spreads are calibrated to that (config docs of
    // `FrictionConfig::mu_std`); with the former, twice as large spreads the held fraction
    // after the switch was 0.56–0.60.
    assert!(s[0].held_fraction_median >= 0.7, "goal 1 held: {:?}", s[0]);
    assert!(s[1].held_fraction_median >= 0.7, "goal 2 held: {:?}", s[1]);
    assert!(s[1].final_error_mm_median <= 5.0, "goal 2: {:?}", s[1]);
    // Not one command outside h_M in any throw of any seed.
    assert_eq!(violations(&logs), 0);
}

/// 200 throws of the learner's goal-2 command (camera noise off) with the current loop's
/// time constant `torque_lag`: the releases on a control-tick boundary, by tick, with
/// their measured apex x, and all apexes x.
fn goal_two_releases(torque_lag: f64) -> (std::collections::BTreeMap<i64, Vec<f64>>, Vec<f64>) {
    use throwlab::env::{ArmCommand, EnvConfig, ThrowEnv};
    let mut c = EnvConfig::default();
    c.sim.camera.noise_std = 0.0;
    c.sim.motor.torque_lag = torque_lag;
    c.max_throws = 200;
    let mut env = ThrowEnv::new(c).unwrap();
    env.reset(Some(9));
    let command = ArmCommand::new(-2716.0, 224.4, -0.565);
    let mut ticks = std::collections::BTreeMap::<i64, Vec<f64>>::new();
    let mut apex_x = Vec::new();
    for _ in 0..200 {
        let r = env.step(command).unwrap().report;
        let release = r.release.unwrap().time;
        let x = r.measured_apex.unwrap()[0];
        apex_x.push(x);
        let tick = (release * 1e3).round() as i64;
        if (release * 1e3 - tick as f64).abs() < 1e-6 {
            ticks.entry(tick).or_default().push(x);
        }
    }
    (ticks, apex_x)
}

#[test]
fn goal_two_release_tick_lottery_under_a_zero_order_hold() {
    // Finding (before the current loop): with a pure zero-order hold the release happens at
    // a control-tick boundary at the second goal (the torque step is what pushes h below
    // 0), and which of two neighbouring ticks it is flips with the throw's μ and r_c; one
    // tick later moves the apex by about 4 mm. So identical commands land in two clusters.
    // `torque_lag = 0` keeps that physics available; this guards the finding.
    let (ticks, _) = goal_two_releases(0.0);
    let at_boundary: usize = ticks.values().map(Vec::len).sum();
    assert!(
        at_boundary >= 180,
        "{at_boundary} of 200 releases at a tick boundary"
    );
    let big: Vec<(i64, f64)> = ticks
        .iter()
        .filter(|(_, v)| v.len() >= 20)
        .map(|(&k, v)| (k, v.iter().sum::<f64>() / v.len() as f64))
        .collect();
    assert!(big.len() >= 2, "clusters {big:?}");
    let jump = (big[0].1 - big[1].1).abs();
    assert!(
        jump > 2e-3 && jump < 8e-3,
        "one tick moves the apex x by {jump:e} m"
    );
}

#[test]
fn goal_two_release_tick_lottery_is_gone_with_the_current_loop() {
    // With the default current loop (SPEC §4, amended) the delivered torque never jumps:
    // releases spread over the tick and the apexes form one cluster.
    let (ticks, apex_x) = goal_two_releases(throwlab::env::SimConfig::default().motor.torque_lag);
    let at_boundary: usize = ticks.values().map(Vec::len).sum();
    assert!(
        at_boundary <= 10,
        "{at_boundary} of 200 releases at a tick boundary"
    );
    let n = apex_x.len() as f64;
    let mean = apex_x.iter().sum::<f64>() / n;
    let sd = (apex_x.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!(sd < 2e-3, "apex x sd {sd:e} m");
}

#[test]
fn model_inverse_never_learns_and_stays_outside_epsilon() {
    let (_, s) = run("model-inverse", &paper());
    for seg in &s {
        assert_eq!(seg.success_rate, 0.0, "{seg:?}");
        assert!(seg.final_error_mm_median > EPSILON * 1e3, "{seg:?}");
    }
    // The reality gap: about 35 mm at goal 1 and 55 mm at goal 2.
    assert!(s[0].final_error_mm_median > 20.0 && s[1].final_error_mm_median > 20.0);
}

#[test]
fn nolimits_ablation_stays_inside_on_the_paper_goals_and_leaves_the_region_for_far_goals() {
    // Paper Fig. 13-14: without the actuator rows the command leaves the allowable region
    // after the switch and the error oscillates. In our physics the learned commands for
    // (0.15, 0.35) stay inside (beta ~ 225 < tau_max/I ~ 243), so the ablation behaves like
    // the full learner there.
    let (logs, s_nolimits) = run("virtual-goal-nolimits", &paper());
    assert_eq!(violations(&logs), 0);
    let (_, s_full) = run("virtual-goal", &paper());
    assert!((s_nolimits[1].final_error_mm_median - s_full[1].final_error_mm_median).abs() < 1.5);
    // For a farther second goal it does leave the region, and saturates more...
    let mut far = paper();
    far.env.goals = GoalSchedule::Switch {
        first: [0.10, 0.30],
        second: [0.25, 0.40],
        switch_at: 18,
    };
    let (logs, nl) = run("virtual-goal-nolimits", &far);
    let (_, full) = run("virtual-goal", &far);
    let after_switch = logs
        .iter()
        .flat_map(|l| &l.throws[17..])
        .filter(|r| r.violation)
        .count();
    assert!(
        after_switch > 100,
        "{after_switch} of {} throws outside",
        15 * SEEDS
    );
    assert!(nl[1].saturated_ticks_per_throw > full[1].saturated_ticks_per_throw);
    // ...and, as on the paper's robot (Fig. 14), it no longer converges: with the current
    // loop's lag the saturated arm's release moves with every throw's μ and r_c, so the
    // virtual goal chases noise (measured over 16 seeds: final error 19 mm vs 2.9 mm, held
    // fraction 0.06 vs 1.0). Under the former zero-order hold the saturation was
    // repeatable and the ablation learned it away, unlike the paper's robot.
    assert!(
        nl[1].final_error_mm_median > 2.0 * full[1].final_error_mm_median,
        "{nl:?} vs {full:?}"
    );
    assert!(nl[1].held_fraction_median < 0.5, "{nl:?}");
}

#[test]
fn reproduction_is_deterministic_for_a_seed() {
    let (a, _) = run("virtual-goal", &paper());
    let (b, _) = run("virtual-goal", &paper());
    for (x, y) in a.iter().zip(&b) {
        for (r, s) in x.throws.iter().zip(&y.throws) {
            assert_eq!(r.command.alpha.to_bits(), s.command.alpha.to_bits());
            assert_eq!(
                r.error_norm.map(f64::to_bits),
                s.error_norm.map(f64::to_bits)
            );
        }
    }
}
