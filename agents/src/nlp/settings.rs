//! Solver settings and their validating builder.

use super::SqpError;
use serde::{Deserialize, Serialize};

/// How the SQP builds the (positive definite) Hessian of its QP subproblem.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum HessianMode {
    /// Exact Lagrangian Hessian from [`super::NlpProblem::lagrangian_hessian`], made
    /// positive definite by an eigenvalue modification. Default.
    #[default]
    Exact,
    /// Damped BFGS (Powell damping, θ threshold 0.2) on the Lagrangian, from `B₀ = I`.
    Bfgs,
    /// Gauss–Newton `JᵀJ` of the residuals plus the constraint curvature
    /// `Σ yᵢ∇²c_eq,i + Σ zⱼ∇²c_in,j` (from `lagrangian_hessian` with `σ = 0`), made
    /// positive definite.
    GaussNewton,
    /// Plain Gauss–Newton `JᵀJ + δI` (δ = `gauss_newton_shift` · max(1, ‖JᵀJ‖)).
    GaussNewtonPlain,
}

impl HessianMode {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::Exact => "HessianMode::Exact",
            Self::Bfgs => "HessianMode::Bfgs",
            Self::GaussNewton => "HessianMode::GaussNewton",
            Self::GaussNewtonPlain => "HessianMode::GaussNewtonPlain",
        }
    }
}

/// Settings of the SQP solver. Build with [`SqpSettingsBuilder`] (validated) or use
/// `Default` (the values listed per field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SqpSettings {
    /// Maximum number of SQP iterations (QP solves). Default 100.
    pub max_iter: u32,
    /// Hessian of the QP subproblem. Default [`HessianMode::Exact`].
    pub hessian: HessianMode,
    /// Tolerance on the stationarity residual `‖∇f + J_eqᵀy + J_inᵀz‖∞`. Default 1e-8.
    pub tol_stationarity: f64,
    /// Tolerance on the feasibility residual `max(‖c_eq‖∞, ‖max(c_in, 0)‖∞)`. Default 1e-9.
    pub tol_feasibility: f64,
    /// Tolerance on the complementarity residual `maxᵢ |zᵢ c_in,i|`. Default 1e-9.
    pub tol_complementarity: f64,
    /// Factor (≥ 1) on the three tolerances for `SolvedInaccurate` when the iteration has
    /// to stop early (iteration limit, failed line search). Default 1e3.
    pub acceptable_factor: f64,
    /// Stop (and check the acceptable tolerances) when the step satisfies
    /// `‖d‖∞ ≤ tol_step · (1 + ‖x‖∞)`. Default 1e-14.
    pub tol_step: f64,
    /// Absolute floor on the eigenvalues of the modified Hessian. Default 1e-8.
    pub min_eigenvalue: f64,
    /// Relative floor (times the largest |eigenvalue|) on the modified Hessian. Default 1e-10.
    pub min_eigenvalue_rel: f64,
    /// Relative diagonal shift added to `JᵀJ` in Gauss–Newton modes. Default 1e-8.
    pub gauss_newton_shift: f64,
    /// Armijo constant η in `φ(x+αd) ≤ φ(x) + η α Dφ(x; d)`, in (0, 0.5). Default 1e-4.
    pub armijo: f64,
    /// Backtracking factor in (0, 1). Default 0.5.
    pub backtrack: f64,
    /// Smallest step length before the line search fails. Default 1e-10.
    pub min_step: f64,
    /// Initial ℓ1 penalty parameter ν of the merit `f + ν(‖c_eq‖₁ + ‖c_in⁺‖₁)`. Default 1.
    pub penalty_init: f64,
    /// Powell's penalty update: `ν ← max(ν_min, (ν + ν_min)/2)` with
    /// `ν_min = penalty_factor · ‖(y, z)‖∞ + penalty_offset` (raised further when needed for
    /// descent). Default 2.
    pub penalty_factor: f64,
    /// See `penalty_factor`. Default 1e-4.
    pub penalty_offset: f64,
    /// Use the elastic (ℓ1-relaxed) QP when the QP subproblem is infeasible or fails.
    /// Default true.
    pub elastic_mode: bool,
    /// Initial weight of the elastic slacks (raised to 10 ‖(y, z)‖∞ if larger). Default 100.
    pub elastic_penalty: f64,
    /// The solve ends as [`super::SolveStatus::Infeasible`] (instead of line-search failure
    /// or the iteration limit) when it stops at an infeasible point whose QP multipliers
    /// exceed `infeasible_multiplier · (1 + ‖∇f‖∞)`: diverging multipliers at an
    /// infeasible point mark a stationary point of the constraint violation. Default 1e10.
    pub infeasible_multiplier: f64,
    /// When the Hessian of [`HessianMode::Exact`] or [`HessianMode::GaussNewton`] (the
    /// modes with constraint curvature) is not positive definite, first try
    /// `H + ρ J_eqᵀJ_eq` (ρ = 1, 100, 10⁴, 10⁶ times ‖H‖/‖J_eqᵀJ_eq‖), which leaves the QP
    /// step unchanged on the linearised equalities, before the eigenvalue modification.
    /// Default true.
    pub eq_augmentation: bool,
    /// Try a second-order correction when the full step is rejected by the merit
    /// function (counters the Maratos effect). Default true.
    pub second_order_correction: bool,
    /// Clarabel: maximum interior-point iterations per QP. Default 100.
    pub qp_max_iter: u32,
    /// Clarabel: gap and feasibility tolerances of the QP. Default 1e-10.
    pub qp_tol: f64,
    /// Reuse the Clarabel solver (and its factorisation structure) across iterations via
    /// its data-update API. Default true.
    pub qp_reuse: bool,
    /// Try the active-set fast path before Clarabel: guess the QP's active set (rows
    /// active in the previous QP or at the current point), solve the equality-constrained
    /// QP by one dense KKT solve, and accept it only if it verifies the QP's KKT
    /// conditions (then it is the QP's unique solution); otherwise correct the guess a few
    /// times and fall back to Clarabel. Default true.
    pub qp_active_set: bool,
}

