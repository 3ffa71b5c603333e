//! The robust apex fit (SPEC §6) [paper, Sec. III step 6, with outliers]: the quadratic fits
//! of x(t) and y(t) with Tukey's biweight on the 2-d residual rᵢ = (xᵢ, yᵢ) − fit(tᵢ), the
//! scale from the median of |rᵢ| (σ = median/√(2 ln 2), c = 4.685 σ) and the weights
//! wᵢ = (1 − |rᵢ|²/c²)₊². The estimate is the fixed point of iteratively re-weighted least
//! squares (IRLS): the coefficients β whose weighted residuals are orthogonal to the basis,
//! g(β) = Σ wᵢ rᵢ ⊗ (1, τᵢ, τᵢ²) = 0, with the weights and the scale taken at β itself.
//!
//! ## What makes it fast
//!
//! IRLS converges linearly: with Anderson mixing it still took about 11 re-weightings of
//! two passes over the ~300 frames, 23 µs of a 33 µs `noisy-camera` throw. Here g(β) = 0
//! is solved by Newton's method instead, in about five passes of which one is a full one:
//!
//! * **Start without the outliers.** The plain least-squares fit comes free from the sums
//!   [`super::CameraFrames::push`] keeps; one pass gives its residuals and scale, and the
//!   frames that already get weight 0 there (the 5 cm outliers) are subtracted from those
//!   sums. The fit of the rest is typically 4·10⁻⁵ m from the answer.
//! * **One Newton step with the exact Jacobian.** dg/dβ = −H + p mᵀ, where
//!   H = Σ (wᵢ I + 2 w′ᵢ rᵢ rᵢᵀ) ⊗ aᵢaᵢᵀ (w′ = dw/d|r|², aᵢ = (1, τᵢ, τᵢ²)) is a 6×6 matrix
//!   of 15 distinct moment sums, and p = ∂g/∂(1/c²), m = ∂(1/c²)/∂β (the scale's dependence
//!   on β, through the median frame) make a rank-one term, solved by Sherman–Morrison.
//!   Without it the iteration stays linear at about 0.1 per step; with it one step takes
//!   the error from 4·10⁻⁵ to about 10⁻⁶ m.
//! * **Chord steps after it.** While the steps stay below [`CHORD_BELOW`] the factored
//!   Jacobian of that pass is kept, and each later pass sums g only (6 sums instead of 27);
//!   the error then shrinks about a hundredfold per pass.
//! * **The median without re-selecting.** After a step δ every |rᵢ| moves by at most
//!   D = maxᵢ |aᵢ·δ|, and so does the median: only frames whose |r| was within 2.5 D of
//!   it can hold it next. Their residuals are recomputed and the median selected among
//!   them, exactly (a handful of frames once the steps are small, taken from the previous
//!   band when it must contain them); a wider search happens only when that band misses.
//! * **Two frames per instruction.** The passes run on [`wide::f64x2`] lanes
//!   ([`passes`]), and the 6×6 factorisation is written out ([`newton`]).
//!
//! The iteration stops after a step that moves the fitted curves by less than
//! [`STEP_TOLERANCE`] (10⁻⁹ m; coefficients in the time scaled to the frames' spread), or
//! after [`MAX_PASSES`] passes. It converges to the same fixed point as the former IRLS
//! (stopped when no weight moved by more than 10⁻⁹), not to the same bits: over 10,000
//! `noisy-camera` throws the measured apexes differ from it by at most 1.8·10⁻¹⁰ m, and
//! from the plain reference re-weighting of `env/tests/robust_fit.rs` by at most
//! 6.4·10⁻¹¹ m (asserted below 10⁻⁹ m). The result depends only on the frames: the
//! median's first guess comes from the last fit, but the selection is exact and ties go
//! to the lowest frame index.
//!
//! If H is not positive definite (Tukey's loss is not convex), or a Newton step grows, the
//! steps are IRLS steps from then on, and a singular IRLS system gives `BadFit`, as
//! before.

use nalgebra::Vector3;

