//! The inverse problem of the paper's learner [paper, eq. 19] as an NLP for [`crate::nlp`].
//!
//! ```text
//! min J(u) = wx (x̂ − x_m(u))² + wy (ŷ − y_m(u))² + wT (−β/α)² + Δũᵀ Wu Δũ
//! s.t. h_T(u) = 0,  h_M(u) ≤ 0                                     [eq. 16, 19]
//! ```
//!
//! with `u = (α, β, θs, t_t)`, `Δũ = (u − u_prev) / s` componentwise and
//! `s = (4000 rad/s³, τmax/I, π/2 rad, 0.2 s)` [ours, SPEC §9: the paper's Wu only makes
//! sense on scaled parameters]. The weights default to the paper's
//! `wx = wy = 1, wT = 0.01, Wu = diag(0.1, 0.1, 0.1, 0.1)` [paper, §IV-A].
//!
//! **Scaling** \[ours\]: the SQP works on `ũ = u / s` (all O(1)); the objective value it
//! reports is still eq. 19, unscaled. The objective is given both as a function and as
//! least-squares residuals (`J = ½‖r‖²`, `r = (√(2wx)(x̂−x_m), √(2wy)(ŷ−y_m), √(2wT)β/α,
//! √(2Wuᵢ)Δũᵢ)`), so Gauss–Newton mode works too. The default is plain Gauss–Newton
//! ([`HessianMode::GaussNewtonPlain`], `JᵀJ + δI`): the multipliers of eq. 19 are tiny
//! (J is O(1e-4), h_T O(1) m/s²), so the constraint curvature is negligible, and over a
//! 6 × 4 grid of G it needs about 4× fewer SQP iterations in the cold multi-start than
//! the exact Lagrangian Hessian from num-dual ([`HessianMode::Exact`], still available
//! and tested to give the same optimum), with the same iterations when warm. The h_M rows of [`crate::model::actuator_rows`] are divided by
//! the scale of their units (rad/s³ rows by 4000, rad/s² rows by τmax/I, the time row by
//! 0.2 s); h_T stays in m/s².
//!
//! **Strict inequalities** \[ours\]: `α < 0, β > 0, −π/2 < θs < 0, t_t > 0` become `α ≤ −1`,
//! `β ≥ 1`, `−π/2 + 10⁻³ ≤ θs ≤ −10⁻³`, `t_t ≥ 10⁻³` ([`ActuatorMargins`] defaults), and we
//! add `t_t ≤ −2β/α` (as `α t_t + 2β ≥ 0`).
//!
//! **First root** \[ours\]: after a solve, `t_t` must be the first root of `h_T` on
//! `(0, t_t]` ([`ModelParams::first_release_time`] within 10⁻⁷ s); otherwise the object
//! would leave the arm earlier than the model assumes. The result is flagged in
//! [`InverseSolution::first_root_ok`], and the multi-start prefers runs that pass.
//!
//! **Cold solve**: with no previous command the Δu term is dropped (`Wu` is ignored), so
//! the result does not depend on which start won. The starts are a deterministic grid
//! of commands `(α, β, θs)` inside the actuator region, each with its own first release
//! time as `t_t` (so every start satisfies `h_T = 0`).
//!
//! **Warm solve** ([`InverseSolver::solve_warm`]): from the previous command and the
//! previous multipliers. A warm start that is non-finite or absurd (beyond
//! [`MAX_WARM_START_SCALED`] scales) is treated as no warm start, and a warm solve that
//! ends [`SolveStatus::Infeasible`] or with an SQP error falls back to the cold solve.
//!
//! **Reachability of the goal region** `[0.10, 0.35] × [0.30, 0.42]` m (SPEC §7's G,
//! `throwlab_env::REACHABLE_GOAL_REGION`; issue #10 shrank G inside it; tested in
//! `reachability_of_goal_region`): with the actuator limits on, the cold solve with
//! `wT = 1e-5` (wT = 0 is degenerate: a 1-D family of exact solutions) and the
//! Gauss–Newton Hessian reaches every goal of a 6 × 4 grid over G with the model apex
//! within 1e-6 m (worst 7.1e-7 m, from the θs ≤ −1e-3 margin and wT), `h_T` within 1e-9,
//! all h_M rows satisfied and t_t the first root: G is reachable inside the actuator
//! region. With the paper's weights (wT = 0.01) the wT trade-off shifts the apex by up to
//! 6.9e-4 m (at (0.10, 0.30)); for (0.15, 0.35) the optimum lies on the τmax row
//! (β = τmax/I), as in paper Fig. 12.

