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

use std::os::raw::c_int;
use std::ptr::null_mut;
use std::sync::atomic::{AtomicPtr, Ordering};

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use numpy::npyffi::objects::PyArrayObject_fields;
use numpy::npyffi::{
    _PyArray_GET_ITEM_DATA, _PyDataType_GET_ITEM_DATA, NPY_ARRAY_ALIGNED, NPY_ARRAY_C_CONTIGUOUS,
    NPY_ARRAY_WRITEABLE, NPY_BYTEORDER_CHAR, NPY_TYPES, NpyTypes, PY_ARRAY_API, PyArray_Descr,
    PyArrayObject, npy_intp,
};
use numpy::{PyArrayDescrMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::ffi;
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

/// numpy's `ndarray` type object, looked up once (a static object of numpy's extension module).
#[inline]
fn ndarray_type(py: Python<'_>) -> *mut ffi::PyTypeObject {
    static TYPE: AtomicPtr<ffi::PyTypeObject> = AtomicPtr::new(null_mut());
    let t = TYPE.load(Ordering::Acquire);
    if !t.is_null() {
        return t;
    }
    #[cold]
    #[inline(never)]
    fn init(py: Python<'_>, cell: &AtomicPtr<ffi::PyTypeObject>) -> *mut ffi::PyTypeObject {
        // SAFETY: the GIL is held; numpy is imported by the lookup if need be.
        let t = unsafe { numpy::npyffi::get_type_object(py, NpyTypes::PyArray_Type) };
        cell.store(t, Ordering::Release);
        t
    }
    init(py, &TYPE)
}

/// The native float64 descriptor, looked up once and kept alive for the life of the process
/// (a borrowed pointer: callers that give it away incref it first).
#[inline]
fn f64_descr(py: Python<'_>) -> *mut PyArray_Descr {
    static DESCR: AtomicPtr<PyArray_Descr> = AtomicPtr::new(null_mut());
    let d = DESCR.load(Ordering::Acquire);
    if !d.is_null() {
        return d;
    }
    #[cold]
    #[inline(never)]
    fn init(py: Python<'_>, cell: &AtomicPtr<PyArray_Descr>) -> *mut PyArray_Descr {
        // The strong reference is never released. Two threads racing here store the same
        // (singleton) descriptor; the loser's reference is leaked, which is harmless.
        let d = numpy::dtype::<f64>(py).into_dtype_ptr();
        cell.store(d, Ordering::Release);
        d
    }
    init(py, &DESCR)
}

/// True for a native byte-order character of a descriptor (`PyArray_ISNBO`; `|` — not
/// applicable — counts as native).
#[inline]
fn is_native_byteorder_char(byteorder: u8) -> bool {
    byteorder == b'=' || byteorder == b'|' || byteorder == NPY_BYTEORDER_CHAR::NPY_NATBYTE as u8
}

/// The fields of `obj` when it is a numpy array (or an instance of a subclass) of native
/// float64 dtype; `None` otherwise. A few pointer reads: no reference counting, no call.
///
/// # Safety
/// The GIL must be held, and the fields must only be used while it is.
#[inline]
unsafe fn f64_array_fields<'a>(
    py: Python<'_>,
    obj: *mut ffi::PyObject,
) -> Option<&'a PyArrayObject_fields> {
    // SAFETY: `obj` is a live object (the GIL is held); an ndarray's fields and descriptor
    // fields are plain struct members in every numpy version (what numpy's own PyArray_NDIM,
    // PyArray_DESCR, … macros read).
    unsafe {
        let ty = ffi::Py_TYPE(obj);
        let array_type = ndarray_type(py);
        if ty != array_type && ffi::PyType_IsSubtype(ty, array_type) == 0 {
            return None;
        }
        let fields = &*_PyArray_GET_ITEM_DATA(obj as *const PyArrayObject);
        let descr = &*_PyDataType_GET_ITEM_DATA(fields.descr);
        if descr.type_num != NPY_TYPES::NPY_DOUBLE as c_int
            || !is_native_byteorder_char(descr.byteorder as u8)
        {
            return None;
        }
        Some(fields)
    }
}

