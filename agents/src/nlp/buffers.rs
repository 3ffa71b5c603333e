//! The SQP iteration's buffers ([`IterBuffers`]), kept by the solver between solves.
//!
//! A warm solve of eq. 19 takes 3–5 SQP iterations of a 4-variable problem, so the
//! handful of vectors and matrices an iteration works on (iterates, evaluations, the QP
//! step, the Hessian) cost as much to allocate as to fill. [`super::SqpSolver`] keeps one
//! set per problem shape `(n, m_eq, m_in)` and every solve of that shape overwrites them.

use super::iterate::Eval;
use nalgebra::{DMatrix, DVector};

/// The QP step and its multipliers; one per solve, refilled by every iteration.
pub(super) struct Step {
    pub(super) d: DVector<f64>,
    pub(super) y: DVector<f64>,
    pub(super) z: DVector<f64>,
    pub(super) elastic: bool,
    pub(super) nu_elastic: f64,
}

impl Step {
    pub(super) fn new(n: usize, me: usize, mi: usize) -> Self {
        Self {
            d: DVector::zeros(n),
            y: DVector::zeros(me),
            z: DVector::zeros(mi),
            elastic: false,
            nu_elastic: 0.0,
        }
    }

    /// Sets the step from slices (`z` clipped at 0 where `clip`).
    pub(super) fn set(
        &mut self,
        d: &[f64],
        y: &[f64],
        z: &[f64],
        clip: bool,
        elastic: bool,
        nu_el: f64,
    ) {
        self.d.copy_from_slice(d);
        self.y.copy_from_slice(y);
        for (zi, &v) in self.z.iter_mut().zip(z) {
            *zi = if clip { v.max(0.0) } else { v };
        }
        self.elastic = elastic;
        self.nu_elastic = nu_el;
    }
}

/// Everything one SQP iteration writes, for problems with `n` variables, `me`
/// equalities and `mi` inequalities. Every field is overwritten before it is read in a
/// solve, so a reused set gives the same bits as a fresh one.
pub(super) struct IterBuffers {
    /// Current iterate, trial point, accepted point.
    pub(super) x: DVector<f64>,
    pub(super) xt: DVector<f64>,
    pub(super) x_new: DVector<f64>,
    /// Evaluations at the current iterate, a trial point and the next iterate.
    pub(super) e: Eval,
    pub(super) trial: Eval,
    pub(super) e_next: Eval,
    /// Multipliers of the current iterate.
    pub(super) y: DVector<f64>,
    pub(super) z: DVector<f64>,
    /// Linearised constraints `c + J d` at the step.
    pub(super) lin_eq: DVector<f64>,
    pub(super) lin_in: DVector<f64>,
    pub(super) step: Step,
    /// The QP Hessian and the BFGS approximation.
    pub(super) h: DMatrix<f64>,
    pub(super) bfgs: DMatrix<f64>,
}

impl IterBuffers {
    pub(super) fn new(n: usize, me: usize, mi: usize) -> Self {
        Self {
            x: DVector::zeros(n),
            xt: DVector::zeros(n),
            x_new: DVector::zeros(n),
            e: Eval::new(n, me, mi),
            trial: Eval::new(n, me, mi),
            e_next: Eval::new(n, me, mi),
            y: DVector::zeros(me),
            z: DVector::zeros(mi),
            lin_eq: DVector::zeros(me),
            lin_in: DVector::zeros(mi),
            step: Step::new(n, me, mi),
            h: DMatrix::zeros(n, n),
            bfgs: DMatrix::zeros(n, n),
        }
    }

    /// Whether these buffers have the shape `(n, me, mi)`.
    pub(super) fn fits(&self, n: usize, me: usize, mi: usize) -> bool {
        self.x.len() == n && self.y.len() == me && self.z.len() == mi
    }
}