mod benchmark;
mod problem;

pub use benchmark::{InverseInstance, benchmark_instances};
pub use problem::InverseProblem;

use crate::model::{
    ActuatorMargins, ModelParams, actuator_row_count, actuator_rows, apex, throwing_condition,
};
use crate::nlp::{
    HessianMode, Multipliers, NlpProblem, SolveStatus, SqpError, SqpSettings, SqpSettingsBuilder,
    SqpSolution, SqpSolver, multi_start_with,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Weights of eq. 19. `Default` is the paper's [paper, §IV-A].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Weights {
    /// Weight on the squared x apex error (1/m²). Default 1.
    pub wx: f64,
    /// Weight on the squared y apex error (1/m²). Default 1.
    pub wy: f64,
    /// Weight on the squared half stop time (−β/α)² (1/s²). Default 0.01.
    pub wt: f64,
    /// Diagonal of Wu on the scaled change Δũ (–). Default (0.1, 0.1, 0.1, 0.1).
    pub wu: [f64; 4],
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            wx: 1.0,
            wy: 1.0,
            wt: 0.01,
            wu: [0.1; 4],
        }
    }
}

/// The scale `s = (4000 rad/s³, τmax/I, π/2 rad, 0.2 s)` of Δũ \[ours\].
pub fn u_scale(p: &ModelParams) -> [f64; 4] {
    [4000.0, p.beta_max(), FRAC_PI_2, 0.2]
}

/// Settings of the inverse solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct InverseSettings {
    /// Nominal model. Default [`ModelParams::default`].
    pub params: ModelParams,
    /// Weights of eq. 19. Default [`Weights::default`] (paper).
    pub weights: Weights,
    /// Margins of the strict inequalities. Default [`ActuatorMargins::default`].
    pub margins: ActuatorMargins,
    /// Keep the τmax and θ̇max rows of h_M (false = the paper's ablation). Default true.
    pub with_actuator_limits: bool,
    /// SQP settings. Default: [`SqpSettings::default`] with the plain Gauss–Newton Hessian
    /// (see the module docs), 60 iterations,
    /// stationarity 1e-10 (scaled variables), feasibility 1e-10 (m/s² for h_T),
    /// complementarity 1e-10, eigenvalue floor 1e-6 (the scaled Hessian is O(0.1–1); the
    /// floor damps steps along the nearly flat directions of eq. 19), initial ℓ1 penalty 1e-6
    /// and penalty offset 1e-9 (eq. 19 is O(1e-4) while h_T is O(1) m/s², so a penalty of
    /// order 1 would forbid the curved steps along h_T = 0; the penalty still rises to
    /// twice the multipliers).
    pub sqp: SqpSettings,
    /// Tolerance (s) of the first-root check. Default 1e-7.
    pub first_root_tol: f64,
}

impl Default for InverseSettings {
    fn default() -> Self {
        let sqp = SqpSettingsBuilder::new()
            .hessian(HessianMode::GaussNewtonPlain)
            .max_iter(60)
            .tol_stationarity(1e-10)
            .tol_feasibility(1e-10)
            .tol_complementarity(1e-10)
            .min_eigenvalue(1e-6)
            .penalty_init(1e-6)
            .penalty_offset(1e-9)
            .build()
            .unwrap_or_default();
        Self {
            params: ModelParams::default(),
            weights: Weights::default(),
            margins: ActuatorMargins::default(),
            with_actuator_limits: true,
            sqp,
            first_root_tol: 1e-7,
        }
    }
}

/// Error of [`InverseSolver::new`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InverseError {
    /// Invalid model parameters.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// Invalid SQP settings.
    #[error(transparent)]
    Sqp(#[from] SqpError),
    /// A weight is negative or not finite.
    #[error("weight `{0}` must be finite and >= 0; fix InverseSettings::weights")]
    BadWeight(&'static str),
    /// `first_root_tol` is not positive.
    #[error("first_root_tol must be finite and > 0; fix InverseSettings::first_root_tol")]
    BadFirstRootTol,
}

/// Result of an inverse solve. All numbers are finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InverseSolution {
    /// The trajectory parameter `u = (α, β, θs, t_t)` [eq. 8].
    pub u: [f64; 4],
    /// SQP status.
    pub status: SolveStatus,
    /// Objective of eq. 19 at `u` (without the Δu term for a cold solve).
    pub objective: f64,
    /// Model apex `f(u)` (m) [eq. 9].
    pub apex: [f64; 2],
    /// Residual `h_T(u)` (m/s²) [eq. 10].
    pub h_t: f64,
    /// Largest h_M row at `u` in natural units (≤ 0 when inside the actuator region).
    pub h_m_max: f64,
    /// Whether `t_t` is the first root of h_T on (0, t_t].
    pub first_root_ok: bool,
    /// SQP iterations (summed over all starts for a cold solve).
    pub iterations: u32,
    /// Index of the winning start of a cold solve (`None` for a warm solve).
    pub start_index: Option<usize>,
}

