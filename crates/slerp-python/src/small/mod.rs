//! The small-call fast path (ARCHITECTURE.md): the everyday calls, on one quaternion or a
//! batch, without the Python layer's broadcasting machinery.
//!
//! Each function here takes its arguments as they came from the user and either returns the
//! result or None. It takes every input form the general path takes for these calls except
//! the rare ones (see [`args`]): numpy arrays of any real dtype, strides, order and alignment,
//! numpy scalars, 0-d arrays, lists and tuples of numbers, Python numbers where a scalar is
//! expected; float32 when every array argument is float32, else float64 (the general path's
//! rule); batch shapes broadcast under numpy's rules. Options must be of exactly the accepted
//! Python types with valid values. For anything else (other objects, bools, ragged lists,
//! shapes that do not fit or broadcast, bad options) it returns None and the caller runs the
//! general path, which then raises its error. Then it calls the same core batch kernel on the
//! same data as the general path, so results are the same bit for bit and core errors the
//! same (the caller relocates them as the general path does). No maths here.

mod args;

use numpy::npyffi::{self, PY_ARRAY_API};
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyString, PyType};
use slerp_core as core;

use crate::errors::to_py;
use crate::{flat_mut, items_mut, rw};
use args::{rows, spread, Arg, Dt, El};

/// A core kernel from quaternions to quaternions.
type Unary<T> = fn(&mut [[T; 4]], &[[T; 4]]) -> core::Result<()>;

/// Below this many items the call keeps the GIL: releasing it costs more than the work.
const KEEP_GIL: usize = 4096;

/// `$f::<f32>(...)` or `$f::<f64>(...)` as the call's dtype says.
macro_rules! by_dtype {
    ($dt:expr, $f:ident($($a:expr),* $(,)?)) => {
        match $dt {
            Dt::F32 => $f::<f32>($($a),*),
            Dt::F64 => $f::<f64>($($a),*),
        }
    };
}

mod rigid;

/// The result `value`, or, when a class is given, a new instance of it (allocated as
/// `object.__new__(cls)` allocates a plain Python class, no `__init__`) with its `_quat`
/// attribute set to `value`: the scipy façade's `Rotation` built in the same call as its
/// quaternions.
fn wrapped<'py>(
    value: Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = value.py();
    wrapped_as(value, cls, pyo3::intern!(py, "_quat"))
}

/// [`wrapped`], the value set as the attribute `attr` (the façade's `RigidTransform` holds
/// `_matrix`).
fn wrapped_as<'py>(
    value: Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
    attr: &Bound<'py, PyString>,
) -> PyResult<Bound<'py, PyAny>> {
    let Some(cls) = cls else {
        return Ok(value);
    };
    let py = value.py();
    // SAFETY: the generic allocation of a live type object (what object.__new__ calls for a
    // Python class): a new reference, or null with the error set.
    let obj = unsafe {
        Bound::from_owned_ptr_or_err(py, pyo3::ffi::PyType_GenericAlloc(cls.as_type_ptr(), 0))?
    };
    obj.setattr(attr, value)?;
    Ok(obj)
}

/// A Python bool (exactly), else None.
fn flag(x: &Bound<'_, PyAny>) -> Option<bool> {
    x.cast_exact::<PyBool>().ok().map(|b| b.is_true())
}

/// A new array of shape `batch + core`.
fn new_out<'py, T: El>(
    py: Python<'py>,
    batch: &[usize],
    core: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let mut stack = [0usize; 8];
    let nd = batch.len() + core.len();
    let heap: Vec<usize>;
    let shape: &[usize] = if nd <= stack.len() {
        stack[..batch.len()].copy_from_slice(batch);
        stack[batch.len()..nd].copy_from_slice(core);
        &stack[..nd]
    } else {
        heap = batch.iter().chain(core).copied().collect();
        &heap
    };
    // SAFETY: every element is written by the kernel before the array is returned (the
    // kernels write all of `out` or fail, and on failure the array is dropped).
    unsafe { crate::errors::new_array_of::<T, numpy::IxDyn>(py, shape) }
}

/// A 0-d result as a numpy scalar (what the general path returns), any other as it is.
fn scalar_or_array<'py, T: El>(a: Bound<'py, PyArrayDyn<T>>) -> PyResult<Bound<'py, PyAny>> {
    let py = a.py();
    // SAFETY: PyArray_Return steals the reference to a live array and returns a new one.
    unsafe {
        let p = PY_ARRAY_API.PyArray_Return(py, a.into_ptr() as *mut npyffi::PyArrayObject);
        Bound::from_owned_ptr_or_err(py, p)
    }
}

