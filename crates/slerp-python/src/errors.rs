//! The one conversion from core errors to Python exceptions, and the binding's one way to
//! make new arrays.
//!
//! Every exception class derives from `SlerpError`, itself a `ValueError`, so
//! `except ValueError` keeps working. Each carries `arg` (the argument at fault), `index`
//! (flat item index of the first offending item, or None) and `detail` (the message without
//! its location); the Python layer turns `index` into a numpy index of the user's array.
//! Memory that cannot be allocated is Python's `MemoryError` (core: `CoreError::OutOfMemory`;
//! numpy: [`new_array`]), never a panic across the FFI.

use numpy::npyffi::{self, npy_intp, PY_ARRAY_API};
use numpy::{PyArray, PyArrayDescrMethods, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyMemoryError, PyValueError};
use pyo3::prelude::*;
use slerp_core::CoreError;

create_exception!(
    slerp.errors,
    SlerpError,
    PyValueError,
    "Base class of every error slerp raises for bad input (a ValueError)."
);
create_exception!(
    slerp.errors,
    NonFiniteError,
    SlerpError,
    "An input holds NaN or infinity."
);
create_exception!(
    slerp.errors,
    NotUnitError,
    SlerpError,
    "A quaternion (or vector) that must be unit is not, within the documented tolerance."
);
create_exception!(slerp.errors, DegenerateError, SlerpError, "The input has no unique answer: antipodal ends, a zero quaternion or axis, a reflection, a matrix with no unique nearest rotation.");
create_exception!(slerp.errors, InvalidArgumentError, SlerpError, "An option is not one of the valid values (Euler sequence, path, method, ...), or an array has the wrong shape.");
create_exception!(
    slerp.errors,
    TimesError,
    SlerpError,
    "Key times are not strictly increasing, or a query time lies outside a track."
);

/// Map a core error to its Python exception, with `arg`, `index` and `detail` attributes.
pub fn to_py(py: Python<'_>, e: CoreError) -> PyErr {
    let msg = e.to_string();
    let err = match &e {
        CoreError::NonFinite { .. } => NonFiniteError::new_err(msg),
        CoreError::NotUnit { .. } => NotUnitError::new_err(msg),
        CoreError::Degenerate { .. } => DegenerateError::new_err(msg),
        CoreError::InvalidArgument { .. } | CoreError::Length { .. } => {
            InvalidArgumentError::new_err(msg)
        }
        CoreError::Times { .. } => TimesError::new_err(msg),
        CoreError::OutOfMemory { .. } => PyMemoryError::new_err(msg),
    };
    let v = err.value(py);
    // setting attributes on a fresh exception instance cannot fail in practice; if it did, the
    // message still names the argument and index.
    let _ = v.setattr("arg", e.arg());
    let _ = v.setattr("index", e.index());
    let _ = v.setattr("detail", e.detail());
    err
}

/// A new, uninitialised float64 array of shape `dims` (`D`: its dimension type, of
/// `dims.len()` axes), or the `MemoryError` numpy raises when it cannot be allocated — where
/// rust-numpy's constructors panic (a `PanicException` across the FFI).
///
/// # Safety
///
/// The caller writes every element before the array reaches Python code (or drops it).
pub unsafe fn new_array<'py, D: numpy::ndarray::Dimension>(
    py: Python<'py>,
    dims: &[usize],
) -> PyResult<Bound<'py, PyArray<f64, D>>> {
    // SAFETY: the caller's promise, passed on.
    unsafe { new_array_of::<f64, D>(py, dims) }
}

/// [`new_array`] of any element type `T` (float32 for the small-call path's float32 calls).
///
/// # Safety
///
/// As [`new_array`].
pub unsafe fn new_array_of<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    py: Python<'py>,
    dims: &[usize],
) -> PyResult<Bound<'py, PyArray<T, D>>> {
    if D::NDIM.is_some_and(|n| n != dims.len()) {
        return Err(PyValueError::new_err(format!(
            "internal: an array of {} axes for a shape of {}",
            D::NDIM.unwrap_or(0),
            dims.len()
        )));
    }
    let too_large = || PyMemoryError::new_err(format!("an array of shape {dims:?} is too large"));
    let mut bytes = std::mem::size_of::<T>();
    // the dimensions as numpy's integers: on the stack for the usual few (no allocation)
    let mut stack: [npy_intp; 8] = [0; 8];
    let mut heap: Vec<npy_intp> = Vec::new();
    let d: &mut [npy_intp] = if dims.len() <= stack.len() {
        &mut stack[..dims.len()]
    } else {
        heap.resize(dims.len(), 0);
        &mut heap
    };
    for (di, &x) in d.iter_mut().zip(dims) {
        bytes = bytes
            .checked_mul(x)
            .filter(|&b| b <= isize::MAX as usize)
            .ok_or_else(too_large)?;
        *di = npy_intp::try_from(x).map_err(|_| too_large())?;
    }
    // SAFETY: numpy's array constructor with a fresh dtype reference (stolen), no data, no
    // strides (C order); a null result is numpy's error, set and fetched below.
    let ptr = unsafe {
        PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            PY_ARRAY_API.get_type_object(py, npyffi::NpyTypes::PyArray_Type),
            T::get_dtype(py).into_dtype_ptr(),
            d.len() as std::os::raw::c_int,
            d.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            0,
            std::ptr::null_mut(),
        )
    };
    // SAFETY: an owned reference to a new ndarray of dtype T and `dims.len()` axes.
    Ok(unsafe { Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked() })
}

/// A new float64 array of zeros of shape `dims`, or `MemoryError`.
pub fn zeros<'py, D: numpy::ndarray::Dimension>(
    py: Python<'py>,
    dims: &[usize],
) -> PyResult<Bound<'py, PyArray<f64, D>>> {
    // SAFETY: filled with zeros below, before the array is returned.
    let a = unsafe { new_array::<D>(py, dims)? };
    // SAFETY: a new C-contiguous array, referenced nowhere else.
    unsafe { a.as_slice_mut() }
        .map_err(|_| PyValueError::new_err("internal: a new array is not contiguous"))?
        .fill(0.0);
    Ok(a)
}

/// A new float64 array of shape `dims` holding `data` (of the shape's size), or `MemoryError`.
pub fn array_from<'py, D: numpy::ndarray::Dimension>(
    py: Python<'py>,
    data: &[f64],
    dims: &[usize],
) -> PyResult<Bound<'py, PyArray<f64, D>>> {
    if dims.iter().try_fold(1usize, |a, &x| a.checked_mul(x)) != Some(data.len()) {
        return Err(PyValueError::new_err(
            "internal: data of another size than its shape",
        ));
    }
    // SAFETY: every element is written from `data` below, before the array is returned.
    let a = unsafe { new_array::<D>(py, dims)? };
    // SAFETY: a new C-contiguous array, referenced nowhere else.
    unsafe { a.as_slice_mut() }
        .map_err(|_| PyValueError::new_err("internal: a new array is not contiguous"))?
        .copy_from_slice(data);
    Ok(a)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SlerpError", py.get_type::<SlerpError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("NotUnitError", py.get_type::<NotUnitError>())?;
    m.add("DegenerateError", py.get_type::<DegenerateError>())?;
    m.add(
        "InvalidArgumentError",
        py.get_type::<InvalidArgumentError>(),
    )?;
    m.add("TimesError", py.get_type::<TimesError>())?;
    Ok(())
}
