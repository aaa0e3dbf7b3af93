//! The small-call fast path (ARCHITECTURE.md): the everyday calls on one quaternion (or a
//! batch of one shape) without the Python layer's broadcasting machinery.
//!
//! Each function here takes its arguments as they came from the user and either returns the
//! result or None. It accepts only what the general path would turn into float64 arrays of one
//! batch shape without a copy or a broadcast: exact numpy arrays of dtype float64, aligned and
//! C-contiguous, whose shapes end with the kernel's core shape and share one batch shape; or
//! flat lists / tuples of Python floats and ints (not bools; ints within i64) of the core
//! shape (a nested list for a matrix); options of exactly the accepted Python types with valid
//! values. For anything else (float32, other dtypes, broadcasting, views, bad options or bad
//! shapes) it returns None and the caller runs the general path, which then raises its error.
//! Then it calls the same core batch kernel as the general path, so results are the same bit
//! for bit and core errors the same (the caller relocates them as the general path does).
//! No maths here.

use numpy::npyffi::{self, flags::NPY_ARRAY_ALIGNED, PY_ARRAY_API};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};
use slerp_core as core;

use crate::errors::to_py;
use crate::{flat, flat_mut, items, items_mut, ro, rw};

/// A core kernel from quaternions to quaternions.
type Unary = fn(&mut [[f64; 4]], &[[f64; 4]]) -> core::Result<()>;

/// Below this many items the call keeps the GIL: releasing it costs more than the work.
const KEEP_GIL: usize = 4096;

/// One argument: a float64 array, or the numbers of a list read into `buf`.
struct Arg<'py> {
    arr: Option<Bound<'py, PyArrayDyn<f64>>>,
    buf: [f64; 16],
    n: usize,
    /// the number of trailing (core) dimensions
    core: usize,
}

impl<'py> Arg<'py> {
    /// Read `x` if it is a float64 array or a list of numbers with the trailing shape `core`.
    fn read(x: &Bound<'py, PyAny>, core: &[usize]) -> Option<Self> {
        debug_assert!(core.iter().product::<usize>() <= 16);
        // SAFETY: `x` is a live object; the check only reads its type.
        if unsafe { npyffi::PyArray_CheckExact(x.py(), x.as_ptr()) } != 0 {
            let a = x.cast::<PyArrayDyn<f64>>().ok()?;
            let sh = a.shape();
            if sh.len() < core.len() || sh[sh.len() - core.len()..] != *core {
                return None;
            }
            // SAFETY: `a` is a live array; reading its flags.
            let aligned = unsafe { (*a.as_array_ptr()).flags & NPY_ARRAY_ALIGNED != 0 };
            if !aligned || !a.is_c_contiguous() {
                return None;
            }
            return Some(Arg {
                arr: Some(a.clone()),
                buf: [0.0; 16],
                n: 0,
                core: core.len(),
            });
        }
        let mut arg = Arg {
            arr: None,
            buf: [0.0; 16],
            n: 0,
            core: core.len(),
        };
        read_numbers(x, core, &mut arg.buf, &mut arg.n).then_some(arg)
    }

    /// The batch shape (the shape less the core dimensions).
    fn batch(&self) -> &[usize] {
        match &self.arr {
            Some(a) => {
                let s = a.shape();
                &s[..s.len() - self.core]
            }
            None => &[],
        }
    }

    /// The data, or an internal error (never expected: contiguity was checked).
    fn data(&self, name: &str) -> PyResult<&[f64]> {
        match &self.arr {
            Some(a) => flat(ro(a), name),
            None => Ok(&self.buf[..self.n]),
        }
    }

    fn quats(&self, name: &str) -> PyResult<&[[f64; 4]]> {
        items(Ok(self.data(name)?), name)
    }

    fn vecs(&self, name: &str) -> PyResult<&[[f64; 3]]> {
        items(Ok(self.data(name)?), name)
    }
}

