//! Temporary probe: release time and apex vs mu for one command.
use throwlab_env::{ArmCommand, SimConfig, Simulator};
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (lag, a, b, t) = (args[0], args[1], args[2], args[3]);
    let mut c = SimConfig::default();
    c.motor.torque_lag = lag;
    c.camera.noise_std = 0.0;
    if let Ok(e) = std::env::var("ENC") {
        c.servo.encoder_counts_per_rev = e.parse().unwrap();
    }
    if let Ok(e) = std::env::var("DELAY") {
        c.servo.delay_ticks = e.parse().unwrap();
    }
    let mut sim = Simulator::new(c).unwrap();
    let cmd = ArmCommand::new(a, b, t);
    let mut rng = rand::rng();
    for k in 0..=30 {
        let mu = 0.3;
        let mut d = sim.nominal_disturbance();
        d.center_radius += (k as f64 - 15.0) * 1e-4;
        print!("rc {:.4} ", d.center_radius);
        let r = sim.throw(&cmd, &d, &mut rng, None);
        let rel = r.release.unwrap();
        println!(
            "mu {mu:.3} t {:.3} ms angle {:.4} vel {:.3} acc {:.1} apex {:?} sat {}",
            rel.time * 1e3,
            rel.angle,
            rel.angular_velocity,
            rel.angular_acceleration,
            r.true_apex
                .map(|p| [(p[0] * 1e4).round() / 10.0, (p[1] * 1e4).round() / 10.0]),
            r.saturated_ticks
        );
    }
}
