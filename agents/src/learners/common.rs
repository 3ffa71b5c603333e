//! Shared machinery of the gradient and policy learners (SPEC §10) \[ours\]:
//!
//! * **Scaled command** `z = (α/4000, β/(τmax/I), θs/(π/2))`, the first three entries of
//!   the scale s of SPEC §9. Every learner but the virtual-goal family works on z.
//! * **Feasible set** F: the command domain with the margins of
//!   [`crate::model::ActuatorMargins`] (α ≤ −1, β ≥ 1, −π/2 + 10⁻³ ≤ θs ≤ −10⁻³), a floor
//!   α ≥ −40 000 rad/s³ \[ours\], and the actuator rows of h_M: β ≤ τmax/I [eq. 12] and
//!   α + τmax β/(2 θ̇max I) ≤ 0 [eq. 14]. Every command a learner throws is the Euclidean
//!   projection (on z) of what it asked for onto F ([`Feasible::project`]), so no learner
//!   commands a non-finite or out-of-domain action, and none violates h_M: the actuator
//!   limits are the robot's data sheet, known to every learner (the same robot for all).
//! * **Prior**: the `model-inverse` command, i.e. the cold inverse solve of eq. 19 for the
//!   real goal ([`Prior`]), cached per goal. All model-free learners start from it.
//! * **Per-goal state** ([`GoalSlots`]): a learner keeps one state per goal it has seen
//!   and resumes it when the goal comes back (as `virtual-goal` does); a new goal starts
//!   from its prior.
//! * **Loss** of a throw: ‖e‖² in m² from the measured apex; a throw without measurement
//!   (or a non-finite error) counts as [`FAILED_LOSS`] = (0.5 m)².
//! * [`BlackBox`] + [`ModelFreeLearner`]: an ask/tell optimiser on z, run per goal.
//! * **Regression over goal space** ([`GoalFeatures`], [`ridge_over_goals`]): what the
//!   transfer learners carry from the goals they have thrown at to a new one.
//!
//! Each of these is one submodule (`feasible`, `newton`, `prior`, `goal_slots`,
//! `goal_regression`, `black_box`), re-exported here; the RNG and the loss stay in this
//! file.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::learner::ThrowOutcome;
#[cfg(test)]
use crate::learner::{Learner, ThrowContext};
#[cfg(test)]
use crate::model::ModelParams;

/// The learners' RNG (as the env's).
pub type Rng = Xoshiro256PlusPlus;