/// A number as numpy reads it into a float64 array: a Python float, or an int (not a bool)
/// within i64.
fn number(x: &Bound<'_, PyAny>) -> Option<f64> {
    if let Ok(f) = x.cast_exact::<PyFloat>() {
        return Some(f.value());
    }
    let i = x.cast_exact::<PyInt>().ok()?;
    i.extract::<i64>().ok().map(|v| v as f64)
}

/// Read a (nested) list or tuple of numbers of shape `dims` into `buf` from `*n` on.
fn read_numbers(x: &Bound<'_, PyAny>, dims: &[usize], buf: &mut [f64; 16], n: &mut usize) -> bool {
    let Some((&d, rest)) = dims.split_first() else {
        return match number(x) {
            Some(v) if *n < buf.len() => {
                buf[*n] = v;
                *n += 1;
                true
            }
            _ => false,
        };
    };
    if let Ok(l) = x.cast_exact::<PyList>() {
        l.len() == d && l.iter().all(|it| read_numbers(&it, rest, buf, n))
    } else if let Ok(t) = x.cast_exact::<PyTuple>() {
        t.len() == d && t.iter().all(|it| read_numbers(&it, rest, buf, n))
    } else {
        false
    }
}

/// A Python bool (exactly), else None.
fn flag(x: &Bound<'_, PyAny>) -> Option<bool> {
    x.cast_exact::<PyBool>().ok().map(|b| b.is_true())
}

/// A new float64 array of shape `batch + core`.
fn new_out<'py>(
    py: Python<'py>,
    batch: &[usize],
    core: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let shape: Vec<usize> = batch.iter().chain(core).copied().collect();
    // SAFETY: every element is written by the kernel before the array is returned (the
    // kernels write all of `out` or fail, and on failure the array is dropped).
    unsafe { crate::errors::new_array::<numpy::IxDyn>(py, &shape) }
}

/// A 0-d result as a numpy scalar (what the general path returns), any other as it is.
fn scalar_or_array<'py>(a: Bound<'py, PyArrayDyn<f64>>) -> PyResult<Bound<'py, PyAny>> {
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
pub fn quat2<'py>(
    py: Python<'py>,
    op: u8,
    p: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b)) = (Arg::read(p, &[4]), Arg::read(q, &[4])) else {
        return Ok(None);
    };
    if a.batch() != b.batch() {
        return Ok(None);
    }
    let batch = a.batch();
    let n = count(batch);
    let (x, y) = (a.quats("p")?, b.quats("q")?);
    if op == 0 || op == 3 {
        let out = new_out(py, batch, &[4])?;
        let o = items_mut::<f64, 4>(rw(&out), "out")?;
        if op == 0 {
            run(py, n, move || core::ops::multiply_into(o, x, y))?;
        } else {
            run(py, n, move || core::scipy_compat::compose_into(o, x, y))?;
        }
        return Ok(Some(out.into_any()));
    }
    let out = new_out(py, batch, &[])?;
    let o = flat_mut(rw(&out), "out")?;
    if op == 1 {
        run(py, n, move || core::ops::dot_into(o, x, y))?;
    } else {
        run(py, n, move || core::ops::angle_between_into(o, x, y))?;
    }
    Ok(Some(scalar_or_array(out)?))
}