/// Run a kernel over `n` items, keeping the GIL for small batches, mapping its error.
fn run<F>(py: Python<'_>, n: usize, f: F) -> PyResult<()>
where
    F: FnOnce() -> core::Result<()> + Send,
{
    let r = if n < KEEP_GIL { f() } else { py.detach(f) };
    r.map_err(|e| to_py(py, e))
}

fn count(batch: &[usize]) -> usize {
    batch.iter().product()
}

/// `multiply` (op 0), `dot` (1), `angle_between` (2) of `p`, `q` (..., 4), and scipy's
/// composition `normalize(p q)` (3, `slerp_core::scipy_compat::compose_into`).
#[pyfunction]
#[pyo3(signature = (op, p, q, cls = None))]
pub fn quat2<'py>(
    py: Python<'py>,
    op: u8,
    p: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b)) = (Arg::read(p, &[4]), Arg::read(q, &[4])) else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[a.batch(), b.batch()]) else {
        return Ok(None);
    };
    if op > 3 {
        return Ok(None);
    }
    let r = by_dtype!(args::dtype(&[a.kind, b.kind]), quat2_t(py, op, &a, &b, &to))?;
    wrapped(r, cls).map(Some)
}

fn quat2_t<'py, T: El>(
    py: Python<'py>,
    op: u8,
    a: &Arg<'py>,
    b: &Arg<'py>,
    to: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let (mut ka, mut kb) = (Vec::new(), Vec::new());
    let x = rows::<T, 4>(
        spread(py, "p", da.data("p")?, a.batch(), to, 4, &mut ka)?,
        "p",
    )?;
    let y = rows::<T, 4>(
        spread(py, "q", db.data("q")?, b.batch(), to, 4, &mut kb)?,
        "q",
    )?;
    let n = count(to);
    if op == 0 || op == 3 {
        let out = new_out::<T>(py, to, &[4])?;
        let o = items_mut::<T, 4>(rw(&out), "out")?;
        if op == 0 {
            run(py, n, move || core::ops::multiply_into(o, x, y))?;
        } else {
            run(py, n, move || core::scipy_compat::compose_into(o, x, y))?;
        }
        return Ok(out.into_any());
    }
    let out = new_out::<T>(py, to, &[])?;
    let o = flat_mut(rw(&out), "out")?;
    if op == 1 {
        run(py, n, move || core::ops::dot_into(o, x, y))?;
    } else {
        run(py, n, move || core::ops::angle_between_into(o, x, y))?;
    }
    scalar_or_array(out)
}

/// Maps of one quaternion array `q` (..., 4): `conjugate` (op 0), `inverse` (1), `normalize`
/// (2) to (..., 4); `magnitude` (3) to (...); `as_matrix` (4) to (..., 3, 3), or (..., 4, 4)
/// when `flag` (homogeneous); `as_rotvec` (5) to (..., 3), `flag` being `degrees`; scipy's
/// homogeneous-form matrix (6, `slerp_core::scipy_compat::as_matrix_into`) to (..., 3, 3).
/// `flag` must be a bool (it is ignored by ops 0 to 3 and 6).
#[pyfunction]
#[pyo3(signature = (op, q, flag, cls = None))]
pub fn quat1<'py>(
    py: Python<'py>,
    op: u8,
    q: &Bound<'py, PyAny>,
    flag: &Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(f)) = (Arg::read(q, &[4]), self::flag(flag)) else {
        return Ok(None);
    };
    if op > 6 {
        return Ok(None);
    }
    let r = by_dtype!(args::dtype(&[a.kind]), quat1_t(py, op, &a, f))?;
    wrapped(r, cls).map(Some)
}

fn quat1_t<'py, T: El>(
    py: Python<'py>,
    op: u8,
    a: &Arg<'py>,
    f: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let n = count(batch);
    let d = a.ready::<T>(py)?;
    let x = rows::<T, 4>(d.data("q")?, "q")?;
    match op {
        0..=2 => {
            let out = new_out::<T>(py, batch, &[4])?;
            let o = items_mut::<T, 4>(rw(&out), "out")?;
            let k: Unary<T> = match op {
                0 => core::ops::conjugate_into::<T>,
                1 => core::ops::inverse_into::<T>,
                _ => core::ops::normalize_into::<T>,
            };
            run(py, n, move || k(o, x))?;
            Ok(out.into_any())
        }
        3 => {
            let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
            let identity = [[zero, zero, zero, one]];
            let out = new_out::<T>(py, batch, &[])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || {
                core::ops::angle_between_into(o, &identity, x)
            })?;
            scalar_or_array(out)
        }
        4 => {
            let d = if f { 4 } else { 3 };
            let out = new_out::<T>(py, batch, &[d, d])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || core::matrix::as_matrix_into(o, x, d))?;
            Ok(out.into_any())
        }
        6 => {
            let out = new_out::<T>(py, batch, &[3, 3])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || core::scipy_compat::as_matrix_into(o, x))?;
            Ok(out.into_any())
        }
        _ => {
            let out = new_out::<T>(py, batch, &[3])?;
            let o = items_mut::<T, 3>(rw(&out), "out")?;
            run(py, n, move || core::convert::as_rotvec_into(o, x, f))?;
            Ok(out.into_any())
        }
    }
}

