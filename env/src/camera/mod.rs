//! The 1 kHz camera and the apex estimate (SPEC §6) [paper, Sec. III step 6].
//!
//! The camera runs on its own clock (a random phase in [0, T) per throw, or frames aligned
//! with the release for the `ideal` preset). A frame is kept while the object is inside the
//! field of view and the observation window (from `start_delay` after the release for
//! `window`); it carries isotropic Gaussian noise, and, as the preset says, drop-outs and
//! outliers of a fixed size in a random direction.
//!
//! The apex is estimated as the paper does: least-squares fits x(t) = a0 + a1 t + a2 t² and
//! y(t) = b0 + b1 t + b2 t² over the kept frames (times centred for conditioning), apex
//! time t* = −b1/(2 b2), measured apex (x(t*), y(t*)). With `robust_fit` the fit is
//! re-weighted with Tukey's biweight on the 2-d residual (a preliminary scale: the median
//! absolute residual of the plain fit, held fixed), which rejects outliers; its fixed point is found by Newton's method
//! (`robust.rs`, whose doc says what makes it fast). Fewer than
//! `min_frames` frames give `OutOfView`; a singular fit or b2 ≥ 0 gives `BadFit`: no
//! measurement is ever made up.
//!
//! ## Sampling the noise of the plain fit exactly, with six normals instead of 600
//!
//! The plain least-squares fit sees the frames only through the sums of its normal
//! equations: M = Aᵀ A (A has the rows (1, τᵢ, τᵢ²)) and Aᵀx, Aᵀy. With independent
//! Gaussian noise nᵢ ~ N(0, σ²) per frame and axis, Aᵀn is exactly N(0, σ² M). So unless
//! outliers or the robust fit need every frame's residual (or `per_frame_noise` asks for
//! it), [`Camera::observe`] records the true positions, and [`Camera::measure`] adds
//! σ L z to each axis' sums, with M = L Lᵀ and z ~ N(0, I₃). The measured apex then has
//! exactly the distribution it has with per-frame noise (a test compares the two), and a
//! throw draws 6 normals instead of 2 per frame: the 600 normals took about 2 µs, a fifth
//! of the whole throw. We wrote this by hand: it is a few lines on top of the fit, and no
//! crate samples least-squares sufficient statistics.
//!
//! The true positions need not be visited frame by frame either. Between two flight steps
//! the simulator's path is a cubic in time and the frames are evenly spaced, so a run of
//! frames adds Σ τᵏ (k ≤ 4) and Σ (x, y) τᵏ (k ≤ 2) that are sums of polynomials of degree
//! ≤ 5 over j = 0..n: [`CameraFrames::add_run`] adds them in closed form from the power
//! sums Σ jᵐ (Faulhaber), when the whole run is provably inside the field of view
//! ([`Camera::contains_run`]; otherwise frame by frame). A test checks it against the
//! frame-by-frame sums. With per-frame noise (drop-outs, outliers, the robust fit) a run's
//! true positions are still evaluated at once and only the random part goes frame by
//! frame ([`Camera::observe_run`]); one uniform number decides a frame's drop-out and
//! outlier (`Camera::take_frame`).
//!
//! A traced throw shows noisy frames that are consistent with that measurement: per-frame
//! noise w drawn from a second generator (seeded from the sums' noise, so the
//! environment's random stream is the same with and without a trace) and projected so that
//! Aᵀn equals the noise the measurement used: n = w + A M⁻¹(σ L z − Aᵀw). That is the
//! exact conditional distribution of the per-frame noise given its sums, and refitting
//! the traced frames gives the reported apex (to rounding).

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::config::CameraConfig;
use crate::flight::HermiteSegment;

mod clock;
mod fit;
mod frames;
mod robust;

pub use clock::{FrameClock, FramesBetween};
use fit::check_apex;
pub use fit::{FitFailure, ParabolaFit};
pub use frames::CameraFrames;

