//! Bring your own learner (SPEC §10): any Python object with `reset(seed)`,
//! `propose(goal, observation, throw_index) -> (alpha, beta, theta_s)` and
//! `learn(goal, command, measured_apex, throw_index)`, run by the Rust runner
//! ([`Runner::run_episode`]) with the same scenario, env seeds and metrics as a Rust
//! learner. [`PyObjectLearner`] is the Rust [`Learner`] that wraps it: the GIL is acquired
//! inside each call (the simulator runs with it released), and an exception raised in the
//! object or a command that is not one is reported through [`Learner::failure`], which
//! ends the episode at that throw ([`RunError::Learner`]); the Python caller gets a
//! `throwlab.LearnerError` (with the object's exception as `__cause__`) or, for a bad
//! command, a `throwlab.InvalidActionError`, and no episode.

use std::cell::RefCell;

use numpy::PyArray1;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyList, PyString};

use throwlab_agents::learner::{Learner, ThrowContext, ThrowOutcome};
use throwlab_agents::model::ModelParams;
use throwlab_env::ArmCommand;
use throwlab_eval::runner::{RunError, Runner};

use crate::learners::{episode_dict, scenario_of};
use crate::{INVALID_ACTION, LEARNER_ERROR, env_error, raise};

/// The command the wrapper returns from a failed `propose` (never thrown: the runner stops
/// first); the paper's check command, inside the command domain.
const PLACEHOLDER: ArmCommand = ArmCommand {
    alpha: -2400.0,
    beta: 184.0,
    theta_s: -0.1,
};

/// Why the object cannot go on.
enum Failure {
    /// One of its methods raised (`call`: which); re-raised with it as `__cause__`.
    Raised { call: &'static str, error: PyErr },
    /// It returned something that is not what the protocol asks for (a bad command is an
    /// `InvalidActionError`, another bad value a `LearnerError`).
    Bad { message: String, action: bool },
}

impl Failure {
    fn message(&self, py: Python<'_>) -> String {
        match self {
            Failure::Raised { call, error } => {
                let ty = error
                    .get_type(py)
                    .name()
                    .map_or_else(|_| "an exception".to_owned(), |n| n.to_string());
                let text = error
                    .value(py)
                    .str()
                    .map_or_else(|_| String::new(), |s| s.to_string());
                if text.is_empty() {
                    format!("{call} raised {ty}")
                } else {
                    format!("{call} raised {ty}: {text}")
                }
            }
            Failure::Bad { message, .. } => message.clone(),
        }
    }
}

/// A Python object as a [`Learner`].
pub(crate) struct PyObjectLearner {
    obj: Py<PyAny>,
    name: String,
    training_throws: u64,
    /// Whether the object has a `trajectory_parameter` attribute.
    has_trajectory: bool,
    /// The first failure since the runner last asked, and the last one it was told of.
    failure: RefCell<Option<Failure>>,
    reported: Option<Failure>,
}

impl PyObjectLearner {
    pub(crate) fn new(py: Python<'_>, obj: Py<PyAny>, name: String, training_throws: u64) -> Self {
        let has_trajectory = obj
            .bind(py)
            .hasattr(pyo3::intern!(py, "trajectory_parameter"))
            .unwrap_or(false);
        PyObjectLearner {
            obj,
            name,
            training_throws,
            has_trajectory,
            failure: RefCell::new(None),
            reported: None,
        }
    }

    fn failed(&self) -> bool {
        self.failure.borrow().is_some()
    }

    fn fail(&self, failure: Failure) {
        let mut f = self.failure.borrow_mut();
        if f.is_none() {
            *f = Some(failure);
        }
    }

    /// The Python exception of the failure the runner stopped at.
    pub(crate) fn take_error(&mut self, py: Python<'_>, message: String) -> PyErr {
        match self.reported.take() {
            Some(Failure::Raised { error, .. }) if !error.is_instance_of::<PyException>(py) => {
                // KeyboardInterrupt, SystemExit: not the learner's error; raised as they are.
                error
            }
            Some(Failure::Raised { error, .. }) => {
                let e = raise(py, &LEARNER_ERROR, message);
                e.set_cause(py, Some(error));
                e
            }
            Some(Failure::Bad { action: true, .. }) => raise(py, &INVALID_ACTION, message),
            _ => raise(py, &LEARNER_ERROR, message),
        }
    }
}

/// Whether `v` is a bool (Python's or numpy's), which the protocol does not take as a number.
fn is_bool(v: &Bound<'_, PyAny>) -> bool {
    v.is_instance_of::<PyBool>()
        || v.get_type()
            .fully_qualified_name()
            .is_ok_and(|n| n == "numpy.bool" || n == "numpy.bool_")
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
}

/// A real number, or why `v` is not one.
fn number(v: &Bound<'_, PyAny>) -> Result<f64, String> {
    if is_bool(v) || v.is_instance_of::<PyString>() || v.is_instance_of::<PyBytes>() {
        return Err(format!("is a {}, not a number", type_name(v)));
    }
    v.extract::<f64>()
        .map_err(|_| format!("is a {}, not a number", type_name(v)))
}

/// The command (alpha, beta, theta_s) in `v`, or why it is not one (naming the field).
fn command_of(v: &Bound<'_, PyAny>) -> Result<ArmCommand, String> {
    const FIELDS: [&str; 3] = ["alpha", "beta", "theta_s"];
    let not_three = || {
        format!(
            "is a {}, not a sequence of 3 numbers (alpha, beta, theta_s)",
            type_name(v)
        )
    };
    if v.is_instance_of::<PyString>() || v.is_instance_of::<PyBytes>() {
        return Err(not_three());
    }
    let items: Vec<Bound<'_, PyAny>> = match v.try_iter() {
        Ok(it) => it
            .take(4)
            .collect::<PyResult<_>>()
            .map_err(|_| not_three())?,
        Err(_) => return Err(not_three()),
    };
    if items.len() != 3 {
        let n = if items.len() > 3 {
            "more than 3".to_owned()
        } else {
            items.len().to_string()
        };
        return Err(format!(
            "has {n} components; a command has 3 (alpha, beta, theta_s)"
        ));
    }
    let mut c = [0.0; 3];
    for (k, item) in items.iter().enumerate() {
        c[k] = number(item).map_err(|why| format!("field `{}` {why}", FIELDS[k]))?;
    }
    let command = ArmCommand::new(c[0], c[1], c[2]);
    command.validate().map_err(|e| e.to_string())?;
    Ok(command)
}

