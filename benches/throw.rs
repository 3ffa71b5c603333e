//! One throw of the `paper` preset without a trace (target: median ≤ 20 µs on the 2-core
//! reference machine, and in Python no more than one Gymnasium `Pendulum-v1` step, which
//! is about 9.5 µs there), and one with the full trace.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use throwlab::env::{ArmCommand, EnvConfig, NoisePreset, ThrowEnv, ThrowTrace};

fn throw(c: &mut Criterion) {
    let mut group = c.benchmark_group("throw");
    for preset in [
        NoisePreset::Paper,
        NoisePreset::Ideal,
        NoisePreset::NoisyCamera,
    ] {
        let mut config = EnvConfig::preset(preset);
        config.max_throws = u32::MAX;
        let mut env = ThrowEnv::new(config).unwrap();
        env.reset(Some(1));
        let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
        group.bench_function(format!("{preset}"), |b| {
            b.iter(|| black_box(env.step(black_box(cmd)).unwrap()))
        });
    }
    let config = EnvConfig {
        max_throws: u32::MAX,
        ..EnvConfig::default()
    };
    let mut env = ThrowEnv::new(config).unwrap();
    env.reset(Some(1));
    let mut trace = ThrowTrace::default();
    let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
    group.bench_function("paper-traced", |b| {
        b.iter(|| black_box(env.step_traced(black_box(cmd), &mut trace).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, throw);
criterion_main!(benches);
