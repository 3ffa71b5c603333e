//! The robust apex fit (SPEC §6) [paper, Sec. III step 6, with outliers]: the quadratic fits
//! of x(t) and y(t) with Tukey's biweight on the 2-d residual rᵢ = (xᵢ, yᵢ) − fit(tᵢ) and a
//! preliminary scale: σ = median |rᵢ| / √(2 ln 2) at the plain least-squares fit, c = 4.685 σ,
//! weights wᵢ = (1 − |rᵢ|²/c²)₊². The estimate is the regression M-estimate with that scale
//! held fixed (as M-estimators of regression with a preliminary scale do; Maronna, Martin and
//! Yohai, *Robust Statistics*, 2006): the coefficients β whose weighted residuals are
//! orthogonal to the basis, g(β) = Σ wᵢ rᵢ ⊗ (1, τᵢ, τᵢ²) = 0.
//!
//! Before issue #10's speed work the scale was re-estimated at every iterate (the median at
//! β itself). Holding it fixed changes the measured apex by micrometres (the noise is 3 mm
//! per frame), makes g smooth in β, and saves the median's re-selection and the scale's
//! rank-one term in every Newton step: about 3 µs of a 19 µs `noisy-camera` throw.
//!
//! ## What makes it fast
//!
//! IRLS converges linearly: with Anderson mixing it still took about 11 re-weightings of
//! two passes over the ~300 frames, 23 µs of a 33 µs `noisy-camera` throw. Here g(β) = 0
//! is solved by Newton's method instead, in two or three passes of which one is a full one:
//!
//! * **Start without the outliers.** The plain least-squares fit from one pass of sums;
//!   one pass gives its residuals and the scale, and the frames that already get weight 0
//!   there (the 5 cm outliers) are subtracted from those sums. The fit of the rest is typically 4·10⁻⁵ m from the answer.
//! * **One Newton step with the exact Jacobian.** dg/dβ = −H, where
//!   H = Σ (wᵢ I + 2 w′ᵢ rᵢ rᵢᵀ) ⊗ aᵢaᵢᵀ (w′ = dw/d|r|², aᵢ = (1, τᵢ, τᵢ²)) is a 6×6 matrix
//!   of 15 distinct moment sums.
//! * **Chord steps after it.** While the steps stay below [`CHORD_BELOW`] the factored
//!   Jacobian of that pass is kept, and each later pass sums g only (6 sums instead of 21);
//!   the error then shrinks about a hundredfold per pass.
//! * **Two frames per instruction.** The passes run on [`wide::f64x2`] lanes
//!   ([`passes`]), and the 6×6 factorisation is written out ([`newton`]).
//!
//! The iteration stops when the error left after a step is below [`STEP_TOLERANCE`]
//! (10⁻⁹ m; coefficients in the time scaled to the frames' spread): the step itself, or,
//! from the second step on, the step times ρ/(1 − ρ) with ρ the ratio of the last two steps
//! (the error a linearly converging iteration has left), or after [`MAX_PASSES`] passes.
//! Over `noisy-camera` throws the measured apex meets a plain fixed-scale re-weighting
//! converged far past that (`env/tests/robust_fit.rs`) to 4·10⁻⁹ m (asserted below
//! 10⁻⁸ m), in 2.05 passes on average. The result depends only on the frames:
//! the median's first guess comes from the last fit, but the selection is exact.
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

use median::{Candidates, median};
use newton::{factor, newton_step};
use passes::{gradient_pass, largest, newton_pass, plain_sums, squared_residuals};

/// Tukey's tuning constant (95 % efficiency for Gaussian residuals).
const TUKEY_C: f64 = 4.685;
/// Median of the norm of a 2-d standard Gaussian (Rayleigh): √(2 ln 2).
const RAYLEIGH_MEDIAN: f64 = 1.1774;
/// Smallest scale σ, m (exact frames).
const MIN_SIGMA: f64 = 1e-9;
/// Most passes over the frames.
pub(super) const MAX_PASSES: usize = 20;
/// The iteration stops when the error left is below this (scaled coefficients), m.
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
    /// |rᵢ|² at the plain fit.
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

/// 1/c² for the median |r|² (σ at least [`MIN_SIGMA`]).
fn inverse_c2(median: f64) -> f64 {
    let c = TUKEY_C * (median.sqrt() / RAYLEIGH_MEDIAN).max(MIN_SIGMA);
    1.0 / (c * c)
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

/// The robust fit of the frames (`time`, `x`, `y`).
pub(super) fn robust_fit(
    time: &[f64],
    x: &[f64],
    y: &[f64],
    scratch: &mut RobustScratch,
) -> Result<ParabolaFit, FitFailure> {
    let n = time.len().min(x.len()).min(y.len());
    if n == 0 {
        return Err(FitFailure::BadFit);
    }
    // The frames in the time centred on the first and last.
    let t_c = 0.5 * (time[0] + time[n - 1]);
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
    // The plain least-squares start.
    let sums = plain_sums(&fr);
    let ls = sums.solve(&sums.cholesky()?)?;
    let mut beta = [ls.x, ls.y];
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

    // Residuals and scale of the plain fit (the scale is fixed from here on); the fit
    // without the frames it already rejects.
    squared_residuals(&fr, &beta, &mut s.residual2);
    let (lo, hi) = guess_band(s.last_median);
    let m_plain = median(&s.residual2, lo, hi, &mut s.candidates);
    if m_plain.is_finite() {
        s.last_median = m_plain;
    }
    let k = inverse_c2(m_plain);
    let mut kept = sums;
    let mut rejected = 0;
    for i in 0..n {
        if s.residual2[i] * k >= 1.0 {
            kept.add_centred(fr.tau[i], fr.tau2[i], x[i], y[i], -1.0);
            rejected += 1;
        }
    }
    if rejected > 0
        && let Ok(fit) = kept.cholesky().and_then(|c| kept.solve(&c))
    {
        beta = [fit.x, fit.y];
    }

    // Newton passes: a full one, then chord passes with its factored Jacobian while the
    // steps stay small.
    let mut factored = None;
    let mut last = f64::INFINITY;
    let mut irls_only = false;
    for pass in 0..MAX_PASSES {
        let full = !irls_only && (pass == 0 || last > CHORD_BELOW);
        let g = if full {
            let (g, jac) = newton_pass(&fr, &beta, k, &mut s.hessian_weight);
            factored = factor(&jac);
            g
        } else {
            gradient_pass(&fr, &beta, k)
        };
        let newton = match (&factored, irls_only) {
            // A Newton step that grows is not converging: IRLS steps from here on.
            (Some(h), false) => {
                newton_step(h, &g).filter(|st| pass < 2 || scaled_size(st) <= 2.0 * last)
            }
            _ => None,
        };
        let step = match newton {
            Some(step) => step,
            None => {
                irls_only = true;
                irls_step(&fr, &beta, k)?
            }
        };
        for (b, st) in beta.iter_mut().zip(&step) {
            for (b, st) in b.iter_mut().zip(st) {
                *b += st;
            }
        }
        let size = scaled_size(&step);
        // The error left: the step, or what a linear contraction at the ratio of the last
        // two steps still has to go (only once there are two steps; never more than the
        // step).
        let ratio = size / last;
        let left = if pass > 0 && ratio < 0.5 {
            size * ratio / (1.0 - ratio)
        } else {
            size
        };
        last = size;
        if left < STEP_TOLERANCE {
            break;
        }
    }
    Ok(ParabolaFit {
        time_offset: t_c,
        x: beta[0],
        y: beta[1],
    })
}
