//! The passes over the frames of the robust fit ([`super`]): the squared residuals (for
//! the scale), the sums of the weighted residuals g and, for a Newton step, the Jacobian's
//! sums.
//!
//! Two frames go through [`wide::f64x2`] lanes at a time, each lane with its own running
//! sums (added up at the end in a fixed order), and a last odd frame through the same
//! generic arithmetic in `f64`: the result does not depend on the machine. This halves the
//! instructions per frame against the one-frame loops (`wide` is already in the build,
//! through nalgebra).

use std::ops::{Add, AddAssign, Mul, Sub};

use wide::f64x2;

use super::super::fit::FitSums;
use super::{Coefficients, Frames};

/// The sums of one full (Newton) pass.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Jacobian {
    /// Σ cᵢ τᵢᵐ (m = 0..4) for the Hessian weights c = w + 2w′dx², w + 2w′dy², 2w′dx dy.
    pub(super) moments: [[f64; 5]; 3],
}

/// The arithmetic of the passes, for two frames at a time ([`wide::f64x2`]) and for a last
/// odd frame (`f64`): the same operations in the same order, so the frames' terms do not
/// depend on their position.
trait Lane: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + AddAssign {
    fn splat(v: f64) -> Self;
    /// max(self, 0) (0 for NaN).
    fn positive_part(self) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn positive_part(self) -> Self {
        self.max(0.0)
    }
}

impl Lane for f64x2 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x2::splat(v)
    }
    #[inline(always)]
    fn positive_part(self) -> Self {
        self.fast_max(f64x2::ZERO)
    }
}

/// The fit's coefficients broadcast to a lane type.
#[derive(Clone, Copy)]
struct Curve<T> {
    c: [[T; 3]; 2],
}

impl<T: Lane> Curve<T> {
    #[inline(always)]
    fn new(beta: &Coefficients) -> Self {
        Curve {
            c: beta.map(|a| a.map(T::splat)),
        }
    }

    /// The residual (dx, dy) of a frame at (τ, τ²) observed at (x, y).
    #[inline(always)]
    fn residual(&self, t: T, t2: T, x: T, y: T) -> (T, T) {
        let [a, b] = &self.c;
        (
            x - (a[0] + a[1] * t + a[2] * t2),
            y - (b[0] + b[1] * t + b[2] * t2),
        )
    }
}

/// Σ v (1, τ, τ²) accumulated into `acc`.
#[inline(always)]
fn accumulate<T: Lane>(acc: &mut [T; 3], v: T, t: T, t2: T) {
    acc[0] += v;
    acc[1] += v * t;
    acc[2] += v * t2;
}

#[inline(always)]
pub(super) fn pair(v: &[f64; 2]) -> f64x2 {
    f64x2::from(*v)
}

/// The two lanes' sums plus the odd frame's.
#[inline(always)]
fn total(lanes: f64x2, tail: f64) -> f64 {
    let [a, b] = lanes.to_array();
    (a + b) + tail
}

/// The largest of non-negative `values` (four running maxima, not one chain).
pub(super) fn largest(values: &[f64]) -> f64 {
    let (chunks, tail) = values.as_chunks::<4>();
    let mut m = [0.0f64; 4];
    for c in chunks {
        for (m, &v) in m.iter_mut().zip(c) {
            *m = if v > *m { v } else { *m };
        }
    }
    tail.iter()
        .chain(&m)
        .fold(0.0, |a, &v| if v > a { v } else { a })
}

/// |rᵢ|² at `beta`.
pub(super) fn squared_residuals(fr: &Frames, beta: &Coefficients, r2: &mut [f64]) {
    let n = r2.len();
    let (tc, _) = fr.tau[..n].as_chunks::<2>();
    let (t2c, _) = fr.tau2[..n].as_chunks::<2>();
    let (xc, _) = fr.x[..n].as_chunks::<2>();
    let (yc, _) = fr.y[..n].as_chunks::<2>();
    let (rc, r2_tail) = r2.as_chunks_mut::<2>();
    let curve = Curve::<f64x2>::new(beta);
    for ((((t, t2), x), y), r) in tc.iter().zip(t2c).zip(xc).zip(yc).zip(rc) {
        let (dx, dy) = curve.residual(pair(t), pair(t2), pair(x), pair(y));
        *r = (dx * dx + dy * dy).to_array();
    }
    if let [last] = r2_tail {
        let (dx, dy) = fr.residual(beta, n - 1);
        *last = dx * dx + dy * dy;
    }
}

