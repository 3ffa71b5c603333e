//! The learners' settings as data: one serde struct per learner, validated, read from
//! TOML by the CLI (`--learner-config FILE`), by Python (`Learner(name, settings=...)`)
//! and by the tuner (`throwlab tune`), which writes the chosen ones to
//! `eval/tuned/<scenario>/<learner>.toml`.
//!
//! A settings file names its learner as its one top-level table, with any subset of the
//! fields (the others keep their defaults):
//!
//! ```toml
//! [spsa]
//! a = 0.5
//! big_a = 20.0
//! ```
//!
//! | learner | settings | fields (defaults: the learner's reference values, see its file) |
//! |---|---|---|
//! | `virtual-goal`, `virtual-goal-nolimits` | [`VirtualGoalSettings`] | `gain` (k of eq. 18) |
//! | `model-inverse` | none (`[model-inverse]` empty) | — |
//! | `newton-ilc` | [`IlcSettings`] | `gain`, `max_step` |
//! | `broyden-ilc` | [`BroydenSettings`] | `gain`, `max_step`, `min_step` |
//! | `secant-ilc` | [`SecantIlcSettings`] | `probe_size`, `gain`, `max_step`, `min_update`, `accept_margin`, `max_failures`, `damping` |
//! | `rls-ilc` | [`RlsIlcSettings`] | `forgetting`, `apex_noise`, `prior_variance`, `dither`, `dither_min`, `gain`, `max_step`, `damping` |
//! | `spsa` | [`SpsaConfig`] | `a`, `big_a`, `c`, `alpha`, `gamma`, `max_step` |
//! | `fdsa` | [`FdsaConfig`] | the same as `spsa` |
//! | `cmaes` | [`CmaesConfig`] | `sigma0`, `population`, `sigma_max`, `active`, `box_width` |
//! | `cem` | [`CemConfig`] | `population`, `elite_fraction`, `smoothing`, `sigma0`, `sigma_min`, `full_covariance` |
//! | `pgpe` | [`PgpeConfig`] | `lr_mu`, `lr_sigma`, `sigma0`, `sigma_bounds`, `baseline_decay` |
//! | `virtual-goal-transfer` | [`VirtualGoalTransferSettings`] | `gain`, `features`, `ridge`, `max_offset` |
//! | `newton-ilc-transfer` | [`IlcTransferSettings`] | `gain`, `max_step`, `features`, `ridge`, `max_correction`, `carry` |
//!
//! Every field has a documented range \[ours: wide enough for any budget we tune for,
//! narrow enough that no setting makes a learner divide by zero or loop]; a value outside
//! it is a [`SettingsError::OutOfRange`] naming the learner and the field. Unknown fields
//! are refused by serde (`deny_unknown_fields`).

use serde::{Deserialize, Serialize};

pub use super::erased::LearnerSettings;
pub use super::registry::Settings;

pub use super::cem::CemConfig;
pub use super::cmaes::CmaesConfig;
pub use super::common::GoalFeatures;
pub use super::fdsa::FdsaConfig;
pub use super::pgpe::PgpeConfig;
pub use super::rls_ilc::RlsIlcSettings;
pub use super::secant_ilc::SecantIlcSettings;
pub use super::spsa::SpsaConfig;

/// Settings of the `virtual-goal` learners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VirtualGoalSettings {
    /// Learning gain k of eq. 18, in [0, 1]. Default 0.7 \[paper\].
    pub gain: f64,
}

impl Default for VirtualGoalSettings {
    fn default() -> Self {
        VirtualGoalSettings { gain: 0.7 }
    }
}

/// Settings of `newton-ilc`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IlcSettings {
    /// Step gain k (Δz solves J Δz = k e), in [0.001, 2]. Default 1 (a full Newton step).
    pub gain: f64,
    /// Largest step ‖Δz‖, scaled units, in [1e-6, 1]. Default 0.1.
    pub max_step: f64,
}

impl Default for IlcSettings {
    fn default() -> Self {
        IlcSettings {
            gain: 1.0,
            max_step: 0.1,
        }
    }
}

/// Settings of `broyden-ilc`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BroydenSettings {
    /// Step gain k, in [0.001, 2]. Default 1.
    pub gain: f64,
    /// Largest step ‖Δz‖, scaled units, in [1e-6, 1]. Default 0.1.
    pub max_step: f64,
    /// Smallest step that updates the Jacobian, scaled units, in [0, 1]. Default 0.002.
    pub min_step: f64,
}

