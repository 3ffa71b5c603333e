//! Simulator configuration: every physical parameter of SPEC §2 with its unit and default.
//!
//! `Default` is the `paper` noise preset, i.e. the parameter table of SPEC §2. Values the
//! paper gives are tagged **\[paper\]**; values the paper is silent on, which we chose, are
//! tagged **\[ours\]**. Every struct deserialises from TOML with `#[serde(default)]`, so a
//! file only needs the fields it changes, and unknown fields are rejected (a typo is an
//! error, not a silently ignored setting). [`SimConfig::validate`] rejects values that
//! would make the physics meaningless and names the offending field.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::trajectory::ActuatorLimits;

/// Named noise presets (SPEC §2 and §8), selectable everywhere a config is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum NoisePreset {
    /// Perfect tracking, object at r = l, h = 0, μ fixed at its nominal value, no drag,
    /// wind or camera noise, camera frames aligned with the release (SPEC §8). With it the
    /// simulator reproduces the paper's throwing model exactly.
    Ideal,
    /// The parameter table of SPEC §2 (the default).
    #[default]
    Paper,
    /// `paper` plus a horizontal wind per throw, N(0, (2 m/s)²).
    Windy,
    /// `paper` with the friction coefficient's mean drifting as a slow random walk across
    /// the throws of an episode (step σ = 0.01 per throw \[ours\]).
    Drift,
    /// `paper` with a worse camera: σ = 3 mm, 2 % frame drop-outs, 1 % outliers of 5 cm,
    /// and the robust (re-weighted) apex fit.
    NoisyCamera,
}

impl NoisePreset {
    /// All presets, in documentation order.
    pub const ALL: [NoisePreset; 5] = [
        NoisePreset::Ideal,
        NoisePreset::Paper,
        NoisePreset::Windy,
        NoisePreset::Drift,
        NoisePreset::NoisyCamera,
    ];

    /// The preset's name as used on the command line, in TOML and in Python.
    pub fn name(self) -> &'static str {
        match self {
            NoisePreset::Ideal => "ideal",
            NoisePreset::Paper => "paper",
            NoisePreset::Windy => "windy",
            NoisePreset::Drift => "drift",
            NoisePreset::NoisyCamera => "noisy-camera",
        }
    }
}

impl fmt::Display for NoisePreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for NoisePreset {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        NoisePreset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| ConfigError::UnknownPreset { name: s.to_owned() })
    }
}

/// The arm: geometry, inertia, gravity load and joint friction (SPEC §2, §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArmConfig {
    /// Arm radius l, joint axis to the wall, m. Default 0.3 \[paper\].
    ///
    /// Bounds \[ours\]: [0.01, 10] m (a finger to a crane).
    pub radius: f64,
    /// Total inertia I of arm and rotor about the joint, kg m². Default 0.074 \[paper\].
    ///
    /// Bounds \[ours\]: [1e-4, 100] kg m².
    pub inertia: f64,
    /// Height of the wall at the arm's tip, m. Default 0.03 \[paper\].
    ///
    /// Bounds \[ours\]: [0, 1] m.
    pub wall_height: f64,
    /// Arm mass m_a (for the gravity torque only; its inertia is in `inertia`), kg.
    /// Default 0.3 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 100] kg.
    pub link_mass: f64,
    /// Distance l_a of the arm's centre of mass from the axis, m. Default 0.15 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 10] m.
    pub link_center_of_mass: f64,
    /// Viscous joint friction b, N m s/rad. Default 0.02 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 100] N m s/rad.
    pub viscous_friction: f64,
    /// Coulomb joint friction τ_c, N m. Default 0.2 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1000] N m.
    pub coulomb_friction: f64,
    /// Lower hard stop of the joint, rad. Default −π/2 − 0.2 \[ours\].
    ///
    /// Bounds \[ours\]: [−2π, −π/2) rad (every legal start angle is reachable).
    pub lower_stop: f64,
    /// Upper hard stop of the joint, rad. Default π/2 + 0.5 \[ours\].
    ///
    /// Bounds \[ours\]: (0, 2π] rad.
    pub upper_stop: f64,
}

