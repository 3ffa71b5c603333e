//! What the goal-conditioned form (`throwlab.ThrowGoalVectorEnv`, `throwlab.sb3.ThrowGoalVecEnv`,
//! SPEC §7) reads from a native vector env that its batch buffers do not hold: the goals
//! in metres as f64 (the observation holds them as f32) and the measured apexes.

use super::*;
use pyo3::exceptions::{PyIndexError, PyValueError};

/// Writes, per environment, the goal of its next throw (m), the goal of its last throw
/// (m; NaN when it did not throw in the last step, e.g. after a reset or an autoreset
/// step) and the last throw's measured apex (m; NaN when the throw was not measured:
/// exactly when the report has no error e). Every array is float64, shape (N, 2),
/// C-contiguous.
#[pyfunction]
pub(crate) fn vec_goals_into(
    env: &Bound<'_, PyVecThrowEnv>,
    mut goals: PyReadwriteArray2<'_, f64>,
    mut last_goals: PyReadwriteArray2<'_, f64>,
    mut measured_apexes: PyReadwriteArray2<'_, f64>,
) -> PyResult<()> {
    let env = shared(env, "vec_goals_into")?;
    let vec = env.inner();
    let n = vec.num_envs();
    let check = |arr: &PyReadwriteArray2<'_, f64>, name: &str| -> PyResult<()> {
        if arr.shape() != [n, 2] || !arr.is_c_contiguous() {
            return Err(PyValueError::new_err(format!(
                "`{name}` must be a C-contiguous float64 array of shape ({n}, 2), got {:?}",
                arr.shape()
            )));
        }
        Ok(())
    };
    check(&goals, "goals")?;
    check(&last_goals, "last_goals")?;
    check(&measured_apexes, "measured_apexes")?;
    let g = goals.as_slice_mut().expect("checked contiguous");
    let lg = last_goals.as_slice_mut().expect("checked contiguous");
    let ma = measured_apexes.as_slice_mut().expect("checked contiguous");
    for (i, r) in vec.reports().iter().enumerate() {
        let goal = vec
            .env(i)
            .map_err(|e| PyIndexError::new_err(e.to_string()))?
            .goal();
        g[2 * i..2 * i + 2].copy_from_slice(&goal);
        let last = r.as_ref().map_or([f64::NAN; 2], |r| r.goal);
        lg[2 * i..2 * i + 2].copy_from_slice(&last);
        let apex = r
            .as_ref()
            .filter(|r| r.error.is_some())
            .and_then(|r| r.measured_apex)
            .unwrap_or([f64::NAN; 2]);
        ma[2 * i..2 * i + 2].copy_from_slice(&apex);
    }
    Ok(())
}
