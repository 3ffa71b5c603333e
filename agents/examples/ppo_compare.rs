//! Our PPO (tch) on the footing of SB3's (issue 13, part 3): the same environment defaults
//! (the `rl` action box, scaled observations, the ε reward, one throw per episode), the
//! SB3 recipe of `bindings/hyperparams/ppo.yml` ([`PpoConfig::default`]; the hand recipe
//! it was tuned from is `--constant-lr --learning-rate 0.001 --log-std-init -1`) and the
//! same evaluation as `bindings/examples/sb3_compare.py` (one deterministic throw at each
//! of 512 random goals in G, seeds disjoint from training; see
//! [`PolicyEvaluation`](throwlab_agents::learners::ppo::PolicyEvaluation)).
//!
//! ```sh
//! # with the environment of scripts/test-torch.sh (libtorch from the venv's torch wheel)
//! cargo run --release -p throwlab-agents --features torch --example ppo_compare -- \
//!     [--timesteps 200000] [--eval-throws 512] [--seed 0] [--residual] \
//!     [--residual-bound B] [--linear-lr | --constant-lr] [--learning-rate X] [--epochs N] \
//!     [--minibatch N] [--log-std-init X] [--num-envs N] [--horizon N] [--clip X] \
//!     [--hidden N] [--eval-seed S] [--json]
//! ```
//!
//! `--residual` trains `ppo-residual` instead ([`PpoConfig::residual`], issue 14: the
//! policy's bounded correction added to the `model-inverse` command); `--residual-bound B`
//! (in (0, 1]) does so with the correction bound B instead of the default; `--linear-lr`
//! decays the learning rate linearly to 0 (the zoo's `lin_` schedule, the default) and
//! `--constant-lr` keeps it constant; `--learning-rate`,
//! `--epochs`, `--minibatch`, `--log-std-init`, `--num-envs`, `--horizon` (steps per env per
//! update), `--clip` and `--hidden` (units per hidden layer) override the recipe's values
//! (for ablations and tuning); `--eval-seed S` evaluates at the goals of seed S instead of
//! 30000: tune at the goals of seed 20000 (the SB3 tuner's), report at 30000. With `--json` the
//! last output line is one JSON object: `algo` (`tch-ppo` or `tch-ppo-residual`),
//! `median_error_mm`, `p90_error_mm`, `miss_share`, `outside_actuator_share`,
//! `training_throws`, `wall_seconds`, `eval_throws`, `seed`, `paper_goal_errors_mm` (the
//! median of 16 zero-shot first throws at each of the paper's goals, each in its own
//! episode).
//!
//! The flags' bounds are [`PpoConfig`]'s ranges (`throwlab_agents::learners::ppo::config`);
//! what only the whole configuration can refuse (e.g. `--num-envs` × `--horizon` over
//! `MAX_ROLLOUT_STEPS`) is refused by [`train`] before it runs: the message names the
//! field, exit status 2.

use std::process::ExitCode;
use std::time::Instant;

use throwlab_agents::learners::ppo::config::{
    LOG_STD_INIT_RANGE, MAX_EPOCHS, MAX_HIDDEN, MAX_HORIZON, MAX_MINIBATCH,
};
use throwlab_agents::learners::ppo::{PpoConfig, train};
// The evaluation is one vector env of `--eval-throws` environments: the same bound.
use throwlab_env::vector::MAX_NUM_ENVS;

/// Evaluation goals: environments seeded 30000 + i (training uses seed ..10000); tuning
/// uses 20000 (`--eval-seed`).
const EVAL_SEED: u64 = 30_000;

struct Args {
    timesteps: u64,
    eval_throws: usize,
    seed: u64,
    residual: bool,
    residual_bound: Option<f64>,
    linear_lr: Option<bool>,
    learning_rate: Option<f64>,
    epochs: Option<u64>,
    minibatch: Option<u64>,
    log_std_init: Option<f64>,
    num_envs: Option<u64>,
    horizon: Option<u64>,
    clip: Option<f64>,
    hidden: Option<u64>,
    eval_seed: u64,
    json: bool,
}