impl InverseSolution {
    /// `true` when the SQP succeeded and the first-root check passed.
    pub fn is_ok(&self) -> bool {
        self.status.is_success() && self.first_root_ok
    }
}

/// The deterministic grid of cold-start commands `(α, β, θs)` \[ours\]; `t_t` of each is its
/// first release time. All lie inside the actuator region with limits.
pub const COLD_START_GRID: [[f64; 3]; 6] = [
    [-2400.0, 184.0, -0.1],
    [-2000.0, 150.0, -0.5],
    [-2200.0, 200.0, -0.9],
    [-1600.0, 120.0, -0.3],
    [-2300.0, 220.0, -0.3],
    [-1900.0, 180.0, -1.2],
];

/// A warm start farther than this many scales [`u_scale`] from zero in any component
/// (|α| > 4e6 rad/s³, |β| > 1e3 τmax/I, |θs| > 500 π rad, |t_t| > 200 s) is absurd and
/// treated as no warm start [ours: every command a learner can sensibly hold is within a
/// few scales].
pub const MAX_WARM_START_SCALED: f64 = 1e3;

/// Solves eq. 19, warm (from the previous command) or cold (multi-start).
#[derive(Debug)]
pub struct InverseSolver {
    settings: InverseSettings,
    sqp: SqpSolver,
    last_multipliers: Option<Multipliers>,
}

