//! What the runner records (SPEC §10): one [`ThrowRecord`] per throw and one
//! [`EpisodeLog`] per episode, the input of the metrics, figures, logs and leaderboard.

use serde::{Deserialize, Serialize};
use throwlab_agents::learners::LearnerClass;
use throwlab_env::{ArmCommand, ArmScheme, ThrowStatus};

fn is_default_scheme(s: &ArmScheme) -> bool {
    *s == ArmScheme::default()
}

/// One throw as logged (CSV and JSON lines, and the figures).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThrowRecord {
    /// 1-based throw number.
    pub throw: u32,
    /// Segment name.
    pub segment: String,
    /// Goal (x, y), m.
    pub goal: [f64; 2],
    /// The command.
    pub command: ArmCommand,
    /// The learner's trajectory parameter u = (α, β, θs, t_t), when it has one; else the
    /// command with the model's first release time.
    pub u: [f64; 4],
    /// ‖Δũ‖: change of u from the previous throw, scaled by s of SPEC §9 (0 for throw 1).
    pub delta_u: f64,
    /// Throw status.
    pub status: ThrowStatus,
    /// Measured apex, m.
    pub measured_apex: Option<[f64; 2]>,
    /// ‖e‖, m, if measured.
    pub error_norm: Option<f64>,
    /// Reward.
    pub reward: f64,
    /// Saturated servo ticks.
    pub saturated_ticks: u32,
    /// Command outside the actuator region h_M.
    pub violation: bool,
    /// Time the learner spent in `propose` for this throw plus `learn` after the previous
    /// one, µs (timing). Only those two calls are timed: the runner's bookkeeping (u, Δũ,
    /// the segment, the observers) is not part of it.
    pub update_micros: f64,
}

/// All throws of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeLog {
    /// Learner name.
    pub learner: String,
    /// Scenario name.
    pub scenario: String,
    /// Noise preset name.
    pub preset: String,
    /// Seed.
    pub seed: u64,
    /// The learner's class (SPEC §10), for episodes run outside the leaderboard
    /// (`throwlab leaderboard --external`): it says how the leaderboard groups a learner
    /// the registry does not know ([`crate::leaderboard::classes`]). The runner leaves it
    /// `None` (its learners are the registry's); absent from JSON when `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learner_class: Option<LearnerClass>,
    /// How the simulator integrated the arm (`integrator.arm_scheme`): a replay
    /// ([`crate::verify::replay`]) throws with it. Absent from JSON when it is the default,
    /// `closed-form` (issue 28); episodes recorded before that ran `rk4` and say so.
    #[serde(default, skip_serializing_if = "is_default_scheme")]
    pub arm_scheme: ArmScheme,
    /// Training throws the learner spent before the episode.
    pub training_throws: u64,
    /// The throws.
    pub throws: Vec<ThrowRecord>,
}

/// Whether a throw reached the goal tolerance `tolerance` (m).
pub fn within(record: &ThrowRecord, tolerance: f64) -> bool {
    record.status == ThrowStatus::Measured && record.error_norm.is_some_and(|e| e <= tolerance)
}