impl Default for SqpSettings {
    fn default() -> Self {
        Self {
            max_iter: 100,
            hessian: HessianMode::Exact,
            tol_stationarity: 1e-8,
            tol_feasibility: 1e-9,
            tol_complementarity: 1e-9,
            acceptable_factor: 1e3,
            tol_step: 1e-14,
            min_eigenvalue: 1e-8,
            min_eigenvalue_rel: 1e-10,
            gauss_newton_shift: 1e-8,
            armijo: 1e-4,
            backtrack: 0.5,
            min_step: 1e-10,
            penalty_init: 1.0,
            penalty_factor: 2.0,
            penalty_offset: 1e-4,
            elastic_mode: true,
            elastic_penalty: 100.0,
            infeasible_multiplier: 1e10,
            eq_augmentation: true,
            second_order_correction: true,
            qp_max_iter: 100,
            qp_tol: 1e-10,
            qp_reuse: true,
            qp_active_set: true,
        }
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), SqpError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SqpError::InvalidSetting {
            field,
            value: format!("{v:?}"),
            reason: "must be finite and > 0",
        })
    }
}

fn open_unit(field: &'static str, v: f64, hi: f64) -> Result<(), SqpError> {
    if v.is_finite() && v > 0.0 && v < hi {
        Ok(())
    } else {
        Err(SqpError::InvalidSetting {
            field,
            value: format!("{v:?}"),
            reason: if hi < 1.0 {
                "must lie in (0, 0.5)"
            } else {
                "must lie in (0, 1)"
            },
        })
    }
}

