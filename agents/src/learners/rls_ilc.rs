//! `rls-ilc`: model-free task-level Newton on a local affine model of the measured 2-d
//! apex, fitted by recursive least squares with forgetting (SPEC §10, class
//! `model-free`).
//!
//! References: recursive least squares with exponential forgetting in Kalman form
//! (Ljung & Söderström, *Theory and Practice of Recursive Identification*, 1983, ch. 2;
//! Åström & Wittenmark, *Adaptive Control*, 2nd ed. 1995, §2.2), the certainty-equivalence
//! adaptive controller with a decaying probing dither (Åström & Wittenmark ch. 7, "dual
//! control" in its simplest form), and the constrained Gauss–Newton step of
//! [`super::trust_region`]. No throwing model: like every model-free learner it knows the
//! actuator rows h_M and starts at the goal's `model-inverse` command.
//!
//! There is no probe phase. At each goal the learner fits y ≈ J (z − z_c) + y_c (the apex
//! y in the scaled command z around the goal's start command z_c; 8 parameters θ, two
//! outputs sharing one regressor φ = (z − z_c, 1)) with the Kalman form of RLS:
//!
//! ```text
//! P ← P / λ;   K = P φ / (φᵀ P φ + σ²);   θ ← θ + K (y − θᵀφ)ᵀ;   P ← P − K φᵀ P
//! ```
//!
//! with forgetting λ (`forgetting`), σ the apex noise (`apex_noise`) and the prior
//! P₀ = diag(`prior_variance` ·I₃, 1 m²) (a vague prior: nothing is known of J, and the
//! offset is set by the first throw). After every measured throw the base command moves by
//! the constrained Gauss–Newton step on the fitted model, r = k (g − ŷ(z_base)), inside F
//! and ‖Δz‖ ≤ `max_step`, cautious (it minimises the expected miss under the fit's
//! covariance of J, so it asks little of a J not yet identified); the command thrown is
//! the base plus a Gaussian dither of
//! per-coordinate standard deviation
//!
//! ```text
//! σ_d = clamp(dither · tr P_J / tr P_J,0, dither_min, dither)
//! ```
//!
//! which is large while J is unknown (the dither is the exploration that identifies J)
//! and decays as the fit firms up; forgetting keeps P_J from vanishing, so the dither
//! never stops entirely (persistent excitation): it settles where the information it
//! brings balances what is forgotten, σ_d³ ≈ `dither` · σ² (1 − λ) / `prior_variance`
//! (or at `dither_min` if that is larger); without forgetting (λ = 1) it decays like 1/n. Every thrown command is projected onto
//! F. The J estimate of the last goal is the prior mean of J at the next one (its
//! covariance reset to the prior). A throw without measurement teaches nothing.
//!
//! Defaults \[ours\]: the fields of [`RlsIlcSettings`], the values `throwlab tune` chose on
//! seeds 1000–1031 of `budget` (256 trials; `eval/tuned/budget/rls-ilc.toml` and its
//! trials CSV hold the search), so every scenario runs the tuned learner. Deterministic
//! given the episode seed (the dither comes from the learner's own seeded generator).

use nalgebra::{Matrix2x3, Matrix3, Matrix4, SMatrix, Vector4};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use throwlab_env::ArmCommand;

