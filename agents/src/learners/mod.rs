//! The learners of SPEC §10, one file each, and a registry that builds them by name.
//!
//! | name | file | kind |
//! |---|---|---|
//! | `virtual-goal`, `virtual-goal-nolimits`, `model-inverse` | [`virtual_goal`] | the paper's learner, its ablation, the floor |
//! | `newton-ilc` | [`newton_ilc`] | task-level Newton on the model Jacobian |
//! | `broyden-ilc` | [`broyden_ilc`] | the same, Jacobian refined by Broyden's good update |
//! | `secant-ilc` | [`secant_ilc`] | model-free: task-level Newton on a probed secant Jacobian of the measured apex, Broyden updates, trust-region steps inside F |
//! | `rls-ilc` | [`rls_ilc`] | model-free: Newton steps on a local affine model of the apex fitted by recursive least squares, with a decaying dither |
//! | `spsa` | [`spsa`] | simultaneous-perturbation SA (Spall) |
//! | `fdsa` | [`fdsa`] | finite-difference SA (Kiefer–Wolfowitz) |
//! | `cmaes` | [`cmaes`] | CMA-ES (Hansen's defaults) |
//! | `cem` | [`cem`] | cross-entropy method |
//! | `pgpe` | [`pgpe`] | PGPE with symmetric sampling (Sehnke) |
//! | `virtual-goal-transfer` | [`virtual_goal_transfer`] | the paper's learner, its learned offset carried to new goals by a ridge regression over goal space (issue #14) |
//! | `newton-ilc-transfer` | [`newton_ilc_transfer`] | `newton-ilc`, its command correction carried to new goals the same way |
//! | `ppo`, `ppo-finetune`, `ppo-residual` | `ppo`, `ppo_residual` (feature `torch`) | a goal-conditioned PPO policy trained on random goals; `ppo-residual` adds its bounded correction to the `model-inverse` command (issue #14) |
//!
//! Shared pieces (scaled command, feasible set, prior, per-goal state, loss) are in
//! [`common`]. The `ppo` learners (SPEC §10) are built only with the cargo feature `torch`.
//!
//! Every learner has one registry entry ([`registry::LearnerEntry`]: name, class, settings
//! type, tune space, builder), written once in [`builtin`]; [`Registry`] holds them, and a
//! crate outside the workspace registers its own learner beside them. Every learner's
//! knobs are data ([`settings`]: serde + validation, in the erased form
//! [`LearnerSettings`]). The names list ([`LEARNER_NAMES`]), the classes ([`class_of`]),
//! the reference settings, the tuner's search spaces and the builders
//! ([`build_learner`], [`build_learner_with`]) are derived from the entries.

pub mod broyden_ilc;
pub mod builtin;
pub mod cem;
pub mod class;
pub mod cmaes;
pub mod common;
mod erased;
pub mod fdsa;
pub mod newton_ilc;
pub mod newton_ilc_transfer;
pub mod pgpe;
#[cfg(feature = "torch")]
pub mod ppo;
#[cfg(feature = "torch")]
pub mod ppo_residual;
pub mod registry;
pub mod rls_ilc;
pub mod secant_ilc;
pub mod settings;
mod settings_error;
pub mod spsa;
pub mod torch_names;
pub mod trust_region;
pub mod virtual_goal;
pub mod virtual_goal_transfer;

use std::sync::LazyLock;

use crate::learner::Learner;
use crate::model::ModelParams;
pub use builtin::class_of;
pub use class::LearnerClass;
pub use registry::{DynLearnerEntry, Knob, KnobScale, LearnerEntry, Registry, RegistryError};
pub use settings::{LearnerSettings, SettingsError};
pub use virtual_goal::{VirtualGoalConfig, VirtualGoalLearner};

/// Names of the built-in learners the leaderboard runs by default, in its order (derived
/// from [`builtin`]: [`Registry::default_names`] of [`Registry::builtin`]).
pub static LEARNER_NAMES: LazyLock<Vec<&'static str>> =
    LazyLock::new(|| Registry::builtin().default_names());

/// Names of the learners that need the cargo feature `torch` (registered only with it).
pub static TORCH_LEARNER_NAMES: LazyLock<Vec<&'static str>> =
    LazyLock::new(|| builtin::TORCH_ENTRIES.iter().map(|e| e.name).collect());

/// Error for an unknown learner name. The name is shown escaped (a newline as `\n`, so the
/// message stays one line) and clipped ([`throwlab_env::clip`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "unknown learner `{}`: use one of {}",
    throwlab_env::clip(&name.escape_debug().to_string()),
    known.join(", ")
)]
#[non_exhaustive]
pub struct UnknownLearner {
    /// The name given.
    pub name: String,
    /// The names the registry knows.
    pub known: Vec<&'static str>,
}

impl UnknownLearner {
    /// `name` is none of `known`.
    pub fn new(name: &str, known: Vec<&'static str>) -> Self {
        UnknownLearner {
            name: name.to_owned(),
            known,
        }
    }
}

/// Error of building a learner ([`Registry::build`], [`build_learner_with`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BuildError {
    /// No learner of that name.
    #[error(transparent)]
    Unknown(#[from] UnknownLearner),
    /// Settings that do not fit the learner or are out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A learner of a cargo feature this build does not have.
    #[error("this learner needs the cargo feature `{0}`; build with --features {0}")]
    NeedsFeature(&'static str),
    /// The learner's own construction failed (e.g. training the `ppo` policy it runs).
    #[error("building learner `{learner}` failed: {reason}")]
    Learner {
        /// The learner's registry name.
        learner: &'static str,
        /// Why, in words (the underlying error's message).
        reason: String,
    },
}

/// Builds the built-in learner `name` on the nominal model `params` with `settings`
/// (validated; they must be for `name`), or with its reference settings when `None`
/// ([`Registry::build`] on [`Registry::builtin`]).
pub fn build_learner_with(
    name: &str,
    params: ModelParams,
    settings: Option<&LearnerSettings>,
) -> Result<Box<dyn Learner>, BuildError> {
    Registry::builtin().build(name, params, settings)
}

/// Builds the built-in learner `name` with its reference defaults on the nominal model
/// `params`.
pub fn build_learner(name: &str, params: ModelParams) -> Result<Box<dyn Learner>, UnknownLearner> {
    let registry = Registry::builtin();
    let entry = registry.entry(name)?;
    Ok(entry
        .build(params, None)
        .unwrap_or_else(|e| panic!("the reference settings of `{name}` build: {e}")))
}
