//! The robust (Tukey re-weighted) apex fit against a plain reference implementation of
//! the re-weighting (the scale from a full median selection at the plain fit, held fixed;
//! four passes per iteration): the same apex to 1e-8 m (10⁻⁶ of ε) on the frames
//! of many `noisy-camera` throws.

use throwlab_env::camera::CameraFrames;
use throwlab_env::{ArmCommand, EnvConfig, NoisePreset, ThrowEnv, ThrowTrace};

/// The reference robust fit: weighted least squares in the time centred on the weighted
/// mean, Tukey biweight on the 2-d residual with the scale from its median at the plain
/// fit, until no weight moves by more than 1e-13 (at most 200 re-weightings: a
/// reference converged well past the fit's own stop). Returns the
/// apex and the number of re-weightings.
fn reference_fit(t: &[f64], x: &[f64], y: &[f64]) -> Option<([f64; 2], usize)> {
    let n = t.len();
    let mut w = vec![1.0; n];
    let fit = |w: &[f64]| -> Option<(f64, [f64; 3], [f64; 3])> {
        let sw: f64 = w.iter().sum();
        let swt: f64 = w.iter().zip(t).map(|(w, t)| w * t).sum();
        let t0 = swt / sw;
        let mut m = nalgebra::Matrix3::<f64>::zeros();
        let mut rx = nalgebra::Vector3::<f64>::zeros();
        let mut ry = nalgebra::Vector3::<f64>::zeros();
        for i in 0..n {
            let tau = t[i] - t0;
            let a = nalgebra::Vector3::new(1.0, tau, tau * tau);
            m += w[i] * a * a.transpose();
            rx += w[i] * x[i] * a;
            ry += w[i] * y[i] * a;
        }
        let chol = m.cholesky()?;
        let (a, b) = (chol.solve(&rx), chol.solve(&ry));
        Some((t0, [a[0], a[1], a[2]], [b[0], b[1], b[2]]))
    };
    let at = |f: &(f64, [f64; 3], [f64; 3]), s: f64| {
        let tau = s - f.0;
        [
            f.1[0] + tau * (f.1[1] + tau * f.1[2]),
            f.2[0] + tau * (f.2[1] + tau * f.2[2]),
        ]
    };
    let mut f = fit(&w)?;
    let residuals = |f: &(f64, [f64; 3], [f64; 3])| -> Vec<f64> {
        (0..n)
            .map(|i| {
                let p = at(f, t[i]);
                (x[i] - p[0]).hypot(y[i] - p[1])
            })
            .collect()
    };
    let mut sorted = residuals(&f);
    sorted.sort_by(f64::total_cmp);
    let c = 4.685 * (sorted[n / 2] / 1.1774).max(1e-9);
    let mut iterations = 0;
    for _ in 0..200 {
        let r = residuals(&f);
        let mut changed = false;
        for i in 0..n {
            let u = r[i] / c;
            let new = if u < 1.0 { (1.0 - u * u).powi(2) } else { 0.0 };
            changed |= (new - w[i]).abs() > 1e-13;
            w[i] = new;
        }
        iterations += 1;
        if !changed {
            break;
        }
        f = fit(&w)?;
    }
    let ts = f.0 - f.2[1] / (2.0 * f.2[2]);
    Some((at(&f, ts), iterations))
}

#[test]
fn robust_fit_matches_the_reference_re_weighting() {
    let mut c = EnvConfig::preset(NoisePreset::NoisyCamera);
    c.max_throws = 1000;
    let mut env = ThrowEnv::new(c.clone()).unwrap();
    env.reset(Some(2024));
    let camera = throwlab_env::camera::Camera::new(c.sim.camera);
    let mut trace = ThrowTrace::default();
    let mut iterations = Vec::new();
    let mut worst: f64 = 0.0;
    for k in 0..300 {
        let cmd = ArmCommand::new(-2400.0 + f64::from(k % 7) * 60.0, 184.0, -0.1);
        let report = env.step_traced(cmd, &mut trace).unwrap().report;
        let Some(apex) = report.measured_apex else {
            continue;
        };
        let fr = &trace.camera_frames;
        let t: Vec<f64> = fr.iter().map(|f| f[0]).collect();
        let x: Vec<f64> = fr.iter().map(|f| f[1]).collect();
        let y: Vec<f64> = fr.iter().map(|f| f[2]).collect();
        let (reference, its) = reference_fit(&t, &x, &y).unwrap();
        iterations.push(its);
        // The camera's fit on the same frames, directly.
        let mut frames = CameraFrames::with_capacity(fr.len());
        frames.clear(t[t.len() / 2], true);
        for i in 0..t.len() {
            frames.push(t[i], x[i], y[i]);
        }
        let direct = camera.fit(&mut frames).unwrap().apex();
        for k in 0..2 {
            worst = worst
                .max((apex[k] - reference[k]).abs())
                .max((direct[k] - reference[k]).abs());
        }
    }
    iterations.sort_unstable();
    eprintln!(
        "{} fits, re-weightings: median {} max {}; worst apex difference {worst:e} m",
        iterations.len(),
        iterations[iterations.len() / 2],
        iterations[iterations.len() - 1]
    );
    assert!(iterations.len() > 250);
    // The fit stops at a predicted 1e-9 m error in its scaled coefficients (measured worst
    // apex difference 3.7e-9 m).
    assert!(worst < 1e-8, "worst apex difference {worst:e} m");
}
