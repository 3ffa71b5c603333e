//! The paper's throwing model (SPEC §9; paper eq. 1–16).
//!
//! The arm follows the cubic trajectory of eq. 1–3,
//! `θ(t) = α t³/6 + β t²/2 + θs`, `θ̇(t) = α t²/2 + β t`, `θ̈(t) = α t + β`,
//! and the object leaves the arm at the throwing time `t_t` where the throwing condition
//! `h_T(u) = 0` of eq. 10 holds. The trajectory parameter is `u = (α, β, θs, t_t)` [eq. 8].
//!
//! * [`apex`] is the model apex `f(u)` [eq. 7, 9] in the ballistic form of SPEC §9 (the
//!   paper's typesetting squares the first factor, which is dimensionally wrong):
//!   `v = l θ̇t`, `ta = v cos θt / g`, `x_m = l cos θt − v sin θt · ta`,
//!   `y_m = l sin θt + v cos θt · ta − g ta²/2`.
//! * [`throwing_condition`] is `h_T(u)` [eq. 10] per unit mass (m/s²).
//! * [`actuator_rows`] is the actuator region `h_M(u) ≤ 0` [eq. 4, 5, 12, 14, 15] plus our
//!   rows `t_min ≤ t_t ≤ −2β/α` \[ours\].
//!
//! All model functions are generic over [`num_dual::DualNum`] so that gradients, Jacobians
//! and Hessians come from automatic differentiation (`f64` itself is a `DualNum`).

mod first_root;

use num_dual::DualNum;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use throwlab_env::{ActuatorLimits, SimConfig};

/// Error returned by [`ModelParams::validate`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter is not a finite positive number.
    #[error("model parameter `{field}` = {value:?} must be finite and > 0; fix the configuration")]
    NotPositive {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The friction coefficient is negative or not finite.
    #[error("model parameter `mu` = {0} must be finite and >= 0; fix the configuration")]
    BadFriction(f64),
}

/// Parameters of the throwing model: the nominal robot a model-based learner believes in.
/// `Default` is [`ModelParams::nominal`] of the default [`SimConfig`], the paper's robot
/// [paper, §IV-B]: every value is the simulator's, written once in `throwlab_env::config`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelParams {
    /// Arm radius `l` (m): distance from the joint axis to the object (`arm.radius`).
    pub l: f64,
    /// Gravitational acceleration `g` (m/s²) (`gravity`).
    pub g: f64,
    /// Nominal friction coefficient `μ` between object and arm wall (–)
    /// (`friction.mu_nominal`).
    pub mu: f64,
    /// Maximum motor torque `τmax` (N m) (`motor.torque_max`).
    pub tau_max: f64,
    /// Maximum motor speed `θ̇max` (rad/s) (`motor.speed_max`).
    pub theta_dot_max: f64,
    /// Total moment of inertia `I` of arm and rotor (kg m²) (`arm.inertia`).
    pub inertia: f64,
}

impl Default for ModelParams {
    fn default() -> Self {
        Self::nominal(&SimConfig::default())
    }
}

/// Margins that turn the strict inequalities of h_M into `≤` rows \[ours\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ActuatorMargins {
    /// Upper bound on α (rad/s³) replacing α < 0 [eq. 5]. Default −1.
    pub alpha_max: f64,
    /// Lower bound on β (rad/s²) replacing β > 0 [eq. 6, 12]. Default 1.
    pub beta_min: f64,
    /// Margin (rad) on −π/2 < θs < 0 [eq. 4]: `−π/2 + m ≤ θs ≤ −m`. Default 1e-3.
    pub theta_s_margin: f64,
    /// Lower bound on the throwing time t_t (s) replacing t_t > 0 \[ours\]. Default 1e-3.
    pub t_min: f64,
}

impl Default for ActuatorMargins {
    fn default() -> Self {
        Self {
            alpha_max: -1.0,
            beta_min: 1.0,
            theta_s_margin: 1e-3,
            t_min: 1e-3,
        }
    }
}