use super::common::{GoalSlots, Prior, Rng, rng_from_seed};
use super::settings_error::{SettingsError, check_range as check};
use super::trust_region::{StepProblem, StepStatus, trust_region_step};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// Settings of `rls-ilc` (TOML table `[rls-ilc]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RlsIlcSettings {
    /// Forgetting factor λ, in [0.5, 1]. Default 0.8 (an effective memory of ~5 throws).
    pub forgetting: f64,
    /// Apex noise σ of the fit, m, in [1e-5, 0.05]. Default 0.0015 (one throw's spread).
    pub apex_noise: f64,
    /// Prior variance of each entry of J, (m per scaled unit)², in [1e-4, 1e4]. Default 91.2
    /// (vague: the entries are of order 1).
    pub prior_variance: f64,
    /// Dither standard deviation while J is unknown, scaled units, in [1e-5, 0.2].
    /// Default 0.0336.
    pub dither: f64,
    /// Smallest dither, scaled units, in [0, 0.2], ≤ `dither`. Default 0.000525.
    pub dither_min: f64,
    /// Step gain k, in [0.05, 1.5]. Default 0.991.
    pub gain: f64,
    /// Largest step ‖Δz‖, scaled units, in [1e-4, 1]. Default 0.102.
    pub max_step: f64,
    /// Levenberg–Marquardt damping μ of the step, relative to tr JᵀJ / 3, in [1e-6, 1].
    /// Default 1e-3.
    pub damping: f64,
    /// Weight w of the anchor, the goal's start command, against the damping, in
    /// [0, 100]: each step moves w / (1 + w) of the way along the estimated null direction
    /// toward the family member nearest the start ([`super::trust_region`]). Default 0.027.
    pub anchor_weight: f64,
}

impl Default for RlsIlcSettings {
    fn default() -> Self {
        RlsIlcSettings {
            forgetting: 0.8,
            apex_noise: 0.0015,
            prior_variance: 91.2,
            dither: 0.0336,
            dither_min: 0.000525,
            gain: 0.991,
            max_step: 0.102,
            damping: 1e-3,
            anchor_weight: 0.027,
        }
    }
}

impl RlsIlcSettings {
    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let l = NAME;
        check(l, "forgetting", self.forgetting, 0.5, 1.0)?;
        check(l, "apex_noise", self.apex_noise, 1e-5, 0.05)?;
        check(l, "prior_variance", self.prior_variance, 1e-4, 1e4)?;
        check(l, "dither", self.dither, 1e-5, 0.2)?;
        check(l, "dither_min", self.dither_min, 0.0, 0.2)?;
        check(l, "gain", self.gain, 0.05, 1.5)?;
        check(l, "max_step", self.max_step, 1e-4, 1.0)?;
        check(l, "damping", self.damping, 1e-6, 1.0)?;
        check(l, "anchor_weight", self.anchor_weight, 0.0, 100.0)?;
        if self.dither_min > self.dither {
            return Err(SettingsError::Inconsistent {
                learner: l,
                reason: format!(
                    "dither_min = {} is above dither = {}; give dither_min ≤ dither",
                    self.dither_min, self.dither
                ),
            });
        }
        Ok(())
    }
}

/// The affine fit of one goal: θ (rows: J's three columns, then the offset; columns: x,
/// y) and its covariance P (shared by both outputs).
#[derive(Debug, Clone, Copy)]
struct AffineFit {
    center: [f64; 3],
    theta: SMatrix<f64, 4, 2>,
    p: Matrix4<f64>,
    /// Whether the offset has been seen (the first measured throw).
    measured: bool,
}

impl AffineFit {
    fn new(center: [f64; 3], j: Option<Matrix2x3<f64>>, s: &RlsIlcSettings) -> Self {
        let mut theta = SMatrix::<f64, 4, 2>::zeros();
        if let Some(j) = j {
            for c in 0..3 {
                theta[(c, 0)] = j[(0, c)];
                theta[(c, 1)] = j[(1, c)];
            }
        }
        let v = s.prior_variance;
        AffineFit {
            center,
            theta,
            p: Matrix4::from_diagonal(&Vector4::new(v, v, v, 1.0)),
            measured: false,
        }
    }

    fn regressor(&self, z: &[f64; 3]) -> Vector4<f64> {
        Vector4::new(
            z[0] - self.center[0],
            z[1] - self.center[1],
            z[2] - self.center[2],
            1.0,
        )
    }

    fn predict(&self, z: &[f64; 3]) -> [f64; 2] {
        let y = self.theta.transpose() * self.regressor(z);
        [y[0], y[1]]
    }

    fn jacobian(&self) -> Matrix2x3<f64> {
        Matrix2x3::new(
            self.theta[(0, 0)],
            self.theta[(1, 0)],
            self.theta[(2, 0)],
            self.theta[(0, 1)],
            self.theta[(1, 1)],
            self.theta[(2, 1)],
        )
    }

