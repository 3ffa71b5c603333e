//! How the simulator integrates the arm and the flight (SPEC §4, §6): the arm's scheme,
//! its substeps, the flight's step and the release's root-finding tolerance.

use serde::{Deserialize, Serialize};

/// How the arm is integrated over a substep (`integrator.arm_scheme`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ArmScheme {
    /// The closed form (`env/src/arm_dynamics/closed_form.rs`), RK4 where the speed is
    /// near zero (the default).
    #[default]
    ClosedForm,
    /// Classic RK4 on every substep, the current loop's lag integrated exactly (the
    /// reference; the scheme of every throw before issue 28).
    Rk4,
}

/// Fixed-step integration (SPEC §4, §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntegratorConfig {
    /// How the arm is integrated over a substep: `"closed-form"` (the torque, Coulomb and
    /// lag terms exactly, gravity's and viscous friction's change over the step by Picard
    /// iteration, RK4 near zero speed; `env/src/arm_dynamics/closed_form.rs`) or `"rk4"`
    /// (classic RK4, the reference). A closed-form step is within 1.4e-12 rad and
    /// 5.1e-10 rad/s of a 64-substep RK4; over a throw see `env/tests/arm_scheme.rs`.
    /// Default `"closed-form"` \[ours\].
    pub arm_scheme: ArmScheme,
    /// Substeps of the arm per control tick. Default 1 (one 1 ms step per tick, during
    /// which the torque command is held; halving the step moves the measured apex by well
    /// under 1 µm, see `env/tests/integration_step.rs`) \[ours\].
    ///
    /// Bounds \[ours\]: [1, 64], and the arm step `servo.control_period / arm_substeps` at least 1 µs.
    pub arm_substeps: u32,
    /// RK4 step of the flight, s, at most 0.05. Camera frames between steps are placed by
    /// cubic Hermite interpolation of the step's end states. Measured against a 1.25 ms
    /// step (`env/examples/flight_step_study.rs`, with and without 4 m/s wind): the
    /// measured apex moves by 2e-11 m at 10 ms, 3e-10 m at 20 ms, 8e-9 m at 40 ms and
    /// 2e-8 m at 50 ms (it scales as h⁴). Default 0.04 \[ours\].
    ///
    /// Bounds \[ours\]: [1e-5, 0.05] s (at most 10⁶ steps per flight).
    pub flight_step: f64,
    /// Release instant tolerance of the root finder, s. Default 1e-10 \[ours\].
    ///
    /// Bounds \[ours\]: [1e-15, 1e-3] s.
    pub release_time_tolerance: f64,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        IntegratorConfig {
            arm_scheme: ArmScheme::ClosedForm,
            arm_substeps: 1,
            flight_step: 0.04,
            release_time_tolerance: 1e-10,
        }
    }
}
