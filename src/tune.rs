//! `throwlab tune`: tune a learner's settings on held-out seeds ([`throwlab::eval::tune`])
//! and write them to `eval/tuned/<scenario>/<learner>.toml`, with the trials as CSV
//! beside it (`<learner>.trials.csv`).

use std::path::PathBuf;

use throwlab::agents::learners::Registry;
use throwlab::env::NoisePreset;
use throwlab::eval::scenario::ScenarioKind;
use throwlab::eval::tune::{self, MAX_TRIALS, TUNING_SEEDS, TuneConfig};
use throwlab::eval::tuned::settings_file_toml;

use crate::error::CliError;
use crate::output::say;

/// Arguments of `throwlab tune`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct TuneArgs {
    /// Learner: one that has a search space (the help lists them).
    #[arg(long, help = tunable_help())]
    pub learner: String,
    /// Scenario.
    #[arg(long, default_value_t = tune::DEFAULT_SCENARIO, value_parser = crate::values::scenario())]
    pub scenario: ScenarioKind,
    /// Noise preset.
    #[arg(long, default_value_t = tune::DEFAULT_PRESET, value_parser = crate::values::preset())]
    pub preset: NoisePreset,
    /// Trials (trial 0 is the reference settings), 1..=MAX_TRIALS (the help gives it).
    #[arg(long, default_value_t = tune::DEFAULT_TRIALS, help = trials_help())]
    pub trials: usize,
    /// Tuning seeds `A..B`, both included; must be disjoint from the evaluation seeds (the
    /// help gives both).
    #[arg(long, default_value_t = seed_range_text(TUNING_SEEDS), help = seeds_help())]
    pub seeds: String,
    /// Seed of the sampler.
    #[arg(long, default_value_t = tune::DEFAULT_SAMPLER_SEED)]
    pub sampler_seed: u64,
    /// Settings file to write; default eval/tuned/<scenario>/<learner>.toml.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `--learner`'s help: the learners that have a search space, from the registry.
fn tunable_help() -> String {
    format!(
        "Learner: {}",
        Registry::builtin().tunable_names().join(", ")
    )
}

/// `--trials`' help, with [`MAX_TRIALS`].
fn trials_help() -> String {
    format!("Trials (trial 0 is the reference settings), 1..={MAX_TRIALS}")
}

/// `--seeds`' help, with [`TUNING_SEEDS`] and [`tune::EVALUATION_SEEDS`].
fn seeds_help() -> String {
    let eval = tune::EVALUATION_SEEDS;
    format!(
        "Tuning seeds `A..B`, both included ({} is {} seeds); must be disjoint from the \
         evaluation seeds {}..{}",
        seed_range_text(TUNING_SEEDS),
        TUNING_SEEDS[1] - TUNING_SEEDS[0] + 1,
        eval.start,
        eval.end - 1
    )
}

/// A seed range as `--seeds` takes it: `A..B`, both included.
fn seed_range_text([first, last]: [u64; 2]) -> String {
    format!("{first}..{last}")
}

fn parse_seeds(text: &str) -> Result<[u64; 2], CliError> {
    let bad = || CliError::SeedRange {
        given: text.to_owned(),
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let b = b.strip_prefix('=').unwrap_or(b);
    Ok([
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ])
}

pub fn run(args: TuneArgs) -> Result<(), CliError> {
    CliError::check_count("--trials", args.trials as u64, MAX_TRIALS as u64)?;
    let scenario = args.scenario;
    let config = TuneConfig {
        preset: args.preset,
        trials: args.trials,
        seeds: parse_seeds(&args.seeds)?,
        sampler_seed: args.sampler_seed,
        ..TuneConfig::new(&args.learner, scenario)
    };
    // The output is checked before the tuning: a user's path must be in a folder that
    // exists; the default one's folder (in the repository) is created.
    let out = match args.out {
        Some(out) => out,
        None => {
            let dir = PathBuf::from(format!("eval/tuned/{}", scenario.name()));
            std::fs::create_dir_all(&dir).map_err(CliError::io("create", &dir))?;
            dir.join(format!("{}.toml", args.learner))
        }
    };
    crate::output::output_file(&out)?;
    let t0 = std::time::Instant::now();
    let result = tune::tune(&config)?;
    let csv_name = out
        .with_extension("trials.csv")
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let header = tune::settings_file_header(&config, "`throwlab tune`", &csv_name);
    std::fs::write(&out, settings_file_toml(&result.chosen, &header))
        .map_err(CliError::io("write", &out))?;
    let csv = out.with_extension("trials.csv");
    std::fs::write(&csv, tune::trials_csv(&result)).map_err(CliError::io("write", &csv))?;
    say!(
        "{} on {} / {}, {} trials, seeds {}..{}: chosen trial {} — score {:.3}, throws to ε \
         IQM {:.1}, final error IQM {:.2} mm (reference: {:.3}, {:.1}, {:.2} mm); {} throws in \
         {:.1} s",
        args.learner,
        scenario.name(),
        config.preset.name(),
        config.trials,
        config.seeds[0],
        config.seeds[1],
        result.best.trial,
        result.best.score,
        result.best.throws_to_epsilon_iqm,
        result.best.final_error_mm_iqm,
        result.reference.score,
        result.reference.throws_to_epsilon_iqm,
        result.reference.final_error_mm_iqm,
        result.tuning_throws,
        t0.elapsed().as_secs_f64()
    );
    say!("wrote {} and {}", out.display(), csv.display());
    Ok(())
}
