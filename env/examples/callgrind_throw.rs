//! A fixed number of throws for instruction counting under
//! `valgrind --tool=callgrind` (repeatable on a loaded machine, unlike wall-clock time):
//! `callgrind_throw [--preset NAME] [--traced] [--varied] [--throws N]` throws the bench's command
//! (α, β, θs) = (−2400, 184, −0.1) (or, `--varied`, a fixed sequence of commands around it)
//! N times (default 2000), restarting the episode every
//! `MAX_THROWS` throws as `benches/throw.rs` does. The instructions of one throw are the
//! difference of two runs with different N, divided by the difference of N
//! (`scripts/count_throw.sh` does that).
use throwlab_env::{ArmCommand, EnvConfig, MAX_THROWS, NoisePreset, ThrowEnv, ThrowTrace};

fn arg(name: &str) -> Option<String> {
    std::env::args().skip_while(|a| a != name).nth(1)
}

fn main() {
    let preset: NoisePreset = arg("--preset")
        .map(|s| s.parse().expect("a preset name"))
        .unwrap_or(NoisePreset::Paper);
    let n: usize = arg("--throws").map_or(2000, |s| s.parse().expect("a count"));
    let traced = std::env::args().any(|a| a == "--traced");
    // `--varied`: a different command each throw (a fixed sequence around the bench's).
    let varied = std::env::args().any(|a| a == "--varied");
    let mut trace = ThrowTrace::default();
    let mut env = ThrowEnv::new(EnvConfig {
        max_throws: MAX_THROWS,
        ..EnvConfig::preset(preset)
    })
    .expect("valid");
    env.reset(Some(1));
    let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
    // A hash of every throw's measured apex and release bits: equal hashes, equal bits.
    let mut hash = 0u64;
    let mut mix = |x: f64| {
        hash = (hash ^ x.to_bits())
            .wrapping_mul(0x100_0000_01b3)
            .rotate_left(5)
    };
    for i in 0..n {
        let cmd = if varied {
            let u = |k: u64| ((i as u64 * 2_654_435_761 + k * 40_503) % 1000) as f64 / 1000.0;
            ArmCommand::new(
                -1800.0 - 1200.0 * u(1),
                150.0 + 90.0 * u(2),
                -0.05 - 0.35 * u(3),
            )
        } else {
            cmd
        };
        let step = if traced {
            env.step_traced(cmd, &mut trace)
        } else {
            env.step(cmd)
        }
        .expect("valid");
        let r = &step.report;
        mix(step.reward);
        r.measured_apex.into_iter().flatten().for_each(&mut mix);
        r.release.into_iter().for_each(|rel| mix(rel.time));
        if step.terminated || step.truncated {
            env.reset(None);
        }
    }
    println!("{preset}: {n} throws, bits hash {hash:016x}");
}
