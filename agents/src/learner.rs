//! The learner's role (SPEC §10): a learner proposes the next command and learns from what
//! the robot measured. The runner of the crate `throwlab-eval` owns the loop, the observers,
//! the progress bar and the logs (argmin's Solver/Executor split).
//!
//! A learner sees only what a real robot would: the goal of the next throw, the
//! environment's observation vector, and after the throw the commanded action and the
//! camera's measured apex (or that there was none). It never reads the simulator's true
//! apex, μ or release state.

use throwlab_env::{ArmCommand, Observation};

/// What a learner is told before it proposes a throw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrowContext {
    /// 0-based index of the throw in the episode.
    pub throw_index: u32,
    /// Goal (x, y) of this throw, m.
    pub goal: [f64; 2],
    /// The environment's observation before the throw (layout: `throwlab_env::env`).
    pub observation: Observation,
}

/// What a learner is told after a throw: only what a real robot measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrowOutcome {
    /// 0-based index of the throw in the episode.
    pub throw_index: u32,
    /// The goal the throw aimed at, m.
    pub goal: [f64; 2],
    /// The command that was thrown.
    pub command: ArmCommand,
    /// The camera's measured apex, m, or `None` when the throw gave no measurement.
    pub measured_apex: Option<[f64; 2]>,
    /// e = goal − measured apex [paper, eq. 17], m, if measured.
    pub error: Option<[f64; 2]>,
}

/// A learner: proposes commands and learns from measured outcomes.
///
/// Contract: `propose` never returns a non-finite command or one outside the command
/// domain (α < 0, β > 0, −π/2 < θs < 0); the runner checks it and counts a violation of
/// this contract as a bug (it panics in debug builds of the tests via `debug_assert`).
pub trait Learner: Send {
    /// The learner's name as used on the command line and in the leaderboard.
    fn name(&self) -> &str;

    /// A new episode starts (nothing learned in earlier episodes is assumed kept, unless
    /// the learner documents otherwise).
    fn reset(&mut self, seed: u64);

    /// The command for the next throw.
    fn propose(&mut self, context: &ThrowContext) -> ArmCommand;

    /// Learns from the outcome of the command last proposed.
    fn learn(&mut self, outcome: &ThrowOutcome);

    /// The learner's current trajectory parameter u = (α, β, θs, t_t) [paper, eq. 8], if it
    /// has one (model-based learners); used for the ‖Δu‖ figure.
    fn trajectory_parameter(&self) -> Option<[f64; 4]> {
        None
    }

    /// Throws this learner spent before the episode (training throws, for policies), to
    /// be reported beside its metrics.
    fn training_throws(&self) -> u64 {
        0
    }

    /// Why this learner cannot go on, if it has failed since this was last asked; taking
    /// the failure clears it. For learners that wrap foreign code (a Python object from
    /// the bindings: an exception raised in its `propose`, `learn` or `reset`, or a
    /// command it returned that is not one): they report the failure here instead of
    /// panicking, and return any valid command from the failed `propose`, which is not
    /// thrown. The runner asks after `reset`, after every `propose` (before the throw) and
    /// after every `learn`, and ends the episode at the first failure with
    /// `RunError::Learner` of `throwlab-eval`, naming the learner, the throw and the seed;
    /// the failed episode's log is not returned. Rust learners do not fail: the default is
    /// `None`, and it changes nothing of their episodes.
    fn failure(&mut self) -> Option<String> {
        None
    }
}
