//! The arm's step in closed form (issue 28), the default [`ArmScheme::ClosedForm`]: one
//! tick costs a few dozen multiply-adds instead of the four stage evaluations of RK4.
//!
//! Within a step of length h from (θ₀, v₀) the equation of motion of SPEC §4 reads, with
//! δ = θ − θ₀, the torque share p + q e^(−s/T) of the current loop's exact response (p the
//! held command's, q its gap's, both over the inertia) and every term over the inertia,
//!
//! ```text
//! δ̈ = p + q e^(−s/T) − b δ̇ − c sign(δ̇) − G(θ₀ + δ)
//! ```
//!
//! Above the Coulomb smoothing speed sign(δ̇) is exactly ±1, and the torque share is
//! integrated exactly: that part is the zeroth-order solution δ⁰, v⁰ with
//! A = p − b v₀ − c sign(v₀) − G(θ₀) held. What remains is small over 1 ms: the change of
//! gravity G(θ₀ + δ) − G(θ₀) = −g_b δ − g_a δ²/2 + O(δ³) (g_a = G(θ₀), g_b = −G′(θ₀);
//! δ is at most about 0.01 rad in a tick) and of the viscous term, −b (v − v₀) (b is the
//! viscous coefficient over the inertia, about 0.26 /s loaded). They enter by Picard
//! iteration from δ⁰: the first pass exactly (the moments of δ⁰ and v⁰, below), and the
//! second pass's b² and b g_b terms in the velocity.
//!
//! What is left out: the second pass's g_b² and g_b b δ terms and the third pass, the δ³
//! term of gravity and the A² and lag parts of δ⁰². Against a 64-substep RK4 over this
//! module's test states (speeds 1.8–12 rad/s, loaded and unloaded arm, four torque
//! profiles) one 1 ms step is off by at most 1.4e-12 rad and 5.1e-10 rad/s; an encoder
//! count is 4.8e-7 rad. `env/tests/arm_scheme.rs` bounds what that does to whole throws.
//!
//! When the speed could come within the smoothing band during the step (the first ticks
//! from rest, a reversal), the step is RK4's ([`ArmDynamics::rk4_step_trig`]), whose stages
//! see the smoothed sign.

use super::{ArmDynamics, ArmState, COULOMB_SMOOTHING_SPEED, TorqueProfile, offset_sin_cos};
use crate::config::ArmScheme;

/// The lag response's moments over a step of length h, for the gap term q e^(−s/T):
/// `r1` = ∫₀ʰ e^(−s/T) ds, `r2` = ∫₀ʰ r1(s) ds, `m2` = ∫₀ʰ r2(s) ds, `n2` = ∫₀ʰ m2(s) ds and
/// `p2` = ∫₀ʰ s r2(s) ds. All zero for an instant current loop (no gap).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LagMoments {
    r1: f64,
    r2: f64,
    m2: f64,
    n2: f64,
    p2: f64,
}

impl LagMoments {
    const ZERO: LagMoments = LagMoments {
        r1: 0.0,
        r2: 0.0,
        m2: 0.0,
        n2: 0.0,
        p2: 0.0,
    };

    /// The moments of a lag T over h (zero when T = 0).
    pub fn new(lag: f64, h: f64) -> Self {
        if lag <= 0.0 {
            return LagMoments::ZERO;
        }
        let x = h / lag;
        // 1 − e^(−x) without cancellation.
        let one_minus_e = -(-x).exp_m1();
        let e = 1.0 - one_minus_e;
        let r1 = lag * one_minus_e;
        let r2 = lag * (h - r1);
        let m2 = lag * (0.5 * h * h - r2);
        let n2 = lag * (h * h * h / 6.0 - m2);
        // ∫ s e^(−s/T) ds over [0, h] = T² (1 − e^(−x) (1 + x)); ∫ s r1 = T (h²/2 − that).
        let s_e = lag * lag * (one_minus_e - e * x);
        let s_r1 = lag * (0.5 * h * h - s_e);
        let p2 = lag * (h * h * h / 3.0 - s_r1);
        LagMoments { r1, r2, m2, n2, p2 }
    }
}

/// The powers of a step length the closed form uses, and the lag's moments over it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepConstants {
    h: f64,
    h2_2: f64,
    h3_6: f64,
    h3_3: f64,
    h4_24: f64,
    h4_12: f64,
    h4_4: f64,
    lag: LagMoments,
}

impl StepConstants {
    /// All zero (no step).
    pub(crate) const ZERO: StepConstants = StepConstants {
        h: 0.0,
        h2_2: 0.0,
        h3_6: 0.0,
        h3_3: 0.0,
        h4_24: 0.0,
        h4_12: 0.0,
        h4_4: 0.0,
        lag: LagMoments::ZERO,
    };

