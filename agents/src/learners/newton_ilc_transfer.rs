//! `newton-ilc-transfer`: `newton-ilc` whose learned command correction carries across
//! goals (issue #14, SPEC §10) \[ours\].
//!
//! At every goal it is `newton-ilc` unchanged ([`super::newton_ilc`]: Newton steps on the
//! model Jacobian, projected onto h_M). What changes is where a goal never thrown at
//! starts: `newton-ilc` starts at the prior z₀(g) (the `model-inverse` command of eq. 19,
//! scaled); this learner starts at z₀(g) + ĉ(g), projected onto F, where ĉ is a ridge
//! regression over goal space ([`super::common::ridge_over_goals`]) of the command
//! corrections zⱼ − z₀(gⱼ) of every goal gⱼ it has thrown at and measured in this episode
//! (one sample per goal: the mean of the later half of its Newton iterates after each
//! measured throw, [`super::common::GoalEstimates`]). The reality gap
//! is smooth over G, and so is the correction that cancels it.
//!
//! * Features and ridge λ: [`IlcTransferSettings`] (default affine features (1, ξ, η) on G
//!   mapped onto [−1, 1]², λ = 0.1) \[ours\]; the penalty pulls every coefficient toward
//!   the zero correction (the prior `newton-ilc` starts from); `max_correction` caps ‖ĉ‖
//!   (scaled units, default 0.3).
//! * Only measured apexes enter (through the Newton iterates); commands stay in F (inside
//!   h_M) by the projection. Goals that come back resume their own state. Deterministic.
//!
//! Cost: one ridge solve (p × p Cholesky, p ≤ 6) per new goal, and the cold solves of the
//! priors of the goals in the data (cached per goal, as in `newton-ilc`).

use throwlab_env::ArmCommand;

use super::common::{GoalEstimates, clamp_norm, ridge_over_goals};
use super::newton_ilc::{IlcConfig, IlcLearner};
use super::settings::IlcTransferSettings;
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// The transfer learner (see the module doc).
pub struct IlcTransfer {
    inner: IlcLearner,
    settings: IlcTransferSettings,
    estimates: GoalEstimates<3>,
}

impl IlcTransfer {
    /// The learner on the nominal model `params` with `settings` (not validated here: the
    /// registry validates them).
    pub fn new(params: ModelParams, settings: IlcTransferSettings) -> Self {
        let mut config = IlcConfig::newton(params);
        config.name = "newton-ilc-transfer".into();
        config.gain = settings.gain;
        config.max_step = settings.max_step;
        IlcTransfer {
            inner: IlcLearner::new(config),
            settings,
            estimates: GoalEstimates::default(),
        }
    }

    /// The correction (scaled units) the learner would start a new goal with.
    pub fn predicted_correction(&mut self, goal: [f64; 2]) -> [f64; 3] {
        let data = self.estimates.samples();
        let s = &self.settings;
        clamp_norm(
            ridge_over_goals(&data, s.features, s.ridge, goal),
            s.max_correction,
        )
    }
}

impl Learner for IlcTransfer {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
        self.estimates.clear();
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
            self.estimates
                .record(g, [z[0] - z0[0], z[1] - z0[1], z[2] - z0[2]]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::common::throw_at_biased_model;

    /// The nominal model as the robot, shifted by a smooth bias: after learning three
    /// goals, the first throw at a fourth is far closer than the model alone.
    #[test]
    fn carries_the_correction_to_a_new_goal() {
        let p = ModelParams::default();
        let bias = |a: [f64; 2]| [a[0] - 0.03 - 0.1 * (a[0] - 0.2), a[1] - 0.02];
        let mut l = IlcTransfer::new(p, IlcTransferSettings::default());
        l.reset(0);
        let mut i = 0;
        for g in [[0.13, 0.32], [0.32, 0.32], [0.225, 0.40]] {
            for _ in 0..10 {
                throw_at_biased_model(&mut l, &p, i, g, bias);
                i += 1;
            }
        }
        let first = throw_at_biased_model(&mut l, &p, i, [0.18, 0.36], bias);
        assert!(first < 0.008, "first throw at a new goal: {first} m");
    }
}
