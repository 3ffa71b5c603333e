//! The native vector environment (`throwlab._native.VecEnv`): N environments stepped in
//! parallel by rayon with the GIL released, into buffers shared with NumPy.

use super::*;
use pyo3::exceptions::{PyIndexError, PyValueError};
use throwlab_env::ActionError;

/// N throwing environments stepped in parallel (the Rust `VecThrowEnv`). Use
/// `throwlab.ThrowVectorEnv` or `throwlab.sb3.ThrowVecEnv` instead.
#[pyclass(module = "throwlab._native", name = "VecThrowEnv")]
#[derive(Clone)]
pub(crate) struct PyVecThrowEnv {
    vec: VecThrowEnv,
    actions: Vec<f64>,
    autoreset: bool,
}

fn slice_mut<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    arr: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    name: &str,
    len: usize,
) -> PyResult<&'a mut [T]> {
    let s = arr
        .as_slice_mut()
        .map_err(|_| PyValueError::new_err(format!("`{name}` must be a C-contiguous array")))?;
    if s.len() != len {
        return Err(PyValueError::new_err(format!(
            "`{name}` must hold {len} values, got {}",
            s.len()
        )));
    }
    Ok(s)
}

#[pymethods]
impl PyVecThrowEnv {
    #[new]
    fn new(py: Python<'_>, config_toml: &str, num_envs: i64, autoreset: bool) -> PyResult<Self> {
        let num_envs = match usize::try_from(num_envs) {
            Ok(n @ 1..=MAX_NUM_ENVS) => n,
            _ => {
                return Err(raise(
                    py,
                    &INVALID_CONFIG,
                    format!(
                        "num_envs must be in 1..={MAX_NUM_ENVS} (MAX_NUM_ENVS), got {num_envs}"
                    ),
                ));
            }
        };
        let config = parse_config(config_toml).map_err(|e| config_error(py, &e))?;
        let vec =
            VecThrowEnv::new(config, num_envs, autoreset).map_err(|e| config_error(py, &e))?;
        Ok(PyVecThrowEnv {
            vec,
            actions: vec![0.0; num_envs * ACTION_DIM],
            autoreset,
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(shared(slf, "num_envs")?.vec.num_envs())
    }

    /// Whether finished environments reset on their next step (Gymnasium's NEXT_STEP).
    #[getter]
    fn autoreset(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf, "autoreset")?.autoreset)
    }

    /// Resets environment `index` with `seed` as given (`None` continues its RNG stream).
    #[pyo3(signature = (index, seed=None))]
    fn reset_one(slf: &Bound<'_, Self>, index: usize, seed: Option<u64>) -> PyResult<()> {
        exclusive(slf, "reset_one")?
            .vec
            .reset_one(index, seed)
            .map_err(|e| env_error(slf.py(), &e))
    }

    /// Writes the current observations into `out` (float32, shape (N, 8), C-contiguous).
    fn observations_into(
        slf: &Bound<'_, Self>,
        mut out: PyReadwriteArray2<'_, f32>,
    ) -> PyResult<()> {
        let this = shared(slf, "observations_into")?;
        let n = this.vec.num_envs();
        let o = slice_mut(&mut out, "out", n * OBS_DIM)?;
        for (d, s) in o.iter_mut().zip(this.vec.observations()) {
            *d = *s as f32;
        }
        Ok(())
    }

    /// Steps all environments with normalised actions (float64, shape (N, 3)) and writes
    /// observations, rewards and flags into the given arrays. The GIL is released during
    /// the batch. On an error nothing is stepped and nothing is written.
    fn step_into(
        slf: &Bound<'_, Self>,
        actions: PyReadonlyArray2<'_, f64>,
        mut observations: PyReadwriteArray2<'_, f32>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let py = slf.py();
        let mut this = exclusive(slf, "step_into")?;
        let this = &mut *this;
        let n = this.vec.num_envs();
        let shape = actions.shape();
        if shape != [n, ACTION_DIM] {
            return Err(invalid_action(
                py,
                format!("actions must have shape ({n}, {ACTION_DIM}), got {shape:?}"),
            ));
        }
        for (d, s) in this.actions.iter_mut().zip(actions.as_array().iter()) {
            *d = *s;
        }
        let obs = slice_mut(&mut observations, "observations", n * OBS_DIM)?;
        let rew = slice_mut(&mut rewards, "rewards", n)?;
        let term = slice_mut(&mut terminated, "terminated", n)?;
        let trunc = slice_mut(&mut truncated, "truncated", n)?;
        let vec = &mut this.vec;
        let acts = &this.actions;
        py.detach(move || -> Result<(), EnvError> {
            vec.step_normalized(acts)?;
            for (d, s) in obs.iter_mut().zip(vec.observations()) {
                *d = *s as f32;
            }
            rew.copy_from_slice(vec.rewards());
            term.copy_from_slice(vec.terminated());
            trunc.copy_from_slice(vec.truncated());
            Ok(())
        })
        .map_err(|e| match (&e, first_bad_row(&this.vec, &this.actions)) {
            (EnvError::Action(_), Some((k, row_error))) => invalid_action(
                py,
                format!("actions[{k}] (the action of environment {k}): {row_error}"),
            ),
            _ => env_error(py, &e),
        })
    }

