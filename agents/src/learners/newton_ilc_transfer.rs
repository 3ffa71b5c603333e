//! `newton-ilc-transfer`: `newton-ilc` whose learned command correction carries across
//! goals (issue #14, SPEC §10) \[ours\].
//!
//! At every goal it is `newton-ilc` unchanged ([`super::newton_ilc`]: Newton steps on the
//! model Jacobian, projected onto h_M). What changes is where a goal never thrown at
//! starts: `newton-ilc` starts at the prior z₀(g) (the `model-inverse` command of eq. 19,
//! scaled); this learner starts at z₀(g) + ĉ(g), projected onto F, where ĉ comes from a
//! ridge regression over goal space ([`super::common::ridge_over_goals`]) of the command
//! corrections cⱼ = zⱼ − z₀(gⱼ) of every goal gⱼ it has thrown at and measured in this
//! episode (one sample per goal: the mean of the later half of its estimates after each
//! measured throw, [`super::common::GoalEstimates`]). The reality gap is smooth over G,
//! and so is what cancels it. What the regression carries ([`CorrectionCarry`]):
//!
//! * `apex-image` (default): the shift sⱼ = f(zⱼ) − f(z₀(gⱼ)) the correction makes in
//!   the model's apex f (eq. 19's apex on the nominal model); at the new goal, ĉ is found
//!   by 3 Gauss–Newton steps on the model from z₀(g) (minimum-norm steps inside F,
//!   [`super::common::constrained_newton_step`]) so that f(z₀ + ĉ) = f(z₀) + ŝ(g).
//! * `command`: cⱼ itself, ĉ(g) its regression.
//!
//! Why `apex-image`: a correction has three components but only two act on the apex; the
//! third, along the null space of the Jacobian, follows from where each goal's Newton
//! iterates happened to start and is not smooth over G, and the regression of cⱼ fits it
//! anyway. Measured (`generalize`, paper preset, seeds 0…95, first throw at the unseen
//! goals, median): `command` 10.4 mm, `apex-image` carried linearly (sⱼ = J cⱼ, one
//! step) 9.7 mm on seeds 0…31, `apex-image` as above 9.0 mm (`virtual-goal-transfer`
//! 10.0 mm).
//!
//! * Features and ridge λ: [`IlcTransferSettings`] (default affine features (1, ξ, η) on G
//!   mapped onto [−1, 1]², λ = 0.1) \[ours\]; the penalty pulls every coefficient toward
//!   zero (the prior `newton-ilc` starts from); `max_correction` caps ‖ĉ‖ (scaled units,
//!   default 0.3).
//! * Only measured apexes enter (through the Newton iterates); commands stay in F (inside
//!   h_M) by the projection. Goals that come back resume their own state. Deterministic.
//!
//! Cost: one ridge solve (p × p Cholesky, p ≤ 6) and 3 model Jacobians per new goal, two
//! model apexes per measured throw (`apex-image`), and the cold solves of the priors of the goals in the
//! data (cached per goal, as in `newton-ilc`).

use throwlab_env::ArmCommand;

use super::common::{
    GoalEstimates, clamp_norm, constrained_newton_step, model_apex_jacobian, ridge_over_goals,
};
use super::newton_ilc::{IlcConfig, IlcLearner};
use super::settings::{CorrectionCarry, IlcTransferSettings};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// Gauss–Newton iterations on the model that turn a predicted apex shift into a command
/// correction (`carry = "apex-image"`).
const MODEL_ITERATIONS: usize = 3;

/// The transfer learner (see the module doc).
pub struct IlcTransfer {
    inner: IlcLearner,
    params: ModelParams,
    settings: IlcTransferSettings,
    /// The per-goal samples of `carry = "command"` (the corrections cⱼ)...
    estimates: GoalEstimates<3>,
    /// ...and of `carry = "apex-image"` (their apex shifts sⱼ, m); only the one `carry`
    /// uses is recorded.
    apex_images: GoalEstimates<2>,
}

impl IlcTransfer {
    /// The learner on the nominal model `params` with `settings` (not validated here: the
    /// registry validates them).
    pub fn new(params: ModelParams, settings: IlcTransferSettings) -> Self {
        let mut config = IlcConfig::newton(params);
        config.name = NAME.into();
        config.gain = settings.gain;
        config.max_step = settings.max_step;
        IlcTransfer {
            inner: IlcLearner::new(config),
            params,
            settings,
            estimates: GoalEstimates::default(),
            apex_images: GoalEstimates::default(),
        }
    }

    /// The model's apex of the scaled command z, m.
    fn model_apex(&self, z: &[f64; 3]) -> Option<[f64; 2]> {
        let c = self.inner.feasible().to_command(z);
        self.params
            .model_apex_of_command(c.alpha, c.beta, c.theta_s)
    }