/// The camera of one simulator.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    config: CameraConfig,
}

impl Camera {
    /// A camera with the given settings.
    pub fn new(config: CameraConfig) -> Self {
        Camera { config }
    }

    /// The camera's settings.
    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    /// The camera's frame clock for a throw released at `release_time`: frames at
    /// `phase + j·T` (j integer), from the first at or after the release, kept inside the
    /// observation window. `phase` is the throw's random clock phase, or ignored for a
    /// release-aligned camera (`ideal`), whose frames start `start_delay` after the release.
    pub fn frame_clock(&self, release_time: f64, phase: f64) -> FrameClock {
        let c = &self.config;
        let period = c.frame_period;
        let phase = if c.release_aligned {
            release_time + c.start_delay
        } else {
            phase
        };
        FrameClock::new(
            phase,
            period,
            ((release_time - phase) / period).ceil() as i64,
            release_time + c.start_delay,
            c.window,
        )
    }

    /// Whether the object at `p` is inside the field of view.
    #[inline]
    pub fn in_view(&self, p: [f64; 2]) -> bool {
        let c = &self.config;
        p[0] >= c.fov_x[0] && p[0] <= c.fov_x[1] && p[1] >= c.fov_y[0] && p[1] <= c.fov_y[1]
    }

    /// Whether the path `run` (a cubic q in u) stays inside the field of view for
    /// u ∈ [0, U]: per axis the cubic lies within (2|q₂| + 6|q₃|U)·U²/8 of its chord, so
    /// it suffices that both ends are that far inside. `false` means "not sure": the
    /// caller then checks frame by frame.
    pub fn contains_run(&self, run: &HermiteSegment, u: f64) -> bool {
        let q = run.coefficients();
        let (a, b) = (run.position(0.0), run.position(u));
        let c = &self.config;
        let limits = [c.fov_x, c.fov_y];
        (0..2).all(|i| {
            let margin = (2.0 * q[2][i].abs() + 6.0 * q[3][i].abs() * u) * u * u / 8.0;
            let (lo, hi) = (limits[i][0] + margin, limits[i][1] - margin);
            a[i] >= lo && a[i] <= hi && b[i] >= lo && b[i] <= hi
        })
    }

    /// Whether the noise goes onto the plain fit's sums instead of every frame (see the
    /// module doc).
    #[inline]
    pub fn samples_sufficient_statistics(&self) -> bool {
        let c = &self.config;
        !c.per_frame_noise && !c.robust_fit && c.outlier_probability <= 0.0
    }

    /// Takes a frame of the object at true position `p` at time `t` (inside the window and
    /// the field of view), with drop-out as configured; with per-frame noise, also the
    /// noise and outliers (else the noise comes in [`Camera::measure`]).
    #[inline]
    pub fn observe<R: Rng + ?Sized>(
        &self,
        t: f64,
        p: [f64; 2],
        rng: &mut R,
        frames: &mut CameraFrames,
    ) {
        let (mut x, mut y) = (p[0], p[1]);
        if self.take_frame(&mut x, &mut y, rng) {
            frames.push(t, x, y);
        }
    }

    /// The fate of one frame at the true position (`x`, `y`): false if it is lost, else
    /// the position it is seen at (noise and outlier added unless the noise goes onto the
    /// sums). One uniform number decides both the drop-out and the outlier: lost if
    /// u < p_d, an outlier if p_d ≤ u < p_d + p_o (1 − p_d), which are independent events
    /// of probabilities p_d and p_o, as two draws would give; then the two normals, then
    /// the outlier's direction.
    #[inline(always)]
    fn take_frame<R: Rng + ?Sized>(&self, x: &mut f64, y: &mut f64, rng: &mut R) -> bool {
        let c = &self.config;
        let (dropout, outlier) = (c.dropout_probability, c.outlier_probability);
        let u = if dropout > 0.0 || outlier > 0.0 {
            rng.random::<f64>()
        } else {
            1.0
        };
        if u < dropout {
            return false;
        }
        if self.samples_sufficient_statistics() {
            return true;
        }
        if c.noise_std > 0.0 {
            let nx: f64 = StandardNormal.sample(rng);
            let ny: f64 = StandardNormal.sample(rng);
            *x += c.noise_std * nx;
            *y += c.noise_std * ny;
        }
        if u < dropout + outlier * (1.0 - dropout) {
            let phi = rng.random::<f64>() * std::f64::consts::TAU;
            let (s, co) = phi.sin_cos();
            *x += c.outlier_distance * co;
            *y += c.outlier_distance * s;
        }
        true
    }

