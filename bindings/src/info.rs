//! A step's `info`: the throw report as plain Python values, holding the keys the
//! environment was built to give (`ThrowEnv(info=...)`: `"full"`, the default, every key of
//! [`INFO_KEYS`]; `"minimal"`, [`INFO_MINIMAL`]; or a list of keys).
//!
//! Each step returns a fresh `dict` (the caller may keep it or write into it, as
//! stable-baselines3 does) made by copying a template of the selected keys built once per
//! environment: CPython copies a clean dict's key table in one go, so filling it in never
//! resizes, and the keys are interned strings whose hashes are cached. Only the values are
//! built per step, and only those of the selected keys. Measured on the 2-core machine
//! (bindings/bench/step_overhead.py and the breakdown in issue 28's note): the full
//! report's ~36 Python objects cost ~1.1 µs a step, the minimal one's ~0.1 µs.

use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use throwlab_env::{RewardMode, ThrowReport, ThrowStatus};

use crate::errors::{INVALID_CONFIG, raise};

/// Every key of a step's info, in the order the dict holds them (`_native.INFO_KEYS`).
pub(crate) const INFO_KEYS: [&str; 16] = [
    "status",
    "goal",
    "measured_apex",
    "error",
    "true_apex",
    "release",
    "friction",
    "object_center_radius",
    "wind",
    "max_tracking_error",
    "saturated_ticks",
    "outside_actuator_region",
    "camera_frames",
    "command",
    "error_m",
    "reward_m",
];
/// The keys of `info="minimal"` (`_native.INFO_MINIMAL`): what a learner that plays fair
/// and a log of its error need, three values that cost no allocation but two floats.
pub(crate) const INFO_MINIMAL: [&str; 3] = ["status", "error_m", "reward_m"];
/// The names of the key sets `ThrowEnv(info=...)` accepts (`_native.INFO_LEVELS`).
pub(crate) const INFO_LEVELS: [&str; 2] = ["full", "minimal"];

const RELEASE_KEYS: [&str; 6] = [
    "time",
    "angle",
    "angular_velocity",
    "angular_acceleration",
    "position",
    "velocity",
];

/// Which keys of [`INFO_KEYS`] an environment's info holds (bit i: key i), with the
/// template dict of those keys (values None) that each step's info is copied from.
pub(crate) struct InfoKeys {
    mask: u32,
    template: Py<PyDict>,
}

fn bit(key: &str) -> Option<u32> {
    INFO_KEYS.iter().position(|k| *k == key).map(|i| 1 << i)
}

fn mask_of(keys: &[&str]) -> u32 {
    keys.iter().filter_map(|k| bit(k)).fold(0, |m, b| m | b)
}

fn bad_info(py: Python<'_>, what: String) -> PyErr {
    raise(
        py,
        &INVALID_CONFIG,
        format!(
            "info: {what}; give \"full\" (every key), \"minimal\" ({}) or a list of keys of \
             throwlab.INFO_KEYS ({})",
            INFO_MINIMAL.join(", "),
            INFO_KEYS.join(", ")
        ),
    )
}

impl InfoKeys {
    /// Every key (`info="full"`).
    pub(crate) fn full(py: Python<'_>) -> PyResult<Self> {
        Self::from_mask(py, mask_of(&INFO_KEYS))
    }

    fn from_mask(py: Python<'_>, mask: u32) -> PyResult<Self> {
        let template = PyDict::new(py);
        for (i, k) in INFO_KEYS.iter().enumerate() {
            if mask & (1 << i) != 0 {
                template.set_item(PyString::intern(py, k), py.None())?;
            }
        }
        Ok(InfoKeys {
            mask,
            template: template.unbind(),
        })
    }

    /// The keys `spec` selects: `"full"`, `"minimal"`, or a list or tuple of distinct keys
    /// of [`INFO_KEYS`] (in any order; the dict holds them in `INFO_KEYS`'s). Anything else
    /// raises `InvalidConfigError` naming the bad value.
    pub(crate) fn parse(py: Python<'_>, spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(s) = spec.cast::<PyString>() {
            let s = s.to_cow()?;
            return match s.as_ref() {
                "full" => Self::full(py),
                "minimal" => Self::from_mask(py, mask_of(&INFO_MINIMAL)),
                other => Err(bad_info(py, format!("unknown key set {other:?}"))),
            };
        }
        let items: Vec<Bound<'_, PyAny>> = if let Ok(l) = spec.cast::<PyList>() {
            l.iter().collect()
        } else if let Ok(t) = spec.cast::<PyTuple>() {
            t.iter().collect()
        } else {
            let type_name = spec.get_type().name()?;
            return Err(bad_info(
                py,
                format!(
                    "expected a string or a list of keys, got {type_name} {}",
                    spec.repr()?
                ),
            ));
        };
        let mut mask = 0;
        for item in items {
            let Ok(key) = item.cast::<PyString>() else {
                return Err(bad_info(
                    py,
                    format!("key {} is not a string", item.repr()?),
                ));
            };
            let key = key.to_cow()?;
            let Some(b) = bit(&key) else {
                return Err(bad_info(py, format!("unknown key {key:?}")));
            };
            if mask & b != 0 {
                return Err(bad_info(py, format!("key {key:?} is given twice")));
            }
            mask |= b;
        }
        Self::from_mask(py, mask)
    }

    /// The selected keys, in [`INFO_KEYS`]'s order.
    pub(crate) fn keys(&self) -> Vec<&'static str> {
        INFO_KEYS
            .iter()
            .enumerate()
            .filter(|(i, _)| self.mask & (1 << i) != 0)
            .map(|(_, k)| *k)
            .collect()
    }

    /// An independent handle on the same selection (the template is never written).
    pub(crate) fn clone_ref(&self, py: Python<'_>) -> Self {
        InfoKeys {
            mask: self.mask,
            template: self.template.clone_ref(py),
        }
    }

    fn has(&self, key: usize) -> bool {
        self.mask & (1 << key) != 0
    }

    /// The info of the throw `r`: a fresh dict of the selected keys.
    pub(crate) fn dict<'py>(
        &self,
        py: Python<'py>,
        r: &ThrowReport,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = self.template.bind(py).copy()?;
        fill(py, &d, r, |k| self.has(k))?;
        Ok(d)
    }
}

