//! numpy conversion and validation helpers shared by every binding.
//!
//! **Inputs.** Every vector or matrix argument accepts what `numpy.asarray(x, dtype=float)`
//! accepts for real numbers: float64 arrays (read in place, whatever their strides), arrays of
//! other real dtypes (bool, integers, float32, …: converted), lists, tuples and other
//! sequences of numbers. Strings, `None`, objects, complex numbers and arrays of such dtypes are
//! rejected with an [`OscError`](crate::errors::OscError) naming the argument, as are arrays of
//! the wrong shape. The values are copied into a caller-provided buffer (for the model methods,
//! a scratch buffer allocated once per model), so no allocation happens for float64 input and
//! the buffer never aliases an `out=` array or a numpy array that another thread mutates.
//! NaN/inf are not checked here: the Rust core reports them with the index of the value.
//!
//! **Outputs.** Results are new C-ordered float64 numpy arrays (one allocation, filled once), or
//! are written into a caller-supplied `out=` array (float64, C-contiguous, writeable, of the
//! result's shape), which is then returned: no allocation at all. A result holding inf or NaN
//! (an overflow from huge but finite inputs, e.g. q̇ = 1e300) raises an `OscError` instead of
//! being returned.

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use numpy::npyffi::{_PyArray_GET_ITEM_DATA, NPY_ARRAY_ALIGNED, NPY_ARRAY_C_CONTIGUOUS};
use numpy::npyffi::{NPY_ARRAY_WRITEABLE, NPY_TYPES};
use numpy::{
    IxDyn, PyArray, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyString};

use crate::errors::osc_error;

/// `numpy.asarray`, looked up once.
fn numpy_asarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    ASARRAY
        .get_or_try_init(py, || {
            Ok::<_, PyErr>(py.import("numpy")?.getattr("asarray")?.unbind())
        })
        .map(|f| f.bind(py))
}

/// A short description of a Python object for error messages: its type, and its value when
/// that is short (e.g. `None`, `'abc'`).
fn describe(obj: &Bound<'_, PyAny>) -> String {
    let type_name = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into());
    if obj.is_none() {
        return "None".into();
    }
    match obj.repr() {
        Ok(r) => {
            let r = r.to_string();
            if r.len() <= 40 {
                format!("{type_name} {r}")
            } else {
                type_name
            }
        }
        Err(_) => type_name,
    }
}

/// True for a float64 array in native byte order.
#[inline]
fn is_native_f64(array: &Bound<'_, PyUntypedArray>) -> bool {
    let dtype = array.dtype();
    dtype.num() == NPY_TYPES::NPY_DOUBLE as i32 && dtype.is_native_byteorder().unwrap_or(true)
}

/// `obj` as a float64 numpy array in native byte order: `obj` itself when it already is one,
/// otherwise `numpy.asarray(obj)` cast to float64, provided its dtype is real (bool, integer or
/// floating point).
pub(crate) fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(array) = obj.cast::<PyUntypedArray>()
        && is_native_f64(array)
    {
        return Ok(array.clone());
    }
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() || obj.is_none() {
        return Err(osc_error(format!(
            "`{name}` must be an array of real numbers, got {}",
            describe(obj)
        )));
    }
    let py = obj.py();
    let array = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => numpy_asarray(py)?
            .call1((obj,))
            .map_err(|e| {
                osc_error(format!(
                    "`{name}` cannot be converted to an array of real numbers ({}): {e}",
                    describe(obj)
                ))
            })?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| osc_error(format!("`{name}`: numpy.asarray did not return an array")))?,
    };
    let kind = array.dtype().kind();
    if !matches!(kind, b'b' | b'i' | b'u' | b'f') {
        let dtype = array
            .dtype()
            .str()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        return Err(osc_error(format!(
            "`{name}` must hold real numbers (bool, int or float), got an array of dtype {dtype} \
             from {}",
            describe(obj)
        )));
    }
    let converted = array
        .call_method1("astype", (numpy::dtype::<f64>(py),))
        .map_err(|e| osc_error(format!("`{name}` cannot be converted to float64: {e}")))?;
    converted
        .cast_into::<PyUntypedArray>()
        .map_err(|_| osc_error(format!("`{name}`: astype did not return an array")))
}