use super::fit::{FitFailure, FitSums, ParabolaFit};

mod median;
mod newton;
mod passes;
#[cfg(test)]
mod tests;

use median::{Candidates, median, median_after_step};
use newton::{factor, newton_step};
use passes::{Jacobian, gradient_pass, largest, newton_pass, squared_residuals};

/// Tukey's tuning constant (95 % efficiency for Gaussian residuals).
const TUKEY_C: f64 = 4.685;
/// Median of the norm of a 2-d standard Gaussian (Rayleigh): √(2 ln 2).
const RAYLEIGH_MEDIAN: f64 = 1.1774;
/// Smallest scale σ, m (exact frames).
const MIN_SIGMA: f64 = 1e-9;
/// Most passes over the frames.
pub(super) const MAX_PASSES: usize = 20;
/// The iteration stops after a step smaller than this (scaled coefficients), m.
pub(super) const STEP_TOLERANCE: f64 = 1e-9;
/// After a step smaller than this (scaled coefficients, m) the Jacobian is kept.
pub(super) const CHORD_BELOW: f64 = 1e-2;
/// Half-width of the band around a guessed median, relative, for the first selections.
const GUESS_BAND: f64 = 0.12;

/// The fitted coefficients, per axis (x, y) and power of τ.
pub(super) type Coefficients = [[f64; 3]; 2];

/// Scratch of the robust fit, sized once for the most frames (no allocation per throw).
#[derive(Debug, Default)]
pub(super) struct RobustScratch {
    /// τᵢ = tᵢ − t_c and τᵢ².
    tau: Vec<f64>,
    tau2: Vec<f64>,
    /// |rᵢ|² at the last pass's fit.
    residual2: Vec<f64>,
    /// Per-frame Hessian weights (xx, yy, xy) of the last full pass, one after the other.
    hessian_weight: Vec<f64>,
    /// The median's candidates.
    candidates: Candidates,
    /// The last fit's median |r|², a first guess for the next (speed only: the selection
    /// is exact whatever the guess).
    last_median: f64,
}

impl RobustScratch {
    pub(super) fn with_capacity(capacity: usize) -> Self {
        RobustScratch {
            tau: Vec::with_capacity(capacity),
            tau2: Vec::with_capacity(capacity),
            residual2: Vec::with_capacity(capacity),
            hessian_weight: Vec::with_capacity(3 * capacity),
            candidates: Candidates::with_capacity(capacity),
            last_median: 0.0,
        }
    }

    /// A copy with the same capacity (the contents are scratch).
    pub(super) fn clone_with_capacity(&self, capacity: usize) -> Self {
        let mut c = RobustScratch::with_capacity(capacity);
        c.last_median = self.last_median;
        c
    }
}

/// The frames in the centred time.
pub(super) struct Frames<'a> {
    pub(super) tau: &'a [f64],
    pub(super) tau2: &'a [f64],
    pub(super) x: &'a [f64],
    pub(super) y: &'a [f64],
}

impl Frames<'_> {
    #[inline(always)]
    pub(super) fn residual(&self, beta: &Coefficients, i: usize) -> (f64, f64) {
        residual(beta, self.tau[i], self.tau2[i], self.x[i], self.y[i])
    }
}

#[inline(always)]
fn residual(beta: &Coefficients, tau: f64, tau2: f64, x: f64, y: f64) -> (f64, f64) {
    (
        x - (beta[0][0] + beta[0][1] * tau + beta[0][2] * tau2),
        y - (beta[1][0] + beta[1][1] * tau + beta[1][2] * tau2),
    )
}

/// 1/c² for the median |r|², and whether it depends on the median (σ above its floor).
fn inverse_c2(median: f64) -> (f64, bool) {
    let raw = median.sqrt() / RAYLEIGH_MEDIAN;
    let c = TUKEY_C * raw.max(MIN_SIGMA);
    (1.0 / (c * c), raw >= MIN_SIGMA)
}

