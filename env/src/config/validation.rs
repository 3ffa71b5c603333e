//! Validation of the simulator's configuration (SPEC §2): every field is checked against
//! its documented range and the error names the field.
//!
//! Every number has a lower and an upper bound \[ours\], given in its field's doc. The bounds
//! are wide around anything physical (the paper's robot sits far inside them); their job is
//! to keep a throw's work and memory bounded (steps, periods, counts, and the tick and
//! frame counts derived from them) and its arithmetic finite.

use std::f64::consts::{FRAC_PI_2, PI};

use super::{MAX_DELAY_TICKS, SimConfig};
use crate::error::{ConfigError, Readable};
use crate::trajectory::MAX_STOP_TIME;

/// Smallest control period, s \[ours\]: 100 kHz, 100× the paper's servo rate.
pub const MIN_CONTROL_PERIOD: f64 = 1e-5;
/// Largest control period, s \[ours\]: 10 Hz, below which no throw of ≤ 20 s is resolved.
pub const MAX_CONTROL_PERIOD: f64 = 0.1;
/// Most RK4 substeps of the arm per second of simulated time \[ours\]: the arm step
/// `control_period / arm_substeps` is at least 1 µs, so the longest command
/// (2 × [`MAX_STOP_TIME`] = 20 s) takes at most 2·10⁷ arm steps.
pub const MAX_ARM_STEPS_PER_SECOND: f64 = 1e6;
/// Most control ticks one throw can need, the trace's per-tick buffers included \[ours\]:
/// the longest command (20 s) plus the trace's settle time (0.1 s) at the shortest
/// control period is 2.01·10⁶ (a full trace then holds about 80 MB).
pub const MAX_TICKS_PER_THROW: f64 = 2.1e6;
/// Most camera frames of one window \[ours\] (the frame buffer's capacity).
pub const MAX_FRAMES_PER_WINDOW: f64 = 100_000.0;
/// Largest |coordinate| of the field of view, m \[ours\].
pub const MAX_FOV_COORDINATE: f64 = 100.0;

impl SimConfig {
    /// Checks every field against its bounds (see each field's doc); the error names the
    /// first invalid one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        bounded("gravity", self.gravity, 0.1, 100.0, "m/s^2")?;