impl Default for BroydenSettings {
    fn default() -> Self {
        BroydenSettings {
            gain: 1.0,
            max_step: 0.1,
            min_step: super::broyden_ilc::BROYDEN_MIN_STEP,
        }
    }
}

/// Settings of `virtual-goal-transfer` (issue #14; the learner's file documents the
/// method).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VirtualGoalTransferSettings {
    /// Learning gain k of eq. 18, in [0, 1]. Default 0.7 \[paper\].
    pub gain: f64,
    /// Features of the regression of the learned offset x̂ − g over goal space
    /// (`constant`, `affine`, `quadratic`; see [`GoalFeatures`]). Default `affine`
    /// \[ours: three learned goals determine an affine offset\].
    pub features: GoalFeatures,
    /// Ridge penalty λ of that regression (on coefficients in m, features in [−1, 1]),
    /// in [1e-6, 1e3]. Default 0.1 \[ours: a tenth of one goal's weight\].
    pub ridge: f64,
    /// Largest transferred offset ‖d̂‖, m, in [0, 0.5]. Default 0.1 \[ours: about twice
    /// the model's largest error over G\].
    pub max_offset: f64,
}

impl Default for VirtualGoalTransferSettings {
    fn default() -> Self {
        VirtualGoalTransferSettings {
            gain: 0.7,
            features: GoalFeatures::Affine,
            ridge: 0.1,
            max_offset: 0.1,
        }
    }
}

/// Settings of `newton-ilc-transfer` (issue #14; the learner's file documents the method).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IlcTransferSettings {
    /// Step gain k (Δz solves J Δz = k e), in [0.001, 2]. Default 1 (as `newton-ilc`).
    pub gain: f64,
    /// Largest step ‖Δz‖, scaled units, in [1e-6, 1]. Default 0.1 (as `newton-ilc`).
    pub max_step: f64,
    /// Features of the regression of the command correction z − z₀ over goal space.
    /// Default `affine` \[ours\].
    pub features: GoalFeatures,
    /// Ridge penalty λ of that regression (coefficients in scaled units, features in
    /// [−1, 1]), in [1e-6, 1e3]. Default 0.1 \[ours\].
    pub ridge: f64,
    /// Largest transferred correction ‖ĉ‖, scaled units, in [0, 2]. Default 0.3 \[ours:
    /// three times the largest Newton step\].
    pub max_correction: f64,
    /// What the regression carries: the command correction itself, or its image in apex
    /// space mapped back through the model Jacobian at the new goal. Default
    /// [`CorrectionCarry::ApexImage`] \[ours, measured: see
    /// [`super::newton_ilc_transfer`]\].
    pub carry: CorrectionCarry,
}

/// How `newton-ilc-transfer` carries a command correction c = z − z₀(g) to a new goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CorrectionCarry {
    /// Regress c over goal space and start the new goal at z₀ + ĉ.
    Command,
    /// Regress the apex shift J(z₀) c the correction makes on the model (m), and start
    /// the new goal at z₀ + Δz with Δz the minimum-norm step inside F that makes the
    /// predicted shift on the model Jacobian at the new goal's z₀.
    ApexImage,
}

impl Default for IlcTransferSettings {
    fn default() -> Self {
        IlcTransferSettings {
            gain: 1.0,
            max_step: 0.1,
            features: GoalFeatures::Affine,
            ridge: 0.1,
            max_correction: 0.3,
            carry: CorrectionCarry::ApexImage,
        }
    }
}

/// `model-inverse` has no settings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoSettings {}

/// `ppo` and the other `torch` learners take no settings file (their knobs are the
/// pretrained policy's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoSettingsFile {}

pub use super::settings_error::{SettingsError, check_range};
pub(super) use check_range as check;

/// The gains of the stochastic-approximation learners (`spsa`, `fdsa`): a, A, c, α, γ and
/// the step limit.
fn check_sa(learner: &'static str, gains: [f64; 6]) -> Result<(), SettingsError> {
    let [a, big_a, c, alpha, gamma, max_step] = gains;
    check(learner, "a", a, 1e-6, 100.0)?;
    check(learner, "big_a", big_a, 0.0, 1e4)?;
    check(learner, "c", c, 1e-6, 0.5)?;
    check(learner, "alpha", alpha, 0.1, 1.5)?;
    check(learner, "gamma", gamma, 0.0, 1.0)?;
    check(learner, "max_step", max_step, 1e-6, 1.0)
}