/// Number of h_M rows returned by [`actuator_rows`]: 8 with the actuator limits, 6 without.
pub const fn actuator_row_count(with_actuator_limits: bool) -> usize {
    if with_actuator_limits { 8 } else { 6 }
}

impl ModelParams {
    /// Checks that every parameter is finite and positive (μ may be 0).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (field, value) in [
            ("l", self.l),
            ("g", self.g),
            ("tau_max", self.tau_max),
            ("theta_dot_max", self.theta_dot_max),
            ("inertia", self.inertia),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError::NotPositive { field, value });
            }
        }
        if !(self.mu.is_finite() && self.mu >= 0.0) {
            return Err(ModelError::BadFriction(self.mu));
        }
        Ok(())
    }

    /// The model of the robot `config` describes, with its nominal values: the arm
    /// radius, gravity, nominal μ, motor limits and inertia. What the paper's model leaves
    /// out (servo, gravity load, joint friction, drag, the object's offset) is the
    /// reality gap the learners must learn.
    pub fn nominal(config: &SimConfig) -> Self {
        let limits = config.actuator_limits();
        Self {
            l: config.arm.radius,
            g: config.gravity,
            mu: config.friction.mu_nominal,
            tau_max: limits.torque_max,
            theta_dot_max: limits.speed_max,
            inertia: limits.inertia,
        }
    }

    /// The actuator region's limits τmax, θ̇max, I [eq. 12, 14].
    pub fn actuator_limits(&self) -> ActuatorLimits {
        ActuatorLimits {
            torque_max: self.tau_max,
            speed_max: self.theta_dot_max,
            inertia: self.inertia,
        }
    }

    /// Largest admissible initial acceleration `τmax / I` (rad/s²) [eq. 12].
    pub fn beta_max(&self) -> f64 {
        self.actuator_limits().beta_max()
    }

    /// Throwing condition h_T along the command `(α, β, θs)` at time `t` (m/s²) [eq. 10].
    pub fn throwing_condition_at(&self, alpha: f64, beta: f64, theta_s: f64, t: f64) -> f64 {
        throwing_condition(self, &[alpha, beta, theta_s, t])
    }

    /// The model apex (m) of the command `(α, β, θs)` released at its first root of h_T,
    /// i.e. `f(α, β, θs, first_release_time(α, β, θs))` [eq. 7, 10].
    pub fn model_apex_of_command(&self, alpha: f64, beta: f64, theta_s: f64) -> Option<[f64; 2]> {
        let t = self.first_release_time(alpha, beta, theta_s)?;
        let a = apex(self, &[alpha, beta, theta_s, t]);
        (a[0].is_finite() && a[1].is_finite()).then_some(a)
    }
}

/// Most halvings of [`ModelParams::first_release_time`]'s bisection \[ours\]: 200 take a
/// bracket of up to 1e48 s down to 1e-12 s; a search in a wider bracket stops at the cap
/// (or earlier, at adjacent floats) instead of looping.
pub const MAX_BISECTIONS: u32 = 200;

/// Arm angle θ(t) (rad) [eq. 1].
pub fn theta<D: DualNum<Primitive = f64>>(alpha: &D, beta: &D, theta_s: &D, t: &D) -> D {
    let t2 = t.clone() * t;
    alpha.clone() * &t2 * t / 6.0 + beta.clone() * &t2 * 0.5 + theta_s
}

/// Arm angular velocity θ̇(t) (rad/s) [eq. 2].
pub fn theta_dot<D: DualNum<Primitive = f64>>(alpha: &D, beta: &D, t: &D) -> D {
    alpha.clone() * t * t * 0.5 + beta.clone() * t
}

/// Arm angular acceleration θ̈(t) (rad/s²) [eq. 3].
pub fn theta_ddot<D: DualNum<Primitive = f64>>(alpha: &D, beta: &D, t: &D) -> D {
    alpha.clone() * t + beta
}