        let a = &self.arm;
        bounded("arm.radius", a.radius, 0.01, 10.0, "m")?;
        bounded("arm.inertia", a.inertia, 1e-4, 100.0, "kg m^2")?;
        bounded("arm.wall_height", a.wall_height, 0.0, 1.0, "m")?;
        bounded("arm.link_mass", a.link_mass, 0.0, 100.0, "kg")?;
        bounded(
            "arm.link_center_of_mass",
            a.link_center_of_mass,
            0.0,
            10.0,
            "m",
        )?;
        bounded(
            "arm.viscous_friction",
            a.viscous_friction,
            0.0,
            100.0,
            "N m s/rad",
        )?;
        bounded(
            "arm.coulomb_friction",
            a.coulomb_friction,
            0.0,
            1000.0,
            "N m",
        )?;
        bounded("arm.lower_stop", a.lower_stop, -2.0 * PI, -FRAC_PI_2, "rad")?;
        bounded("arm.upper_stop", a.upper_stop, 0.0, 2.0 * PI, "rad")?;
        if a.lower_stop >= -FRAC_PI_2 {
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
        bounded("motor.torque_max", m.torque_max, 1e-3, 1e4, "N m")?;
        bounded("motor.speed_max", m.speed_max, 1e-2, 1e4, "rad/s")?;
        bounded(
            "motor.zero_torque_speed_factor",
            m.zero_torque_speed_factor,
            1.0,
            100.0,
            "",
        )?;
        if m.zero_torque_speed_factor <= 1.0 {
            return Err(invalid(
                "motor.zero_torque_speed_factor",
                m.zero_torque_speed_factor,
                "must be > 1 (the torque falls to zero above the rated speed)",
            ));
        }
        // A current loop slower than 10 ms would not be a servo motor's.
        bounded("motor.torque_lag", m.torque_lag, 0.0, 0.01, "s")?;

        let s = &self.servo;
        bounded(
            "servo.control_period",
            s.control_period,
            MIN_CONTROL_PERIOD,
            MAX_CONTROL_PERIOD,
            "s",
        )?;
        bounded("servo.kp", s.kp, 0.0, 1e7, "N m/rad")?;
        bounded("servo.kd", s.kd, 0.0, 1e5, "N m s/rad")?;
        if s.delay_ticks > MAX_DELAY_TICKS {
            return Err(out_of_bounds(
                "servo.delay_ticks",
                f64::from(s.delay_ticks),
                0.0,
                f64::from(MAX_DELAY_TICKS),
                "ticks",
            ));
        }
        if !(4..=MAX_ENCODER_COUNTS).contains(&s.encoder_counts_per_rev) {
            return Err(out_of_bounds(
                "servo.encoder_counts_per_rev",
                s.encoder_counts_per_rev as f64,
                4.0,
                MAX_ENCODER_COUNTS as f64,
                "counts/rev",
            ));
        }

        let o = &self.object;
        bounded("object.mass", o.mass, 1e-4, 100.0, "kg")?;
        bounded("object.diameter", o.diameter, 1e-3, 1.0, "m")?;
        bounded("object.center_radius", o.center_radius, 1e-3, 10.0, "m")?;
        if o.center_radius > a.radius {
            return Err(invalid(
                "object.center_radius",
                o.center_radius,
                "must not exceed arm.radius (the object sits inside the wall)",
            ));
        }
        bounded("object.center_height", o.center_height, 0.0, 1.0, "m")?;
        bounded("object.placement_std", o.placement_std, 0.0, 0.1, "m")?;

        let f = &self.friction;
        bounded("friction.mu_nominal", f.mu_nominal, 0.0, 10.0, "")?;
        bounded("friction.mu_std", f.mu_std, 0.0, 1.0, "")?;
        bounded("friction.mu_min", f.mu_min, 0.0, 10.0, "")?;
        bounded("friction.mu_max", f.mu_max, 0.0, 10.0, "")?;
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
        bounded("friction.mu_drift_std", f.mu_drift_std, 0.0, 1.0, "")?;

        bounded("air.density", self.air.density, 0.0, 100.0, "kg/m^3")?;
        bounded(
            "air.drag_coefficient",
            self.air.drag_coefficient,
            0.0,
            10.0,
            "",
        )?;
        bounded("air.wind_std", self.air.wind_std, 0.0, 100.0, "m/s")?;

        bounded(
            "flight.floor_height",
            self.flight.floor_height,
            -10.0,
            10.0,
            "m",
        )?;
        bounded(
            "flight.max_duration",
            self.flight.max_duration,
            1e-3,
            10.0,
            "s",
        )?;

        let c = &self.camera;
        bounded("camera.frame_period", c.frame_period, 1e-4, 0.1, "s")?;
        bounded("camera.start_delay", c.start_delay, 0.0, 10.0, "s")?;
        bounded("camera.window", c.window, 1e-3, 10.0, "s")?;
        if c.window / c.frame_period > MAX_FRAMES_PER_WINDOW {
            return Err(invalid(
                "camera.window",
                c.window,
                "holds more than 100000 frames; raise camera.frame_period or shorten the window",
            ));
        }
        range("camera.fov_x", c.fov_x)?;
        range("camera.fov_y", c.fov_y)?;
        for (field, r) in [("camera.fov_x", c.fov_x), ("camera.fov_y", c.fov_y)] {
            for v in r {
                bounded(field, v, -MAX_FOV_COORDINATE, MAX_FOV_COORDINATE, "m")?;
            }
        }
        bounded("camera.noise_std", c.noise_std, 0.0, 1.0, "m")?;
        probability("camera.dropout_probability", c.dropout_probability)?;
        probability("camera.outlier_probability", c.outlier_probability)?;
        bounded(
            "camera.outlier_distance",
            c.outlier_distance,
            0.0,
            10.0,
            "m",
        )?;
        if !(3..=MAX_FRAMES_PER_WINDOW as u32).contains(&c.min_frames) {
            return Err(out_of_bounds(
                "camera.min_frames",
                f64::from(c.min_frames),
                3.0,
                MAX_FRAMES_PER_WINDOW,
                "frames (a parabola has three coefficients)",
            ));
        }

        let i = &self.integrator;
        if !(1..=64).contains(&i.arm_substeps) {
            return Err(out_of_bounds(
                "integrator.arm_substeps",
                f64::from(i.arm_substeps),
                1.0,
                64.0,
                "substeps per tick",
            ));
        }
        if f64::from(i.arm_substeps) / s.control_period > MAX_ARM_STEPS_PER_SECOND {
            return Err(invalid(
                "integrator.arm_substeps",
                f64::from(i.arm_substeps),
                "gives an arm step servo.control_period / integrator.arm_substeps below 1e-6 s",
            ));
        }
        if self.max_ticks_per_throw() > MAX_TICKS_PER_THROW {
            return Err(invalid(
                "servo.control_period",
                s.control_period,
                "gives more than 2.1e6 control ticks for the longest command",
            ));
        }
        bounded("integrator.flight_step", i.flight_step, 1e-5, 0.05, "s")?;
        bounded(
            "integrator.release_time_tolerance",
            i.release_time_tolerance,
            1e-15,
            1e-3,
            "s",
        )?;
        Ok(())
    }

