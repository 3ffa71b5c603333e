//! The release-tick lottery at the paper's second goal: 40 throws of the learner's goal-2
//! command with only the placement jitter on, sorted by r_c, with the release time and the
//! measured apex, under a pure zero-order hold (`--lag 0`) and under the default current
//! loop. With the hold the release falls on a control-tick boundary, and which of two
//! ticks does not follow r_c monotonically; one tick moves the apex by about 4 mm. With the
//! current loop the torque never jumps: releases spread continuously (measured, 40 throws:
//! 99.4–100.6 ms) and the apexes no longer fall into clusters one tick apart (x 150.8 to
//! 156.4 mm). What is still not monotone in
//! r_c is the servo's: the encoder-quantised velocity estimate (Kd × one count per tick,
//! about 0.24 N m) makes the torque sequence, and so the release, depend on r_c in steps.
//! `cargo run --release -p throwlab-env --example release_tick_lottery [-- --lag SECONDS]`
use throwlab_env::{ArmCommand, EnvConfig, SimConfig, ThrowEnv};
fn main() {
    let mut sim = SimConfig::default();
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--lag") {
        sim.motor.torque_lag = args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .expect("--lag needs a time constant in seconds");
    }
    println!("torque_lag = {} s", sim.motor.torque_lag);
    sim.camera.noise_std = 0.0;
    sim.friction.mu_std = 0.0;
    let mut env = ThrowEnv::new(EnvConfig {
        sim,
        max_throws: 1000,
        ..EnvConfig::default()
    })
    .unwrap();
    env.reset(Some(12345));
    let c = ArmCommand::new(-2716.0, 224.4, -0.565);
    let mut rows = Vec::new();
    for _ in 0..40 {
        let r = env.step(c).unwrap().report;
        let rel = r.release.unwrap();
        rows.push((r.object_center_radius, rel.time, r.measured_apex.unwrap()));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (rc, t, a) in rows {
        println!(
            "rc {:.5} t {:.6} apex ({:.2}, {:.2}) mm",
            rc,
            t,
            a[0] * 1e3,
            a[1] * 1e3
        );
    }
}
