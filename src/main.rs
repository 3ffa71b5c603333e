//! The `throwlab` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod error;
mod floor;
mod leaderboard;
mod output;
#[cfg(test)]
mod parse_fuzz;
mod reproduce;
mod tune;
mod values;
use error::CliError;
use output::say;
use throwlab::env::{ArmCommand, EnvConfig, GoalSchedule, NoisePreset, ThrowEnv, ThrowTrace};
use throwlab::eval::scenario::ScenarioKind;

#[derive(Parser)]
#[command(
    name = "throwlab",
    version,
    about = "Learning to throw with a one-joint robot arm"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Throw one command (α, β, θs) and print the throw report.
    Throw(ThrowArgs),
    /// Rerun the paper's experiment (or another scenario) with a learner, print the
    /// per-throw table and the metrics, and write figures and data.
    Reproduce(ReproduceArgs),
    /// Run every learner on every scenario and preset over many seeds; write the ranked
    /// table (Markdown, JSON, CSV) and figures.
    Leaderboard(leaderboard::LeaderboardArgs),
    /// Write instances of the learner's inverse problem (eq. 19) with our solutions as
    /// JSON, for `benches/peers/slsqp_compare.py`.
    NlpInstances(NlpInstancesArgs),
    /// Converge a learner at each goal of a grid over the goal region, repeat its command
    /// and map the noise floor: the share of throws within 5 mm of their own mean and the
    /// sd in x and y (floor.svg, floor.csv, floor.json).
    Floor(floor::FloorArgs),
    /// Tune a learner's settings on held-out seeds (random search with successive
    /// halving) and write them to eval/tuned/<scenario>/<learner>.toml.
    Tune(tune::TuneArgs),
}

/// The most instances `throwlab nlp-instances --count` writes.
const MAX_INSTANCES: u64 = 100_000;

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct NlpInstancesArgs {
    /// Number of instances, 1..=100000 (MAX_INSTANCES).
    #[arg(long, default_value_t = 100)]
    count: u64,
    /// Seed of the instance generator.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    /// Output JSON file, in a folder that exists [default: out/nlp-instances.json, its
    /// folder created].
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct ReproduceArgs {
    /// Scenario.
    #[arg(long, default_value = "paper", value_parser = values::scenario())]
    scenario: ScenarioKind,
    /// Learner, e.g. virtual-goal, virtual-goal-nolimits, model-inverse.
    #[arg(long, default_value = throwlab::agents::learners::builtin::VIRTUAL_GOAL.name)]
    learner: String,
    /// Noise preset.
    #[arg(long, default_value = "paper", value_parser = values::preset())]
    preset: NoisePreset,
    /// A learner settings file (TOML, e.g. `[spsa]` with some of its fields); default: the
    /// committed tuned settings of the learner on the scenario, else its reference ones.
    #[arg(long = "learner-config")]
    learner_config: Option<PathBuf>,
    /// Ignore the committed tuned settings (eval/tuned/) and run the reference settings.
    #[arg(long, conflicts_with = "learner_config")]
    reference_settings: bool,
    /// Seed of the single episode shown in the table and figures.
    #[arg(long, default_value_t = 0, conflicts_with = "seeds")]
    seed: u64,
    /// Run seeds 0..N for the metrics (the table and figures show seed 0); N is
    /// 1..=100000 (MAX_SEEDS).
    #[arg(long)]
    seeds: Option<u64>,
    /// Output folder for figures (SVG) and per-throw data (CSV, JSON).
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
}

// The numbers take hyphen values: `-1e-300` is a value, not a flag (clap's
// `allow_negative_numbers` does not see signed exponents as numbers).
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct ThrowArgs {
    /// Jerk α, rad/s³ (< 0).
    #[arg(long, allow_hyphen_values = true)]
    alpha: f64,
    /// Initial angular acceleration β, rad/s² (> 0).
    #[arg(long, allow_hyphen_values = true)]
    beta: f64,
    /// Start angle θs, rad (−π/2 < θs < 0).
    #[arg(long = "theta-s", allow_hyphen_values = true)]
    theta_s: f64,
    /// Noise preset.
    #[arg(long, default_value = "paper", value_parser = values::preset())]
    preset: NoisePreset,
    /// A TOML config file (its `preset` key, if any, wins over --preset).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Seed of the environment's RNG.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Goal (x, y) in metres, for the error; default the paper's first goal.
    #[arg(long, num_args = 2, value_names = ["X", "Y"], allow_hyphen_values = true)]
    goal: Option<Vec<f64>>,
    /// Draw the throw as SVG into this file.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Print the report as one JSON object instead of plain words.
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    let result = run(Cli::parse().command);
    // Standard output failing for another reason than a closed pipe (see `output`).
    let result = result.and_then(|()| output::stdout_error().map_or(Ok(()), Err));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // Every message bounded, whatever it echoes (issue 24 item 9).
            eprintln!("error: {}", throwlab::env::clip_message(&error.to_string()));
            ExitCode::FAILURE
        }
    }
}

