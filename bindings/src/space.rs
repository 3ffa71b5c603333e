//! The command space of the Rust black-box learners (`throwlab_agents::learners::common`),
//! for Python optimisers that should work on the same terms (`throwlab.peers`): the scaled
//! command z = (α/4000, β/(τmax/I), θs/(π/2)), the `model-inverse` prior per goal
//! ([`Prior`]), the Euclidean projection onto the feasible set F inside h_M
//! ([`Feasible::project_or`]) and the command thrown for z ([`Feasible::safe_command`]),
//! and the loss ‖e‖² with [`FAILED_LOSS`] for a throw without measurement ([`loss_of`]).
//! Nothing of it is re-implemented in Python.

use std::sync::Mutex;

use pyo3::prelude::*;

use throwlab_agents::learner::ThrowOutcome;
use throwlab_agents::learners::common::{FAILED_LOSS, Feasible, Prior, loss_of};
use throwlab_agents::model::ModelParams;
use throwlab_env::ArmCommand;

use crate::{INVALID_CONFIG, raise};

/// The paper's check command, the fallback of a non-finite z entry (as the Rust learners).
const CHECK: ArmCommand = ArmCommand {
    alpha: -2400.0,
    beta: 184.0,
    theta_s: -0.1,
};

/// The black-box learners' command space on the nominal model. Use `throwlab.peers`.
#[pyclass(module = "throwlab._native", name = "CommandSpace", frozen)]
pub struct PyCommandSpace {
    // A Mutex because the prior caches its solves (and to make the class Sync).
    prior: Mutex<Prior>,
    feasible: Feasible,
}

fn finite_goal(py: Python<'_>, goal: (f64, f64)) -> PyResult<[f64; 2]> {
    if goal.0.is_finite() && goal.1.is_finite() {
        Ok([goal.0, goal.1])
    } else {
        Err(raise(
            py,
            &INVALID_CONFIG,
            format!("goal must be finite, got {goal:?}"),
        ))
    }
}

#[pymethods]
impl PyCommandSpace {
    #[new]
    fn new() -> Self {
        let params = ModelParams::default();
        PyCommandSpace {
            prior: Mutex::new(Prior::new(params)),
            feasible: Feasible::new(&params),
        }
    }

    /// The scale of z: (4000 rad/s^3, tau_max/I rad/s^2, pi/2 rad).
    #[getter]
    fn scale(&self) -> (f64, f64, f64) {
        let s = self.feasible.scale();
        (s[0], s[1], s[2])
    }

    /// z of the `model-inverse` command for `goal` (the cold solve of eq. 19, projected
    /// onto F; cached per goal): where every black-box learner starts.
    fn prior_z(&self, py: Python<'_>, goal: (f64, f64)) -> PyResult<(f64, f64, f64)> {
        let goal = finite_goal(py, goal)?;
        let z = py.detach(|| {
            let mut prior = match self.prior.lock() {
                Ok(p) => p,
                Err(p) => p.into_inner(),
            };
            prior.z_for(goal)
        });
        Ok((z[0], z[1], z[2]))
    }

    /// The Euclidean projection of z onto F (a non-finite entry replaced by the check
    /// command's).
    fn project(&self, z: (f64, f64, f64)) -> (f64, f64, f64) {
        let fallback = self.feasible.to_z(&CHECK);
        let p = self.feasible.project_or(&[z.0, z.1, z.2], &fallback);
        (p[0], p[1], p[2])
    }

    /// The command (alpha, beta, theta_s) thrown for z: that of its projection onto F.
    fn command(&self, z: (f64, f64, f64)) -> (f64, f64, f64) {
        let fallback = self.feasible.to_z(&CHECK);
        let c = self.feasible.safe_command(&[z.0, z.1, z.2], &fallback);
        (c.alpha, c.beta, c.theta_s)
    }

    /// z of a command (no projection).
    fn to_z(&self, command: (f64, f64, f64)) -> (f64, f64, f64) {
        let z = self
            .feasible
            .to_z(&ArmCommand::new(command.0, command.1, command.2));
        (z[0], z[1], z[2])
    }

    /// Whether z lies in F (to `tol`).
    #[pyo3(signature = (z, tol=0.0))]
    fn contains(&self, z: (f64, f64, f64), tol: f64) -> bool {
        self.feasible.contains(&[z.0, z.1, z.2], tol)
    }

    /// The loss of a throw at `goal` as the Rust black-box learners count it: ‖e‖² (m²,
    /// e = goal − measured apex), at most FAILED_LOSS, and FAILED_LOSS without a (finite)
    /// measurement.
    #[staticmethod]
    fn loss(goal: (f64, f64), measured_apex: Option<(f64, f64)>) -> f64 {
        let goal = [goal.0, goal.1];
        let measured_apex = measured_apex.map(|(x, y)| [x, y]);
        loss_of(&ThrowOutcome {
            throw_index: 0,
            goal,
            command: CHECK,
            measured_apex,
            error: measured_apex.map(|a| [goal[0] - a[0], goal[1] - a[1]]),
        })
    }
}

/// Registers the class and FAILED_LOSS.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCommandSpace>()?;
    m.add("FAILED_LOSS", FAILED_LOSS)
}
