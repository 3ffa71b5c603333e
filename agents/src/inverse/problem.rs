//! Eq. 19 as an [`NlpProblem`] on the scaled variables `ũ = u / s` ([`InverseProblem`]):
//! objective, least-squares residuals, h_T and the scaled h_M rows, their derivatives by
//! forward-mode automatic differentiation (num-dual). The scaling and the rows are in the
//! [module doc](super).

use super::{InverseSettings, Weights, u_scale};
use crate::model::{
    ActuatorMargins, ModelParams, actuator_row_count, actuator_rows, apex, throwing_condition,
};
use crate::nlp::NlpProblem;
use nalgebra::{DMatrix, SVector};
use num_dual::{Dual2SVec64, DualNum, DualSVec64, gradient, hessian, jacobian};

/// Most h_M rows (with the actuator limits).
const MAX_ROWS: usize = actuator_row_count(true);
/// Most residuals (with the Δu term).
const MAX_RESIDUALS: usize = 7;

/// Eq. 19 on scaled variables `ũ = u / s`.
#[derive(Debug, Clone)]
pub struct InverseProblem {
    params: ModelParams,
    weights: Weights,
    margins: ActuatorMargins,
    limits: bool,
    pub(super) scale: [f64; 4],
    /// Scale of each h_M row (the first [`actuator_row_count`] entries are used).
    pub(super) row_scale: [f64; MAX_ROWS],
    goal: [f64; 2],
    u_prev_scaled: Option<[f64; 4]>,
}

impl InverseProblem {
    /// The problem for `goal` (m), with the Δu term referenced to `u_prev` (or dropped).
    pub fn new(settings: &InverseSettings, goal: [f64; 2], u_prev: Option<[f64; 4]>) -> Self {
        let p = settings.params;
        let scale = u_scale(&p);
        let (sa, sb, st) = (1.0 / scale[0], 1.0 / scale[1], 1.0 / scale[3]);
        let row_scale = if settings.with_actuator_limits {
            [sa, sb, sb, sa, 1.0, 1.0, st, sb]
        } else {
            [sa, sb, 1.0, 1.0, st, sb, 0.0, 0.0]
        };
        Self {
            params: p,
            weights: settings.weights,
            margins: settings.margins,
            limits: settings.with_actuator_limits,
            scale,
            row_scale,
            goal,
            u_prev_scaled: u_prev.map(|u| std::array::from_fn(|i| u[i] / scale[i])),
        }
    }

    /// Scaled variables of `u`.
    pub fn to_scaled(&self, u: &[f64; 4]) -> [f64; 4] {
        std::array::from_fn(|i| u[i] / self.scale[i])
    }

    /// `u` of scaled variables.
    pub fn to_u(&self, z: &[f64]) -> [f64; 4] {
        std::array::from_fn(|i| z.get(i).copied().unwrap_or(f64::NAN) * self.scale[i])
    }

    fn u_of<D: DualNum<Primitive = f64>>(&self, z: &[D]) -> [D; 4] {
        std::array::from_fn(|i| z[i].clone() * self.scale[i])
    }

    /// Residuals `r` with `J = ½‖r‖²` (eq. 19): the first [`NlpProblem::num_residuals`]
    /// entries (the rest 0). Fixed-size, so evaluating them allocates nothing.
    fn res<D: DualNum<Primitive = f64>>(&self, z: &[D]) -> [D; MAX_RESIDUALS] {
        let w = &self.weights;
        let u = self.u_of(z);
        let a = apex(&self.params, &u);
        let mut r: [D; MAX_RESIDUALS] = std::array::from_fn(|_| D::from(0.0));
        r[0] = (-a[0].clone() + self.goal[0]) * (2.0 * w.wx).sqrt();
        r[1] = (-a[1].clone() + self.goal[1]) * (2.0 * w.wy).sqrt();
        r[2] = u[1].clone() / &u[0] * (2.0 * w.wt).sqrt();
        if let Some(zp) = &self.u_prev_scaled {
            for i in 0..4 {
                r[3 + i] = (z[i].clone() - zp[i]) * (2.0 * w.wu[i]).sqrt();
            }
        }
        r
    }