/// Shape of `array` as a string such as `(3, 4)`.
fn shape_string(shape: &[usize]) -> String {
    match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Copies the float64 array `array`, which must have exactly the shape `shape` (1-D or 2-D),
/// into `out` in C (row-major) order.
fn copy_f64(
    array: &Bound<'_, PyUntypedArray>,
    name: &str,
    shape: &[usize],
    out: &mut [f64],
) -> PyResult<()> {
    let actual = array.shape();
    if actual != shape {
        return Err(osc_error(format!(
            "`{name}` must have shape {}, got an array of shape {}",
            shape_string(shape),
            shape_string(actual)
        )));
    }
    debug_assert_eq!(out.len(), shape.iter().product::<usize>());
    // SAFETY: `array` is a float64 array of shape `shape` (checked above); every offset read is
    // index · stride inside its extent. We hold the GIL for the whole copy, so no Python code
    // can resize or free the buffer meanwhile. Unaligned data are read with read_unaligned.
    unsafe {
        let fields = _PyArray_GET_ITEM_DATA(array.as_array_ptr());
        let base = (*fields).data as *const u8;
        let strides = array.strides();
        let flags = (*fields).flags;
        let aligned = flags & NPY_ARRAY_ALIGNED != 0;
        if aligned && flags & NPY_ARRAY_C_CONTIGUOUS != 0 {
            std::ptr::copy_nonoverlapping(base as *const f64, out.as_mut_ptr(), out.len());
            return Ok(());
        }
        let read = |offset: isize| -> f64 {
            let p = base.offset(offset) as *const f64;
            if aligned { *p } else { p.read_unaligned() }
        };
        match shape.len() {
            1 => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = read(i as isize * strides[0]);
                }
            }
            2 => {
                let cols = shape[1];
                for r in 0..shape[0] {
                    for c in 0..cols {
                        out[r * cols + c] = read(r as isize * strides[0] + c as isize * strides[1]);
                    }
                }
            }
            _ => unreachable!("only 1-D and 2-D inputs are read"),
        }
    }
    Ok(())
}

/// Reads a 1-D real array-like of exactly `out.len()` entries into `out`.
#[inline]
pub(crate) fn read_vector(obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
    let array = float_array(obj, name)?;
    copy_f64(&array, name, &[out.len()], out)
}

/// Reads a 1-D real array-like of any length (`expected`, if given) into a new vector.
pub(crate) fn vector(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expected: Option<usize>,
) -> PyResult<Vec<f64>> {
    let array = float_array(obj, name)?;
    let len = match (array.ndim(), expected) {
        (1, None) => array.shape()[0],
        (_, Some(n)) => n,
        (_, None) => {
            return Err(osc_error(format!(
                "`{name}` must be 1-D, got an array of shape {}",
                shape_string(array.shape())
            )));
        }
    };
    let mut out = vec![0.0; len];
    copy_f64(&array, name, &[len], &mut out)?;
    Ok(out)
}

/// Reads a real array-like of shape (`rows`, `cols`) into a new matrix.
pub(crate) fn matrix(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: usize,
    cols: usize,
) -> PyResult<DMatrix<f64>> {
    let array = float_array(obj, name)?;
    let mut row_major = vec![0.0; rows * cols];
    copy_f64(&array, name, &[rows, cols], &mut row_major)?;
    Ok(DMatrix::from_row_slice(rows, cols, &row_major))
}

/// Reads a real array-like of shape (`rows`, any) or (any, `cols`) — whichever of `rows`,
/// `cols` is `None` is free — into a new matrix.
pub(crate) fn matrix_any(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: Option<usize>,
    cols: Option<usize>,
) -> PyResult<DMatrix<f64>> {
    let array = float_array(obj, name)?;
    if array.ndim() != 2 {
        return Err(osc_error(format!(
            "`{name}` must be 2-D, got an array of shape {}",
            shape_string(array.shape())
        )));
    }
    let (r, c) = (
        rows.unwrap_or(array.shape()[0]),
        cols.unwrap_or(array.shape()[1]),
    );
    let mut row_major = vec![0.0; r * c];
    copy_f64(&array, name, &[r, c], &mut row_major)?;
    Ok(DMatrix::from_row_slice(r, c, &row_major))
}

/// Reads a 3-vector.
pub(crate) fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let mut v = [0.0; 3];
    read_vector(obj, name, &mut v)?;
    Ok(Vector3::from(v))
}

/// Reads a 6-vector.
pub(crate) fn vector6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector6<f64>> {
    let mut v = [0.0; 6];
    read_vector(obj, name, &mut v)?;
    Ok(Vector6::from_column_slice(&v))
}

/// Reads a 3 × 3 matrix.
pub(crate) fn matrix3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    let array = float_array(obj, name)?;
    let mut row_major = [0.0; 9];
    copy_f64(&array, name, &[3, 3], &mut row_major)?;
    Ok(Matrix3::from_row_slice(&row_major))
}

/// Reads a vector of finite values (the bindings check this themselves where the core does
/// not, e.g. for constructor parameters).
pub(crate) fn check_finite(name: &str, values: &[f64]) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(osc_error(format!(
            "`{name}` holds a non-finite value at index {i}"
        ))),
        None => Ok(()),
    }
}

