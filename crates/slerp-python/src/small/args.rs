//! The small-call path's arguments: what each user argument is (for the dtype rule), its data
//! as the kernel's element type, and numpy broadcasting of the batch shapes.
//!
//! An argument is read without a copy when it already is what a kernel reads (an exact numpy
//! array of the call's dtype, aligned and C-contiguous; a flat list of Python numbers of the
//! core shape). Every other numpy array or scalar, and every other list of numbers, is
//! converted here, in C, by numpy's own `PyArray_FromAny` / `PyArray_FromArray` (the same cast
//! and copy `np.ascontiguousarray(x, dtype)` makes in the general path, so the bits are the
//! same): a strided, negative-stride, Fortran-ordered or misaligned array, another real dtype,
//! a numpy scalar, a nested list. A partially broadcast argument is copied by the core's
//! `batch::broadcast_into`. What is none of these (other objects, bools, complex, subclasses,
//! ragged lists) is left to the general path (`None`), which raises its error.

use numpy::npyffi::{self, flags, NpyTypes, NPY_TYPES, PY_ARRAY_API};
use numpy::{Element, PyArrayDescrMethods, PyArrayDyn, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt, PyList, PyTuple};
use slerp_core as core;
use slerp_core::Real;
use std::os::raw::c_int;

use crate::{flat, items, ro};

/// An element type of the kernels, with its numpy type number.
pub trait El: Element + Real {
    const NUM: NPY_TYPES;
}

impl El for f32 {
    const NUM: NPY_TYPES = NPY_TYPES::NPY_FLOAT;
}

impl El for f64 {
    const NUM: NPY_TYPES = NPY_TYPES::NPY_DOUBLE;
}

/// How an argument counts in the dtype rule of `_array.result_dtype`: the call is float32
/// when every array argument is float32 (at least one), Python numbers not counting.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    /// a Python float or int
    Number,
    /// a float32 array or numpy scalar
    F32,
    /// any other array, numpy scalar or list of numbers (float64 in numpy's reading)
    Wide,
}

/// The element type a call computes in.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Dt {
    F32,
    F64,
}

/// The dtype of a call whose arguments are of these kinds.
pub fn dtype(kinds: &[Kind]) -> Dt {
    let mut any = false;
    for &k in kinds {
        match k {
            Kind::Number => {}
            Kind::F32 => any = true,
            Kind::Wide => return Dt::F64,
        }
    }
    if any {
        Dt::F32
    } else {
        Dt::F64
    }
}

/// One argument as the user passed it.
pub struct Arg<'py> {
    pub kind: Kind,
    /// an array (a numpy scalar or a nested list already made one), not yet converted
    arr: Option<Bound<'py, PyUntypedArray>>,
    /// the numbers of a Python number or flat list
    buf: [f64; 16],
    n: usize,
    /// the number of trailing (core) dimensions
    core: usize,
    /// the array's numpy type number, when its byte order is native (else -1)
    num: c_int,
    /// the numbers of a list of `rows[0]` rows of Python numbers (each of the core shape),
    /// read here instead of by numpy (empty otherwise)
    rows: Vec<f64>,
    nrows: [usize; 1],
}

/// Most rows of a list of rows read here (longer lists go to numpy, whose conversion is then
/// a small part of the call).
const MAX_ROWS: usize = 1 << 16;

/// Read a list or tuple of rows of Python numbers, each of shape `core` (of at most 16
/// numbers; a number each when `core` is empty), into `out`: false for anything else (then
/// numpy converts it).
fn read_rows(x: &Bound<'_, PyAny>, core: &[usize], out: &mut Vec<f64>) -> bool {
    let per: usize = core.iter().product();
    if per > 16 {
        return false;
    }
    fn row(it: Bound<'_, PyAny>, core: &[usize], out: &mut Vec<f64>) -> bool {
        let (mut buf, mut n) = ([0.0f64; 16], 0);
        read_numbers(&it, core, &mut buf, &mut n) && {
            out.extend_from_slice(&buf[..n]);
            true
        }
    }
    if let Ok(l) = x.cast_exact::<PyList>() {
        let n = l.len();
        (1..=MAX_ROWS).contains(&n) && {
            out.reserve_exact(n * per);
            l.iter().all(|it| row(it, core, out))
        }
    } else if let Ok(t) = x.cast_exact::<PyTuple>() {
        let n = t.len();
        (1..=MAX_ROWS).contains(&n) && {
            out.reserve_exact(n * per);
            t.iter().all(|it| row(it, core, out))
        }
    } else {
        false
    }
}

