//! # throwlab-eval: running, measuring and ranking learners
//!
//! Everything that evaluates a learner, the same way for every learner (SPEC §10–12). It
//! knows learners only through the [`Learner`](throwlab_agents::learner::Learner) trait
//! and the learner registry [`Registry`](throwlab_agents::learners::Registry) of
//! `throwlab-agents`, and runs them in the simulator of `throwlab-env`. The leaderboard
//! ([`leaderboard::LeaderboardConfig::registry`]) and the tuner
//! ([`tune::TuneConfig::registry`]) take a registry, so a learner registered by another
//! crate runs through the same scenarios, metrics, tuning and output as the built-ins
//! (`examples/byo-learner`).
//!
//! | concern | module |
//! |---|---|
//! | the throw loop, its timing and errors (SPEC §10) | [`runner`] |
//! | what is recorded per throw and per episode | [`record`] |
//! | observer hooks (start / throw / end), CSV and JSON-lines logs | [`observer`] |
//! | scenarios: goal sequences with named segments (SPEC §11) | [`scenario`] |
//! | metrics per segment and over seeds (SPEC §11) | [`metrics`] |
//! | IQM, bootstrap intervals, probability of improvement, performance profiles, rliable's way (SPEC §11) | [`stats`] |
//! | figures as SVG (SPEC §12) | [`figures`] |
//! | the noise-floor map over the goal region (issue #10) | [`floor`] |
//! | the leaderboard: run, rank, report, thresholds (SPEC §11) | [`leaderboard`] |
//! | learner settings files and the committed tuned settings | [`tuned`] |
//! | tuning a learner's settings on held-out seeds (`throwlab tune`) | [`tune`] |
//! | replaying an episode in the simulator to check what it says (external episodes) | [`verify`] |
//!
//! ```
//! use throwlab_agents::learners::build_learner;
//! use throwlab_agents::model::ModelParams;
//! use throwlab_env::NoisePreset;
//! use throwlab_eval::metrics::{EPSILON, episode_metrics};
//! use throwlab_eval::runner::Runner;
//! use throwlab_eval::scenario::{Scenario, ScenarioKind};
//!
//! let params = ModelParams::default();
//! let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
//! let mut learner = build_learner("newton-ilc", params)?;
//! let log = Runner::new(params).run_episode(&scenario, learner.as_mut(), 0, &mut [])?;
//! let metrics = episode_metrics(&scenario, &log, EPSILON);
//! assert_eq!(metrics.len(), 2); // goal-1 and goal-2
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod figures;
pub mod floor;
pub mod leaderboard;
pub mod metrics;
pub mod observer;
pub mod record;
pub mod runner;
pub mod scenario;
pub mod stats;
pub mod tune;
pub mod tuned;
pub mod verify;

pub use leaderboard::CHECK_COMMAND;