    /// One RLS update in Kalman form; a non-finite result leaves the fit unchanged.
    fn update(&mut self, z: &[f64; 3], y: [f64; 2], s: &RlsIlcSettings) {
        let phi = self.regressor(z);
        let p = self.p / s.forgetting;
        let pphi = p * phi;
        let denom = phi.dot(&pphi) + s.apex_noise * s.apex_noise;
        let k = pphi / denom;
        let pred = self.theta.transpose() * phi;
        let innovation = nalgebra::RowVector2::new(y[0] - pred[0], y[1] - pred[1]);
        let theta = self.theta + k * innovation;
        let mut p_new = p - k * pphi.transpose();
        // Symmetric, and bounded by the prior (covariance windup under forgetting).
        p_new = 0.5 * (p_new + p_new.transpose());
        let cap = 10.0 * s.prior_variance.max(1.0);
        if theta.iter().chain(p_new.iter()).all(|v| v.is_finite()) && p_new.trace() <= cap * 4.0 {
            self.theta = theta;
            self.p = p_new;
        } else if theta.iter().all(|v| v.is_finite()) {
            self.theta = theta;
        }
        self.measured = true;
    }

    /// The covariance of each row of J: the J block of P (both outputs share it).
    fn jacobian_covariance(&self) -> Matrix3<f64> {
        self.p.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// tr P_J (the J block of P).
    fn jacobian_variance(&self) -> f64 {
        self.p[(0, 0)] + self.p[(1, 1)] + self.p[(2, 2)]
    }
}

#[derive(Debug, Clone)]
struct GoalState {
    /// The base command (the thrown command is it plus the dither).
    base: [f64; 3],
    fit: AffineFit,
}

/// The `rls-ilc` learner.
pub struct RlsIlc {
    settings: RlsIlcSettings,
    prior: Prior,
    slots: GoalSlots<GoalState>,
    last_jacobian: Option<Matrix2x3<f64>>,
    rng: Rng,
    pending: Option<([f64; 2], [f64; 3])>,
}

/// Salt of the learner's generator.
const SALT: u64 = 0x7215_11C0;

impl RlsIlc {
    /// A learner on the nominal model `params` (used only for the start command and the
    /// actuator rows) with `settings` (validated).
    pub fn new(params: ModelParams, settings: RlsIlcSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        Ok(RlsIlc {
            settings,
            prior: Prior::new(params),
            slots: GoalSlots::default(),
            last_jacobian: None,
            rng: rng_from_seed(0, SALT),
            pending: None,
        })
    }

    /// The dither's standard deviation at a goal with fit `fit`.
    fn dither_scale(&self, fit: &AffineFit) -> f64 {
        let s = &self.settings;
        let ratio = (fit.jacobian_variance() / (3.0 * s.prior_variance)).max(0.0);
        (s.dither * ratio).clamp(s.dither_min, s.dither)
    }
}

impl Learner for RlsIlc {
    fn name(&self) -> &str {
        NAME
    }