/// The Tukey factor q = (1 − |r|²/c²)₊ (the weight is q²).
#[inline(always)]
fn tukey(r2: f64, k: f64) -> f64 {
    (1.0 - r2 * k).max(0.0)
}

/// The IRLS step at `beta` with the scale `k` (a pass of its own; the fallback when the
/// Newton system is not positive definite): β + δ minimises Σ wᵢ |zᵢ − aᵢ(β + δ)|².
fn irls_step(fr: &Frames, beta: &Coefficients, k: f64) -> Result<Coefficients, FitFailure> {
    let mut sums = FitSums::new(0.0);
    let mut g = [[0.0; 3]; 2];
    for i in 0..fr.tau.len() {
        let (dx, dy) = fr.residual(beta, i);
        let q = tukey(dx * dx + dy * dy, k);
        sums.add_centred(fr.tau[i], fr.tau2[i], dx, dy, q * q);
    }
    let chol = sums.cholesky()?;
    for (axis, g) in g.iter_mut().enumerate() {
        let d = chol.solve(&Vector3::from(sums.axis(axis)));
        *g = [d[0], d[1], d[2]];
    }
    Ok(g)
}

/// The largest change of the fitted position over the frames for a coefficient change
/// `step`, a bound: |δ₀| + |δ₁| τ_max + |δ₂| τ_max², combined over the two axes.
fn displacement_bound(step: &Coefficients, tau_max: f64) -> f64 {
    let axis = |d: &[f64; 3]| d[0].abs() + tau_max * (d[1].abs() + tau_max * d[2].abs());
    let (x, y) = (axis(&step[0]), axis(&step[1]));
    (x * x + y * y).sqrt()
}

/// ∂k/∂β through the median frame `j` (|r_j|² = `m`): k ∝ 1/|r_j|² and
/// ∂|r_j|²/∂β = −2 (dx_j a_j, dy_j a_j), so ∂k/∂β = (2k/m) (dx_j a_j, dy_j a_j).
fn scale_gradient(fr: &Frames, beta: &Coefficients, j: usize, m: f64, k: f64) -> [f64; 6] {
    let (dx, dy) = fr.residual(beta, j);
    let f = 2.0 * k / m;
    let a = [1.0, fr.tau[j], fr.tau2[j]];
    [
        f * dx * a[0],
        f * dx * a[1],
        f * dx * a[2],
        f * dy * a[0],
        f * dy * a[1],
        f * dy * a[2],
    ]
}

