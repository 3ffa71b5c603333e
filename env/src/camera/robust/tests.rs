//! Tests of the robust fit's parts against plain references: the passes' sums, the exact
//! median whatever its band, the 6×6 solve, independence from the scratch's state, and
//! inputs that must give an answer or an error but never a panic.

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::median::{Candidates, median};
use super::newton::Cholesky6;
use super::passes::{gradient_pass, newton_pass, plain_sums, squared_residuals};
use super::*;

/// Noisy frames of a parabola with a few 5 cm outliers, `n` of them.
fn frames(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut normal = || -> f64 { StandardNormal.sample(&mut rng) };
    let (mut t, mut x, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let ti = 0.2 + i as f64 * 1e-3;
        let out = if i % 37 == 5 { 0.05 } else { 0.0 };
        t.push(ti);
        x.push(0.1 - 0.4 * ti + 0.003 * normal() + out);
        y.push(0.05 + 2.5 * ti - 4.905 * ti * ti + 0.003 * normal() - out);
    }
    (t, x, y)
}

fn centred(t: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let c = 0.5 * (t[0] + t[t.len() - 1]);
    let tau: Vec<f64> = t.iter().map(|t| t - c).collect();
    let tau2 = tau.iter().map(|t| t * t).collect();
    (tau, tau2)
}

const BETA: Coefficients = [[0.02, -0.41, 0.01], [0.55, 0.05, -4.9]];

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale.max(1.0)
}

#[test]
fn passes_equal_one_frame_at_a_time_sums() {
    for n in [1, 2, 7, 40, 41] {
        let (t, x, y) = frames(n, n as u64);
        let (tau, tau2) = centred(&t);
        let fr = Frames {
            tau: &tau,
            tau2: &tau2,
            x: &x,
            y: &y,
        };
        let k = 1.0 / (0.014f64 * 0.014);
        let mut r2 = vec![0.0; n];
        let mut hw = vec![0.0; 3 * n];
        squared_residuals(&fr, &BETA, &mut r2);
        let g = gradient_pass(&fr, &BETA, k);
        let (g_full, jac) = newton_pass(&fr, &BETA, k, &mut hw);
        // The reference: each frame's terms summed one after the other.
        let mut g_ref = [[0.0; 3]; 2];
        let mut h_ref = [[0.0; 5]; 3];
        for i in 0..n {
            let (dx, dy) = fr.residual(&BETA, i);
            let s = dx * dx + dy * dy;
            assert_eq!(r2[i].to_bits(), s.to_bits(), "n {n} frame {i}");
            let q = (1.0 - s * k).max(0.0);
            let (w, w2) = (q * q, -4.0 * q * k);
            let c = [w + w2 * dx * dx, w + w2 * dy * dy, w2 * dx * dy];
            let a = [1.0, tau[i], tau2[i]];
            for m in 0..3 {
                g_ref[0][m] += w * dx * a[m];
                g_ref[1][m] += w * dy * a[m];
            }
            for (h, c) in h_ref.iter_mut().zip(c) {
                for (m, h) in h.iter_mut().enumerate() {
                    *h += c * tau[i].powi(m as i32);
                }
            }
        }
        for axis in 0..2 {
            for m in 0..3 {
                assert!(close(g[axis][m], g_ref[axis][m], 1e-3), "n {n}");
                assert_eq!(g[axis][m].to_bits(), g_full[axis][m].to_bits());
            }
        }
        for (h, h_ref) in jac.moments.iter().zip(&h_ref) {
            for (a, b) in h.iter().zip(h_ref) {
                assert!(close(*a, *b, n as f64), "n {n}: {a} vs {b}");
            }
        }
        // The plain sums, against FitSums::add frame by frame in the same centred time.
        let mut sums_ref = FitSums::new(0.0);
        for i in 0..n {
            sums_ref.add(tau[i], x[i], y[i], 1.0);
        }
        let sums = plain_sums(&fr);
        for (a, b) in sums.moments.iter().zip(&sums_ref.moments) {
            assert!(close(*a, *b, n as f64), "n {n}: {a} vs {b}");
        }
        for (a, b) in sums.xy.iter().flatten().zip(sums_ref.xy.iter().flatten()) {
            assert!(close(*a, *b, n as f64), "n {n}: {a} vs {b}");
        }
    }
}

