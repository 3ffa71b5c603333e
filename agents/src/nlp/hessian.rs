//! The QP Hessian of one SQP iteration ([`qp_hessian`]), its positive-definite
//! modification and damped BFGS.

use super::{HessianMode, NlpProblem, SqpSettings};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Makes the symmetric matrix `h` positive definite in place: its eigenvalues λ are
/// replaced by `max(|λ|, δ)` with `δ = max(min_abs, min_rel · max|λ|)` (the "absolute
/// value" modification, which keeps the curvature magnitude of indefinite directions).
/// Returns `false` when `h` is not finite or the eigen-decomposition fails.
pub(crate) fn make_positive_definite(h: &mut DMatrix<f64>, min_abs: f64, min_rel: f64) -> bool {
    if !h.iter().all(|v| v.is_finite()) {
        return false;
    }
    let n = h.nrows();
    for i in 0..n {
        for j in 0..i {
            let v = 0.5 * (h[(i, j)] + h[(j, i)]);
            h[(i, j)] = v;
            h[(j, i)] = v;
        }
    }
    let Some(eig) = SymmetricEigen::try_new(h.clone(), f64::EPSILON, 1000) else {
        return false;
    };
    let max_abs = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let delta = min_abs.max(min_rel * max_abs);
    if eig.eigenvalues.iter().all(|&v| v >= delta) {
        return true;
    }
    let lam = eig.eigenvalues.map(|v| v.abs().max(delta));
    let v = &eig.eigenvectors;
    *h = v * DMatrix::from_diagonal(&lam) * v.transpose();
    h.iter().all(|v| v.is_finite())
}

/// Whether the symmetric matrix `h` has all eigenvalues ≥ `max(min_abs, min_rel ·
/// max|λ|)` (the floor of [`make_positive_definite`]).
pub(crate) fn is_positive_definite(h: &DMatrix<f64>, min_abs: f64, min_rel: f64) -> bool {
    if !h.iter().all(|v| v.is_finite()) {
        return false;
    }
    let Some(eig) = SymmetricEigen::try_new(h.clone(), f64::EPSILON, 1000) else {
        return false;
    };
    let max_abs = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let delta = min_abs.max(min_rel * max_abs);
    eig.eigenvalues.iter().all(|&v| v >= delta)
}

/// Damped BFGS update of `b` with step `s` and gradient change `y` [Powell 1978]:
/// `r = θ y + (1−θ) B s` with θ = 1 if `sᵀy ≥ 0.2 sᵀBs`, else `θ = 0.8 sᵀBs / (sᵀBs − sᵀy)`;
/// then `B ← B − B s sᵀB / sᵀBs + r rᵀ / sᵀr`. Skips the update when it is degenerate.
pub(crate) fn damped_bfgs_update(b: &mut DMatrix<f64>, s: &DVector<f64>, y: &DVector<f64>) {
    let bs = &*b * s;
    let sbs = s.dot(&bs);
    if !(sbs.is_finite() && sbs > 1e-300) {
        return;
    }
    let sy = s.dot(y);
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r = y * theta + &bs * (1.0 - theta);
    let sr = s.dot(&r);
    if !(sr.is_finite() && sr > 1e-300) {
        return;
    }
    let new = &*b - &bs * bs.transpose() / sbs + &r * r.transpose() / sr;
    if new.iter().all(|v| v.is_finite()) {
        *b = new;
    }
}

/// Builds the QP Hessian at `x` for the Hessian mode of `s` (exact, BFGS, Gauss–Newton),
/// made positive definite: by the augmentation `H + ρ J_eqᵀJ_eq` where it suffices, else by
/// [`make_positive_definite`]. Returns ρ (0 without augmentation), `None` when `H` cannot
/// be made positive definite.
#[allow(clippy::too_many_arguments)]
pub(super) fn qp_hessian<P: NlpProblem + ?Sized>(
    s: &SqpSettings,
    p: &P,
    x: &[f64],
    y: &DVector<f64>,
    z: &DVector<f64>,
    bfgs: &DMatrix<f64>,
    jeq: &DMatrix<f64>,
    h: &mut DMatrix<f64>,
) -> Option<f64> {
    let n = x.len();
    match s.hessian {
        HessianMode::Exact => {
            h.fill(0.0);
            p.lagrangian_hessian(x, 1.0, y.as_slice(), z.as_slice(), h);
        }
        HessianMode::Bfgs => h.copy_from(bfgs),
        HessianMode::GaussNewton | HessianMode::GaussNewtonPlain => {
            let nr = p.num_residuals();
            let mut jr = DMatrix::zeros(nr, n);
            p.residual_jacobian(x, &mut jr);
            let jtj = jr.tr_mul(&jr);
            let shift = s.gauss_newton_shift * jtj.diagonal().amax().max(1.0);
            h.fill(0.0);
            if s.hessian == HessianMode::GaussNewton && p.has_lagrangian_hessian() {
                p.lagrangian_hessian(x, 0.0, y.as_slice(), z.as_slice(), h);
            }
            *h += jtj;
            for i in 0..n {
                h[(i, i)] += shift;
            }
        }
    }
    let mut rho = 0.0;
    if s.eq_augmentation
        && jeq.nrows() > 0
        && matches!(s.hessian, HessianMode::Exact | HessianMode::GaussNewton)
        && !is_positive_definite(h, s.min_eigenvalue, s.min_eigenvalue_rel)
    {
        // H + ρ J_eqᵀJ_eq leaves the QP solution on {J_eq d = −c_eq} unchanged (with
        // the gradient shifted by ρ J_eqᵀc_eq) and is positive definite for a large
        // enough ρ whenever the reduced Hessian is (Debreu): prefer it to the
        // eigenvalue modification, which distorts the curvature along h = 0.
        let jtj = jeq.tr_mul(jeq);
        let base = h.amax().max(1.0) / jtj.amax().max(f64::MIN_POSITIVE);
        for k in 0..4 {
            let r = base * 10f64.powi(2 * k);
            let trial = &*h + &jtj * r;
            if is_positive_definite(&trial, s.min_eigenvalue, s.min_eigenvalue_rel) {
                *h = trial;
                rho = r;
                break;
            }
        }
    }
    make_positive_definite(h, s.min_eigenvalue, s.min_eigenvalue_rel).then_some(rho)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pd_modification() {
        let mut h = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]); // eig 3, −1
        assert!(make_positive_definite(&mut h, 1e-8, 1e-10));
        let e = SymmetricEigen::new(h.clone()).eigenvalues;
        let mut e: Vec<f64> = e.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        assert!((e[0] - 1.0).abs() < 1e-12 && (e[1] - 3.0).abs() < 1e-12);
        let mut bad = DMatrix::from_element(2, 2, f64::NAN);
        assert!(!make_positive_definite(&mut bad, 1e-8, 1e-10));
        let mut pd = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        let orig = pd.clone();
        assert!(make_positive_definite(&mut pd, 1e-8, 1e-10));
        assert_eq!(pd, orig);
    }

    #[test]
    fn bfgs_stays_pd_and_satisfies_secant() {
        let mut b = DMatrix::identity(2, 2);
        let s = DVector::from_vec(vec![1.0, 0.0]);
        let y = DVector::from_vec(vec![2.0, 0.5]);
        damped_bfgs_update(&mut b, &s, &y);
        assert!(((&b * &s) - &y).norm() < 1e-12);
        // Negative curvature gets damped, B stays PD.
        let y = DVector::from_vec(vec![-1.0, 0.0]);
        damped_bfgs_update(&mut b, &s, &y);
        assert!(b.clone().cholesky().is_some());
    }
}
