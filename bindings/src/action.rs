//! Actions from Python objects, converted and checked here, in Rust (`_native.as_action`,
//! and what `ThrowEnv.step` and `command_of` read): a plain contiguous float32/float64
//! vector is read from its buffer; anything else is made an array by numpy's own
//! `asarray` and checked here: a masked element is refused naming it, a dtype that is not
//! float or int (bool, str, object, complex) is refused naming it, a shape other than the
//! one asked for is refused naming both. No Python code of throwlab is called. Range and
//! finiteness are the Rust env's checks ([`throwlab_env::ActionBox`]).

use numpy::ndarray::Dimension;
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use throwlab_env::ACTION_DIM;

use crate::invalid_action;

/// `numpy.ndarray`: only an array of exactly this type is read directly (a subclass, such as
/// a `MaskedArray`, may mean more than its buffer).
static NDARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
/// `numpy.ma.MaskedArray`, whose masked elements are refused.
static MASKED_ARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
/// `numpy.ma.getmaskarray`: a masked array's mask at its full shape.
static GET_MASK_ARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
/// `numpy.asarray`, which makes any other object an array (or says why not).
static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// `module.name`, looked up once per process.
fn numpy_item<'py>(
    py: Python<'py>,
    cell: &'static PyOnceLock<Py<PyAny>>,
    module: &str,
    name: &str,
) -> PyResult<&'py Bound<'py, PyAny>> {
    Ok(cell
        .get_or_try_init(py, || -> PyResult<Py<PyAny>> {
            Ok(py.import(module)?.getattr(name)?.unbind())
        })?
        .bind(py))
}

/// A shape as Python writes a tuple: `(3,)`, `(2, 3)`, `()`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// The three components of a plain float32/float64 vector of length 3 (`None` otherwise).
fn slice3<T: numpy::Element + Copy + Into<f64>>(
    action: &Bound<'_, PyAny>,
) -> Option<[f64; ACTION_DIM]> {
    let arr = action.cast::<numpy::PyArray1<T>>().ok()?;
    // Three elements copied at once while the GIL is held, with no Python code run between
    // the check and the copy: no Python code can resize, free or write the buffer
    // meanwhile, so the numpy crate's dynamic borrow (a registration in its process-wide
    // borrow table: 620 of the binding's ~6 k instructions per step, issue 28) is skipped.
    // The one writer it would have caught is Rust code of this crate that writes arrays
    // with the GIL released: a vector env's `step_into`/`info_into` on its own output
    // buffers. A view of those passed as this action from another thread during that call
    // (using one env's buffers from two threads at once, which the docs rule out) would
    // be read mid-write, as numpy's own copy of it would be; nothing else can.
    // SAFETY: `as_slice` checks contiguity; the slice lives only for the copy below.
    match unsafe { arr.as_slice() }.ok()? {
        &[a, b, c] => Some([a.into(), b.into(), c.into()]),
        _ => None,
    }
}

/// Refuses a masked array with a masked element, naming the first (in C order).
fn check_mask(py: Python<'_>, action: &Bound<'_, PyAny>) -> PyResult<()> {
    let mask = numpy_item(py, &GET_MASK_ARRAY, "numpy.ma", "getmaskarray")?.call1((action,))?;
    let mask = mask.cast_into::<PyArrayDyn<bool>>()?;
    let mask = mask.try_readonly()?;
    if let Some((index, _)) = mask.as_array().indexed_iter().find(|(_, m)| **m) {
        let index: Vec<String> = index.slice().iter().map(usize::to_string).collect();
        return Err(invalid_action(
            py,
            format!(
                "action[{}] is masked; give a value for every component",
                index.join(", ")
            ),
        ));
    }
    Ok(())
}

/// `action` as an array of a real dtype (float or int) and the given shape, or
/// InvalidActionError naming what is wrong.
fn checked_array<'py>(
    py: Python<'py>,
    action: &Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let array = if action
        .get_type()
        .is(numpy_item(py, &NDARRAY, "numpy", "ndarray")?)
    {
        action.clone()
    } else {
        if action.is_instance(numpy_item(py, &MASKED_ARRAY, "numpy.ma", "MaskedArray")?)? {
            check_mask(py, action)?;
        }
        numpy_item(py, &ASARRAY, "numpy", "asarray")?
            .call1((action,))
            .map_err(|e| {
                let why = e.value(py).str().map(|s| s.to_string()).unwrap_or_default();
                invalid_action(py, format!("action is not an array of numbers: {why}"))
            })?
    };
    let array = array.cast_into::<PyUntypedArray>()?;
    let dtype = array.dtype();
    if !matches!(dtype.kind(), b'f' | b'i' | b'u') {
        return Err(invalid_action(
            py,
            format!("action must be an array of real numbers (float or int), got dtype {dtype}"),
        ));
    }
    if array.shape() != shape {
        return Err(invalid_action(
            py,
            format!(
                "action must have shape {}, got {}",
                shape_text(shape),
                shape_text(array.shape())
            ),
        ));
    }
    Ok(array)
}