/// The arguments of `as_euler(q, seq, degrees)` the small-call path takes: quaternions, a
/// sequence name of the exact `str` type that parses, a bool.
fn euler_args<'py>(
    q: &Bound<'py, PyAny>,
    seq: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
) -> Option<(Arg<'py>, core::euler::EulerSeq, bool)> {
    let a = Arg::read(q, &[4])?;
    let deg = flag(degrees)?;
    let sq = seq
        .cast_exact::<PyString>()
        .ok()
        .and_then(|s| core::euler::EulerSeq::parse(s.to_str().ok()?).ok())?;
    Some((a, sq, deg))
}

/// `as_euler(q, seq, degrees)`: (..., 4) to (..., 3).
#[pyfunction]
pub fn as_euler<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    seq: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some((a, sq, deg)) = euler_args(q, seq, degrees) else {
        return Ok(None);
    };
    by_dtype!(args::dtype(&[a.kind]), as_euler_t(py, &a, sq, deg)).map(Some)
}

fn as_euler_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    sq: core::euler::EulerSeq,
    deg: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let d = a.ready::<T>(py)?;
    let x = rows::<T, 4>(d.data("q")?, "q")?;
    let out = new_out::<T>(py, batch, &[3])?;
    let o = items_mut::<T, 3>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::euler::as_euler_into(o, x, sq, deg)
    })?;
    Ok(out.into_any())
}

/// `from_euler(seq, angles, degrees)` for 1 to 3 axes: angles (..., len(seq)), or for one
/// axis a number or 0-d array (as `np.atleast_1d` reads it), to (..., 4).
#[pyfunction]
#[pyo3(signature = (seq, angles, degrees, cls = None))]
pub fn from_euler<'py>(
    py: Python<'py>,
    seq: &Bound<'py, PyAny>,
    angles: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some(deg) = flag(degrees) else {
        return Ok(None);
    };
    let Some(sq) = seq
        .cast_exact::<PyString>()
        .ok()
        .and_then(|s| core::euler_axes::AxesSeq::parse(s.to_str().ok()?).ok())
    else {
        return Ok(None);
    };
    let a = match Arg::read(angles, &[sq.len]) {
        Some(a) => a,
        // one axis: a number or a 0-d array is one angle
        None if sq.len == 1 => match Arg::read(angles, &[]) {
            Some(a) if a.ndim() == 0 => a.with_core(0),
            _ => return Ok(None),
        },
        None => return Ok(None),
    };
    let r = by_dtype!(args::dtype(&[a.kind]), from_euler_t(py, &a, sq, deg))?;
    wrapped(r, cls).map(Some)
}

fn from_euler_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    sq: core::euler_axes::AxesSeq,
    deg: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let d = a.ready::<T>(py)?;
    let x = d.data("angles")?;
    let out = new_out::<T>(py, batch, &[4])?;
    let o = items_mut::<T, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::euler_axes::from_euler_axes_into(o, x, sq, deg)
    })?;
    Ok(out.into_any())
}

/// `from_matrix(m)`: (..., 3, 3) or (..., 4, 4) to (..., 4).
#[pyfunction]
pub fn from_matrix<'py>(
    py: Python<'py>,
    m: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some((a, d)) = Arg::read(m, &[3, 3])
        .map(|a| (a, 3))
        .or_else(|| Arg::read(m, &[4, 4]).map(|a| (a, 4)))
    else {
        return Ok(None);
    };
    by_dtype!(args::dtype(&[a.kind]), from_matrix_t(py, &a, d)).map(Some)
}

fn from_matrix_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    dim: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let d = a.ready::<T>(py)?;
    let x = d.data("m")?;
    let out = new_out::<T>(py, batch, &[4])?;
    let o = items_mut::<T, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::matrix::from_matrix_into(o, x, dim)
    })?;
    Ok(out.into_any())
}

