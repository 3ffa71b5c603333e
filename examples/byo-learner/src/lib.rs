//! Bring your own learner (SPEC §10, issue #23): a crate outside the throwlab workspace
//! defines a learner — here the Nelder–Mead simplex method ([`nelder_mead`]) — with its
//! settings type, ranges and tune space, registers it beside the built-in learners in a
//! [`Registry`], tunes it with `throwlab_eval::tune` and runs it on the leaderboard beside
//! built-in learners: the same scenarios, metrics, classes, tuned-settings record and
//! output as theirs.
//!
//! The whole integration is the entry [`NELDER_MEAD`] and [`registry`]; [`demo`] is what
//! `cargo run` does (see `src/main.rs`), and the test in `tests/` checks it.

use std::path::Path;
use std::sync::Arc;

use throwlab_agents::learners::registry::KnobScale::{Linear, Log};
use throwlab_agents::learners::registry::{Knob, LearnerEntry, Registry};
use throwlab_agents::learners::{LearnerClass, builtin};
use throwlab_env::NoisePreset;
use throwlab_eval::leaderboard::{self, Leaderboard, LeaderboardConfig, LeaderboardError};
use throwlab_eval::scenario::ScenarioKind;
use throwlab_eval::tune::{self, TuneConfig, TuneError, TuneResult};
use throwlab_eval::tuned::{TunedFile, settings_file_toml};

pub mod nelder_mead;

pub use nelder_mead::NelderMeadSettings;

/// The learner's name, written once.
const NAME: &str = "nelder-mead";

/// The learner's registry entry: name, class, settings type, tune space and builder.
pub const NELDER_MEAD: LearnerEntry<NelderMeadSettings> = LearnerEntry::<NelderMeadSettings>::new(
    NAME,
    LearnerClass::BlackBox,
    "the Nelder–Mead simplex method on the scaled command (a learner brought by a user)",
    |params, s| Ok(Box::new(nelder_mead::nelder_mead(NAME, params, *s))),
)
.with_tune_space(&[
    Knob::new("step", 0.002, 0.1, Log),
    Knob::new("expansion", 1.5, 3.0, Linear),
    Knob::new("contraction", 0.25, 0.75, Linear),
    Knob::new("shrink", 0.25, 0.75, Linear),
]);

/// The built-in learners and `nelder-mead`.
pub fn registry() -> Arc<Registry> {
    let mut registry = Registry::with_builtins();
    registry
        .register(NELDER_MEAD)
        .expect("nelder-mead is a new, well-formed entry");
    Arc::new(registry)
}

/// Error of [`demo`].
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// The tuning failed.
    #[error(transparent)]
    Tune(#[from] TuneError),
    /// The leaderboard failed.
    #[error(transparent)]
    Leaderboard(#[from] LeaderboardError),
    /// Writing the tuned file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

/// What [`demo`] did.
#[derive(Debug)]
pub struct Demo {
    /// The tuning of `nelder-mead` on `budget`.
    pub tuning: TuneResult,
    /// The tuned settings file written.
    pub tuned_file: String,
    /// The leaderboard.
    pub board: Leaderboard,
}

/// Tunes `nelder-mead` on the `budget` scenario (`trials` trials, tuning seeds
/// 1000..=1003), writes the tuned file to `out/budget/nelder-mead.toml`, and runs a small
/// leaderboard (`seeds` seeds, scenarios `paper` and `budget`, paper preset) of
/// `nelder-mead` beside `cmaes` and `newton-ilc`, written to `out/leaderboard`.
pub fn demo(out: &Path, trials: usize, seeds: u64) -> Result<Demo, DemoError> {
    let registry = registry();
    let config = TuneConfig {
        trials,
        seeds: [1000, 1003],
        registry: Arc::clone(&registry),
        ..TuneConfig::new(NELDER_MEAD.name, ScenarioKind::Budget)
    };
    let tuning = tune::tune(&config)?;
    let path = out
        .join("budget")
        .join(format!("{}.toml", NELDER_MEAD.name));
    let io = |source| DemoError::Io {
        path: path.display().to_string(),
        source,
    };
    std::fs::create_dir_all(out.join("budget")).map_err(io)?;
    let header = tune::settings_file_header(&config, "examples/byo-learner", "(not written)");
    std::fs::write(&path, settings_file_toml(&tuning.chosen, &header)).map_err(io)?;
    let tuned_file = path.display().to_string();
    let board = leaderboard::run(&LeaderboardConfig {
        learners: vec![
            NELDER_MEAD.name.to_owned(),
            builtin::CMAES.name.to_owned(),
            builtin::NEWTON_ILC.name.to_owned(),
        ],
        scenarios: vec![ScenarioKind::Paper, ScenarioKind::Budget],
        presets: vec![NoisePreset::Paper],
        seeds,
        tuned_files: TunedFile::new(tuned_file.clone(), tuning.chosen.clone())
            .into_iter()
            .collect(),
        registry,
        ..LeaderboardConfig::default()
    })?;
    board.write(&out.join("leaderboard"))?;
    Ok(Demo {
        tuning,
        tuned_file,
        board,
    })
}