/// A number as numpy reads it into a float64 array: a Python float, or an int (not a bool)
/// whose float64 value is exact (|i| ≤ 2^53: so that rounding it again to float32 is the
/// one rounding numpy's int-to-float32 cast makes).
pub fn number(x: &Bound<'_, PyAny>) -> Option<f64> {
    if let Ok(f) = x.cast_exact::<PyFloat>() {
        return Some(f.value());
    }
    let i = x.cast_exact::<PyInt>().ok()?;
    let v = i.extract::<i64>().ok()?;
    (v.unsigned_abs() <= 1 << 53).then_some(v as f64)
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

/// numpy's array of `x` (`np.asarray(x)`, in C), or None (its error dropped) when numpy
/// cannot make one.
fn as_array<'py>(x: &Bound<'py, PyAny>) -> Option<Bound<'py, PyUntypedArray>> {
    let py = x.py();
    // SAFETY: numpy's conversion of a live object with no dtype requested (no reference to
    // steal) and no requirements; a null result is numpy's error, fetched and dropped.
    let p = unsafe {
        PY_ARRAY_API.PyArray_FromAny(
            py,
            x.as_ptr(),
            std::ptr::null_mut(),
            0,
            0,
            0,
            std::ptr::null_mut(),
        )
    };
    // SAFETY: an owned reference or null.
    let a = unsafe { Bound::from_owned_ptr_or_err(py, p) }.ok()?;
    a.cast_into::<PyUntypedArray>().ok()
}

/// A numpy scalar (`np.generic`).
fn is_numpy_scalar(x: &Bound<'_, PyAny>) -> bool {
    // SAFETY: a type check of a live object.
    unsafe {
        let generic = PY_ARRAY_API.get_type_object(x.py(), NpyTypes::PyGenericArrType_Type);
        ffi::PyObject_TypeCheck(x.as_ptr(), generic) != 0
    }
}

/// The value of an exact `np.float64` (a Python float subclass) or `np.float32` scalar, and
/// how it counts in the dtype rule.
fn float_scalar(x: &Bound<'_, PyAny>) -> Option<(Kind, f64)> {
    let py = x.py();
    // SAFETY: comparing a live object's type with numpy's scalar types.
    let (f64_t, f32_t) = unsafe {
        (
            PY_ARRAY_API.get_type_object(py, NpyTypes::PyDoubleArrType_Type),
            PY_ARRAY_API.get_type_object(py, NpyTypes::PyFloatArrType_Type),
        )
    };
    // SAFETY: reading the type of a live object.
    let t = unsafe { ffi::Py_TYPE(x.as_ptr()) };
    if t == f64_t {
        Some((Kind::Wide, x.cast::<PyFloat>().ok()?.value()))
    } else if t == f32_t {
        // float(np.float32) is the float32 value exactly
        Some((Kind::F32, x.extract::<f64>().ok()?))
    } else {
        None
    }
}

impl<'py> Arg<'py> {
    /// Read `x` if it is a numpy array or scalar of a real dtype, a list of numbers, or (only
    /// where `core` is empty: a scalar argument) a Python number, of trailing shape `core`.
    pub fn read(x: &Bound<'py, PyAny>, core: &[usize]) -> Option<Self> {
        let py = x.py();
        let mut arg = Arg {
            kind: Kind::Wide,
            arr: None,
            buf: [0.0; 16],
            n: 0,
            core: core.len(),
            num: -1,
            rows: Vec::new(),
            nrows: [0],
        };
        if core.is_empty() {
            if let Some(v) = number(x) {
                arg.kind = Kind::Number;
                arg.buf[0] = v;
                arg.n = 1;
                return Some(arg);
            }
        }
        // SAFETY: type checks of a live object.
        let is_array = unsafe { npyffi::PyArray_CheckExact(py, x.as_ptr()) } != 0;
        let arr = if is_array {
            // SAFETY: an exact ndarray (checked above).
            unsafe { x.clone().cast_into_unchecked::<PyUntypedArray>() }
        } else if let Some((kind, v)) = float_scalar(x).filter(|_| core.is_empty()) {
            // np.float64 / np.float32: their value, as numpy would read it
            arg.kind = kind;
            arg.buf[0] = v;
            arg.n = 1;
            return Some(arg);
        } else if is_numpy_scalar(x) {
            as_array(x)?
        } else {
            if core.iter().product::<usize>() <= 16
                && read_numbers(x, core, &mut arg.buf, &mut arg.n)
            {
                return Some(arg);
            }
            if !(x.is_exact_instance_of::<PyList>() || x.is_exact_instance_of::<PyTuple>()) {
                return None;
            }
            if read_rows(x, core, &mut arg.rows) {
                // (numpy reads a list of Python numbers as float64 or int64: Wide)
                arg.nrows = [arg.rows.len() / core.iter().product::<usize>()];
                return Some(arg);
            }
            arg.rows = Vec::new();
            as_array(x)?
        };
        let dt = arr.dtype();
        if !matches!(dt.kind(), b'f' | b'i' | b'u') {
            return None;
        }
        let sh = arr.shape();
        if sh.len() < core.len() || sh[sh.len() - core.len()..] != *core {
            return None;
        }
        if dt.is_native_byteorder() != Some(false) {
            arg.num = dt.num();
        }
        arg.kind = if arg.num == NPY_TYPES::NPY_FLOAT as c_int {
            Kind::F32
        } else {
            Kind::Wide
        };
        arg.arr = Some(arr);
        Some(arg)
    }

