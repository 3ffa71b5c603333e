//! What one throw produced: the throw report (SPEC §7) and the optional full trace.

use serde::{Deserialize, Serialize};

use crate::release::ReleaseState;
use crate::trajectory::ArmCommand;

/// How a throw ended. Only `Measured` carries a measured apex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ThrowStatus {
    /// The object flew and the camera measured its apex.
    Measured,
    /// The wall stopped holding the object (w < 0) before the release (SPEC §5).
    Slipped,
    /// The throwing condition never held before the command ended at 2 t_stop (SPEC §5).
    NoRelease,
    /// The arm reached a hard stop before the release (SPEC §5).
    JointLimit,
    /// The camera kept fewer than `min_frames` frames (SPEC §6).
    OutOfView,
    /// The apex fit was singular or not a downward parabola (SPEC §6).
    BadFit,
    /// The integration produced a non-finite number; nothing was measured.
    NumericalFault,
}

impl ThrowStatus {
    /// The status's name, as in JSON.
    pub fn name(self) -> &'static str {
        match self {
            ThrowStatus::Measured => "measured",
            ThrowStatus::Slipped => "slipped",
            ThrowStatus::NoRelease => "no-release",
            ThrowStatus::JointLimit => "joint-limit",
            ThrowStatus::OutOfView => "out-of-view",
            ThrowStatus::BadFit => "bad-fit",
            ThrowStatus::NumericalFault => "numerical-fault",
        }
    }
}

impl std::fmt::Display for ThrowStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything one throw reports. `Copy` and allocation-free, so the step can return it.
///
/// Only `measured_apex` and `error` (and what the learner commanded) are what a real robot
/// would see; the rest (true apex, μ, release state, wind) is for analysis, and learners
/// must not read it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThrowReport {
    /// The command that was thrown.
    pub command: ArmCommand,
    /// How the throw ended.
    pub status: ThrowStatus,
    /// The goal of this throw (x, y), m.
    pub goal: [f64; 2],
    /// The camera's apex estimate (x, y), m, if `status` is `Measured`.
    pub measured_apex: Option<[f64; 2]>,
    /// e = goal − measured apex [paper, eq. 17], m, if measured.
    pub error: Option<[f64; 2]>,
    /// The true apex (where v_y changed sign), m, if the object rose after release.
    pub true_apex: Option<[f64; 2]>,
    /// The arm and object at the release, if released.
    pub release: Option<ReleaseState>,
    /// The object–wall friction coefficient of this throw.
    pub friction_coefficient: f64,
    /// The object's centre distance from the axis in this throw, m.
    pub object_center_radius: f64,
    /// The horizontal wind of this throw, m/s.
    pub wind: f64,
    /// Largest |θd − θ| over the control ticks up to the release, rad.
    pub max_tracking_error: f64,
    /// Control ticks up to the release in which the motor could not deliver the requested
    /// torque (the sign of a command beyond the actuator).
    pub saturated_ticks: u32,
    /// Whether the command lies outside the actuator region h_M ≤ 0 of the nominal model
    /// [paper, eq. 12, 14].
    pub outside_actuator_region: bool,
    /// Camera frames used by the apex fit.
    pub camera_frames: u32,
}

impl ThrowReport {
    /// ‖e‖, m, if measured.
    pub fn error_norm(&self) -> Option<f64> {
        self.error.map(|e| e[0].hypot(e[1]))
    }
}

/// How long a trace draws the arm after the release by default, s \[ours\]: the
/// follow-through (the arm turns about 0.4 rad more at the paper's goals); the throw is
/// decided at the release.
pub const DEFAULT_ARM_AFTER_RELEASE: f64 = 0.05;

fn default_arm_after_release() -> f64 {
    DEFAULT_ARM_AFTER_RELEASE
}

/// A full record of one throw, for plots and rendering. Filled only on request; its
/// buffers are reused from throw to throw.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ThrowTrace {
    /// How long the arm is drawn after the release, s. Default
    /// [`DEFAULT_ARM_AFTER_RELEASE`] (50 ms) \[ours\]; `f64::INFINITY` draws it to 0.1 s
    /// past the command's end, as a throw without release is drawn (at most that long in
    /// any case); 0 (or NaN) stops at the release. Kept by [`ThrowTrace::clear`]. Each
    /// arm tick drawn costs about 60 ns, so the default keeps a traced throw cheap.
    #[serde(default = "default_arm_after_release")]
    pub arm_after_release: f64,
    /// Control tick times, s.
    pub tick_time: Vec<f64>,
    /// Arm angle at each tick, rad.
    pub arm_angle: Vec<f64>,
    /// Desired angle at each tick, rad.
    pub desired_angle: Vec<f64>,
    /// Arm speed at each tick, rad/s.
    pub arm_velocity: Vec<f64>,
    /// Delivered motor torque at the start of each tick, N m.
    pub torque: Vec<f64>,
    /// Object path times, s (from the release).
    pub object_time: Vec<f64>,
    /// Object path, m.
    pub object_path: Vec<[f64; 2]>,
    /// Kept camera frames (t, x, y).
    pub camera_frames: Vec<[f64; 3]>,
    /// Arm radius, m (for drawing).
    pub arm_radius: f64,
    /// The throw's report.
    pub report: Option<ThrowReport>,
}

impl Default for ThrowTrace {
    fn default() -> Self {
        ThrowTrace {
            arm_after_release: DEFAULT_ARM_AFTER_RELEASE,
            tick_time: Vec::new(),
            arm_angle: Vec::new(),
            desired_angle: Vec::new(),
            arm_velocity: Vec::new(),
            torque: Vec::new(),
            object_time: Vec::new(),
            object_path: Vec::new(),
            camera_frames: Vec::new(),
            arm_radius: 0.0,
            report: None,
        }
    }
}

impl ThrowTrace {
    /// Empties all buffers, keeping their allocation (and [`ThrowTrace::arm_after_release`]).
    pub fn clear(&mut self) {
        self.tick_time.clear();
        self.arm_angle.clear();
        self.desired_angle.clear();
        self.arm_velocity.clear();
        self.torque.clear();
        self.object_time.clear();
        self.object_path.clear();
        self.camera_frames.clear();
        self.report = None;
    }

    /// [`ThrowTrace::arm_after_release`] as the simulator uses it: NaN and negative
    /// values are 0.
    pub(crate) fn arm_after_release_or_zero(&self) -> f64 {
        if self.arm_after_release > 0.0 {
            self.arm_after_release
        } else {
            0.0
        }
    }

    #[inline(always)]
    pub(crate) fn push_tick(
        &mut self,
        t: f64,
        angle: f64,
        desired: f64,
        velocity: f64,
        torque: f64,
    ) {
        self.tick_time.push(t);
        self.arm_angle.push(angle);
        self.desired_angle.push(desired);
        self.arm_velocity.push(velocity);
        self.torque.push(torque);
    }
}