    /// Writes per-environment facts of the last step: whether it threw (false for an
    /// autoreset step), whether the apex was measured, ‖e‖ (NaN when not measured), the
    /// saturated ticks and whether the command left the actuator region.
    fn info_into(
        slf: &Bound<'_, Self>,
        mut thrown: PyReadwriteArray1<'_, bool>,
        mut measured: PyReadwriteArray1<'_, bool>,
        mut error_norm: PyReadwriteArray1<'_, f64>,
        mut saturated_ticks: PyReadwriteArray1<'_, i64>,
        mut outside_actuator_region: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let this = shared(slf, "info_into")?;
        let n = this.vec.num_envs();
        let th = slice_mut(&mut thrown, "thrown", n)?;
        let me = slice_mut(&mut measured, "measured", n)?;
        let en = slice_mut(&mut error_norm, "error_norm", n)?;
        let sa = slice_mut(&mut saturated_ticks, "saturated_ticks", n)?;
        let ou = slice_mut(&mut outside_actuator_region, "outside_actuator_region", n)?;
        for (i, r) in this.vec.reports().iter().enumerate() {
            th[i] = r.is_some();
            let norm = r.and_then(|r| r.error_norm());
            me[i] = norm.is_some();
            en[i] = norm.unwrap_or(f64::NAN);
            sa[i] = r.map_or(0, |r| i64::from(r.saturated_ticks));
            ou[i] = r.is_some_and(|r| r.outside_actuator_region);
        }
        Ok(())
    }

    /// The full report of environment `index`'s last throw (None after an autoreset step or
    /// a reset).
    fn report<'py>(slf: &Bound<'py, Self>, index: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        let py = slf.py();
        let this = shared(slf, "report")?;
        let n = this.vec.num_envs();
        let r = this.vec.reports().get(index).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "environment index {index} is out of range for {n} environments"
            ))
        })?;
        r.as_ref().map(|r| report_dict(py, r)).transpose()
    }

    /// Environment `index`'s last throw as an RGB frame (needs record_trace).
    #[pyo3(signature = (index, width=600, height=400))]
    fn render_rgb<'py>(
        slf: &Bound<'py, Self>,
        index: usize,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let py = slf.py();
        let this = shared(slf, "render_rgb")?;
        let env = this.vec.env(index).map_err(|e| env_error(py, &e))?;
        frame(py, env, width, height)
    }

    /// An independent copy of every environment.
    fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Self> {
        Ok(shared(slf, "__copy__")?.clone())
    }

    /// An independent copy (as `__copy__`).
    fn __deepcopy__(slf: &Bound<'_, Self>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(shared(slf, "__deepcopy__")?.clone())
    }

    /// Pickling is refused with a TypeError.
    fn __reduce__(_slf: &Bound<'_, Self>) -> PyResult<()> {
        Err(not_picklable("throwlab._native.VecThrowEnv"))
    }
}

/// The first environment whose action (row of `actions`) its action box refuses, with
/// the box's error: what a refused batch step names.
fn first_bad_row(vec: &VecThrowEnv, actions: &[f64]) -> Option<(usize, ActionError)> {
    (0..vec.num_envs()).find_map(|k| {
        let a = actions.get(k * ACTION_DIM..(k + 1) * ACTION_DIM)?;
        let env = vec.env(k).ok()?;
        env.config()
            .action_box
            .to_command([a[0], a[1], a[2]])
            .err()
            .map(|e| (k, e))
    })
}

impl PyVecThrowEnv {
    /// The Rust vector env (for the goal-conditioned form, `goal.rs`).
    pub(crate) fn inner(&self) -> &VecThrowEnv {
        &self.vec
    }
}
