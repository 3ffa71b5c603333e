//! Our PPO (tch) on the footing of SB3's (issue 13, part 3): the same environment defaults
//! (the `rl` action box, scaled observations, the ε reward, one throw per episode), the
//! hyper-parameters of `bindings/hyperparams/ppo.yml` ([`PpoConfig::default`]) and the
//! same evaluation as `bindings/examples/sb3_compare.py` (one deterministic throw at each
//! of 512 random goals in G, seeds disjoint from training; see
//! [`PolicyEvaluation`](throwlab_agents::learners::ppo::PolicyEvaluation)).
//!
//! ```sh
//! # with the environment of scripts/test-torch.sh (libtorch from the venv's torch wheel)
//! cargo run --release -p throwlab-agents --features torch --example ppo_compare -- \
//!     [--timesteps 200000] [--eval-throws 512] [--seed 0] [--json]
//! ```
//!
//! With `--json` the last output line is one JSON object: `median_error_mm`,
//! `p90_error_mm`, `miss_share`, `outside_actuator_share`, `training_throws`,
//! `wall_seconds`, `eval_throws`, `seed`.

use std::process::ExitCode;
use std::time::Instant;

use throwlab_agents::learners::ppo::{PpoConfig, train};

/// Evaluation goals: environments seeded 30000 + i (training uses seed ..10000).
const EVAL_SEED: u64 = 30_000;

struct Args {
    timesteps: u64,
    eval_throws: usize,
    seed: u64,
    json: bool,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        timesteps: 200_000,
        eval_throws: 512,
        seed: 0,
        json: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str, lo: u64, hi: u64| -> Result<u64, String> {
            let v = it.next().ok_or_else(|| format!("{name} needs a value"))?;
            let n: u64 = v
                .parse()
                .map_err(|_| format!("{name} must be an integer, got `{v}`"))?;
            if !(lo..=hi).contains(&n) {
                return Err(format!("{name} must be in {lo}..={hi}, got {n}"));
            }
            Ok(n)
        };
        match flag.as_str() {
            "--timesteps" => a.timesteps = value("--timesteps", 1, 100_000_000)?,
            "--eval-throws" => a.eval_throws = value("--eval-throws", 1, 65_536)? as usize,
            "--seed" => a.seed = value("--seed", 0, 9_999)?,
            "--json" => a.json = true,
            other => {
                return Err(format!(
                    "unknown argument `{other}`: use --timesteps N, --eval-throws N, --seed N, --json"
                ));
            }
        }
    }
    Ok(a)
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("ppo_compare: {e}");
            return ExitCode::from(2);
        }
    };
    let base = PpoConfig::default();
    let per_update = base.throws_per_update();
    let config = PpoConfig {
        updates: args.timesteps.div_ceil(per_update) as usize,
        seed: args.seed,
        ..base
    };
    let t0 = Instant::now();
    let policy = train(config);
    let wall = t0.elapsed().as_secs_f64();
    let e = policy.evaluate_random_goals(args.eval_throws, EVAL_SEED);
    println!(
        "tch-ppo seed {}: {} throws in {wall:.1} s; random goals: median {:.1} mm, p90 {:.1} mm, \
         misses {:.3}, outside h_M {:.3}",
        args.seed,
        policy.training_throws,
        e.median_error_mm,
        e.p90_error_mm,
        e.miss_share,
        e.outside_actuator_share
    );
    if args.json {
        let num = |x: f64| {
            if x.is_finite() {
                format!("{x}")
            } else {
                "null".to_owned()
            }
        };
        println!(
            "{{\"algo\": \"tch-ppo\", \"median_error_mm\": {}, \"p90_error_mm\": {}, \
             \"miss_share\": {}, \"outside_actuator_share\": {}, \"training_throws\": {}, \
             \"wall_seconds\": {wall:.2}, \"eval_throws\": {}, \"seed\": {}}}",
            num(e.median_error_mm),
            num(e.p90_error_mm),
            e.miss_share,
            e.outside_actuator_share,
            policy.training_throws,
            e.throws,
            args.seed
        );
    }
    ExitCode::SUCCESS
}
