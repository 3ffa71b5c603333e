//! `throwlab leaderboard`: every learner × scenario × preset × seed (SPEC §11).
//!
//! The engine is [`throwlab::agents::leaderboard`]; this file parses the arguments, prints
//! the headline tables, writes the outputs and applies `--check`.

use std::path::PathBuf;

use throwlab::agents::leaderboard::{self, LeaderboardConfig, Thresholds};
use throwlab::agents::learners::LEARNER_NAMES;
use throwlab::agents::model::ModelParams;
use throwlab::agents::scenario::ScenarioKind;
use throwlab::env::NoisePreset;

/// Arguments of `throwlab leaderboard`.
#[derive(clap::Args)]
pub struct LeaderboardArgs {
    /// Seeds per (learner, scenario, preset): seeds 0..N.
    #[arg(long, default_value_t = 32)]
    pub seeds: u64,
    /// Scenarios (comma-separated): paper, random-goal, juggle, storage. Default: all.
    #[arg(long, value_delimiter = ',')]
    pub scenarios: Vec<String>,
    /// Noise presets (comma-separated). Default: paper, windy, noisy-camera.
    #[arg(long, value_delimiter = ',')]
    pub presets: Vec<String>,
    /// Learners (comma-separated). Default: every registered learner.
    #[arg(long, value_delimiter = ',')]
    pub learners: Vec<String>,
    /// Output folder (leaderboard.md, .json, .csv, figures/).
    #[arg(long, default_value = "out/leaderboard")]
    pub out: PathBuf,
    /// Check the results against a thresholds file (e.g. leaderboard-thresholds.toml);
    /// exit non-zero naming every learner and metric past its limit.
    #[arg(long)]
    pub check: Option<PathBuf>,
    /// Episodes run elsewhere, one EpisodeLog as JSON per line (e.g. from
    /// `bindings/examples/sb3_compare.py --episodes`), ranked beside the Rust learners on
    /// their scenario and preset (which must be part of the run). Repeatable.
    #[arg(long)]
    pub external: Vec<PathBuf>,
    /// Hide the progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: LeaderboardArgs) -> Result<(), String> {
    let defaults = LeaderboardConfig::default();
    let scenarios = if args.scenarios.is_empty() {
        defaults.scenarios.clone()
    } else {
        args.scenarios
            .iter()
            .map(|s| s.parse::<ScenarioKind>().map_err(|e| e.to_string()))
            .collect::<Result<_, _>>()?
    };
    let presets = if args.presets.is_empty() {
        defaults.presets.clone()
    } else {
        args.presets
            .iter()
            .map(|s| s.parse::<NoisePreset>().map_err(|e| e.to_string()))
            .collect::<Result<_, _>>()?
    };
    let learners = if args.learners.is_empty() {
        LEARNER_NAMES.iter().map(|s| (*s).to_owned()).collect()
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
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read --external {}: {e}", path.display()))?;
        external.extend(
            leaderboard::parse_external_episodes(&text, &path.display().to_string())
                .map_err(|e| e.to_string())?,
        );
    }
    let config = LeaderboardConfig {
        learners,
        scenarios,
        presets,
        seeds: args.seeds,
        params: ModelParams::default(),
        progress: !args.quiet,
        external,
    };
    let board = leaderboard::run(&config).map_err(|e| e.to_string())?;
    board.write(&args.out).map_err(|e| e.to_string())?;
    for (sc, p) in board
        .scenarios
        .iter()
        .flat_map(|s| board.presets.iter().map(move |p| (s.clone(), p.clone())))
        .take(1)
    {
        println!("{sc} / {p}, {} seeds:", board.seeds);
        print!("{}", board.markdown_cell_table(&sc, &p));
    }
    println!(
        "\n{} episodes in {:.1} s on {} threads; wrote {}",
        board.episodes(),
        board.wall_seconds,
        board.threads,
        args.out.join("leaderboard.md").display()
    );
    if let Some(t) = thresholds {
        let failures = leaderboard::check(&board, &t);
        if failures.is_empty() {
            println!("thresholds: all {} learners pass", board.learners.len());
        } else {
            for f in &failures {
                eprintln!("threshold failed: {f}");
            }
            return Err(format!("{} threshold(s) failed", failures.len()));
        }
    }
    Ok(())
}
