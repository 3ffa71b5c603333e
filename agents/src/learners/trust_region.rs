//! The constrained Gauss–Newton step of the model-free learners (`secant-ilc`, `rls-ilc`;
//! SPEC §10) \[ours\]: on a Jacobian estimate J of the 2-d apex in the scaled command z,
//!
//! ```text
//! min_Δ  ½‖J Δ − r‖² + Δᵀ C Δ + ½ μ (‖Δ‖² + w ‖z + Δ − a‖²)   s.t.  z + Δ ∈ F  (h_M, domain),
//!                                                          ‖Δ‖ ≤ Δmax  (the trust region)
//! ```
//!
//! with r = k e the wanted apex change (k the step gain, e = goal − measured apex
//! [paper, eq. 17]), C the covariance of J's rows where J is an estimate with one
//! ([`StepProblem::jacobian_covariance`]), μ = `damping` · (tr(JᵀJ + 2C) / 3 + 10⁻⁹) a
//! Levenberg–Marquardt term, a
//! the anchor (the goal's start command) and w its weight. J is 2 × 3, so a goal's
//! commands form a one-parameter family and one direction of z does not move the apex:
//! there the μ terms alone decide, and each step moves the fraction w / (1 + w) of the
//! way toward the family member nearest the anchor. With w = 0 (the plain
//! Levenberg–Marquardt step) a learner whose J is an estimate drifts along the family
//! with its steps (on `budget` into commands whose release is two-valued, 10–25 mm throw
//! to throw: the noise floor's third mechanism, docs/site/noise-floor.md); with a large w it jumps along
//! its estimated null direction, which is not the robot's, and a converged learner's next
//! throw misses by 15 mm (measured on `paper`). Elsewhere μ keeps a poor secant estimate
//! from asking for a huge step.
//! Constraints are part of the problem, not a clip after it: where a row of F is active
//! the step slides along it and still makes the best apex change F allows (the active set
//! of the β ≤ τmax/I row [eq. 12] and the speed row [eq. 14] near the fast corner of G).
//!
//! The step is a convex second-order cone program in 3 variables with 7 linear rows and
//! one cone; Clarabel (already our QP solver, SPEC §9) solves it in a few interior-point
//! iterations. A solve that does not converge gives [`StepStatus::Failed`] and no step
//! (the learner then keeps its command); a converged step is projected onto F
//! ([`Feasible::project`]) to remove the interior point's last 10⁻¹⁰ of infeasibility.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{Matrix2x3, Matrix3, Vector3};

use super::common::Feasible;

/// How a step was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StepStatus {
    /// Clarabel solved the cone program.
    Solved,
    /// Non-finite input, or the solver did not converge: no step.
    Failed,
}

/// One step's problem (the module doc's symbols).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepProblem<'a> {
    /// J, m per scaled unit.
    pub jacobian: &'a Matrix2x3<f64>,
    /// The covariance C of each row of J where J is an estimate with one (`rls-ilc`),
    /// else zero: the step then minimises the expected ‖(J + δJ) Δ − r‖² = ‖J Δ − r‖² +
    /// 2 Δᵀ C Δ (the cautious controller of Åström & Wittenmark, *Adaptive Control*,
    /// 1995, §7.4), which asks little of a J that is not known yet.
    pub jacobian_covariance: &'a Matrix3<f64>,
    /// r, the wanted apex change, m.
    pub wanted: [f64; 2],
    /// z, the command the step starts from (projected onto F first).
    pub from: &'a [f64; 3],
    /// a, the anchor.
    pub anchor: &'a [f64; 3],
    /// w, the anchor's weight against the damping, ≥ 0.
    pub anchor_weight: f64,
    /// Δmax, the trust radius, > 0.
    pub max_step: f64,
    /// The relative damping, > 0.
    pub damping: f64,
}