impl Default for ArmConfig {
    fn default() -> Self {
        ArmConfig {
            radius: 0.3,
            inertia: 0.074,
            wall_height: 0.03,
            link_mass: 0.3,
            link_center_of_mass: 0.15,
            viscous_friction: 0.02,
            coulomb_friction: 0.2,
            lower_stop: -PI / 2.0 - 0.2,
            upper_stop: PI / 2.0 + 0.5,
        }
    }
}

/// The motor's torque–speed envelope (SPEC §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorConfig {
    /// Maximum torque τmax, N m. Default 18 \[paper\].
    ///
    /// Bounds \[ours\]: [1e-3, 1e4] N m.
    pub torque_max: f64,
    /// Maximum speed θ̇max, rad/s. Default 4π \[paper\].
    ///
    /// Bounds \[ours\]: [1e-2, 1e4] rad/s.
    pub speed_max: f64,
    /// While motoring, the available torque is τmax up to θ̇max and falls linearly to zero
    /// at this multiple of θ̇max (back-EMF), dimensionless, > 1. Default 1.1 \[ours\].
    ///
    /// Bounds \[ours\]: (1, 100].
    pub zero_torque_speed_factor: f64,
    /// Time constant T_lag of the motor's current loop, s: the delivered torque follows
    /// the held torque command through a first-order lag (SPEC §4, as amended), so it
    /// never jumps and the release is not pinned to control-tick boundaries. 0 is the pure
    /// zero-order hold. Bounds [0, 0.01] s \[ours\]. Default 0.5e-3 \[ours\]: a small servo motor's electrical
    /// time constant L/R and current-loop bandwidth (about 300 Hz) put it at 0.2–1 ms; of
    /// 0.2, 0.3, 0.5 and 0.7 ms, 0.5 ms gave the most points of the noise-floor map
    /// (`throwlab floor`) held, and 0.7 ms already makes the 1-tick-delayed PD loop ring.
    pub torque_lag: f64,
}

impl Default for MotorConfig {
    fn default() -> Self {
        MotorConfig {
            torque_max: 18.0,
            speed_max: 4.0 * PI,
            zero_torque_speed_factor: 1.1,
            torque_lag: 0.5e-3,
        }
    }
}

/// The PD servo and its sensor (SPEC §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoConfig {
    /// Control period, s. Default 0.001 \[paper\].
    ///
    /// Bounds \[ours\]: [1e-5, 0.1] s (100 kHz to 10 Hz; with it a throw needs at most 2.1·10⁶ ticks, [`MAX_TICKS_PER_THROW`], which bounds the trace buffers).
    pub control_period: f64,
    /// Proportional gain Kp, N m/rad. Default 2500 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1e7] N m/rad.
    pub kp: f64,
    /// Derivative gain Kd, N m s/rad. Default 40 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1e5] N m s/rad.
    pub kd: f64,
    /// Control delay in ticks: the torque computed from tick k's measurement acts during
    /// tick k + delay. 0 to 7. Default 1 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 7] ticks.
    pub delay_ticks: u32,
    /// Encoder resolution at the joint, counts per revolution; velocity is the backward
    /// difference of the quantised angle. Default 2^17 · 100 = 13,107,200 \[ours\]: the
    /// paper's arm is driven through a harmonic drive by an AC motor, whose encoder sits
    /// on the motor shaft, so a 17-bit motor encoder behind a 1:100 gear (issue #10; it was
    /// 2^20 at the joint, whose torque quantum Kd · 2π/(2^20 · 1 ms) = 0.24 N m made the
    /// throw a jagged function of the command: docs/site/noise-floor.md).
    ///
    /// Bounds \[ours\]: [4, 2^40] counts/rev (exact in f64).
    pub encoder_counts_per_rev: u64,
    /// The arm follows the desired trajectory exactly (no servo, no torque limits); only
    /// the `ideal` preset sets it. Default false \[ours\].
    pub perfect_tracking: bool,
}