    /// The constants of a step h with a current-loop lag T (0: instant).
    pub fn new(lag: f64, h: f64) -> Self {
        let h2 = h * h;
        let h3 = h2 * h;
        let h4 = h3 * h;
        StepConstants {
            h,
            h2_2: 0.5 * h2,
            h3_6: h3 / 6.0,
            h3_3: h3 / 3.0,
            h4_24: h4 / 24.0,
            h4_12: h4 / 12.0,
            h4_4: 0.25 * h4,
            lag: LagMoments::new(lag, h),
        }
    }

    /// The step length.
    #[inline]
    pub fn step(&self) -> f64 {
        self.h
    }
}

impl ArmDynamics {
    /// One step of `scheme` from `state` (with sin/cos of its angle), as
    /// [`rk4_step_trig`](Self::rk4_step_trig) returns it: the state and sin/cos of its
    /// angle. `a0` is θ̈ at the start (RK4's first stage); `constants` are those of the step
    /// length (`constants.step()`), for the current loop `torque` belongs to.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn step_trig(
        &self,
        scheme: ArmScheme,
        state: ArmState,
        sin: f64,
        cos: f64,
        a0: f64,
        torque: &TorqueProfile,
        constants: &StepConstants,
    ) -> (ArmState, f64, f64) {
        if scheme == ArmScheme::ClosedForm
            && let Some(end) = self.closed_form_step_trig(state, sin, cos, torque, constants)
        {
            return end;
        }
        self.rk4_step_trig(state, sin, cos, a0, torque, constants.step())
    }

    /// The closed-form step (module doc), or None when the speed may enter the Coulomb
    /// smoothing band |θ̇| < [`COULOMB_SMOOTHING_SPEED`] during it.
    #[inline(always)]
    pub fn closed_form_step_trig(
        &self,
        state: ArmState,
        sin: f64,
        cos: f64,
        torque: &TorqueProfile,
        k: &StepConstants,
    ) -> Option<(ArmState, f64, f64)> {
        let v0 = state.velocity;
        let sign = if v0 >= 0.0 { 1.0 } else { -1.0 };
        let ga = self.gravity_cos * cos - self.gravity_sin * sin;
        let gb = self.gravity_cos * sin + self.gravity_sin * cos;
        let b = self.viscous;
        let q = torque.gap * self.inverse_inertia;
        let a = torque.command * self.inverse_inertia - b * v0 - self.coulomb * sign - ga;
        // |v(s) − v0| ≤ |A| s + |q| r1(s) + (the corrections, far below 1e-3).
        let reach = a.abs() * k.h + q.abs() * k.lag.r1 + 1e-3;
        if v0.abs() - reach < COULOMB_SMOOTHING_SPEED {
            return None;
        }
        let l = &k.lag;
        // Moments of v⁰ − v0 = A s + q r1(s): ∫ (f0), ∫(h−s)· (f1), ∫(h−s)²/2· (f2).
        let f0 = a * k.h2_2 + q * l.r2;
        let f1 = a * k.h3_6 + q * l.m2;
        let f2 = a * k.h4_24 + q * l.n2;
        // Moments of δ⁰ = v0 s + ∫(v⁰ − v0): ∫ (d0), ∫(h−s)· (d1).
        let d0 = v0 * k.h2_2 + f1;
        let d1 = v0 * k.h3_6 + f2;
        // ∫ δ⁰² and ∫(h−s) δ⁰², from δ⁰ ≈ v0 s + A s²/2 + q r2(s) to the terms that count.
        let v0sq = v0 * v0;
        let sq0 = v0sq * k.h3_3 + v0 * (a * k.h4_4 + 2.0 * q * l.p2);
        let sq1 = v0sq * k.h4_12;
        // First Picard pass, and the second pass's b² and b g_b terms (velocity only).
        let dv = a * k.h + q * l.r1 + gb * d0 - b * f0 + 0.5 * ga * sq0 + b * (b * f1 - gb * d1);
        let dd = v0 * k.h + f0 + gb * d1 - b * f1 + 0.5 * ga * sq1;
        let (sd, cd) = offset_sin_cos(dd);
        Some((
            ArmState {
                angle: state.angle + dd,
                velocity: v0 + dv,
            },
            sin * cd + cos * sd,
            cos * cd - sin * sd,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm_dynamics::CurrentLoop;
    use crate::config::SimConfig;

    /// RK4 with `n` substeps over h: the reference the closed form is held to.
    fn rk4_fine(
        d: &ArmDynamics,
        lag: f64,
        s: ArmState,
        command: f64,
        start: f64,
        h: f64,
        n: usize,
    ) -> ArmState {
        let hs = h / n as f64;
        let cl = CurrentLoop::new(lag, hs);
        let mut state = s;
        let mut delivered = start;
        for _ in 0..n {
            let profile = cl.profile(command, delivered);
            let a0 = d.acceleration(state, profile.start());
            state = d.rk4_step(state, a0, &profile, hs);
            delivered = profile.end();
        }
        state
    }

    /// The running integral of `f` on a uniform grid of step `ds` (trapezoids).
    fn cumulative(f: &[f64], ds: f64) -> Vec<f64> {
        let mut out = vec![0.0; f.len()];
        for i in 1..f.len() {
            out[i] = out[i - 1] + 0.5 * ds * (f[i - 1] + f[i]);
        }
        out
    }

    #[test]
    fn lag_moments_match_quadrature() {
        let (lag, h) = (0.5e-3, 1e-3);
        let m = LagMoments::new(lag, h);
        let n = 100_000;
        let ds = h / n as f64;
        let s: Vec<f64> = (0..=n).map(|i| i as f64 * ds).collect();
        let e: Vec<f64> = s.iter().map(|t| (-t / lag).exp()).collect();
        let r1 = cumulative(&e, ds);
        let r2 = cumulative(&r1, ds);
        let m2 = cumulative(&r2, ds);
        let n2 = cumulative(&m2, ds);
        let sr2: Vec<f64> = s.iter().zip(&r2).map(|(t, r)| t * r).collect();
        let p2 = cumulative(&sr2, ds);
        for (name, got, want) in [
            ("r1", m.r1, r1[n]),
            ("r2", m.r2, r2[n]),
            ("m2", m.m2, m2[n]),
            ("n2", m.n2, n2[n]),
            ("p2", m.p2, p2[n]),
        ] {
            assert!(
                ((got - want) / want).abs() < 1e-8,
                "{name}: {got:e} vs {want:e}"
            );
        }
        assert_eq!(LagMoments::new(0.0, h), LagMoments::default());
    }

    #[test]
    fn closed_form_step_is_within_its_error_budget_of_a_fine_rk4() {
        let c = SimConfig::default();
        let lag = c.motor.torque_lag;
        let h = c.servo.control_period;
        let k = StepConstants::new(lag, h);
        let cl = CurrentLoop::new(lag, h);
        let loaded = ArmDynamics::loaded(&c, 0.25, 0.025);
        let mut worst = (0.0f64, 0.0f64);
        for (i, &angle) in [-1.2, -0.4, 0.0, 0.5, 1.4].iter().enumerate() {
            for &velocity in &[1.8, 4.0, 7.0, -3.0, 12.0] {
                for &(command, start) in &[(15.0, 2.0), (-18.0, 10.0), (3.0, 3.0), (0.0, -12.0)] {
                    for d in [loaded, ArmDynamics::unloaded(&c)] {
                        let s = ArmState { angle, velocity };
                        let profile = cl.profile(command, start);
                        let (sin, cos) = angle.sin_cos();
                        let Some((end, s1, c1)) =
                            d.closed_form_step_trig(s, sin, cos, &profile, &k)
                        else {
                            panic!("case {i}: {s:?} should be above the smoothing band");
                        };
                        let r = rk4_fine(&d, lag, s, command, start, h, 64);
                        worst.0 = worst.0.max((end.angle - r.angle).abs());
                        worst.1 = worst.1.max((end.velocity - r.velocity).abs());
                        assert!((s1 - end.angle.sin()).abs() < 1e-15);
                        assert!((c1 - end.angle.cos()).abs() < 1e-15);
                    }
                }
            }
        }
        eprintln!("worst: {:e} rad, {:e} rad/s", worst.0, worst.1);
        // Measured: 1.4e-12 rad and 5.1e-10 rad/s (the module doc's figures).
        assert!(worst.0 < 5e-12, "angle off by {:e} rad", worst.0);
        assert!(worst.1 < 2e-9, "velocity off by {:e} rad/s", worst.1);
    }

    #[test]
    fn near_rest_the_closed_form_declines_and_the_step_is_rk4s() {
        let c = SimConfig::default();
        let h = c.servo.control_period;
        let k = StepConstants::new(c.motor.torque_lag, h);
        let cl = CurrentLoop::new(c.motor.torque_lag, h);
        let d = ArmDynamics::unloaded(&c);
        let s = ArmState {
            angle: -0.1,
            velocity: 1.05,
        };
        let profile = cl.profile(18.0, 0.0);
        let (sin, cos) = s.angle.sin_cos();
        assert!(d.closed_form_step_trig(s, sin, cos, &profile, &k).is_none());
        let a0 = d.acceleration(s, profile.start());
        let rk4 = d.rk4_step_trig(s, sin, cos, a0, &profile, h);
        let got = d.step_trig(ArmScheme::ClosedForm, s, sin, cos, a0, &profile, &k);
        assert_eq!(got.0, rk4.0);
        assert_eq!(
            d.step_trig(ArmScheme::Rk4, s, sin, cos, a0, &profile, &k).0,
            rk4.0
        );
    }
}
