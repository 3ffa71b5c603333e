//! The first root of the throwing condition along a command: [`ModelParams::first_release_time`]
//! and the check [`ModelParams::is_first_release_time`].
//!
//! **Grid scan with provable skips** \[ours\]: h_T(t) is sampled on the uniform grid
//! `t_k = T·k/400`, `T = −2β/α`, and the first `k` with `h_T(t_k) ≤ 0` gives the bracket
//! `[t_{k−1}, t_k]`. Most grid points lie far from any root, where one sample proves the
//! next ones positive: on `[0, T]`, `|θ̇| ≤ β²/(2|α|)` and `|θ̈| ≤ β`, so
//! `|h_T'| ≤ L = l|α| + g(1+μ)·θ̇max + 2μ l θ̇max β`. A sample `h_k > 0` therefore
//! guarantees `h_T(t_j) > ε` for every `j` with `(j − k)·L·Δ < h_k − 2ε`, where `ε` (10⁻¹⁰ of
//! the terms' magnitude) bounds the rounding of the computed h_T many times over; those
//! points would all have been sampled positive, so they are skipped. The bracket is the
//! one the plain scan finds, bit for bit (tested against it), with about a tenth of the
//! samples (each a `sin`/`cos`). Commands whose bounds are not finite (or beyond 1e100)
//! use the plain scan.
//!
//! **Early decision of the check**: the bisection's result lies in every bracket it
//! passes through, and `t ↦ fl(t − t_t)` is monotone, so once the bracket lies within
//! (or beyond) `t_t ± tol` the answer of `|t1 − t_t| ≤ tol` is known; the check stops
//! there instead of bisecting to 1e-12 s. Same answer as
//! `first_release_time(..).is_some_and(|t1| (t1 − t_t).abs() <= tol)`, always.

use super::{MAX_BISECTIONS, ModelParams};

/// Grid points of the bracketing scan.
const SAMPLES: usize = 400;

impl ModelParams {
    /// The grid cell `[t_lo, t_hi]` holding the first sign change of h_T from positive to
    /// non-positive on `(0, −2β/α]`, or `None` (domain, non-finite, no release).
    fn first_root_bracket(&self, alpha: f64, beta: f64, theta_s: f64) -> Option<(f64, f64)> {
        if !(alpha.is_finite() && beta.is_finite() && theta_s.is_finite()) {
            return None;
        }
        if alpha >= 0.0 || beta <= 0.0 {
            return None;
        }
        let t_stop = -2.0 * beta / alpha;
        if !(t_stop.is_finite() && t_stop > 0.0) {
            return None;
        }
        let h = |t: f64| self.throwing_condition_at(alpha, beta, theta_s, t);
        let h0 = h(0.0);
        if !h0.is_finite() {
            return None;
        }
        if h0 <= 0.0 {
            // Already thrown at t = 0: the first root on (0, T] is not defined.
            return None;
        }
        let grid = |k: usize| t_stop * k as f64 / SAMPLES as f64;
        let skip = self.skip_bound(alpha, beta, theta_s, t_stop);
        let (mut k_lo, mut h_lo) = (0usize, h0);
        let mut k = 1;
        while k <= SAMPLES {
            if let Some((step, eps)) = skip {
                // Grid points k_lo + 1 ..= k_lo + m are provably positive.
                let m = ((h_lo - 2.0 * eps) / step).floor() - 1.0;
                if m >= 1.0 {
                    let m = m.min(SAMPLES as f64) as usize;
                    if k_lo + m >= SAMPLES {
                        return None;
                    }
                    k = k.max(k_lo + m + 1);
                }
            }
            let h_hi = h(grid(k));
            if !h_hi.is_finite() {
                return None;
            }
            if h_hi <= 0.0 {
                return Some((grid(k - 1), grid(k)));
            }
            (k_lo, h_lo) = (k, h_hi);
            k += 1;
        }
        None
    }