/// A learner RNG seeded from the episode seed and a per-learner salt.
pub fn rng_from_seed(seed: u64, salt: u64) -> Rng {
    Rng::seed_from_u64(seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Loss of a throw without measurement, m² \[ours\]: (0.5 m)², far above any measured
/// error in the goal region.
pub const FAILED_LOSS: f64 = 0.25;

/// Loss ‖e‖² (m²) of an outcome; [`FAILED_LOSS`] without a finite measurement.
pub fn loss_of(outcome: &ThrowOutcome) -> f64 {
    match outcome.error {
        Some(e) if e[0].is_finite() && e[1].is_finite() => {
            (e[0] * e[0] + e[1] * e[1]).min(FAILED_LOSS)
        }
        _ => FAILED_LOSS,
    }
}

mod black_box;
mod feasible;
mod goal_regression;
mod goal_slots;
mod newton;
mod prior;

pub use black_box::{BlackBox, ModelFreeLearner};
pub use feasible::{ALPHA_FLOOR, Feasible, command_scale};
pub use goal_regression::{GoalEstimates, GoalFeatures, clamp_norm, ridge_over_goals};
pub use goal_slots::GoalSlots;
pub use newton::{constrained_newton_step, model_apex_jacobian};
pub use prior::Prior;

/// Test support shared by the learners' unit tests: one throw of `learner` at `goal` on
/// a robot whose apex is the nominal model's moved by `bias` (only measured apexes reach
/// the learner, as the runner gives them). Returns ‖e‖, m.
#[cfg(test)]
pub(crate) fn throw_at_biased_model(
    learner: &mut dyn Learner,
    p: &ModelParams,
    throw_index: u32,
    goal: [f64; 2],
    bias: impl Fn([f64; 2]) -> [f64; 2],
) -> f64 {
    let ctx = ThrowContext {
        throw_index,
        goal,
        observation: [0.0; throwlab_env::env::OBS_DIM],
    };
    let c = learner.propose(&ctx);
    assert!(c.validate().is_ok());
    let a = p
        .model_apex_of_command(c.alpha, c.beta, c.theta_s)
        .expect("apex");
    let y = bias(a);
    let e = [goal[0] - y[0], goal[1] - y[1]];
    learner.learn(&ThrowOutcome {
        throw_index,
        goal,
        command: c,
        measured_apex: Some(y),
        error: Some(e),
    });
    e[0].hypot(e[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ActuatorMargins;
    use throwlab_env::ArmCommand;

    /// Regression (cem on `budget` threw 2 commands outside h_M): a command projected onto
    /// the eq. 14 row must be admitted by the env's exact check after z → command.
    #[test]
    fn projected_commands_are_inside_the_actuator_region_after_rounding() {
        use rand::Rng as _;
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let limits = p.actuator_limits();
        let mut rng = rng_from_seed(7, 1);
        for _ in 0..20_000 {
            let z = [
                rng.random_range(-3.0..0.5),
                rng.random_range(0.0..1.5),
                rng.random_range(-1.2..0.2),
            ];
            let c = f.to_command(&f.project(&z));
            assert!(limits.admits(&c), "{z:?} -> {c:?}");
        }
    }

    #[test]
    fn projection_lands_in_domain() {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        for z in [
            [1.0, 2.0, 0.5],
            [-100.0, -3.0, -7.0],
            [f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            [-0.6, 1.2, -0.06],
            [-0.0001, 0.5, -0.5],
        ] {
            let q = f.project(&z);
            assert!(f.contains(&q, 1e-12), "{z:?} -> {q:?}");
            let c = f.to_command(&q);
            assert!(c.validate().is_ok(), "{c:?}");
            let mut rows = [0.0; 8];
            let t = 0.01;
            crate::model::actuator_rows(
                &p,
                &ActuatorMargins::default(),
                true,
                &[c.alpha, c.beta, c.theta_s, t],
                &mut rows,
            );
            assert!(rows[..6].iter().all(|r| *r <= 1e-9), "{rows:?}");
        }
        // Inside points are fixed.
        let z = [-0.6, 0.7, -0.06];
        assert_eq!(f.project(&z), z);
    }

    #[test]
    fn jacobian_matches_differences() {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let z = f.to_z(&ArmCommand::new(-2400.0, 184.0, -0.1));
        let (a, j) = model_apex_jacobian(&p, &f, &z).expect("release");
        let apex_of = |z: &[f64; 3]| {
            let c = f.to_command(z);
            p.model_apex_of_command(c.alpha, c.beta, c.theta_s)
                .expect("apex")
        };
        assert!((a[0] - apex_of(&z)[0]).abs() < 1e-12);
        for col in 0..3 {
            let h = 1e-6;
            let (mut up, mut dn) = (z, z);
            up[col] += h;
            dn[col] -= h;
            for r in 0..2 {
                let fd = (apex_of(&up)[r] - apex_of(&dn)[r]) / (2.0 * h);
                assert!(
                    (fd - j[(r, col)]).abs() < 1e-4 * (1.0 + fd.abs()),
                    "({r},{col}) {fd} vs {}",
                    j[(r, col)]
                );
            }
        }
    }

    #[test]
    fn ridge_recovers_an_affine_offset_and_shrinks_toward_zero() {
        let truth = |g: [f64; 2]| [0.01 + 0.2 * (g[0] - 0.2), -0.03 + 0.1 * (g[1] - 0.35)];
        let goals = [[0.12, 0.31], [0.23, 0.31], [0.175, 0.35]];
        let data: Vec<_> = goals.iter().map(|g| (*g, truth(*g))).collect();
        let at = [0.30, 0.41];
        let exact = ridge_over_goals(&data, GoalFeatures::Affine, 1e-9, at);
        assert!((exact[0] - truth(at)[0]).abs() < 1e-6 && (exact[1] - truth(at)[1]).abs() < 1e-6);
        // More ridge: the prediction shrinks toward zero, never past it.
        let strong = ridge_over_goals(&data, GoalFeatures::Affine, 1e3, at);
        assert!(strong[1].abs() < exact[1].abs() && strong[1] * exact[1] >= 0.0);
        // No data, or bad input: the zero offset.
        assert_eq!(
            ridge_over_goals::<2>(&[], GoalFeatures::Affine, 0.1, at),
            [0.0; 2]
        );
        assert_eq!(
            ridge_over_goals(&data, GoalFeatures::Affine, 0.0, at),
            [0.0; 2]
        );
        let bad = vec![([f64::NAN, 0.3], [0.0, 0.0])];
        assert_eq!(
            ridge_over_goals(&bad, GoalFeatures::Quadratic, 0.1, at),
            [0.0; 2]
        );
        // One goal, constant features: the offset shrunk by n/(n + λ).
        let one = vec![([0.2, 0.35], [0.02, 0.0])];
        let c = ridge_over_goals(&one, GoalFeatures::Constant, 1.0, at);
        assert!((c[0] - 0.01).abs() < 1e-15);
        assert_eq!(clamp_norm([3.0, 4.0], 1.0), [0.6, 0.8]);
        let mut est = GoalEstimates::<1>::default();
        for v in [10.0, 1.0, 2.0, 3.0, f64::NAN] {
            est.record([0.2, 0.3], [v]);
        }
        est.record([0.1, 0.3], [5.0]);
        assert_eq!(
            est.samples(),
            vec![([0.2, 0.3], [2.5]), ([0.1, 0.3], [5.0])]
        );
        assert_eq!(clamp_norm([f64::NAN, 4.0], 1.0), [0.0, 0.0]);
    }

    #[test]
    fn newton_step_respects_rows() {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let z = [-0.7, 1.0, -0.06];
        let (_, j) = model_apex_jacobian(&p, &f, &z).expect("release");
        let d = constrained_newton_step(&j, [0.02, 0.03], &z, &f, 0.1);
        let zn = [z[0] + d[0], z[1] + d[1], z[2] + d[2]];
        assert!(f.contains(&zn, 1e-9));
        assert!((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= 0.1 + 1e-12);
    }
}
