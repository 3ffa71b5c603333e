//! The Rust learners of `throwlab-agents` (registry, runner, scenarios, metrics) for Python:
//! `Learner` steps one learner by hand against any environment; `run_scenario` runs whole
//! episodes with the Rust runner, the GIL released.

use std::sync::Mutex;

use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use throwlab_agents::learner::{Learner, ThrowContext, ThrowOutcome};
use throwlab_agents::learners::{LEARNER_NAMES, LearnerSettings, build_learner_with};
use throwlab_agents::model::ModelParams;
use throwlab_env::goals::MAX_GOAL_COORDINATE;
use throwlab_env::{ActionBox, ArmCommand, NoisePreset, OBS_DIM, Readable};
use throwlab_eval::metrics::{EPSILON, episode_metrics};
use throwlab_eval::record::EpisodeLog;
use throwlab_eval::runner::Runner;
use throwlab_eval::scenario::{Scenario, ScenarioKind};

use crate::guard::{exclusive, shared};
use crate::{INVALID_ACTION, INVALID_CONFIG, env_error, parse_config, raise};

fn unknown(py: Python<'_>, message: String) -> PyErr {
    raise(py, &INVALID_CONFIG, message)
}

fn build(
    py: Python<'_>,
    name: &str,
    settings: Option<&LearnerSettings>,
) -> PyResult<Box<dyn Learner>> {
    build_learner_with(name, ModelParams::default(), settings)
        .map_err(|e| unknown(py, e.to_string()))
}

/// The settings of `name` from the JSON of its fields (`settings_json`, an object; `None`:
/// none given), else the committed tuned ones for `scenario` (if `tuned`), else none (the
/// reference settings).
fn settings_of(
    py: Python<'_>,
    name: &str,
    settings_json: Option<&str>,
    scenario: Option<&str>,
    tuned: bool,
) -> PyResult<Option<LearnerSettings>> {
    if let Some(text) = settings_json {
        let fields: serde_json::Value =
            serde_json::from_str(text).map_err(|e| unknown(py, format!("settings: {e}")))?;
        if !fields.is_object() {
            return Err(unknown(
                py,
                format!("settings of `{name}` must be a dict of its fields"),
            ));
        }
        let settings: LearnerSettings = serde_json::from_value(serde_json::json!({ name: fields }))
            .map_err(|e| unknown(py, format!("settings of `{name}`: {e}")))?;
        settings
            .validate()
            .map_err(|e| unknown(py, e.to_string()))?;
        return Ok(Some(settings));
    }
    Ok(match (tuned, scenario) {
        (true, Some(s)) => throwlab_eval::tuned::tuned_settings(name, s).map(|t| t.file.settings),
        _ => None,
    })
}

/// The settings `name` runs with on `scenario` by default, as JSON `{"settings": {...},
/// "source": "reference" | "tuned: <file>"}` (`null` settings for a learner without any).
#[pyfunction]
#[pyo3(signature = (name, scenario=None))]
pub fn learner_settings(py: Python<'_>, name: &str, scenario: Option<&str>) -> PyResult<String> {
    build(py, name, None)?;
    let tuned = scenario.and_then(|s| throwlab_eval::tuned::tuned_settings(name, s));
    let (settings, source) = match tuned {
        Some(t) => (Some(t.file.settings), format!("tuned: {}", t.path)),
        None => (LearnerSettings::reference(name), "reference".to_owned()),
    };
    let fields = settings
        .and_then(|s| serde_json::to_value(&s).ok())
        .and_then(|v| v.get(name).cloned())
        .unwrap_or(serde_json::Value::Null);
    Ok(serde_json::json!({"settings": fields, "source": source}).to_string())
}

