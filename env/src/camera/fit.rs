//! The least-squares apex fit (SPEC §6) [paper, Sec. III step 6]: the running sums of the
//! normal equations (frame by frame, or a run of frames in closed form), the quadratic fits
//! of x(t) and y(t) and the apex time t* = −b1/(2 b2); the robust fit is in
//! [`super::robust`]. See the parent module's doc for why the noise can be drawn on these
//! sums.

use nalgebra::{Cholesky, Matrix3, U3, Vector3};

/// Running sums of the normal equations of the quadratic fit, in the time τ = t − t_ref:
/// Σw τᵏ (k = 0..4) and Σw (x, y) τᵏ (k = 0..2), the two coordinates side by side so that
/// the compiler can update them as one pair.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct FitSums {
    pub(super) reference_time: f64,
    pub(super) moments: [f64; 5],
    pub(super) xy: [[f64; 2]; 3],
}

impl FitSums {
    pub(super) fn new(reference_time: f64) -> Self {
        FitSums {
            reference_time,
            moments: [0.0; 5],
            xy: [[0.0; 2]; 3],
        }
    }

    #[inline]
    pub(super) fn add(&mut self, t: f64, x: f64, y: f64, w: f64) {
        let tau = t - self.reference_time;
        let tau2 = tau * tau;
        let m = &mut self.moments;
        m[0] += w;
        m[1] += w * tau;
        m[2] += w * tau2;
        m[3] += w * tau2 * tau;
        m[4] += w * tau2 * tau2;
        for (axis, v) in [w * x, w * y].into_iter().enumerate() {
            self.xy[0][axis] += v;
            self.xy[1][axis] += v * tau;
            self.xy[2][axis] += v * tau2;
        }
    }

    /// [`FitSums::add`] with τ = t − t_ref and τ² given.
    #[inline(always)]
    pub(super) fn add_centred(&mut self, tau: f64, tau2: f64, x: f64, y: f64, w: f64) {
        let m = &mut self.moments;
        let wt = w * tau;
        let wt2 = w * tau2;
        m[0] += w;
        m[1] += wt;
        m[2] += wt2;
        m[3] += wt2 * tau;
        m[4] += wt2 * tau2;
        self.xy[0][0] += w * x;
        self.xy[1][0] += wt * x;
        self.xy[2][0] += wt2 * x;
        self.xy[0][1] += w * y;
        self.xy[1][1] += wt * y;
        self.xy[2][1] += wt2 * y;
    }

    /// Adds n unit-weight frames at t₀ + u_j, u_j = j·T (j = 0..n), at the positions
    /// q(u_j) = Σ_m q_m u_jᵐ per axis: with r = t₀ − t_ref, the sums are
    /// Σ_j (r + u_j)ᵏ q(u_j) = Σ_{a,b} C(k, a) r^(k−a) q_b T^(a+b) S_(a+b)(n), where
    /// S_m(n) = Σ_j jᵐ.
    pub(super) fn add_run(&mut self, t0: f64, period: f64, n: usize, q: &[[f64; 2]; 4]) {
        let r = t0 - self.reference_time;
        // Power sums Σ_{j<n} (jT)^m, m = 0..5, from Faulhaber's formulas (exact integers
        // in f64 for the window's few hundred frames).
        let big_n = (n - 1) as f64;
        let n1 = big_n + 1.0;
        let s = [
            n as f64,
            big_n * n1 / 2.0,
            big_n * n1 * (2.0 * big_n + 1.0) / 6.0,
            (big_n * n1 / 2.0).powi(2),
            big_n * n1 * (2.0 * big_n + 1.0) * (3.0 * big_n * big_n + 3.0 * big_n - 1.0) / 30.0,
            big_n * big_n * n1 * n1 * (2.0 * big_n * big_n + 2.0 * big_n - 1.0) / 12.0,
        ];
        let mut power = [0.0; 6];
        let mut tm = 1.0;
        for m in 0..6 {
            power[m] = tm * s[m];
            tm *= period;
        }
        // (r + u)^k as polynomials in u, k = 0..4 (binomial coefficients).
        let r2 = r * r;
        let rk: [[f64; 5]; 5] = [
            [1.0, 0.0, 0.0, 0.0, 0.0],
            [r, 1.0, 0.0, 0.0, 0.0],
            [r2, 2.0 * r, 1.0, 0.0, 0.0],
            [r2 * r, 3.0 * r2, 3.0 * r, 1.0, 0.0],
            [r2 * r2, 4.0 * r2 * r, 6.0 * r2, 4.0 * r, 1.0],
        ];
        for (k, row) in rk.iter().enumerate() {
            self.moments[k] += (0..=k).map(|a| row[a] * power[a]).sum::<f64>();
        }
        for (k, row) in rk.iter().take(3).enumerate() {
            for axis in 0..2 {
                let mut sum = 0.0;
                for (a, &ra) in row.iter().enumerate().take(k + 1) {
                    for (b, qb) in q.iter().enumerate() {
                        sum += ra * qb[axis] * power[a + b];
                    }
                }
                self.xy[k][axis] += sum;
            }
        }
    }

