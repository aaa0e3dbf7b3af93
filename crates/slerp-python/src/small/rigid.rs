//! The small-call path of `slerp.rigid` (dual quaternions `(..., 8)`, real part then dual
//! part): the same argument reading, dtype rule and broadcasting as the quaternion calls of
//! [`super`], then the same `slerp_core::rigid` batch kernel the general path calls, so the
//! results and the core errors are the same. None: the general path runs (and raises).

use pyo3::prelude::*;
use pyo3::types::PyType;
use slerp_core as core;
use slerp_core::rigid as dq;

use super::args::{self, rows, spread, Arg, Dt, El};
use super::{count, flag, new_out, run, wrapped_as};
use crate::{flat_mut, items_mut, rw};

/// Dual quaternions to dual quaternions: `dq_multiply(a, b)` (op 0).
#[pyfunction]
pub fn dq2<'py>(
    py: Python<'py>,
    op: u8,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(x), Some(y)) = (Arg::read(a, &[8]), Arg::read(b, &[8])) else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[x.batch(), y.batch()]) else {
        return Ok(None);
    };
    if op != 0 {
        return Ok(None);
    }
    by_dtype!(args::dtype(&[x.kind, y.kind]), dq2_t(py, &x, &y, &to)).map(Some)
}

fn dq2_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    b: &Arg<'py>,
    to: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let (mut ka, mut kb) = (Vec::new(), Vec::new());
    let x = rows::<T, 8>(
        spread(py, "a", da.data("a")?, a.batch(), to, 8, &mut ka)?,
        "a",
    )?;
    let y = rows::<T, 8>(
        spread(py, "b", db.data("b")?, b.batch(), to, 8, &mut kb)?,
        "b",
    )?;
    let out = new_out::<T>(py, to, &[8])?;
    let o = items_mut::<T, 8>(rw(&out), "out")?;
    run(py, count(to), move || dq::multiply_into(o, x, y))?;
    Ok(out.into_any())
}

/// Maps of one dual-quaternion array `s` (..., 8): `dq_inverse` (op 0, the conjugate) and
/// `dq_normalize` (1) to (..., 8), `dq_as_matrix` (2) to (..., 4, 4), `dq_as_exp_coords` (3)
/// to (..., 6), `dq_as_rt` (4) to the tuple ((..., 4), (..., 3)).
#[pyfunction]
pub fn dq1<'py>(
    py: Python<'py>,
    op: u8,
    s: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some(a) = Arg::read(s, &[8]) else {
        return Ok(None);
    };
    if op > 4 {
        return Ok(None);
    }
    by_dtype!(args::dtype(&[a.kind]), dq1_t(py, op, &a)).map(Some)
}

fn dq1_t<'py, T: El>(py: Python<'py>, op: u8, a: &Arg<'py>) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let n = count(batch);
    let d = a.ready::<T>(py)?;
    let x = rows::<T, 8>(d.data("s")?, "s")?;
    match op {
        0 | 1 => {
            let out = new_out::<T>(py, batch, &[8])?;
            let o = items_mut::<T, 8>(rw(&out), "out")?;
            if op == 0 {
                run(py, n, move || dq::conjugate_into(o, x))?;
            } else {
                run(py, n, move || dq::normalize_into(o, x))?;
            }
            Ok(out.into_any())
        }
        2 => {
            let out = new_out::<T>(py, batch, &[4, 4])?;
            let o = flat_mut(rw(&out), "out")?;
            run(py, n, move || dq::as_matrix_into(o, x))?;
            Ok(out.into_any())
        }
        3 => {
            let out = new_out::<T>(py, batch, &[6])?;
            let o = items_mut::<T, 6>(rw(&out), "out")?;
            run(py, n, move || dq::as_exp_coords_into(o, x))?;
            Ok(out.into_any())
        }
        _ => {
            let r = new_out::<T>(py, batch, &[4])?;
            let t = new_out::<T>(py, batch, &[3])?;
            let (ro, to) = (
                items_mut::<T, 4>(rw(&r), "r")?,
                items_mut::<T, 3>(rw(&t), "t")?,
            );
            run(py, n, move || dq::to_rt_into(ro, to, x))?;
            Ok((r, t).into_pyobject(py)?.into_any())
        }
    }
}