pub(crate) fn scenario_of(py: Python<'_>, scenario: &str, preset: &str) -> PyResult<Scenario> {
    let kind: ScenarioKind =
        scenario
            .parse()
            .map_err(|e: throwlab_eval::scenario::UnknownScenario| {
                let names: Vec<&str> = ScenarioKind::ALL.iter().map(|k| k.name()).collect();
                unknown(
                    py,
                    format!(
                        "unknown scenario `{}`: use one of {}",
                        e.0,
                        names.join(", ")
                    ),
                )
            })?;
    // The preset's error names the presets.
    let preset: NoisePreset = preset
        .parse()
        .map_err(|e: throwlab_env::ConfigError| unknown(py, e.to_string()))?;
    Ok(Scenario::new(kind, preset))
}

/// A JSON value (what serde makes of a Rust log) as plain Python values.
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn to_json<T: serde::Serialize>(v: &T) -> PyResult<serde_json::Value> {
    serde_json::to_value(v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// Names of the learners the Rust registry builds.
#[pyfunction]
pub fn learner_names() -> Vec<&'static str> {
    LEARNER_NAMES.to_vec()
}

/// Names of the learners that have a search space (what `throwlab tune` tunes), from the
/// built-in registry.
#[pyfunction]
pub fn tunable_names() -> Vec<&'static str> {
    throwlab_agents::learners::Registry::builtin().tunable_names()
}

/// Names of the scenarios of SPEC §11.
#[pyfunction]
pub fn scenario_names() -> Vec<&'static str> {
    ScenarioKind::ALL.iter().map(|k| k.name()).collect()
}

/// Runs `learner` (a registry name) on `scenario` under `preset`, one episode per seed
/// (in parallel, the GIL released), with the Rust runner. Each episode is a dict: the
/// `EpisodeLog` (learner, scenario, preset, seed, training_throws, throws: the per-throw
/// records) and `metrics`, the per-segment metrics at tolerance `epsilon` (m).
#[pyfunction]
#[pyo3(signature = (learner, scenario="paper", preset="paper", seeds=vec![0], epsilon=EPSILON, settings_json=None, tuned=true))]
#[allow(clippy::too_many_arguments)]
pub fn run_scenario<'py>(
    py: Python<'py>,
    learner: &str,
    scenario: &str,
    preset: &str,
    seeds: Vec<u64>,
    epsilon: f64,
    settings_json: Option<&str>,
    tuned: bool,
) -> PyResult<Bound<'py, PyList>> {
    let settings = settings_of(py, learner, settings_json, Some(scenario), tuned)?;
    build(py, learner, settings.as_ref())?; // the name's error before any work
    let scenario = scenario_of(py, scenario, preset)?;
    let name = learner.to_owned();
    let runner = Runner::new(ModelParams::default());
    let logs = py
        .detach(|| {
            runner.run_seeds(
                &scenario,
                || {
                    build_learner_with(&name, ModelParams::default(), settings.as_ref())
                        .expect("checked above")
                },
                &seeds,
            )
        })
        .map_err(|e| env_error(py, &e))?;
    let out = PyList::empty(py);
    for log in &logs {
        out.append(episode_dict(py, &scenario, log, epsilon)?)?;
    }
    Ok(out)
}

/// An episode as `run_scenario` gives it: the `EpisodeLog` as plain Python values and its
/// per-segment `metrics` at tolerance `epsilon` (m).
pub(crate) fn episode_dict<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    log: &EpisodeLog,
    epsilon: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = json_to_py(py, &to_json(log)?)?.cast_into::<PyDict>()?;
    let metrics = episode_metrics(scenario, log, epsilon);
    d.set_item("metrics", json_to_py(py, &to_json(&metrics)?)?)?;
    Ok(d)
}

/// One Rust learner, stepped by hand. Use `throwlab.Learner` instead.
///
/// Every input is checked here, before the learner sees it (its state is unchanged by a
/// refused call): a goal or measured apex must be finite within ±`MAX_GOAL_COORDINATE`
/// (`InvalidConfigError`), an observation 8 finite numbers of shape (8,) and a learnt
/// command inside the command domain of SPEC §3 (`InvalidActionError`).
#[pyclass(module = "throwlab._native", name = "Learner")]
pub struct PyLearner {
    // A Mutex only to make the class Sync; methods use `get_mut` (no locking) on the
    // exclusive borrow of `guard::exclusive`.
    learner: Mutex<Box<dyn Learner>>,
    action_box: ActionBox,
    learned: u32,
}