/// The error for a result holding inf or NaN (an overflow from huge inputs).
pub(crate) fn non_finite_result(name: &str) -> PyErr {
    osc_error(format!(
        "the result of `{name}` is not finite (overflow: the inputs are too large)"
    ))
}

/// Raises when a result holds inf or NaN.
#[inline]
fn check_result(name: &str, values: impl IntoIterator<Item = f64>) -> PyResult<()> {
    if values.into_iter().all(f64::is_finite) {
        Ok(())
    } else {
        Err(non_finite_result(name))
    }
}

/// Fills the float64, C-contiguous, aligned, writeable array `out` of shape `shape` with
/// `fill` (row-major order), then checks that every entry is finite.
fn write_out(
    out: &Bound<'_, PyAny>,
    name: &str,
    shape: &[usize],
    fill: impl FnOnce(&mut [f64]),
) -> PyResult<()> {
    let array = out.cast::<PyUntypedArray>().map_err(|_| {
        osc_error(format!(
            "`out` must be a numpy array of shape {}, got {}",
            shape_string(shape),
            describe(out)
        ))
    })?;
    if !is_native_f64(array) {
        return Err(osc_error("`out` must have dtype float64"));
    }
    if array.shape() != shape {
        return Err(osc_error(format!(
            "`out` must have shape {}, got {}",
            shape_string(shape),
            shape_string(array.shape())
        )));
    }
    // SAFETY: dtype, shape and flags are checked; the slice lives only inside this function,
    // while the GIL is held, and every input was copied out of numpy before (so no other
    // reference to this buffer is in use).
    let slice = unsafe {
        let fields = _PyArray_GET_ITEM_DATA(array.as_array_ptr());
        let flags = (*fields).flags;
        let needed = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED | NPY_ARRAY_WRITEABLE;
        if flags & needed != needed {
            return Err(osc_error(
                "`out` must be C-contiguous, aligned and writeable",
            ));
        }
        let len = shape.iter().product();
        std::slice::from_raw_parts_mut((*fields).data as *mut f64, len)
    };
    fill(slice);
    check_result(name, slice.iter().copied())
}

/// A new uninitialised float64 C-ordered array of shape `shape`, filled by `fill` (which must
/// write every entry, in row-major order).
fn new_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    fill: impl FnOnce(&mut [f64]),
) -> Bound<'py, PyAny> {
    // SAFETY: the array is created uninitialised and completely written by `fill` before any
    // Python code can see it.
    unsafe {
        let array = PyArray::<f64, IxDyn>::new(py, shape, false);
        let len = shape.iter().product();
        let slice = std::slice::from_raw_parts_mut(array.data(), len);
        fill(slice);
        array.into_any()
    }
}

/// Returns the row-major data produced by `fill` as an array of shape `shape`, or writes it into
/// `out` (then returned). `values` gives the entries for the finiteness check.
pub(crate) fn output<'py>(
    py: Python<'py>,
    name: &str,
    shape: &[usize],
    out: Option<&Bound<'py, PyAny>>,
    fill: impl FnOnce(&mut [f64]),
) -> PyResult<Bound<'py, PyAny>> {
    match out {
        None => {
            let mut ok = true;
            let array = new_array(py, shape, |s| {
                fill(s);
                ok = s.iter().all(|v| v.is_finite());
            });
            if ok {
                Ok(array)
            } else {
                Err(non_finite_result(name))
            }
        }
        Some(out) => {
            write_out(out, name, shape, fill)?;
            Ok(out.clone())
        }
    }
}

/// A vector result (see [`output`]).
#[inline]
pub(crate) fn output_vector<'py>(
    py: Python<'py>,
    name: &str,
    values: &[f64],
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    output(py, name, &[values.len()], out, |s| {
        s.copy_from_slice(values)
    })
}

/// A matrix result of shape (`rows`, `cols`) with entries `entry(r, c)` (see [`output`]).
#[inline]
pub(crate) fn output_matrix<'py>(
    py: Python<'py>,
    name: &str,
    rows: usize,
    cols: usize,
    out: Option<&Bound<'py, PyAny>>,
    entry: impl Fn(usize, usize) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    output(py, name, &[rows, cols], out, |s| {
        for r in 0..rows {
            for c in 0..cols {
                s[r * cols + c] = entry(r, c);
            }
        }
    })
}

/// A nalgebra matrix as a new C-ordered array (see [`output`]).
#[inline]
pub(crate) fn output_dmatrix<'py>(
    py: Python<'py>,
    name: &str,
    m: &DMatrix<f64>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    output_matrix(py, name, m.nrows(), m.ncols(), out, |r, c| m[(r, c)])
}

/// A 3 × 3 matrix as a new array.
pub(crate) fn output_matrix3<'py>(
    py: Python<'py>,
    name: &str,
    m: &Matrix3<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    output_matrix(py, name, 3, 3, None, |r, c| m[(r, c)])
}
