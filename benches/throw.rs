//! One throw of the `paper` preset without a trace (issue 28's target: median ≤ 4 µs on the
//! 2-core reference machine; `throw/ideal` ≤ 1.5 µs), the other presets, `paper-rk4` (the
//! arm by RK4, `integrator.arm_scheme = "rk4"`, the scheme before issue 28), and traced
//! throws: `paper-traced` with the
//! default trace (the arm drawn 50 ms past the release; issue #10's target ≤ 3× `paper`),
//! `paper-traced-full` with the arm drawn to the command's settling
//! (`arm_after_release = ∞`).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use throwlab::env::{
    ArmCommand, ArmScheme, EnvConfig, MAX_THROWS, NoisePreset, Step, ThrowEnv, ThrowTrace,
};

/// Starts a new episode after the last throw of one (every `MAX_THROWS` throws: the
/// cost of a reset is spread over a million throws).
fn restart_if_over(env: &mut ThrowEnv, s: Step) -> Step {
    if s.terminated || s.truncated {
        env.reset(None);
    }
    s
}

fn throw(c: &mut Criterion) {
    let mut group = c.benchmark_group("throw");
    for preset in [
        NoisePreset::Paper,
        NoisePreset::Ideal,
        NoisePreset::NoisyCamera,
    ] {
        let mut config = EnvConfig::preset(preset);
        config.max_throws = MAX_THROWS;
        let mut env = ThrowEnv::new(config).unwrap();
        env.reset(Some(1));
        let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
        group.bench_function(format!("{preset}"), |b| {
            b.iter(|| {
                let s = env.step(black_box(cmd)).unwrap();
                black_box(restart_if_over(&mut env, s))
            })
        });
    }
    // The reference scheme (RK4 on every tick, the simulator before issue 28).
    let mut config = EnvConfig::preset(NoisePreset::Paper);
    config.max_throws = MAX_THROWS;
    config.sim.integrator.arm_scheme = ArmScheme::Rk4;
    let mut env = ThrowEnv::new(config).unwrap();
    env.reset(Some(1));
    let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
    group.bench_function("paper-rk4", |b| {
        b.iter(|| {
            let s = env.step(black_box(cmd)).unwrap();
            black_box(restart_if_over(&mut env, s))
        })
    });
    let config = EnvConfig {
        max_throws: MAX_THROWS,
        ..EnvConfig::default()
    };
    let mut env = ThrowEnv::new(config).unwrap();
    env.reset(Some(1));
    let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
    for (name, arm_after_release) in [
        ("paper-traced", ThrowTrace::default().arm_after_release),
        ("paper-traced-full", f64::INFINITY),
    ] {
        let mut trace = ThrowTrace {
            arm_after_release,
            ..ThrowTrace::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let s = env.step_traced(black_box(cmd), &mut trace).unwrap();
                black_box(restart_if_over(&mut env, s))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, throw);
criterion_main!(benches);