impl SqpSettings {
    /// Checks every field; returns the first invalid one.
    pub fn validate(&self) -> Result<(), SqpError> {
        if self.max_iter == 0 {
            return Err(SqpError::InvalidSetting {
                field: "max_iter",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        if self.qp_max_iter == 0 {
            return Err(SqpError::InvalidSetting {
                field: "qp_max_iter",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        positive("tol_stationarity", self.tol_stationarity)?;
        positive("tol_feasibility", self.tol_feasibility)?;
        positive("tol_complementarity", self.tol_complementarity)?;
        positive("tol_step", self.tol_step)?;
        positive("min_eigenvalue", self.min_eigenvalue)?;
        positive("min_eigenvalue_rel", self.min_eigenvalue_rel)?;
        positive("gauss_newton_shift", self.gauss_newton_shift)?;
        positive("min_step", self.min_step)?;
        positive("penalty_init", self.penalty_init)?;
        positive("penalty_factor", self.penalty_factor)?;
        positive("elastic_penalty", self.elastic_penalty)?;
        positive("infeasible_multiplier", self.infeasible_multiplier)?;
        positive("qp_tol", self.qp_tol)?;
        if !(self.penalty_offset.is_finite() && self.penalty_offset >= 0.0) {
            return Err(SqpError::InvalidSetting {
                field: "penalty_offset",
                value: format!("{:?}", self.penalty_offset),
                reason: "must be finite and >= 0",
            });
        }
        if !(self.acceptable_factor.is_finite() && self.acceptable_factor >= 1.0) {
            return Err(SqpError::InvalidSetting {
                field: "acceptable_factor",
                value: format!("{:?}", self.acceptable_factor),
                reason: "must be finite and >= 1",
            });
        }
        open_unit("armijo", self.armijo, 0.5)?;
        open_unit("backtrack", self.backtrack, 1.0)?;
        if self.min_step >= 1.0 {
            return Err(SqpError::InvalidSetting {
                field: "min_step",
                value: format!("{:?}", self.min_step),
                reason: "must be < 1",
            });
        }
        Ok(())
    }
}

/// Validating builder for [`SqpSettings`]: start from the defaults, set fields, `build()`.
///
/// ```
/// use throwlab_agents::nlp::{HessianMode, SqpSettingsBuilder};
/// let s = SqpSettingsBuilder::new().hessian(HessianMode::Bfgs).max_iter(200).build().unwrap();
/// assert_eq!(s.max_iter, 200);
/// assert!(SqpSettingsBuilder::new().armijo(0.7).build().is_err());
/// ```
#[derive(Debug, Clone, Default)]
pub struct SqpSettingsBuilder {
    s: SqpSettings,
}

macro_rules! setters {
    ($($name:ident: $ty:ty),* $(,)?) => {
        $(
            #[doc = concat!("Sets [`SqpSettings::", stringify!($name), "`].")]
            pub fn $name(mut self, v: $ty) -> Self {
                self.s.$name = v;
                self
            }
        )*
    };
}

impl SqpSettingsBuilder {
    /// A builder holding the default settings.
    pub fn new() -> Self {
        Self::default()
    }
    setters!(
        max_iter: u32,
        hessian: HessianMode,
        tol_stationarity: f64,
        tol_feasibility: f64,
        tol_complementarity: f64,
        acceptable_factor: f64,
        tol_step: f64,
        min_eigenvalue: f64,
        min_eigenvalue_rel: f64,
        gauss_newton_shift: f64,
        armijo: f64,
        backtrack: f64,
        min_step: f64,
        penalty_init: f64,
        penalty_factor: f64,
        penalty_offset: f64,
        elastic_mode: bool,
        elastic_penalty: f64,
        infeasible_multiplier: f64,
        eq_augmentation: bool,
        second_order_correction: bool,
        qp_max_iter: u32,
        qp_tol: f64,
        qp_reuse: bool,
        qp_active_set: bool,
    );
    /// Validates and returns the settings.
    pub fn build(self) -> Result<SqpSettings, SqpError> {
        self.s.validate()?;
        Ok(self.s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_builder_rejects() {
        assert!(SqpSettings::default().validate().is_ok());
        assert!(SqpSettingsBuilder::new().max_iter(0).build().is_err());
        assert!(
            SqpSettingsBuilder::new()
                .tol_feasibility(f64::NAN)
                .build()
                .is_err()
        );
        assert!(SqpSettingsBuilder::new().backtrack(1.0).build().is_err());
        assert!(
            SqpSettingsBuilder::new()
                .acceptable_factor(0.5)
                .build()
                .is_err()
        );
        let e = SqpSettingsBuilder::new().armijo(0.6).build().unwrap_err();
        assert!(e.to_string().contains("armijo"));
        let s = SqpSettingsBuilder::new().qp_reuse(false).build().unwrap();
        assert!(!s.qp_reuse);
    }
}