    fn obj<D: DualNum<Primitive = f64>>(&self, z: &[D]) -> D {
        self.res(z)[..self.num_residuals()]
            .iter()
            .map(|r| r.clone() * r)
            .sum::<D>()
            * 0.5
    }

    /// The scaled h_M rows: the first [`actuator_row_count`] entries (the rest 0).
    fn cin<D: DualNum<Primitive = f64>>(&self, z: &[D]) -> [D; MAX_ROWS] {
        let u = self.u_of(z);
        let count = actuator_row_count(self.limits);
        let mut rows: [D; MAX_ROWS] = std::array::from_fn(|_| D::from(0.0));
        actuator_rows(
            &self.params,
            &self.margins,
            self.limits,
            &u,
            &mut rows[..count],
        );
        for (r, s) in rows[..count].iter_mut().zip(&self.row_scale) {
            *r = r.clone() * *s;
        }
        rows
    }

    fn ceq<D: DualNum<Primitive = f64>>(&self, z: &[D]) -> D {
        throwing_condition(&self.params, &self.u_of(z))
    }
}

fn sv(x: &[f64]) -> SVector<f64, 4> {
    SVector::from_fn(|i, _| x[i])
}

impl NlpProblem for InverseProblem {
    fn num_vars(&self) -> usize {
        4
    }
    fn num_eq(&self) -> usize {
        1
    }
    fn num_ineq(&self) -> usize {
        actuator_row_count(self.limits)
    }
    fn objective(&self, x: &[f64]) -> f64 {
        self.obj(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        let (_, gr) = gradient(
            |v: SVector<DualSVec64<4>, 4>| self.obj(v.as_slice()),
            &sv(x),
        );
        g.copy_from_slice(gr.as_slice());
    }
    fn eq_constraints(&self, x: &[f64], c: &mut [f64]) {
        c[0] = self.ceq(x);
    }
    fn ineq_constraints(&self, x: &[f64], c: &mut [f64]) {
        c.copy_from_slice(&self.cin(x)[..c.len()]);
    }
    fn eq_jacobian(&self, x: &[f64], jac: &mut DMatrix<f64>) {
        let (_, gr) = gradient(
            |v: SVector<DualSVec64<4>, 4>| self.ceq(v.as_slice()),
            &sv(x),
        );
        for i in 0..4 {
            jac[(0, i)] = gr[i];
        }
    }
    fn ineq_jacobian(&self, x: &[f64], jac: &mut DMatrix<f64>) {
        let (_, j) = jacobian(
            |v: SVector<DualSVec64<4>, 4>| SVector::from(self.cin(v.as_slice())),
            &sv(x),
        );
        jac.copy_from(&j.rows(0, jac.nrows()));
    }
    fn has_lagrangian_hessian(&self) -> bool {
        true
    }
    fn lagrangian_hessian(
        &self,
        x: &[f64],
        sigma: f64,
        y: &[f64],
        z: &[f64],
        h: &mut DMatrix<f64>,
    ) {
        let (_, _, hs) = hessian(
            |v: SVector<Dual2SVec64<4>, 4>| {
                let x = v.as_slice();
                let mut l = self.ceq(x) * y[0];
                if sigma != 0.0 {
                    l += self.obj(x) * sigma;
                }
                // Only the bilinear row −(α t_t + 2β) has curvature.
                let last = actuator_row_count(self.limits) - 1;
                if z[last] != 0.0 {
                    l += self.cin(x)[last] * z[last];
                }
                l
            },
            &sv(x),
        );
        h.copy_from(&hs);
    }
    fn num_residuals(&self) -> usize {
        if self.u_prev_scaled.is_some() { 7 } else { 3 }
    }
    fn residuals(&self, x: &[f64], r: &mut [f64]) {
        r.copy_from_slice(&self.res(x)[..r.len()]);
    }
    fn residual_jacobian(&self, x: &[f64], jac: &mut DMatrix<f64>) {
        let (_, j) = jacobian(
            |v: SVector<DualSVec64<4>, 4>| SVector::from(self.res(v.as_slice())),
            &sv(x),
        );
        jac.copy_from(&j.rows(0, jac.nrows()));
    }
}
