//! The paper's learner [paper, Sec. III, Fig. 6–7] and its two relatives (SPEC §9–§10).
//!
//! * `virtual-goal`: before every throw, solve the inverse problem eq. 19 for the virtual
//!   goal x̂ (warm-started from the previous u, multi-start for the first throw), throw
//!   u's (α, β, θs); after the throw update x̂ ← x̂ + k e [paper, eq. 18] with k = 0.7.
//!   x̂ starts at the goal and is reset to the new goal when the goal changes; a throw
//!   without measurement leaves it unchanged.
//! * `virtual-goal-nolimits`: the same without the τmax and θ̇max rows of h_M (the
//!   ablation of paper Fig. 13–14).
//! * `model-inverse`: k = 0, i.e. it solves eq. 19 for the real goal every throw and never
//!   learns: the floor set by the model's error.
//!
//! Revisited goals \[ours\]: the learner keeps (x̂, u) per goal it has seen, and restores
//! them when a goal comes back (the paper's storage and juggling tasks throw to goals
//! "learned in advance"); a goal never seen starts from x̂ = goal, unless a transfer
//! learner started it elsewhere ([`VirtualGoalLearner::start_goal`], used by
//! `virtual-goal-transfer`; the three learners here never call it).
//!
//! Safety: a solve that fails or returns a command outside the command domain is not
//! thrown; the learner repeats its last good command for that goal (or the cold-start
//! fallback).

use throwlab_env::ArmCommand;

use crate::inverse::{InverseError, InverseSettings, InverseSolver};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// Settings of the virtual-goal learner family.
#[derive(Debug, Clone)]
pub struct VirtualGoalConfig {
    /// Name reported by the learner.
    pub name: String,
    /// Learning gain k of eq. 18, 0 ≤ k ≤ 1 (0: never learn). Default 0.7 \[paper\].
    pub gain: f64,
    /// The inverse problem: model, weights (paper defaults), actuator rows on or off.
    pub inverse: InverseSettings,
}

impl VirtualGoalConfig {
    /// The paper's learner: k = 0.7, paper weights, actuator limits on.
    pub fn paper(params: ModelParams) -> Self {
        let inverse = InverseSettings {
            params,
            ..InverseSettings::default()
        };
        VirtualGoalConfig {
            name: NAME.into(),
            gain: 0.7,
            inverse,
        }
    }

    /// The ablation without the τmax and θ̇max rows [paper, Fig. 13–14].
    pub fn without_actuator_limits(params: ModelParams) -> Self {
        let mut c = Self::paper(params);
        c.name = NOLIMITS_NAME.into();
        c.inverse.with_actuator_limits = false;
        c
    }

    /// Solve for the real goal every throw, never learn (k = 0).
    pub fn model_inverse(params: ModelParams) -> Self {
        let mut c = Self::paper(params);
        c.name = MODEL_INVERSE_NAME.into();
        c.gain = 0.0;
        c
    }
}

#[derive(Debug, Clone, Copy)]
struct GoalMemory {
    goal: [f64; 2],
    virtual_goal: [f64; 2],
    u: Option<[f64; 4]>,
    /// Measured throws at this goal.
    measured: u32,
    /// The first solve for this goal is cold (Δu term dropped) rather than warm from
    /// another goal's u (goals started by [`VirtualGoalLearner::start_goal`]).
    cold_start: bool,
}

/// The virtual-goal learner (see the module doc).
pub struct VirtualGoalLearner {
    config: VirtualGoalConfig,
    solver: InverseSolver,
    memory: Vec<GoalMemory>,
    current: usize,
    last_u: Option<[f64; 4]>,
}

impl VirtualGoalLearner {
    /// A learner with the given settings.
    pub fn new(config: VirtualGoalConfig) -> Result<Self, InverseError> {
        let solver = InverseSolver::new(config.inverse.clone())?;
        Ok(VirtualGoalLearner {
            config,
            solver,
            memory: Vec::new(),
            current: 0,
            last_u: None,
        })
    }

