//! The built-in learners' registry entries (SPEC §10): the one table that names them.
//!
//! Each learner's name, class, settings type, tune space and builder are written here
//! once, as a `const` [`LearnerEntry`]; the learners' own files read their name from their
//! entry, and [`entries`] lists them in the leaderboard's default order for
//! [`Registry::builtin`](super::registry::Registry::builtin). The settings types and their
//! ranges are in [`super::settings`] (and the learners' files), the reference values are
//! their [`Default`]s.
//!
//! The tune spaces \[ours\] are those `throwlab tune` has sampled since issue #19; the
//! committed files `eval/tuned/<scenario>/<learner>.toml` record the search that chose
//! each tuned setting.

use std::sync::{Arc, LazyLock};

use super::class::LearnerClass;
use super::class::LearnerClass::{BlackBox, ModelBased, ModelFree, Rl};
use super::registry::KnobScale::{Flag, Integer, Linear, Log};
use super::registry::{DynLearnerEntry, Knob, LearnerEntry, Registry};
use super::settings::{
    BroydenSettings, CemConfig, CmaesConfig, FdsaConfig, IlcSettings, IlcTransferSettings,
    LearnerSettings, NoSettings, NoSettingsFile, PgpeConfig, RlsIlcSettings, SecantIlcSettings,
    SettingsError, SpsaConfig, VirtualGoalSettings, VirtualGoalTransferSettings,
};
use super::{BuildError, VirtualGoalConfig, VirtualGoalLearner};
use super::{
    broyden_ilc, cem, cmaes, fdsa, newton_ilc, newton_ilc_transfer, pgpe, rls_ilc, secant_ilc,
    spsa, virtual_goal_transfer,
};
use crate::learner::Learner;

type Built = Result<Box<dyn Learner>, BuildError>;

fn virtual_goal(mut config: VirtualGoalConfig, gain: f64) -> Built {
    config.gain = gain;
    Ok(Box::new(
        VirtualGoalLearner::new(config).expect("reference inverse settings are valid"),
    ))
}

fn ilc(mut config: newton_ilc::IlcConfig, gain: f64, max_step: f64) -> Built {
    config.gain = gain;
    config.max_step = max_step;
    Ok(Box::new(newton_ilc::IlcLearner::new(config)))
}

/// The paper's learner (SPEC §9).
pub const VIRTUAL_GOAL: LearnerEntry<VirtualGoalSettings> =
    LearnerEntry::<VirtualGoalSettings>::new(
        super::virtual_goal::NAME,
        ModelBased,
        "the paper's learner: a virtual goal moved by k·e, the model inverted for it",
        |p, s| virtual_goal(VirtualGoalConfig::paper(p), s.gain),
    );

/// Its ablation without the actuator rows.
pub const VIRTUAL_GOAL_NOLIMITS: LearnerEntry<VirtualGoalSettings> =
    LearnerEntry::<VirtualGoalSettings>::new(
        super::virtual_goal::NOLIMITS_NAME,
        ModelBased,
        "the paper's learner without the τmax and θ̇max rows (ablation)",
        |p, s| virtual_goal(VirtualGoalConfig::without_actuator_limits(p), s.gain),
    );

/// The floor: the model inverted for the real goal, never learning.
pub const MODEL_INVERSE: LearnerEntry<NoSettings> = LearnerEntry::<NoSettings>::new(
    super::virtual_goal::MODEL_INVERSE_NAME,
    ModelBased,
    "the model inverted for the real goal every throw, never learning (the floor)",
    |p, _| {
        Ok(Box::new(
            VirtualGoalLearner::new(VirtualGoalConfig::model_inverse(p))
                .expect("reference defaults are valid"),
        ))
    },
);

const GAIN: Knob = Knob::new("gain", 0.3, 1.2, Linear);
const MAX_STEP: Knob = Knob::new("max_step", 0.02, 0.5, Log);
const ANCHOR: Knob = Knob::new("anchor_weight", 0.01, 3.0, Log);

/// Task-level Newton on the model Jacobian.
pub const NEWTON_ILC: LearnerEntry<IlcSettings> = LearnerEntry::<IlcSettings>::new(
    super::newton_ilc::NAME,
    ModelBased,
    "task-level Newton on the model Jacobian at the current command, inside F",
    |p, s| ilc(newton_ilc::IlcConfig::newton(p), s.gain, s.max_step),
)
.with_tune_space(&[GAIN, MAX_STEP]);