/// Release state `(θt, θ̇t, θ̈t)` of `u = (α, β, θs, t_t)` [eq. 1–3, 8].
pub fn release_state<D: DualNum<Primitive = f64>>(u: &[D; 4]) -> (D, D, D) {
    let [alpha, beta, theta_s, t] = u;
    (
        theta(alpha, beta, theta_s, t),
        theta_dot(alpha, beta, t),
        theta_ddot(alpha, beta, t),
    )
}

/// Apex `(x_m, y_m)` (m) of a ballistic flight released from the arm tip at angle `θt`
/// with angular speed `θ̇t` [eq. 7, ballistic form of SPEC §9].
pub fn apex_from_release<D: DualNum<Primitive = f64>>(
    p: &ModelParams,
    theta_t: &D,
    theta_dot_t: &D,
) -> [D; 2] {
    let (s, c) = (theta_t.sin(), theta_t.cos());
    let v = theta_dot_t.clone() * p.l;
    let ta = v.clone() * &c / p.g;
    let x = c.clone() * p.l - v.clone() * &s * &ta;
    let y = s * p.l + v * c * &ta - ta.clone() * &ta * (0.5 * p.g);
    [x, y]
}

/// Model apex `f(u)` (m) [eq. 7, 9].
pub fn apex<D: DualNum<Primitive = f64>>(p: &ModelParams, u: &[D; 4]) -> [D; 2] {
    let (th, thd, _) = release_state(u);
    apex_from_release(p, &th, &thd)
}

/// Throwing condition per unit mass,
/// `h_T(u) = l θ̈t + g cos θt + μ (l θ̇t² − g sin θt)` (m/s²) [eq. 10], nominal μ.
pub fn throwing_condition<D: DualNum<Primitive = f64>>(p: &ModelParams, u: &[D; 4]) -> D {
    let (th, thd, thdd) = release_state(u);
    thdd * p.l + th.cos() * p.g + (thd.clone() * &thd * p.l - th.sin() * p.g) * p.mu
}

/// Actuator region rows `h_M(u) ≤ 0` in natural units, in this order:
///
/// | row | expression | source |
/// |---|---|---|
/// | 0 | `α − α_max` (rad/s³) | α < 0 [eq. 5], margin \[ours\] |
/// | 1 | `β_min − β` (rad/s²) | β > 0 [eq. 6, 12], margin \[ours\] |
/// | 2 | `β − τmax/I` (rad/s²) | [eq. 12], only with limits |
/// | 3 | `α + τmax β/(2 θ̇max I)` (rad/s³) | [eq. 14], only with limits |
/// | 4 | `θs + m` (rad) | θs < 0 [eq. 4] |
/// | 5 | `−π/2 + m − θs` (rad) | θs > −π/2 [eq. 4] |
/// | 6 | `t_min − t_t` (s) | t_t > 0 \[ours\] |
/// | 7 | `−(α t_t + 2β)` (rad/s²) | t_t ≤ −2β/α for α < 0 \[ours\] |
///
/// Without the actuator limits (the ablation of paper Fig. 13–14) rows 2 and 3 are dropped
/// and the remaining rows keep their order. `out` must have
/// [`actuator_row_count`]`(with_actuator_limits)` entries; extra entries are left untouched.
pub fn actuator_rows<D: DualNum<Primitive = f64>>(
    p: &ModelParams,
    m: &ActuatorMargins,
    with_actuator_limits: bool,
    u: &[D; 4],
    out: &mut [D],
) {
    let [alpha, beta, theta_s, t] = u;
    // Written in place (no allocation: the SQP evaluates these rows every iteration).
    let mut rows = out.iter_mut();
    let mut put = |v: D| {
        if let Some(o) = rows.next() {
            *o = v;
        }
    };
    put(alpha.clone() - m.alpha_max);
    put(-beta.clone() + m.beta_min);
    if with_actuator_limits {
        put(beta.clone() - p.beta_max());
        put(alpha.clone() + beta.clone() * p.actuator_limits().speed_row_slope());
    }
    put(theta_s.clone() + m.theta_s_margin);
    put(-theta_s.clone() + (-FRAC_PI_2 + m.theta_s_margin));
    put(-t.clone() + m.t_min);
    put(-(alpha.clone() * t + beta.clone() * 2.0));
}