/// The robust fit of the frames (`time`, `x`, `y`); `sums` are their plain least-squares
/// sums (frame by frame), in the time origin `sums.reference_time`.
pub(super) fn robust_fit(
    time: &[f64],
    x: &[f64],
    y: &[f64],
    sums: &FitSums,
    scratch: &mut RobustScratch,
) -> Result<ParabolaFit, FitFailure> {
    let n = time.len().min(x.len()).min(y.len());
    if n == 0 {
        return Err(FitFailure::BadFit);
    }
    // The plain least-squares start, shifted to the centre of the frames' times.
    let ls = sums.solve(&sums.cholesky()?)?;
    let t_c = 0.5 * (time[0] + time[n - 1]);
    let shift = |c: [f64; 3], d: f64| [c[0] + d * (c[1] + d * c[2]), c[1] + 2.0 * d * c[2], c[2]];
    let offset = t_c - sums.reference_time;
    let mut beta = [shift(ls.x, offset), shift(ls.y, offset)];

    let s = scratch;
    s.tau.clear();
    s.tau.extend(time[..n].iter().map(|t| t - t_c));
    s.tau2.clear();
    s.tau2.extend(s.tau.iter().map(|t| t * t));
    let tau_max = largest(&s.tau2).sqrt();
    // (Their contents are written before they are read.)
    s.residual2.resize(n, 0.0);
    s.hessian_weight.resize(3 * n, 0.0);
    let fr = Frames {
        tau: &s.tau,
        tau2: &s.tau2,
        x: &x[..n],
        y: &y[..n],
    };
    // The time scale of the convergence test: the RMS of evenly spread frames.
    let spread = (tau_max / 3f64.sqrt()).max(1e-12);
    let scaled_size = |step: &Coefficients| {
        step.iter()
            .flat_map(|d| {
                [
                    d[0].abs(),
                    d[1].abs() * spread,
                    d[2].abs() * spread * spread,
                ]
            })
            .fold(0.0, f64::max)
    };
    let guess_band = |m: f64| (m * (1.0 - GUESS_BAND), m * (1.0 + GUESS_BAND));

    // Residuals and scale of the plain fit; the fit without the frames it already rejects.
    squared_residuals(&fr, &beta, &mut s.residual2);
    let (lo, hi) = guess_band(s.last_median);
    let (m_plain, _) = median(&s.residual2, lo, hi, &mut s.candidates);
    let (mut k, _) = inverse_c2(m_plain);
    let mut kept = *sums;
    let mut rejected = 0;
    for i in 0..n {
        if s.residual2[i] * k >= 1.0 {
            kept.add(time[i], x[i], y[i], -1.0);
            rejected += 1;
        }
    }
    if rejected > 0
        && let Ok(fit) = kept.cholesky().and_then(|c| kept.solve(&c))
    {
        beta = [shift(fit.x, offset), shift(fit.y, offset)];
    }

    // Newton passes. The first weighs with the plain fit's scale; its own median then
    // corrects g to first order (p = ∂g/∂k). Later passes know the exact median at their
    // fit beforehand (`known`).
    let mut known: Option<(f64, usize)> = None;
    let mut guess = m_plain;
    let mut jac = Jacobian::default();
    let mut factored = None;
    let mut last = f64::INFINITY;
    let mut irls_only = false;
    for pass in 0..MAX_PASSES {
        let full = !irls_only && (pass == 0 || last > CHORD_BELOW);
        let mut g = if full {
            let (g, j) = newton_pass(&fr, &beta, k, &mut s.residual2, &mut s.hessian_weight);
            jac = j;
            factored = factor(&jac);
            g
        } else {
            gradient_pass(&fr, &beta, k, &mut s.residual2)
        };
        let (m, j) = known.unwrap_or_else(|| {
            let (lo, hi) = guess_band(guess);
            median(&s.residual2, lo, hi, &mut s.candidates)
        });
        let (k_here, scale_live) = inverse_c2(m);
        if k_here != k {
            for (g, p) in g.iter_mut().zip(&jac.scale) {
                for (g, p) in g.iter_mut().zip(p) {
                    *g += p * (k_here - k);
                }
            }
        }
        guess = m;
        let newton = match (&factored, irls_only) {
            (Some(f), false) => {
                let dk = scale_live.then(|| scale_gradient(&fr, &beta, j, m, k_here));
                // A Newton step that grows is not converging: IRLS steps from here on.
                newton_step(f, &g, dk).filter(|st| pass < 2 || scaled_size(st) <= 2.0 * last)
            }
            _ => None,
        };
        let step = match newton {
            Some(step) => step,
            None => {
                irls_only = true;
                irls_step(&fr, &beta, k_here)?
            }
        };
        for (b, st) in beta.iter_mut().zip(&step) {
            for (b, st) in b.iter_mut().zip(st) {
                *b += st;
            }
        }
        last = scaled_size(&step);
        if last < STEP_TOLERANCE {
            break;
        }
        let moved = displacement_bound(&step, tau_max);
        let after = median_after_step(&fr, &beta, &s.residual2, m, moved, &mut s.candidates);
        let (m_next, j_next) = after.unwrap_or_else(|| {
            // The band could not settle it: a pass for the residuals at the new fit.
            squared_residuals(&fr, &beta, &mut s.residual2);
            let (lo, hi) = guess_band(m);
            median(&s.residual2, lo, hi, &mut s.candidates)
        });
        known = Some((m_next, j_next));
        k = inverse_c2(m_next).0;
    }
    if guess.is_finite() {
        s.last_median = guess;
    }
    Ok(ParabolaFit {
        time_offset: t_c,
        x: beta[0],
        y: beta[1],
    })
}