#[test]
fn median_is_exact_whatever_its_band() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let mut s = Candidates::with_capacity(401);
    for trial in 0..400 {
        let n = 1 + trial % 401;
        let r2: Vec<f64> = (0..n)
            .map(|i| {
                // Ties too: every seventh value repeats the one before.
                let v: f64 = rng.random_range(0.0..1e-5);
                if i % 7 == 6 { 1e-5 } else { v }
            })
            .collect();
        let mut sorted = r2.clone();
        sorted.sort_by(f64::total_cmp);
        let exact = sorted[n / 2];
        // Bands that hold it, miss it below or above, are empty or inverted.
        let guess = exact * rng.random_range(0.5..1.5);
        for (lo, hi) in [
            (0.9 * guess, 1.1 * guess),
            (0.0, 1e-7 * exact),
            (2.0 * exact, 3.0 * exact),
            (guess, guess),
            (1.1 * guess, 0.9 * guess),
            (f64::NAN, f64::NAN),
        ] {
            let m = median(&r2, lo, hi, &mut s);
            assert_eq!(m.to_bits(), exact.to_bits(), "n {n} band [{lo}, {hi}]");
        }
    }
    assert!(median(&[], 0.0, 1.0, &mut s).is_nan());
}

#[test]
fn cholesky_solves_like_nalgebra() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for _ in 0..50 {
        let a = nalgebra::Matrix6::<f64>::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let h = a * a.transpose() + nalgebra::Matrix6::identity() * 0.1;
        let b: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let hh: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| h[(i, j)]));
        let ours = Cholesky6::new(&hh).unwrap().solve(b);
        let theirs = h.cholesky().unwrap().solve(&nalgebra::Vector6::from(b));
        for (a, b) in ours.iter().zip(theirs.iter()) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0));
        }
    }
    let singular = [[1.0; 6]; 6];
    assert!(Cholesky6::new(&singular).is_none());
    let mut nan = [[0.0; 6]; 6];
    (0..6).for_each(|i| nan[i][i] = f64::NAN);
    assert!(Cholesky6::new(&nan).is_none());
}

#[test]
fn result_does_not_depend_on_the_scratch() {
    // The first median guess comes from the last fit: the answer must not.
    let (t, x, y) = frames(293, 4);
    let fit = |guess: f64| {
        let mut s = RobustScratch::with_capacity(t.len());
        s.last_median = guess;
        robust_fit(&t, &x, &y, &mut s).unwrap()
    };
    let reference = fit(0.0);
    for guess in [1e-12, 1e-5, 1.4e-5, 2e-5, 1.0, f64::NAN] {
        assert_eq!(
            format!("{:?}", fit(guess)),
            format!("{reference:?}"),
            "{guess}"
        );
    }
}

#[test]
fn odd_inputs_give_an_answer_or_an_error_not_a_panic() {
    let check = |t: &[f64], x: &[f64], y: &[f64]| {
        let mut s = RobustScratch::with_capacity(t.len());
        let r = robust_fit(t, x, y, &mut s);
        if let Ok(f) = r {
            assert!(f.x.iter().chain(&f.y).all(|v| v.is_finite()));
        }
    };
    let (t, x, y) = frames(100, 1);
    // Exact frames (zero scale), constant frames, half outliers, NaN and huge values.
    let exact: Vec<f64> = t.iter().map(|t| 0.3 - 4.9 * t * t).collect();
    check(&t, &exact, &exact);
    check(&t, &vec![0.2; 100], &vec![0.3; 100]);
    let half: Vec<f64> = y
        .iter()
        .enumerate()
        .map(|(i, v)| if i % 2 == 0 { v + 0.3 } else { *v })
        .collect();
    check(&t, &x, &half);
    let mut bad = y.clone();
    bad[50] = f64::NAN;
    check(&t, &x, &bad);
    bad[50] = 1e300;
    check(&t, &x, &bad);
    check(&t[..3], &x[..3], &y[..3]);
    check(&[0.1; 5], &x[..5], &y[..5]);
    assert_eq!(
        robust_fit(&[], &[], &[], &mut RobustScratch::default()),
        Err(FitFailure::BadFit)
    );
}
