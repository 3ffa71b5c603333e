//! The least-squares apex fit (SPEC §6) [paper, Sec. III step 6]: the running sums of the
//! normal equations (frame by frame, or a run of frames in closed form), the quadratic fits
//! of x(t) and y(t), the apex time t* = −b1/(2 b2), and the robust re-weighted fit. See the
//! parent module's doc for why the noise can be drawn on these sums.

use nalgebra::{Cholesky, Matrix3, U3, Vector3};

use super::CameraFrames;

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
    /// fit, the mean frame time for the robust fit (conditioning only; the fitted
    /// curves do not depend on it).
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

/// The robust fit (module doc of the parent): iteratively re-weighted least squares with
/// Tukey's biweight on the 2-d residual, the scale from the median absolute residual,
/// until no weight moves by more than 1e-9 (at most 20 re-weightings).
///
/// Written for speed, with the same answer as the textbook loop (a test compares the
/// apex with a plain reference implementation to 1e-9 m; they agree to about 1e-15 m):
///
/// * the time is centred once, on the mean frame time, and τ, τ² are kept per frame
///   (the fitted curves do not depend on the centre);
/// * the weight is a function of the squared residual, (1 − r²/c²)², so one pass computes
///   r² and a second computes the new weights, their change and the normal equations'
///   sums together;
/// * the median of r² (√ of it is the median of r) is selected among the few residuals
///   within ±10 % of the last median (counted in the first pass); only when the median has
///   left that band (the first re-weightings) is the whole set partially sorted. A
///   non-negative f64 sorts like its bit pattern, so the selection compares integers;
/// * the iteration's linear convergence is sped up by Anderson mixing of depth one on the
///   six fitted coefficients (time scaled to the frames' spread); a mixed step that
///   does not shrink the fixed-point residual falls back to the plain step. This roughly
///   halves the number of re-weightings.
pub(super) fn robust_fit(f: &mut CameraFrames) -> Result<ParabolaFit, FitFailure> {
    let n = f.len();
    if n == 0 {
        return Err(FitFailure::BadFit);
    }
    let t_ref = f.time.iter().sum::<f64>() / n as f64;
    f.tau.clear();
    f.tau2.clear();
    for &t in &f.time {
        let tau = t - t_ref;
        f.tau.push(tau);
        f.tau2.push(tau * tau);
    }
    f.weight.clear();
    f.weight.resize(n, 1.0);
    f.residual.clear();
    f.residual.resize(n, 0.0);
    f.scratch.clear();
    f.scratch.resize(n, 0);
    let mut sums = FitSums::new(t_ref);
    for i in 0..n {
        sums.add_centred(f.tau[i], f.tau2[i], f.x[i], f.y[i], 1.0);
    }
    let mut fit = sums.solve(&sums.cholesky()?)?;
    // Coefficients in the scaled time τ/s, for the mixing's inner products.
    let spread = (sums.moments[2] / sums.moments[0]).sqrt().max(1e-12);
    let scaled = |fit: &ParabolaFit| -> [f64; 6] {
        let (s, s2) = (spread, spread * spread);
        [
            fit.x[0],
            fit.x[1] * s,
            fit.x[2] * s2,
            fit.y[0],
            fit.y[1] * s,
            fit.y[2] * s2,
        ]
    };
    let mid = n / 2;
    let mut last_median: Option<f64> = None;
    // The last plain map's input and output (for the mixing), scaled.
    let mut previous: Option<([f64; 6], [f64; 6])> = None;
    for _ in 0..20 {
        let median_r2 = median_squared_residual(f, &fit, mid, last_median);
        last_median = Some(median_r2);
        // For a 2-d Gaussian residual norm (Rayleigh), median = σ √(2 ln 2) ≈ 1.1774 σ.
        let sigma = (median_r2.sqrt() / 1.1774).max(1e-9);
        let c = 4.685 * sigma;
        let inverse_c2 = 1.0 / (c * c);
        let mut next = FitSums::new(t_ref);
        let mut change: f64 = 0.0;
        let frames = f.tau.iter().zip(&f.tau2).zip(f.x.iter().zip(&f.y));
        for ((w, &r2), ((&tau, &tau2), (&x, &y))) in
            f.weight.iter_mut().zip(&f.residual).zip(frames)
        {
            let q = (1.0 - r2 * inverse_c2).max(0.0);
            let new = q * q;
            change = change.max((new - *w).abs());
            *w = new;
            next.add_centred(tau, tau2, x, y, new);
        }
        if change <= 1e-9 {
            break;
        }
        let mapped = next.solve(&next.cholesky()?)?;
        // Anderson mixing of depth one: g(β) the plain step, r = g(β) − β.
        let (b, g) = (scaled(&fit), scaled(&mapped));
        let r: [f64; 6] = std::array::from_fn(|k| g[k] - b[k]);
        let mut chosen = mapped;
        if let Some((b_old, g_old)) = previous {
            let r_old: [f64; 6] = std::array::from_fn(|k| g_old[k] - b_old[k]);
            let dr: [f64; 6] = std::array::from_fn(|k| r[k] - r_old[k]);
            let dd: f64 = dr.iter().map(|d| d * d).sum();
            let rr: f64 = r.iter().map(|d| d * d).sum();
            let rr_old: f64 = r_old.iter().map(|d| d * d).sum();
            if dd > 0.0 && rr < rr_old {
                let gamma = dr.iter().zip(&r).map(|(d, r)| d * r).sum::<f64>() / dd;
                if gamma.is_finite() && gamma.abs() < 10.0 {
                    let mixed: [f64; 6] = std::array::from_fn(|k| g[k] - gamma * (g[k] - g_old[k]));
                    let (s, s2) = (spread, spread * spread);
                    chosen = ParabolaFit {
                        time_offset: t_ref,
                        x: [mixed[0], mixed[1] / s, mixed[2] / s2],
                        y: [mixed[3], mixed[4] / s, mixed[5] / s2],
                    };
                }
            }
        }
        previous = Some((b, g));
        fit = chosen;
    }
    Ok(fit)
}