/// Copies `obj` into `out` when it is an aligned 1-D native float64 array of `out.len()`
/// entries (any stride); returns false (nothing read) otherwise. The fast path of
/// [`read_vector`].
#[inline]
fn read_vector_fast(obj: &Bound<'_, PyAny>, out: &mut [f64]) -> bool {
    // SAFETY: the GIL is held for the whole copy, so no Python code can resize or free the
    // buffer meanwhile; every offset read is i · stride inside the array's extent (checked
    // length, aligned data).
    unsafe {
        let Some(fields) = f64_array_fields(obj.py(), obj.as_ptr()) else {
            return false;
        };
        if fields.nd != 1
            || *fields.dimensions != out.len() as npy_intp
            || fields.flags & NPY_ARRAY_ALIGNED == 0
        {
            return false;
        }
        let base = fields.data as *const u8;
        let stride = *fields.strides;
        if stride == std::mem::size_of::<f64>() as npy_intp {
            if !out.is_empty() {
                std::ptr::copy_nonoverlapping(base as *const f64, out.as_mut_ptr(), out.len());
            }
        } else {
            for (i, o) in out.iter_mut().enumerate() {
                *o = *(base.offset(i as isize * stride) as *const f64);
            }
        }
        true
    }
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
/// floating point), or it is an object array of real numbers.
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
    if kind == b'O' {
        // An object array converts when every element is a real number (Python or numpy
        // ints, floats and bools, or anything with `__float__`); strings, None and complex
        // numbers are refused with their index.
        let flat = array.call_method0("ravel")?;
        for (i, item) in flat.try_iter()?.enumerate() {
            let item = item?;
            let real = !item.is_instance_of::<PyString>()
                && !item.is_instance_of::<PyBytes>()
                && item.extract::<f64>().is_ok();
            if !real {
                return Err(osc_error(format!(
                    "`{name}` is an object array whose element {i} is not a real number ({})",
                    describe(&item)
                )));
            }
        }
    } else if !matches!(kind, b'b' | b'i' | b'u' | b'f') {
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
    if read_vector_fast(obj, out) {
        return Ok(());
    }
    read_vector_general(obj, name, out)
}

/// [`read_vector`] for every other input (conversions, unaligned data, errors).
#[inline(never)]
fn read_vector_general(obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]) -> PyResult<()> {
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
    if (r, c) != (array.shape()[0], array.shape()[1]) {
        let dim = |d: Option<usize>| d.map_or("any".to_string(), |d| d.to_string());
        return Err(osc_error(format!(
            "`{name}` must have shape ({}, {}), got an array of shape {}",
            dim(rows),
            dim(cols),
            shape_string(array.shape())
        )));
    }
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

/// Reads a rotation argument (3 × 3): osc-core's one validation of rotations
/// (`rotation_argument`): a matrix within 2e-6 of a rotation (float32, six printed decimals) is
/// accepted and re-orthonormalised; anything else (zeros, scaled, det −1, non-finite) raises,
/// naming the argument.
pub(crate) fn rotation(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    let m = matrix3(obj, name)?;
    check_finite(name, m.as_slice())?;
    validated_rotation(&m, name)
}

/// [`rotation`] for a matrix already read.
pub(crate) fn validated_rotation(m: &Matrix3<f64>, name: &str) -> PyResult<Matrix3<f64>> {
    osc_core::spatial::representation::rotation_argument("rotation", m).map_err(|e| match e {
        osc_core::OscError::InvalidArgument { reason, .. } => {
            osc_error(format!("`{name}`: {reason}"))
        }
        other => osc_error(format!("`{name}`: {other}")),
    })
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

/// True when every value is finite (one branch-free pass over the exponent bits: a value is
/// inf or NaN exactly when all of them are set).
#[inline]
fn all_finite(values: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let non_finite = values.iter().fold(0u64, |acc, v| {
        acc | u64::from(v.to_bits() & EXPONENT == EXPONENT)
    });
    non_finite == 0
}

/// The data pointer and length of the float64, C-contiguous, aligned, writeable array `out` of
/// shape `shape`; errors name what is wrong with `out`.
fn out_buffer(out: &Bound<'_, PyAny>, shape: &[usize]) -> PyResult<(*mut f64, usize)> {
    // SAFETY: the fields are read under the GIL (held through `out`).
    unsafe {
        let fields = match f64_array_fields(out.py(), out.as_ptr()) {
            Some(fields) => fields,
            None => {
                let Ok(array) = out.cast::<PyUntypedArray>() else {
                    return Err(osc_error(format!(
                        "`out` must be a numpy array of shape {}, got {}",
                        shape_string(shape),
                        describe(out)
                    )));
                };
                debug_assert!(!is_native_f64(array));
                return Err(osc_error("`out` must have dtype float64"));
            }
        };
        let nd = fields.nd as usize;
        let dims: &[usize] = if nd == 0 {
            &[]
        } else {
            std::slice::from_raw_parts(fields.dimensions as *const usize, nd)
        };
        if nd != shape.len() || dims != shape {
            return Err(osc_error(format!(
                "`out` must have shape {}, got {}",
                shape_string(shape),
                shape_string(dims)
            )));
        }
        let needed = NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED | NPY_ARRAY_WRITEABLE;
        if fields.flags & needed != needed {
            return Err(osc_error(
                "`out` must be C-contiguous, aligned and writeable",
            ));
        }
        Ok((fields.data as *mut f64, shape.iter().product()))
    }
}

thread_local! {
    /// Staging buffer of [`write_out`]: a result is checked here before it reaches `out=`.
    static STAGING: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Fills the float64, C-contiguous, aligned, writeable array `out` of shape `shape` with
/// `fill` (row-major order) when every entry is finite; otherwise raises and leaves `out`
/// unchanged (the result is staged in a per-thread buffer first).
#[inline]
fn write_out(
    out: &Bound<'_, PyAny>,
    name: &str,
    shape: &[usize],
    fill: impl FnOnce(&mut [f64]),
) -> PyResult<()> {
    let (data, len) = out_buffer(out, shape)?;
    if len == 0 {
        fill(&mut []);
        return Ok(());
    }
    STAGING.with(|staging| {
        let mut staging = staging
            .try_borrow_mut()
            .map_err(|_| osc_error(format!("`{name}`: internal error, result buffer in use")))?;
        if staging.len() < len {
            staging.resize(len, 0.0);
        }
        let staged = &mut staging[..len];
        fill(staged);
        if !all_finite(staged) {
            return Err(non_finite_result(name));
        }
        // SAFETY: `data` holds `len` float64 values (checked shape of a C-contiguous, aligned,
        // writeable array), written only here, while the GIL is held; every input was copied
        // out of numpy before, so `staged` does not alias it.
        unsafe { std::ptr::copy_nonoverlapping(staged.as_ptr(), data, len) };
        Ok(())
    })
}

/// A new uninitialised float64 C-ordered array of shape `shape` (at most 4 dimensions), filled
/// by `fill` (which must write every entry, in row-major order). Straight through numpy's
/// `PyArray_NewFromDescr`, with the array type and dtype looked up once.
#[inline]
fn new_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    fill: impl FnOnce(&mut [f64]),
) -> PyResult<Bound<'py, PyAny>> {
    let mut dims = [0 as npy_intp; 4];
    assert!(
        shape.len() <= dims.len(),
        "results have at most 4 dimensions"
    );
    for (d, s) in dims.iter_mut().zip(shape) {
        *d = *s as npy_intp;
    }
    let len: usize = shape.iter().product();
    // SAFETY: PyArray_NewFromDescr steals the descriptor reference given to it (hence the
    // incref of the cached descriptor); a NULL result carries a Python error. The array is
    // created uninitialised and completely written by `fill` before any Python code can see it.
    unsafe {
        let descr = f64_descr(py);
        ffi::Py_INCREF(descr.cast());
        let ptr = PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            ndarray_type(py),
            descr,
            shape.len() as c_int,
            dims.as_mut_ptr(),
            null_mut(),
            null_mut(),
            0,
            null_mut(),
        );
        let array = Bound::from_owned_ptr_or_err(py, ptr)?;
        if len > 0 {
            let data = (*_PyArray_GET_ITEM_DATA(ptr as *const PyArrayObject)).data as *mut f64;
            fill(std::slice::from_raw_parts_mut(data, len));
        } else {
            fill(&mut []);
        }
        Ok(array)
    }
}