/// `newton-ilc` with Broyden's good update of the Jacobian.
pub const BROYDEN_ILC: LearnerEntry<BroydenSettings> = LearnerEntry::<BroydenSettings>::new(
    super::broyden_ilc::NAME,
    ModelBased,
    "newton-ilc, its Jacobian refined by Broyden's good update from each throw",
    |p, s| {
        let mut config = broyden_ilc::broyden_config(p);
        config.jacobian = newton_ilc::JacobianMode::Broyden {
            min_step: s.min_step,
        };
        ilc(config, s.gain, s.max_step)
    },
)
.with_tune_space(&[GAIN, MAX_STEP, Knob::new("min_step", 0.0005, 0.02, Log)]);

/// `secant-ilc` \[ours\]: the probe from below the apex noise (~2 mm) to far beyond the
/// local region, the trust radius as `newton-ilc`'s, the gain from a damped to an
/// over-relaxed step, the Broyden threshold and the acceptance margin around the noise,
/// the anchor from a slow pull to most of the way per step, and which axes to probe (a
/// draw with fewer than two is redrawn).
pub const SECANT_ILC: LearnerEntry<SecantIlcSettings> = LearnerEntry::<SecantIlcSettings>::new(
    super::secant_ilc::NAME,
    ModelFree,
    "task-level Newton on a probed secant Jacobian of the measured apex, Broyden updates, \
     trust-region steps inside F",
    |p, s| Ok(Box::new(secant_ilc::SecantIlc::new(p, *s)?)),
)
.with_tune_space(&[
    Knob::new("probe_size", 0.001, 0.08, Log),
    GAIN,
    MAX_STEP,
    Knob::new("min_update", 0.0005, 0.02, Log),
    Knob::new("accept_margin", 0.0005, 0.02, Log),
    Knob::new("max_failures", 1.0, 6.0, Integer),
    ANCHOR,
    Knob::new("probe_alpha", 0.0, 1.0, Flag),
    Knob::new("probe_beta", 0.0, 1.0, Flag),
    Knob::new("probe_theta", 0.0, 1.0, Flag),
]);

/// `rls-ilc` \[ours\]: memories from 2 to 100 throws, the dither as `secant-ilc`'s probe,
/// the prior on J over four decades.
pub const RLS_ILC: LearnerEntry<RlsIlcSettings> = LearnerEntry::<RlsIlcSettings>::new(
    super::rls_ilc::NAME,
    ModelFree,
    "Newton steps on a local affine model of the apex fitted by recursive least squares, \
     with a decaying dither",
    |p, s| Ok(Box::new(rls_ilc::RlsIlc::new(p, *s)?)),
)
.with_tune_space(&[
    Knob::new("forgetting", 0.5, 0.99, Linear),
    Knob::new("dither", 0.001, 0.05, Log),
    Knob::new("dither_min", 0.00001, 0.001, Log),
    Knob::new("prior_variance", 0.01, 100.0, Log),
    GAIN,
    MAX_STEP,
    ANCHOR,
]);

/// Gains of the stochastic approximation learners \[ours\]: a around the reference 0.3 over
/// three decades, A up to a quarter of a 400-throw budget's iterations, c from below the
/// throw noise (~2 mm of apex) to 10× the reference, Spall's exponents around their
/// asymptotic values.
const SA_SPACE: &[Knob] = &[
    Knob::new("a", 0.01, 30.0, Log),
    Knob::new("big_a", 0.0, 50.0, Linear),
    Knob::new("c", 0.001, 0.1, Log),
    Knob::new("alpha", 0.3, 1.0, Linear),
    Knob::new("gamma", 0.0, 0.3, Linear),
    Knob::new("max_step", 0.005, 0.2, Log),
];

/// Simultaneous-perturbation SA (Spall).
pub const SPSA: LearnerEntry<SpsaConfig> = LearnerEntry::<SpsaConfig>::new(
    super::spsa::NAME,
    BlackBox,
    "simultaneous-perturbation stochastic approximation (Spall)",
    |p, s| Ok(Box::new(spsa::spsa_with(p, *s))),
)
.with_tune_space(SA_SPACE);

/// Finite-difference SA (Kiefer–Wolfowitz).
pub const FDSA: LearnerEntry<FdsaConfig> = LearnerEntry::<FdsaConfig>::new(
    super::fdsa::NAME,
    BlackBox,
    "finite-difference stochastic approximation (Kiefer–Wolfowitz)",
    |p, s| Ok(Box::new(fdsa::fdsa_with(p, *s))),
)
.with_tune_space(SA_SPACE);

/// σ₀ from 0.002 (about the throw noise, ~2 mm of apex) to 0.2 (far beyond the prior's
/// 30–60 mm error, so the range cannot be what stops the search) \[ours\].
const SIGMA0: Knob = Knob::new("sigma0", 0.002, 0.2, Log);

