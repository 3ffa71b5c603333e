//! `virtual-goal-transfer`: the paper's learner, whose learned offset carries across
//! goals (issue #14, SPEC §10) \[ours\].
//!
//! At every goal it is the paper's learner unchanged ([`super::virtual_goal`]): the inverse
//! problem eq. 19 solved by the same SQP for the virtual goal x̂, then x̂ ← x̂ + k e
//! [paper, eq. 18]. What changes is where x̂ starts at a goal never thrown at: the paper
//! resets it to the goal; this learner starts it at goal + d̂(goal), where d̂ is a ridge
//! regression over goal space ([`super::common::ridge_over_goals`]) of the learned offsets
//! x̂ⱼ − gⱼ of every goal gⱼ it has thrown at and measured in this episode (one sample per
//! goal: the mean of the later half of its offsets after each measured throw,
//! [`super::common::GoalEstimates`], so a goal that is still being learned contributes its
//! latest estimates and one bad throw does not move the sample much). The reality gap is smooth over G, so what was learned at a few goals
//! predicts it at the next.
//!
//! * Features and ridge λ: [`VirtualGoalTransferSettings`] (default affine features
//!   (1, ξ, η) on G mapped onto [−1, 1]², λ = 0.1) \[ours\]. The penalty pulls every
//!   coefficient toward zero, i.e. toward the zero offset the paper's learner assumes, so
//!   with one learned goal the offset is shrunk and far from the data it cannot exceed
//!   what the data support; `max_offset` caps ‖d̂‖ (default 0.1 m, about twice the largest
//!   model error over G).
//! * The first solve at a new goal is cold (multi-start, Δu term of eq. 19 dropped, as for
//!   the first throw of an episode): the transferred x̂ is aimed at directly rather than
//!   pulled back toward the previous goal's command by the Δu term. Later throws at that
//!   goal are warm, as in the paper.
//! * Only measured apexes enter (through x̂); a throw without measurement leaves x̂ (and so
//!   the regression) unchanged. Goals that come back resume their own state, as in
//!   `virtual-goal`. Deterministic (no randomness).
//!
//! Cost: one ridge solve (a p × p Cholesky, p ≤ 6) and one cold inverse solve per new goal;
//! it shows in the leaderboard's update time.

use throwlab_env::ArmCommand;

use super::common::{GoalEstimates, clamp_norm, ridge_over_goals};
use super::settings::VirtualGoalTransferSettings;
use super::virtual_goal::{VirtualGoalConfig, VirtualGoalLearner};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// The transfer learner (see the module doc).
pub struct VirtualGoalTransfer {
    inner: VirtualGoalLearner,
    settings: VirtualGoalTransferSettings,
    estimates: GoalEstimates<2>,
}

impl VirtualGoalTransfer {
    /// The learner on the nominal model `params` with `settings` (not validated here: the
    /// registry validates them).
    pub fn new(params: ModelParams, settings: VirtualGoalTransferSettings) -> Self {
        let mut config = VirtualGoalConfig::paper(params);
        config.name = NAME.into();
        config.gain = settings.gain;
        VirtualGoalTransfer {
            inner: VirtualGoalLearner::new(config).expect("reference inverse settings are valid"),
            settings,
            estimates: GoalEstimates::default(),
        }
    }

    /// The offset (m) the learner would start a new goal with, from what it has learned.
    pub fn predicted_offset(&self, goal: [f64; 2]) -> [f64; 2] {
        let data = self.estimates.samples();
        let s = &self.settings;
        clamp_norm(
            ridge_over_goals(&data, s.features, s.ridge, goal),
            s.max_offset,
        )
    }

    /// The current virtual goal x̂, m.
    pub fn virtual_goal(&self) -> Option<[f64; 2]> {
        self.inner.virtual_goal()
    }
}

impl Learner for VirtualGoalTransfer {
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
            let d = self.predicted_offset(g);
            self.inner.start_goal(g, [g[0] + d[0], g[1] + d[1]]);
        }
        self.inner.propose(context)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        self.inner.learn(outcome);
        if outcome.error.is_some()
            && let Some((_, d)) = self
                .inner
                .learned_offsets()
                .into_iter()
                .find(|(g, _)| *g == outcome.goal)
        {
            self.estimates.record(outcome.goal, d);
        }
    }

    fn trajectory_parameter(&self) -> Option<[f64; 4]> {
        self.inner.trajectory_parameter()
    }
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "virtual-goal-transfer";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::common::throw_at_biased_model;

    /// The nominal model as the robot, shifted by a smooth (affine) bias: after learning
    /// three goals, the first throw at a fourth is far closer than the model alone.
    #[test]
    fn carries_an_affine_bias_to_a_new_goal() {
        let p = ModelParams::default();
        let bias = |a: [f64; 2]| [a[0] - 0.03 - 0.1 * (a[0] - 0.2), a[1] - 0.02];
        let mut l = VirtualGoalTransfer::new(p, VirtualGoalTransferSettings::default());
        l.reset(0);
        let mut i = 0;
        for g in [[0.13, 0.32], [0.32, 0.32], [0.225, 0.40]] {
            for _ in 0..10 {
                throw_at_biased_model(&mut l, &p, i, g, bias);
                i += 1;
            }
        }
        let first = throw_at_biased_model(&mut l, &p, i, [0.18, 0.36], bias);
        assert!(first < 0.006, "first throw at a new goal: {first} m");
    }
}
