//! Errors of the `throwlab` command line: one typed error per way a command can fail,
//! each message saying what to do.

use std::path::PathBuf;

use throwlab::agents::learners::{BuildError, UnknownLearner};
use throwlab::env::{ConfigError, EnvError, RenderError};
use throwlab::eval::figures::FigureError;
use throwlab::eval::floor::FloorError;
use throwlab::eval::leaderboard::{LeaderboardError, ThresholdsError};
use throwlab::eval::runner::RunError;
use throwlab::eval::scenario::UnknownScenario;
use throwlab::eval::tune::TuneError;
use throwlab::eval::tuned::SettingsFileError;

/// Why a `throwlab` command failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// A bad preset, config file or environment configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The environment refused a command.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A throw could not be drawn.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// An unknown scenario name.
    #[error(transparent)]
    Scenario(#[from] UnknownScenario),
    /// An unknown learner name.
    #[error(transparent)]
    Learner(#[from] UnknownLearner),
    /// A learner that cannot be built with its settings.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// An episode or its observers failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The leaderboard failed.
    #[error(transparent)]
    Leaderboard(#[from] LeaderboardError),
    /// A bad noise-floor configuration, or a floor map that could not be computed.
    #[error(transparent)]
    Floor(#[from] FloorError),
    /// `--grid` is not of the form NxM.
    #[error("--grid `{given}` is not NxM; give the points along x and y, e.g. `--grid 6x3`")]
    Grid {
        /// The text given.
        given: String,
    },
    /// `--region` of `floor` is not four comma-separated numbers.
    #[error("--region `{given}` is not x0,x1,y0,y1 in metres, e.g. 0.10,0.30,0.30,0.36")]
    Region {
        /// The text given.
        given: String,
    },
    /// `--seeds` of `tune` is not a range.
    #[error(
        "--seeds `{given}` is not a range A..B; give the first and last seed, e.g. \
         `{first}..{last}`",
        first = throwlab::eval::tune::TUNING_SEEDS[0],
        last = throwlab::eval::tune::TUNING_SEEDS[1]
    )]
    SeedRange {
        /// The text given.
        given: String,
    },
    /// A tuning failed.
    #[error(transparent)]
    Tune(#[from] TuneError),
    /// A learner settings file is malformed.
    #[error(transparent)]
    SettingsFile(#[from] SettingsFileError),
    /// The thresholds file could not be read.
    #[error(transparent)]
    Thresholds(#[from] ThresholdsError),
    /// An output did not serialise.
    #[error("cannot serialise the output: {0}")]
    Json(#[from] serde_json::Error),
    /// Reading or writing a file failed.
    #[error("cannot {action} {}: {source}; check the path and its permissions", path.display())]
    Io {
        /// What was tried: `read`, `write`, `create`.
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// An output folder that is a file.
    #[error("{} is a file, not a folder; give a folder for --out", path.display())]
    NotAFolder {
        /// The path.
        path: PathBuf,
    },
    /// An output file that is a folder.
    #[error("{} is a folder; give a file name for --out, e.g. {}/settings.toml", path.display(), path.display())]
    FolderNotFile {
        /// The path.
        path: PathBuf,
    },
    /// An output file in a folder that does not exist.
    #[error("the folder {} does not exist; create it first or give another --out", path.display())]
    NoSuchFolder {
        /// The folder.
        path: PathBuf,
    },
    /// A count flag was 0.
    #[error("{flag} must be at least 1")]
    ZeroCount {
        /// The flag, e.g. `--seeds`.
        flag: &'static str,
    },
    /// A count flag was beyond its documented limit.
    #[error("{flag} = {value} is beyond the limit of {max}; pass at most {max}")]
    CountTooLarge {
        /// The flag, e.g. `--seeds`.
        flag: &'static str,
        /// The count given.
        value: u64,
        /// The limit (a named constant: `MAX_SEEDS`, `MAX_INSTANCES`).
        max: u64,
    },
    /// Learners fell past their thresholds (each failure printed before).
    #[error(
        "{failed} threshold(s) failed; fix the learner (or, with a measured reason, its row in \
         {file}) and rerun `{command}`"
    )]
    ThresholdsFailed {
        /// Failures.
        failed: usize,
        /// The thresholds file.
        file: String,
        /// The command that reproduces the check.
        command: String,
    },
}

impl CliError {
    /// Refuses a count flag's `value` of 0 or beyond `max`.
    pub fn check_count(flag: &'static str, value: u64, max: u64) -> Result<(), Self> {
        match value {
            0 => Err(CliError::ZeroCount { flag }),
            v if v > max => Err(CliError::CountTooLarge {
                flag,
                value: v,
                max,
            }),
            _ => Ok(()),
        }
    }

    /// The error of `action` (`read`, `write`, `create`) on `path`.
    pub fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| CliError::Io {
            action,
            path,
            source,
        }
    }
}
