//! Validation of the simulator's configuration (SPEC §2): every field is checked against
//! its documented range and the error names the field.

use std::f64::consts::PI;

use super::{MAX_DELAY_TICKS, SimConfig};
use crate::error::ConfigError;

impl SimConfig {
    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let a = &self.arm;
        positive("gravity", self.gravity)?;
        positive("arm.radius", a.radius)?;
        positive("arm.inertia", a.inertia)?;
        non_negative("arm.wall_height", a.wall_height)?;
        non_negative("arm.link_mass", a.link_mass)?;
        non_negative("arm.link_center_of_mass", a.link_center_of_mass)?;
        non_negative("arm.viscous_friction", a.viscous_friction)?;
        non_negative("arm.coulomb_friction", a.coulomb_friction)?;
        finite("arm.lower_stop", a.lower_stop)?;
        finite("arm.upper_stop", a.upper_stop)?;
        if a.lower_stop >= -PI / 2.0 {
            return Err(invalid(
                "arm.lower_stop",
                a.lower_stop,
                "must lie below -pi/2 so that every legal start angle is reachable",
            ));
        }
        if a.upper_stop <= 0.0 {
            return Err(invalid("arm.upper_stop", a.upper_stop, "must be > 0"));
        }

        let m = &self.motor;
        positive("motor.torque_max", m.torque_max)?;
        positive("motor.speed_max", m.speed_max)?;
        finite("motor.zero_torque_speed_factor", m.zero_torque_speed_factor)?;
        if m.zero_torque_speed_factor <= 1.0 {
            return Err(invalid(
                "motor.zero_torque_speed_factor",
                m.zero_torque_speed_factor,
                "must be > 1 (the torque falls to zero above the rated speed)",
            ));
        }
        non_negative("motor.torque_lag", m.torque_lag)?;
        if m.torque_lag > 0.01 {
            return Err(invalid(
                "motor.torque_lag",
                m.torque_lag,
                "must be <= 0.01 s (a current loop slower than 10 ms is not a servo motor)",
            ));
        }

        let s = &self.servo;
        positive("servo.control_period", s.control_period)?;
        if s.control_period > 0.1 {
            return Err(invalid(
                "servo.control_period",
                s.control_period,
                "must be at most 0.1 s",
            ));
        }
        non_negative("servo.kp", s.kp)?;
        non_negative("servo.kd", s.kd)?;
        if s.delay_ticks > MAX_DELAY_TICKS {
            return Err(invalid(
                "servo.delay_ticks",
                f64::from(s.delay_ticks),
                "must be at most 7",
            ));
        }
        if s.encoder_counts_per_rev < 4 {
            return Err(invalid(
                "servo.encoder_counts_per_rev",
                s.encoder_counts_per_rev as f64,
                "must be at least 4",
            ));
        }

        let o = &self.object;
        positive("object.mass", o.mass)?;
        positive("object.diameter", o.diameter)?;
        positive("object.center_radius", o.center_radius)?;
        if o.center_radius > a.radius {
            return Err(invalid(
                "object.center_radius",
                o.center_radius,
                "must not exceed arm.radius (the object sits inside the wall)",
            ));
        }
        non_negative("object.center_height", o.center_height)?;
        non_negative("object.placement_std", o.placement_std)?;

        let f = &self.friction;
        non_negative("friction.mu_nominal", f.mu_nominal)?;
        non_negative("friction.mu_std", f.mu_std)?;
        non_negative("friction.mu_min", f.mu_min)?;
        finite("friction.mu_max", f.mu_max)?;
        if f.mu_max < f.mu_min {
            return Err(invalid(
                "friction.mu_max",
                f.mu_max,
                "must be >= friction.mu_min",
            ));
        }
        if !(f.mu_min..=f.mu_max).contains(&f.mu_nominal) {
            return Err(invalid(
                "friction.mu_nominal",
                f.mu_nominal,
                "must lie in [friction.mu_min, friction.mu_max]",
            ));
        }
        non_negative("friction.mu_drift_std", f.mu_drift_std)?;

        non_negative("air.density", self.air.density)?;
        non_negative("air.drag_coefficient", self.air.drag_coefficient)?;
        non_negative("air.wind_std", self.air.wind_std)?;

        finite("flight.floor_height", self.flight.floor_height)?;
        positive("flight.max_duration", self.flight.max_duration)?;
        if self.flight.max_duration > 10.0 {
            return Err(invalid(
                "flight.max_duration",
                self.flight.max_duration,
                "must be at most 10 s",
            ));
        }

        let c = &self.camera;
        positive("camera.frame_period", c.frame_period)?;
        non_negative("camera.start_delay", c.start_delay)?;
        positive("camera.window", c.window)?;
        if c.window / c.frame_period > 100_000.0 {
            return Err(invalid(
                "camera.window",
                c.window,
                "holds more than 100000 frames; raise camera.frame_period or shorten the window",
            ));
        }
        range("camera.fov_x", c.fov_x)?;
        range("camera.fov_y", c.fov_y)?;
        non_negative("camera.noise_std", c.noise_std)?;
        probability("camera.dropout_probability", c.dropout_probability)?;
        probability("camera.outlier_probability", c.outlier_probability)?;
        non_negative("camera.outlier_distance", c.outlier_distance)?;
        if c.min_frames < 3 {
            return Err(invalid(
                "camera.min_frames",
                f64::from(c.min_frames),
                "must be at least 3 (a parabola has three coefficients)",
            ));
        }

        let i = &self.integrator;
        if !(1..=64).contains(&i.arm_substeps) {
            return Err(invalid(
                "integrator.arm_substeps",
                f64::from(i.arm_substeps),
                "must be in 1..=64",
            ));
        }
        positive("integrator.flight_step", i.flight_step)?;
        if i.flight_step > 0.05 {
            return Err(invalid(
                "integrator.flight_step",
                i.flight_step,
                "must be at most 0.05 s",
            ));
        }
        positive(
            "integrator.release_time_tolerance",
            i.release_time_tolerance,
        )?;
        Ok(())
    }
}

pub(crate) fn invalid(field: &'static str, value: f64, reason: &'static str) -> ConfigError {
    ConfigError::InvalidField {
        field,
        value: value.to_string(),
        reason,
    }
}

fn finite(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite"))
    }
}

pub(crate) fn positive(field: &'static str, v: f64) -> Result<(), ConfigError> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be > 0"))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), ConfigError> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be >= 0"))
    }
}

fn probability(field: &'static str, v: f64) -> Result<(), ConfigError> {
    finite(field, v)?;
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(invalid(field, v, "must lie in [0, 1]"))
    }
}

pub(crate) fn range(field: &'static str, r: [f64; 2]) -> Result<(), ConfigError> {
    finite(field, r[0])?;
    finite(field, r[1])?;
    if r[0] < r[1] {
        Ok(())
    } else {
        Err(invalid(
            field,
            r[1] - r[0],
            "must be a non-empty range [min, max]",
        ))
    }
}
