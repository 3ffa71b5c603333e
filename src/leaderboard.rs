//! `throwlab leaderboard`: every learner × scenario × preset × seed (SPEC §11).
//!
//! The engine is [`throwlab::eval::leaderboard`]; this file parses the arguments, prints
//! the headline tables, writes the outputs and applies `--check` (CI runs
//! [`throwlab::eval::CHECK_COMMAND`]).

use std::path::PathBuf;

use throwlab::agents::model::ModelParams;
use throwlab::env::NoisePreset;
use throwlab::eval::leaderboard::{self, LeaderboardConfig, Thresholds};
use throwlab::eval::scenario::ScenarioKind;

use crate::error::CliError;
use crate::output::say;

/// Arguments of `throwlab leaderboard`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct LeaderboardArgs {
    /// Seeds per (learner, scenario, preset): seeds 0..N, N in 1..=MAX_SEEDS (the help
    /// gives it).
    #[arg(long, default_value_t = leaderboard::DEFAULT_SEEDS, help = seeds_help())]
    pub seeds: u64,
    /// Scenarios (comma-separated). Default: all.
    #[arg(long, value_delimiter = ',', value_parser = crate::values::scenario())]
    pub scenarios: Vec<ScenarioKind>,
    /// Noise presets (comma-separated).
    #[arg(long, value_delimiter = ',', value_parser = crate::values::preset(),
          default_values_t = leaderboard::DEFAULT_PRESETS)]
    pub presets: Vec<NoisePreset>,
    /// Learners (comma-separated). Default: every registered learner.
    #[arg(long, value_delimiter = ',')]
    pub learners: Vec<String>,
    /// Output folder (leaderboard.md, .json, .csv, figures/, index.html).
    #[arg(long, default_value = "out/leaderboard")]
    pub out: PathBuf,
    /// Check the results against a thresholds file (e.g. leaderboard-thresholds.toml, as
    /// CI does); exit non-zero naming every learner and metric past its limit.
    #[arg(long)]
    pub check: Option<PathBuf>,
    /// Episodes run elsewhere, one EpisodeLog as JSON per line (e.g. from
    /// `bindings/examples/sb3_compare.py --episodes`), ranked beside the Rust learners on
    /// their scenario and preset (which must be part of the run). Repeatable.
    /// Each episode is replayed in the simulator (its commands, scenario, preset and seed)
    /// and refused when what it records is not what the simulator measures.
    #[arg(long)]
    pub external: Vec<PathBuf>,
    /// Rank external episodes that do not replay (recorded with another simulator
    /// version), re-derived only (goals, error from goal and apex, violation from command
    /// and h_M) and marked † in every table.
    #[arg(long)]
    pub unverified_external: bool,
    /// Accept external episodes on seeds outside the run's 0..N (e.g. sb3_compare.py's
    /// 10000 + seed); the tables say which seeds each such cell covers.
    #[arg(long)]
    pub external_any_seed: bool,
    /// A learner settings file (TOML: one table named after the learner, e.g. `[spsa]`,
    /// see `throwlab::agents::learners::settings`); used for that learner on every
    /// scenario instead of its tuned or reference settings. Repeatable, one per learner.
    #[arg(long = "learner-config")]
    pub learner_config: Vec<PathBuf>,
    /// Run every learner with its reference settings, ignoring the committed tuned
    /// settings in eval/tuned/.
    #[arg(long)]
    pub reference_settings: bool,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Write only the web page (OUT/index.html) from a leaderboard.json written before (and
    /// the figures/ beside it), without running anything: for a board whose run is long
    /// to repeat (e.g. docs/leaderboard-peers). The run's arguments are ignored.
    #[arg(long, value_name = "LEADERBOARD_JSON")]
    pub render_from: Option<PathBuf>,
    /// Skip the stratified-bootstrap confidence intervals (null in the JSON, "–" in the
    /// tables); the IQMs stay. For timing the bootstrap.
    #[arg(long)]
    pub no_statistics: bool,
}

/// `--seeds`' help, with [`leaderboard::MAX_SEEDS`].
fn seeds_help() -> String {
    format!(
        "Seeds per (learner, scenario, preset): seeds 0..N, N in 1..={} (MAX_SEEDS)",
        leaderboard::MAX_SEEDS
    )
}

pub fn run(args: LeaderboardArgs) -> Result<(), CliError> {
    if let Some(json) = &args.render_from {
        let board = leaderboard::Leaderboard::render_from(json, &args.out)?;
        say!(
            "{} cells of {} learners from {}; wrote {}",
            board.cells.len(),
            board.learners.len(),
            json.display(),
            args.out.join(leaderboard::html::HTML_FILE).display()
        );
        return Ok(());
    }
    CliError::check_count("--seeds", args.seeds, leaderboard::MAX_SEEDS)?;
    let defaults = LeaderboardConfig::default();
    let scenarios = if args.scenarios.is_empty() {
        defaults.scenarios.clone()
    } else {
        args.scenarios.clone()
    };
    let presets = if args.presets.is_empty() {
        defaults.presets.clone()
    } else {
        args.presets.clone()
    };
    let learners = if args.learners.is_empty() {
        defaults.learners.clone()
    } else {
        args.learners.clone()
    };
    let thresholds = args
        .check
        .as_ref()
        .map(|p| Thresholds::load(p))
        .transpose()?;
    let mut external = Vec::new();
    for path in &args.external {
        external.extend(leaderboard::read_external_episodes(path)?);
    }
    let settings = args
        .learner_config
        .iter()
        .map(|p| crate::read_settings(p))
        .collect::<Result<Vec<_>, _>>()?;
    let config = LeaderboardConfig {
        learners,
        scenarios,
        presets,
        seeds: args.seeds,
        params: ModelParams::default(),
        progress: !args.quiet,
        external,
        unverified_external: args.unverified_external,
        external_any_seed: args.external_any_seed,
        statistics: !args.no_statistics,
        settings,
        tuned: !args.reference_settings,
        ..defaults
    };
    crate::output::output_folder(&args.out)?;
    let board = leaderboard::run(&config)?;
    board.write(&args.out)?;
    for (sc, p) in board
        .scenarios
        .iter()
        .flat_map(|s| board.presets.iter().map(move |p| (s.clone(), p.clone())))
        .take(1)
    {
        say!("{sc} / {p}, {} seeds:", board.seeds);
        crate::output::write_stdout(format_args!("{}", board.markdown_cell_table(&sc, &p)));
    }
    say!(
        "\n{} episodes in {:.1} s on {} threads; wrote {}",
        board.episodes(),
        board.wall_seconds,
        board.threads,
        args.out.join("leaderboard.md").display()
    );
    if let (Some(t), Some(file)) = (thresholds, &args.check) {
        let failures = leaderboard::check(&board, &t);
        if failures.is_empty() {
            say!("thresholds: all {} learners pass", board.learners.len());
        } else {
            for f in &failures {
                eprintln!("threshold failed: {f}");
            }
            let file = file.display().to_string();
            return Err(CliError::ThresholdsFailed {
                failed: failures.len(),
                command: t.check.command(&file),
                file,
            });
        }
    }
    Ok(())
}
