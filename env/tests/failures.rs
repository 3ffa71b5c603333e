//! Commands beyond the actuator saturate and lag (SPEC §4), and every failure kind of
//! SPEC §5–§6 is produced by some command or config.

use throwlab_env::{ArmCommand, EnvConfig, NoisePreset, ThrowEnv, ThrowStatus};

fn throw(config: EnvConfig, c: ArmCommand) -> throwlab_env::ThrowReport {
    let mut env = ThrowEnv::new(config).unwrap();
    env.reset(Some(11));
    env.step(c).unwrap().report
}

#[test]
fn a_command_beyond_the_torque_limit_saturates_and_lags() {
    let nominal = throw(EnvConfig::default(), ArmCommand::new(-2400.0, 184.0, -0.1));
    // β = 400 rad/s² needs ~31 N m, far above τmax = 18 N m (τmax/I ≈ 243 rad/s²).
    let beyond = throw(EnvConfig::default(), ArmCommand::new(-5000.0, 400.0, -0.1));
    assert!(beyond.outside_actuator_region && !nominal.outside_actuator_region);
    assert!(
        beyond.saturated_ticks > 3 * nominal.saturated_ticks.max(5),
        "saturated ticks: nominal {} beyond {}",
        nominal.saturated_ticks,
        beyond.saturated_ticks
    );
    assert!(
        beyond.max_tracking_error > 5.0 * nominal.max_tracking_error,
        "tracking error: nominal {} beyond {}",
        nominal.max_tracking_error,
        beyond.max_tracking_error
    );
    // The ideal preset tracks perfectly: no saturation, no lag.
    let ideal = throw(
        EnvConfig::preset(NoisePreset::Ideal),
        ArmCommand::new(-5000.0, 400.0, -0.1),
    );
    assert_eq!(ideal.saturated_ticks, 0);
    assert_eq!(ideal.max_tracking_error, 0.0);
}

#[test]
fn a_slow_rise_past_horizontal_slips() {
    let r = throw(EnvConfig::default(), ArmCommand::new(-30.0, 12.0, -0.2));
    assert_eq!(r.status, ThrowStatus::Slipped, "{r:?}");
    assert!(r.measured_apex.is_none() && r.error.is_none());
}

#[test]
fn a_tiny_motion_never_releases() {
    let r = throw(EnvConfig::default(), ArmCommand::new(-50.0, 1.0, -1.0));
    assert_eq!(r.status, ThrowStatus::NoRelease, "{r:?}");
}

#[test]
fn a_runaway_swing_hits_the_joint_limit() {
    let r = throw(EnvConfig::default(), ArmCommand::new(-400.0, 400.0, -0.1));
    assert_eq!(r.status, ThrowStatus::JointLimit, "{r:?}");
}

#[test]
fn a_camera_looking_elsewhere_is_out_of_view() {
    let mut c = EnvConfig::default();
    c.sim.camera.fov_x = [0.6, 0.9];
    let r = throw(c, ArmCommand::new(-2400.0, 184.0, -0.1));
    assert_eq!(r.status, ThrowStatus::OutOfView, "{r:?}");
    assert!(r.release.is_some() && r.true_apex.is_some());
}

#[test]
fn a_hopelessly_noisy_short_window_gives_a_bad_fit() {
    let mut c = EnvConfig {
        max_throws: 100,
        ..EnvConfig::default()
    };
    c.sim.camera.noise_std = 1.0;
    c.sim.camera.window = 0.004;
    c.sim.camera.min_frames = 3;
    let mut env = ThrowEnv::new(c).unwrap();
    env.reset(Some(2));
    let statuses: Vec<_> = (0..40)
        .map(|_| {
            env.step(ArmCommand::new(-2400.0, 184.0, -0.1))
                .unwrap()
                .report
                .status
        })
        .collect();
    assert!(statuses.contains(&ThrowStatus::BadFit), "{statuses:?}");
    assert!(statuses.contains(&ThrowStatus::Measured), "{statuses:?}");
}

#[test]
fn a_throw_without_measurement_gets_the_documented_reward_and_keeps_the_error() {
    // The default ε reward: −min(‖e‖/ε, clip), −clip without measurement.
    let mut env = ThrowEnv::new(EnvConfig::default()).unwrap();
    env.reset(Some(3));
    let ok = env.step(ArmCommand::new(-2400.0, 184.0, -0.1)).unwrap();
    let bad = env.step(ArmCommand::new(-50.0, 1.0, -1.0)).unwrap();
    assert!(bad.report.error_norm().is_none());
    assert_eq!(bad.reward, -throwlab_env::REWARD_CLIP);
    assert_eq!(bad.reward_metres(), throwlab_env::NO_MEASUREMENT_REWARD);
    assert_eq!(bad.observation[2..4], ok.observation[2..4]);
    let norm = ok.report.error_norm().unwrap();
    assert_eq!(ok.reward, -(norm / throwlab_env::GOAL_TOLERANCE).min(20.0));
    assert_eq!(ok.reward_metres(), -norm);

    // The metre reward, by name: −‖e‖, −1 without measurement.
    let c = EnvConfig {
        reward: throwlab_env::RewardMode::Metres,
        ..EnvConfig::default()
    };
    let mut env = ThrowEnv::new(c).unwrap();
    env.reset(Some(3));
    let ok_m = env.step(ArmCommand::new(-2400.0, 184.0, -0.1)).unwrap();
    let bad_m = env.step(ArmCommand::new(-50.0, 1.0, -1.0)).unwrap();
    assert_eq!(bad_m.reward, throwlab_env::NO_MEASUREMENT_REWARD);
    assert_eq!(ok_m.reward, -ok_m.report.error_norm().unwrap());
    // The reward form changes nothing else: same throw, same observation.
    assert_eq!(ok_m.report, ok.report);
    assert_eq!(ok_m.observation, ok.observation);
}
