//! The release-tick lottery at the paper's second goal: 40 throws of the learner's goal-2
//! command with only the placement jitter on, sorted by r_c, with the release time and the
//! measured apex, under a pure zero-order hold (`--lag 0`) and under the default current
//! loop. With the hold the release falls on a control-tick boundary; with the 2^20-count
//! encoder of before issue #10 which of two ticks it was did not follow r_c monotonically
//! (the encoder-quantised velocity, Kd × one count per tick ≈ 0.24 N m, made the torque
//! sequence depend on r_c in steps), and one tick moved the apex by about 4 mm. With
//! today's motor-side encoder (2^17 · 100 counts) and placement alone, all 40 releases of
//! this command fall on the same tick (101.000 ms, apex x 149.3–149.9 mm): the lottery
//! needs μ's spread too (`tests/paper_reproduction.rs` guards it with both). With the
//! current loop the torque never jumps and the releases spread over the tick (measured, 40
//! throws: 100.064–100.116 ms, 21 distinct times; apex x 152.9–153.6 mm).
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