impl InverseSolver {
    /// A solver with validated settings.
    pub fn new(settings: InverseSettings) -> Result<Self, InverseError> {
        settings.params.validate()?;
        let w = &settings.weights;
        for (name, v) in [("wx", w.wx), ("wy", w.wy), ("wt", w.wt)]
            .into_iter()
            .chain(w.wu.iter().map(|v| ("wu", *v)))
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InverseError::BadWeight(name));
            }
        }
        if !(settings.first_root_tol.is_finite() && settings.first_root_tol > 0.0) {
            return Err(InverseError::BadFirstRootTol);
        }
        let sqp = SqpSolver::new(settings.sqp.clone())?;
        Ok(Self {
            settings,
            sqp,
            last_multipliers: None,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &InverseSettings {
        &self.settings
    }

    fn finish(
        &self,
        prob: &InverseProblem,
        sol: &SqpSolution,
        iterations: u32,
        start_index: Option<usize>,
    ) -> InverseSolution {
        let p = &self.settings.params;
        let u = prob.to_u(&sol.x);
        let a = apex(p, &u);
        let h_t = throwing_condition(p, &u);
        let mut rows = [0.0; 8];
        let nrows = actuator_row_count(self.settings.with_actuator_limits);
        actuator_rows(
            p,
            &self.settings.margins,
            self.settings.with_actuator_limits,
            &u,
            &mut rows[..nrows],
        );
        let h_m_max = rows[..nrows]
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        InverseSolution {
            u,
            status: sol.status,
            objective: sol.objective,
            apex: a,
            h_t,
            h_m_max,
            first_root_ok: self.first_root_ok(&u),
            iterations,
            start_index,
        }
    }

    /// Whether `u[3]` is the first root of h_T on (0, t_t] (to `first_root_tol`).
    pub fn first_root_ok(&self, u: &[f64; 4]) -> bool {
        self.settings.params.is_first_release_time(
            u[0],
            u[1],
            u[2],
            u[3],
            self.settings.first_root_tol,
        )
    }

    /// Solves eq. 19 for `goal` (m) warm-started from the previous command `u_prev`
    /// (and the multipliers of the previous solve), with the Δu term referenced to
    /// `u_prev`. Falls back to [`InverseSolver::solve_cold`] (which drops the Δu term)
    /// when `u_prev` is unusable (a component non-finite or more than
    /// [`MAX_WARM_START_SCALED`] times its scale [`u_scale`] from zero, or the model not
    /// finite there), when the SQP reports an error, and when the warm solve ends
    /// [`SolveStatus::Infeasible`] (the cold multi-start may find a feasible point from
    /// its grid). A non-finite goal gives status `NumericalError` with `u = u_prev` (or
    /// the first cold-start command).
    pub fn solve_warm(&mut self, goal: [f64; 2], u_prev: [f64; 4]) -> InverseSolution {
        if !(goal[0].is_finite() && goal[1].is_finite()) {
            return self.invalid_goal(u_prev);
        }
        if !self.usable_warm_start(&u_prev) {
            return self.solve_cold(goal);
        }
        let prob = InverseProblem::new(&self.settings, goal, Some(u_prev));
        let z0 = prob.to_scaled(&u_prev);
        let res = match &self.last_multipliers {
            Some(m) if m.ineq.len() == prob.num_ineq() => self.sqp.solve_warm(&prob, &z0, m),
            _ => self.sqp.solve(&prob, &z0),
        };
        match res {
            Ok(mut sol) if sol.status != SolveStatus::Infeasible => {
                let out = self.finish(&prob, &sol, sol.iterations, None);
                // Moved, not cloned: the warm path's only heap allocations are the
                // SqpSolution's three vectors.
                self.last_multipliers = Some(Multipliers {
                    eq: std::mem::take(&mut sol.multipliers_eq),
                    ineq: std::mem::take(&mut sol.multipliers_ineq),
                });
                out
            }
            _ => self.solve_cold(goal),
        }
    }

    /// Whether `u_prev` can start a warm solve: finite, within [`MAX_WARM_START_SCALED`]
    /// scales of zero per component, and with a finite model apex and h_T.
    fn usable_warm_start(&self, u_prev: &[f64; 4]) -> bool {
        let p = &self.settings.params;
        let scale = u_scale(p);
        let sane = u_prev
            .iter()
            .zip(scale)
            .all(|(v, s)| v.is_finite() && v.abs() <= MAX_WARM_START_SCALED * s);
        sane && apex(p, u_prev).iter().all(|v| v.is_finite())
            && throwing_condition(p, u_prev).is_finite()
    }

    /// Solves eq. 19 for `goal` (m) without a previous command: multi-start from
    /// [`COLD_START_GRID`], Δu term dropped; among successful runs those passing the
    /// first-root check win, then the lowest objective.
    pub fn solve_cold(&mut self, goal: [f64; 2]) -> InverseSolution {
        if !(goal[0].is_finite() && goal[1].is_finite()) {
            let u = self.fallback_command();
            return self.invalid_goal(u);
        }
        let prob = InverseProblem::new(&self.settings, goal, None);
        let p = self.settings.params;
        let starts: Vec<Vec<f64>> = COLD_START_GRID
            .iter()
            .filter_map(|c| {
                let t = p.first_release_time(c[0], c[1], c[2])?;
                Some(prob.to_scaled(&[c[0], c[1], c[2], t]).to_vec())
            })
            .collect();
        let scale = prob.scale;
        let check = |s: &SqpSolution| {
            let u: [f64; 4] = std::array::from_fn(|i| s.x[i] * scale[i]);
            self.first_root_ok(&u)
        };
        match multi_start_with(&prob, &starts, &self.settings.sqp, check) {
            Ok(ms) => {
                self.last_multipliers = Some(ms.best.multipliers());
                self.finish(&prob, &ms.best, ms.total_iterations, Some(ms.best_index))
            }
            Err(_) => {
                let u = self.fallback_command();
                self.invalid_goal(u)
            }
        }
    }

    fn fallback_command(&self) -> [f64; 4] {
        let c = COLD_START_GRID[0];
        let t = self
            .settings
            .params
            .first_release_time(c[0], c[1], c[2])
            .unwrap_or(0.05);
        [c[0], c[1], c[2], t]
    }

    fn invalid_goal(&self, u_prev: [f64; 4]) -> InverseSolution {
        let u = if u_prev.iter().all(|v| v.is_finite()) {
            u_prev
        } else {
            self.fallback_command()
        };
        let p = &self.settings.params;
        let a = apex(p, &u);
        let h_t = throwing_condition(p, &u);
        let ok = a.iter().all(|v| v.is_finite()) && h_t.is_finite();
        InverseSolution {
            u,
            status: SolveStatus::NumericalError,
            objective: 0.0,
            apex: if ok { a } else { [0.0; 2] },
            h_t: if ok { h_t } else { 0.0 },
            h_m_max: 0.0,
            first_root_ok: false,
            iterations: 0,
            start_index: None,
        }
    }
}

#[cfg(test)]
mod optimum_regression;
#[cfg(test)]
mod tests;
