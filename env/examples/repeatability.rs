//! Apex repeatability of the `paper` preset: the spread of the measured apex over repeated
//! identical commands, split by noise source. `cargo run --release -p throwlab-env
//! --example repeatability [-- --throws N]` (default 400 per command and source). The
//! noise-floor page's table (docs/site/noise-floor.md) comes from this program; the commands are
//! the ones `virtual-goal` converges to on seed 0 of the paper scenario (throws 17 and 32
//! of `throwlab reproduce`).

use throwlab_env::{ArmCommand, EnvConfig, SimConfig, ThrowEnv};

fn spread(sim: SimConfig, command: ArmCommand, throws: u32) -> (f64, f64, f64, usize) {
    let config = EnvConfig {
        sim,
        max_throws: throws,
        ..EnvConfig::default()
    };
    let mut env = ThrowEnv::new(config).expect("valid config");
    env.reset(Some(12345));
    let apexes: Vec<[f64; 2]> = (0..throws)
        .filter_map(|_| {
            env.step(command)
                .expect("valid command")
                .report
                .measured_apex
        })
        .collect();
    let n = apexes.len() as f64;
    let mean = [
        apexes.iter().map(|a| a[0]).sum::<f64>() / n,
        apexes.iter().map(|a| a[1]).sum::<f64>() / n,
    ];
    let sd = |k: usize| {
        (apexes.iter().map(|a| (a[k] - mean[k]).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    let radial: Vec<f64> = apexes
        .iter()
        .map(|a| (a[0] - mean[0]).hypot(a[1] - mean[1]))
        .collect();
    let within = radial.iter().filter(|&&r| r <= 0.005).count() as f64 / n;
    (sd(0) * 1e3, sd(1) * 1e3, within, apexes.len())
}

fn main() {
    let throws: u32 = std::env::args()
        .skip_while(|a| a != "--throws")
        .nth(1)
        .map_or(400, |s| s.parse().expect("--throws needs a count"));
    let commands = [
        (
            "goal 1 (0.10, 0.30)",
            ArmCommand::new(-2546.0, 202.1, -0.276),
        ),
        (
            "goal 2 (0.15, 0.35)",
            ArmCommand::new(-2708.8, 223.5, -0.550),
        ),
    ];
    println!("| command | sources | sd x (mm) | sd y (mm) | share within 5 mm of the mean |");
    println!("|---|---|---|---|---|");
    for (name, c) in commands {
        let paper = SimConfig::default();
        let mut camera_only = paper;
        camera_only.friction.mu_std = 0.0;
        camera_only.object.placement_std = 0.0;
        let mut friction_only = paper;
        friction_only.camera.noise_std = 0.0;
        friction_only.object.placement_std = 0.0;
        let mut placement_only = paper;
        placement_only.camera.noise_std = 0.0;
        placement_only.friction.mu_std = 0.0;
        for (label, sim) in [
            ("all (paper preset)", paper),
            ("friction mu only", friction_only),
            ("placement r_c only", placement_only),
            ("camera only", camera_only),
        ] {
            let (sx, sy, within, n) = spread(sim, c, throws);
            println!("| {name} | {label} | {sx:.2} | {sy:.2} | {within:.2} (n = {n}) |");
        }
    }
}
