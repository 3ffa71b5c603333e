//! What a solve returns: how it ended ([`SolveStatus`]), the KKT residuals it ended on
//! ([`KktResidual`]), the multipliers ([`Multipliers`]) and the whole result
//! ([`SqpSolution`]).

use super::SqpSettings;
use serde::{Deserialize, Serialize};

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum SolveStatus {
    /// All KKT residuals are within their tolerances.
    Solved,
    /// Stopped early (iteration limit, no progress) but the KKT residuals are within
    /// `acceptable_factor` times the tolerances.
    SolvedInaccurate,
    /// The iteration limit was reached.
    MaxIterations,
    /// The merit line search found no acceptable step.
    LineSearchFailed,
    /// The constraints look locally infeasible: the elastic QP makes no progress on the
    /// ℓ1 constraint violation.
    Infeasible,
    /// A non-finite value appeared or a QP failed; `x` is the last finite iterate.
    NumericalError,
}

impl SolveStatus {
    /// `true` for [`SolveStatus::Solved`] and [`SolveStatus::SolvedInaccurate`].
    pub fn is_success(self) -> bool {
        matches!(self, Self::Solved | Self::SolvedInaccurate)
    }
}

/// KKT residuals (∞-norms) at a point and multipliers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct KktResidual {
    /// `‖∇f + J_eqᵀ y + J_inᵀ z‖∞`.
    pub stationarity: f64,
    /// `max(‖c_eq‖∞, ‖max(c_in, 0)‖∞)`.
    pub feasibility: f64,
    /// `max(maxᵢ |zᵢ c_in,i|, maxᵢ max(−zᵢ, 0))` (complementarity and dual feasibility).
    pub complementarity: f64,
}

impl KktResidual {
    pub(super) fn within(&self, s: &SqpSettings, factor: f64) -> bool {
        self.stationarity <= s.tol_stationarity * factor
            && self.feasibility <= s.tol_feasibility * factor
            && self.complementarity <= s.tol_complementarity * factor
    }
}

/// Lagrange multipliers, in the convention of [`NlpProblem`](super::NlpProblem):
/// `∇f + J_eqᵀ eq + J_inᵀ ineq = 0` at a KKT point, `ineq ≥ 0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Multipliers {
    /// Multipliers `y` of the equality constraints (free sign).
    pub eq: Vec<f64>,
    /// Multipliers `z ≥ 0` of the inequality constraints `c_in ≤ 0`.
    pub ineq: Vec<f64>,
}

/// Result of a solve. Every number in it is finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SqpSolution {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Final iterate (the last finite one).
    pub x: Vec<f64>,
    /// Objective `f(x)`.
    pub objective: f64,
    /// Multipliers `y` of `c_eq = 0`; `L = f + yᵀc_eq + zᵀc_in`.
    pub multipliers_eq: Vec<f64>,
    /// Multipliers `z ≥ 0` of `c_in ≤ 0`; `L = f + yᵀc_eq + zᵀc_in`.
    pub multipliers_ineq: Vec<f64>,
    /// Number of SQP iterations (QP subproblems set up).
    pub iterations: u32,
    /// Iterations that used the elastic QP.
    pub elastic_iterations: u32,
    /// KKT residuals at `x` and the returned multipliers.
    pub kkt: KktResidual,
    /// Final ℓ1 penalty parameter of the merit function.
    pub penalty: f64,
}

impl SqpSolution {
    /// The multipliers, for a warm start.
    pub fn multipliers(&self) -> Multipliers {
        Multipliers {
            eq: self.multipliers_eq.clone(),
            ineq: self.multipliers_ineq.clone(),
        }
    }
}