/// The terms of g for one frame (or two): w·(dx, dy).
#[inline(always)]
fn gradient_terms<T: Lane>(curve: &Curve<T>, k: T, t: T, t2: T, x: T, y: T) -> (T, T) {
    let (dx, dy) = curve.residual(t, t2, x, y);
    let s = dx * dx + dy * dy;
    let q = (T::splat(1.0) - s * k).positive_part();
    let w = q * q;
    (w * dx, w * dy)
}

/// g = Σ wᵢ rᵢ ⊗ aᵢ at `beta` with the scale `k`.
pub(super) fn gradient_pass(fr: &Frames, beta: &Coefficients, k: f64) -> Coefficients {
    let n = fr.tau.len();
    let (tc, _) = fr.tau.as_chunks::<2>();
    let (t2c, _) = fr.tau2[..n].as_chunks::<2>();
    let (xc, _) = fr.x[..n].as_chunks::<2>();
    let (yc, _) = fr.y[..n].as_chunks::<2>();
    let (curve, kv) = (Curve::<f64x2>::new(beta), f64x2::splat(k));
    let mut acc = [[f64x2::ZERO; 3]; 2];
    for (((t, t2), x), y) in tc.iter().zip(t2c).zip(xc).zip(yc) {
        let (t, t2) = (pair(t), pair(t2));
        let (wx, wy) = gradient_terms(&curve, kv, t, t2, pair(x), pair(y));
        accumulate(&mut acc[0], wx, t, t2);
        accumulate(&mut acc[1], wy, t, t2);
    }
    let mut tail = [[0.0; 3]; 2];
    if n % 2 == 1 {
        let i = n - 1;
        let (t, t2) = (fr.tau[i], fr.tau2[i]);
        let (wx, wy) = gradient_terms(&Curve::new(beta), k, t, t2, fr.x[i], fr.y[i]);
        accumulate(&mut tail[0], wx, t, t2);
        accumulate(&mut tail[1], wy, t, t2);
    }
    std::array::from_fn(|a| std::array::from_fn(|p| total(acc[a][p], tail[a][p])))
}

/// The terms of a full pass for one frame (or two): w·r and the Hessian weights
/// w + 2w′dx², w + 2w′dy², 2w′ dx dy (w′ = dw/d|r|² = −2qk).
#[inline(always)]
fn newton_terms<T: Lane>(curve: &Curve<T>, k: T, t: T, t2: T, x: T, y: T) -> ([T; 2], [T; 3]) {
    let (dx, dy) = curve.residual(t, t2, x, y);
    let (dx2, dy2) = (dx * dx, dy * dy);
    let s = dx2 + dy2;
    let q = (T::splat(1.0) - s * k).positive_part();
    let w = q * q;
    let w2 = q * (T::splat(-4.0) * k);
    (
        [w * dx, w * dy],
        [w + w2 * dx2, w + w2 * dy2, w2 * (dx * dy)],
    )
}

/// Σ c (1, τ, τ², τ³, τ⁴) accumulated into `acc`.
#[inline(always)]
fn accumulate_moments<T: Lane>(acc: &mut [T; 5], c: T, t: T, t2: T) {
    let ct2 = c * t2;
    acc[0] += c;
    acc[1] += c * t;
    acc[2] += ct2;
    acc[3] += ct2 * t;
    acc[4] += ct2 * t2;
}

