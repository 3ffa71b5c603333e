//! A small dense SQP solver for nonlinear programs with a handful of variables
//! (n ≲ 10), whose QP subproblems are solved by [Clarabel](https://clarabel.org).
//!
//! ```text
//! min f(x)   s.t.   c_eq(x) = 0,   c_in(x) ≤ 0
//! ```
//!
//! **Why hand-written.** There is no well-kept Rust SQP crate that takes its QP
//! subproblems to Clarabel (the interior-point solver we already trust, pure Rust, with
//! data updates for repeated solves), and the inverse problem of the paper (eq. 19) is
//! tiny (4 variables, 1 equality, ≤ 8 inequalities) and solved before every throw, so a
//! dense, allocation-light SQP of a few hundred lines is the simplest robust option.
//!
//! **Algorithm** (Nocedal & Wright, *Numerical Optimization*, ch. 18):
//!
//! * QP subproblem `min ½dᵀHd + ∇fᵀd  s.t.  c_eq + J_eq d = 0, c_in + J_in d ≤ 0`, built in
//!   CSC form (dense upper-triangular `H`, dense `A`), zero cone for the equalities and
//!   nonnegative cone for the inequalities, no second-order cones. The Clarabel solver is
//!   kept and its data updated between iterations ([`SqpSettings::qp_reuse`]).
//!   In front of Clarabel sits an active-set fast path ([`SqpSettings::qp_active_set`]):
//!   the working set of the previous QP is tried by one dense KKT solve and accepted only
//!   when it satisfies the QP's KKT conditions (H is positive definite, so it is then the
//!   QP's unique solution); warm-started solves of eq. 19 rarely need Clarabel at all.
//! * **What is reused, and why** (issue 28; a warm solve of eq. 19 is 3–5 iterations of
//!   a 4-variable QP, so set-up and allocation cost as much as the arithmetic): the
//!   Clarabel solver is built once per QP shape and later QPs only refresh its values
//!   (`update_P/q/A/b`: the CSC pattern is dense and fixed, presolve is off and explicit
//!   zeros are kept, so Clarabel allows the update and keeps its symbolic KKT
//!   factorisation and equilibration); the active-set path solves its dense KKT system by
//!   an in-place LU with nalgebra's operation order (`small_lu`) on flat buffers that
//!   only grow; the iterates, evaluations, QP step, Hessian and Gauss–Newton Jacobian
//!   live in buffers kept per problem shape (`buffers`, `hessian::HessianWork`); the
//!   accepted line-search point's values are not recomputed; the eigen-decomposition of
//!   the Hessian modification is skipped when a Cholesky factorisation of `H − δ'I`
//!   proves it would change nothing. Each of these keeps the arithmetic, so results are
//!   bit-identical to the allocating code (checked on the 100 benchmark instances of
//!   eq. 19 by `inverse::optimum_regression`). A warm solve of eq. 19 that stays on the
//!   active-set path allocates only the returned [`SqpSolution`]'s three vectors
//!   (`agents/tests/warm_alloc.rs`; it was 234); one that needs Clarabel or the elastic
//!   QP also allocates inside Clarabel.
//! * Hessian `H` ([`HessianMode`]): exact Lagrangian Hessian from the problem (for the
//!   throwing model it comes from `num-dual`), made positive definite by an eigenvalue
//!   modification; or damped BFGS (Powell damping); or Gauss–Newton `JᵀJ` (+ constraint
//!   curvature, or + a small shift) for least-squares objectives `f = ½‖r‖²`.
//! * Globalisation: ℓ1 exact-penalty merit `φ(x; ν) = f + ν(‖c_eq‖₁ + ‖max(c_in,0)‖₁)`,
//!   backtracking with the Armijo condition on its directional derivative, adaptive
//!   penalty by Powell's rule `ν ← max(ν_min, (ν + ν_min)/2)`,
//!   `ν_min = penalty_factor·‖(y, z)‖∞ + penalty_offset` (raised further if d is not a
//!   descent direction), one least-norm second-order correction against the Maratos
//!   effect.
//! * Elastic mode: when the linearised constraints are infeasible (or the QP fails), the
//!   QP is re-solved with ℓ1 slacks `c_eq + J_eq d = v − w`, `c_in + J_in d ≤ t`,
//!   `v, w, t ≥ 0`, cost `+ ν_el 1ᵀ(v + w + t)`. If the elastic step makes no progress on an
//!   infeasible point the solve ends with [`SolveStatus::Infeasible`]; so does a solve
//!   stuck at an infeasible point with diverging QP multipliers
//!   ([`SqpSettings::infeasible_multiplier`]), the signature of a stationary point of the
//!   constraint violation.
//! * Indefinite exact / Gauss–Newton Hessians are first augmented by `ρ J_eqᵀJ_eq`
//!   ([`SqpSettings::eq_augmentation`]; unchanged QP step on the linearised equalities),
//!   then eigenvalue-modified. The merit comparison allows a few ulps of round-off, and a
//!   line search whose every trial point is non-finite ends in
//!   [`SolveStatus::NumericalError`].
//! * Termination on the KKT residuals ([`KktResidual`]): stationarity, feasibility,
//!   complementarity, each against its tolerance in [`SqpSettings`].
//! * Warm start from `x` and multipliers ([`SqpSolver::solve_warm`]); multi-start from a
//!   caller's deterministic list of starting points ([`multi_start`]).
//!
//! **Multiplier sign convention**: `L(x, y, z) = f(x) + yᵀc_eq(x) + zᵀc_in(x)`, so at a KKT
//! point `∇f + J_eqᵀy + J_inᵀz = 0`, `z ≥ 0`, `zᵢ c_in,i = 0`.
//!
//! The solver never returns NaN: if a non-finite value appears, it stops with
//! [`SolveStatus::NumericalError`] and returns the last finite iterate. Invalid input
//! (dimensions, non-finite start, settings) is an [`SqpError`].
//!
//! ```
//! use nalgebra::DMatrix;
//! use throwlab_agents::nlp::{solve, NlpProblem, SolveStatus, SqpSettings};
//! // min (x−2)² + (y−1)²  s.t.  x + y ≤ 1
//! struct P;
//! impl NlpProblem for P {
//!     fn num_vars(&self) -> usize { 2 }
//!     fn num_ineq(&self) -> usize { 1 }
//!     fn objective(&self, x: &[f64]) -> f64 { (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2) }
//!     fn gradient(&self, x: &[f64], g: &mut [f64]) { g[0] = 2.0 * (x[0] - 2.0); g[1] = 2.0 * (x[1] - 1.0); }
//!     fn ineq_constraints(&self, x: &[f64], c: &mut [f64]) { c[0] = x[0] + x[1] - 1.0; }
//!     fn ineq_jacobian(&self, _x: &[f64], j: &mut DMatrix<f64>) { j[(0, 0)] = 1.0; j[(0, 1)] = 1.0; }
//!     fn has_lagrangian_hessian(&self) -> bool { true }
//!     fn lagrangian_hessian(&self, _x: &[f64], s: f64, _y: &[f64], _z: &[f64], h: &mut DMatrix<f64>) {
//!         h[(0, 0)] = 2.0 * s; h[(1, 1)] = 2.0 * s;
//!     }
//! }
//! let sol = solve(&P, &[0.0, 0.0], &SqpSettings::default()).unwrap();
//! assert_eq!(sol.status, SolveStatus::Solved);
//! assert!((sol.x[0] - 1.0).abs() < 1e-8 && sol.x[1].abs() < 1e-8);
//! assert!((sol.multipliers_ineq[0] - 2.0).abs() < 1e-8);
//! ```

mod active_set;
mod buffers;
mod error;
mod hessian;
mod iterate;
mod multistart;
mod problem;
mod qp;
mod settings;
mod small_lu;
mod solution;
mod solver;

pub use error::SqpError;
pub use multistart::{MultiStartSolution, multi_start, multi_start_with};
pub use problem::NlpProblem;
pub use settings::{HessianMode, SqpSettings, SqpSettingsBuilder};
pub use solution::{KktResidual, Multipliers, SolveStatus, SqpSolution};
pub use solver::{SqpSolver, solve};

#[cfg(test)]
mod tests;