/// A number type of numpy's that converts to f64 as numpy's `astype(float64)` does.
trait AsF64: numpy::Element + Copy {
    fn as_f64(self) -> f64;
}

macro_rules! as_f64 {
    ($($t:ty),*) => {$(
        impl AsF64 for $t {
            fn as_f64(self) -> f64 {
                self as f64
            }
        }
    )*};
}
as_f64!(f64, f32, i8, i16, i32, i64, u8, u16, u32, u64);

/// Writes the elements of `array` in C order into `out` as f64, if its dtype is `T` in
/// native byte order (`false` otherwise, `out` untouched).
fn write_values<T: AsF64>(array: &Bound<'_, PyUntypedArray>, out: &mut [f64]) -> bool {
    let Ok(typed) = array.cast::<PyArrayDyn<T>>() else {
        return false;
    };
    let Ok(ro) = typed.try_readonly() else {
        return false;
    };
    // `as_slice` is memory order, C order only for a C-contiguous array.
    match ro.as_slice().ok().filter(|_| typed.is_c_contiguous()) {
        Some(s) => out.iter_mut().zip(s).for_each(|(o, x)| *o = x.as_f64()),
        None => out
            .iter_mut()
            .zip(ro.as_array().iter())
            .for_each(|(o, x)| *o = x.as_f64()),
    }
    true
}

/// Writes the elements of a checked (real-dtype) array into `out` (its length) as f64 in
/// C order: read in Rust for the native-endian float and int dtypes, through numpy's
/// `astype` for the rest (float16, byte-swapped, long double).
fn write_f64(py: Python<'_>, array: &Bound<'_, PyUntypedArray>, out: &mut [f64]) -> PyResult<()> {
    let read = write_values::<f64>(array, out)
        || write_values::<f32>(array, out)
        || write_values::<i64>(array, out)
        || write_values::<i32>(array, out)
        || write_values::<i16>(array, out)
        || write_values::<i8>(array, out)
        || write_values::<u64>(array, out)
        || write_values::<u32>(array, out)
        || write_values::<u16>(array, out)
        || write_values::<u8>(array, out);
    if read {
        return Ok(());
    }
    let converted = array
        .call_method1(pyo3::intern!(py, "astype"), (numpy::dtype::<f64>(py),))?
        .cast_into::<PyUntypedArray>()?;
    if write_values::<f64>(&converted, out) {
        Ok(())
    } else {
        Err(invalid_action(
            py,
            format!(
                "action of dtype {} does not convert to float64",
                array.dtype()
            ),
        ))
    }
}

/// A normalised action from any Python object (see the module doc).
pub(crate) fn read_action(
    py: Python<'_>,
    action: &Bound<'_, PyAny>,
) -> PyResult<[f64; ACTION_DIM]> {
    if action
        .get_type()
        .is(numpy_item(py, &NDARRAY, "numpy", "ndarray")?)
        && let Some(a) = slice3::<f32>(action).or_else(|| slice3::<f64>(action))
    {
        return Ok(a);
    }
    let array = checked_array(py, action, &[ACTION_DIM])?;
    let mut a = [0.0; ACTION_DIM];
    write_f64(py, &array, &mut a)?;
    Ok(a)
}

/// `action` as a C-contiguous float64 array of `shape`, or InvalidActionError naming what
/// is wrong (a masked element, a dtype that is not float or int, another shape); a
/// float64 C-contiguous ndarray of that shape is returned as it is. Range and finiteness
/// are checked where the action is used.
#[pyfunction]
pub(crate) fn as_action<'py>(
    py: Python<'py>,
    action: &Bound<'py, PyAny>,
    shape: Vec<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let array = checked_array(py, action, &shape)?;
    if let Ok(same) = array.cast::<PyArrayDyn<f64>>()
        && same.is_c_contiguous()
    {
        return Ok(array.into_any());
    }
    let out = PyArrayDyn::<f64>::zeros(py, shape.as_slice(), false);
    {
        let mut rw = out.try_readwrite()?;
        let slice = rw
            .as_slice_mut()
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        write_f64(py, &array, slice)?;
    }
    Ok(out.into_any())
}
