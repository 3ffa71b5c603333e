//! A tight loop of `paper` throws for profilers (`perf record`), and a quick timer: it
//! prints the fastest and the median of 15 batches of 20,000 throws (the fastest batch is
//! the least disturbed by other load on a shared machine). `--preset NAME` picks another
//! preset, `--traced` records a trace of every throw, `--throws N` sets the batch. Speed targets are checked by the
//! criterion bench `throw`, not by this program.
use throwlab_env::{ArmCommand, EnvConfig, MAX_THROWS, NoisePreset, ThrowEnv, ThrowTrace};
fn main() {
    let preset: NoisePreset = std::env::args()
        .skip_while(|a| a != "--preset")
        .nth(1)
        .map(|s| s.parse().expect("a preset name"))
        .unwrap_or(NoisePreset::Paper);
    let traced = std::env::args().any(|a| a == "--traced");
    let mut trace = ThrowTrace::default();
    let mut env = ThrowEnv::new(EnvConfig {
        max_throws: MAX_THROWS,
        ..EnvConfig::preset(preset)
    })
    .expect("valid");
    env.reset(Some(1));
    // `--throws N`: throws per batch (default 20,000; CI runs it with a few).
    let n: u32 = std::env::args()
        .skip_while(|a| a != "--throws")
        .nth(1)
        .map_or(20_000, |s| s.parse().expect("--throws needs a count"));
    let mut acc = 0.0;
    let mut batches: Vec<f64> = (0..15)
        .map(|_| {
            let t = std::time::Instant::now();
            for _ in 0..n {
                let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
                let step = if traced {
                    env.step_traced(cmd, &mut trace)
                } else {
                    env.step(cmd)
                };
                acc += step.expect("valid").reward;
            }
            t.elapsed().as_secs_f64() / f64::from(n) * 1e6
        })
        .collect();
    batches.sort_by(f64::total_cmp);
    let traced = if traced { " traced" } else { "" };
    println!(
        "{preset}{traced}: fastest batch {:.2} us/throw, median {:.2} (checksum {acc})",
        batches[0], batches[7]
    );
}