    /// Most control ticks a throw (with its trace) can need: the longest accepted command
    /// (2 × [`MAX_STOP_TIME`]) plus the trace's 0.1 s settle time, over the control period.
    /// Validation keeps it at most [`MAX_TICKS_PER_THROW`].
    pub fn max_ticks_per_throw(&self) -> f64 {
        ((2.0 * MAX_STOP_TIME + 0.1) / self.servo.control_period).ceil()
    }
}

/// Largest accepted encoder resolution, counts/rev \[ours\]: 2^40, far finer than any
/// encoder, and exact in f64 arithmetic.
pub const MAX_ENCODER_COUNTS: u64 = 1 << 40;

/// A value in readable form: the shortest text that round-trips (`1e-9`, `1e300`, `0.3`).
pub(crate) fn show(value: f64) -> String {
    format!("{value:?}")
}

pub(crate) fn invalid(field: &'static str, value: f64, reason: &'static str) -> ConfigError {
    ConfigError::InvalidField {
        field,
        value: show(value),
        reason,
    }
}

pub(crate) fn out_of_bounds(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
    unit: &'static str,
) -> ConfigError {
    ConfigError::OutOfBounds {
        field,
        value: show(value),
        min,
        max,
        unit,
    }
}

fn finite(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite"))
    }
}

/// `v` finite and in `[min, max]`.
pub(crate) fn bounded(
    field: &'static str,
    v: f64,
    min: f64,
    max: f64,
    unit: &'static str,
) -> Result<(), ConfigError> {
    finite(field, v)?;
    if (min..=max).contains(&v) {
        Ok(())
    } else {
        Err(out_of_bounds(field, v, min, max, unit))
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

fn probability(field: &'static str, v: f64) -> Result<(), ConfigError> {
    bounded(field, v, 0.0, 1.0, "")
}

pub(crate) fn range(field: &'static str, r: [f64; 2]) -> Result<(), ConfigError> {
    finite(field, r[0])?;
    finite(field, r[1])?;
    if r[0] < r[1] {
        Ok(())
    } else {
        // The pair as given, not its span (issue 24 item 9).
        Err(ConfigError::InvalidField {
            field,
            value: format!("[{}, {}]", Readable(r[0]), Readable(r[1])),
            reason: "must be a non-empty range [min, max] with min < max",
        })
    }
}