fn pair(v: [f64; 2]) -> (f64, f64) {
    (v[0], v[1])
}

/// The (lo, hi) ranges of alpha, beta and theta_s of an action box.
type BoxRanges = ((f64, f64), (f64, f64), (f64, f64));

/// `v` as a point (m): finite, |x| and |y| at most `MAX_GOAL_COORDINATE`; else
/// `InvalidConfigError` naming `what`.
fn point(py: Python<'_>, v: (f64, f64), what: &str) -> PyResult<[f64; 2]> {
    let limit = MAX_GOAL_COORDINATE;
    if [v.0, v.1].iter().all(|c| c.is_finite() && c.abs() <= limit) {
        return Ok([v.0, v.1]);
    }
    Err(unknown(
        py,
        format!(
            "{what} must be (x, y) in metres, finite and within ±{limit} m \
             (MAX_GOAL_COORDINATE), got ({}, {})",
            Readable(v.0),
            Readable(v.1)
        ),
    ))
}

/// The observation: `None` (zeros) or a float64 array of shape (8,) of finite numbers;
/// else `InvalidActionError` naming it.
fn observation_of(
    py: Python<'_>,
    observation: Option<PyReadonlyArrayDyn<'_, f64>>,
) -> PyResult<[f64; OBS_DIM]> {
    let Some(o) = observation else {
        return Ok([0.0; OBS_DIM]);
    };
    let bad = |why: String| raise(py, &INVALID_ACTION, format!("observation{why}"));
    if o.shape() != [OBS_DIM] {
        return Err(bad(format!(
            " must have shape ({OBS_DIM},) (an observation has {OBS_DIM} components), got {:?}",
            o.shape()
        )));
    }
    let mut out = [0.0; OBS_DIM];
    for (k, (d, s)) in out.iter_mut().zip(o.as_array().iter()).enumerate() {
        if !s.is_finite() {
            return Err(bad(format!(
                "[{k}] is not finite ({}); an observation holds {OBS_DIM} finite numbers",
                Readable(*s)
            )));
        }
        *d = *s;
    }
    Ok(out)
}

impl PyLearner {
    fn inner(&mut self) -> &mut Box<dyn Learner> {
        match self.learner.get_mut() {
            Ok(l) => l,
            Err(p) => p.into_inner(),
        }
    }

    fn propose_command(
        slf: &Bound<'_, Self>,
        method: &str,
        goal: (f64, f64),
        observation: Option<PyReadonlyArrayDyn<'_, f64>>,
        throw_index: Option<u32>,
    ) -> PyResult<ArmCommand> {
        let py = slf.py();
        let goal = point(py, goal, "goal")?;
        let observation = observation_of(py, observation)?;
        let mut this = exclusive(slf, method)?;
        let context = ThrowContext {
            throw_index: throw_index.unwrap_or(this.learned),
            goal,
            observation,
        };
        let learner = this.inner();
        Ok(py.detach(|| learner.propose(&context)))
    }
}

#[pymethods]
impl PyLearner {
    #[new]
    #[pyo3(signature = (name, config_toml=None, settings_json=None))]
    fn new(
        py: Python<'_>,
        name: &str,
        config_toml: Option<&str>,
        settings_json: Option<&str>,
    ) -> PyResult<Self> {
        let settings = settings_of(py, name, settings_json, None, false)?;
        let learner = build(py, name, settings.as_ref())?;
        let action_box = match config_toml {
            Some(t) => {
                parse_config(t)
                    .map_err(|e| crate::config_error(py, &e))?
                    .action_box
            }
            None => ActionBox::default(),
        };
        Ok(PyLearner {
            learner: Mutex::new(learner),
            action_box,
            learned: 0,
        })
    }

    /// The learner's registry name.
    #[getter]
    fn name(slf: &Bound<'_, Self>) -> PyResult<String> {
        Ok(exclusive(slf, "name")?.inner().name().to_owned())
    }

