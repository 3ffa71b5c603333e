//! `newton-ilc`: task-level iterative learning control by Newton steps on the model
//! Jacobian (SPEC §10).
//!
//! Reference: task-level learning with a model Jacobian, e.g. An, Atkeson & Hollerbach,
//! *Model-based control of a robot manipulator* (1988) and Aboaf, Drucker & Atkeson,
//! *Task-level robot learning: juggling a tennis ball more accurately* (ICRA 1989); the
//! "fixed-Jacobian Newton" update of recent juggling work. Here the Jacobian is
//! re-evaluated on the nominal model at the current command before every step.
//!
//! The command is parameterised by z = (α/4000, β/(τmax/I), θs/(π/2)) (the scale s of
//! SPEC §9) with the release time t_t = [`ModelParams::first_release_time`]; the task is
//! the 2-d apex. After a measured throw with error e = goal − measured apex:
//!
//! 1. J = ∂f/∂z at the thrown z (num-dual, implicit in t_t through h_T = 0);
//! 2. Δz = the minimum-norm solution of J Δz = k e (pseudo-inverse on scaled u) that keeps
//!    z + Δz in the actuator region h_M and the domain (active set over one row at a
//!    time, else the projection of the free step; see
//!    [`super::common::constrained_newton_step`]);
//! 3. ‖Δz‖ ≤ `max_step`; the step is halved (up to 6 times) while the model predicts no
//!    release for z + Δz.
//!
//! Defaults \[ours\]: step gain k = 1 (a full Newton step), `max_step` = 0.1 (scaled units,
//! about 400 rad/s³, 24 rad/s², 0.16 rad). A throw without measurement returns to the last
//! command that was measured (or the prior). Start: the `model-inverse` command of the
//! goal (the same prior as the model-free learners), unless a transfer learner started the
//! goal elsewhere ([`IlcLearner::start_goal`], used by `newton-ilc-transfer`). Goals: one
//! state per goal, resumed when the goal comes back (like `virtual-goal`). Deterministic
//! (no randomness).

use nalgebra::Matrix2x3;
use throwlab_env::ArmCommand;

use super::common::{Feasible, GoalSlots, Prior, constrained_newton_step, model_apex_jacobian};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// How the learner gets its Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JacobianMode {
    /// The nominal model's Jacobian at the current command (`newton-ilc`).
    Model,
    /// The model Jacobian at the prior, refined by Broyden's good update after every
    /// measured throw whose step is at least `min_step` long (`broyden-ilc`).
    Broyden {
        /// Smallest ‖Δz‖ that updates J (scaled units) \[ours\].
        min_step: f64,
    },
}

/// Settings of the task-level Newton learners.
#[derive(Debug, Clone)]
pub struct IlcConfig {
    /// Name reported by the learner.
    pub name: String,
    /// Nominal model.
    pub params: ModelParams,
    /// Step gain k (Δz solves J Δz = k e). Default 1.
    pub gain: f64,
    /// Largest step ‖Δz‖ (scaled units). Default 0.1.
    pub max_step: f64,
    /// Jacobian source.
    pub jacobian: JacobianMode,
}

impl IlcConfig {
    /// `newton-ilc` with its defaults.
    pub fn newton(params: ModelParams) -> Self {
        IlcConfig {
            name: NAME.into(),
            params,
            gain: 1.0,
            max_step: 0.1,
            jacobian: JacobianMode::Model,
        }
    }
}

#[derive(Debug, Clone)]
struct GoalState {
    z: [f64; 3],
    last_measured: Option<([f64; 3], [f64; 2])>,
    jacobian: Option<Matrix2x3<f64>>,
}

/// The task-level Newton learner (`newton-ilc`, and `broyden-ilc` with
/// [`JacobianMode::Broyden`]).
pub struct IlcLearner {
    config: IlcConfig,
    prior: Prior,
    slots: GoalSlots<GoalState>,
    pending: Option<[f64; 2]>,
}

