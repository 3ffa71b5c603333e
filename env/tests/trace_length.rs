//! How long a trace draws the arm (`ThrowTrace::arm_after_release`): by default 50 ms past
//! the release, to the command's settling with `f64::INFINITY`. A trace only observes, so
//! its length never changes the throw, and a shorter trace is a prefix of a longer one.

use throwlab_env::{
    ArmCommand, DEFAULT_ARM_AFTER_RELEASE, EnvConfig, NoisePreset, ThrowEnv, ThrowTrace,
};

const COMMAND: ArmCommand = ArmCommand {
    alpha: -2400.0,
    beta: 184.0,
    theta_s: -0.1,
};

/// A throw of `COMMAND` at seed 4 on `preset`, traced with `after` s past the release.
fn traced(preset: NoisePreset, after: f64) -> ThrowTrace {
    let mut env = ThrowEnv::new(EnvConfig::preset(preset)).unwrap();
    env.reset(Some(4));
    let mut trace = ThrowTrace {
        arm_after_release: after,
        ..ThrowTrace::default()
    };
    env.step_traced(COMMAND, &mut trace).unwrap();
    trace
}

fn last_tick(t: &ThrowTrace) -> f64 {
    *t.tick_time.last().expect("ticks were traced")
}

fn release_time(t: &ThrowTrace) -> f64 {
    t.report
        .unwrap()
        .release
        .expect("this command releases")
        .time
}

#[test]
fn default_trace_ends_the_follow_through_after_the_release() {
    for preset in [NoisePreset::Paper, NoisePreset::Ideal] {
        let t = traced(preset, DEFAULT_ARM_AFTER_RELEASE);
        let period = EnvConfig::preset(preset).sim.servo.control_period;
        let end = release_time(&t) + DEFAULT_ARM_AFTER_RELEASE;
        let last = last_tick(&t);
        assert!(
            last < end && last >= end - period - 1e-12,
            "{preset}: last tick {last} s, release + 50 ms = {end} s"
        );
    }
}

#[test]
fn infinite_follow_through_draws_the_arm_to_the_settling_after_the_command() {
    for preset in [NoisePreset::Paper, NoisePreset::Ideal] {
        let t = traced(preset, f64::INFINITY);
        let end = 2.0 * COMMAND.stop_time() + 0.1;
        let period = EnvConfig::preset(preset).sim.servo.control_period;
        let last = last_tick(&t);
        assert!(
            last < end && last >= end - period - 1e-12,
            "{preset}: last tick {last} s, settled at {end} s"
        );
    }
}

#[test]
fn trace_length_changes_neither_the_throw_nor_the_ticks_it_shares() {
    let long = traced(NoisePreset::Paper, f64::INFINITY);
    for after in [0.0, -1.0, f64::NAN, 0.01, DEFAULT_ARM_AFTER_RELEASE] {
        let short = traced(NoisePreset::Paper, after);
        assert_eq!(short.report, long.report, "after = {after}");
        assert!(short.tick_time.len() < long.tick_time.len());
        let n = short.tick_time.len();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&short.arm_angle), bits(&long.arm_angle[..n]));
        assert_eq!(bits(&short.torque), bits(&long.torque[..n]));
        assert_eq!(short.object_path, long.object_path);
        assert_eq!(short.camera_frames, long.camera_frames);
    }
}

#[test]
fn no_follow_through_stops_at_the_tick_of_the_release() {
    for after in [0.0, -1.0, f64::NAN] {
        let t = traced(NoisePreset::Paper, after);
        let period = EnvConfig::default().sim.servo.control_period;
        let last = last_tick(&t);
        let release = release_time(&t);
        assert!(
            last <= release && last >= release - period - 1e-12,
            "after = {after}: last tick {last} s, release {release} s"
        );
    }
}

#[test]
fn clearing_a_trace_keeps_its_follow_through() {
    let mut t = traced(NoisePreset::Paper, 0.02);
    t.clear();
    assert_eq!(t.arm_after_release, 0.02);
}
