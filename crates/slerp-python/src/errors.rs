//! The one conversion from core errors to Python exceptions.
//!
//! Every exception class derives from `SlerpError`, itself a `ValueError`, so
//! `except ValueError` keeps working. Each carries `arg` (the argument at fault), `index`
//! (flat item index of the first offending item, or None) and `detail` (the message without
//! its location); the Python layer turns `index` into a numpy index of the user's array.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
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
    };
    let v = err.value(py);
    // setting attributes on a fresh exception instance cannot fail in practice; if it did, the
    // message still names the argument and index.
    let _ = v.setattr("arg", e.arg());
    let _ = v.setattr("index", e.index());
    let _ = v.setattr("detail", e.detail());
    err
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