    /// `(L·Δ, ε)` of the module docs (inflated for rounding), `None` when not finite.
    fn skip_bound(&self, alpha: f64, beta: f64, theta_s: f64, t_stop: f64) -> Option<(f64, f64)> {
        let a = alpha.abs();
        let thd_max = beta * beta / (2.0 * a);
        let theta_max = theta_s.abs() + a * t_stop.powi(3) / 6.0 + beta * t_stop * t_stop / 2.0;
        let (l, g, mu) = (self.l, self.g, self.mu);
        let lip = l * a + g * (1.0 + mu) * thd_max + 2.0 * mu * l * thd_max * beta;
        let magnitude = l * (a * t_stop + beta) + g + mu * (l * thd_max * thd_max + g);
        let step = lip * (t_stop / SAMPLES as f64) * (1.0 + 1e-6);
        let eps = 1e-10 * magnitude + f64::MIN_POSITIVE;
        let sane = |v: f64| v.is_finite() && v < 1e100;
        (sane(theta_max) && sane(step) && sane(magnitude) && step > 0.0 && mu >= 0.0)
            .then_some((step, eps))
    }

    /// The first root of h_T(α, β, θs, t) = 0 for t in (0, −2β/α] (s), to 1e-12 s.
    ///
    /// h_T is sampled on a uniform grid of 400 points to bracket the first sign change from
    /// positive to non-positive (skipping the points one sample proves positive, see the
    /// [module docs](self)), which is then refined by bisection (at most
    /// [`MAX_BISECTIONS`] halvings, and never past adjacent floats: a root beyond ~8192 s,
    /// where 1e-12 s is below one ulp, is returned to the float resolution). Returns `None` when the
    /// command is outside its domain (α ≥ 0, β ≤ 0, non-finite) or the object never leaves
    /// the arm before the arm stops (no release, SPEC §5 `NoRelease`).
    pub fn first_release_time(&self, alpha: f64, beta: f64, theta_s: f64) -> Option<f64> {
        let (a, b) = self.first_root_bracket(alpha, beta, theta_s)?;
        Some(self.bisect(alpha, beta, theta_s, a, b, |_, _| None).0)
    }

    /// Whether `t` is within `tol` (s) of [`ModelParams::first_release_time`]: the same
    /// answer as `first_release_time(α, β, θs).is_some_and(|t1| (t1 − t).abs() <= tol)`,
    /// with the bisection stopped as soon as its bracket decides it (module docs).
    pub fn is_first_release_time(
        &self,
        alpha: f64,
        beta: f64,
        theta_s: f64,
        t: f64,
        tol: f64,
    ) -> bool {
        let Some((a, b)) = self.first_root_bracket(alpha, beta, theta_s) else {
            return false;
        };
        let decide = |a: f64, b: f64| {
            if !(a + b).is_finite() {
                None
            } else if a - t > tol || b - t < -tol {
                Some(false)
            } else if a - t >= -tol && b - t <= tol {
                Some(true)
            } else {
                None
            }
        };
        match self.bisect(alpha, beta, theta_s, a, b, decide) {
            (_, Some(answer)) => answer,
            (t1, None) => (t1 - t).abs() <= tol,
        }
    }