    /// The correction (scaled units) the learner would start a new goal with.
    pub fn predicted_correction(&mut self, goal: [f64; 2]) -> [f64; 3] {
        let s = self.settings;
        match s.carry {
            CorrectionCarry::Command => {
                let data = self.estimates.samples();
                clamp_norm(
                    ridge_over_goals(&data, s.features, s.ridge, goal),
                    s.max_correction,
                )
            }
            CorrectionCarry::ApexImage => {
                let data = self.apex_images.samples();
                let shift = ridge_over_goals(&data, s.features, s.ridge, goal);
                let z0 = self.inner.prior_z(goal);
                let f = *self.inner.feasible();
                // Gauss–Newton on the model: z0 + c with model apex f(z0) + shift (the
                // target is set at the first iterate, z0).
                let mut target = None;
                let mut z = z0;
                for _ in 0..MODEL_ITERATIONS {
                    let Some((a, j)) = model_apex_jacobian(&self.params, &f, &z) else {
                        break;
                    };
                    let target = *target.get_or_insert([a[0] + shift[0], a[1] + shift[1]]);
                    let r = [target[0] - a[0], target[1] - a[1]];
                    let step = constrained_newton_step(&j, r, &z, &f, s.max_correction);
                    z = f.project(&[z[0] + step[0], z[1] + step[1], z[2] + step[2]]);
                }
                clamp_norm([z[0] - z0[0], z[1] - z0[1], z[2] - z0[2]], s.max_correction)
            }
        }
    }
}

impl Learner for IlcTransfer {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
        self.estimates.clear();
        self.apex_images.clear();
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let g = context.goal;
        if !self.inner.knows_goal(g) && g.iter().all(|v| v.is_finite()) {
            let c = self.predicted_correction(g);
            let z0 = self.inner.prior_z(g);
            self.inner
                .start_goal(g, [z0[0] + c[0], z0[1] + c[1], z0[2] + c[2]]);
        }
        self.inner.propose(context)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        self.inner.learn(outcome);
        if outcome.error.is_some()
            && let Some((g, z)) = self
                .inner
                .learned_commands()
                .into_iter()
                .find(|(g, _)| *g == outcome.goal)
        {
            let z0 = self.inner.prior_z(g);
            match self.settings.carry {
                CorrectionCarry::Command => self
                    .estimates
                    .record(g, [z[0] - z0[0], z[1] - z0[1], z[2] - z0[2]]),
                CorrectionCarry::ApexImage => {
                    if let (Some(a0), Some(a)) = (self.model_apex(&z0), self.model_apex(&z)) {
                        self.apex_images.record(g, [a[0] - a0[0], a[1] - a0[1]]);
                    }
                }
            }
        }
    }
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "newton-ilc-transfer";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::common::throw_at_biased_model;

    /// Three goals learned on the nominal model shifted by a smooth bias, then the first
    /// throw at a fourth goal; returns its ‖e‖, m.
    fn first_throw_after_three_goals(carry: CorrectionCarry) -> f64 {
        let p = ModelParams::default();
        let bias = |a: [f64; 2]| [a[0] - 0.03 - 0.1 * (a[0] - 0.2), a[1] - 0.02];
        let settings = IlcTransferSettings {
            carry,
            ..IlcTransferSettings::default()
        };
        let mut l = IlcTransfer::new(p, settings);
        l.reset(0);
        let mut i = 0;
        // The learned goals of `generalize` before issue #10 shrank G (the mechanism, not
        // G, is tested; inside today's smaller G the command carry misses interior goals
        // by ~15 mm, the apex-image carry by 1–2 mm).
        for g in [[0.13, 0.32], [0.32, 0.32], [0.225, 0.40]] {
            for _ in 0..10 {
                throw_at_biased_model(&mut l, &p, i, g, bias);
                i += 1;
            }
        }
        throw_at_biased_model(&mut l, &p, i, [0.18, 0.36], bias)
    }

    /// The model alone misses the fourth goal by the bias (about 34 mm); either carry
    /// brings the first throw there within 8 mm.
    #[test]
    fn carries_the_correction_to_a_new_goal() {
        for carry in [CorrectionCarry::ApexImage, CorrectionCarry::Command] {
            let first = first_throw_after_three_goals(carry);
            assert!(
                first < 0.008,
                "{carry:?}: first throw at a new goal: {first} m"
            );
        }
    }

    /// The apex shift the bias makes is affine in the goal, so the `apex-image` carry
    /// (an affine regression of it, inverted on the model) predicts it almost exactly:
    /// its first throw is within 2 mm, closer than the command carry's.
    #[test]
    fn apex_image_carry_predicts_an_affine_bias_closely() {
        let image = first_throw_after_three_goals(CorrectionCarry::ApexImage);
        let command = first_throw_after_three_goals(CorrectionCarry::Command);
        assert!(image < 0.002, "apex-image first throw {image} m");
        assert!(
            image <= command,
            "apex-image {image} m, command {command} m"
        );
    }
}