/// Returns the row-major data produced by `fill` as an array of shape `shape`, or writes it into
/// `out` (then returned). Raises when an entry is not finite.
#[inline]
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
                ok = all_finite(s);
            })?;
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

/// Writes rows `row0 .. row0 + rows` of the column-major matrix `src` (`ld` rows, at least
/// `cols` columns) into `dst` in row-major order.
#[inline]
fn transpose_rows(src: &[f64], ld: usize, row0: usize, rows: usize, cols: usize, dst: &mut [f64]) {
    assert!(row0 + rows <= ld && src.len() >= ld * cols && dst.len() == rows * cols);
    if cols == 0 {
        return;
    }
    for (r, dst_row) in dst.chunks_exact_mut(cols).enumerate() {
        for (c, d) in dst_row.iter_mut().enumerate() {
            // SAFETY: c < cols and row0 + r < ld, so c · ld + row0 + r < ld · cols ≤ src.len().
            *d = unsafe { *src.get_unchecked(c * ld + row0 + r) };
        }
    }
}

/// Rows `row0 .. row0 + rows` of the column-major matrix `src` with `ld` rows and `cols`
/// columns (a nalgebra matrix's storage) as a (`rows`, `cols`) result (see [`output`]).
#[inline]
pub(crate) fn output_column_major<'py>(
    py: Python<'py>,
    name: &str,
    src: &[f64],
    ld: usize,
    (row0, rows): (usize, usize),
    cols: usize,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    output(py, name, &[rows, cols], out, |s| {
        transpose_rows(src, ld, row0, rows, cols, s)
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
    let (rows, cols) = m.shape();
    output_column_major(py, name, m.as_slice(), rows, (0, rows), cols, out)
}

/// A 3 × 3 matrix as a new array.
pub(crate) fn output_matrix3<'py>(
    py: Python<'py>,
    name: &str,
    m: &Matrix3<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    output_matrix(py, name, 3, 3, None, |r, c| m[(r, c)])
}