/// Maps of one quaternion array `q` (..., 4): `conjugate` (op 0), `inverse` (1), `normalize`
/// (2) to (..., 4); `magnitude` (3) to (...); `as_matrix` (4) to (..., 3, 3), or (..., 4, 4)
/// when `flag` (homogeneous); `as_rotvec` (5) to (..., 3), `flag` being `degrees`; scipy's
/// homogeneous-form matrix (6, `slerp_core::scipy_compat::as_matrix_into`) to (..., 3, 3).
/// `flag` must be a bool (it is ignored by ops 0 to 3 and 6).
#[pyfunction]
pub fn quat1<'py>(
    py: Python<'py>,
    op: u8,
    q: &Bound<'py, PyAny>,
    flag: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(f)) = (Arg::read(q, &[4]), self::flag(flag)) else {
        return Ok(None);
    };
    let batch = a.batch();
    let n = count(batch);
    let x = a.quats("q")?;
    match op {
        0..=2 => {
            let out = new_out(py, batch, &[4])?;
            let o = items_mut::<f64, 4>(rw(&out), "out")?;
            let k: Unary = match op {
                0 => core::ops::conjugate_into::<f64>,
                1 => core::ops::inverse_into::<f64>,
                _ => core::ops::normalize_into::<f64>,
            };
            run(py, n, move || k(o, x))?;
            Ok(Some(out.into_any()))
        }
        3 => {
            const IDENTITY: [[f64; 4]; 1] = [[0.0, 0.0, 0.0, 1.0]];
            let out = new_out(py, batch, &[])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || {
                core::ops::angle_between_into(o, &IDENTITY, x)
            })?;
            Ok(Some(scalar_or_array(out)?))
        }
        4 => {
            let d = if f { 4 } else { 3 };
            let out = new_out(py, batch, &[d, d])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || core::matrix::as_matrix_into(o, x, d))?;
            Ok(Some(out.into_any()))
        }
        5 => {
            let out = new_out(py, batch, &[3])?;
            let o = items_mut::<f64, 3>(rw(&out), "out")?;
            run(py, n, move || core::convert::as_rotvec_into(o, x, f))?;
            Ok(Some(out.into_any()))
        }
        6 => {
            let out = new_out(py, batch, &[3, 3])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || core::scipy_compat::as_matrix_into(o, x))?;
            Ok(Some(out.into_any()))
        }
        _ => Ok(None),
    }
}

/// `as_euler(q, seq, degrees)`: (..., 4) to (..., 3).
#[pyfunction]
pub fn as_euler<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    seq: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(deg)) = (Arg::read(q, &[4]), flag(degrees)) else {
        return Ok(None);
    };
    let Some(sq) = seq
        .cast_exact::<PyString>()
        .ok()
        .and_then(|s| core::euler::EulerSeq::parse(s.to_str().ok()?).ok())
    else {
        return Ok(None);
    };
    let batch = a.batch();
    let x = a.quats("q")?;
    let out = new_out(py, batch, &[3])?;
    let o = items_mut::<f64, 3>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::euler::as_euler_into(o, x, sq, deg)
    })?;
    Ok(Some(out.into_any()))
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
    let batch = a.batch();
    let shape: Vec<usize> = if batch.is_empty() {
        vec![1]
    } else {
        batch.to_vec()
    };
    let mut o = vec![false; count(batch)];
    core::scipy_compat::approx_equal_into(&mut o, a.quats("p")?, b.quats("q")?, t.value())
        .map_err(|e| to_py(py, e))?;
    let out = numpy::PyArray1::from_vec(py, o);
    Ok(Some(out.reshape(shape)?.into_any()))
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
    let (Some(a), Some(deg)) = (Arg::read(q, &[4]), flag(degrees)) else {
        return Ok(None);
    };
    let Some(sq) = seq
        .cast_exact::<PyString>()
        .ok()
        .and_then(|s| core::euler::EulerSeq::parse(s.to_str().ok()?).ok())
    else {
        return Ok(None);
    };
    let batch = a.batch();
    let x = a.quats("q")?;
    let out = new_out(py, batch, &[3])?;
    let o = items_mut::<f64, 3>(rw(&out), "out")?;
    let n = count(batch);
    let near = if n < KEEP_GIL {
        core::scipy_compat::as_euler_into(o, x, sq, deg)
    } else {
        py.detach(move || core::scipy_compat::as_euler_into(o, x, sq, deg))
    }
    .map_err(|e| to_py(py, e))?;
    Ok(Some((out.into_any(), near)))
}