impl Settings for VirtualGoalSettings {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        check(l, "gain", self.gain, 0.0, 1.0)
    }
}

impl Settings for NoSettings {
    fn validate(&self, _: &'static str) -> Result<(), SettingsError> {
        Ok(())
    }
}

impl Settings for NoSettingsFile {
    const TAKES_FILE: bool = false;
    fn validate(&self, _: &'static str) -> Result<(), SettingsError> {
        Ok(())
    }
}

impl Settings for IlcSettings {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        check(l, "gain", self.gain, 1e-3, 2.0)?;
        check(l, "max_step", self.max_step, 1e-6, 1.0)
    }
}

impl Settings for BroydenSettings {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        check(l, "gain", self.gain, 1e-3, 2.0)?;
        check(l, "max_step", self.max_step, 1e-6, 1.0)?;
        check(l, "min_step", self.min_step, 0.0, 1.0)
    }
}

impl Settings for SecantIlcSettings {
    fn validate(&self, _: &'static str) -> Result<(), SettingsError> {
        SecantIlcSettings::validate(self)
    }
}

impl Settings for RlsIlcSettings {
    fn validate(&self, _: &'static str) -> Result<(), SettingsError> {
        RlsIlcSettings::validate(self)
    }
}

impl Settings for SpsaConfig {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        let s = self;
        check_sa(l, [s.a, s.big_a, s.c, s.alpha, s.gamma, s.max_step])
    }
}

impl Settings for FdsaConfig {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        let s = self;
        check_sa(l, [s.a, s.big_a, s.c, s.alpha, s.gamma, s.max_step])
    }
}

impl Settings for CmaesConfig {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        let s = self;
        check(l, "sigma0", s.sigma0, 1e-5, 0.5)?;
        check(l, "population", s.population as f64, 2.0, 256.0)?;
        check(l, "sigma_max", s.sigma_max, 1e-5, 1.0)?;
        check(l, "box_width", s.box_width, 1e-3, 4.0)?;
        if s.sigma0 > s.sigma_max {
            return Err(SettingsError::Inconsistent {
                learner: l,
                reason: format!(
                    "sigma0 = {} is above sigma_max = {}; raise sigma_max or lower sigma0",
                    s.sigma0, s.sigma_max
                ),
            });
        }
        Ok(())
    }
}

impl Settings for CemConfig {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        let s = self;
        check(l, "population", s.population as f64, 2.0, 1000.0)?;
        check(l, "elite_fraction", s.elite_fraction, 1e-3, 1.0)?;
        check(l, "smoothing", s.smoothing, 1e-3, 1.0)?;
        check(l, "sigma0", s.sigma0, 1e-6, 0.5)?;
        check(l, "sigma_min", s.sigma_min, 0.0, 0.5)
    }
}

impl Settings for PgpeConfig {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        let s = self;
        check(l, "lr_mu", s.lr_mu, 1e-6, 10.0)?;
        check(l, "lr_sigma", s.lr_sigma, 0.0, 10.0)?;
        check(l, "sigma0", s.sigma0, 1e-6, 0.5)?;
        check(l, "sigma_bounds[0]", s.sigma_bounds.0, 0.0, 1.0)?;
        check(l, "sigma_bounds[1]", s.sigma_bounds.1, 1e-6, 1.0)?;
        check(l, "baseline_decay", s.baseline_decay, 0.0, 1.0)?;
        if s.sigma_bounds.0 > s.sigma_bounds.1 {
            return Err(SettingsError::Inconsistent {
                learner: l,
                reason: format!(
                    "sigma_bounds = [{}, {}] is not an interval; give [low, high] with low ≤ high",
                    s.sigma_bounds.0, s.sigma_bounds.1
                ),
            });
        }
        Ok(())
    }
}

impl Settings for VirtualGoalTransferSettings {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        check(l, "gain", self.gain, 0.0, 1.0)?;
        check(l, "ridge", self.ridge, 1e-6, 1e3)?;
        check(l, "max_offset", self.max_offset, 0.0, 0.5)
    }
}