    /// Throws this learner spent before the episode (training throws).
    #[getter]
    fn training_throws(slf: &Bound<'_, Self>) -> PyResult<u64> {
        Ok(exclusive(slf, "training_throws")?.inner().training_throws())
    }

    /// Outcomes learned since the last reset (the default `throw_index`).
    #[getter]
    fn learned(slf: &Bound<'_, Self>) -> PyResult<u32> {
        Ok(shared(slf, "learned")?.learned)
    }

    /// The current trajectory parameter u = (alpha, beta, theta_s, t_t), if it has one.
    #[getter]
    fn trajectory_parameter(slf: &Bound<'_, Self>) -> PyResult<Option<(f64, f64, f64, f64)>> {
        Ok(exclusive(slf, "trajectory_parameter")?
            .inner()
            .trajectory_parameter()
            .map(|u| (u[0], u[1], u[2], u[3])))
    }

    /// Starts a new episode (forgets what was learned).
    fn reset(slf: &Bound<'_, Self>, seed: u64) -> PyResult<()> {
        let mut this = exclusive(slf, "reset")?;
        this.inner().reset(seed);
        this.learned = 0;
        Ok(())
    }

    /// The raw command (alpha, beta, theta_s) for the next throw, float64 of shape (3,).
    #[pyo3(signature = (goal, observation=None, throw_index=None))]
    fn propose<'py>(
        slf: &Bound<'py, Self>,
        goal: (f64, f64),
        observation: Option<PyReadonlyArrayDyn<'py, f64>>,
        throw_index: Option<u32>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let c = Self::propose_command(slf, "propose", goal, observation, throw_index)?;
        Ok(PyArray1::from_slice(
            slf.py(),
            &[c.alpha, c.beta, c.theta_s],
        ))
    }

    /// The next command as the environment's normalised action, clipped to [-1, 1]
    /// (float32 of shape (3,)).
    #[pyo3(signature = (goal, observation=None, throw_index=None))]
    fn propose_normalized<'py>(
        slf: &Bound<'py, Self>,
        goal: (f64, f64),
        observation: Option<PyReadonlyArrayDyn<'py, f64>>,
        throw_index: Option<u32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let c = Self::propose_command(slf, "propose_normalized", goal, observation, throw_index)?;
        let a = shared(slf, "propose_normalized")?
            .action_box
            .to_normalized(&c)
            .map(|x| x.clamp(-1.0, 1.0) as f32);
        Ok(PyArray1::from_slice(slf.py(), &a))
    }

    /// Learns from a throw: its goal, the command thrown and the measured apex (None when
    /// the throw gave no measurement). The error is goal - measured apex.
    #[pyo3(signature = (goal, command, measured_apex, throw_index=None))]
    fn learn(
        slf: &Bound<'_, Self>,
        goal: (f64, f64),
        command: (f64, f64, f64),
        measured_apex: Option<(f64, f64)>,
        throw_index: Option<u32>,
    ) -> PyResult<()> {
        let py = slf.py();
        let goal = point(py, goal, "goal")?;
        let measured_apex = measured_apex
            .map(|a| point(py, a, "measured_apex"))
            .transpose()?;
        let command = ArmCommand::new(command.0, command.1, command.2);
        command
            .validate()
            .map_err(|e| raise(py, &INVALID_ACTION, format!("command: {e}")))?;
        let mut this = exclusive(slf, "learn")?;
        let outcome = ThrowOutcome {
            throw_index: throw_index.unwrap_or(this.learned),
            goal,
            command,
            measured_apex,
            error: measured_apex.map(|a| [goal[0] - a[0], goal[1] - a[1]]),
        };
        let learner = this.inner();
        py.detach(|| learner.learn(&outcome));
        this.learned += 1;
        Ok(())
    }

    /// The action box `propose_normalized` maps with: ((lo, hi) of alpha, beta, theta_s).
    #[getter]
    fn action_box(slf: &Bound<'_, Self>) -> PyResult<BoxRanges> {
        let this = shared(slf, "action_box")?;
        let b = &this.action_box;
        Ok((pair(b.alpha), pair(b.beta), pair(b.theta_s)))
    }
}