    /// The number of dimensions of an array argument (0 for a number or list).
    pub fn ndim(&self) -> usize {
        match &self.arr {
            Some(a) => a.ndim(),
            None if self.nrows[0] > 0 => 1 + self.core,
            None => 0,
        }
    }

    /// Read this argument again with `core` trailing dimensions (a 0-d array seen with none).
    pub fn with_core(mut self, core: usize) -> Self {
        self.core = core;
        self
    }

    /// The batch shape (the shape less the core dimensions).
    pub fn batch(&self) -> &[usize] {
        match &self.arr {
            Some(a) => {
                let s = a.shape();
                &s[..s.len() - self.core]
            }
            None if self.nrows[0] > 0 => &self.nrows,
            None => &[],
        }
    }

    /// The argument's data as a C-contiguous, aligned block of `T`: the array itself when it
    /// already is one, else numpy's cast-and-copy of it (in C).
    pub fn ready<T: El>(&self, py: Python<'py>) -> PyResult<Data<'py, T>> {
        if self.nrows[0] > 0 {
            return Ok(Data {
                arr: None,
                buf: [T::from_f64(0.0); 16],
                n: 0,
                rows: self.rows.iter().map(|&v| T::from_f64(v)).collect(),
            });
        }
        let Some(a) = &self.arr else {
            let mut buf = [T::from_f64(0.0); 16];
            for (b, &v) in buf.iter_mut().zip(&self.buf[..self.n]) {
                *b = T::from_f64(v);
            }
            return Ok(Data {
                arr: None,
                buf,
                n: self.n,
                rows: Vec::new(),
            });
        };
        const WANT: i32 = flags::NPY_ARRAY_C_CONTIGUOUS | flags::NPY_ARRAY_ALIGNED;
        // SAFETY: reading the flags of a live array.
        let fl = unsafe { (*a.as_array_ptr()).flags };
        let arr = if fl & WANT == WANT && self.num == T::NUM as c_int {
            // SAFETY: an exact ndarray of T's type number in native byte order: dtype T.
            unsafe { a.clone().cast_into_unchecked::<PyArrayDyn<T>>() }
        } else {
            // SAFETY: numpy's cast-and-copy of a live array into a new C-contiguous aligned
            // one of dtype T (the dtype reference is stolen); null is numpy's error.
            let p = unsafe {
                PY_ARRAY_API.PyArray_FromArray(
                    py,
                    a.as_array_ptr(),
                    T::get_dtype(py).into_dtype_ptr(),
                    WANT | flags::NPY_ARRAY_FORCECAST,
                )
            };
            // SAFETY: an owned reference or null.
            unsafe { Bound::from_owned_ptr_or_err(py, p) }?.cast_into::<PyArrayDyn<T>>()?
        };
        Ok(Data {
            arr: Some(arr),
            buf: [T::from_f64(0.0); 16],
            n: 0,
            rows: Vec::new(),
        })
    }
}

/// An argument's data as the kernel reads it.
pub struct Data<'py, T: Element> {
    arr: Option<Bound<'py, PyArrayDyn<T>>>,
    buf: [T; 16],
    n: usize,
    rows: Vec<T>,
}

impl<T: Element + Copy> Data<'_, T> {
    /// The scalars, C order.
    pub fn data(&self, name: &str) -> PyResult<&[T]> {
        match &self.arr {
            Some(a) => flat(ro(a), name),
            None if !self.rows.is_empty() => Ok(&self.rows),
            None => Ok(&self.buf[..self.n]),
        }
    }
}

/// The batch shape every argument broadcasts to, or None (the general path then raises):
/// also when its number of items overflows (numpy's own error then).
pub fn shape(batches: &[&[usize]]) -> Option<Vec<usize>> {
    let s = core::batch::broadcast_shape(batches)?;
    // items of at most 16 scalars of 8 bytes
    s.iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .and_then(|n| n.checked_mul(128))
        .map(|_| s)
}

/// What a kernel reads for an argument of batch shape `own` in a call over batch shape `to`
/// (items of `item` scalars): its own data when it has one item per output or a single item
/// (the core's length-1 broadcasting), else the broadcast copy, made in `keep`.
pub fn spread<'a, T: Copy>(
    py: Python<'_>,
    arg: &'static str,
    d: &'a [T],
    own: &[usize],
    to: &[usize],
    item: usize,
    keep: &'a mut Vec<T>,
) -> PyResult<&'a [T]> {
    let n: usize = to.iter().product();
    let m: usize = own.iter().product();
    if m == n || m == 1 || d.is_empty() {
        return Ok(d);
    }
    let py_err = |e| crate::errors::to_py(py, e);
    *keep = core::error::try_vec(arg, n * item, d[0]).map_err(py_err)?;
    core::batch::broadcast_into(arg, keep, d, own, to, item).map_err(py_err)?;
    Ok(keep)
}

/// Items of `N` scalars.
pub fn rows<'a, T, const N: usize>(d: &'a [T], name: &str) -> PyResult<&'a [[T; N]]> {
    items(Ok(d), name)
}
