//! The model's apex Jacobian on the scaled command ([`model_apex_jacobian`], implicit
//! differentiation through h_T = 0) and the task-level Newton step inside F that the ILC
//! learners take with it ([`constrained_newton_step`]).

use nalgebra::{Matrix2x3, Matrix3, SVector, Vector2, Vector3};
use num_dual::{DualSVec64, jacobian};

use super::feasible::Feasible;
use crate::model::{ModelParams, apex, throwing_condition};

/// The model apex (m) of scaled command z and its Jacobian ∂f/∂z (m per unit z), with the
/// release time t_t = first root of h_T (implicit differentiation through h_T = 0:
/// dt/dz = −(∂h_T/∂z)/(∂h_T/∂t)). `None` when the model predicts no release.
pub fn model_apex_jacobian(
    p: &ModelParams,
    f: &Feasible,
    z: &[f64; 3],
) -> Option<([f64; 2], Matrix2x3<f64>)> {
    let c = f.to_command(z);
    let t = p.first_release_time(c.alpha, c.beta, c.theta_s)?;
    let u = SVector::from([c.alpha, c.beta, c.theta_s, t]);
    let (vals, jac) = jacobian(
        |v: SVector<DualSVec64<4>, 4>| {
            let uu = [v[0], v[1], v[2], v[3]];
            let a = apex(p, &uu);
            let h = throwing_condition(p, &uu);
            SVector::<DualSVec64<4>, 3>::from([a[0], a[1], h])
        },
        &u,
    );
    let dh_dt = jac[(2, 3)];
    if !(dh_dt.is_finite() && dh_dt.abs() > 1e-12) {
        return None;
    }
    let s = f.scale();
    let mut j = Matrix2x3::zeros();
    for r in 0..2 {
        for col in 0..3 {
            let dt = -jac[(2, col)] / dh_dt;
            j[(r, col)] = (jac[(r, col)] + jac[(r, 3)] * dt) * s[col];
        }
    }
    let a = [vals[0], vals[1]];
    (a[0].is_finite() && a[1].is_finite() && j.iter().all(|v| v.is_finite())).then_some((a, j))
}

/// The minimum-norm Newton step Δz with J Δz = e that keeps z + Δz in F (active set over
/// one row of F at a time; else the projection of the unconstrained step), limited to
/// ‖Δz‖ ≤ `max_step`. `z` must be in F.
pub fn constrained_newton_step(
    j: &Matrix2x3<f64>,
    e: [f64; 2],
    z: &[f64; 3],
    f: &Feasible,
    max_step: f64,
) -> [f64; 3] {
    let ev = Vector2::new(e[0], e[1]);
    let jjt = j * j.transpose();
    let zv = Vector3::from(*z);
    let mut best: Option<Vector3<f64>> = None;
    if let Some(inv) = jjt.try_inverse() {
        let d0 = j.transpose() * inv * ev;
        if f.contains(&(zv + d0).into(), 1e-12) {
            best = Some(d0);
        } else {
            for (a, b) in f.rows() {
                let mut m = Matrix3::zeros();
                for c in 0..3 {
                    m[(0, c)] = j[(0, c)];
                    m[(1, c)] = j[(1, c)];
                    m[(2, c)] = a[c];
                }
                let rhs = Vector3::new(e[0], e[1], b - (a[0] * z[0] + a[1] * z[1] + a[2] * z[2]));
                if let Some(d) = m.lu().solve(&rhs)
                    && f.contains(&(zv + d).into(), 1e-9)
                    && best.is_none_or(|bd| d.norm() < bd.norm())
                {
                    best = Some(d);
                }
            }
            if best.is_none() {
                let p = f.project(&(zv + d0).into());
                best = Some(Vector3::from(p) - zv);
            }
        }
    }
    let mut d = best.unwrap_or_else(Vector3::zeros);
    if !d.iter().all(|v| v.is_finite()) {
        d = Vector3::zeros();
    }
    let n = d.norm();
    if n > max_step {
        d *= max_step / n;
    }
    d.into()
}
