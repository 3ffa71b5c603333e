//! How the flight step moves the apex: the measured and the true apex at flight steps of
//! 5–50 ms (the most `IntegratorConfig::flight_step` allows) against a 1.25 ms reference,
//! for three commands, with and without 4 m/s wind, every random quantity off. The numbers
//! behind the default of `IntegratorConfig::flight_step`. `cargo run --release -p
//! throwlab-env --example flight_step_study`
use throwlab_env::{ArmCommand, EnvConfig, SimConfig, ThrowEnv};
fn main() {
    for cmd in [
        ArmCommand::new(-2400.0, 184.0, -0.1),
        ArmCommand::new(-2716.0, 224.4, -0.565),
        ArmCommand::new(-3000.0, 240.0, -0.9),
    ] {
        let apex = |h: f64, wind: f64| {
            let mut sim = SimConfig::default();
            sim.camera.noise_std = 0.0;
            sim.friction.mu_std = 0.0;
            sim.object.placement_std = 0.0;
            sim.air.wind_std = wind;
            sim.integrator.flight_step = h;
            let mut env = ThrowEnv::new(EnvConfig {
                sim,
                ..EnvConfig::default()
            })
            .unwrap();
            env.reset(Some(3));
            let r = env.step(cmd).unwrap().report;
            (
                r.measured_apex.unwrap(),
                r.true_apex.unwrap(),
                r.camera_frames,
            )
        };
        for wind in [0.0, 4.0] {
            let (m0, t0, _) = apex(0.00125, wind);
            for h in [0.005, 0.01, 0.02, 0.04, 0.05] {
                let (m, t, n) = apex(h, wind);
                println!(
                    "wind {wind} h {h}: measured dx {:.2e} dy {:.2e} true dx {:.2e} dy {:.2e} frames {n}",
                    m[0] - m0[0],
                    m[1] - m0[1],
                    t[0] - t0[0],
                    t[1] - t0[1]
                );
            }
        }
    }
}
