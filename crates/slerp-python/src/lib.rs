//! `slerp._core`: the thin PyO3 binding of `slerp-core`.
//!
//! Each function takes C-contiguous numpy arrays (the Python layer guarantees it), views their
//! data without copying, releases the GIL, calls one core function and maps its error through
//! [`errors::to_py`]. No maths here. The kernels come twice, in submodules `f64` and `f32`,
//! generated from one macro body.
//!
//! ## Arrays shared between threads
//!
//! The data are viewed with [`ro`] / [`rw`], *not* through rust-numpy's borrow registry
//! (`PyReadonlyArray` / `PyReadwriteArray`): that registry turns two threads using one array
//! at once (one writing it as `out=`, another reading it) into a panic (`AlreadyBorrowed`)
//! that crosses into Python as `pyo3_runtime.PanicException`. numpy's own functions do not
//! track borrows: concurrent use of an array is never an error in itself, and an array written
//! by one thread while another reads it gives the reader some mix of old and new values (a
//! data race, as in numpy; an input torn that way may still fail validation with its typed
//! error). The binding follows numpy. What it relies on: every array it receives has the
//! dtype of the kernel (checked by the extraction), is C-contiguous (checked: a non-contiguous
//! one is an internal error, never read), an output array is writeable and shares no memory
//! with the inputs of the same call (the Python layer checks both), and the arrays stay alive
//! for the call (the caller holds them).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod errors;
mod ik;
mod kernels;
mod meshopt;
mod reduce;
mod rigid;
mod scipy_compat;
mod skeleton;
mod small;
mod track;

/// The data of a C-contiguous array, read-only, without the borrow registry (module docs).
pub(crate) fn ro<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    a: &'a Bound<'_, numpy::PyArray<T, D>>,
) -> Result<&'a [T], numpy::NotContiguousError> {
    use numpy::PyArrayMethods;
    // SAFETY: the array is alive for 'a (the caller holds it) and of dtype T (extraction
    // checked it); `as_slice` checks contiguity. Concurrent writers from other threads are a
    // data race with numpy's semantics (module docs), never a memory-safety violation of the
    // allocation itself: the buffer is neither freed nor resized during the call.
    unsafe { a.as_slice() }
}

/// The data of a C-contiguous array, writable, without the borrow registry (module docs).
#[allow(clippy::mut_from_ref)]
pub(crate) fn rw<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    a: &'a Bound<'_, numpy::PyArray<T, D>>,
) -> Result<&'a mut [T], numpy::NotContiguousError> {
    use numpy::PyArrayMethods;
    // SAFETY: as `ro`; the Python layer passes only writeable outputs that share no memory
    // with the inputs of the call, so this is the only view of that memory in this call.
    unsafe { a.as_slice_mut() }
}

/// View a C-contiguous array's data as items of `N` scalars.
pub(crate) fn items<'a, T, const N: usize>(
    s: Result<&'a [T], numpy::NotContiguousError>,
    name: &str,
) -> PyResult<&'a [[T; N]]> {
    let s =
        s.map_err(|_| PyValueError::new_err(format!("internal: {name} is not C-contiguous")))?;
    let (c, rest) = s.as_chunks::<N>();
    if !rest.is_empty() {
        return Err(PyValueError::new_err(format!(
            "internal: {name} does not hold items of {N}"
        )));
    }
    Ok(c)
}

pub(crate) fn items_mut<'a, T, const N: usize>(
    s: Result<&'a mut [T], numpy::NotContiguousError>,
    name: &str,
) -> PyResult<&'a mut [[T; N]]> {
    let s =
        s.map_err(|_| PyValueError::new_err(format!("internal: {name} is not C-contiguous")))?;
    let (c, rest) = s.as_chunks_mut::<N>();
    if !rest.is_empty() {
        return Err(PyValueError::new_err(format!(
            "internal: {name} does not hold items of {N}"
        )));
    }
    Ok(c)
}