impl Default for ServoConfig {
    fn default() -> Self {
        ServoConfig {
            control_period: 0.001,
            kp: 2500.0,
            kd: 40.0,
            delay_ticks: 1,
            encoder_counts_per_rev: (1 << 17) * 100,
            perfect_tracking: false,
        }
    }
}

/// Maximum control delay accepted by [`ServoConfig::delay_ticks`].
pub const MAX_DELAY_TICKS: u32 = 7;

/// The thrown object and where it sits on the arm (SPEC §2, §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectConfig {
    /// Object mass m, kg. Default 0.05 (beanbag) \[paper\].
    ///
    /// Bounds \[ours\]: [1e-4, 100] kg.
    pub mass: f64,
    /// Object diameter d, m. Default 0.05 \[paper\].
    ///
    /// Bounds \[ours\]: [1e-3, 1] m.
    pub diameter: f64,
    /// Distance r_c of the object's centre from the axis along the arm, m.
    /// Default l − d/2 = 0.275 \[ours\].
    ///
    /// Bounds \[ours\]: [1e-3, arm.radius] m.
    pub center_radius: f64,
    /// Height h_c of the object's centre above the arm surface, m. Default d/2 = 0.025 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1] m.
    pub center_height: f64,
    /// Per-throw placement jitter of r_c, standard deviation, m. Default 0.0005 \[ours\],
    /// calibrated together with `friction.mu_std` (see [`FrictionConfig::mu_std`]).
    ///
    /// Bounds \[ours\]: [0, 0.1] m.
    pub placement_std: f64,
}

impl Default for ObjectConfig {
    fn default() -> Self {
        ObjectConfig {
            mass: 0.05,
            diameter: 0.05,
            center_radius: 0.275,
            center_height: 0.025,
            placement_std: 0.0005,
        }
    }
}

/// Friction between object and wall, which decides the release (SPEC §2, §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionConfig {
    /// Nominal friction coefficient μ, dimensionless. Default 0.3 \[ours\].
    ///
    /// Bounds \[ours\]: [mu_min, mu_max], inside [0, 10].
    pub mu_nominal: f64,
    /// Per-throw spread of μ, standard deviation. Default 0.015 \[ours\].
    ///
    /// Calibrated, with `object.placement_std`, against the one repeatability figure the
    /// paper gives: after converging, its robot kept ‖e‖ ≤ ε = 5 mm on all 10 further
    /// throws at each goal (Fig. 9). Identical commands must therefore land within 5 mm of
    /// their own mean nearly always at both goals: with these spreads 100 % and 100 % of
    /// them do (`env/examples/repeatability.rs`, the table of docs/site/noise-floor.md). Twice
    /// these spreads give 73 % at the second goal, which would make the paper's 10 of 10 a
    /// 4 % event even for a learner that aimed perfectly (the history is in
    /// CHANGELOG.md). The `drift`, `windy` and `noisy-camera` presets are harder variants.
    ///
    /// Bounds \[ours\]: [0, 1].
    pub mu_std: f64,
    /// Lower clip of the drawn μ. Default 0.05 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 10].
    pub mu_min: f64,
    /// Upper clip of the drawn μ. Default 1.0 \[ours\].
    ///
    /// Bounds \[ours\]: [mu_min, 10].
    pub mu_max: f64,
    /// Standard deviation of the per-throw random-walk step of μ's mean (the `drift`
    /// preset); 0 disables drift. Default 0 (`drift`: 0.01) \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1].
    pub mu_drift_std: f64,
}

impl Default for FrictionConfig {
    fn default() -> Self {
        FrictionConfig {
            mu_nominal: 0.3,
            mu_std: 0.015,
            mu_min: 0.05,
            mu_max: 1.0,
            mu_drift_std: 0.0,
        }
    }
}

/// Air: quadratic drag and wind during the flight (SPEC §2, §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AirConfig {
    /// Air density ρ, kg/m³; 0 switches drag off. Default 1.2 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 100] kg/m³.
    pub density: f64,
    /// Drag coefficient C_d of a sphere, dimensionless. Default 0.47 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 10].
    pub drag_coefficient: f64,
    /// Standard deviation of a horizontal wind drawn per throw, m/s. Default 0
    /// (`windy`: 2) \[ours\].
    ///
    /// Bounds \[ours\]: [0, 100] m/s.
    pub wind_std: f64,
}