    fn reset(&mut self, seed: u64) {
        self.slots.clear();
        self.last_jacobian = None;
        self.rng = rng_from_seed(seed, SALT);
        self.pending = None;
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let goal = context.goal;
        let z0 = self.prior.z_for(goal);
        let (carried, s) = (self.last_jacobian, self.settings);
        let state = self.slots.get_or_insert_with(goal, || GoalState {
            base: z0,
            fit: AffineFit::new(z0, carried, &s),
        });
        let (base, fit) = (state.base, state.fit);
        let sd = self.dither_scale(&fit);

        let mut z = base;
        for zi in &mut z {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            *zi += sd * n;
        }
        let f = self.prior.feasible();
        let thrown = f.project_or(&z, &base);
        self.pending = Some((goal, thrown));
        f.safe_command(&thrown, &z0)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        let Some((goal, asked)) = self.pending.take() else {
            return;
        };
        let f = *self.prior.feasible();
        let s = self.settings;
        let Some(state) = self.slots.get_mut(goal) else {
            return;
        };
        let Some(y) = outcome
            .measured_apex
            .filter(|y| y.iter().all(|v| v.is_finite()))
        else {
            return;
        };
        let thrown = f.project_or(&f.to_z(&outcome.command), &asked);
        state.fit.update(&thrown, y, &s);
        let j = state.fit.jacobian();
        let predicted = state.fit.predict(&state.base);
        let r = [
            s.gain * (goal[0] - predicted[0]),
            s.gain * (goal[1] - predicted[1]),
        ];
        let anchor = state.fit.center;
        let covariance = state.fit.jacobian_covariance();
        let problem = StepProblem {
            jacobian: &j,
            jacobian_covariance: &covariance,
            wanted: r,
            from: &state.base,
            anchor: &anchor,
            anchor_weight: s.anchor_weight,
            max_step: s.max_step,
            damping: s.damping,
        };
        let (next, status) = trust_region_step(&problem, &f);
        if status == StepStatus::Solved {
            state.base = next;
        }
        self.last_jacobian = Some(j);
    }
}

/// The `rls-ilc` learner with its reference settings.
pub fn rls_ilc(params: ModelParams) -> RlsIlc {
    RlsIlc::new(params, RlsIlcSettings::default()).expect("reference settings are valid")
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "rls-ilc";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::common::throw_at_biased_model;

    #[test]
    fn identifies_and_converges_on_a_biased_robot_without_a_model() {
        let p = ModelParams::default();
        let mut l = rls_ilc(p);
        l.reset(3);
        let goal = [0.15, 0.35];
        let bias = |a: [f64; 2]| [a[0] - 0.03, a[1] - 0.02];
        let errors: Vec<f64> = (0..30)
            .map(|i| throw_at_biased_model(&mut l, &p, i, goal, bias))
            .collect();
        assert!(errors[0] > 0.02, "{errors:?}");
        // Converged to the dither's spread: with forgetting the dither settles where its
        // information balances what is forgotten, σ_d³ ≈ dither · σ² (1 − λ) / prior
        // (about 0.001 scaled units, 1–2 mm of apex, with the reference settings).
        let mut tail = errors[20..].to_vec();
        tail.sort_by(f64::total_cmp);
        assert!(tail[5] < 0.003, "last errors {tail:?} (all {errors:?})");
        assert!(tail[9] < 0.02, "last errors {tail:?} (all {errors:?})");
    }

    #[test]
    fn the_fit_recovers_an_affine_map() {
        let s = RlsIlcSettings {
            forgetting: 1.0,
            apex_noise: 1e-6,
            ..RlsIlcSettings::default()
        };
        let mut fit = AffineFit::new([0.0; 3], None, &s);
        let j = Matrix2x3::new(0.1, -0.2, 0.3, 0.4, 0.05, -0.1);
        let y0 = [0.2, 0.3];
        let mut rng = rng_from_seed(1, 2);
        for _ in 0..40 {
            let z: [f64; 3] = std::array::from_fn(|_| {
                let n: f64 = StandardNormal.sample(&mut rng);
                0.01 * n
            });
            let y = j * nalgebra::Vector3::from(z);
            fit.update(&z, [y0[0] + y[0], y0[1] + y[1]], &s);
        }
        assert!((fit.jacobian() - j).norm() < 1e-3, "{}", fit.jacobian());
        let at = fit.predict(&[0.0; 3]);
        assert!((at[0] - y0[0]).abs() < 1e-6 && (at[1] - y0[1]).abs() < 1e-6);
    }

    #[test]
    fn inconsistent_dither_is_named() {
        let bad = RlsIlcSettings {
            dither: 0.001,
            dither_min: 0.01,
            ..RlsIlcSettings::default()
        };
        let e = RlsIlc::new(ModelParams::default(), bad).err().unwrap();
        assert!(e.to_string().contains("dither_min"), "{e}");
    }
}
