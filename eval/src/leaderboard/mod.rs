//! The leaderboard (SPEC §11): every learner × scenario × preset × seed, run in parallel
//! (rayon) and deterministically, summarised per goal segment, ranked, written as
//! Markdown, JSON, CSV and one web page (`index.html`) with one error-per-throw figure per
//! scenario and preset, and checked against thresholds kept in the repository (`leaderboard-thresholds.toml`).
//!
//! | concern | module |
//! |---|---|
//! | what to run, the results' types, errors | this module |
//! | the run: the plan and its jobs ([`LeaderboardPlan`], which `throwlab.sweep` runs on Ray tasks), episodes, external episodes, cells and costs | [`run`](mod@run) |
//! | ranking within a (scenario, preset) and overall | [`rank`] |
//! | the class of every learner, the run's and the external ones (SPEC §10) | [`classes`] |
//! | what the model is worth: best model-free (and black-box) minus best model-based throws to ε, paired over seeds | [`model_worth`] |
//! | over all cells: normalised throws to ε, censoring, mean rank, IQM with intervals; probability of improvement; performance profile | [`statistics`] |
//! | Markdown, CSV, figures, the output folder | [`report`] |
//! | the web page `index.html` (sortable, filterable, figures inline) | [`html`] |
//! | threshold rows, the check, the CI command | [`thresholds`] |
//!
//! Determinism: every episode is a pure function of (learner, scenario, preset, seed);
//! results are collected in job order, so the tables are identical for any thread count
//! and run, except the timing columns (update µs, cost per episode, wall time); so are
//! the bootstrap intervals, whose generators are seeded from their cell and scores.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use throwlab_agents::learners::{
    BuildError, LearnerClass, LearnerSettings, Registry, UnknownLearner,
};
use throwlab_agents::model::ModelParams;
use throwlab_env::NoisePreset;

use crate::figures::FigureError;
use crate::metrics::SegmentSummary;
use crate::runner::RunError;
use crate::scenario::ScenarioKind;
use crate::tuned::TunedFile;

pub mod classes;
mod defaults;
pub mod html;
pub mod model_worth;
pub mod rank;
pub mod report;
pub mod run;
pub mod statistics;
mod statistics_markdown;
pub mod thresholds;

pub use defaults::{DEFAULT_PRESETS, DEFAULT_SEEDS};
pub use model_worth::{ClassBest, ModelWorthRow, PairedDifference, SeedThrows};
pub use report::{CurveSet, FIRST_THROW_LEARNERS, FirstThrowSet, figure_stem};
pub use run::{
    EpisodeResult, ExternalEpisode, JobId, LeaderboardPlan, MAX_EXTERNAL_FILE_BYTES,
    MAX_EXTERNAL_LINE_BYTES, MAX_EXTERNAL_NAME_CHARS, check_episode, check_learner_name,
    parse_external_episodes, read_external_episodes, run,
};
pub use statistics::{ImprovementTable, StatisticsRow};
pub use thresholds::{
    Bound, CHECK_COMMAND, CheckScope, LearnerThresholds, Metric, THRESHOLDS_FILE, ThresholdFailure,
    ThresholdRow, Thresholds, ThresholdsError, check,
};

