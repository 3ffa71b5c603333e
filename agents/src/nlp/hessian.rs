//! The QP Hessian of one SQP iteration ([`qp_hessian`]), its positive-definite
//! modification and damped BFGS.

use super::{HessianMode, NlpProblem, SqpSettings};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Makes the symmetric matrix `h` positive definite in place: its eigenvalues λ are
/// replaced by `max(|λ|, δ)` with `δ = max(min_abs, min_rel · max|λ|)` (the "absolute
/// value" modification, which keeps the curvature magnitude of indefinite directions).
/// Returns `false` when `h` is not finite or the eigen-decomposition fails.
pub(crate) fn make_positive_definite(h: &mut DMatrix<f64>, min_abs: f64, min_rel: f64) -> bool {
    if !h.as_slice().iter().all(|v| v.is_finite()) {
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
    if clearly_above_floor(h, min_abs, min_rel) {
        return true;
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
    h.as_slice().iter().all(|v| v.is_finite())
}

/// Whether the symmetric matrix `h` has all eigenvalues ≥ `max(min_abs, min_rel ·
/// max|λ|)` (the floor of [`make_positive_definite`]).
pub(crate) fn is_positive_definite(h: &DMatrix<f64>, min_abs: f64, min_rel: f64) -> bool {
    if !h.as_slice().iter().all(|v| v.is_finite()) {
        return false;
    }
    if clearly_above_floor(h, min_abs, min_rel) {
        return true;
    }
    let Some(eig) = SymmetricEigen::try_new(h.clone(), f64::EPSILON, 1000) else {
        return false;
    };
    let max_abs = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let delta = min_abs.max(min_rel * max_abs);
    eig.eigenvalues.iter().all(|&v| v >= delta)
}

/// Largest `n` of the allocation-free Cholesky test of [`clearly_above_floor`].
const STACK_N: usize = 8;

/// A cheap sufficient test that every eigenvalue of the symmetric, finite `h` is above
/// the floor `δ = max(min_abs, min_rel · max|λ|)` of [`make_positive_definite`] by far more
/// than the eigen-solver's error: `h − δ'I` has a Cholesky factor, with
/// `δ' = 2 max(min_abs, min_rel · tr h) + 1e-10 · tr h` (`tr h ≥ λ_max` once `h` is
/// positive definite; the 1e-10 · tr h margin is ~10⁵ times the rounding of either the
/// factorisation or the eigenvalues). When it holds, the eigen-decomposition would have
/// found every computed eigenvalue above its floor and left `h` unchanged, so skipping it
/// changes nothing but time (an O(n³/6) factorisation on the stack instead of an
/// allocating symmetric eigen-solve, the largest cost of a warm SQP iteration).
fn clearly_above_floor(h: &DMatrix<f64>, min_abs: f64, min_rel: f64) -> bool {
    let n = h.nrows();
    if n == 0 || n > STACK_N || h.ncols() != n {
        return false;
    }
    let tr = h.trace();
    if !(tr.is_finite() && tr > 0.0) {
        return false;
    }
    let shift = 2.0 * min_abs.max(min_rel * tr) + 1e-10 * tr;
    let mut l = [0.0f64; STACK_N * STACK_N];
    for j in 0..n {
        let mut d = h[(j, j)] - shift;
        for k in 0..j {
            d -= l[j * STACK_N + k] * l[j * STACK_N + k];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        l[j * STACK_N + j] = d;
        for i in j + 1..n {
            let mut v = h[(i, j)];
            for k in 0..j {
                v -= l[i * STACK_N + k] * l[j * STACK_N + k];
            }
            l[i * STACK_N + j] = v / d;
        }
    }
    true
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

/// Buffers of [`qp_hessian`] (the Gauss–Newton residual Jacobian and `JᵀJ`), kept by the
/// solver so that an iteration allocates nothing for them.
#[derive(Debug, Default)]
pub(super) struct HessianWork {
    jr: DMatrix<f64>,
    jtj: DMatrix<f64>,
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
    work: &mut HessianWork,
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
            let (jr, jtj) = (&mut work.jr, &mut work.jtj);
            if jr.shape() != (nr, n) {
                *jr = DMatrix::zeros(nr, n);
                *jtj = DMatrix::zeros(n, n);
            } else {
                jr.fill(0.0);
            }
            p.residual_jacobian(x, jr);
            // Same bits as `jr.tr_mul(&jr)`, into the buffer.
            jr.tr_mul_to(jr, jtj);
            // `jtj.diagonal().amax()` without the diagonal's allocation.
            let diag_max = (1..n).fold(jtj[(0, 0)].abs(), |a, i| a.max(jtj[(i, i)].abs()));
            let shift = s.gauss_newton_shift * diag_max.max(1.0);
            h.fill(0.0);
            if s.hessian == HessianMode::GaussNewton && p.has_lagrangian_hessian() {
                p.lagrangian_hessian(x, 0.0, y.as_slice(), z.as_slice(), h);
            }
            *h += &*jtj;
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
    fn cholesky_pretest_agrees_with_the_eigenvalues() {
        // Clearly above the floor: the pre-test holds and the eigenvalues agree.
        let pd = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.1, 0.5, 1.0, 0.2, 0.1, 0.2, 0.3]);
        assert!(clearly_above_floor(&pd, 1e-6, 1e-10));
        assert!(is_positive_definite(&pd, 1e-6, 1e-10));
        // Near or below the floor, or indefinite: the pre-test declines, the eigenvalue
        // test decides.
        for (h, pd_expected) in [
            (
                DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.5e-6]),
                true,
            ),
            (
                DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.5e-6]),
                false,
            ),
            (DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]), false),
            (
                DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]),
                false,
            ),
        ] {
            assert!(!clearly_above_floor(&h, 1e-6, 1e-10), "{h}");
            assert_eq!(is_positive_definite(&h, 1e-6, 1e-10), pd_expected, "{h}");
        }
        // Random symmetric matrices: whenever the pre-test holds, the eigenvalues clear
        // the floor of the eigen test.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut held = 0;
        for case in 0..2000 {
            let n = 1 + case % 6;
            let a = DMatrix::from_fn(n, n, |_, _| next());
            let shift = 10f64.powf(-8.0 + 8.0 * next().abs());
            let h = a.tr_mul(&a) + DMatrix::identity(n, n) * (shift - 0.05);
            if clearly_above_floor(&h, 1e-6, 1e-10) {
                held += 1;
                let eig = SymmetricEigen::new(h.clone()).eigenvalues;
                let max_abs = eig.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let floor = 1e-6f64.max(1e-10 * max_abs);
                assert!(eig.iter().all(|&v| v >= floor), "{h} {eig}");
                let mut m = h.clone();
                assert!(make_positive_definite(&mut m, 1e-6, 1e-10));
                assert_eq!(m, h);
            }
        }
        assert!(held > 200, "pre-test held on {held} of 2000");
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