impl Settings for IlcTransferSettings {
    fn validate(&self, l: &'static str) -> Result<(), SettingsError> {
        check(l, "gain", self.gain, 1e-3, 2.0)?;
        check(l, "max_step", self.max_step, 1e-6, 1.0)?;
        check(l, "ridge", self.ridge, 1e-6, 1e3)?;
        check(l, "max_correction", self.max_correction, 0.0, 2.0)
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::{LEARNER_NAMES, builtin};

    #[test]
    fn every_learner_has_valid_reference_settings_named_after_it() {
        for name in LEARNER_NAMES.iter() {
            let s = LearnerSettings::reference(name).expect("a settings struct per learner");
            assert_eq!(s.learner(), *name);
            s.validate().unwrap();
        }
        assert!(LearnerSettings::reference("ppo").is_none());
    }

    #[test]
    fn out_of_range_fields_are_named() {
        let s = builtin::SPSA.settings(&SpsaConfig {
            c: 0.0,
            ..SpsaConfig::default()
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("`spsa`") && e.contains("`c`"), "{e}");
        let s = builtin::CMAES.settings(&CmaesConfig {
            sigma0: 0.3,
            sigma_max: 0.1,
            ..CmaesConfig::default()
        });
        assert!(matches!(
            s.validate(),
            Err(SettingsError::Inconsistent { .. })
        ));
        let s = builtin::CEM.settings(&CemConfig {
            population: 0,
            ..CemConfig::default()
        });
        assert!(s.validate().unwrap_err().to_string().contains("population"));
        let s = builtin::VIRTUAL_GOAL.settings(&VirtualGoalSettings { gain: f64::NAN });
        assert!(s.validate().is_err());
        let s = builtin::VIRTUAL_GOAL_TRANSFER.settings(&VirtualGoalTransferSettings {
            ridge: 0.0,
            ..VirtualGoalTransferSettings::default()
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("`virtual-goal-transfer`") && e.contains("`ridge`"),
            "{e}"
        );
        let s = builtin::NEWTON_ILC_TRANSFER.settings(&IlcTransferSettings {
            max_correction: f64::INFINITY,
            ..IlcTransferSettings::default()
        });
        // A non-finite value has no JSON number: it is refused as a value of the wrong type.
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("`newton-ilc-transfer`"), "{e}");
        let s = builtin::NEWTON_ILC_TRANSFER.settings(&IlcTransferSettings {
            max_correction: 3.0,
            ..IlcTransferSettings::default()
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("max_correction"), "{e}");
    }

    #[test]
    fn transfer_features_parse_by_name_and_refuse_unknown_ones() {
        let s: LearnerSettings = serde_json::from_str(
            r#"{"virtual-goal-transfer": {"features": "quadratic", "ridge": 0.5}}"#,
        )
        .unwrap();
        s.validate().unwrap();
        let c: VirtualGoalTransferSettings = s.typed().unwrap();
        assert_eq!(c.features, GoalFeatures::Quadratic);
        assert_eq!(c.ridge, 0.5);
        assert_eq!(c.gain, 0.7);
        let s: LearnerSettings =
            serde_json::from_str(r#"{"newton-ilc-transfer": {"features": "cubic"}}"#).unwrap();
        assert!(s.validate().is_err());
    }

    #[test]
    fn json_round_trip_keeps_every_field() {
        for name in LEARNER_NAMES.iter() {
            let s = LearnerSettings::reference(name).unwrap();
            let text = serde_json::to_string(&s).unwrap();
            let back: LearnerSettings = serde_json::from_str(&text).unwrap();
            assert_eq!(back, s);
        }
        let partial: LearnerSettings = serde_json::from_str(r#"{"spsa": {"a": 0.5}}"#).unwrap();
        let c: SpsaConfig = partial.typed().unwrap();
        assert_eq!(c.a, 0.5);
        assert_eq!(c.c, SpsaConfig::default().c);
        let unknown: LearnerSettings = serde_json::from_str(r#"{"spsa": {"b": 0.5}}"#).unwrap();
        assert!(unknown.validate().is_err());
        assert!(serde_json::from_str::<LearnerSettings>(r#"{}"#).is_err());
        assert!(serde_json::from_str::<LearnerSettings>(r#"{"spsa": {}, "cem": {}}"#).is_err());
        assert!(serde_json::from_str::<LearnerSettings>(r#"{"spsa": 3}"#).is_err());
    }
}
