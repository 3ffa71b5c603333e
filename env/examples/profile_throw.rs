//! A tight loop of `paper` throws for profilers (`perf record`), and a quick timer: it
//! prints the fastest and the median of 15 batches of 20,000 throws (the fastest batch is
//! the least disturbed by other load on a shared machine). `--preset NAME` picks another
//! preset. Speed targets are checked by the criterion bench `throw`, not by this program.
use throwlab_env::{ArmCommand, EnvConfig, MAX_THROWS, NoisePreset, ThrowEnv};
fn main() {
    let preset: NoisePreset = std::env::args()
        .skip_while(|a| a != "--preset")
        .nth(1)
        .map(|s| s.parse().expect("a preset name"))
        .unwrap_or(NoisePreset::Paper);
    let mut env = ThrowEnv::new(EnvConfig {
        max_throws: MAX_THROWS,
        ..EnvConfig::preset(preset)
    })
    .expect("valid");
    env.reset(Some(1));
    let n = 20_000;
    let mut acc = 0.0;
    let mut batches: Vec<f64> = (0..15)
        .map(|_| {
            let t = std::time::Instant::now();
            for _ in 0..n {
                acc += env
                    .step(ArmCommand::new(-2400.0, 184.0, -0.1))
                    .expect("valid")
                    .reward;
            }
            t.elapsed().as_secs_f64() / f64::from(n) * 1e6
        })
        .collect();
    batches.sort_by(f64::total_cmp);
    println!(
        "{preset}: fastest batch {:.2} us/throw, median {:.2} (checksum {acc})",
        batches[0], batches[7]
    );
}