/// scipy's `from_matrix(m)` (`slerp_core::scipy_compat::from_matrix_into`: scipy's sign, a
/// non-positive determinant refused): (..., 3, 3) to (..., 4).
#[pyfunction]
#[pyo3(signature = (m, cls = None))]
pub fn scipy_from_matrix<'py>(
    py: Python<'py>,
    m: &Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some(a) = Arg::read(m, &[3, 3]) else {
        return Ok(None);
    };
    let r = by_dtype!(args::dtype(&[a.kind]), scipy_from_matrix_t(py, &a))?;
    wrapped(r, cls).map(Some)
}

fn scipy_from_matrix_t<'py, T: El>(py: Python<'py>, a: &Arg<'py>) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let d = a.ready::<T>(py)?;
    let x = d.data("matrix")?;
    let out = new_out::<T>(py, batch, &[4])?;
    let o = items_mut::<T, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::scipy_compat::from_matrix_into(o, x)
    })?;
    Ok(out.into_any())
}

/// scipy's `as_euler(q, seq, degrees)`: (..., 4) to ((..., 3), whether any middle angle is
/// within scipy's 1e-7 rad of gimbal lock).
#[pyfunction]
pub fn scipy_as_euler<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    seq: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
) -> PyResult<Option<(Bound<'py, PyAny>, bool)>> {
    let Some((a, sq, deg)) = euler_args(q, seq, degrees) else {
        return Ok(None);
    };
    by_dtype!(args::dtype(&[a.kind]), scipy_as_euler_t(py, &a, sq, deg)).map(Some)
}

fn scipy_as_euler_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    sq: core::euler::EulerSeq,
    deg: bool,
) -> PyResult<(Bound<'py, PyAny>, bool)> {
    let batch = a.batch();
    let d = a.ready::<T>(py)?;
    let x = rows::<T, 4>(d.data("q")?, "q")?;
    let out = new_out::<T>(py, batch, &[3])?;
    let o = items_mut::<T, 3>(rw(&out), "out")?;
    let n = count(batch);
    let near = if n < KEEP_GIL {
        core::scipy_compat::as_euler_into(o, x, sq, deg)
    } else {
        py.detach(move || core::scipy_compat::as_euler_into(o, x, sq, deg))
    }
    .map_err(|e| to_py(py, e))?;
    Ok((out.into_any(), near))
}

/// scipy's `approx_equal(p, q, atol)` of `p`, `q` (..., 4) of one batch shape of at most
/// `KEEP_GIL` items and `tol` a Python float: a bool array of the batch shape, or (1,) for
/// one pair (scipy's).
#[pyfunction]
pub fn scipy_approx_equal<'py>(
    py: Python<'py>,
    p: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    tol: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b), Ok(t)) = (
        Arg::read(p, &[4]),
        Arg::read(q, &[4]),
        tol.cast_exact::<PyFloat>(),
    ) else {
        return Ok(None);
    };
    if a.batch() != b.batch() || count(a.batch()) > KEEP_GIL {
        return Ok(None);
    }
    let tol = t.value();
    by_dtype!(
        args::dtype(&[a.kind, b.kind]),
        scipy_approx_equal_t(py, &a, &b, tol)
    )
    .map(Some)
}

fn scipy_approx_equal_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    b: &Arg<'py>,
    tol: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let x = rows::<T, 4>(da.data("p")?, "p")?;
    let y = rows::<T, 4>(db.data("q")?, "q")?;
    let shape: Vec<usize> = if batch.is_empty() {
        vec![1]
    } else {
        batch.to_vec()
    };
    let mut o = vec![false; count(batch)];
    core::scipy_compat::approx_equal_into(&mut o, x, y, tol).map_err(|e| to_py(py, e))?;
    let out = numpy::PyArray1::from_vec(py, o);
    Ok(out.reshape(shape)?.into_any())
}

/// `from_rotvec(v, degrees)`: (..., 3) to (..., 4).
#[pyfunction]
#[pyo3(signature = (v, degrees, cls = None))]
pub fn from_rotvec<'py>(
    py: Python<'py>,
    v: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(deg)) = (Arg::read(v, &[3]), flag(degrees)) else {
        return Ok(None);
    };
    let r = by_dtype!(args::dtype(&[a.kind]), from_rotvec_t(py, &a, deg))?;
    wrapped(r, cls).map(Some)
}