impl Default for AirConfig {
    fn default() -> Self {
        AirConfig {
            density: 1.2,
            drag_coefficient: 0.47,
            wind_std: 0.0,
        }
    }
}

/// When the simulated flight ends (SPEC §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlightConfig {
    /// The flight ends when the object falls below this height, m. Default −0.1 \[ours\].
    ///
    /// Bounds \[ours\]: [−10, 10] m.
    pub floor_height: f64,
    /// The flight ends at the latest this long after release, s. Default 0.8 \[ours\].
    ///
    /// Bounds \[ours\]: [1e-3, 10] s (at most 10⁶ flight steps with the smallest `integrator.flight_step`).
    pub max_duration: f64,
}

impl Default for FlightConfig {
    fn default() -> Self {
        FlightConfig {
            floor_height: -0.1,
            max_duration: 0.8,
        }
    }
}

/// The 1 kHz camera and the apex estimate (SPEC §2, §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Frame period, s. Default 0.001 (1 kHz) \[paper\].
    ///
    /// Bounds \[ours\]: [1e-4, 0.1] s (10 kHz to 10 Hz).
    pub frame_period: f64,
    /// Frames are kept from this long after release, s. Default 0.010 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 10] s.
    pub start_delay: f64,
    /// ... for this long, s. Default 0.300 \[ours\].
    ///
    /// Bounds \[ours\]: [1e-3, 10] s, and at most 100 000 frames (`window / frame_period`, which bounds [`CameraConfig::max_frames`]).
    pub window: f64,
    /// Field of view, x range [min, max], m. Default [−0.6, 0.9] \[ours\].
    ///
    /// Bounds \[ours\]: a non-empty range inside [−100, 100] m.
    pub fov_x: [f64; 2],
    /// Field of view, y range [min, max], m. Default [−0.1, 1.0] \[ours\].
    ///
    /// Bounds \[ours\]: a non-empty range inside [−100, 100] m.
    pub fov_y: [f64; 2],
    /// Position noise per frame and axis, standard deviation, m. Default 0.001 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1] m.
    pub noise_std: f64,
    /// Probability that a frame is lost. Default 0 (`noisy-camera`: 0.02) \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1].
    pub dropout_probability: f64,
    /// Probability that a frame is an outlier. Default 0 (`noisy-camera`: 0.01) \[ours\].
    ///
    /// Bounds \[ours\]: [0, 1].
    pub outlier_probability: f64,
    /// Size of an outlier's displacement (random direction), m. Default 0.05 \[ours\].
    ///
    /// Bounds \[ours\]: [0, 10] m.
    pub outlier_distance: f64,
    /// Use the robust fit (Tukey's biweight with a preliminary scale, the median absolute
    /// residual of the plain fit; `camera/robust.rs`) instead of plain least squares.
    /// Default false (`noisy-camera`: true) \[ours\].
    pub robust_fit: bool,
    /// Fewer kept frames than this give no measurement (`OutOfView`). Default 20 \[ours\].
    ///
    /// Bounds \[ours\]: [3, 100 000] frames.
    pub min_frames: u32,
    /// Frames at exact release-aligned times instead of a random clock phase; only the
    /// `ideal` preset sets it. Default false \[ours\].
    pub release_aligned: bool,
    /// Draw the Gaussian noise of every frame (two normals per frame) instead of the
    /// exactly equivalent noise of the plain fit's sufficient statistics (six normals per
    /// throw; see [`crate::camera`]). The measured apex has the same distribution either
    /// way; only the random numbers differ. Outliers and the robust fit always use
    /// per-frame noise. Default false \[ours\].
    pub per_frame_noise: bool,
}