/// u = (alpha, beta, theta_s, t_t) from the object's `trajectory_parameter` (None or 4
/// finite numbers).
fn trajectory_of(v: &Bound<'_, PyAny>) -> Result<Option<[f64; 4]>, String> {
    if v.is_none() {
        return Ok(None);
    }
    let bad = || {
        format!(
            "trajectory_parameter is a {}; give None or 4 finite numbers (alpha, beta, \
             theta_s, t_t)",
            type_name(v)
        )
    };
    let items: Vec<f64> = v
        .try_iter()
        .map_err(|_| bad())?
        .take(5)
        .map(|x| x.map_err(|_| ()).and_then(|x| number(&x).map_err(|_| ())))
        .collect::<Result<_, ()>>()
        .map_err(|()| bad())?;
    match <[f64; 4]>::try_from(items.as_slice()) {
        Ok(u) if u.iter().all(|x| x.is_finite()) => Ok(Some(u)),
        _ => Err(bad()),
    }
}

fn pair(v: [f64; 2]) -> (f64, f64) {
    (v[0], v[1])
}

impl Learner for PyObjectLearner {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        *self.failure.get_mut() = None;
        self.reported = None;
        Python::attach(|py| {
            if let Err(error) = self.obj.bind(py).call_method1("reset", (seed,)) {
                self.fail(Failure::Raised {
                    call: "reset",
                    error,
                });
            }
        });
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        if self.failed() {
            return PLACEHOLDER;
        }
        Python::attach(|py| {
            let observation = PyArray1::from_slice(py, &context.observation);
            let args = (pair(context.goal), observation, context.throw_index);
            match self.obj.bind(py).call_method1("propose", args) {
                Err(error) => {
                    self.fail(Failure::Raised {
                        call: "propose",
                        error,
                    });
                    PLACEHOLDER
                }
                Ok(v) => match command_of(&v) {
                    Ok(c) => c,
                    Err(why) => {
                        self.fail(Failure::Bad {
                            message: format!("propose returned an invalid command: {why}"),
                            action: true,
                        });
                        PLACEHOLDER
                    }
                },
            }
        })
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        if self.failed() {
            return;
        }
        Python::attach(|py| {
            let c = outcome.command;
            let args = (
                pair(outcome.goal),
                (c.alpha, c.beta, c.theta_s),
                outcome.measured_apex.map(pair),
                outcome.throw_index,
            );
            if let Err(error) = self.obj.bind(py).call_method1("learn", args) {
                self.fail(Failure::Raised {
                    call: "learn",
                    error,
                });
            }
        });
    }

    fn trajectory_parameter(&self) -> Option<[f64; 4]> {
        if !self.has_trajectory || self.failed() {
            return None;
        }
        Python::attach(|py| {
            let got = self
                .obj
                .bind(py)
                .getattr(pyo3::intern!(py, "trajectory_parameter"));
            match got {
                Err(error) => {
                    self.fail(Failure::Raised {
                        call: "trajectory_parameter",
                        error,
                    });
                    None
                }
                Ok(v) => trajectory_of(&v).unwrap_or_else(|message| {
                    self.fail(Failure::Bad {
                        message,
                        action: false,
                    });
                    None
                }),
            }
        })
    }

    fn training_throws(&self) -> u64 {
        self.training_throws
    }

    fn failure(&mut self) -> Option<String> {
        let f = self.failure.get_mut().take()?;
        let message = Python::attach(|py| f.message(py));
        self.reported = Some(f);
        Some(message)
    }
}

/// Runs the Python learner `obj` (checked by `throwlab.run_scenario`: its methods, `name`
/// and `training_throws`) on `scenario` under `preset`, one episode per seed in seed order,
/// with the Rust runner (the GIL released between the object's calls). The episodes as
/// `run_scenario` gives them for a Rust learner.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn run_object_scenario<'py>(
    py: Python<'py>,
    obj: Py<PyAny>,
    name: String,
    training_throws: u64,
    scenario: &str,
    preset: &str,
    seeds: Vec<u64>,
    epsilon: f64,
) -> PyResult<Bound<'py, PyList>> {
    let scenario = scenario_of(py, scenario, preset)?;
    let mut learner = PyObjectLearner::new(py, obj, name, training_throws);
    let runner = Runner::new(ModelParams::default());
    let mut logs = Vec::with_capacity(seeds.len());
    for &seed in &seeds {
        let log = py.detach(|| runner.run_episode(&scenario, &mut learner, seed, &mut []));
        match log {
            Ok(log) => logs.push(log),
            Err(RunError::Learner(f)) => return Err(learner.take_error(py, f.to_string())),
            Err(RunError::Env(e)) => return Err(env_error(py, &e)),
            Err(other) => return Err(raise(py, &LEARNER_ERROR, other.to_string())),
        }
    }
    let out = PyList::empty(py);
    for log in &logs {
        out.append(episode_dict(py, &scenario, log, epsilon)?)?;
    }
    Ok(out)
}
