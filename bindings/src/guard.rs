//! One use at a time: every `#[pymethods]` method of a mutable native class (`ThrowEnv`,
//! `VecThrowEnv`, `Learner`) borrows its object through [`shared`] or [`exclusive`], so a
//! call while another thread is inside one (a batch step, a run or `bench_steps` releases the
//! GIL; a call that holds it can still run Python code, a finaliser say) raises
//! `throwlab.ConcurrentUseError` naming the method, never PyO3's bare "Already borrowed"
//! `RuntimeError`. No method takes `&self` or `&mut self` (PyO3 would borrow it
//! itself); `bindings/tests/test_concurrent_use.py` checks the sources for that.

use pyo3::prelude::*;
use pyo3::pyclass::boolean_struct::False;
use pyo3::{PyClass, PyRef, PyRefMut};

use crate::errors::{CONCURRENT_USE, raise};

fn busy<T: PyClass>(slf: &Bound<'_, T>, method: &str) -> PyErr {
    let class = slf
        .as_any()
        .get_type()
        .name()
        .map_or_else(|_| "object".to_owned(), |n| n.to_string());
    raise(
        slf.py(),
        &CONCURRENT_USE,
        format!(
            "{class}.{method}: this object is in use by another thread; one object must not \
             be used from two threads at once (give each thread its own, or serialise the \
             calls with a lock)"
        ),
    )
}

/// `slf` borrowed for reading by `method`, or `ConcurrentUseError` while another thread
/// holds it for writing.
pub(crate) fn shared<'py, T: PyClass>(
    slf: &Bound<'py, T>,
    method: &str,
) -> PyResult<PyRef<'py, T>> {
    slf.try_borrow().map_err(|_| busy(slf, method))
}

/// `slf` borrowed for writing by `method`, or `ConcurrentUseError` while another thread
/// holds it.
pub(crate) fn exclusive<'py, T: PyClass<Frozen = False>>(
    slf: &Bound<'py, T>,
    method: &str,
) -> PyResult<PyRefMut<'py, T>> {
    slf.try_borrow_mut().map_err(|_| busy(slf, method))
}

/// As [`exclusive`], and `ConcurrentUseError` too while `locked(&object)` says a use lock
/// held outside native calls is taken (`ThrowEnv`'s, which its Python methods hold).
pub(crate) fn exclusive_unlocked<'py, T: PyClass<Frozen = False>>(
    slf: &Bound<'py, T>,
    method: &str,
    locked: impl FnOnce(&T) -> bool,
) -> PyResult<PyRefMut<'py, T>> {
    let this = exclusive(slf, method)?;
    if locked(&this) {
        return Err(busy(slf, method));
    }
    Ok(this)
}
