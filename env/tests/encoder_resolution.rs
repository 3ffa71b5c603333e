//! The encoder's resolution and the noise floor (issue #10, item 3).
//!
//! The PD compensator differentiates the quantised joint angle (SPEC §4), so its velocity
//! has a quantum of 2π/(counts · 1 ms) and the torque one of Kd times that: with 2^20
//! counts per joint revolution (the default before issue #10), 40 N m s/rad · 6.0e-3
//! rad/s = 0.24 N m. Near
//! the top corner of G the throwing condition h(t) crosses zero slowly, and that torque
//! quantum, which lands differently for every tiny change of the throw, moves the release
//! by up to a millisecond. The throw is then a jagged function of the command, and a
//! learner's converged command sits on a random tooth. With an encoder on the motor side
//! of a 1:100 gear (2^17 · 100 counts per joint revolution, today's default) the teeth
//! are a tenth as high. These tests guard that finding; docs/site/noise-floor.md
//! has the maps.

use rand::SeedableRng;
use rand::rngs::StdRng;
use throwlab_env::{ArmCommand, SimConfig, Simulator};

/// Release time (s) and true apex x (m) of the commands (−2647.34, β, −1.01453) for β
/// from 241.50 to 241.70 rad/s² in steps of 0.02, at the nominal μ and r_c, no noise.
fn scan(encoder_counts_per_rev: u64) -> Vec<(f64, f64)> {
    let mut config = SimConfig::default();
    config.servo.encoder_counts_per_rev = encoder_counts_per_rev;
    config.camera.noise_std = 0.0;
    let mut sim = Simulator::new(config).expect("valid config");
    let disturbance = sim.nominal_disturbance();
    let mut rng = StdRng::seed_from_u64(0);
    (0..=10)
        .map(|i| {
            let beta = 241.50 + 0.02 * f64::from(i);
            let report = sim.throw(
                &ArmCommand::new(-2647.34, beta, -1.01453),
                &disturbance,
                &mut rng,
                None,
            );
            let release = report.release.expect("the command releases").time;
            (release, report.true_apex.expect("the object flies")[0])
        })
        .collect()
}

/// Spread of the release times, s.
fn release_spread(points: &[(f64, f64)]) -> f64 {
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    hi - lo
}

/// Largest change of the apex x between neighbouring commands, m.
fn largest_step(points: &[(f64, f64)]) -> f64 {
    points
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_2_20_joint_encoder_makes_the_throw_jagged_in_the_command() {
    let points = scan(1 << 20);
    // Measured: apex steps up to 8.4 mm for Δβ = 0.02 rad/s², releases over 0.97 ms
    // (the smooth trend over the whole scan is 0.2 mm per step).
    let step = largest_step(&points);
    assert!(step > 3e-3, "largest apex step {:.2} mm", step * 1e3);
    let spread = release_spread(&points);
    assert!(spread > 0.5e-3, "release spread {:.3} ms", spread * 1e3);
}

#[test]
fn a_motor_side_encoder_behind_the_gear_makes_the_throw_nearly_smooth_in_the_command() {
    // The jaggedness shrinks with the quantum: measured 0.96 mm per step and releases
    // over 0.14 ms at 2^17 · 100 counts, 0.63 mm at 2^24, 0.19 mm (the trend) at 2^28.
    let coarse = largest_step(&scan(1 << 20));
    let points = scan((1 << 17) * 100);
    let step = largest_step(&points);
    assert!(step < 1.5e-3, "largest apex step {:.2} mm", step * 1e3);
    assert!(step < coarse / 5.0, "{step} against {coarse} at 2^20");
    let spread = release_spread(&points);
    assert!(spread < 0.25e-3, "release spread {:.3} ms", spread * 1e3);
}