fn pair(v: [f64; 2]) -> (f64, f64) {
    (v[0], v[1])
}

/// The status's name as a Python string, interned for the known statuses.
fn status_str<'py>(py: Python<'py>, status: ThrowStatus) -> Bound<'py, PyString> {
    let s = match status {
        ThrowStatus::Measured => intern!(py, "measured"),
        ThrowStatus::Slipped => intern!(py, "slipped"),
        ThrowStatus::NoRelease => intern!(py, "no-release"),
        ThrowStatus::JointLimit => intern!(py, "joint-limit"),
        ThrowStatus::OutOfView => intern!(py, "out-of-view"),
        ThrowStatus::NumericalFault => intern!(py, "numerical-fault"),
        ThrowStatus::BadFit => intern!(py, "bad-fit"),
        // `ThrowStatus` is non-exhaustive.
        other => return PyString::new(py, other.name()),
    };
    s.clone()
}

static RELEASE_TEMPLATE: pyo3::sync::PyOnceLock<Py<PyDict>> = pyo3::sync::PyOnceLock::new();

/// The release's sub-dict: empty (not None) without a release, so that the info's types do
/// not change from throw to throw (Gymnasium's SyncVectorEnv merges infos by type).
fn release_dict<'py>(py: Python<'py>, r: &ThrowReport) -> PyResult<Bound<'py, PyDict>> {
    let Some(rel) = r.release else {
        return Ok(PyDict::new(py));
    };
    let t = RELEASE_TEMPLATE.get_or_try_init(py, || -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        for k in RELEASE_KEYS {
            d.set_item(PyString::intern(py, k), py.None())?;
        }
        Ok(d.unbind())
    })?;
    let rd = t.bind(py).copy()?;
    rd.set_item(intern!(py, "time"), rel.time)?;
    rd.set_item(intern!(py, "angle"), rel.angle)?;
    rd.set_item(intern!(py, "angular_velocity"), rel.angular_velocity)?;
    rd.set_item(
        intern!(py, "angular_acceleration"),
        rel.angular_acceleration,
    )?;
    rd.set_item(intern!(py, "position"), pair(rel.position))?;
    rd.set_item(intern!(py, "velocity"), pair(rel.velocity))?;
    Ok(rd)
}

/// Writes the values of the keys `has` selects (by index into [`INFO_KEYS`]).
fn fill(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    r: &ThrowReport,
    has: impl Fn(usize) -> bool,
) -> PyResult<()> {
    if has(0) {
        d.set_item(intern!(py, "status"), status_str(py, r.status))?;
    }
    if has(1) {
        d.set_item(intern!(py, "goal"), pair(r.goal))?;
    }
    if has(2) {
        d.set_item(intern!(py, "measured_apex"), r.measured_apex.map(pair))?;
    }
    if has(3) {
        d.set_item(intern!(py, "error"), r.error.map(pair))?;
    }
    if has(4) {
        d.set_item(intern!(py, "true_apex"), r.true_apex.map(pair))?;
    }
    if has(5) {
        d.set_item(intern!(py, "release"), release_dict(py, r)?)?;
    }
    if has(6) {
        d.set_item(intern!(py, "friction"), r.friction_coefficient)?;
    }
    if has(7) {
        d.set_item(intern!(py, "object_center_radius"), r.object_center_radius)?;
    }
    if has(8) {
        d.set_item(intern!(py, "wind"), r.wind)?;
    }
    if has(9) {
        d.set_item(intern!(py, "max_tracking_error"), r.max_tracking_error)?;
    }
    if has(10) {
        d.set_item(intern!(py, "saturated_ticks"), r.saturated_ticks)?;
    }
    if has(11) {
        d.set_item(
            intern!(py, "outside_actuator_region"),
            r.outside_actuator_region,
        )?;
    }
    if has(12) {
        d.set_item(intern!(py, "camera_frames"), r.camera_frames)?;
    }
    if has(13) {
        let c = &r.command;
        d.set_item(intern!(py, "command"), (c.alpha, c.beta, c.theta_s))?;
    }
    // Metres whatever the reward's form: ‖e‖ (None without measurement) and the metre
    // reward −‖e‖ (NO_MEASUREMENT_REWARD without measurement).
    let norm = r.error_norm();
    if has(14) {
        d.set_item(intern!(py, "error_m"), norm)?;
    }
    if has(15) {
        d.set_item(
            intern!(py, "reward_m"),
            RewardMode::Metres.reward(norm, 0.0),
        )?;
    }
    Ok(())
}

/// The full report (every key), as `VecThrowEnv.report` gives it.
pub(crate) fn report_dict<'py>(py: Python<'py>, r: &ThrowReport) -> PyResult<Bound<'py, PyDict>> {
    static FULL: pyo3::sync::PyOnceLock<InfoKeys> = pyo3::sync::PyOnceLock::new();
    FULL.get_or_try_init(py, || InfoKeys::full(py))?.dict(py, r)
}