/// `from_euler(seq, angles, degrees)` for 1 to 3 axes: angles (..., len(seq)), or a Python
/// number for one axis, to (..., 4).
#[pyfunction]
pub fn from_euler<'py>(
    py: Python<'py>,
    seq: &Bound<'py, PyAny>,
    angles: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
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
    let a = match number(angles) {
        Some(v) if sq.len == 1 => {
            let mut buf = [0.0; 16];
            buf[0] = v;
            Arg {
                arr: None,
                buf,
                n: 1,
                core: 1,
            }
        }
        Some(_) => return Ok(None),
        None => match Arg::read(angles, &[sq.len]) {
            Some(a) => a,
            None => return Ok(None),
        },
    };
    let batch = a.batch();
    let x = a.data("angles")?;
    let out = new_out(py, batch, &[4])?;
    let o = items_mut::<f64, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::euler_axes::from_euler_axes_into(o, x, sq, deg)
    })?;
    Ok(Some(out.into_any()))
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
    let batch = a.batch();
    let x = a.data("m")?;
    let out = new_out(py, batch, &[4])?;
    let o = items_mut::<f64, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::matrix::from_matrix_into(o, x, d)
    })?;
    Ok(Some(out.into_any()))
}

/// scipy's `from_matrix(m)` (`slerp_core::scipy_compat::from_matrix_into`: scipy's sign, a
/// non-positive determinant refused): (..., 3, 3) to (..., 4).
#[pyfunction]
pub fn scipy_from_matrix<'py>(
    py: Python<'py>,
    m: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some(a) = Arg::read(m, &[3, 3]) else {
        return Ok(None);
    };
    let batch = a.batch();
    let x = a.data("matrix")?;
    let out = new_out(py, batch, &[4])?;
    let o = items_mut::<f64, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::scipy_compat::from_matrix_into(o, x)
    })?;
    Ok(Some(out.into_any()))
}

/// `from_rotvec(v, degrees)`: (..., 3) to (..., 4).
#[pyfunction]
pub fn from_rotvec<'py>(
    py: Python<'py>,
    v: &Bound<'py, PyAny>,
    degrees: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(deg)) = (Arg::read(v, &[3]), flag(degrees)) else {
        return Ok(None);
    };
    let batch = a.batch();
    let x = a.vecs("v")?;
    let out = new_out(py, batch, &[4])?;
    let o = items_mut::<f64, 4>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::convert::from_rotvec_into(o, x, deg)
    })?;
    Ok(Some(out.into_any()))
}

/// `rotate(q, v, inverse)`: q (..., 4) and v (..., 3) of one batch shape to (..., 3).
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
    if a.batch() != b.batch() {
        return Ok(None);
    }
    let batch = a.batch();
    let (x, y) = (a.quats("q")?, b.vecs("v")?);
    let out = new_out(py, batch, &[3])?;
    let o = items_mut::<f64, 3>(rw(&out), "out")?;
    run(py, count(batch), move || {
        core::rotate::rotate_into(o, x, y, inv)
    })?;
    Ok(Some(out.into_any()))
}

/// `slerp` (op 0) / `nlerp` (op 1) of q0, q1 (..., 4) of one batch shape at `t`, a Python
/// number or a float64 array of the batch shape, on the short path or (`short` false) the
/// oriented one.
#[pyfunction]
pub fn pair<'py>(
    py: Python<'py>,
    op: u8,
    q0: &Bound<'py, PyAny>,
    q1: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    short: bool,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b)) = (Arg::read(q0, &[4]), Arg::read(q1, &[4])) else {
        return Ok(None);
    };
    if a.batch() != b.batch() {
        return Ok(None);
    }
    let batch = a.batch();
    let tarr;
    let tone: [f64; 1];
    let ts: &[f64] = match number(t) {
        Some(v) => {
            tone = [v];
            &tone
        }
        None => {
            tarr = match Arg::read(t, &[]) {
                Some(x) if x.arr.is_some() && x.batch() == batch => x,
                _ => return Ok(None),
            };
            tarr.data("t")?
        }
    };
    let (x, y) = (a.quats("q0")?, b.quats("q1")?);
    let path = if short {
        core::Path::Short
    } else {
        core::Path::Oriented
    };
    let out = new_out(py, batch, &[4])?;
    let o = items_mut::<f64, 4>(rw(&out), "out")?;
    run(py, count(batch), move || match op {
        0 => core::interp::slerp_into(o, x, y, ts, path),
        _ => core::interp::nlerp_into(o, x, y, ts, path),
    })?;
    Ok(Some(out.into_any()))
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
    crate::add_submodule(m, &s)
}
