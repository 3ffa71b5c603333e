//! The exceptions of `throwlab._native`: `ThrowlabError(Exception)` and subclasses that
//! are also `ValueError` / `RuntimeError` (multiple bases, so they are made with `type(...)`
//! at import), and the conversions of the Rust errors into them.

use pyo3::exceptions::{PyException, PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use throwlab_env::{ActionError, ConfigError, EnvError};

pub(crate) static THROWLAB_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
pub(crate) static INVALID_ACTION: PyOnceLock<Py<PyType>> = PyOnceLock::new();
pub(crate) static INVALID_CONFIG: PyOnceLock<Py<PyType>> = PyOnceLock::new();
pub(crate) static RESET_NEEDED: PyOnceLock<Py<PyType>> = PyOnceLock::new();
pub(crate) static CONCURRENT_USE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
pub(crate) static LEARNER_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn make_exception<'py>(
    py: Python<'py>,
    name: &str,
    bases: Vec<Bound<'py, PyType>>,
    doc: &str,
) -> PyResult<Bound<'py, PyType>> {
    let ns = PyDict::new(py);
    ns.set_item("__module__", "throwlab._native")?;
    ns.set_item("__doc__", doc)?;
    let bases = PyTuple::new(py, bases)?;
    let ty = py
        .import("builtins")?
        .getattr("type")?
        .call1((name, bases, ns))?;
    Ok(ty.cast_into::<PyType>()?)
}

pub(crate) fn raise(py: Python<'_>, cell: &PyOnceLock<Py<PyType>>, message: String) -> PyErr {
    match cell.get(py) {
        Some(ty) => PyErr::from_type(ty.bind(py).clone(), message),
        None => PyRuntimeError::new_err(message),
    }
}

pub(crate) fn config_error(py: Python<'_>, e: &ConfigError) -> PyErr {
    raise(py, &INVALID_CONFIG, e.to_string())
}

pub(crate) fn action_error(py: Python<'_>, e: &ActionError) -> PyErr {
    raise(py, &INVALID_ACTION, e.to_string())
}

pub(crate) fn env_error(py: Python<'_>, e: &EnvError) -> PyErr {
    match e {
        EnvError::Config(c) => config_error(py, c),
        EnvError::Action(a) => action_error(py, a),
        EnvError::NeedsReset => raise(py, &RESET_NEEDED, e.to_string()),
        EnvError::IndexOutOfRange { .. } => PyIndexError::new_err(e.to_string()),
        other => raise(py, &THROWLAB_ERROR, other.to_string()),
    }
}

pub(crate) fn invalid_action(py: Python<'_>, message: String) -> PyErr {
    raise(py, &INVALID_ACTION, message)
}

/// Creates the exception classes and adds them to the module `m`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let base = make_exception(
        py,
        "ThrowlabError",
        vec![py.get_type::<PyException>()],
        "Base class of every error that throwlab raises.",
    )?;
    let invalid_action = make_exception(
        py,
        "InvalidActionError",
        vec![base.clone(), py.get_type::<PyValueError>()],
        "An action the environment rejects (wrong shape or dtype, non-finite, out of range). \
         The environment is unchanged.",
    )?;
    let invalid_config = make_exception(
        py,
        "InvalidConfigError",
        vec![base.clone(), py.get_type::<PyValueError>()],
        "A configuration that cannot be simulated; the message names the field.",
    )?;
    let reset_needed = make_exception(
        py,
        "ResetNeededError",
        vec![base.clone(), py.get_type::<PyRuntimeError>()],
        "step() was called before reset() or after the episode ended.",
    )?;
    let concurrent_use = make_exception(
        py,
        "ConcurrentUseError",
        vec![base.clone(), py.get_type::<PyRuntimeError>()],
        "An environment was used from two threads at once: one env must not be stepped \
         (reset, rendered) from two threads at the same time; give each thread its own env \
         or serialise the calls with a lock.",
    )?;
    let learner_error = make_exception(
        py,
        "LearnerError",
        vec![base.clone()],
        "A Python learner run by the Rust runner (throwlab.run_scenario with an object) \
         failed: one of its methods raised (that exception is this one's __cause__) or it \
         gave a value the protocol does not take. The message names the learner, the throw \
         and the seed; no episode is returned.",
    )?;
    m.add("ThrowlabError", &base)?;
    m.add("LearnerError", &learner_error)?;
    m.add("ConcurrentUseError", &concurrent_use)?;
    m.add("InvalidActionError", &invalid_action)?;
    m.add("InvalidConfigError", &invalid_config)?;
    m.add("ResetNeededError", &reset_needed)?;
    let _ = THROWLAB_ERROR.set(py, base.unbind());
    let _ = INVALID_ACTION.set(py, invalid_action.unbind());
    let _ = INVALID_CONFIG.set(py, invalid_config.unbind());
    let _ = RESET_NEEDED.set(py, reset_needed.unbind());
    let _ = CONCURRENT_USE.set(py, concurrent_use.unbind());
    let _ = LEARNER_ERROR.set(py, learner_error.unbind());
    Ok(())
}