/// The most seeds per (learner, scenario, preset) a run accepts ([`LeaderboardConfig::seeds`],
/// `throwlab leaderboard --seeds`, `throwlab reproduce --seeds`): larger counts are refused
/// up front with [`LeaderboardError::TooManySeeds`] instead of exhausting memory.
pub const MAX_SEEDS: u64 = 100_000;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderboardConfig {
    /// Learner names (names of [`registry`](Self::registry)).
    pub learners: Vec<String>,
    /// Scenarios.
    pub scenarios: Vec<ScenarioKind>,
    /// Noise presets.
    pub presets: Vec<NoisePreset>,
    /// Seeds 0..seeds per (learner, scenario, preset); 1..=[`MAX_SEEDS`].
    pub seeds: u64,
    /// Nominal model of the learners.
    pub params: ModelParams,
    /// Show an indicatif progress bar.
    pub progress: bool,
    /// Episodes run outside this process, in the runner's [`EpisodeLog`](crate::record::EpisodeLog) form (for
    /// example stable-baselines3 agents from `bindings/examples/sb3_compare.py
    /// --episodes`): each (learner, scenario, preset) that has episodes becomes a cell
    /// beside the Rust learners, with the same metrics. Their learner names must differ
    /// from `learners`, and their scenario and preset must be part of the run. Default
    /// none. Each is replayed in the simulator before it is ranked
    /// ([`crate::verify::replay`]): an episode whose recorded measurements are not the
    /// simulator's for its commands and seed is refused
    /// ([`LeaderboardError::ExternalMismatch`]). Its seed must be one of the run's
    /// (0..[`seeds`](Self::seeds)) unless [`external_any_seed`](Self::external_any_seed);
    /// all episodes of one learner spend the same `training_throws`.
    pub external: Vec<ExternalEpisode>,
    /// Rank external episodes that do not replay (recorded with another simulator
    /// version): they are only re-derived ([`crate::verify::rederive`]: the scenario's
    /// goals, error from goal and apex, violation from command and h_M) and their learners
    /// are marked † (unverified) in every table. Default off (`--unverified-external`).
    pub unverified_external: bool,
    /// Accept external episodes on seeds outside the run's 0..[`seeds`](Self::seeds)
    /// (e.g. `bindings/examples/sb3_compare.py`'s 10000 + seed); the tables say how many
    /// of the run's seeds each such cell covers. Default off (`--external-any-seed`).
    pub external_any_seed: bool,
    /// Compute the stratified-bootstrap 95 % intervals (per segment and over all cells;
    /// [`crate::stats`]). Off, the intervals are NaN (null in JSON) and the IQMs and the
    /// probability of improvement remain. Default on.
    pub statistics: bool,
    /// Settings given for some learners (e.g. `--learner-config FILE`), used on every
    /// scenario; at most one per learner. Default none.
    pub settings: Vec<LearnerSettings>,
    /// Use the committed tuned settings ([`crate::tuned::tuned_settings`]) of a learner on
    /// a scenario where there is a file and no given settings, or one of
    /// [`tuned_files`](Self::tuned_files). Default on.
    pub tuned: bool,
    /// Tuned settings files beside the committed ones (e.g. a user's learner tuned by
    /// [`crate::tune::tune`]), used like them for their learner on their scenario, ahead
    /// of a committed file; the cell reports `tuned: <path>`. Default none.
    pub tuned_files: Vec<TunedFile>,
    /// The learners the run builds by name: their settings, classes and builders. Default
    /// [`Registry::builtin`]; a registry with a user's learners runs them beside the
    /// built-ins, through the same scenarios, metrics and output.
    pub registry: Arc<Registry>,
}

impl Default for LeaderboardConfig {
    /// The full run: every built-in learner run by default
    /// ([`Registry::default_names`]), every scenario, the presets [`DEFAULT_PRESETS`],
    /// [`DEFAULT_SEEDS`] seeds.
    fn default() -> Self {
        let registry = Registry::builtin();
        LeaderboardConfig {
            learners: registry
                .default_names()
                .iter()
                .map(|s| (*s).to_owned())
                .collect(),
            scenarios: ScenarioKind::ALL.to_vec(),
            presets: DEFAULT_PRESETS.to_vec(),
            seeds: DEFAULT_SEEDS,
            params: ModelParams::default(),
            progress: false,
            external: Vec::new(),
            unverified_external: false,
            external_any_seed: false,
            statistics: true,
            settings: Vec::new(),
            tuned: true,
            tuned_files: Vec::new(),
            registry,
        }
    }
}

