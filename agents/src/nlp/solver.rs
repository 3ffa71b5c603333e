//! The SQP iteration.

use super::active_set::ActiveSetWorkspace;
use super::buffers::{IterBuffers, Step};
use super::hessian::{HessianWork, damped_bfgs_update, qp_hessian};
use super::iterate::{Eval, fill_linearised_constraints, fill_p, second_order_correction};
use super::qp::{QpStatus, QpWorkspace};
use super::solution::{Multipliers, SolveStatus, SqpSolution};
use super::{HessianMode, NlpProblem, SqpError, SqpSettings};
use nalgebra::{DMatrix, DVector};

/// The SQP solver. Holds the Clarabel workspaces, so repeated solves of problems of the
/// same shape (e.g. one per throw) reuse their allocations.
pub struct SqpSolver {
    settings: SqpSettings,
    qp: Option<QpWorkspace>,
    qp_elastic: Option<QpWorkspace>,
    active_set: ActiveSetWorkspace,
    hessian: HessianWork,
    buffers: Option<IterBuffers>,
}

impl std::fmt::Debug for SqpSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SqpSolver")
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

/// Solves `problem` from `x0` with a fresh [`SqpSolver`].
pub fn solve<P: NlpProblem + ?Sized>(
    problem: &P,
    x0: &[f64],
    settings: &SqpSettings,
) -> Result<SqpSolution, SqpError> {
    SqpSolver::new(settings.clone())?.solve(problem, x0)
}

/// When no progress is possible from `step` (a vanishing step or a failed line search):
/// the multipliers to report (the current ones after an elastic step, whose multipliers
/// belong to the relaxed QP, else the QP's) and the fallback status — `Infeasible` when
/// even the elastic step left the constraints violated, else `LineSearchFailed`.
fn stalled<'a>(
    step: &'a Step,
    y: &'a DVector<f64>,
    z: &'a DVector<f64>,
    e: &Eval,
    tol_feasibility: f64,
) -> (&'a DVector<f64>, &'a DVector<f64>, SolveStatus) {
    let (ny, nz) = if step.elastic {
        (y, z)
    } else {
        (&step.y, &step.z)
    };
    let fallback = if step.elastic && e.kkt(ny, nz).feasibility > tol_feasibility {
        SolveStatus::Infeasible
    } else {
        SolveStatus::LineSearchFailed
    };
    (ny, nz, fallback)
}