/// `true` when every h_M row of `u` is ≤ `tol` (natural units).
pub fn in_actuator_region(
    p: &ModelParams,
    m: &ActuatorMargins,
    with_actuator_limits: bool,
    u: &[f64; 4],
    tol: f64,
) -> bool {
    let mut rows = [0.0; 8];
    let n = actuator_row_count(with_actuator_limits);
    actuator_rows(p, m, with_actuator_limits, u, &mut rows[..n]);
    rows[..n].iter().all(|r| *r <= tol)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use num_dual::{Dual2SVec64, DualSVec64, hessian, jacobian};

    const U_CHECK: [f64; 4] = [-2400.0, 184.0, -0.1, 0.095];

    #[test]
    fn spec_check_value() {
        let p = ModelParams::default();
        let (th, thd, thdd) = release_state(&U_CHECK);
        assert!((th - 0.38735).abs() < 1e-5, "theta_t = {th}");
        assert!((thd - 6.65).abs() < 1e-9, "theta_dot_t = {thd}");
        assert!((thdd + 44.0).abs() < 1e-9, "theta_ddot_t = {thdd}");
        let a = apex(&p, &U_CHECK);
        assert!((a[0] - 0.13588).abs() < 1e-5, "x_m = {}", a[0]);
        assert!((a[1] - 0.28723).abs() < 1e-5, "y_m = {}", a[1]);
        let h = throwing_condition(&p, &U_CHECK);
        assert!((h + 1.2484).abs() < 1e-4, "h_T = {h}");
    }

    fn fd_grad(f: impl Fn(&[f64; 4]) -> f64, u: &[f64; 4], h: &[f64; 4]) -> [f64; 4] {
        let mut g = [0.0; 4];
        for i in 0..4 {
            let (mut up, mut dn) = (*u, *u);
            up[i] += h[i];
            dn[i] -= h[i];
            g[i] = (f(&up) - f(&dn)) / (2.0 * h[i]);
        }
        g
    }

    #[test]
    fn ad_matches_central_differences() {
        let p = ModelParams::default();
        let u = SVector::from(U_CHECK);
        let steps = [1e-2, 1e-4, 1e-7, 1e-7];
        // Jacobian of [x_m, y_m, h_T, h_M...]
        let (vals, jac) = jacobian(
            |v: SVector<DualSVec64<4>, 4>| {
                let uu = [v[0], v[1], v[2], v[3]];
                let a = apex(&p, &uu);
                let h = throwing_condition(&p, &uu);
                let mut rows = vec![DualSVec64::<4>::from(0.0); 8];
                actuator_rows(&p, &ActuatorMargins::default(), true, &uu, &mut rows);
                let mut out = vec![a[0], a[1], h];
                out.extend(rows);
                SVector::<DualSVec64<4>, 11>::from_vec(out)
            },
            &u,
        );
        let f_of = |k: usize| {
            move |w: &[f64; 4]| {
                let a = apex(&p, w);
                let h = throwing_condition(&p, w);
                let mut rows = [0.0; 8];
                actuator_rows(&p, &ActuatorMargins::default(), true, w, &mut rows);
                let all = [
                    a[0], a[1], h, rows[0], rows[1], rows[2], rows[3], rows[4], rows[5], rows[6],
                    rows[7],
                ];
                all[k]
            }
        };
        for k in 0..11 {
            assert!((vals[k] - f_of(k)(&U_CHECK)).abs() < 1e-14);
            let g = fd_grad(f_of(k), &U_CHECK, &steps);
            for i in 0..4 {
                let scale = 1.0 + jac[(k, i)].abs();
                assert!(
                    (jac[(k, i)] - g[i]).abs() < 1e-6 * scale,
                    "row {k} col {i}: ad {} fd {}",
                    jac[(k, i)],
                    g[i]
                );
            }
        }
        // Hessians of x_m, y_m and h_T against central differences of the AD gradient.
        for k in 0..3 {
            let (_, _, hess) = hessian(
                |v: SVector<Dual2SVec64<4>, 4>| {
                    let uu = [v[0], v[1], v[2], v[3]];
                    match k {
                        0 => apex(&p, &uu)[0],
                        1 => apex(&p, &uu)[1],
                        _ => throwing_condition(&p, &uu),
                    }
                },
                &u,
            );
            for i in 0..4 {
                let gi = |w: &[f64; 4]| {
                    let (_, j) = jacobian(
                        |v: SVector<DualSVec64<4>, 4>| {
                            let uu = [v[0], v[1], v[2], v[3]];
                            let a = apex(&p, &uu);
                            let h = throwing_condition(&p, &uu);
                            SVector::<DualSVec64<4>, 3>::from([a[0], a[1], h])
                        },
                        &SVector::from(*w),
                    );
                    j[(k, i)]
                };
                let g = fd_grad(gi, &U_CHECK, &steps);
                for j in 0..4 {
                    let scale = 1.0 + hess[(i, j)].abs();
                    assert!(
                        (hess[(i, j)] - g[j]).abs() < 1e-5 * scale,
                        "hess {k} ({i},{j}): ad {} fd {}",
                        hess[(i, j)],
                        g[j]
                    );
                }
            }
        }
    }

    #[test]
    fn first_release_time_is_first_root() {
        let p = ModelParams::default();
        let t = p.first_release_time(-2400.0, 184.0, -0.1).expect("release");
        let h = p.throwing_condition_at(-2400.0, 184.0, -0.1, t);
        assert!(h.abs() < 1e-8, "h_T(t) = {h}");
        assert!(t > 0.0 && t <= 2.0 * 184.0 / 2400.0);
        for k in 0..1000 {
            let s = t * k as f64 / 1000.0;
            assert!(p.throwing_condition_at(-2400.0, 184.0, -0.1, s) > 0.0);
        }
        let a = p.model_apex_of_command(-2400.0, 184.0, -0.1).expect("apex");
        assert!(a[0].is_finite() && a[1].is_finite());
    }

    #[test]
    fn first_release_time_rejects_bad_commands() {
        let p = ModelParams::default();
        assert_eq!(p.first_release_time(1.0, 184.0, -0.1), None);
        assert_eq!(p.first_release_time(-2400.0, -1.0, -0.1), None);
        assert_eq!(p.first_release_time(f64::NAN, 184.0, -0.1), None);
        // Too weak to ever lift off before the arm stops.
        assert_eq!(p.first_release_time(-1.0, 1e-3, -0.1), None);
    }

    #[test]
    fn actuator_rows_ablation_drops_limit_rows() {
        let p = ModelParams::default();
        let m = ActuatorMargins::default();
        let mut with = [0.0; 8];
        let mut without = [0.0; 6];
        actuator_rows(&p, &m, true, &U_CHECK, &mut with);
        actuator_rows(&p, &m, false, &U_CHECK, &mut without);
        assert_eq!(&with[..2], &without[..2]);
        assert_eq!(&with[4..], &without[2..]);
        assert!(in_actuator_region(&p, &m, true, &U_CHECK, 0.0));
        assert!(!in_actuator_region(
            &p,
            &m,
            true,
            &[-100.0, 230.0, -0.1, 0.05],
            0.0
        ));
        assert!(in_actuator_region(
            &p,
            &m,
            false,
            &[-100.0, 230.0, -0.1, 0.05],
            0.0
        ));
    }

    #[test]
    fn params_validate() {
        assert!(ModelParams::default().validate().is_ok());
        let p = ModelParams {
            l: -1.0,
            ..ModelParams::default()
        };
        assert!(p.validate().is_err());
        let p = ModelParams {
            mu: f64::NAN,
            ..ModelParams::default()
        };
        assert!(p.validate().is_err());
    }
}