pub(crate) fn flat<'a, T>(
    s: Result<&'a [T], numpy::NotContiguousError>,
    name: &str,
) -> PyResult<&'a [T]> {
    s.map_err(|_| PyValueError::new_err(format!("internal: {name} is not C-contiguous")))
}

pub(crate) fn flat_mut<'a, T>(
    s: Result<&'a mut [T], numpy::NotContiguousError>,
    name: &str,
) -> PyResult<&'a mut [T]> {
    s.map_err(|_| PyValueError::new_err(format!("internal: {name} is not C-contiguous")))
}

/// Add `sub` to `parent` as the submodule `slerp._core.<name>`, importable by that name
/// (`sys.modules`), as type checkers and stubtest expect of a package's submodule.
/// Rows of 4 (quaternions, or 4-vectors) as a new (K, 4) array: one copy of the flat buffer
/// (not a Vec per row).
pub(crate) fn quats<'py>(
    py: Python<'py>,
    q: &[[f64; 4]],
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    errors::array_from::<numpy::Ix2>(py, q.as_flattened(), &[q.len(), 4])
}

pub(crate) fn add_submodule(
    parent: &Bound<'_, PyModule>,
    sub: &Bound<'_, PyModule>,
) -> PyResult<()> {
    let name = format!("slerp._core.{}", sub.name()?);
    parent.add_submodule(sub)?;
    sub.setattr("__name__", &name)?;
    parent
        .py()
        .import("sys")?
        .getattr("modules")?
        .set_item(name, sub)
}

/// Limit the threads the batch kernels use (None: every core).
#[pyfunction]
#[pyo3(signature = (n=None))]
fn set_threads(n: Option<usize>) {
    slerp_core::par::set_threads(n);
}

/// Threads the batch kernels use.
#[pyfunction]
fn get_threads() -> usize {
    slerp_core::par::threads()
}

/// The SIMD code path the kernels take ("avx512", "avx2", "sse2", ...): the CPU's widest, or
/// the narrower one the environment variable SLERP_SIMD asks for.
#[pyfunction]
fn simd_level() -> &'static str {
    slerp_core::par::simd_level()
}

/// Why SLERP_SIMD could not be honoured (an unknown name, a path the CPU lacks), or None.
#[pyfunction]
fn simd_env_error() -> Option<&'static str> {
    slerp_core::par::simd_env_error()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    kernels::register(m)?;
    small::register(m)?;
    track::register(m)?;
    skeleton::register(m)?;
    reduce::register(m)?;
    rigid::register(m)?;
    ik::register(m)?;
    meshopt::register(m)?;
    scipy_compat::register(m)?;
    m.add("UNIT_TOL_F64", <f64 as slerp_core::Real>::UNIT_TOL)?;
    m.add("UNIT_TOL_F32", <f32 as slerp_core::Real>::UNIT_TOL)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // the names the core's parsers accept, straight from its enums (slerp.options is
    // checked against them)
    let names = pyo3::types::PyDict::new(m.py());
    for (option, list) in [
        ("method", slerp_core::track::Method::NAMES),
        ("extrapolate", slerp_core::track::Extrapolate::NAMES),
        ("path", slerp_core::interp::Path::NAMES),
        ("placement", slerp_core::controls::Placement::NAMES),
        ("twist_order", slerp_core::decompose::TwistOrder::NAMES),
        ("rate_frame", slerp_core::decompose::RateFrame::NAMES),
    ] {
        names.set_item(option, pyo3::types::PyTuple::new(m.py(), list)?)?;
    }
    m.add("OPTION_NAMES", names)?;
    m.add_function(wrap_pyfunction!(set_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_threads, m)?)?;
    m.add_function(wrap_pyfunction!(simd_level, m)?)?;
    m.add_function(wrap_pyfunction!(simd_env_error, m)?)?;
    Ok(())
}
