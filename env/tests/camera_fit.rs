//! The camera's least-squares fit recovers the apex of a drag-free flight to 1e-9 m when
//! the camera is noiseless (SPEC §6).

use throwlab_env::{ArmCommand, EnvConfig, NoisePreset, ThrowEnv, ThrowStatus};

#[test]
fn noiseless_camera_recovers_the_drag_free_apex() {
    for preset in [NoisePreset::Paper, NoisePreset::Ideal] {
        let mut c = EnvConfig::preset(preset);
        c.sim.air.density = 0.0;
        c.sim.camera.noise_std = 0.0;
        let mut env = ThrowEnv::new(c).unwrap();
        env.reset(Some(5));
        for cmd in [
            ArmCommand::new(-2400.0, 184.0, -0.1),
            ArmCommand::new(-2000.0, 220.0, -0.3),
        ] {
            let r = env.step(cmd).unwrap().report;
            assert_eq!(r.status, ThrowStatus::Measured);
            let rel = r.release.unwrap();
            let g = 9.81;
            let ta = rel.velocity[1] / g;
            let exact = [
                rel.position[0] + rel.velocity[0] * ta,
                rel.position[1] + rel.velocity[1] * ta - 0.5 * g * ta * ta,
            ];
            let m = r.measured_apex.unwrap();
            let t = r.true_apex.unwrap();
            for k in 0..2 {
                assert!(
                    (m[k] - exact[k]).abs() < 1e-9,
                    "{preset}: measured {m:?} exact {exact:?}"
                );
                assert!(
                    (t[k] - exact[k]).abs() < 1e-9,
                    "{preset}: true {t:?} exact {exact:?}"
                );
            }
            assert!(r.camera_frames >= 250, "{} frames", r.camera_frames);
        }
    }
}

#[test]
fn camera_noise_moves_the_measurement_but_not_the_true_apex() {
    let mut env = ThrowEnv::new(EnvConfig::preset(NoisePreset::NoisyCamera)).unwrap();
    env.reset(Some(9));
    let r = env
        .step(ArmCommand::new(-2400.0, 184.0, -0.1))
        .unwrap()
        .report;
    let (m, t) = (r.measured_apex.unwrap(), r.true_apex.unwrap());
    let d = (m[0] - t[0]).hypot(m[1] - t[1]);
    assert!(d > 1e-6 && d < 3e-3, "measured-true distance {d}");
    // 2 % drop-outs: fewer than the 301 frames of a full window
    assert!(r.camera_frames < 301);
}

/// Measured apexes of `n` throws of one command with only the camera random (nominal μ and
/// placement), with or without per-frame noise.
fn camera_only_apexes(per_frame_noise: bool, n: usize) -> Vec<[f64; 2]> {
    let mut c = EnvConfig::preset(NoisePreset::Paper);
    c.sim.friction.mu_std = 0.0;
    c.sim.object.placement_std = 0.0;
    c.sim.camera.per_frame_noise = per_frame_noise;
    c.max_throws = n as u32;
    let mut env = ThrowEnv::new(c).unwrap();
    env.reset(Some(if per_frame_noise { 11 } else { 12 }));
    (0..n)
        .map(|_| {
            env.step(ArmCommand::new(-2400.0, 184.0, -0.1))
                .unwrap()
                .report
                .measured_apex
                .unwrap()
        })
        .collect()
}

fn mean_and_sd(v: &[[f64; 2]], k: usize) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().map(|a| a[k]).sum::<f64>() / n;
    let var = v.iter().map(|a| (a[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn sufficient_statistics_noise_has_the_distribution_of_per_frame_noise() {
    // 3000 throws each: the sd estimates have a relative error of about 1.3 %, so the
    // 8 % band is six standard errors wide, and a wrong covariance (a missing factor, a
    // transposed Cholesky factor) moves the ratio far outside it.
    let n = 3000;
    let sums = camera_only_apexes(false, n);
    let frames = camera_only_apexes(true, n);
    for k in 0..2 {
        let (m_s, sd_s) = mean_and_sd(&sums, k);
        let (m_f, sd_f) = mean_and_sd(&frames, k);
        let ratio = sd_s / sd_f;
        assert!(
            (0.92..1.08).contains(&ratio),
            "axis {k}: sd {sd_s:e} (sums) vs {sd_f:e} (frames)"
        );
        let se = (sd_s * sd_s / n as f64 + sd_f * sd_f / n as f64).sqrt();
        assert!(
            (m_s - m_f).abs() < 5.0 * se,
            "axis {k}: mean {m_s} vs {m_f} (se {se:e})"
        );
        // The camera alone spreads the apex by about 0.1 mm (docs/site/noise-floor.md).
        assert!(sd_s > 2e-5 && sd_s < 5e-4, "axis {k}: sd {sd_s:e}");
    }
}

#[test]
fn traced_frames_refit_to_the_reported_apex_and_carry_the_camera_noise() {
    let mut c = EnvConfig::preset(NoisePreset::Paper);
    c.max_throws = 10;
    let mut traced = ThrowEnv::new(c.clone()).unwrap();
    let mut plain = ThrowEnv::new(c).unwrap();
    traced.reset(Some(77));
    plain.reset(Some(77));
    let mut trace = throwlab_env::ThrowTrace::default();
    for k in 0..5 {
        let cmd = ArmCommand::new(-2400.0 - 50.0 * f64::from(k), 184.0, -0.1);
        let t = traced.step_traced(cmd, &mut trace).unwrap();
        let p = plain.step(cmd).unwrap();
        // A trace changes nothing: same report, same random stream for the next throw.
        assert_eq!(format!("{:?}", t.report), format!("{:?}", p.report));
        let apex = t.report.measured_apex.unwrap();
        // Refit the traced frames by plain least squares.
        let frames = &trace.camera_frames;
        assert_eq!(frames.len(), t.report.camera_frames as usize);
        let t0 = frames.iter().map(|f| f[0]).sum::<f64>() / frames.len() as f64;
        let mut m = nalgebra::Matrix3::<f64>::zeros();
        let mut rx = nalgebra::Vector3::<f64>::zeros();
        let mut ry = nalgebra::Vector3::<f64>::zeros();
        for f in frames {
            let a = nalgebra::Vector3::new(1.0, f[0] - t0, (f[0] - t0).powi(2));
            m += a * a.transpose();
            rx += a * f[1];
            ry += a * f[2];
        }
        let chol = m.cholesky().unwrap();
        let (bx, by) = (chol.solve(&rx), chol.solve(&ry));
        let ts = -by[1] / (2.0 * by[2]);
        let refit = [
            bx[0] + ts * (bx[1] + ts * bx[2]),
            by[0] + ts * (by[1] + ts * by[2]),
        ];
        assert!(
            (refit[0] - apex[0]).abs() < 1e-9 && (refit[1] - apex[1]).abs() < 1e-9,
            "refit {refit:?} reported {apex:?}"
        );
        // The residuals about the fit scatter like the 1 mm camera noise.
        let r2: f64 = frames
            .iter()
            .map(|f| {
                let tau = f[0] - t0;
                (f[1] - (bx[0] + tau * (bx[1] + tau * bx[2]))).powi(2)
                    + (f[2] - (by[0] + tau * (by[1] + tau * by[2]))).powi(2)
            })
            .sum();
        let sd = (r2 / (2.0 * frames.len() as f64 - 6.0)).sqrt();
        assert!((0.9e-3..1.1e-3).contains(&sd), "residual sd {sd:e}");
    }
}
