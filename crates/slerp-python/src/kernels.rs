//! The kernel wrappers, generated for f64 and f32 from one macro body.

use pyo3::prelude::*;

macro_rules! kernels {
    ($m:ident, $T:ty) => {
        pub mod $m {
            use numpy::{PyUntypedArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3, PyReadwriteArray1, PyReadwriteArray2, PyReadwriteArray3};
            use pyo3::prelude::*;
            use slerp_core as core;

            use crate::errors::to_py;
            use crate::{flat, flat_mut, items, items_mut};

            type T = $T;
            type Q<'py> = PyReadonlyArray2<'py, T>;
            type QOut<'py> = PyReadwriteArray2<'py, T>;
            type S<'py> = PyReadonlyArray1<'py, T>;
            type SOut<'py> = PyReadwriteArray1<'py, T>;

            macro_rules! run {
                ($py:ident, $e:expr) => {
                    $py.detach(move || $e).map_err(|e| to_py($py, e))
                };
            }

            fn path(py: Python<'_>, p: &str) -> PyResult<core::Path> {
                core::Path::parse(p).map_err(|e| to_py(py, e))
            }

            fn seq(py: Python<'_>, s: &str) -> PyResult<core::euler::EulerSeq> {
                core::euler::EulerSeq::parse(s).map_err(|e| to_py(py, e))
            }

            #[pyfunction]
            pub fn multiply(py: Python<'_>, mut out: QOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(out.as_slice_mut(), "out")?, items(p.as_slice(), "p")?, items(q.as_slice(), "q")?);
                run!(py, core::ops::multiply_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn dot(py: Python<'_>, mut out: SOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (flat_mut(out.as_slice_mut(), "out")?, items(p.as_slice(), "p")?, items(q.as_slice(), "q")?);
                run!(py, core::ops::dot_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn angle_between(py: Python<'_>, mut out: SOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (flat_mut(out.as_slice_mut(), "out")?, items(p.as_slice(), "p")?, items(q.as_slice(), "q")?);
                run!(py, core::ops::angle_between_into::<T>(o, a, b))
            }

            /// Unary quaternion maps selected by name.
            #[pyfunction]
            pub fn unary(py: Python<'_>, op: &str, mut out: QOut<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, items(q.as_slice(), "q")?);
                let f: fn(&mut [[T; 4]], &[[T; 4]]) -> core::Result<()> = match op {
                    "conjugate" => core::ops::conjugate_into::<T>,
                    "inverse" => core::ops::inverse_into::<T>,
                    "normalize" => core::ops::normalize_into::<T>,
                    "exp" => core::ops::exp_into::<T>,
                    "log" => core::ops::log_into::<T>,
                    "canonical" => core::ops::canonical_into::<T>,
                    _ => return Err(pyo3::exceptions::PyValueError::new_err(format!("internal: unknown op {op:?}"))),
                };
                run!(py, f(o, a))
            }

            #[pyfunction]
            pub fn check_unit(py: Python<'_>, q: Q<'_>) -> PyResult<()> {
                let a = items(q.as_slice(), "q")?;
                run!(py, core::batch::check_unit::<T>("q", a))
            }

            #[pyfunction]
            pub fn double(py: Python<'_>, mut out: QOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(out.as_slice_mut(), "out")?, items(p.as_slice(), "p")?, items(q.as_slice(), "q")?);
                run!(py, core::series::double_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn bisect(py: Python<'_>, mut out: QOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(out.as_slice_mut(), "out")?, items(p.as_slice(), "p")?, items(q.as_slice(), "q")?);
                run!(py, core::series::bisect_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn power(py: Python<'_>, mut out: QOut<'_>, q: Q<'_>, t: S<'_>) -> PyResult<()> {
                let (o, a, s) = (items_mut(out.as_slice_mut(), "out")?, items(q.as_slice(), "q")?, flat(t.as_slice(), "t")?);
                run!(py, core::ops::power_into::<T>(o, a, s))
            }

            #[pyfunction]
            pub fn unflip(py: Python<'_>, mut out: QOut<'_>, q: Q<'_>, len: usize) -> PyResult<()> {
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, items(q.as_slice(), "q")?);
                run!(py, core::ops::unflip_into::<T>(o, a, len))
            }

            #[pyfunction]
            pub fn slerp(py: Python<'_>, mut out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, s) = (items_mut(out.as_slice_mut(), "out")?, items(q0.as_slice(), "q0")?, items(q1.as_slice(), "q1")?, flat(t.as_slice(), "t")?);
                run!(py, core::interp::slerp_into::<T>(o, a, b, s, p))
            }

            #[pyfunction]
            pub fn nlerp(py: Python<'_>, mut out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, s) = (items_mut(out.as_slice_mut(), "out")?, items(q0.as_slice(), "q0")?, items(q1.as_slice(), "q1")?, flat(t.as_slice(), "t")?);
                run!(py, core::interp::nlerp_into::<T>(o, a, b, s, p))
            }

            /// The small-call fast path of slerp / nlerp (`op` 0 / 1): `q0`, `q1` contiguous
            /// arrays of this dtype with the same shape `(..., 4)`, `t` a Python float or a
            /// contiguous array of this dtype with shape `q0.shape[:-1]`. Returns a new array of
            /// `q0`'s shape, or None when the arguments are anything else (the caller then takes
            /// the general path, with its checks and broadcasting).
            #[pyfunction]
            pub fn pairn<'py>(py: Python<'py>, op: u8, q0: &Bound<'py, PyAny>, q1: &Bound<'py, PyAny>, t: &Bound<'py, PyAny>, short: bool) -> PyResult<Option<Bound<'py, numpy::PyArrayDyn<T>>>> {
                use numpy::PyArrayMethods;
                let (Ok(x0), Ok(x1)) = (q0.cast::<numpy::PyArrayDyn<T>>(), q1.cast::<numpy::PyArrayDyn<T>>()) else {
                    return Ok(None);
                };
                let shape = x0.shape();
                if shape.last() != Some(&4) || x1.shape() != shape || !x0.is_c_contiguous() || !x1.is_c_contiguous() {
                    return Ok(None);
                }
                let batch = &shape[..shape.len() - 1];
                let tscalar;
                let tarr = if let Ok(v) = t.cast::<pyo3::types::PyFloat>() {
                    tscalar = [<T as core::Real>::from_f64(v.value())];
                    None
                } else {
                    let Ok(a) = t.cast::<numpy::PyArrayDyn<T>>() else { return Ok(None) };
                    if a.shape() != batch || !a.is_c_contiguous() {
                        return Ok(None);
                    }
                    tscalar = [<T as core::Real>::from_f64(0.0)];
                    Some(a)
                };
                let path = if short { core::Path::Short } else { core::Path::Oriented };
                let out = unsafe { numpy::PyArrayDyn::<T>::new(py, shape, false) };
                // SAFETY: the arrays are C-contiguous (checked) and of this dtype; the GIL is held
                // for the whole call (small batches never release it, large ones go through the
                // borrow-checked path below), so no Python code can resize or write them
                // meanwhile; `out` is new and ours alone.
                let n = x0.len() / 4;
                if n < 4096 {
                    let (a, _) = unsafe { x0.as_slice() }.map_err(|_| pyo3::exceptions::PyValueError::new_err("internal: q0"))?.as_chunks::<4>();
                    let (b, _) = unsafe { x1.as_slice() }.map_err(|_| pyo3::exceptions::PyValueError::new_err("internal: q1"))?.as_chunks::<4>();
                    let ts: &[T] = match &tarr {
                        Some(ta) => unsafe { ta.as_slice() }.map_err(|_| pyo3::exceptions::PyValueError::new_err("internal: t"))?,
                        None => &tscalar,
                    };
                    let (o, _) = unsafe { out.as_slice_mut() }.map_err(|_| pyo3::exceptions::PyValueError::new_err("internal: out"))?.as_chunks_mut::<4>();
                    let r = match op {
                        0 => core::interp::slerp_into::<T>(o, a, b, ts, path),
                        _ => core::interp::nlerp_into::<T>(o, a, b, ts, path),
                    };
                    r.map_err(|e| to_py(py, e))?;
                } else {
                    let (r0, r1) = (x0.readonly(), x1.readonly());
                    let rt = tarr.as_ref().map(|ta| ta.readonly());
                    let a = items::<T, 4>(r0.as_slice(), "q0")?;
                    let b = items::<T, 4>(r1.as_slice(), "q1")?;
                    let ts: &[T] = match &rt {
                        Some(r) => flat(r.as_slice(), "t")?,
                        None => &tscalar,
                    };
                    let mut w = out.readwrite();
                    let o = items_mut::<T, 4>(w.as_slice_mut(), "out")?;
                    let r = py.detach(|| match op {
                        0 => core::interp::slerp_into::<T>(o, a, b, ts, path),
                        _ => core::interp::nlerp_into::<T>(o, a, b, ts, path),
                    });
                    r.map_err(|e| to_py(py, e))?;
                }
                Ok(Some(out))
            }

            #[pyfunction]
            pub fn lerp(py: Python<'_>, mut out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>) -> PyResult<()> {
                let (o, a, b, s) = (items_mut(out.as_slice_mut(), "out")?, items(q0.as_slice(), "q0")?, items(q1.as_slice(), "q1")?, flat(t.as_slice(), "t")?);
                run!(py, core::interp::lerp_into::<T>(o, a, b, s))
            }

            #[pyfunction]
            pub fn slerp_nd(py: Python<'_>, mut out: QOut<'_>, p0: Q<'_>, p1: Q<'_>, t: S<'_>) -> PyResult<()> {
                let dim = out.shape()[1];
                let (o, a, b, s) = (flat_mut(out.as_slice_mut(), "out")?, flat(p0.as_slice(), "p0")?, flat(p1.as_slice(), "p1")?, flat(t.as_slice(), "t")?);
                run!(py, core::interp::slerp_nd_into::<T>(o, a, b, s, dim))
            }

            #[pyfunction]
            pub fn glm(py: Python<'_>, op: &str, mut out: QOut<'_>, x: Q<'_>, y: Q<'_>, a: S<'_>) -> PyResult<()> {
                let op = match op {
                    "mix" => core::glm::GlmOp::Mix,
                    "slerp" => core::glm::GlmOp::Slerp,
                    "lerp" => core::glm::GlmOp::Lerp,
                    _ => return Err(pyo3::exceptions::PyValueError::new_err(format!("internal: unknown op {op:?}"))),
                };
                let (o, p, q, s) = (items_mut(out.as_slice_mut(), "out")?, items(x.as_slice(), "x")?, items(y.as_slice(), "y")?, flat(a.as_slice(), "a")?);
                run!(py, core::glm::glm_into::<T>(o, p, q, s, op))
            }

            #[pyfunction]
            pub fn from_euler(py: Python<'_>, mut out: QOut<'_>, angles: Q<'_>, seq: &str, degrees: bool) -> PyResult<()> {
                let sq = self::seq(py, seq)?;
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, items(angles.as_slice(), "angles")?);
                run!(py, core::euler::from_euler_into::<T>(o, a, sq, degrees))
            }

            #[pyfunction]
            pub fn as_euler(py: Python<'_>, mut out: QOut<'_>, q: Q<'_>, seq: &str, degrees: bool) -> PyResult<()> {
                let sq = self::seq(py, seq)?;
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, items(q.as_slice(), "q")?);
                run!(py, core::euler::as_euler_into::<T>(o, a, sq, degrees))
            }

            #[pyfunction]
            pub fn check_seq(py: Python<'_>, seq: &str) -> PyResult<bool> {
                Ok(self::seq(py, seq)?.intrinsic)
            }

            #[pyfunction]
            pub fn lin_euler(py: Python<'_>, mut out: QOut<'_>, e0: Q<'_>, e1: Q<'_>, t: S<'_>) -> PyResult<()> {
                let (o, a, b, s) = (items_mut(out.as_slice_mut(), "out")?, items(e0.as_slice(), "e0")?, items(e1.as_slice(), "e1")?, flat(t.as_slice(), "t")?);
                run!(py, core::euler::lin_euler_into::<T>(o, a, b, s))
            }

            #[pyfunction]
            pub fn from_matrix(py: Python<'_>, mut out: QOut<'_>, m: PyReadonlyArray3<'_, T>) -> PyResult<()> {
                let dim = m.shape()[1];
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, flat(m.as_slice(), "m")?);
                run!(py, core::matrix::from_matrix_into::<T>(o, a, dim))
            }

            #[pyfunction]
            pub fn as_matrix(py: Python<'_>, mut out: PyReadwriteArray3<'_, T>, q: Q<'_>) -> PyResult<()> {
                let dim = out.shape()[1];
                let (o, a) = (flat_mut(out.as_slice_mut(), "out")?, items(q.as_slice(), "q")?);
                run!(py, core::matrix::as_matrix_into::<T>(o, a, dim))
            }

            #[pyfunction]
            pub fn lin_mat(py: Python<'_>, mut out: PyReadwriteArray3<'_, T>, m0: PyReadonlyArray3<'_, T>, m1: PyReadonlyArray3<'_, T>, t: S<'_>, project: bool) -> PyResult<()> {
                let dim = out.shape()[1];
                let (o, a, b, s) = (flat_mut(out.as_slice_mut(), "out")?, flat(m0.as_slice(), "m0")?, flat(m1.as_slice(), "m1")?, flat(t.as_slice(), "t")?);
                run!(py, core::matrix::lin_mat_into::<T>(o, a, b, s, dim, project))
            }

            #[pyfunction]
            pub fn from_axis_angle(py: Python<'_>, mut out: QOut<'_>, axis: Q<'_>, angle: S<'_>, degrees: bool) -> PyResult<()> {
                let (o, a, s) = (items_mut(out.as_slice_mut(), "out")?, items(axis.as_slice(), "axis")?, flat(angle.as_slice(), "angle")?);
                run!(py, core::convert::from_axis_angle_into::<T>(o, a, s, degrees))
            }

            #[pyfunction]
            pub fn as_axis_angle(py: Python<'_>, mut axis: QOut<'_>, mut angle: SOut<'_>, q: Q<'_>, degrees: bool) -> PyResult<()> {
                let (o, s, a) = (items_mut(axis.as_slice_mut(), "axis")?, flat_mut(angle.as_slice_mut(), "angle")?, items(q.as_slice(), "q")?);
                run!(py, core::convert::as_axis_angle_into::<T>(o, s, a, degrees))
            }

            #[pyfunction]
            pub fn from_rotvec(py: Python<'_>, mut out: QOut<'_>, v: Q<'_>, degrees: bool) -> PyResult<()> {
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, items(v.as_slice(), "v")?);
                run!(py, core::convert::from_rotvec_into::<T>(o, a, degrees))
            }

            #[pyfunction]
            pub fn as_rotvec(py: Python<'_>, mut out: QOut<'_>, q: Q<'_>, degrees: bool) -> PyResult<()> {
                let (o, a) = (items_mut(out.as_slice_mut(), "out")?, items(q.as_slice(), "q")?);
                run!(py, core::convert::as_rotvec_into::<T>(o, a, degrees))
            }

            pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
                let m = PyModule::new(parent.py(), stringify!($m))?;
                m.add_function(wrap_pyfunction!(multiply, &m)?)?;
                m.add_function(wrap_pyfunction!(dot, &m)?)?;
                m.add_function(wrap_pyfunction!(angle_between, &m)?)?;
                m.add_function(wrap_pyfunction!(unary, &m)?)?;
                m.add_function(wrap_pyfunction!(power, &m)?)?;
                m.add_function(wrap_pyfunction!(check_unit, &m)?)?;
                m.add_function(wrap_pyfunction!(double, &m)?)?;
                m.add_function(wrap_pyfunction!(bisect, &m)?)?;
                m.add_function(wrap_pyfunction!(unflip, &m)?)?;
                m.add_function(wrap_pyfunction!(slerp, &m)?)?;
                m.add_function(wrap_pyfunction!(nlerp, &m)?)?;
                m.add_function(wrap_pyfunction!(lerp, &m)?)?;
                m.add_function(wrap_pyfunction!(pairn, &m)?)?;
                m.add_function(wrap_pyfunction!(slerp_nd, &m)?)?;
                m.add_function(wrap_pyfunction!(glm, &m)?)?;
                m.add_function(wrap_pyfunction!(from_euler, &m)?)?;
                m.add_function(wrap_pyfunction!(as_euler, &m)?)?;
                m.add_function(wrap_pyfunction!(check_seq, &m)?)?;
                m.add_function(wrap_pyfunction!(lin_euler, &m)?)?;
                m.add_function(wrap_pyfunction!(from_matrix, &m)?)?;
                m.add_function(wrap_pyfunction!(as_matrix, &m)?)?;
                m.add_function(wrap_pyfunction!(lin_mat, &m)?)?;
                m.add_function(wrap_pyfunction!(from_axis_angle, &m)?)?;
                m.add_function(wrap_pyfunction!(as_axis_angle, &m)?)?;
                m.add_function(wrap_pyfunction!(from_rotvec, &m)?)?;
                m.add_function(wrap_pyfunction!(as_rotvec, &m)?)?;
                parent.add_submodule(&m)?;
                Ok(())
            }
        }
    };
}

kernels!(f64, f64);
kernels!(f32, f32);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    self::f64::register(m)?;
    self::f32::register(m)?;
    Ok(())
}
