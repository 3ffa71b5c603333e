//! The arm's desired trajectory: the paper's cubic [paper, eq. 1–3] and its mirrored return
//! (SPEC §3).
//!
//! θd(t) = α t³/6 + β t²/2 + θs, θ̇d(t) = α t²/2 + β t, θ̈d(t) = α t + β for
//! 0 ≤ t ≤ t_stop = −2β/α. The return is the mirror image about t_stop:
//! θd(t) = θd(2 t_stop − t), θ̇d(t) = −θ̇d(2 t_stop − t), θ̈d(t) = θ̈d(2 t_stop − t), and after
//! 2 t_stop the arm holds θs. Before t = 0 the arm holds θs too.

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use crate::error::ActionError;

/// The raw command u_cmd = (α, β, θs) [paper, eq. 1–6].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmCommand {
    /// Jerk α, rad/s³; must be < 0 [paper, eq. 5].
    pub alpha: f64,
    /// Initial angular acceleration β, rad/s²; must be > 0 [paper, eq. 6].
    pub beta: f64,
    /// Start angle θs, rad; must satisfy −π/2 < θs < 0 [paper, eq. 4].
    pub theta_s: f64,
}

/// The actuator region h_M of the nominal robot [paper, eq. 12, 14] (SPEC §9): the commands
/// whose cubic the motor can follow, β ≤ τmax/I (the initial acceleration within the
/// torque) and α + τmax β/(2 θ̇max I) ≤ 0 (the peak speed −β²/(2α) within θ̇max at that
/// acceleration). The domain rows (α < 0, β > 0, −π/2 < θs < 0) are
/// [`ArmCommand::validate`]'s. The one place these two rows are written: the simulator's
/// violation flag, the model's constraint rows, the learners' feasible sets and the
/// figures' shaded region all use it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActuatorLimits {
    /// Maximum motor torque τmax, N m.
    pub torque_max: f64,
    /// Maximum motor speed θ̇max, rad/s.
    pub speed_max: f64,
    /// Total inertia I of arm and rotor, kg m².
    pub inertia: f64,
}

impl ActuatorLimits {
    /// Largest admissible initial acceleration τmax/I, rad/s² [paper, eq. 12].
    #[inline]
    pub fn beta_max(&self) -> f64 {
        self.torque_max / self.inertia
    }

    /// The slope k of the speed row α + k β ≤ 0, k = τmax/(2 θ̇max I), 1/s [paper, eq. 14].
    #[inline]
    pub fn speed_row_slope(&self) -> f64 {
        self.torque_max / (2.0 * self.speed_max * self.inertia)
    }

    /// Whether `command` lies inside both rows (boundaries included).
    #[inline]
    pub fn admits(&self, command: &ArmCommand) -> bool {
        command.beta <= self.beta_max()
            && command.alpha + self.speed_row_slope() * command.beta <= 0.0
    }
}

/// Desired angle, speed and acceleration at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesiredState {
    /// θd, rad.
    pub angle: f64,
    /// θ̇d, rad/s.
    pub velocity: f64,
    /// θ̈d, rad/s².
    pub acceleration: f64,
}

impl ArmCommand {
    /// The SPEC's check command (α, β, θs) = (−2400 rad/s³, 184 rad/s², −0.1 rad) (SPEC §3,
    /// with t_t = 0.095 s: apex ≈ (0.136, 0.287) m, eq. 1–7): inside the actuator region
    /// with limits, so every learner's last-resort fallback.
    pub const SPEC_CHECK: ArmCommand = ArmCommand::new(-2400.0, 184.0, -0.1);

    /// A command from its three components (not validated; see [`ArmCommand::validate`]).
    pub const fn new(alpha: f64, beta: f64, theta_s: f64) -> Self {
        ArmCommand {
            alpha,
            beta,
            theta_s,
        }
    }

