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
//! [`common`]. The `ppo` learners (SPEC §10) are built only with the cargo feature `torch`. Every
//! learner's knobs are data ([`settings::LearnerSettings`], serde + validation):
//! [`build_learner_with`] builds a learner from them.

pub mod broyden_ilc;
pub mod cem;
pub mod class;
pub mod cmaes;
pub mod common;
pub mod fdsa;
pub mod newton_ilc;
pub mod newton_ilc_transfer;
pub mod pgpe;
#[cfg(feature = "torch")]
pub mod ppo;
#[cfg(feature = "torch")]
pub mod ppo_residual;
pub mod rls_ilc;
pub mod secant_ilc;
pub mod settings;
pub mod spsa;
pub mod trust_region;
pub mod virtual_goal;
pub mod virtual_goal_transfer;

use crate::learner::Learner;
use crate::model::ModelParams;
pub use class::{LearnerClass, class_of};
pub use settings::{LearnerSettings, SettingsError};
pub use virtual_goal::{VirtualGoalConfig, VirtualGoalLearner};

/// Names of all learners the registry builds.
pub const LEARNER_NAMES: &[&str] = &[
    "virtual-goal",
    "virtual-goal-nolimits",
    "model-inverse",
    "newton-ilc",
    "broyden-ilc",
    "secant-ilc",
    "rls-ilc",
    "spsa",
    "fdsa",
    "cmaes",
    "cem",
    "pgpe",
    "virtual-goal-transfer",
    "newton-ilc-transfer",
];

/// Names of the learners that need the cargo feature `torch` (built only with it).
pub const TORCH_LEARNER_NAMES: &[&str] = &["ppo", "ppo-finetune", "ppo-residual"];

/// Error for an unknown learner name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown learner `{name}`: use one of {}", LEARNER_NAMES.join(", "))]
pub struct UnknownLearner {
    /// The name given.
    pub name: String,
}

/// Error of [`build_learner_with`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BuildError {
    /// No learner of that name.
    #[error(transparent)]
    Unknown(#[from] UnknownLearner),
    /// Settings that do not fit the learner or are out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
}

/// Builds the learner `name` on the nominal model `params` with `settings` (validated;
/// they must be for `name`), or with its reference settings when `None`.
pub fn build_learner_with(
    name: &str,
    params: ModelParams,
    settings: Option<&LearnerSettings>,
) -> Result<Box<dyn Learner>, BuildError> {
    let Some(settings) = settings else {
        return Ok(build_learner(name, params)?);
    };
    if !LEARNER_NAMES.contains(&name) {
        return Err(if TORCH_LEARNER_NAMES.contains(&name) {
            SettingsError::NoSettingsFor(name.to_owned()).into()
        } else {
            UnknownLearner {
                name: name.to_owned(),
            }
            .into()
        });
    }
    if settings.learner() != name {
        return Err(SettingsError::WrongLearner {
            settings: settings.learner(),
            learner: name.to_owned(),
        }
        .into());
    }
    settings.validate()?;
    let vg = |mut config: VirtualGoalConfig, gain: f64| -> Box<dyn Learner> {
        config.gain = gain;
        Box::new(VirtualGoalLearner::new(config).expect("reference inverse settings are valid"))
    };
    let ilc = |mut config: newton_ilc::IlcConfig, gain: f64, max_step: f64| {
        config.gain = gain;
        config.max_step = max_step;
        Box::new(newton_ilc::IlcLearner::new(config)) as Box<dyn Learner>
    };
    Ok(match *settings {
        LearnerSettings::VirtualGoal(s) => vg(VirtualGoalConfig::paper(params), s.gain),
        LearnerSettings::VirtualGoalNolimits(s) => {
            vg(VirtualGoalConfig::without_actuator_limits(params), s.gain)
        }
        LearnerSettings::ModelInverse(_) => build_learner(name, params)?,
        LearnerSettings::NewtonIlc(s) => {
            ilc(newton_ilc::IlcConfig::newton(params), s.gain, s.max_step)
        }
        LearnerSettings::BroydenIlc(s) => {
            let mut config = broyden_ilc::broyden_config(params);
            config.jacobian = newton_ilc::JacobianMode::Broyden {
                min_step: s.min_step,
            };
            ilc(config, s.gain, s.max_step)
        }
        LearnerSettings::SecantIlc(s) => Box::new(secant_ilc::SecantIlc::new(params, s)?),
        LearnerSettings::RlsIlc(s) => Box::new(rls_ilc::RlsIlc::new(params, s)?),
        LearnerSettings::Spsa(c) => Box::new(spsa::spsa_with(params, c)),
        LearnerSettings::Fdsa(c) => Box::new(fdsa::fdsa_with(params, c)),
        LearnerSettings::Cmaes(c) => Box::new(cmaes::cmaes_with(params, c)),
        LearnerSettings::Cem(c) => Box::new(cem::cem_with(params, c)),
        LearnerSettings::Pgpe(c) => Box::new(pgpe::pgpe_with(params, c)),
        LearnerSettings::VirtualGoalTransfer(s) => {
            Box::new(virtual_goal_transfer::VirtualGoalTransfer::new(params, s))
        }
        LearnerSettings::NewtonIlcTransfer(s) => {
            Box::new(newton_ilc_transfer::IlcTransfer::new(params, s))
        }
    })
}

/// Builds the learner `name` with its reference defaults on the nominal model `params`.
pub fn build_learner(name: &str, params: ModelParams) -> Result<Box<dyn Learner>, UnknownLearner> {
    let vg = |config: VirtualGoalConfig| -> Box<dyn Learner> {
        Box::new(VirtualGoalLearner::new(config).expect("reference defaults are valid"))
    };
    Ok(match name {
        "virtual-goal" => vg(VirtualGoalConfig::paper(params)),
        "virtual-goal-nolimits" => vg(VirtualGoalConfig::without_actuator_limits(params)),
        "model-inverse" => vg(VirtualGoalConfig::model_inverse(params)),
        "newton-ilc" => Box::new(newton_ilc::newton_ilc(params)),
        "broyden-ilc" => Box::new(broyden_ilc::broyden_ilc(params)),
        "secant-ilc" => Box::new(secant_ilc::secant_ilc(params)),
        "rls-ilc" => Box::new(rls_ilc::rls_ilc(params)),
        "spsa" => Box::new(spsa::spsa(params)),
        "fdsa" => Box::new(fdsa::fdsa(params)),
        "cmaes" => Box::new(cmaes::cmaes(params)),
        "cem" => Box::new(cem::cem(params)),
        "pgpe" => Box::new(pgpe::pgpe(params)),
        "virtual-goal-transfer" => Box::new(virtual_goal_transfer::VirtualGoalTransfer::new(
            params,
            settings::VirtualGoalTransferSettings::default(),
        )),
        "newton-ilc-transfer" => Box::new(newton_ilc_transfer::IlcTransfer::new(
            params,
            settings::IlcTransferSettings::default(),
        )),
        #[cfg(feature = "torch")]
        "ppo" => Box::new(ppo::PpoLearner::new(ppo::default_policy(), false)),
        #[cfg(feature = "torch")]
        "ppo-finetune" => Box::new(ppo::PpoLearner::new(ppo::default_policy(), true)),
        #[cfg(feature = "torch")]
        "ppo-residual" => Box::new(ppo::PpoLearner::new(ppo::residual_policy(), false)),
        _ => {
            return Err(UnknownLearner {
                name: name.to_owned(),
            });
        }
    })
}