    /// Takes the `n` frames at t₀ + j·`period` of the path `run` (shifted to the first
    /// frame), all inside the window and the field of view ([`Camera::contains_run`]): as
    /// [`Camera::observe`] frame after frame, with the same random draws in the same order,
    /// but with the true positions evaluated for the whole run at once.
    pub fn observe_run<R: Rng + ?Sized>(
        &self,
        t0: f64,
        period: f64,
        n: usize,
        run: &HermiteSegment,
        rng: &mut R,
        frames: &mut CameraFrames,
    ) {
        let start = frames.store_run_positions(t0, period, n, run);
        frames.keep_from(start, !self.config.robust_fit, |x, y| {
            self.take_frame(x, y, rng)
        });
    }

    /// The apex measurement from the frames taken by [`Camera::observe`]: with
    /// sufficient-statistics sampling, the noise is added to the sums here (six normals);
    /// otherwise the frames already carry it and this is [`Camera::fit`].
    pub fn measure<R: Rng + ?Sized>(
        &self,
        frames: &mut CameraFrames,
        rng: &mut R,
    ) -> Result<ParabolaFit, FitFailure> {
        let sigma = self.config.noise_std;
        if !self.samples_sufficient_statistics() || sigma <= 0.0 {
            return self.fit(frames);
        }
        if frames.len() < self.config.min_frames as usize {
            return Err(FitFailure::TooFewFrames);
        }
        let chol = frames.sums.cholesky()?;
        let l = chol.l_dirty();
        let mut noisy = frames.sums;
        let mut injected = [[0.0; 3]; 2];
        for (axis, injected) in injected.iter_mut().enumerate() {
            let z: [f64; 3] = std::array::from_fn(|_| StandardNormal.sample(rng));
            // σ L z, L lower triangular.
            for i in 0..3 {
                let e = sigma * (0..=i).map(|j| l[(i, j)] * z[j]).sum::<f64>();
                injected[i] = e;
                noisy.xy[i][axis] += e;
            }
        }
        frames.sums_noise = Some(injected);
        let fit = noisy.solve(&chol)?;
        check_apex(fit)
    }

    /// Gives the frames of a throw measured with sufficient-statistics sampling their
    /// per-frame noise, drawn from its conditional distribution given the noise of the
    /// sums (module doc), so that refitting them gives the measured apex. For traces and
    /// pictures only; it does not touch the environment's random stream. Does nothing for
    /// frames that already carry their noise.
    pub fn noise_frames_for_display(&self, frames: &mut CameraFrames) {
        let Some([ex, ey]) = frames.sums_noise.take() else {
            return;
        };
        let Ok(chol) = frames.sums.cholesky() else {
            return;
        };
        let sigma = self.config.noise_std;
        let seed = ex[0].to_bits() ^ ey[0].to_bits().rotate_left(29) ^ ex[2].to_bits();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let t_ref = frames.sums.reference_time;
        let mut atw = [[0.0f64; 3]; 2];
        let (time, xs, ys) = (&frames.time, &mut frames.x, &mut frames.y);
        for ((&t, x), y) in time.iter().zip(xs.iter_mut()).zip(ys.iter_mut()) {
            let tau = t - t_ref;
            let basis = [1.0, tau, tau * tau];
            let wx = sigma * Distribution::<f64>::sample(&StandardNormal, &mut rng);
            let wy = sigma * Distribution::<f64>::sample(&StandardNormal, &mut rng);
            *x += wx;
            *y += wy;
            for k in 0..3 {
                atw[0][k] += basis[k] * wx;
                atw[1][k] += basis[k] * wy;
            }
        }
        let cx = chol.solve(&Vector3::from(std::array::from_fn(|k| ex[k] - atw[0][k])));
        let cy = chol.solve(&Vector3::from(std::array::from_fn(|k| ey[k] - atw[1][k])));
        for ((&t, x), y) in time.iter().zip(xs.iter_mut()).zip(ys.iter_mut()) {
            let tau = t - t_ref;
            *x += cx[0] + tau * (cx[1] + tau * cx[2]);
            *y += cy[0] + tau * (cy[1] + tau * cy[2]);
        }
    }