/// `dq_from_rt(q, t)`: q (..., 4) and t (..., 3), batch shapes broadcast, to (..., 8).
#[pyfunction]
pub fn dq_from_rt<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b)) = (Arg::read(q, &[4]), Arg::read(t, &[3])) else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[a.batch(), b.batch()]) else {
        return Ok(None);
    };
    by_dtype!(args::dtype(&[a.kind, b.kind]), from_rt_t(py, &a, &b, &to)).map(Some)
}

fn from_rt_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    b: &Arg<'py>,
    to: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let (mut ka, mut kb) = (Vec::new(), Vec::new());
    let x = rows::<T, 4>(
        spread(py, "q", da.data("q")?, a.batch(), to, 4, &mut ka)?,
        "q",
    )?;
    let y = rows::<T, 3>(
        spread(py, "t", db.data("t")?, b.batch(), to, 3, &mut kb)?,
        "t",
    )?;
    let out = new_out::<T>(py, to, &[8])?;
    let o = items_mut::<T, 8>(rw(&out), "out")?;
    run(py, count(to), move || dq::from_rt_into(o, x, y))?;
    Ok(out.into_any())
}

/// `dq_transform(s, x, inverse)`: s (..., 8) and x (..., 3), batch shapes broadcast, to
/// (..., 3).
#[pyfunction]
pub fn dq_transform<'py>(
    py: Python<'py>,
    s: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    inverse: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b), Some(inv)) = (Arg::read(s, &[8]), Arg::read(x, &[3]), flag(inverse))
    else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[a.batch(), b.batch()]) else {
        return Ok(None);
    };
    by_dtype!(
        args::dtype(&[a.kind, b.kind]),
        transform_t(py, &a, &b, &to, inv)
    )
    .map(Some)
}

fn transform_t<'py, T: El>(
    py: Python<'py>,
    a: &Arg<'py>,
    b: &Arg<'py>,
    to: &[usize],
    inv: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let (mut ka, mut kb) = (Vec::new(), Vec::new());
    let x = rows::<T, 8>(
        spread(py, "s", da.data("s")?, a.batch(), to, 8, &mut ka)?,
        "s",
    )?;
    let y = rows::<T, 3>(
        spread(py, "x", db.data("x")?, b.batch(), to, 3, &mut kb)?,
        "x",
    )?;
    let out = new_out::<T>(py, to, &[3])?;
    let o = items_mut::<T, 3>(rw(&out), "out")?;
    run(py, count(to), move || dq::transform_into(o, x, y, inv))?;
    Ok(out.into_any())
}

/// `sclerp` (op 0) / `dlb` (op 1) of s0, s1 (..., 8) at `t` (...), batch shapes broadcast,
/// on the short path or (`short` false) the oriented one.
#[pyfunction]
pub fn dq_pair<'py>(
    py: Python<'py>,
    op: u8,
    s0: &Bound<'py, PyAny>,
    s1: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    short: bool,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let (Some(a), Some(b), Some(c)) = (Arg::read(s0, &[8]), Arg::read(s1, &[8]), Arg::read(t, &[]))
    else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[a.batch(), b.batch(), c.batch()]) else {
        return Ok(None);
    };
    if op > 1 {
        return Ok(None);
    }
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
    let x = rows::<T, 8>(
        spread(py, "s0", da.data("s0")?, a.batch(), to, 8, &mut ka)?,
        "s0",
    )?;
    let y = rows::<T, 8>(
        spread(py, "s1", db.data("s1")?, b.batch(), to, 8, &mut kb)?,
        "s1",
    )?;
    let ts = spread(py, "t", dc.data("t")?, c.batch(), to, 1, &mut kc)?;
    let out = new_out::<T>(py, to, &[8])?;
    let o = items_mut::<T, 8>(rw(&out), "out")?;
    run(py, count(to), move || match op {
        0 => dq::sclerp_into(o, x, y, ts, path),
        _ => dq::dlb_into(o, x, y, ts, path),
    })?;
    Ok(out.into_any())
}

/// Maps of 4×4 homogeneous matrices `m` (..., 4, 4): `dq_from_matrix` (op 0) to (..., 8),
/// the scipy façade's `frames_as_exp_coords` (1) to (..., 6).
#[pyfunction]
pub fn frames1<'py>(
    py: Python<'py>,
    op: u8,
    m: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Some(a) = Arg::read(m, &[4, 4]) else {
        return Ok(None);
    };
    if op > 1 {
        return Ok(None);
    }
    by_dtype!(args::dtype(&[a.kind]), frames1_t(py, op, &a)).map(Some)
}