impl Default for CameraConfig {
    fn default() -> Self {
        CameraConfig {
            frame_period: 0.001,
            start_delay: 0.010,
            window: 0.300,
            fov_x: [-0.6, 0.9],
            fov_y: [-0.1, 1.0],
            noise_std: 0.001,
            dropout_probability: 0.0,
            outlier_probability: 0.0,
            outlier_distance: 0.05,
            robust_fit: false,
            min_frames: 20,
            release_aligned: false,
            per_frame_noise: false,
        }
    }
}

impl CameraConfig {
    /// Most frames one throw can keep; the frame buffer is allocated with this capacity.
    pub fn max_frames(&self) -> usize {
        let n = (self.window / self.frame_period).ceil();
        if n.is_finite() && n >= 0.0 {
            n as usize + 2
        } else {
            2
        }
    }
}

/// The whole simulated world. `Default` is the `paper` preset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Gravitational acceleration g, m/s². Default 9.81 \[ours\].
    ///
    /// Bounds \[ours\]: [0.1, 100] m/s² (the Moon to beyond Jupiter).
    pub gravity: f64,
    /// The arm.
    pub arm: ArmConfig,
    /// The motor.
    pub motor: MotorConfig,
    /// The servo.
    pub servo: ServoConfig,
    /// The object.
    pub object: ObjectConfig,
    /// Object–wall friction.
    pub friction: FrictionConfig,
    /// Drag and wind.
    pub air: AirConfig,
    /// End of the flight.
    pub flight: FlightConfig,
    /// The camera.
    pub camera: CameraConfig,
    /// Step sizes.
    pub integrator: IntegratorConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            gravity: 9.81,
            arm: ArmConfig::default(),
            motor: MotorConfig::default(),
            servo: ServoConfig::default(),
            object: ObjectConfig::default(),
            friction: FrictionConfig::default(),
            air: AirConfig::default(),
            flight: FlightConfig::default(),
            camera: CameraConfig::default(),
            integrator: IntegratorConfig::default(),
        }
    }
}

impl SimConfig {
    /// The actuator region h_M of this robot (SPEC §9): its motor's τmax, θ̇max and the
    /// arm's inertia I.
    pub fn actuator_limits(&self) -> ActuatorLimits {
        ActuatorLimits {
            torque_max: self.motor.torque_max,
            speed_max: self.motor.speed_max,
            inertia: self.arm.inertia,
        }
    }

    /// The configuration of a named preset.
    pub fn preset(preset: NoisePreset) -> SimConfig {
        let mut c = SimConfig::default();
        match preset {
            NoisePreset::Paper => {}
            NoisePreset::Ideal => {
                c.servo.perfect_tracking = true;
                c.object.center_radius = c.arm.radius;
                c.object.center_height = 0.0;
                c.object.placement_std = 0.0;
                c.friction.mu_std = 0.0;
                c.air.density = 0.0;
                c.camera.noise_std = 0.0;
                c.camera.release_aligned = true;
            }
            NoisePreset::Windy => c.air.wind_std = 2.0,
            NoisePreset::Drift => c.friction.mu_drift_std = 0.01,
            NoisePreset::NoisyCamera => {
                c.camera.noise_std = 0.003;
                c.camera.dropout_probability = 0.02;
                c.camera.outlier_probability = 0.01;
                c.camera.robust_fit = true;
            }
        }
        c
    }

    /// Quadratic drag constant k = ½ ρ C_d A / m with A = π d²/4, 1/m (SPEC §2).
    pub fn drag_constant(&self) -> f64 {
        let area = PI * self.object.diameter * self.object.diameter / 4.0;
        0.5 * self.air.density * self.air.drag_coefficient * area / self.object.mass
    }
}

mod validation;

mod integrator;
pub use integrator::{ArmScheme, IntegratorConfig};
pub use validation::{
    MAX_ARM_STEPS_PER_SECOND, MAX_CONTROL_PERIOD, MAX_ENCODER_COUNTS, MAX_FOV_COORDINATE,
    MAX_FRAMES_PER_WINDOW, MAX_TICKS_PER_THROW, MIN_CONTROL_PERIOD,
};
pub(crate) use validation::{bounded, invalid, out_of_bounds, positive, range};

#[cfg(test)]
mod tests;