impl IlcLearner {
    /// A learner with the given settings.
    pub fn new(config: IlcConfig) -> Self {
        IlcLearner {
            prior: Prior::new(config.params),
            config,
            slots: GoalSlots::default(),
            pending: None,
        }
    }

    /// The current Jacobian of `goal`'s state, if any (m per scaled unit).
    pub fn jacobian(&mut self, goal: [f64; 2]) -> Option<Matrix2x3<f64>> {
        self.slots.get_mut(goal).and_then(|s| s.jacobian)
    }

    /// Whether `goal` has been seen in this episode.
    pub fn knows_goal(&self, goal: [f64; 2]) -> bool {
        self.slots.contains(goal)
    }

    /// The prior z of `goal` (the `model-inverse` command, projected onto F).
    pub fn prior_z(&mut self, goal: [f64; 2]) -> [f64; 3] {
        self.prior.z_for(goal)
    }

    /// The feasible set F.
    pub fn feasible(&self) -> &Feasible {
        self.prior.feasible()
    }

    /// The current command z of every goal with a measured throw, with its goal, in order
    /// of first appearance.
    pub fn learned_commands(&self) -> Vec<([f64; 2], [f64; 3])> {
        self.slots
            .iter()
            .filter(|(_, s)| s.last_measured.is_some())
            .map(|(g, s)| (*g, s.z))
            .collect()
    }

    /// Starts the new goal `goal` at the scaled command `z` (projected onto F) instead of
    /// its prior. No effect on a goal already seen or for a non-finite input.
    pub fn start_goal(&mut self, goal: [f64; 2], z: [f64; 3]) {
        if self.knows_goal(goal) || !goal.iter().chain(&z).all(|v| v.is_finite()) {
            return;
        }
        let z = self.prior.feasible().project(&z);
        self.slots.get_or_insert_with(goal, || GoalState {
            z,
            last_measured: None,
            jacobian: None,
        });
    }
}

/// Broyden's good update J₊ = J + (Δf − JΔx)Δxᵀ/(ΔxᵀΔx); J unchanged for Δx = 0.
pub fn broyden_update(j: &Matrix2x3<f64>, dx: &[f64; 3], df: &[f64; 2]) -> Matrix2x3<f64> {
    let dxv = nalgebra::Vector3::from(*dx);
    let n2 = dxv.norm_squared();
    if !(n2 > 0.0 && n2.is_finite()) {
        return *j;
    }
    let r = nalgebra::Vector2::from(*df) - j * dxv;
    let jn = j + r * dxv.transpose() / n2;
    if jn.iter().all(|v| v.is_finite()) {
        jn
    } else {
        *j
    }
}

fn model_release(p: &ModelParams, f: &Feasible, z: &[f64; 3]) -> bool {
    let c = f.to_command(z);
    p.first_release_time(c.alpha, c.beta, c.theta_s).is_some()
}

impl Learner for IlcLearner {
    fn name(&self) -> &str {
        &self.config.name
    }