/// CMA-ES (Hansen's defaults); populations from the smallest useful to ~2× Hansen's 7.
pub const CMAES: LearnerEntry<CmaesConfig> = LearnerEntry::<CmaesConfig>::new(
    super::cmaes::NAME,
    BlackBox,
    "CMA-ES over the scaled command (Hansen's defaults)",
    |p, s| Ok(Box::new(cmaes::cmaes_with(p, *s))),
)
.with_tune_space(&[
    SIGMA0,
    Knob::new("population", 4.0, 16.0, Integer),
    Knob::new("sigma_max", 0.05, 1.0, Log),
    // From about one σ₀ to wider than F (no box).
    Knob::new("box_width", 0.02, 4.0, Log),
]);

/// The cross-entropy method.
pub const CEM: LearnerEntry<CemConfig> = LearnerEntry::<CemConfig>::new(
    super::cem::NAME,
    BlackBox,
    "the cross-entropy method",
    |p, s| Ok(Box::new(cem::cem_with(p, *s))),
)
.with_tune_space(&[
    Knob::new("population", 4.0, 40.0, Integer),
    Knob::new("elite_fraction", 0.1, 0.5, Linear),
    Knob::new("smoothing", 0.2, 1.0, Linear),
    SIGMA0,
    Knob::new("sigma_min", 1e-5, 1e-2, Log),
    Knob::new("full_covariance", 0.0, 1.0, Flag),
]);

/// PGPE with symmetric sampling (Sehnke).
pub const PGPE: LearnerEntry<PgpeConfig> = LearnerEntry::<PgpeConfig>::new(
    super::pgpe::NAME,
    BlackBox,
    "policy gradients with parameter-based exploration, symmetric sampling (Sehnke)",
    |p, s| Ok(Box::new(pgpe::pgpe_with(p, *s))),
)
.with_tune_space(&[
    Knob::new("lr_mu", 0.02, 1.0, Log),
    Knob::new("lr_sigma", 0.005, 0.5, Log),
    SIGMA0,
    Knob::new("baseline_decay", 0.5, 0.99, Linear),
]);

/// The paper's learner with its offset carried to new goals (issue #14).
pub const VIRTUAL_GOAL_TRANSFER: LearnerEntry<VirtualGoalTransferSettings> =
    LearnerEntry::<VirtualGoalTransferSettings>::new(
        super::virtual_goal_transfer::NAME,
        ModelBased,
        "the paper's learner, its learned offset carried to new goals by a ridge regression \
     over goal space",
        |p, s| {
            Ok(Box::new(virtual_goal_transfer::VirtualGoalTransfer::new(
                p, *s,
            )))
        },
    );

/// `newton-ilc` with its command correction carried to new goals (issue #14).
pub const NEWTON_ILC_TRANSFER: LearnerEntry<IlcTransferSettings> =
    LearnerEntry::<IlcTransferSettings>::new(
        super::newton_ilc_transfer::NAME,
        ModelBased,
        "newton-ilc, its command correction carried to new goals by a ridge regression over \
     goal space",
        |p, s| Ok(Box::new(newton_ilc_transfer::IlcTransfer::new(p, *s))),
    );

/// A `ppo` learner on the policy `policy` gives (trained once per process), or the
/// error of training or building it ([`BuildError::Learner`]).
#[cfg(feature = "torch")]
fn ppo_learner(
    name: &'static str,
    policy: fn() -> Result<super::ppo::SharedPolicy, super::ppo::PpoError>,
    fine_tune: bool,
) -> Built {
    let failed = |e: super::ppo::PpoError| BuildError::Learner {
        learner: name,
        reason: e.to_string(),
    };
    let policy = policy().map_err(failed)?;
    Ok(Box::new(
        super::ppo::PpoLearner::new(policy, fine_tune).map_err(failed)?,
    ))
}

/// Without the feature `torch` the `ppo` entries are not registered; their builder is
/// never called.
#[cfg(not(feature = "torch"))]
fn torch_missing() -> Built {
    Err(BuildError::NeedsFeature("torch"))
}

/// A goal-conditioned PPO policy trained on random goals (feature `torch`).
pub const PPO: LearnerEntry<NoSettingsFile> = LearnerEntry::<NoSettingsFile>::new(
    super::torch_names::PPO,
    Rl,
    "a goal-conditioned PPO policy trained over random goals (feature torch)",
    |_, _| {
        #[cfg(feature = "torch")]
        return ppo_learner(super::torch_names::PPO, super::ppo::default_policy, false);
        #[cfg(not(feature = "torch"))]
        return torch_missing();
    },
)
.not_by_default();