/// Fills `f.residual` with the squared residuals r² about `fit` and returns their
/// `mid`-th smallest, selected within ±10 % of `guess` when it is still there.
fn median_squared_residual(
    f: &mut CameraFrames,
    fit: &ParabolaFit,
    mid: usize,
    guess: Option<f64>,
) -> f64 {
    let n = f.residual.len();
    let (x, y) = (fit.x, fit.y);
    let (lo, hi) = match guess {
        Some(g) => (g * (1.0 / 1.1), g * 1.1),
        None => (f64::INFINITY, f64::NEG_INFINITY),
    };
    let (mut below, mut band) = (0usize, 0usize);
    let scratch = &mut f.scratch[..n];
    let frames = f.tau.iter().zip(&f.tau2).zip(f.x.iter().zip(&f.y));
    for (r, ((&tau, &tau2), (&fx, &fy))) in f.residual.iter_mut().zip(frames) {
        let dx = fx - (x[0] + x[1] * tau + x[2] * tau2);
        let dy = fy - (y[0] + y[1] * tau + y[2] * tau2);
        let r2 = dx * dx + dy * dy;
        *r = r2;
        // Branch-free compaction of the residuals in the band [lo, hi] (`band` < n
        // until the last frame is written).
        scratch[band.min(n - 1)] = r2.to_bits();
        band += usize::from(r2 >= lo && r2 <= hi);
        below += usize::from(r2 < lo);
    }
    if below <= mid && mid < below + band {
        let (_, m, _) = f.scratch[..band].select_nth_unstable(mid - below);
        return f64::from_bits(*m);
    }
    for (s, r) in f.scratch.iter_mut().zip(&f.residual) {
        *s = r.to_bits();
    }
    let (_, m, _) = f.scratch.select_nth_unstable(mid);
    f64::from_bits(*m)
}
