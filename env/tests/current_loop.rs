//! The motor's current loop (SPEC §4, amended): the delivered torque lags the held
//! command, so the release is no longer pinned to control-tick boundaries; `torque_lag = 0`
//! is the former zero-order hold, bit for bit.

use throwlab_env::{
    ArmCommand, ArmScheme, EnvConfig, GoalSchedule, NoisePreset, ThrowEnv, ThrowTrace,
};

fn env_with_lag(lag: f64) -> ThrowEnv {
    let mut config = EnvConfig::preset(NoisePreset::Paper);
    config.sim.motor.torque_lag = lag;
    // The bits below were recorded with the encoder of that time (2^20 counts per joint
    // revolution; issue #10 moved the default to 2^17 · 100).
    config.sim.servo.encoder_counts_per_rev = 1 << 20;
    // ... and with the arm integrated by RK4, the scheme of that time (the closed form of
    // issue 28 is held to it by env/tests/arm_scheme.rs).
    config.sim.integrator.arm_scheme = ArmScheme::Rk4;
    config.goals = GoalSchedule::Fixed { goal: [0.15, 0.35] };
    config.max_throws = 10_000;
    ThrowEnv::new(config).expect("valid config")
}

const COMMANDS: [ArmCommand; 3] = [
    ArmCommand::new(-2400.0, 184.0, -0.1),
    ArmCommand::new(-2716.0, 224.4, -0.565),
    ArmCommand::new(-2914.4, 241.86, -0.8296),
];

/// (release time, measured apex x, y) as raw bits, three throws per command, seed 0.
fn bits(lag: f64) -> Vec<[u64; 3]> {
    let mut env = env_with_lag(lag);
    env.reset(Some(0));
    let mut out = Vec::new();
    for c in COMMANDS {
        for _ in 0..3 {
            let r = env.step(c).expect("valid command").report;
            let t = r.release.map_or(f64::NAN, |rel| rel.time);
            let a = r.measured_apex.unwrap_or([f64::NAN; 2]);
            out.push([t.to_bits(), a[0].to_bits(), a[1].to_bits()]);
        }
    }
    out
}

#[test]
fn zero_torque_lag_is_the_former_zero_order_hold_bit_for_bit() {
    // Recorded with `torque_lag = 0` right after the current loop landed, when the full
    // leaderboard and the paper reproduction were checked bit-identical to the simulator
    // without it (checksums in the commit message).
    let expected: [[u64; 3]; 9] = include!("data/zero_order_hold_bits.in");
    assert_eq!(bits(0.0), expected.to_vec());
}

/// Share of releases that fall within 1 µs after a control-tick boundary.
fn share_on_tick_boundaries(lag: f64) -> f64 {
    let mut env = env_with_lag(lag);
    env.reset(Some(3));
    let n = 300;
    let mut on_boundary = 0;
    for k in 0..n {
        let c = COMMANDS[k % 2];
        let r = env.step(c).expect("valid command").report;
        let t = r.release.expect("these commands release").time;
        let phase = t / 1e-3 - (t / 1e-3).floor();
        if phase * 1e-3 < 1e-6 {
            on_boundary += 1;
        }
    }
    f64::from(on_boundary) / n as f64
}

#[test]
fn release_tick_lottery_is_gone_with_the_current_loop() {
    // With the zero-order hold the torque step at a tick start tips the throwing condition,
    // so many releases sit exactly on a tick boundary; with the lag the torque is
    // continuous and releases spread over the tick.
    let hold = share_on_tick_boundaries(0.0);
    let lagged = share_on_tick_boundaries(0.5e-3);
    assert!(
        hold > 0.3,
        "zero-order hold: {hold} of releases on tick boundaries"
    );
    assert!(
        lagged < 0.05,
        "current loop: {lagged} of releases on tick boundaries"
    );
}

#[test]
fn delivered_torque_moves_at_most_the_lag_fraction_of_its_gap_per_tick() {
    let mut env = env_with_lag(0.5e-3);
    env.reset(Some(1));
    let mut trace = ThrowTrace::default();
    env.step_traced(COMMANDS[1], &mut trace)
        .expect("valid command");
    // Between tick starts the delivered torque moves by at most (1 − e^(−T/T_lag)) of the
    // gap to the command, which is bounded by 2 τmax: never the full step of a hold.
    let max_step = trace
        .torque
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let bound = 2.0 * 18.0 * (1.0 - (-1e-3f64 / 0.5e-3).exp());
    assert!(max_step <= bound + 1e-9, "torque step {max_step} N m");
}

/// Prints the bits of [`bits`] at lag 0 in the form of `data/zero_order_hold_bits.in`.
#[test]
#[ignore = "prints the data file of the zero-order-hold regression test"]
fn print_zero_order_hold_bits() {
    println!("[");
    for b in bits(0.0) {
        println!("    [{:#x}, {:#x}, {:#x}],", b[0], b[1], b[2]);
    }
    println!("]");
}