/// `ppo`, fine-tuned on the episode's throws.
pub const PPO_FINETUNE: LearnerEntry<NoSettingsFile> = LearnerEntry::<NoSettingsFile>::new(
    super::torch_names::PPO_FINETUNE,
    Rl,
    "ppo, its policy fine-tuned on the episode's throws (feature torch)",
    |_, _| {
        #[cfg(feature = "torch")]
        return ppo_learner(
            super::torch_names::PPO_FINETUNE,
            super::ppo::default_policy,
            true,
        );
        #[cfg(not(feature = "torch"))]
        return torch_missing();
    },
)
.not_by_default();

/// A residual policy on the `model-inverse` command.
pub const PPO_RESIDUAL: LearnerEntry<NoSettingsFile> = LearnerEntry::<NoSettingsFile>::new(
    super::torch_names::PPO_RESIDUAL,
    ModelBased,
    "a PPO policy's bounded correction to the model-inverse command (feature torch)",
    |_, _| {
        #[cfg(feature = "torch")]
        return ppo_learner(
            super::torch_names::PPO_RESIDUAL,
            super::ppo::residual_policy,
            false,
        );
        #[cfg(not(feature = "torch"))]
        return torch_missing();
    },
)
.not_by_default();

/// The `torch` learners' entries, registered only with the feature `torch` (their classes
/// are known without it, for external episodes named after them).
pub const TORCH_ENTRIES: [LearnerEntry<NoSettingsFile>; 3] = [PPO, PPO_FINETUNE, PPO_RESIDUAL];

/// Every built-in entry in the leaderboard's default order, then (feature `torch`) the
/// `torch` learners.
pub fn entries() -> Vec<Arc<dyn DynLearnerEntry>> {
    #[allow(unused_mut)]
    let mut out: Vec<Arc<dyn DynLearnerEntry>> = vec![
        Arc::new(VIRTUAL_GOAL),
        Arc::new(VIRTUAL_GOAL_NOLIMITS),
        Arc::new(MODEL_INVERSE),
        Arc::new(NEWTON_ILC),
        Arc::new(BROYDEN_ILC),
        Arc::new(SECANT_ILC),
        Arc::new(RLS_ILC),
        Arc::new(SPSA),
        Arc::new(FDSA),
        Arc::new(CMAES),
        Arc::new(CEM),
        Arc::new(PGPE),
        Arc::new(VIRTUAL_GOAL_TRANSFER),
        Arc::new(NEWTON_ILC_TRANSFER),
    ];
    #[cfg(feature = "torch")]
    out.extend(
        TORCH_ENTRIES
            .iter()
            .map(|e| Arc::new(*e) as Arc<dyn DynLearnerEntry>),
    );
    out
}

/// The built-in registry, built once from [`entries`].
static BUILTIN: LazyLock<Arc<Registry>> = LazyLock::new(|| {
    let mut r = Registry::new();
    for e in entries() {
        r.register_dyn(e)
            .unwrap_or_else(|e| panic!("a built-in registry entry is malformed: {e}"));
    }
    Arc::new(r)
});

// The built-in registry's constructors live beside its table, so that the registry's own
// module does not depend on the learners it holds.
impl Registry {
    /// The built-in learners (this table), shared.
    pub fn builtin() -> Arc<Registry> {
        Arc::clone(&BUILTIN)
    }

    /// A copy of the built-in registry to register more learners in.
    pub fn with_builtins() -> Registry {
        (*BUILTIN).as_ref().clone()
    }
}

/// The class of the built-in learner `name` from its registry entry
/// (this table), the `torch` learners' included with or without the feature (so
/// that external episodes named after them keep their class); `None` for a name the
/// built-in registry does not know. [`Registry::class_of`] for any registry.
pub fn class_of(name: &str) -> Option<LearnerClass> {
    Registry::builtin().class_of(name).or_else(|| {
        TORCH_ENTRIES
            .iter()
            .find(|e| e.name == name)
            .map(|e| e.class)
    })
}

// The erased settings' shortcuts to the built-in registry (here, not in `erased`, so that
// the erased form does not depend on the registry that checks it).
impl LearnerSettings {
    /// The reference settings of the built-in learner `name` (`None` for a name without
    /// settings, e.g. an unknown one or `ppo`); [`Registry::reference`] for any registry.
    pub fn reference(name: &str) -> Option<LearnerSettings> {
        Registry::builtin().reference(name)
    }

    /// Checks the settings against their built-in learner's entry: known learner, known
    /// fields of the right type, every field in its range (see [`super::settings`]);
    /// [`Registry::resolve`] for any registry.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Registry::builtin().resolve(self).map(|_| ())
    }
}
