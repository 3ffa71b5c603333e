//! Halving the integration step moves the measured apex by less than 1 µm (SPEC §4),
//! `paper` preset, fixed seed: the fixed-step RK4 (with the current loop's lag integrated
//! exactly) is converged at its default step.
//!
//! The encoder is set to 2^40 counts per revolution here. With the default 2^20 counts an
//! encoder reading is a step function of the angle, so a change of the arm's state by
//! 1e-9 rad can flip one count at one tick; that is a discontinuity of the physics, not an
//! integration error. Measured: with 2^20 counts one of these five commands flips a count
//! between 1 and 2 substeps and its apex moves by 0.75 mm (the release by 0.67 ms), while
//! 2 → 4 substeps moves it by 9e-9 m.

use throwlab_env::{ArmCommand, EnvConfig, ThrowEnv, ThrowStatus};

fn apexes(arm_substeps: u32, flight_step: f64) -> Vec<[f64; 2]> {
    let mut c = EnvConfig::default();
    c.sim.integrator.arm_substeps = arm_substeps;
    c.sim.integrator.flight_step = flight_step;
    c.sim.servo.encoder_counts_per_rev = 1 << 40;
    let mut env = ThrowEnv::new(c).unwrap();
    env.reset(Some(2024));
    let commands = [
        ArmCommand::new(-2400.0, 184.0, -0.1),
        ArmCommand::new(-2000.0, 200.0, -0.3),
        ArmCommand::new(-3000.0, 230.0, -0.2),
        ArmCommand::new(-1800.0, 150.0, -0.05),
        ArmCommand::new(-2600.0, 240.0, -0.4),
    ];
    commands
        .iter()
        .map(|&c| {
            let s = env.step(c).unwrap();
            assert_eq!(s.report.status, ThrowStatus::Measured, "{c:?}");
            s.report.measured_apex.unwrap()
        })
        .collect()
}

#[test]
fn halving_the_step_moves_the_measured_apex_by_less_than_a_micrometre() {
    let default = apexes(1, 0.01);
    let halved = apexes(2, 0.005);
    for (a, b) in default.iter().zip(&halved) {
        let d = (a[0] - b[0]).hypot(a[1] - b[1]);
        eprintln!("apex moved by {:.1} nm", d * 1e9);
        assert!(d < 1e-6, "apex moved by {d:e} m: {a:?} vs {b:?}");
    }
}