/// Error of a leaderboard run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LeaderboardError {
    /// No learner, scenario, preset or seed.
    #[error("nothing to run: give at least one learner, scenario, preset and seed")]
    NothingToRun,
    /// More seeds than [`MAX_SEEDS`].
    #[error("--seeds = {seeds} is beyond the limit of {max} seeds; run at most {max} seeds")]
    TooManySeeds {
        /// The seeds asked for.
        seeds: u64,
        /// [`MAX_SEEDS`].
        max: u64,
    },
    /// A learner name the registry does not know.
    #[error(transparent)]
    UnknownLearner(#[from] UnknownLearner),
    /// A learner that cannot be built with its settings.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// Two settings for one learner.
    #[error("two settings were given for learner `{0}`; give one per learner")]
    DuplicateSettings(String),
    /// Settings given for a learner that is not part of the run.
    #[error(
        "settings were given for learner `{0}`, which this run does not include; add it with --learners"
    )]
    SettingsOutsideRun(String),
    /// The evaluation seeds include the seeds a tuned settings file was tuned on.
    #[error(
        "the evaluation seeds 0..{seeds} include the tuning seeds {first}..{last} of {path}; \
         run fewer seeds, or the reference settings (--reference-settings)"
    )]
    SeedsOverlapTuning {
        /// Seeds of the run.
        seeds: u64,
        /// The file.
        path: String,
        /// Its first tuning seed.
        first: u64,
        /// Its last tuning seed.
        last: u64,
    },
    /// A line of an external episodes file is not an [`EpisodeLog`](crate::record::EpisodeLog).
    #[error(
        "{input}, line {line}: not an episode log ({error}); write one EpisodeLog as JSON \
         per line (see `bindings/examples/sb3_compare.py --episodes`)"
    )]
    ExternalNotAnEpisode {
        /// The input's name.
        input: String,
        /// 1-based line.
        line: usize,
        /// The JSON error (clipped, [`throwlab_env::clip`]).
        error: String,
    },
    /// An external episodes input, or one of its lines, is larger than its limit.
    #[error(
        "{input}: {what} is {bytes} bytes, beyond the limit of {limit} bytes; split the \
         input or shorten the episode (one EpisodeLog per line)"
    )]
    ExternalTooLarge {
        /// The input's name.
        input: String,
        /// `the file`, `the input` or `line N`.
        what: String,
        /// Its size.
        bytes: usize,
        /// The limit ([`MAX_EXTERNAL_FILE_BYTES`] or [`MAX_EXTERNAL_LINE_BYTES`]).
        limit: usize,
    },
    /// An external episode whose recorded values are not what the simulator measures for
    /// its commands and seed (or, unverified, do not follow from its own values).
    #[error("{0}")]
    ExternalMismatch(Box<ExternalMismatch>),
    /// An external episode on a seed outside the run's.
    #[error(
        "{input}, line {line}: the episode of `{learner}` is on seed {seed}, outside the \
         run's seeds 0..{seeds}; run it on one of those seeds, raise --seeds, or accept other \
         seeds with --external-any-seed (the tables then say which seeds a cell covers)"
    )]
    ExternalSeedOutsideRun {
        /// The input's name.
        input: String,
        /// 1-based line.
        line: usize,
        /// Its learner.
        learner: String,
        /// Its seed.
        seed: u64,
        /// The run's seeds (0..seeds).
        seeds: u64,
    },
    /// External episodes of one learner with different training budgets.
    #[error(
        "external episodes of `{learner}` spend {first} training throws ({first_at}) and \
         {other} ({other_at}); give one learner's episodes one budget, or name the budgets \
         apart (e.g. `{learner}-{other}`)"
    )]
    ExternalTrainingThrows {
        /// The learner.
        learner: String,
        /// The budget of its first episode.
        first: u64,
        /// Where that episode is.
        first_at: String,
        /// Another budget.
        other: u64,
        /// Where that episode is.
        other_at: String,
    },
    /// A name given twice in a list of the run (learners, scenarios, presets).
    #[error(
        "{argument} names `{value}` twice; give each once (a repeated name runs its \
         episodes again and ranks them against themselves)"
    )]
    Duplicate {
        /// The argument, e.g. `--learners`.
        argument: &'static str,
        /// The repeated value (clipped).
        value: String,
    },
    /// A line of an external episodes file is an [`EpisodeLog`](crate::record::EpisodeLog) with a value that cannot be
    /// ranked (a negative or non-finite error, a bad learner name, throws out of order, a
    /// repeated episode).
    #[error("{input}, line {line}: field `{field}` {reason}")]
    ExternalInvalid {
        /// The input's name.
        input: String,
        /// 1-based line (for [`LeaderboardConfig::external`], the 1-based index).
        line: usize,
        /// The field, e.g. `throws[3].error_norm`.
        field: String,
        /// What is wrong and what it must be.
        reason: String,
    },
    /// A learner of the run has no class (SPEC §10).
    #[error(
        "learner `{learner}` has no class; register it (with its class) in the run's \
         registry"
    )]
    Unclassed {
        /// The learner.
        learner: String,
    },
    /// External episodes whose learner has no class: no `learner_class` field and a name
    /// that gives none ([`classes`]).
    #[error(
        "external episodes of `{learner}` carry no `learner_class` and the name gives none; \
         add \"learner_class\": \"model-based\", \"model-free\", \"black-box\" or \"rl\" to \
         each of its episodes"
    )]
    ExternalUnclassed {
        /// The learner.
        learner: String,
    },
    /// External episodes of one learner with two different `learner_class` values.
    #[error(
        "external episodes of `{learner}` carry two classes, {first} and {second}; give all \
         of its episodes one `learner_class`"
    )]
    ExternalClassConflict {
        /// The learner.
        learner: String,
        /// The class of its first episode that has one.
        first: LearnerClass,
        /// Another class.
        second: LearnerClass,
    },
    /// External episodes carry the name of a learner of the run.
    #[error(
        "external episodes are named `{learner}`, like a learner of this run; give them \
         another name (e.g. `ext-{learner}`)"
    )]
    ExternalNameTaken {
        /// The name.
        learner: String,
    },
    /// An external episode is on a scenario or preset the run does not include.
    #[error(
        "external episode of `{learner}` (seed {seed}) is on {scenario} / {preset}, which this \
         run does not include; add them with --scenarios and --presets"
    )]
    ExternalOutsideRun {
        /// Its learner.
        learner: String,
        /// Its seed.
        seed: u64,
        /// Its scenario.
        scenario: String,
        /// Its preset.
        preset: String,
    },
    /// An external episode has another number of throws than its scenario.
    #[error(
        "external episode of `{learner}` (seed {seed}) on {scenario} / {preset} has {throws} \
         throws; the scenario has {expected}"
    )]
    ExternalLength {
        /// Its learner.
        learner: String,
        /// Its seed.
        seed: u64,
        /// Its scenario.
        scenario: String,
        /// Its preset.
        preset: String,
        /// Its throws.
        throws: usize,
        /// The scenario's throws.
        expected: usize,
    },
    /// An episode failed (the environment refused a configuration or action).
    #[error("episode {learner} / {scenario} / {preset} / seed {seed} failed: {source}")]
    Episode {
        /// Learner.
        learner: String,
        /// Scenario.
        scenario: String,
        /// Preset.
        preset: String,
        /// Seed.
        seed: u64,
        /// The runner's error.
        #[source]
        source: Box<RunError>,
    },
    /// [`LeaderboardPlan::run_job`] was asked for a job past the last.
    #[error("job {job} does not exist: the plan has jobs 0..{jobs}")]
    NoSuchJob {
        /// The job asked for.
        job: usize,
        /// The plan's number of jobs.
        jobs: usize,
    },
    /// [`LeaderboardPlan::assemble`] was given results that are not the plan's jobs' (one
    /// missing, out of order, from another plan).
    #[error("result of job {job}: {reason}")]
    Results {
        /// The first job whose result is wrong or missing.
        job: usize,
        /// What is wrong.
        reason: String,
    },
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}; check that the output folder is writable")]
    Io {
        /// File or folder.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A file given as a leaderboard.json (`--render-from`) is not one.
    #[error(
        "{path} is not a leaderboard.json ({error}); give the leaderboard.json that \
         `throwlab leaderboard` wrote"
    )]
    NotABoard {
        /// The file.
        path: String,
        /// The JSON error (clipped).
        error: String,
    },
    /// The leaderboard did not serialise to JSON.
    #[error("cannot serialise the leaderboard: {0}")]
    Json(#[from] serde_json::Error),
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
}