    fn reset(&mut self, _seed: u64) {
        self.slots.clear();
        self.pending = None;
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let goal = context.goal;
        let fallback = self.prior.feasible().to_z(&ArmCommand::SPEC_CHECK);
        let z0 = if goal[0].is_finite() && goal[1].is_finite() {
            self.prior.z_for(goal)
        } else {
            fallback
        };
        let f = *self.prior.feasible();
        let state = self.slots.get_or_insert_with(goal, || GoalState {
            z: z0,
            last_measured: None,
            jacobian: None,
        });
        self.pending = Some(goal);
        f.safe_command(&state.z, &z0)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        let Some(goal) = self.pending.take() else {
            return;
        };
        let p = self.config.params;
        let f = *self.prior.feasible();
        let z0 = self.prior.z_for(goal);
        let (gain, max_step, mode) = (self.config.gain, self.config.max_step, self.config.jacobian);
        let Some(state) = self.slots.get_mut(goal) else {
            return;
        };
        let thrown = f.project_or(&f.to_z(&outcome.command), &state.z);
        let (Some(e), Some(y)) = (outcome.error, outcome.measured_apex) else {
            // No measurement: back to the last measured command, or the prior.
            state.z = state.last_measured.map_or(z0, |(z, _)| z);
            return;
        };
        if !(e.iter().chain(y.iter()).all(|v| v.is_finite())) {
            state.z = state.last_measured.map_or(z0, |(z, _)| z);
            return;
        }
        let j = match mode {
            JacobianMode::Model => model_apex_jacobian(&p, &f, &thrown)
                .map(|(_, j)| j)
                .or(state.jacobian),
            JacobianMode::Broyden { min_step } => {
                let j = state
                    .jacobian
                    .or_else(|| model_apex_jacobian(&p, &f, &thrown).map(|(_, j)| j));
                match (j, state.last_measured) {
                    (Some(j), Some((zp, yp))) => {
                        let dx = [thrown[0] - zp[0], thrown[1] - zp[1], thrown[2] - zp[2]];
                        let n = (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt();
                        if n >= min_step {
                            Some(broyden_update(&j, &dx, &[y[0] - yp[0], y[1] - yp[1]]))
                        } else {
                            Some(j)
                        }
                    }
                    (j, _) => j,
                }
            }
        };
        state.jacobian = j;
        state.last_measured = Some((thrown, y));
        let Some(j) = j else {
            state.z = thrown;
            return;
        };
        let mut d = constrained_newton_step(&j, [gain * e[0], gain * e[1]], &thrown, &f, max_step);
        let mut next = f.project(&[thrown[0] + d[0], thrown[1] + d[1], thrown[2] + d[2]]);
        let mut tries = 0;
        while !model_release(&p, &f, &next) && tries < 6 {
            d = d.map(|v| 0.5 * v);
            next = f.project(&[thrown[0] + d[0], thrown[1] + d[1], thrown[2] + d[2]]);
            tries += 1;
        }
        state.z = if model_release(&p, &f, &next) {
            next
        } else {
            thrown
        };
    }

    fn trajectory_parameter(&self) -> Option<[f64; 4]> {
        None
    }
}

/// The `newton-ilc` learner with its defaults.
pub fn newton_ilc(params: ModelParams) -> IlcLearner {
    IlcLearner::new(IlcConfig::newton(params))
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "newton-ilc";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::common::throw_at_biased_model;

    #[test]
    fn broyden_good_update_satisfies_secant() {
        let j = Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let dx = [0.1, -0.2, 0.05];
        let df = [0.3, 0.01];
        let jn = broyden_update(&j, &dx, &df);
        let got = jn * nalgebra::Vector3::from(dx);
        assert!((got[0] - df[0]).abs() < 1e-12 && (got[1] - df[1]).abs() < 1e-12);
        // Directions orthogonal to dx are unchanged.
        let o = nalgebra::Vector3::new(0.2, 0.1, 0.0);
        assert!(((jn - j) * o).norm() < 1e-12);
        assert_eq!(broyden_update(&j, &[0.0; 3], &df), j);
    }

    #[test]
    fn newton_converges_on_the_model_itself() {
        // With the nominal model as the "robot", Newton reaches the goal in a few steps.
        let p = ModelParams::default();
        let mut l = newton_ilc(p);
        l.reset(0);
        let goal = [0.15, 0.35];
        // A biased robot: the apex of the model shifted by 3 cm.
        let mut last = f64::INFINITY;
        for i in 0..6 {
            last = throw_at_biased_model(&mut l, &p, i, goal, |a| [a[0] - 0.03, a[1] - 0.02]);
        }
        assert!(last < 1e-4, "final error {last}");
    }
}