    /// The apex estimate from the frames as they are (plain least squares, or the robust
    /// fit when configured).
    pub fn fit(&self, frames: &mut CameraFrames) -> Result<ParabolaFit, FitFailure> {
        let n = frames.len();
        if n < self.config.min_frames as usize {
            return Err(FitFailure::TooFewFrames);
        }
        if !self.config.robust_fit {
            let fit = frames.sums.solve(&frames.sums.cholesky()?)?;
            return check_apex(fit);
        }
        let f = &mut *frames;
        check_apex(robust::robust_fit(&f.time, &f.x, &f.y, &mut f.robust)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn parabola_frames(n: usize, noise: &mut dyn FnMut(usize) -> [f64; 2]) -> CameraFrames {
        let mut f = CameraFrames::with_capacity(n);
        for i in 0..n {
            let t = 0.2 + i as f64 * 1e-3;
            let e = noise(i);
            f.push(
                t,
                0.1 - 0.4 * t + e[0],
                0.05 + 2.5 * t - 4.905 * t * t + e[1],
            );
        }
        f
    }

    fn exact_apex() -> [f64; 2] {
        let t = 2.5 / (2.0 * 4.905);
        [0.1 - 0.4 * t, 0.05 + 2.5 * t - 4.905 * t * t]
    }

    #[test]
    fn exact_frames_give_exact_apex() {
        let cam = Camera::new(CameraConfig::default());
        let mut f = parabola_frames(300, &mut |_| [0.0, 0.0]);
        let apex = cam.fit(&mut f).unwrap().apex();
        let e = exact_apex();
        assert!((apex[0] - e[0]).abs() < 1e-12 && (apex[1] - e[1]).abs() < 1e-12);
    }

    #[test]
    fn robust_fit_rejects_outliers_plain_fit_does_not() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let mut noise = |i: usize| {
            let nx: f64 = StandardNormal.sample(&mut rng);
            let ny: f64 = StandardNormal.sample(&mut rng);
            let out = if i % 25 == 3 { 0.05 } else { 0.0 };
            [0.001 * nx + out, 0.001 * ny + out]
        };
        let frames = parabola_frames(300, &mut noise);
        let e = exact_apex();
        let err = |robust: bool| {
            let cam = Camera::new(CameraConfig {
                robust_fit: robust,
                ..CameraConfig::default()
            });
            let a = cam.fit(&mut frames.clone()).unwrap().apex();
            (a[0] - e[0]).hypot(a[1] - e[1])
        };
        let (plain, robust) = (err(false), err(true));
        assert!(robust < 0.5e-3, "robust error {robust}");
        assert!(plain > 2.0 * robust, "plain {plain} robust {robust}");
    }

    fn flight_segment(vy: f64) -> HermiteSegment {
        use crate::flight::{Ballistics, BodyState};
        let b = Ballistics::new(9.81, 0.011, 1.5);
        let a = BodyState {
            position: [0.05, 0.3],
            velocity: [-0.7, vy],
        };
        HermiteSegment::new(&a, &b.rk4_step(a, 0.04), 0.04)
    }

    #[test]
    fn stored_runs_are_the_segment_positions_bit_for_bit() {
        // For traces: the stored frames of a run are exactly `run.position(j T)`.
        let seg = flight_segment(1.3).shifted(0.004);
        let mut f = CameraFrames::with_capacity(64);
        f.clear(0.2, true);
        f.push(0.1, 0.5, 0.6);
        f.add_run(0.123, 1e-3, 41, &seg);
        assert_eq!((f.len(), f.time.len()), (42, 42));
        for j in 0..41 {
            let dt = j as f64 * 1e-3;
            let p = seg.position(dt);
            let got = [f.time[j + 1], f.x[j + 1], f.y[j + 1]].map(f64::to_bits);
            assert_eq!(got, [0.123 + dt, p[0], p[1]].map(f64::to_bits), "frame {j}");
        }
    }

    #[test]
    fn a_noisy_run_takes_the_frames_observe_takes_one_by_one() {
        // Drop-outs, noise and outliers with the same draws in the same order: the same
        // frames, and the same sums, as frame-by-frame observation of the run's positions.
        let seg = flight_segment(1.3).shifted(0.002);
        let config = CameraConfig {
            noise_std: 0.003,
            dropout_probability: 0.2,
            outlier_probability: 0.1,
            // (A robust fit would sum the frames itself: then the run keeps no sums.)
            robust_fit: false,
            ..CameraConfig::default()
        };
        let cam = Camera::new(config);
        let (t0, period, n) = (0.11, 1e-3, 37);
        let mut by_frame = CameraFrames::with_capacity(128);
        let mut as_run = CameraFrames::with_capacity(128);
        for f in [&mut by_frame, &mut as_run] {
            f.clear(0.13, true);
            f.push(0.1, 0.5, 0.6);
        }
        let mut rng_by_frame = Xoshiro256PlusPlus::seed_from_u64(11);
        for j in 0..n {
            let dt = j as f64 * period;
            let p = seg.position(dt);
            cam.observe(t0 + dt, p, &mut rng_by_frame, &mut by_frame);
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        cam.observe_run(t0, period, n, &seg, &mut rng, &mut as_run);
        assert_eq!(as_run.len(), by_frame.len());
        assert!(
            as_run.len() > 10 && as_run.len() < n,
            "{} kept",
            as_run.len()
        );
        assert_eq!(as_run.time.len(), as_run.len());
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-15);
        assert!(close(&as_run.time, &by_frame.time));
        assert!(close(&as_run.x, &by_frame.x));
        assert!(close(&as_run.y, &by_frame.y));
        let (a, b) = (as_run.sums, by_frame.sums);
        for (a, b) in a.xy.iter().flatten().zip(b.xy.iter().flatten()) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        // The generators are in the same state after both.
        assert_eq!(rng.random::<u64>(), rng_by_frame.random::<u64>());
    }

    #[test]
    fn one_draw_gives_independent_drop_outs_and_outliers_at_their_rates() {
        // Drop-out p_d and outlier p_o from one uniform number: lost with p_d, and a kept
        // frame is an outlier with p_o, whatever p_d.
        for (p_d, p_o) in [(0.3, 0.2), (0.02, 0.01), (0.0, 0.1), (0.1, 0.0)] {
            let cam = Camera::new(CameraConfig {
                noise_std: 0.0,
                dropout_probability: p_d,
                outlier_probability: p_o,
                outlier_distance: 0.05,
                ..CameraConfig::default()
            });
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
            let n = 200_000;
            let (mut kept, mut outliers) = (0usize, 0usize);
            for _ in 0..n {
                let (mut x, mut y) = (0.0, 0.0);
                if cam.take_frame(&mut x, &mut y, &mut rng) {
                    kept += 1;
                    outliers += usize::from(x.hypot(y) > 0.049);
                }
            }
            let lost = 1.0 - kept as f64 / n as f64;
            let outlier_share = outliers as f64 / kept as f64;
            // Four standard errors at most.
            let tol = |p: f64, m: usize| 4.0 * (p * (1.0 - p) / m as f64).sqrt() + 1e-12;
            assert!((lost - p_d).abs() < tol(p_d, n), "{p_d} {p_o}: lost {lost}");
            assert!(
                (outlier_share - p_o).abs() < tol(p_o, kept),
                "{p_d} {p_o}: outliers {outlier_share}"
            );
        }
    }

    #[test]
    fn closed_form_run_sums_equal_frame_by_frame_sums() {
        for (vy, t0, tau0, n) in [
            (2.0, 0.123, 0.0013, 37),
            (-1.0, 0.31, 0.0, 40),
            (0.5, 0.2, 0.02, 1),
        ] {
            let seg = flight_segment(vy);
            let mut runs = CameraFrames::with_capacity(64);
            runs.clear(0.17, false);
            runs.add_run(t0, 1e-3, n, &seg.shifted(tau0));
            let mut frames = CameraFrames::with_capacity(64);
            frames.clear(0.17, true);
            for j in 0..n {
                let dt = j as f64 * 1e-3;
                let p = seg.position(tau0 + dt);
                frames.push(t0 + dt, p[0], p[1]);
            }
            assert_eq!(runs.len(), n);
            assert!(runs.time.is_empty(), "a run is not stored unless asked");
            let (a, b) = (runs.sums, frames.sums);
            for k in 0..5 {
                let scale = b.moments[k].abs().max(1e-30);
                assert!(
                    (a.moments[k] - b.moments[k]).abs() <= 1e-12 * scale,
                    "moment {k}: {} vs {}",
                    a.moments[k],
                    b.moments[k]
                );
            }
            for k in 0..3 {
                for axis in 0..2 {
                    let (x, y) = (a.xy[k][axis], b.xy[k][axis]);
                    assert!(
                        (x - y).abs() <= 1e-12 * y.abs().max(1e-30),
                        "xy {k} {axis}: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_run_counts_as_in_view_only_when_every_frame_is() {
        let cam = Camera::new(CameraConfig::default());
        let seg = flight_segment(2.0);
        assert!(cam.contains_run(&seg, 0.039));
        // Lower the field of view's top edge through the run: not sure any more.
        let top = seg.position(0.02)[1];
        let low = Camera::new(CameraConfig {
            fov_y: [-0.1, top - 1e-4],
            ..CameraConfig::default()
        });
        assert!(!low.contains_run(&seg, 0.039));
        // Never a false "inside": sweep the top edge across the run's heights.
        for k in 0..200 {
            let edge = 0.30 + f64::from(k) * 0.0005;
            let cam = Camera::new(CameraConfig {
                fov_y: [-0.1, edge],
                ..CameraConfig::default()
            });
            if cam.contains_run(&seg, 0.039) {
                for j in 0..40 {
                    assert!(
                        cam.in_view(seg.position(f64::from(j) * 1e-3)),
                        "edge {edge}"
                    );
                }
            }
        }
    }

    #[test]
    fn too_few_or_rising_frames_give_no_measurement() {
        let cam = Camera::new(CameraConfig::default());
        let mut f = parabola_frames(10, &mut |_| [0.0, 0.0]);
        assert_eq!(cam.fit(&mut f), Err(FitFailure::TooFewFrames));
        let mut up = CameraFrames::with_capacity(40);
        for i in 0..40 {
            let t = i as f64 * 1e-3;
            up.push(t, t, t * t);
        }
        assert_eq!(cam.fit(&mut up), Err(FitFailure::BadFit));
    }
}