fn from_rotvec_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    deg: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let d = a.ready::<T>(py)?;
    let x = rows::<T, 3>(d.data("v")?, "v")?;
    let out = new_out::<T>(py, batch, &[4])?;
    let o = items_mut::<T, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::convert::from_rotvec_into(o, x, deg)
    })?;
    Ok(out.into_any())
}

/// `rotate(q, v, inverse)`: q (..., 4) and v (..., 3), batch shapes broadcast, to (..., 3).
#[pyfunction]
pub fn rotate<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    inverse: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b), Some(inv)) = (Arg::read(q, &[4]), Arg::read(v, &[3]), flag(inverse))
    else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[a.batch(), b.batch()]) else {
        return Ok(None);
    };
    by_dtype!(
        args::dtype(&[a.kind, b.kind]),
        rotate_t(py, &a, &b, &to, inv)
    )
    .map(Some)
}

fn rotate_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    b: &Arg<'py>,
    to: &[usize],
    inv: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let (mut ka, mut kb) = (Vec::new(), Vec::new());
    let x = rows::<T, 4>(
        spread(py, "q", da.data("q")?, a.batch(), to, 4, &mut ka)?,
        "q",
    )?;
    let y = rows::<T, 3>(
        spread(py, "v", db.data("v")?, b.batch(), to, 3, &mut kb)?,
        "v",
    )?;
    let out = new_out::<T>(py, to, &[3])?;
    let o = items_mut::<T, 3>(rw(&out), "out")?;
    run(py, count(to), move || {
        core::rotate::rotate_into(o, x, y, inv)
    })?;
    Ok(out.into_any())
}

/// `slerp` (op 0) / `nlerp` (op 1) of q0, q1 (..., 4) at `t` (...), batch shapes
/// broadcast, on the short path or (`short` false) the oriented one.
#[pyfunction]
pub fn pair<'py>(
    py: Python<'py>,
    op: u8,
    q0: &Bound<'py, PyAny>,
    q1: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    short: bool,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b), Some(c)) = (Arg::read(q0, &[4]), Arg::read(q1, &[4]), Arg::read(t, &[]))
    else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[a.batch(), b.batch(), c.batch()]) else {
        return Ok(None);
    };
    let path = if short {
        core::Path::Short
    } else {
        core::Path::Oriented
    };
    let dt = args::dtype(&[a.kind, b.kind, c.kind]);
    by_dtype!(dt, pair_t(py, op, [&a, &b, &c], &to, path)).map(Some)
}

fn pair_t<'py, T: El>(
    py: Python<'py>,
    op: u8,
    [a, b, c]: [&Arg<'py>; 3],
    to: &[usize],
    path: core::Path,
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db, dc) = (a.ready::<T>(py)?, b.ready::<T>(py)?, c.ready::<T>(py)?);
    let (mut ka, mut kb, mut kc) = (Vec::new(), Vec::new(), Vec::new());
    let x = rows::<T, 4>(
        spread(py, "q0", da.data("q0")?, a.batch(), to, 4, &mut ka)?,
        "q0",
    )?;
    let y = rows::<T, 4>(
        spread(py, "q1", db.data("q1")?, b.batch(), to, 4, &mut kb)?,
        "q1",
    )?;
    let ts = spread(py, "t", dc.data("t")?, c.batch(), to, 1, &mut kc)?;
    let out = new_out::<T>(py, to, &[4])?;
    let o = items_mut::<T, 4>(rw(&out), "out")?;
    run(py, count(to), move || match op {
        0 => core::interp::slerp_into(o, x, y, ts, path),
        _ => core::interp::nlerp_into(o, x, y, ts, path),
    })?;
    Ok(out.into_any())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let s = PyModule::new(m.py(), "small")?;
    s.add_function(wrap_pyfunction!(quat2, &s)?)?;
    s.add_function(wrap_pyfunction!(quat1, &s)?)?;
    s.add_function(wrap_pyfunction!(as_euler, &s)?)?;
    s.add_function(wrap_pyfunction!(from_euler, &s)?)?;
    s.add_function(wrap_pyfunction!(from_matrix, &s)?)?;
    s.add_function(wrap_pyfunction!(scipy_from_matrix, &s)?)?;
    s.add_function(wrap_pyfunction!(scipy_as_euler, &s)?)?;
    s.add_function(wrap_pyfunction!(scipy_approx_equal, &s)?)?;
    s.add_function(wrap_pyfunction!(from_rotvec, &s)?)?;
    s.add_function(wrap_pyfunction!(rotate, &s)?)?;
    s.add_function(wrap_pyfunction!(pair, &s)?)?;
    rigid::register(&s)?;
    crate::add_submodule(m, &s)
}