    /// Bisection of h_T on `[a, b]` to 1e-12 s, stopped early when `decide` answers on a
    /// bracket: `(midpoint, answer)`.
    fn bisect(
        &self,
        alpha: f64,
        beta: f64,
        theta_s: f64,
        mut a: f64,
        mut b: f64,
        decide: impl Fn(f64, f64) -> Option<bool>,
    ) -> (f64, Option<bool>) {
        // Capped [ours]: 1e-12 s is below one ulp once the root lies beyond ~8192 s, so
        // the width test alone could never end; the midpoint test ends it at adjacent
        // floats, and 200 halvings bound it whatever happens.
        for _ in 0..MAX_BISECTIONS {
            if let Some(answer) = decide(a, b) {
                return (0.5 * (a + b), Some(answer));
            }
            let mid = 0.5 * (a + b);
            if b - a <= 1e-12 || mid <= a || mid >= b {
                break;
            }
            if self.throwing_condition_at(alpha, beta, theta_s, mid) > 0.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        (0.5 * (a + b), None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngCore, SeedableRng};
    use rand_xoshiro::SplitMix64;

    /// The plain scan and full bisection (the implementation before the skips).
    fn reference(p: &ModelParams, alpha: f64, beta: f64, theta_s: f64) -> Option<f64> {
        if !(alpha.is_finite() && beta.is_finite() && theta_s.is_finite()) {
            return None;
        }
        if alpha >= 0.0 || beta <= 0.0 {
            return None;
        }
        let t_stop = -2.0 * beta / alpha;
        if !(t_stop.is_finite() && t_stop > 0.0) {
            return None;
        }
        let h = |t: f64| p.throwing_condition_at(alpha, beta, theta_s, t);
        let h0 = h(0.0);
        if !h0.is_finite() || h0 <= 0.0 {
            return None;
        }
        let mut t_lo = 0.0;
        for k in 1..=SAMPLES {
            let t_hi = t_stop * k as f64 / SAMPLES as f64;
            let h_hi = h(t_hi);
            if !h_hi.is_finite() {
                return None;
            }
            if h_hi <= 0.0 {
                let (mut a, mut b) = (t_lo, t_hi);
                for _ in 0..MAX_BISECTIONS {
                    let mid = 0.5 * (a + b);
                    if b - a <= 1e-12 || mid <= a || mid >= b {
                        break;
                    }
                    if h(mid) > 0.0 {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                return Some(0.5 * (a + b));
            }
            t_lo = t_hi;
        }
        None
    }

    fn uniform(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    #[test]
    fn same_root_and_check_as_the_plain_scan() {
        let mut rng = SplitMix64::seed_from_u64(19);
        let mut found = 0;
        for case in 0..3000 {
            // Realistic commands, wide ones, a high friction model and edge values.
            let mut p = ModelParams::default();
            if case % 3 == 2 {
                p.mu = uniform(&mut rng, 0.0, 2.0);
            }
            let (alpha, beta, theta_s) = match case % 4 {
                0 | 1 => (
                    uniform(&mut rng, -6000.0, -500.0),
                    uniform(&mut rng, 20.0, 400.0),
                    uniform(&mut rng, -1.6, 0.0),
                ),
                2 => (
                    -(10f64.powf(uniform(&mut rng, -3.0, 8.0))),
                    10f64.powf(uniform(&mut rng, -3.0, 5.0)),
                    uniform(&mut rng, -10.0, 10.0),
                ),
                _ => (
                    uniform(&mut rng, -5.0, 1.0),
                    uniform(&mut rng, -1.0, 5.0),
                    uniform(&mut rng, -3.2, 3.2),
                ),
            };
            let want = reference(&p, alpha, beta, theta_s);
            let got = p.first_release_time(alpha, beta, theta_s);
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "{alpha} {beta} {theta_s} mu {}",
                p.mu
            );
            let Some(t1) = want else { continue };
            found += 1;
            let tol = 1e-7;
            let probes = [
                t1,
                t1 + tol,
                t1 - tol,
                t1 + tol * (1.0 + 1e-12),
                t1 - tol * (1.0 + 1e-12),
                t1 + 2.0 * tol,
                t1 + uniform(&mut rng, -1e-6, 1e-6),
                f64::NAN,
                0.5 * t1,
            ];
            for t in probes {
                assert_eq!(
                    p.is_first_release_time(alpha, beta, theta_s, t, tol),
                    (t1 - t).abs() <= tol,
                    "{alpha} {beta} {theta_s} t {t} (t1 {t1})"
                );
            }
        }
        assert!(found > 1500, "{found} of 3000 commands release");
    }

    #[test]
    fn non_finite_and_absurd_commands() {
        let p = ModelParams::default();
        for (a, b, s) in [
            (f64::NAN, 184.0, -0.1),
            (-1e300, 1e300, -0.1),
            (-f64::MIN_POSITIVE, 1e300, 0.0),
            (-2400.0, 184.0, 1e300),
        ] {
            assert_eq!(
                p.first_release_time(a, b, s).map(f64::to_bits),
                reference(&p, a, b, s).map(f64::to_bits)
            );
            assert!(!p.is_first_release_time(a, b, s, f64::NAN, 1e-7));
        }
    }
}
