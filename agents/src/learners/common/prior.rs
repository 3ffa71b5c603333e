//! The prior of the model-free learners: the `model-inverse` command for a goal, cached
//! per goal ([`Prior`]).

use throwlab_env::ArmCommand;

use super::feasible::Feasible;
use crate::inverse::{InverseSettings, InverseSolver};
use crate::model::ModelParams;

/// The `model-inverse` command per goal (cold inverse solve of eq. 19), cached.
#[derive(Debug)]
pub struct Prior {
    solver: InverseSolver,
    feasible: Feasible,
    cache: Vec<([f64; 2], [f64; 3])>,
}

impl Prior {
    /// A prior on the nominal model `params`.
    pub fn new(params: ModelParams) -> Self {
        let settings = InverseSettings {
            params,
            ..InverseSettings::default()
        };
        let solver = InverseSolver::new(settings).expect("default inverse settings are valid");
        Prior {
            solver,
            feasible: Feasible::new(&params),
            cache: Vec::new(),
        }
    }

    /// The feasible set.
    pub fn feasible(&self) -> &Feasible {
        &self.feasible
    }

    /// z of the model-inverse command for `goal`, projected onto F (cached per goal: a
    /// learner meets few goals per episode).
    pub fn z_for(&mut self, goal: [f64; 2]) -> [f64; 3] {
        if let Some((_, z)) = self.cache.iter().find(|(g, _)| *g == goal) {
            return *z;
        }
        let z = self.solve_z(goal);
        self.cache.push((goal, z));
        z
    }

    /// z of the model-inverse command for `goal`, projected onto F, solved afresh (one
    /// cold solve of eq. 19; for callers that meet a new goal at every throw).
    pub fn solve_z(&mut self, goal: [f64; 2]) -> [f64; 3] {
        let s = self.solver.solve_cold(goal);
        let c = ArmCommand::new(s.u[0], s.u[1], s.u[2]);
        let fallback = self.feasible.to_z(&ArmCommand::SPEC_CHECK);
        self.feasible.project_or(&self.feasible.to_z(&c), &fallback)
    }
}