impl SqpSolver {
    /// A solver with validated `settings`.
    pub fn new(settings: SqpSettings) -> Result<Self, SqpError> {
        settings.validate()?;
        Ok(Self {
            settings,
            qp: None,
            qp_elastic: None,
            active_set: ActiveSetWorkspace::default(),
            hessian: HessianWork::default(),
            buffers: None,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SqpSettings {
        &self.settings
    }

    /// Cold solve from `x0` (multipliers start at 0).
    pub fn solve<P: NlpProblem + ?Sized>(
        &mut self,
        problem: &P,
        x0: &[f64],
    ) -> Result<SqpSolution, SqpError> {
        self.solve_inner(problem, x0, None)
    }

    /// Warm solve from `x0` and the multipliers of a previous solve (negative inequality
    /// multipliers are clipped to 0).
    pub fn solve_warm<P: NlpProblem + ?Sized>(
        &mut self,
        problem: &P,
        x0: &[f64],
        warm: &Multipliers,
    ) -> Result<SqpSolution, SqpError> {
        self.solve_inner(problem, x0, Some(warm))
    }

    fn check<P: NlpProblem + ?Sized>(
        &self,
        p: &P,
        x0: &[f64],
        warm: Option<&Multipliers>,
    ) -> Result<(), SqpError> {
        let n = p.num_vars();
        if n == 0 {
            return Err(SqpError::NoVariables);
        }
        if x0.len() != n {
            return Err(SqpError::DimensionMismatch {
                what: "x0",
                expected: n,
                got: x0.len(),
                per: "variable",
            });
        }
        if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SqpError::NonFiniteStart { index, value });
        }
        if let Some(w) = warm {
            if w.eq.len() != p.num_eq() {
                return Err(SqpError::DimensionMismatch {
                    what: "warm.eq",
                    expected: p.num_eq(),
                    got: w.eq.len(),
                    per: "equality constraint",
                });
            }
            if w.ineq.len() != p.num_ineq() {
                return Err(SqpError::DimensionMismatch {
                    what: "warm.ineq",
                    expected: p.num_ineq(),
                    got: w.ineq.len(),
                    per: "inequality constraint",
                });
            }
            if let Some(index) = w.eq.iter().position(|v| !v.is_finite()) {
                return Err(SqpError::NonFiniteMultiplier { what: "eq", index });
            }
            if let Some(index) = w.ineq.iter().position(|v| !v.is_finite()) {
                return Err(SqpError::NonFiniteMultiplier {
                    what: "ineq",
                    index,
                });
            }
        }
        let mode = self.settings.hessian;
        match mode {
            HessianMode::Exact if !p.has_lagrangian_hessian() => {
                Err(SqpError::MissingDerivatives {
                    mode: mode.name(),
                    needs: "lagrangian_hessian (has_lagrangian_hessian() returned false)",
                })
            }
            HessianMode::GaussNewton | HessianMode::GaussNewtonPlain if p.num_residuals() == 0 => {
                Err(SqpError::MissingDerivatives {
                    mode: mode.name(),
                    needs: "least-squares residuals (num_residuals() returned 0)",
                })
            }
            _ => Ok(()),
        }
    }

    fn workspace<'a>(
        slot: &'a mut Option<QpWorkspace>,
        s: &SqpSettings,
        n: usize,
        nh: usize,
        mz: usize,
        mn: usize,
    ) -> Option<&'a mut QpWorkspace> {
        let fits = slot
            .as_ref()
            .is_some_and(|w| w.n == n && w.nh == nh && w.m_zero == mz && w.m_nonneg == mn);
        if !fits {
            *slot = QpWorkspace::new(n, nh, mz, mn, s.qp_max_iter, s.qp_tol, s.qp_reuse);
        }
        slot.as_mut()
    }

    /// Solves the QP subproblem (normal, then elastic if needed).
    fn qp_step(
        &mut self,
        e: &Eval,
        h: &DMatrix<f64>,
        z_prev: &DVector<f64>,
        nu_elastic: f64,
        out: &mut Step,
    ) -> Result<(), bool> {
        let n = e.g.len();
        let (me, mi) = (e.ceq.len(), e.cin.len());
        if me + mi == 0 {
            let Some(ch) = h.clone().cholesky() else {
                return Err(false);
            };
            let d = -ch.solve(&e.g);
            if !d.iter().all(|v| v.is_finite()) {
                return Err(false);
            }
            out.set(d.as_slice(), &[], &[], false, false, nu_elastic);
            return Ok(());
        }
        if self.settings.qp_active_set {
            // Working set guess: rows active in the previous QP (or with warm multipliers)
            // and rows violated or active at the current point.
            let guess = |i: usize| z_prev[i] > 0.0 || e.cin[i] >= 0.0;
            if let Some(sol) =
                self.active_set
                    .solve(h, &e.g, &e.ceq, &e.jeq, &e.cin, &e.jin, guess, me + mi + 2)
            {
                out.set(sol.d, sol.y, sol.z, false, false, nu_elastic);
                return Ok(());
            }
        }
        let s = self.settings.clone();
        let infeasible;
        {
            let Some(ws) = Self::workspace(&mut self.qp, &s, n, n, me, mi) else {
                return Err(false);
            };
            fill_p(ws, h);
            ws.q.copy_from_slice(e.g.as_slice());
            fill_linearised_constraints(ws, e);
            match ws.solve() {
                QpStatus::Solved => {
                    out.set(&ws.x, &ws.z[..me], &ws.z[me..], true, false, nu_elastic);
                    return Ok(());
                }
                QpStatus::Infeasible => infeasible = true,
                QpStatus::Failed => infeasible = false,
            }
        }
        if !s.elastic_mode {
            return Err(infeasible);
        }
        // Elastic QP: variables (d, v, w, t), c_eq + J_eq d − v + w = 0,
        // c_in + J_in d − t ≤ 0, v, w, t ≥ 0, cost + ν_el·1ᵀ(v + w + t).
        let ns = 2 * me + mi;
        let Some(ws) = Self::workspace(&mut self.qp_elastic, &s, n + ns, n, me, mi + ns) else {
            return Err(infeasible);
        };
        fill_p(ws, h);
        ws.q[..n].copy_from_slice(e.g.as_slice());
        ws.q[n..].iter_mut().for_each(|v| *v = nu_elastic);
        ws.clear_a();
        fill_linearised_constraints(ws, e);
        for r in 0..me {
            ws.set_a(r, n + r, -1.0);
            ws.set_a(r, n + me + r, 1.0);
        }
        for r in 0..mi {
            ws.set_a(me + r, n + 2 * me + r, -1.0);
        }
        for k in 0..ns {
            ws.set_a(me + mi + k, n + k, -1.0);
            ws.b[me + mi + k] = 0.0;
        }
        match ws.solve() {
            QpStatus::Solved => {
                out.set(
                    &ws.x[..n],
                    &ws.z[..me],
                    &ws.z[me..me + mi],
                    true,
                    true,
                    nu_elastic,
                );
                Ok(())
            }
            _ => Err(infeasible),
        }
    }

    fn solve_inner<P: NlpProblem + ?Sized>(
        &mut self,
        p: &P,
        x0: &[f64],
        warm: Option<&Multipliers>,
    ) -> Result<SqpSolution, SqpError> {
        self.check(p, x0, warm)?;
        let (n, me, mi) = (p.num_vars(), p.num_eq(), p.num_ineq());
        let mut buffers = match self.buffers.take() {
            Some(b) if b.fits(n, me, mi) => b,
            _ => IterBuffers::new(n, me, mi),
        };
        let result = self.iterate(p, x0, warm, &mut buffers);
        self.buffers = Some(buffers);
        result
    }

    fn iterate<P: NlpProblem + ?Sized>(
        &mut self,
        p: &P,
        x0: &[f64],
        warm: Option<&Multipliers>,
        b: &mut IterBuffers,
    ) -> Result<SqpSolution, SqpError> {
        let s = self.settings.clone();
        let n = p.num_vars();
        let IterBuffers {
            x,
            xt,
            x_new,
            e,
            trial,
            e_next,
            y,
            z,
            lin_eq,
            lin_in,
            step,
            h,
            bfgs,
        } = b;
        x.copy_from_slice(x0);
        if !e.values(p, x.as_slice()) {
            return Err(SqpError::NonFiniteAtStart {
                what: "objective or a constraint",
            });
        }
        if let Err(what) = e.derivatives(p, x.as_slice()) {
            return Err(SqpError::NonFiniteAtStart { what });
        }
        match warm {
            Some(w) => {
                y.copy_from_slice(&w.eq);
                for (zi, v) in z.iter_mut().zip(&w.ineq) {
                    *zi = v.max(0.0);
                }
            }
            None => {
                y.fill(0.0);
                z.fill(0.0);
            }
        }
        let mut nu = s.penalty_init;
        bfgs.fill_with_identity();
        let mut bfgs_scaled = false;
        h.fill(0.0);
        let mut elastic_iterations = 0;
        let finish =
            |status, x: &DVector<f64>, e: &Eval, y: &DVector<f64>, z: &DVector<f64>, it, el, nu| {
                SqpSolution {
                    status,
                    x: x.as_slice().to_vec(),
                    objective: e.f,
                    multipliers_eq: y.as_slice().to_vec(),
                    multipliers_ineq: z.as_slice().to_vec(),
                    iterations: it,
                    elastic_iterations: el,
                    kkt: e.kkt(y, z),
                    penalty: nu,
                }
            };
        let stop_status = |e: &Eval, y: &DVector<f64>, z: &DVector<f64>, fallback: SolveStatus| {
            let kkt = e.kkt(y, z);
            if kkt.within(&s, s.acceptable_factor) {
                SolveStatus::SolvedInaccurate
            } else if matches!(
                fallback,
                SolveStatus::LineSearchFailed | SolveStatus::MaxIterations
            ) && kkt.feasibility > s.tol_feasibility * s.acceptable_factor
                && y.amax().max(z.amax()) > s.infeasible_multiplier * (1.0 + e.g.amax())
            {
                // Stuck at an infeasible point with diverging multipliers: the signature
                // of a stationary point of the constraint violation.
                SolveStatus::Infeasible
            } else {
                fallback
            }
        };

        for it in 0..s.max_iter {
            if e.kkt(y, z).within(&s, 1.0) {
                return Ok(finish(
                    SolveStatus::Solved,
                    x,
                    e,
                    y,
                    z,
                    it,
                    elastic_iterations,
                    nu,
                ));
            }
            let Some(rho) = qp_hessian(
                &self.settings,
                p,
                x.as_slice(),
                y,
                z,
                bfgs,
                &e.jeq,
                h,
                &mut self.hessian,
            ) else {
                let st = stop_status(e, y, z, SolveStatus::NumericalError);
                return Ok(finish(st, x, e, y, z, it, elastic_iterations, nu));
            };
            let lam_max = y.amax().max(z.amax());
            let nu_el = s.elastic_penalty.max(10.0 * lam_max).max(nu);
            let qp_eval;
            let e_qp = if rho > 0.0 {
                let mut shifted = e.clone();
                shifted.g += e.jeq.tr_mul(&e.ceq) * rho;
                qp_eval = shifted;
                &qp_eval
            } else {
                &*e
            };
            match self.qp_step(e_qp, h, z, nu_el, step) {
                Ok(()) => {}
                Err(infeasible) => {
                    let fallback = if infeasible {
                        SolveStatus::Infeasible
                    } else {
                        SolveStatus::NumericalError
                    };
                    let st = stop_status(e, y, z, fallback);
                    return Ok(finish(st, x, e, y, z, it + 1, elastic_iterations, nu));
                }
            };
            if rho > 0.0 {
                // Multipliers of the unaugmented QP: y = y' + ρ (J_eq d + c_eq).
                step.y += (&e.jeq * &step.d + &e.ceq) * rho;
            }
            if step.elastic {
                elastic_iterations += 1;
            }
            // Converged with the QP multipliers at the current point?
            if !step.elastic && e.kkt(&step.y, &step.z).within(&s, 1.0) {
                return Ok(finish(
                    SolveStatus::Solved,
                    x,
                    e,
                    &step.y,
                    &step.z,
                    it + 1,
                    elastic_iterations,
                    nu,
                ));
            }
            let dnorm = step.d.amax();
            if dnorm <= s.tol_step * (1.0 + x.amax()) {
                let (ny, nz, fallback) = stalled(step, y, z, e, s.tol_feasibility);
                let st = stop_status(e, ny, nz, fallback);
                return Ok(finish(st, x, e, ny, nz, it + 1, elastic_iterations, nu));
            }
            // Penalty update.
            let lam_qp = step.y.amax().max(step.z.amax());
            // Powell's rule: at least factor·‖λ‖∞ + offset, relaxing halfway towards it.
            let nu_min = s.penalty_factor * lam_qp + s.penalty_offset;
            nu = nu_min.max(0.5 * (nu + nu_min));
            if step.elastic {
                nu = nu.max(step.nu_elastic);
            }
            // Directional derivative (upper bound) of the ℓ1 merit along d.
            // c + J d (the bits of `&e.ceq + &e.jeq * &step.d`, in place).
            e.jeq.mul_to(&step.d, lin_eq);
            *lin_eq += &e.ceq;
            e.jin.mul_to(&step.d, lin_in);
            *lin_in += &e.cin;
            let lin_viol = lin_eq.as_slice().iter().map(|c| c.abs()).sum::<f64>()
                + lin_in.as_slice().iter().map(|c| c.max(0.0)).sum::<f64>();
            let viol0 = e.viol1();
            let mut dphi = e.g.dot(&step.d) + nu * (lin_viol - viol0);
            if !dphi.is_finite() {
                let st = stop_status(e, y, z, SolveStatus::NumericalError);
                return Ok(finish(st, x, e, y, z, it + 1, elastic_iterations, nu));
            }
            if dphi > 0.0 && viol0 > lin_viol && viol0 > s.tol_feasibility {
                // Raise ν until d is a descent direction (Nocedal & Wright eq. 18.36).
                let dhd = step.d.dot(&(&*h * &step.d));
                let need = (e.g.dot(&step.d) + 0.5 * dhd) / (0.9 * (viol0 - lin_viol));
                if need.is_finite() {
                    nu = nu.max(need);
                }
                dphi = e.g.dot(&step.d) + nu * (lin_viol - viol0);
            }
            let dphi = dphi.min(0.0);
            let phi0 = e.f + nu * viol0;
            // Round-off allowance of the merit comparison: near a solution the predicted
            // decrease falls below the rounding error of f (e.g. a constant term), and
            // an exact comparison would then reject every step (as IPOPT does, accept
            // changes within a few ulps).
            let noise = 10.0 * f64::EPSILON * (1.0 + phi0.abs());
            // Backtracking line search with one second-order correction.
            let mut alpha = 1.0;
            let mut accepted = false;
            let mut soc_tried = !s.second_order_correction;
            let mut any_finite = false;
            while alpha >= s.min_step {
                for i in 0..n {
                    xt[i] = x[i] + step.d[i] * alpha;
                }
                if trial.values(p, xt.as_slice()) {
                    any_finite = true;
                    let phi = trial.f + nu * trial.viol1();
                    if phi <= phi0 + s.armijo * alpha * dphi + noise {
                        x_new.copy_from(xt);
                        accepted = true;
                        break;
                    }
                    if !soc_tried
                        && trial.viol1() > lin_viol + 1e-14
                        && let Some(dc) = second_order_correction(e, trial, lin_in)
                    {
                        for i in 0..n {
                            x_new[i] = xt[i] + dc[i];
                        }
                        if trial.values(p, x_new.as_slice()) {
                            let phi = trial.f + nu * trial.viol1();
                            if phi <= phi0 + s.armijo * dphi + noise {
                                accepted = true;
                                break;
                            }
                        }
                    }
                }
                soc_tried = true;
                alpha *= s.backtrack;
            }
            // A step too small to change x is no progress.
            if !accepted || x_new == x {
                if !any_finite {
                    // The problem functions were non-finite at every trial point.
                    let st = stop_status(e, y, z, SolveStatus::NumericalError);
                    return Ok(finish(st, x, e, y, z, it + 1, elastic_iterations, nu));
                }
                let (ny, nz, fallback) = stalled(step, y, z, e, s.tol_feasibility);
                let st = stop_status(e, ny, nz, fallback);
                return Ok(finish(st, x, e, ny, nz, it + 1, elastic_iterations, nu));
            }
            // Evaluate the new point fully: its values are the accepted trial's (the
            // line search's last, finite evaluation was at x_new), so only the
            // derivatives are new.
            e_next.copy_values_from(trial);
            if e_next.derivatives(p, x_new.as_slice()).is_err() {
                let st = stop_status(e, y, z, SolveStatus::NumericalError);
                return Ok(finish(st, x, e, y, z, it + 1, elastic_iterations, nu));
            }
            if s.hessian == HessianMode::Bfgs {
                let sv = &*x_new - &*x;
                let yv =
                    e_next.grad_lagrangian(&step.y, &step.z) - e.grad_lagrangian(&step.y, &step.z);
                if !bfgs_scaled {
                    let sy = sv.dot(&yv);
                    let yy = yv.dot(&yv);
                    if sy > 0.0 && yy > 0.0 && (yy / sy).is_finite() {
                        *bfgs *= yy / sy;
                        bfgs_scaled = true;
                    }
                }
                damped_bfgs_update(bfgs, &sv, &yv);
            }
            std::mem::swap(x, x_new);
            std::mem::swap(e, e_next);
            y.copy_from(&step.y);
            z.copy_from(&step.z);
        }
        let st = stop_status(e, y, z, SolveStatus::MaxIterations);
        Ok(finish(st, x, e, y, z, s.max_iter, elastic_iterations, nu))
    }
}