    /// Σ (x, y) τᵏ of one axis (0: x, 1: y).
    pub(super) fn axis(&self, axis: usize) -> [f64; 3] {
        [self.xy[0][axis], self.xy[1][axis], self.xy[2][axis]]
    }

    /// The Cholesky factor of M, or `BadFit` when M is singular or so badly conditioned
    /// (frames bunched in time) that the quadratic is unobservable.
    pub(super) fn cholesky(&self) -> Result<Cholesky<f64, U3>, FitFailure> {
        let s = &self.moments;
        if s[0] <= 0.0 {
            return Err(FitFailure::BadFit);
        }
        let m = Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
        let scale = s[0].max(s[4]);
        let chol = m.cholesky().ok_or(FitFailure::BadFit)?;
        let diag_min = (0..3)
            .map(|i| chol.l_dirty()[(i, i)])
            .fold(f64::INFINITY, f64::min);
        if diag_min.is_nan() || diag_min * diag_min <= 1e-14 * scale {
            return Err(FitFailure::BadFit);
        }
        Ok(chol)
    }

    pub(super) fn solve(&self, chol: &Cholesky<f64, U3>) -> Result<ParabolaFit, FitFailure> {
        let a = chol.solve(&Vector3::from(self.axis(0)));
        let b = chol.solve(&Vector3::from(self.axis(1)));
        let fit = ParabolaFit {
            time_offset: self.reference_time,
            x: [a[0], a[1], a[2]],
            y: [b[0], b[1], b[2]],
        };
        if fit.x.iter().chain(&fit.y).all(|v| v.is_finite()) {
            Ok(fit)
        } else {
            Err(FitFailure::BadFit)
        }
    }
}

/// Why the camera gave no apex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitFailure {
    /// Fewer frames than `min_frames`.
    TooFewFrames,
    /// Singular normal equations or b2 ≥ 0 (no apex).
    BadFit,
}

/// The fitted parabolas, x(t) = a0 + a1 τ + a2 τ², y(t) = b0 + b1 τ + b2 τ² in the centred
/// time τ = t − t̄.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParabolaFit {
    /// Centre t̄ of the time axis, s: the middle of the observation window for the plain
    /// fit, the middle of the kept frames for the robust fit (conditioning only; the
    /// fitted curves do not depend on it).
    pub time_offset: f64,
    /// (a0, a1, a2).
    pub x: [f64; 3],
    /// (b0, b1, b2).
    pub y: [f64; 3],
}

impl ParabolaFit {
    /// Apex time t* = t̄ − b1/(2 b2), s.
    pub fn apex_time(&self) -> f64 {
        self.time_offset - self.y[1] / (2.0 * self.y[2])
    }

    /// The fitted position at time t.
    pub fn position(&self, t: f64) -> [f64; 2] {
        let tau = t - self.time_offset;
        [
            self.x[0] + tau * (self.x[1] + tau * self.x[2]),
            self.y[0] + tau * (self.y[1] + tau * self.y[2]),
        ]
    }

    /// The measured apex (x(t*), y(t*)), m.
    pub fn apex(&self) -> [f64; 2] {
        self.position(self.apex_time())
    }
}

/// `BadFit` unless the fitted y parabola opens downwards with a finite apex time.
pub(super) fn check_apex(fit: ParabolaFit) -> Result<ParabolaFit, FitFailure> {
    if fit.y[2] >= 0.0 || !fit.apex_time().is_finite() {
        return Err(FitFailure::BadFit);
    }
    Ok(fit)
}