/// [`gradient_pass`] and the Jacobian's sums. The per-frame Hessian weights go through
/// `hessian_weight` (xx, yy, xy weights one after the other, 3 n of them): a second loop
/// sums their moments, as one loop of all 21 sums would not fit the registers.
pub(super) fn newton_pass(
    fr: &Frames,
    beta: &Coefficients,
    k: f64,
    hessian_weight: &mut [f64],
) -> (Coefficients, Jacobian) {
    let n = fr.tau.len();
    let (hxx, rest) = hessian_weight.split_at_mut(n);
    let (hyy, hxy) = rest.split_at_mut(n);
    let (tc, _) = fr.tau.as_chunks::<2>();
    let (t2c, _) = fr.tau2[..n].as_chunks::<2>();
    let (xc, _) = fr.x[..n].as_chunks::<2>();
    let (yc, _) = fr.y[..n].as_chunks::<2>();
    let (hxx_c, hxx_tail) = hxx.as_chunks_mut::<2>();
    let (hyy_c, hyy_tail) = hyy.as_chunks_mut::<2>();
    let (hxy_c, hxy_tail) = hxy[..n].as_chunks_mut::<2>();
    let (curve, kv) = (Curve::<f64x2>::new(beta), f64x2::splat(k));
    let mut g = [[f64x2::ZERO; 3]; 2];
    let frames = tc.iter().zip(t2c).zip(xc).zip(yc);
    let out = hxx_c.iter_mut().zip(hyy_c).zip(hxy_c);
    for ((((t, t2), x), y), ((h0, h1), h2)) in frames.zip(out) {
        let (t, t2) = (pair(t), pair(t2));
        let (wr, c) = newton_terms(&curve, kv, t, t2, pair(x), pair(y));
        (*h0, *h1, *h2) = (c[0].to_array(), c[1].to_array(), c[2].to_array());
        for axis in 0..2 {
            accumulate(&mut g[axis], wr[axis], t, t2);
        }
    }
    let mut g_tail = [[0.0; 3]; 2];
    if let ([h0], [h1], [h2]) = (hxx_tail, hyy_tail, hxy_tail) {
        let i = n - 1;
        let (t, t2) = (fr.tau[i], fr.tau2[i]);
        let (wr, c) = newton_terms(&Curve::new(beta), k, t, t2, fr.x[i], fr.y[i]);
        (*h0, *h1, *h2) = (c[0], c[1], c[2]);
        for axis in 0..2 {
            accumulate(&mut g_tail[axis], wr[axis], t, t2);
        }
    }
    let g = std::array::from_fn(|a| std::array::from_fn(|m| total(g[a][m], g_tail[a][m])));
    let moments = [&*hxx, &*hyy, &*hxy].map(|c| weighted_moments(fr, c));
    (g, Jacobian { moments })
}

/// Σ cᵢ τᵢᵐ (m = 0..4).
fn weighted_moments(fr: &Frames, c: &[f64]) -> [f64; 5] {
    let n = c.len();
    let (tc, _) = fr.tau[..n].as_chunks::<2>();
    let (t2c, _) = fr.tau2[..n].as_chunks::<2>();
    let (cc, c_tail) = c.as_chunks::<2>();
    let mut acc = [f64x2::ZERO; 5];
    for ((t, t2), c) in tc.iter().zip(t2c).zip(cc) {
        accumulate_moments(&mut acc, pair(c), pair(t), pair(t2));
    }
    let mut tail = [0.0; 5];
    if let [c] = c_tail {
        accumulate_moments(&mut tail, *c, fr.tau[n - 1], fr.tau2[n - 1]);
    }
    std::array::from_fn(|m| total(acc[m], tail[m]))
}

/// The plain least-squares sums of the frames in the centred time (reference time 0): the
/// robust fit's start, two frames at a time (the sums the frames were pushed with are not
/// needed for a robust fit, so the camera does not keep them frame by frame).
pub(super) fn plain_sums(fr: &Frames) -> FitSums {
    let n = fr.tau.len();
    let (tc, _) = fr.tau.as_chunks::<2>();
    let (t2c, _) = fr.tau2[..n].as_chunks::<2>();
    let (xc, _) = fr.x[..n].as_chunks::<2>();
    let (yc, _) = fr.y[..n].as_chunks::<2>();
    let one = f64x2::splat(1.0);
    let mut moments = [f64x2::ZERO; 5];
    for (t, t2) in tc.iter().zip(t2c) {
        accumulate_moments(&mut moments, one, pair(t), pair(t2));
    }
    let mut xy = [[f64x2::ZERO; 3]; 2];
    for (((t, t2), x), y) in tc.iter().zip(t2c).zip(xc).zip(yc) {
        let (t, t2) = (pair(t), pair(t2));
        accumulate(&mut xy[0], pair(x), t, t2);
        accumulate(&mut xy[1], pair(y), t, t2);
    }
    let (mut m_tail, mut xy_tail) = ([0.0; 5], [[0.0; 3]; 2]);
    if n % 2 == 1 {
        let i = n - 1;
        let (t, t2) = (fr.tau[i], fr.tau2[i]);
        accumulate_moments(&mut m_tail, 1.0, t, t2);
        accumulate(&mut xy_tail[0], fr.x[i], t, t2);
        accumulate(&mut xy_tail[1], fr.y[i], t, t2);
    }
    let mut sums = FitSums::new(0.0);
    sums.moments = std::array::from_fn(|m| total(moments[m], m_tail[m]));
    sums.xy = std::array::from_fn(|p| [0, 1].map(|a| total(xy[a][p], xy_tail[a][p])));
    sums
}
