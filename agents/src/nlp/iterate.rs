//! The problem at one iterate of the SQP: its values and first derivatives (`Eval`), the
//! KKT residual, and the QP subproblem's data built from them (the linearised constraint
//! rows, the Hessian block, the second-order correction).

use super::NlpProblem;
use super::qp::QpWorkspace;
use super::solution::KktResidual;
use nalgebra::{DMatrix, DVector};

/// Problem values and first derivatives at one point.
#[derive(Clone)]
pub(super) struct Eval {
    pub(super) f: f64,
    pub(super) g: DVector<f64>,
    pub(super) ceq: DVector<f64>,
    pub(super) cin: DVector<f64>,
    pub(super) jeq: DMatrix<f64>,
    pub(super) jin: DMatrix<f64>,
}

impl Eval {
    pub(super) fn new(n: usize, me: usize, mi: usize) -> Self {
        Self {
            f: 0.0,
            g: DVector::zeros(n),
            ceq: DVector::zeros(me),
            cin: DVector::zeros(mi),
            jeq: DMatrix::zeros(me, n),
            jin: DMatrix::zeros(mi, n),
        }
    }

    /// Values only; returns `false` if any is non-finite.
    pub(super) fn values<P: NlpProblem + ?Sized>(&mut self, p: &P, x: &[f64]) -> bool {
        self.f = p.objective(x);
        self.ceq.as_mut_slice().fill(0.0);
        self.cin.as_mut_slice().fill(0.0);
        p.eq_constraints(x, self.ceq.as_mut_slice());
        p.ineq_constraints(x, self.cin.as_mut_slice());
        self.f.is_finite()
            && self
                .ceq
                .as_slice()
                .iter()
                .chain(self.cin.as_slice().iter())
                .all(|v| v.is_finite())
    }

    /// The values (`f`, `c_eq`, `c_in`) of `other`, an evaluation at the same point.
    pub(super) fn copy_values_from(&mut self, other: &Eval) {
        self.f = other.f;
        self.ceq.copy_from(&other.ceq);
        self.cin.copy_from(&other.cin);
    }

    /// Derivatives; returns the name of the first non-finite one.
    pub(super) fn derivatives<P: NlpProblem + ?Sized>(
        &mut self,
        p: &P,
        x: &[f64],
    ) -> Result<(), &'static str> {
        self.g.as_mut_slice().fill(0.0);
        self.jeq.as_mut_slice().fill(0.0);
        self.jin.as_mut_slice().fill(0.0);
        p.gradient(x, self.g.as_mut_slice());
        p.eq_jacobian(x, &mut self.jeq);
        p.ineq_jacobian(x, &mut self.jin);
        if !self.g.as_slice().iter().all(|v| v.is_finite()) {
            return Err("gradient");
        }
        if !self
            .jeq
            .as_slice()
            .iter()
            .chain(self.jin.as_slice().iter())
            .all(|v| v.is_finite())
        {
            return Err("constraint Jacobian");
        }
        Ok(())
    }

    pub(super) fn viol1(&self) -> f64 {
        self.ceq.as_slice().iter().map(|c| c.abs()).sum::<f64>()
            + self.cin.as_slice().iter().map(|c| c.max(0.0)).sum::<f64>()
    }

    pub(super) fn grad_lagrangian(&self, y: &DVector<f64>, z: &DVector<f64>) -> DVector<f64> {
        &self.g + self.jeq.tr_mul(y) + self.jin.tr_mul(z)
    }

    pub(super) fn kkt(&self, y: &DVector<f64>, z: &DVector<f64>) -> KktResidual {
        // ‖∇f + J_eqᵀy + J_inᵀz‖∞ entry by entry, in the same operation order as
        // `grad_lagrangian` (so the same bits), without allocating it.
        // (`amax`'s fold: the first entry, then `f64::max`.)
        let mut entries = (0..self.g.len())
            .map(|j| (self.g[j] + self.jeq.column(j).dot(y) + self.jin.column(j).dot(z)).abs());
        let stationarity = entries
            .next()
            .map_or(0.0, |first| entries.fold(first, f64::max));
        let feasibility = self
            .ceq
            .as_slice()
            .iter()
            .map(|c| c.abs())
            .chain(self.cin.as_slice().iter().map(|c| c.max(0.0)))
            .fold(0.0, f64::max);
        let complementarity = z
            .as_slice()
            .iter()
            .zip(self.cin.as_slice().iter())
            .map(|(zi, ci)| (zi * ci).abs().max(-zi))
            .fold(0.0, f64::max);
        KktResidual {
            stationarity,
            feasibility,
            complementarity,
        }
    }
}

/// The linearised constraints J d ≤/= −c in the QP's first n columns and first
/// me + mi rows: equality rows, then inequality rows (the elastic QP adds its slack
/// columns after them).
pub(super) fn fill_linearised_constraints(ws: &mut QpWorkspace, e: &Eval) {
    let (me, mi) = (e.ceq.len(), e.cin.len());
    for c in 0..e.g.len() {
        for r in 0..me {
            ws.set_a(r, c, e.jeq[(r, c)]);
        }
        for r in 0..mi {
            ws.set_a(me + r, c, e.jin[(r, c)]);
        }
    }
    for r in 0..me {
        ws.b[r] = -e.ceq[r];
    }
    for r in 0..mi {
        ws.b[me + r] = -e.cin[r];
    }
}

pub(super) fn fill_p(ws: &mut QpWorkspace, h: &DMatrix<f64>) {
    let n = h.nrows();
    for j in 0..n {
        for i in 0..=j {
            ws.set_p(i, j, h[(i, j)]);
        }
    }
}

/// Least-norm second-order correction `d̂ = −Aᵀ(AAᵀ)⁻¹ c_A(x + d)` over the equality
/// rows and the inequality rows active in the QP.
pub(super) fn second_order_correction(
    e: &Eval,
    trial: &Eval,
    lin_in: &DVector<f64>,
) -> Option<DVector<f64>> {
    let n = e.g.len();
    let me = e.ceq.len();
    let active: Vec<usize> = (0..e.cin.len())
        .filter(|&i| lin_in[i] > -1e-8 * (1.0 + e.cin[i].abs()))
        .collect();
    let ma = me + active.len();
    if ma == 0 || ma > n {
        return None;
    }
    let mut a = DMatrix::zeros(ma, n);
    let mut c = DVector::zeros(ma);
    for r in 0..me {
        a.set_row(r, &e.jeq.row(r));
        c[r] = trial.ceq[r];
    }
    for (k, &i) in active.iter().enumerate() {
        a.set_row(me + k, &e.jin.row(i));
        c[me + k] = trial.cin[i];
    }
    let m = &a * a.transpose();
    let ch = m.cholesky()?;
    let w = ch.solve(&c);
    let d = -a.tr_mul(&w);
    d.iter().all(|v| v.is_finite()).then_some(d)
}