/// Where and how an external episode differs from its replay
/// ([`LeaderboardError::ExternalMismatch`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{input}, line {line}: the episode of `{learner}` (seed {seed}) {} at throw {throw}: \
     field `{field}` {reason}; {}",
    if *replayed { "does not replay" } else { "contradicts itself" },
    if *replayed {
        "give the episode as the simulator recorded it (episodes of another simulator \
         version can be ranked unverified with --unverified-external)"
    } else {
        "give the episode as the simulator recorded it"
    }
)]
#[non_exhaustive]
pub struct ExternalMismatch {
    /// The input's name.
    pub input: String,
    /// 1-based line.
    pub line: usize,
    /// Its learner.
    pub learner: String,
    /// Its seed.
    pub seed: u64,
    /// The first differing throw, 1-based (0: the throw count).
    pub throw: usize,
    /// The field, e.g. `throws[3].measured_apex`.
    pub field: String,
    /// What it is and what the simulator gives.
    pub reason: String,
    /// Whether it was replayed (else re-derived, `unverified_external`).
    pub replayed: bool,
}

/// One learner on one scenario and preset, over all seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Learner.
    pub learner: String,
    /// The learner's class (SPEC §10; [`classes`]).
    pub learner_class: LearnerClass,
    /// Scenario.
    pub scenario: String,
    /// Preset.
    pub preset: String,
    /// Rank within the (scenario, preset) cell, 1 = best.
    pub rank: usize,
    /// Mean over segments of the median throws to ε (the ranking score).
    pub score_throws_to_epsilon: f64,
    /// Mean over segments of the median final error, mm (the tie-break).
    pub score_final_error_mm: f64,
    /// Per-segment summaries over seeds.
    pub segments: Vec<SegmentSummary>,
    /// Training throws the learner spent before each episode.
    pub training_throws: u64,
    /// Which settings the learner ran with: `reference`, `given`, or `tuned: <file>`.
    #[serde(default)]
    pub settings: String,
    /// Mean wall time of one episode (learner + simulator), ms (timing).
    pub episode_millis: f64,
    /// For a cell of external episodes whose seeds are not the run's 0..seeds, which it
    /// covers, e.g. `4 of 32 seeds` (shown beside the learner in the tables); empty (and
    /// absent from JSON) otherwise.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub coverage: String,
    /// Throws to ε per seed and segment, for the paired comparisons of
    /// [`model_worth`]; not serialised.
    #[serde(skip)]
    pub per_seed: Vec<SeedThrows>,
}