/// The next argument as a number in (0, 1].
fn fraction(it: &mut impl Iterator<Item = String>, name: &str) -> Result<f64, String> {
    let v = it.next().ok_or_else(|| format!("{name} needs a value"))?;
    let x: f64 = v
        .parse()
        .map_err(|_| format!("{name} must be a number, got `{v}`"))?;
    if !(x > 0.0 && x <= 1.0) {
        return Err(format!("{name} must be in (0, 1], got {x}"));
    }
    Ok(x)
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        timesteps: 200_000,
        eval_throws: 512,
        seed: 0,
        residual: false,
        residual_bound: None,
        linear_lr: None,
        learning_rate: None,
        epochs: None,
        minibatch: None,
        log_std_init: None,
        num_envs: None,
        horizon: None,
        clip: None,
        hidden: None,
        eval_seed: EVAL_SEED,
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
            "--eval-throws" => {
                a.eval_throws = value("--eval-throws", 1, MAX_NUM_ENVS as u64)? as usize
            }
            "--seed" => a.seed = value("--seed", 0, 9_999)?,
            "--json" => a.json = true,
            "--residual" => a.residual = true,
            "--linear-lr" => a.linear_lr = Some(true),
            "--constant-lr" => a.linear_lr = Some(false),
            "--learning-rate" => a.learning_rate = Some(fraction(&mut it, "--learning-rate")?),
            "--epochs" => a.epochs = Some(value("--epochs", 1, MAX_EPOCHS as u64)?),
            "--minibatch" => a.minibatch = Some(value("--minibatch", 1, MAX_MINIBATCH as u64)?),
            "--num-envs" => a.num_envs = Some(value("--num-envs", 1, MAX_NUM_ENVS as u64)?),
            "--horizon" => a.horizon = Some(value("--horizon", 1, MAX_HORIZON as u64)?),
            "--hidden" => a.hidden = Some(value("--hidden", 1, MAX_HIDDEN as u64)?),
            "--eval-seed" => a.eval_seed = value("--eval-seed", 10_000, u64::MAX / 2)?,
            "--clip" => a.clip = Some(fraction(&mut it, "--clip")?),
            "--log-std-init" => {
                let v = it.next().ok_or("--log-std-init needs a value")?;
                let x: f64 = v
                    .parse()
                    .map_err(|_| format!("--log-std-init must be a number, got `{v}`"))?;
                let (lo, hi) = LOG_STD_INIT_RANGE;
                if !(lo..=hi).contains(&x) {
                    return Err(format!("--log-std-init must be in [{lo}, {hi}], got {x}"));
                }
                a.log_std_init = Some(x);
            }
            "--residual-bound" => {
                a.residual = true;
                a.residual_bound = Some(fraction(&mut it, "--residual-bound")?);
            }
            other => {
                return Err(format!(
                    "unknown argument `{other}`: use --timesteps N, --eval-throws N, --seed N, \
                     --residual, --residual-bound B, --linear-lr, --constant-lr, --learning-rate X, --epochs N, \
                     --minibatch N, --log-std-init X, --num-envs N, --horizon N, --clip X, \
                     --hidden N, --eval-seed S, --json"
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
    let base = if args.residual {
        PpoConfig::residual()
    } else {
        PpoConfig::default()
    };
    let algo = if args.residual {
        "tch-ppo-residual"
    } else {
        "tch-ppo"
    };
    let shaped = PpoConfig {
        num_envs: args.num_envs.map_or(base.num_envs, |n| n as usize),
        horizon: args.horizon.map_or(base.horizon, |n| n as usize),
        ..base
    };
    let per_update = shaped.throws_per_update();
    let config = PpoConfig {
        updates: args.timesteps.div_ceil(per_update) as usize,
        seed: args.seed,
        log_std_init: args.log_std_init.unwrap_or(shaped.log_std_init),
        clip: args.clip.unwrap_or(shaped.clip),
        hidden: args.hidden.map_or(shaped.hidden, |h| h as i64),
        residual_bound: args.residual_bound.or(base.residual_bound),
        linear_lr_decay: args.linear_lr.unwrap_or(base.linear_lr_decay),
        learning_rate: args.learning_rate.unwrap_or(base.learning_rate),
        epochs: args.epochs.map_or(base.epochs, |e| e as usize),
        minibatch: args.minibatch.map_or(base.minibatch, |m| m as usize),
        ..shaped
    };
    let t0 = Instant::now();
    let policy = match train(config) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("ppo_compare: {e}");
            return ExitCode::from(2);
        }
    };
    let wall = t0.elapsed().as_secs_f64();
    // The paper's two goals, zero-shot: 16 first throws each (as sb3_compare.py's 10
    // episodes per goal, with more episodes).
    let evaluations = policy
        .evaluate_random_goals(args.eval_throws, args.eval_seed)
        .and_then(|e| {
            let paper = [[0.10, 0.30], [0.15, 0.35]]
                .into_iter()
                .map(|g| {
                    policy
                        .evaluate_at_goal(g, 16, args.eval_seed)
                        .map(|p| p.median_error_mm)
                })
                .collect::<Result<Vec<f64>, _>>()?;
            Ok((e, paper))
        });
    let (e, paper) = match evaluations {
        Ok(ev) => ev,
        Err(e) => {
            eprintln!("ppo_compare: {e}");
            return ExitCode::from(2);
        }
    };
    println!(
        "{algo} seed {}: {} throws in {wall:.1} s; random goals: median {:.1} mm, p90 {:.1} mm, \
         misses {:.3}, outside h_M {:.3}; paper goals (first throws): {:.1} / {:.1} mm",
        args.seed,
        policy.training_throws,
        e.median_error_mm,
        e.p90_error_mm,
        e.miss_share,
        e.outside_actuator_share,
        paper[0],
        paper[1]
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
            "{{\"algo\": \"{algo}\", \"median_error_mm\": {}, \"p90_error_mm\": {}, \
             \"miss_share\": {}, \"outside_actuator_share\": {}, \"training_throws\": {}, \
             \"wall_seconds\": {wall:.2}, \"eval_throws\": {}, \"seed\": {}, \
             \"eval_seed\": {}, \"paper_goal_errors_mm\": [{}, {}]}}",
            num(e.median_error_mm),
            num(e.p90_error_mm),
            e.miss_share,
            e.outside_actuator_share,
            policy.training_throws,
            e.throws,
            args.seed,
            args.eval_seed,
            num(paper[0]),
            num(paper[1])
        );
    }
    ExitCode::SUCCESS
}