    /// The current virtual goal x̂, m.
    pub fn virtual_goal(&self) -> Option<[f64; 2]> {
        self.memory.get(self.current).map(|m| m.virtual_goal)
    }

    /// Whether `goal` has been seen in this episode.
    pub fn knows_goal(&self, goal: [f64; 2]) -> bool {
        self.memory.iter().any(|m| m.goal == goal)
    }

    /// The learned offsets x̂ − goal (m) of the goals with at least one measured throw, with
    /// their goals, in order of first appearance.
    pub fn learned_offsets(&self) -> Vec<([f64; 2], [f64; 2])> {
        self.memory
            .iter()
            .filter(|m| m.measured > 0)
            .map(|m| {
                (
                    m.goal,
                    [m.virtual_goal[0] - m.goal[0], m.virtual_goal[1] - m.goal[1]],
                )
            })
            .collect()
    }

    /// Starts the new goal `goal` at the virtual goal `virtual_goal` instead of the goal
    /// itself, its first inverse problem solved cold (Δu term dropped, as for the first
    /// throw of an episode). No effect on a goal already seen or for a non-finite input.
    pub fn start_goal(&mut self, goal: [f64; 2], virtual_goal: [f64; 2]) {
        if self.knows_goal(goal) || !goal.iter().chain(&virtual_goal).all(|v| v.is_finite()) {
            return;
        }
        self.memory.push(GoalMemory {
            goal,
            virtual_goal,
            u: None,
            measured: 0,
            cold_start: true,
        });
    }

    fn slot(&mut self, goal: [f64; 2]) -> usize {
        if let Some(i) = self.memory.iter().position(|m| m.goal == goal) {
            return i;
        }
        self.memory.push(GoalMemory {
            goal,
            virtual_goal: goal,
            u: None,
            measured: 0,
            cold_start: false,
        });
        self.memory.len() - 1
    }
}

fn command_of(u: &[f64; 4]) -> Option<ArmCommand> {
    let c = ArmCommand::new(u[0], u[1], u[2]);
    c.validate().ok().map(|_| c)
}

impl Learner for VirtualGoalLearner {
    fn name(&self) -> &str {
        &self.config.name
    }

    fn reset(&mut self, _seed: u64) {
        self.memory.clear();
        self.current = 0;
        self.last_u = None;
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let i = self.slot(context.goal);
        self.current = i;
        let target = self.memory[i].virtual_goal;
        // Warm start from this goal's last u, else from the last u of any goal (unless the
        // goal was started cold).
        let previous = if self.memory[i].cold_start {
            self.memory[i].u
        } else {
            self.memory[i].u.or(self.last_u)
        };
        let solution = match previous {
            Some(u) => self.solver.solve_warm(target, u),
            None => self.solver.solve_cold(target),
        };
        // Accept a converged solve, or an unconverged one that still satisfies h_T = 0 and
        // h_M ≤ 0 (its apex is merely not optimal).
        let feasible = solution.h_t.abs() < 1e-6 && solution.h_m_max <= 1e-8;
        let accepted =
            (solution.status.is_success() || feasible) && command_of(&solution.u).is_some();
        let u = if accepted {
            Some(solution.u)
        } else {
            previous.filter(|u| command_of(u).is_some())
        };
        let u = u.unwrap_or_else(|| {
            let s = self.solver.solve_cold(context.goal);
            s.u
        });
        self.memory[i].u = Some(u);
        self.last_u = Some(u);
        command_of(&u).unwrap_or(ArmCommand::SPEC_CHECK)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        if let (Some(e), Some(m)) = (outcome.error, self.memory.get_mut(self.current))
            && e[0].is_finite()
            && e[1].is_finite()
        {
            let k = self.config.gain;
            m.measured = m.measured.saturating_add(1);
            m.virtual_goal = [m.virtual_goal[0] + k * e[0], m.virtual_goal[1] + k * e[1]];
        }
    }

    fn trajectory_parameter(&self) -> Option<[f64; 4]> {
        self.last_u
    }
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "virtual-goal";

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NOLIMITS_NAME: &str = "virtual-goal-nolimits";

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const MODEL_INVERSE_NAME: &str = "model-inverse";