/// Runs one parsed command (what `main` does between parsing and reporting).
fn run(command: Command) -> Result<(), CliError> {
    match command {
        Command::Throw(args) => throw(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Leaderboard(args) => leaderboard::run(args),
        Command::NlpInstances(args) => nlp_instances(args),
        Command::Floor(args) => floor::run(args),
        Command::Tune(args) => tune::run(args),
    }
}

fn nlp_instances(args: NlpInstancesArgs) -> Result<(), CliError> {
    CliError::check_count("--count", args.count, MAX_INSTANCES)?;
    let out_path = match args.out {
        Some(path) => path,
        None => {
            std::fs::create_dir_all("out").map_err(CliError::io("create", "out"))?;
            PathBuf::from("out/nlp-instances.json")
        }
    };
    output::output_file(&out_path)?;
    let instances = throwlab::agents::inverse::benchmark_instances(args.count as usize, args.seed);
    let file = std::fs::File::create(&out_path).map_err(CliError::io("write", &out_path))?;
    let mut out = std::io::BufWriter::new(file);
    serde_json::to_writer_pretty(&mut out, &instances)?;
    std::io::Write::flush(&mut out).map_err(CliError::io("write", &out_path))?;
    say!(
        "wrote {} instances to {}",
        instances.len(),
        out_path.display()
    );
    Ok(())
}

/// Reads and validates a learner settings file (`--learner-config`).
fn read_settings(
    path: &std::path::Path,
) -> Result<throwlab::agents::learners::LearnerSettings, CliError> {
    let text = std::fs::read_to_string(path).map_err(CliError::io("read", path))?;
    Ok(throwlab::eval::tuned::parse_settings_file(&text, &path.display().to_string())?.settings)
}

/// The environment config of `--preset` and `--config`: the file's keys override the
/// preset's fields, and the file's own `preset` key, if any, wins over `--preset`.
pub(crate) fn load_config(
    preset: NoisePreset,
    file: Option<&PathBuf>,
) -> Result<EnvConfig, CliError> {
    let Some(path) = file else {
        return Ok(EnvConfig::preset(preset));
    };
    let text = std::fs::read_to_string(path).map_err(CliError::io("read", path))?;
    let mut table: toml::Table =
        text.parse()
            .map_err(|e: toml::de::Error| throwlab::env::ConfigError::Toml {
                message: e.to_string(),
            })?;
    table
        .entry("preset")
        .or_insert_with(|| toml::Value::String(preset.to_string()));
    Ok(EnvConfig::from_toml_str(&table.to_string())?)
}

fn throw(args: ThrowArgs) -> Result<(), CliError> {
    let mut config = load_config(args.preset, args.config.as_ref())?;
    if let Some(g) = &args.goal {
        config.goals = GoalSchedule::Fixed { goal: [g[0], g[1]] };
    }
    let mut env = ThrowEnv::new(config)?;
    env.reset(Some(args.seed));
    let command = ArmCommand::new(args.alpha, args.beta, args.theta_s);
    let mut trace = ThrowTrace::default();
    let step = env.step_traced(command, &mut trace)?;
    let r = &step.report;
    if let Some(path) = &args.svg {
        let svg = throwlab::env::render_svg(&trace, 800, 700)?;
        std::fs::write(path, svg).map_err(CliError::io("write", path))?;
    }
    if args.json {
        let mut value = serde_json::to_value(r)?;
        value["reward"] = serde_json::json!(step.reward);
        value["error_norm"] = serde_json::json!(r.error_norm());
        say!("{value}");
        return Ok(());
    }
    let mm = |v: [f64; 2]| format!("({:.2}, {:.2}) mm", v[0] * 1e3, v[1] * 1e3);
    say!(
        "command: alpha = {} rad/s^3, beta = {} rad/s^2, theta_s = {} rad",
        r.command.alpha,
        r.command.beta,
        r.command.theta_s
    );
    say!("status: {}", r.status);
    match &r.release {
        Some(rel) => say!(
            "release: t = {:.4} s, angle = {:.4} rad, speed = {:.3} rad/s ({:.3} m/s), at {}",
            rel.time,
            rel.angle,
            rel.angular_velocity,
            rel.speed(),
            mm(rel.position)
        ),
        None => say!("release: none"),
    }
    match r.measured_apex {
        Some(a) => say!(
            "measured apex: {} from {} camera frames",
            mm(a),
            r.camera_frames
        ),
        None => say!("measured apex: none ({} camera frames)", r.camera_frames),
    }
    if let Some(a) = r.true_apex {
        say!("true apex: {}", mm(a));
    }
    say!("goal: {}", mm(r.goal));
    match (r.error, r.error_norm()) {
        (Some(e), Some(n)) => say!(
            "error: {} (|e| = {:.2} mm), reward {:.5}",
            mm(e),
            n * 1e3,
            step.reward
        ),
        _ => say!("error: none, reward {}", step.reward),
    }
    say!(
        "servo: {} saturated ticks, max tracking error {:.3} mrad, {} the actuator region",
        r.saturated_ticks,
        r.max_tracking_error * 1e3,
        if r.outside_actuator_region {
            "OUTSIDE"
        } else {
            "inside"
        }
    );
    say!(
        "friction mu = {:.4}, wind = {:.3} m/s",
        r.friction_coefficient,
        r.wind
    );
    Ok(())
}