    /// Checks the domain of SPEC §3 and names the first offending field.
    pub fn validate(&self) -> Result<(), ActionError> {
        for (field, value) in [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("theta_s", self.theta_s),
        ] {
            if !value.is_finite() {
                return Err(ActionError::NonFinite { field, value });
            }
        }
        if self.alpha >= 0.0 {
            return Err(ActionError::OutOfRange {
                field: "alpha",
                value: self.alpha,
                requirement: "alpha must be < 0 (rad/s^3) [paper, eq. 5]",
            });
        }
        if self.beta <= 0.0 {
            return Err(ActionError::OutOfRange {
                field: "beta",
                value: self.beta,
                requirement: "beta must be > 0 (rad/s^2) [paper, eq. 6]",
            });
        }
        if !(self.theta_s > -FRAC_PI_2 && self.theta_s < 0.0) {
            return Err(ActionError::OutOfRange {
                field: "theta_s",
                value: self.theta_s,
                requirement: "theta_s must satisfy -pi/2 < theta_s < 0 (rad) [paper, eq. 4]",
            });
        }
        // Guard the derived quantities too: a tiny |alpha| with a huge beta would give an
        // infinite stop time, which no simulation can reach.
        let t_stop = self.stop_time();
        if !t_stop.is_finite() || t_stop > MAX_STOP_TIME {
            return Err(ActionError::OutOfRange {
                field: "alpha",
                value: self.alpha,
                requirement: "the stop time -2 beta/alpha must be at most 10 s",
            });
        }
        Ok(())
    }

    /// t_stop = −2β/α: the arm comes to rest at its highest angle, s.
    pub fn stop_time(&self) -> f64 {
        -2.0 * self.beta / self.alpha
    }

    /// Peak desired speed −β²/(2α) at t = −β/α, rad/s.
    pub fn peak_speed(&self) -> f64 {
        -self.beta * self.beta / (2.0 * self.alpha)
    }

    /// The outgoing cubic, eq. 1–3, at any t (no mirroring).
    #[inline]
    pub fn cubic(&self, t: f64) -> DesiredState {
        DesiredState {
            angle: self.alpha * t * t * t * (1.0 / 6.0) + self.beta * t * t * 0.5 + self.theta_s,
            velocity: self.alpha * t * t * 0.5 + self.beta * t,
            acceleration: self.alpha * t + self.beta,
        }
    }

    /// The desired state at time t since the start of the command, with the hold before
    /// t = 0, the mirrored return and the hold after 2 t_stop.
    #[inline]
    pub fn desired(&self, t: f64) -> DesiredState {
        self.desired_with_stop_time(t, self.stop_time())
    }

    /// [`ArmCommand::desired`] with t_stop = [`ArmCommand::stop_time`] given (the arm loop
    /// computes it once per throw).
    #[inline]
    pub(crate) fn desired_with_stop_time(&self, t: f64, t_stop: f64) -> DesiredState {
        if t <= 0.0 || t >= 2.0 * t_stop {
            DesiredState {
                angle: self.theta_s,
                velocity: 0.0,
                acceleration: 0.0,
            }
        } else if t <= t_stop {
            self.cubic(t)
        } else {
            let m = self.cubic(2.0 * t_stop - t);
            DesiredState {
                angle: m.angle,
                velocity: -m.velocity,
                acceleration: m.acceleration,
            }
        }
    }
}

/// Longest accepted command, s (2 t_stop is simulated at most).
pub const MAX_STOP_TIME: f64 = 10.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_matches_check_value() {
        let c = ArmCommand::new(-2400.0, 184.0, -0.1);
        let d = c.desired(0.095);
        assert!((d.angle - 0.38735).abs() < 1e-5);
        assert!((d.velocity - 6.65).abs() < 1e-9);
        assert!((d.acceleration + 44.0).abs() < 1e-9);
    }

    #[test]
    fn return_is_mirror_image() {
        let c = ArmCommand::new(-2400.0, 184.0, -0.1);
        let ts = c.stop_time();
        for s in [0.01, 0.05, 0.1, 0.15] {
            let a = c.desired(ts - s);
            let b = c.desired(ts + s);
            assert!((a.angle - b.angle).abs() < 1e-12);
            assert!((a.velocity + b.velocity).abs() < 1e-12);
        }
        assert!(c.desired(ts).velocity.abs() < 1e-12);
        assert_eq!(c.desired(2.0 * ts + 0.1).angle, -0.1);
        let peak = c.desired(-c.beta / c.alpha).velocity;
        assert!((peak - c.peak_speed()).abs() < 1e-12);
    }

    #[test]
    fn validation_names_fields() {
        let bad = [
            (ArmCommand::new(1.0, 1.0, -0.1), "alpha"),
            (ArmCommand::new(-1.0, 0.0, -0.1), "beta"),
            (ArmCommand::new(-1.0, 1.0, 0.0), "theta_s"),
            (ArmCommand::new(-1.0, 1.0, -2.0), "theta_s"),
            (ArmCommand::new(f64::NAN, 1.0, -0.1), "alpha"),
            (ArmCommand::new(-1e-300, 1.0, -0.1), "alpha"),
        ];
        for (c, field) in bad {
            let e = c.validate().unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        }
        ArmCommand::SPEC_CHECK.validate().unwrap();
    }
}