/// The step of the module doc: z + Δ (projected onto F) and how it was found; non-finite
/// input or weights out of range give [`StepStatus::Failed`] with z itself.
pub fn trust_region_step(problem: &StepProblem<'_>, f: &Feasible) -> ([f64; 3], StepStatus) {
    let StepProblem {
        jacobian: j,
        jacobian_covariance: c,
        wanted: r,
        from: z,
        anchor,
        anchor_weight,
        max_step,
        damping,
    } = *problem;
    let z = f.project(z);
    let finite = j
        .iter()
        .chain(c.iter())
        .chain(&r)
        .chain(anchor)
        .all(|v| v.is_finite());
    let weights_ok =
        damping > 0.0 && damping.is_finite() && anchor_weight >= 0.0 && anchor_weight.is_finite();
    if !(finite && max_step > 0.0 && max_step.is_finite() && weights_ok) {
        return (z, StepStatus::Failed);
    }
    // The objective divided by its scale s = tr(JᵀJ + 2C) / 3 + 10⁻⁹, so that P is of order
    // one whatever the units of J (and the damping term alone for J = 0 and C = 0, which
    // asks no step).
    let jtj = j.transpose() * j + 2.0 * c;
    let scale = jtj.trace() / 3.0 + 1e-9;
    let jtj = jtj / scale;
    let mu = damping * (1.0 + anchor_weight);
    let pull = damping * anchor_weight;
    let jtr = j.transpose() * nalgebra::Vector2::from(r) / scale;
    // P (upper triangle, column-major CSC) = JᵀJ + μ (1 + w) I; q = −Jᵀ r − μ w (a − z).
    let p = CscMatrix::new(
        3,
        3,
        vec![0, 1, 3, 6],
        vec![0, 0, 1, 0, 1, 2],
        vec![
            jtj[(0, 0)] + mu,
            jtj[(0, 1)],
            jtj[(1, 1)] + mu,
            jtj[(0, 2)],
            jtj[(1, 2)],
            jtj[(2, 2)] + mu,
        ],
    );
    let q: [f64; 3] = std::array::from_fn(|i| -jtr[i] - pull * (anchor[i] - z[i]));
    // Rows: 7 of F (a·Δ ≤ b − a·z), then the cone (Δmax, Δ): s = (Δmax, Δ) = b − A Δ with
    // A = [0; −I], b = [Δmax; 0].
    let rows = f.rows();
    let m = rows.len() + 4;
    let mut dense = vec![[0.0; 3]; m];
    let mut b = vec![0.0; m];
    for (i, (a, bi)) in rows.iter().enumerate() {
        dense[i] = *a;
        b[i] = (bi - (a[0] * z[0] + a[1] * z[1] + a[2] * z[2])).max(0.0);
    }
    b[rows.len()] = max_step;
    for c in 0..3 {
        dense[rows.len() + 1 + c][c] = -1.0;
    }
    let a = CscMatrix::from(&dense);
    let cones = [
        SupportedConeT::NonnegativeConeT(rows.len()),
        SupportedConeT::SecondOrderConeT(4),
    ];
    let Ok(settings) = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
    else {
        return (z, StepStatus::Failed);
    };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, settings) else {
        return (z, StepStatus::Failed);
    };
    solver.solve();
    let solved = matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    );
    let d = Vector3::from_column_slice(&solver.solution.x);
    if !(solved && d.iter().all(|v| v.is_finite())) {
        return (z, StepStatus::Failed);
    }
    // The cone holds ‖Δ‖ ≤ Δmax to the solver's tolerance; make it exact.
    let d = if d.norm() > max_step {
        d * (max_step / d.norm())
    } else {
        d
    };
    let next = f.project(&[z[0] + d[0], z[1] + d[1], z[2] + d[2]]);
    (next, StepStatus::Solved)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelParams;

    /// The step from `z` with no covariance.
    fn step(
        j: &Matrix2x3<f64>,
        r: [f64; 2],
        z: &[f64; 3],
        (anchor, anchor_weight): (&[f64; 3], f64),
        f: &Feasible,
        max_step: f64,
        damping: f64,
    ) -> ([f64; 3], StepStatus) {
        let c = Matrix3::zeros();
        let problem = StepProblem {
            jacobian: j,
            jacobian_covariance: &c,
            wanted: r,
            from: z,
            anchor,
            anchor_weight,
            max_step,
            damping,
        };
        trust_region_step(&problem, f)
    }

    fn setup() -> (Feasible, Matrix2x3<f64>) {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let j = Matrix2x3::new(0.05, 0.3, -0.2, -0.1, 0.4, 0.25);
        (f, j)
    }

    #[test]
    fn an_inner_step_is_the_minimum_norm_solution() {
        let (f, j) = setup();
        let z = [-0.6, 0.7, -0.3];
        let r = [0.004, -0.003];
        let damping = 1e-4;
        let (next, status) = step(&j, r, &z, (&z, 0.0), &f, 0.5, damping);
        assert_eq!(status, StepStatus::Solved);
        let d = Vector3::new(next[0] - z[0], next[1] - z[1], next[2] - z[2]);
        // The damped least squares' closed form (JᵀJ + μ s I)⁻¹ Jᵀ r, s = tr JᵀJ / 3 + 1e-9.
        let jtj = j.transpose() * j;
        let s = jtj.trace() / 3.0 + 1e-9;
        let exact = (jtj + Matrix3::identity() * (damping * s))
            .try_inverse()
            .unwrap()
            * j.transpose()
            * nalgebra::Vector2::from(r);
        // (Clarabel's interior point is accurate to ~1e-7 in z here, 0.1 µm of apex.)
        assert!((d - exact).norm() < 1e-4 * exact.norm(), "{d} vs {exact}");
        // ... which is the minimum-norm solution of J Δ = r up to the damping.
        let pinv = j.transpose() * (j * j.transpose()).try_inverse().unwrap();
        let d0 = pinv * nalgebra::Vector2::from(r);
        assert!((d - d0).norm() < 1e-3 * d0.norm(), "{d} vs {d0}");
    }

    #[test]
    fn the_trust_region_and_the_rows_hold() {
        let (f, j) = setup();
        // At the β ≤ τmax/I row, asked for a large step that would cross it.
        let z = [-0.9, 1.0, -0.3];
        let r = [0.0, 0.5];
        for max_step in [0.01, 0.05, 0.2] {
            let (next, status) = step(&j, r, &z, (&z, 0.0), &f, max_step, 1e-6);
            assert_eq!(status, StepStatus::Solved);
            assert!(f.contains(&next, 0.0), "{next:?}");
            let n =
                ((next[0] - z[0]).powi(2) + (next[1] - z[1]).powi(2) + (next[2] - z[2]).powi(2))
                    .sqrt();
            assert!(n <= max_step + 1e-12, "{n} > {max_step}");
            // It still moves: the active row is slid along, not a reason to stop.
            assert!(n > 0.5 * max_step, "{n}");
        }
        // Against the unconstrained step clipped afterwards, the constrained one makes more
        // of the asked apex change where the row binds.
        let (next, _) = step(&j, r, &z, (&z, 0.0), &f, 0.2, 1e-6);
        let d = Vector3::new(next[0] - z[0], next[1] - z[1], next[2] - z[2]);
        let pinv = j.transpose() * (j * j.transpose()).try_inverse().unwrap();
        let free = pinv * nalgebra::Vector2::from(r);
        let free = free * (0.2 / free.norm()).min(1.0);
        let clipped = f.project(&[z[0] + free[0], z[1] + free[1], z[2] + free[2]]);
        let dc = Vector3::new(clipped[0] - z[0], clipped[1] - z[1], clipped[2] - z[2]);
        let miss = |d: Vector3<f64>| (j * d - nalgebra::Vector2::from(r)).norm();
        assert!(miss(d) < miss(dc) - 1e-6, "{} vs {}", miss(d), miss(dc));
    }

    #[test]
    fn bad_input_gives_no_step() {
        let (f, j) = setup();
        let z = [-0.6, 0.7, -0.3];
        for (r, max_step, damping) in [
            ([f64::NAN, 0.0], 0.1, 1e-6),
            ([0.0, 0.0], 0.0, 1e-6),
            ([0.0, 0.0], f64::INFINITY, 1e-6),
            ([0.0, 0.0], 0.1, -1.0),
            ([0.0, 0.0], 0.1, 0.0),
        ] {
            let (next, status) = step(&j, r, &z, (&z, 0.0), &f, max_step, damping);
            assert_eq!(status, StepStatus::Failed);
            assert_eq!(next, z);
        }
        // A zero Jacobian asks for nothing: the damping keeps the step at zero.
        let (next, status) = step(
            &Matrix2x3::zeros(),
            [0.01, 0.0],
            &z,
            (&z, 0.0),
            &f,
            0.1,
            1e-3,
        );
        assert_eq!(status, StepStatus::Solved);
        let moved = (Vector3::from(next) - Vector3::from(z)).norm();
        assert!(moved < 1e-6, "{moved}");
    }

    #[test]
    fn an_uncertain_jacobian_asks_a_smaller_step() {
        let (f, j) = setup();
        let z = [-0.6, 0.7, -0.3];
        let r = [0.004, -0.003];
        let sure = step(&j, r, &z, (&z, 0.0), &f, 0.5, 1e-3).0;
        let c = Matrix3::identity() * 0.05;
        let problem = StepProblem {
            jacobian: &j,
            jacobian_covariance: &c,
            wanted: r,
            from: &z,
            anchor: &z,
            anchor_weight: 0.0,
            max_step: 0.5,
            damping: 1e-3,
        };
        let (unsure, status) = trust_region_step(&problem, &f);
        assert_eq!(status, StepStatus::Solved);
        let len = |p: [f64; 3]| (Vector3::from(p) - Vector3::from(z)).norm();
        assert!(
            len(unsure) < 0.8 * len(sure),
            "{} vs {}",
            len(unsure),
            len(sure)
        );
        // The closed form (JᵀJ + 2C + μ s I)⁻¹ Jᵀ r with s = tr(JᵀJ + 2C)/3 + 1e-9.
        let m = j.transpose() * j + 2.0 * c;
        let s = m.trace() / 3.0 + 1e-9;
        let exact = (m + Matrix3::identity() * (1e-3 * s))
            .try_inverse()
            .unwrap()
            * j.transpose()
            * nalgebra::Vector2::from(r);
        let d = Vector3::from(unsure) - Vector3::from(z);
        assert!((d - exact).norm() < 1e-4 * exact.norm(), "{d} vs {exact}");
    }

    #[test]
    fn the_null_direction_goes_to_the_anchor() {
        let (f, j) = setup();
        let z = [-0.6, 0.7, -0.3];
        let anchor = [-0.65, 0.72, -0.25];
        let (next, status) = step(&j, [0.0, 0.0], &z, (&anchor, 3.0), &f, 0.5, 1e-3);
        assert_eq!(status, StepStatus::Solved);
        let d = Vector3::new(next[0] - z[0], next[1] - z[1], next[2] - z[2]);
        let a = Vector3::new(anchor[0] - z[0], anchor[1] - z[1], anchor[2] - z[2]);
        // The null direction n of J: the step moves by w / (1 + w) = 3/4 of a's component
        // along it, and the apex does not move (to the damping).
        let n = j
            .row(0)
            .transpose()
            .cross(&j.row(1).transpose())
            .normalize();
        let want = 0.75 * a.dot(&n);
        assert!((d.dot(&n) - want).abs() < 1e-5, "{} vs {want}", d.dot(&n));
        // (The pull also acts across J's rows, against JᵀJ: μ w / (1 + μ) ≈ 3e-3 of a's
        // apex there.)
        assert!((j * d).norm() < 1e-2 * (j * a).norm(), "{}", j * d);
    }
}
