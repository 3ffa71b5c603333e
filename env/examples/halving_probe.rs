//! Convergence of the arm integration: measured apex, release time and release angle of the
//! five commands of `tests/integration_step.rs` with 1, 2, 4, 8 and 16 arm substeps per
//! tick. The numbers behind `COULOMB_SMOOTHING_SPEED`. `cargo run --release -p
//! throwlab-env --example halving_probe`
use throwlab_env::{ArmCommand, EnvConfig, ThrowEnv};
fn main() {
    let commands = [
        ArmCommand::new(-2400.0, 184.0, -0.1),
        ArmCommand::new(-2000.0, 200.0, -0.3),
        ArmCommand::new(-3000.0, 230.0, -0.2),
        ArmCommand::new(-1800.0, 150.0, -0.05),
        ArmCommand::new(-2600.0, 240.0, -0.4),
    ];
    for sub in [1u32, 2, 4, 8, 16] {
        let mut c = EnvConfig::default();
        c.sim.integrator.arm_substeps = sub;
        c.sim.integrator.flight_step = 0.005;
        let mut env = ThrowEnv::new(c).unwrap();
        env.reset(Some(2024));
        let v: Vec<String> = commands
            .iter()
            .map(|&cmd| {
                let r = env.step(cmd).unwrap().report;
                let a = r.measured_apex.unwrap();
                let rel = r.release.unwrap();
                format!(
                    "({:.9},{:.9}) t={:.9} th={:.10}",
                    a[0] * 1e3,
                    a[1] * 1e3,
                    rel.time,
                    rel.angle
                )
            })
            .collect();
        println!("sub {sub}: {}", v.join(" | "));
    }
}