/// Cost of one learner over the whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerCost {
    /// Learner.
    pub learner: String,
    /// Episodes run.
    pub episodes: usize,
    /// Throws run.
    pub throws: usize,
    /// Training throws the learner spent before an episode (the largest over its
    /// episodes; an RL agent's budget, 0 for the model-based learners). Not in `throws`.
    #[serde(default)]
    pub training_throws: u64,
    /// Sum of episode wall times (thread time), s.
    pub total_seconds: f64,
    /// Median learner update time (propose + learn) over all throws, µs.
    pub update_micros_median: f64,
    /// Mean learner update time over all throws, µs.
    pub update_micros_mean: f64,
}

/// One row of the overall table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OverallRow {
    /// Rank, 1 = best.
    pub rank: usize,
    /// Learner.
    pub learner: String,
    /// The learner's class (SPEC §10; [`classes`]).
    pub learner_class: LearnerClass,
    /// Mean over cells of the cell score (mean median throws to ε).
    pub throws_to_epsilon: f64,
    /// Mean over cells and segments of the success rate.
    pub success_rate: f64,
    /// Mean over cells of the mean median final error, mm.
    pub final_error_mm: f64,
    /// Violations over everything.
    pub violations: usize,
    /// Failed throws over everything.
    pub failed_throws: usize,
}

/// A finished leaderboard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Leaderboard {
    /// Seeds per cell.
    pub seeds: u64,
    /// Learners, in the order given.
    pub learners: Vec<String>,
    /// Scenarios run.
    pub scenarios: Vec<String>,
    /// Presets run.
    pub presets: Vec<String>,
    /// Goal tolerance ε, m.
    pub epsilon: f64,
    /// Every cell, grouped by (scenario, preset) and ranked.
    pub cells: Vec<Cell>,
    /// The overall ranking.
    pub overall: Vec<OverallRow>,
    /// Per learner in overall rank order, IQM with 95 % intervals over all cells
    /// (rliable's aggregation, [`statistics`]).
    #[serde(default)]
    pub overall_statistics: Vec<StatisticsRow>,
    /// Probability of improvement on final error between the top
    /// [`statistics::IMPROVEMENT_LEARNERS`] learners of the overall ranking.
    #[serde(default)]
    pub probability_of_improvement: ImprovementTable,
    /// What the model is worth (SPEC §11): per (scenario, preset, segment), the best
    /// model-free and the best black-box learner against the best model-based one
    /// ([`model_worth`]).
    #[serde(default)]
    pub model_worth: Vec<ModelWorthRow>,
    /// Per-learner cost.
    pub costs: Vec<LearnerCost>,
    /// Learners whose episodes came from outside the run ([`LeaderboardConfig::external`]),
    /// in order of first appearance.
    #[serde(default)]
    pub external_learners: Vec<String>,
    /// External learners ranked unverified ([`LeaderboardConfig::unverified_external`]),
    /// marked † in every table; absent from JSON when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unverified_learners: Vec<String>,
    /// Wall time of the whole run, s (timing).
    pub wall_seconds: f64,
    /// Worker threads used (timing context).
    pub threads: usize,
    /// ‖e‖ per throw (m, `None` without measurement) per seed, per (scenario, preset) and
    /// learner; for the figures, not serialised.
    #[serde(skip)]
    pub curves: Vec<CurveSet>,
    /// The first-throw error (mm) at every unseen goal (m) of every seed, per
    /// (`generalize`, preset) and learner of [`FIRST_THROW_LEARNERS`] in the run; for the
    /// first-throw figure, not serialised.
    #[serde(skip)]
    pub first_throws: Vec<FirstThrowSet>,
}