fn frames1_t<'py, T: El>(py: Python<'py>, op: u8, a: &Arg<'py>) -> PyResult<Bound<'py, PyAny>> {
    let batch = a.batch();
    let n = count(batch);
    let d = a.ready::<T>(py)?;
    let x = d.data("m")?;
    if op == 0 {
        let out = new_out::<T>(py, batch, &[8])?;
        let o = items_mut::<T, 8>(rw(&out), "out")?;
        run(py, n, move || dq::from_matrix_into(o, x))?;
        Ok(out.into_any())
    } else {
        let out = new_out::<T>(py, batch, &[6])?;
        let o = items_mut::<T, 6>(rw(&out), "out")?;
        run(py, n, move || dq::frames_as_exp_coords_into(o, x))?;
        Ok(out.into_any())
    }
}

/// The scipy façade's matrix kernels: `frames_multiply(a, b)` (op 0) of (..., 4, 4) pairs to
/// (..., 4, 4); `frames_apply(a, b, inverse)` (1) of matrices `a` (..., 4, 4) to vectors `b`
/// (..., 3), to (..., 3). Batch shapes broadcast.
/// With `cls` (the façade's `RigidTransform`, op 0 only) the result is a new instance of it
/// holding the matrices as its `_matrix`.
#[pyfunction]
#[pyo3(signature = (op, a, b, inverse, cls = None))]
pub fn frames2<'py>(
    py: Python<'py>,
    op: u8,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    inverse: &Bound<'py, PyAny>,
    cls: Option<&Bound<'py, PyType>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let core: &[usize] = if op == 0 { &[4, 4] } else { &[3] };
    let (Some(x), Some(y), Some(inv)) = (Arg::read(a, &[4, 4]), Arg::read(b, core), flag(inverse))
    else {
        return Ok(None);
    };
    let Some(to) = args::shape(&[x.batch(), y.batch()]) else {
        return Ok(None);
    };
    if op > 1 {
        return Ok(None);
    }
    let r = by_dtype!(
        args::dtype(&[x.kind, y.kind]),
        frames2_t(py, op, &x, &y, &to, inv)
    )?;
    let cls = if op == 0 { cls } else { None };
    wrapped_as(r, cls, pyo3::intern!(py, "_matrix")).map(Some)
}

fn frames2_t<'py, T: El>(
    py: Python<'py>,
    op: u8,
    a: &Arg<'py>,
    b: &Arg<'py>,
    to: &[usize],
    inv: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let (da, db) = (a.ready::<T>(py)?, b.ready::<T>(py)?);
    let (mut ka, mut kb) = (Vec::new(), Vec::new());
    let n = count(to);
    if op == 0 {
        let x = spread(py, "a", da.data("a")?, a.batch(), to, 16, &mut ka)?;
        let y = spread(py, "b", db.data("b")?, b.batch(), to, 16, &mut kb)?;
        let out = new_out::<T>(py, to, &[4, 4])?;
        let o = flat_mut(rw(&out), "out")?;
        run(py, n, move || dq::frames_multiply_into(o, x, y))?;
        Ok(out.into_any())
    } else {
        let x = spread(py, "matrix", da.data("matrix")?, a.batch(), to, 16, &mut ka)?;
        let y = rows::<T, 3>(
            spread(py, "x", db.data("x")?, b.batch(), to, 3, &mut kb)?,
            "x",
        )?;
        let out = new_out::<T>(py, to, &[3])?;
        let o = items_mut::<T, 3>(rw(&out), "out")?;
        run(py, n, move || dq::frames_apply_into(o, x, y, inv))?;
        Ok(out.into_any())
    }
}

pub fn register(s: &Bound<'_, PyModule>) -> PyResult<()> {
    s.add_function(wrap_pyfunction!(frames1, s)?)?;
    s.add_function(wrap_pyfunction!(frames2, s)?)?;
    s.add_function(wrap_pyfunction!(dq2, s)?)?;
    s.add_function(wrap_pyfunction!(dq1, s)?)?;
    s.add_function(wrap_pyfunction!(dq_from_rt, s)?)?;
    s.add_function(wrap_pyfunction!(dq_transform, s)?)?;
    s.add_function(wrap_pyfunction!(dq_pair, s)?)?;
    Ok(())
}
