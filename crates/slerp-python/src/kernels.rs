//! The kernel wrappers, generated for f64 and f32 from one macro body.

use pyo3::prelude::*;

macro_rules! kernels {
    ($m:ident, $T:ty) => {
        pub mod $m {
            use numpy::{PyArray1, PyArray2, PyArray3, PyUntypedArrayMethods};
            use pyo3::prelude::*;
            use slerp_core as core;

            use crate::errors::to_py;
            use crate::{flat, flat_mut, items, items_mut, ro, rw};

            type T = $T;
            // Arrays are taken as plain references, their data through `ro` / `rw` (see lib.rs:
            // no borrow registry, numpy's semantics for arrays shared between threads).
            type Q<'py> = Bound<'py, PyArray2<T>>;
            type QOut<'py> = Bound<'py, PyArray2<T>>;
            type S<'py> = Bound<'py, PyArray1<T>>;
            type SOut<'py> = Bound<'py, PyArray1<T>>;
            type M<'py> = Bound<'py, PyArray3<T>>;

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
            pub fn multiply(py: Python<'_>, out: QOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&p), "p")?, items(ro(&q), "q")?);
                run!(py, core::ops::multiply_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn dot(py: Python<'_>, out: SOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (flat_mut(rw(&out), "out")?, items(ro(&p), "p")?, items(ro(&q), "q")?);
                run!(py, core::ops::dot_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn angle_between(py: Python<'_>, out: SOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (flat_mut(rw(&out), "out")?, items(ro(&p), "p")?, items(ro(&q), "q")?);
                run!(py, core::ops::angle_between_into::<T>(o, a, b))
            }

            /// Unary quaternion maps selected by name.
            #[pyfunction]
            pub fn unary(py: Python<'_>, op: &str, out: QOut<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?);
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
                let a = items(ro(&q), "q")?;
                run!(py, core::batch::check_unit::<T>("q", a))
            }

            #[pyfunction]
            pub fn double(py: Python<'_>, out: QOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&p), "p")?, items(ro(&q), "q")?);
                run!(py, core::series::double_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn bisect(py: Python<'_>, out: QOut<'_>, p: Q<'_>, q: Q<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&p), "p")?, items(ro(&q), "q")?);
                run!(py, core::series::bisect_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn power(py: Python<'_>, out: QOut<'_>, q: Q<'_>, t: S<'_>) -> PyResult<()> {
                let (o, a, s) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?, flat(ro(&t), "t")?);
                run!(py, core::ops::power_into::<T>(o, a, s))
            }

            #[pyfunction]
            pub fn unflip(py: Python<'_>, out: QOut<'_>, q: Q<'_>, len: usize) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                run!(py, core::ops::unflip_into::<T>(o, a, len))
            }

            #[pyfunction]
            pub fn slerp(py: Python<'_>, out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, s) = (items_mut(rw(&out), "out")?, items(ro(&q0), "q0")?, items(ro(&q1), "q1")?, flat(ro(&t), "t")?);
                run!(py, core::interp::slerp_into::<T>(o, a, b, s, p))
            }

            #[pyfunction]
            pub fn slerp_native(py: Python<'_>, out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, s) = (items_mut(rw(&out), "out")?, items(ro(&q0), "q0")?, items(ro(&q1), "q1")?, flat(ro(&t), "t")?);
                run!(py, core::interp::slerp_native_into::<T>(o, a, b, s, p))
            }

            #[pyfunction]
            pub fn nlerp(py: Python<'_>, out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, s) = (items_mut(rw(&out), "out")?, items(ro(&q0), "q0")?, items(ro(&q1), "q1")?, flat(ro(&t), "t")?);
                run!(py, core::interp::nlerp_into::<T>(o, a, b, s, p))
            }

            #[pyfunction]
            pub fn lerp(py: Python<'_>, out: QOut<'_>, q0: Q<'_>, q1: Q<'_>, t: S<'_>) -> PyResult<()> {
                let (o, a, b, s) = (items_mut(rw(&out), "out")?, items(ro(&q0), "q0")?, items(ro(&q1), "q1")?, flat(ro(&t), "t")?);
                run!(py, core::interp::lerp_into::<T>(o, a, b, s))
            }

            #[pyfunction]
            pub fn slerp_nd(py: Python<'_>, out: QOut<'_>, p0: Q<'_>, p1: Q<'_>, t: S<'_>) -> PyResult<()> {
                let dim = out.shape()[1];
                let (o, a, b, s) = (flat_mut(rw(&out), "out")?, flat(ro(&p0), "p0")?, flat(ro(&p1), "p1")?, flat(ro(&t), "t")?);
                run!(py, core::interp::slerp_nd_into::<T>(o, a, b, s, dim))
            }

            #[pyfunction]
            pub fn glm(py: Python<'_>, op: &str, out: QOut<'_>, x: Q<'_>, y: Q<'_>, a: S<'_>) -> PyResult<()> {
                let op = match op {
                    "mix" => core::glm::GlmOp::Mix,
                    "slerp" => core::glm::GlmOp::Slerp,
                    "lerp" => core::glm::GlmOp::Lerp,
                    _ => return Err(pyo3::exceptions::PyValueError::new_err(format!("internal: unknown op {op:?}"))),
                };
                let (o, p, q, s) = (items_mut(rw(&out), "out")?, items(ro(&x), "x")?, items(ro(&y), "y")?, flat(ro(&a), "a")?);
                run!(py, core::glm::glm_into::<T>(o, p, q, s, op))
            }

            #[pyfunction]
            pub fn from_euler(py: Python<'_>, out: QOut<'_>, angles: Q<'_>, seq: &str, degrees: bool) -> PyResult<()> {
                let sq = self::seq(py, seq)?;
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&angles), "angles")?);
                run!(py, core::euler::from_euler_into::<T>(o, a, sq, degrees))
            }

            #[pyfunction]
            pub fn as_euler(py: Python<'_>, out: QOut<'_>, q: Q<'_>, seq: &str, degrees: bool) -> PyResult<()> {
                let sq = self::seq(py, seq)?;
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                run!(py, core::euler::as_euler_into::<T>(o, a, sq, degrees))
            }

            #[pyfunction]
            pub fn check_seq(py: Python<'_>, seq: &str) -> PyResult<bool> {
                Ok(self::seq(py, seq)?.intrinsic)
            }

            #[pyfunction]
            pub fn lin_euler(py: Python<'_>, out: QOut<'_>, e0: Q<'_>, e1: Q<'_>, t: S<'_>) -> PyResult<()> {
                let (o, a, b, s) = (items_mut(rw(&out), "out")?, items(ro(&e0), "e0")?, items(ro(&e1), "e1")?, flat(ro(&t), "t")?);
                run!(py, core::euler::lin_euler_into::<T>(o, a, b, s))
            }

            #[pyfunction]
            pub fn from_matrix(py: Python<'_>, out: QOut<'_>, m: M<'_>) -> PyResult<()> {
                let dim = m.shape()[1];
                let (o, a) = (items_mut(rw(&out), "out")?, flat(ro(&m), "m")?);
                run!(py, core::matrix::from_matrix_into::<T>(o, a, dim))
            }

            #[pyfunction]
            pub fn as_matrix(py: Python<'_>, out: M<'_>, q: Q<'_>) -> PyResult<()> {
                let dim = out.shape()[1];
                let (o, a) = (flat_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                run!(py, core::matrix::as_matrix_into::<T>(o, a, dim))
            }

            #[pyfunction]
            pub fn lin_mat(py: Python<'_>, out: M<'_>, m0: M<'_>, m1: M<'_>, t: S<'_>, project: bool) -> PyResult<()> {
                let dim = out.shape()[1];
                let (o, a, b, s) = (flat_mut(rw(&out), "out")?, flat(ro(&m0), "m0")?, flat(ro(&m1), "m1")?, flat(ro(&t), "t")?);
                run!(py, core::matrix::lin_mat_into::<T>(o, a, b, s, dim, project))
            }

            #[pyfunction]
            pub fn from_axis_angle(py: Python<'_>, out: QOut<'_>, axis: Q<'_>, angle: S<'_>, degrees: bool) -> PyResult<()> {
                let (o, a, s) = (items_mut(rw(&out), "out")?, items(ro(&axis), "axis")?, flat(ro(&angle), "angle")?);
                run!(py, core::convert::from_axis_angle_into::<T>(o, a, s, degrees))
            }

            #[pyfunction]
            pub fn as_axis_angle(py: Python<'_>, axis: QOut<'_>, angle: SOut<'_>, q: Q<'_>, degrees: bool) -> PyResult<()> {
                let (o, s, a) = (items_mut(rw(&axis), "axis")?, flat_mut(rw(&angle), "angle")?, items(ro(&q), "q")?);
                run!(py, core::convert::as_axis_angle_into::<T>(o, s, a, degrees))
            }

            #[pyfunction]
            pub fn from_rotvec(py: Python<'_>, out: QOut<'_>, v: Q<'_>, degrees: bool) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&v), "v")?);
                run!(py, core::convert::from_rotvec_into::<T>(o, a, degrees))
            }

            #[pyfunction]
            pub fn as_rotvec(py: Python<'_>, out: QOut<'_>, q: Q<'_>, degrees: bool) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                run!(py, core::convert::as_rotvec_into::<T>(o, a, degrees))
            }

            #[pyfunction]
            pub fn rotate(py: Python<'_>, out: QOut<'_>, q: Q<'_>, v: Q<'_>, inverse: bool) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?, items(ro(&v), "v")?);
                run!(py, core::rotate::rotate_into::<T>(o, a, b, inverse))
            }

            /// Euler angles of a sequence of 1 to 3 axes, `angles` of shape (n, len(seq)).
            #[pyfunction]
            pub fn from_euler_axes(py: Python<'_>, out: QOut<'_>, angles: Q<'_>, seq: &str, degrees: bool) -> PyResult<()> {
                let sq = core::euler_axes::AxesSeq::parse(seq).map_err(|e| to_py(py, e))?;
                let (o, a) = (items_mut(rw(&out), "out")?, flat(ro(&angles), "angles")?);
                run!(py, core::euler_axes::from_euler_axes_into::<T>(o, a, sq, degrees))
            }

            /// The number of axes of a sequence of 1 to 3 axes (an error for anything else).
            #[pyfunction]
            pub fn check_axes(py: Python<'_>, seq: &str) -> PyResult<usize> {
                Ok(core::euler_axes::AxesSeq::parse(seq).map_err(|e| to_py(py, e))?.len)
            }

            #[pyfunction]
            pub fn from_two_vectors(py: Python<'_>, out: QOut<'_>, a: Q<'_>, b: Q<'_>) -> PyResult<()> {
                let (o, x, y) = (items_mut(rw(&out), "out")?, items(ro(&a), "a")?, items(ro(&b), "b")?);
                run!(py, core::vectors::from_two_vectors_into::<T>(o, x, y))
            }

            #[pyfunction]
            pub fn check_forward_axis(py: Python<'_>, axis: &str) -> PyResult<()> {
                core::vectors::ForwardAxis::parse(axis).map(|_| ()).map_err(|e| to_py(py, e))
            }

            #[pyfunction]
            pub fn look_rotation(py: Python<'_>, out: QOut<'_>, forward: Q<'_>, up: Q<'_>, axis: &str) -> PyResult<()> {
                let ax = core::vectors::ForwardAxis::parse(axis).map_err(|e| to_py(py, e))?;
                let (o, f, u) = (items_mut(rw(&out), "out")?, items(ro(&forward), "forward")?, items(ro(&up), "up")?);
                run!(py, core::vectors::look_rotation_into::<T>(o, f, u, ax))
            }

            /// One least-squares alignment problem: writes the rotation into `out` (1, 4) and
            /// returns the rssd.
            #[pyfunction]
            #[pyo3(signature = (out, a, b, weights=None))]
            pub fn align_vectors(py: Python<'_>, out: QOut<'_>, a: Q<'_>, b: Q<'_>, weights: Option<S<'_>>) -> PyResult<f64> {
                let (o, x, y) = (items_mut::<T, 4>(rw(&out), "out")?, items(ro(&a), "a")?, items(ro(&b), "b")?);
                let w = match &weights {
                    Some(w) => Some(flat(ro(w), "weights")?),
                    None => None,
                };
                let (q, rssd) = py.detach(move || core::vectors::align_vectors::<T>(x, y, w)).map_err(|e| to_py(py, e))?;
                if let Some(first) = o.first_mut() {
                    *first = core::real::store(q);
                }
                Ok(rssd)
            }

            #[pyfunction]
            #[pyo3(signature = (out, q, len, weights=None))]
            pub fn mean(py: Python<'_>, out: QOut<'_>, q: Q<'_>, len: usize, weights: Option<S<'_>>) -> PyResult<()> {
                let (o, x) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                let w = match &weights {
                    Some(w) => Some(flat(ro(w), "weights")?),
                    None => None,
                };
                run!(py, core::stats::mean_into::<T>(o, x, w, len))
            }

            #[pyfunction]
            pub fn swing_twist(py: Python<'_>, swing: QOut<'_>, twist: QOut<'_>, q: Q<'_>, axis: Q<'_>, order: &str) -> PyResult<()> {
                let o = core::decompose::TwistOrder::parse(order).map_err(|e| to_py(py, e))?;
                let (s, t) = (items_mut(rw(&swing), "swing")?, items_mut(rw(&twist), "twist")?);
                let (a, x) = (items(ro(&q), "q")?, items(ro(&axis), "axis")?);
                run!(py, core::decompose::swing_twist_into::<T>(s, t, a, x, o))
            }

            #[pyfunction]
            pub fn heading(py: Python<'_>, out: SOut<'_>, q: Q<'_>, up: Q<'_>, forward: Q<'_>) -> PyResult<()> {
                let (o, a) = (flat_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                let (u, f) = (items(ro(&up), "up")?, items(ro(&forward), "forward")?);
                run!(py, core::decompose::heading_into::<T>(o, a, u, f))
            }

            #[pyfunction]
            pub fn remove_heading(py: Python<'_>, out: QOut<'_>, q: Q<'_>, up: Q<'_>, forward: Q<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                let (u, f) = (items(ro(&up), "up")?, items(ro(&forward), "forward")?);
                run!(py, core::decompose::remove_heading_into::<T>(o, a, u, f))
            }

            /// World or body angular rates of a hierarchy (`frames × J` items, frame major).
            #[pyfunction]
            #[pyo3(signature = (out_w, out_a, q, w, a, parents, frame))]
            #[allow(clippy::too_many_arguments)]
            pub fn angular_chain(
                py: Python<'_>,
                out_w: QOut<'_>,
                out_a: Option<QOut<'_>>,
                q: Q<'_>,
                w: Q<'_>,
                a: Option<Q<'_>>,
                parents: Bound<'_, PyArray1<i64>>,
                frame: &str,
            ) -> PyResult<()> {
                let fr = core::decompose::RateFrame::parse(frame).map_err(|e| to_py(py, e))?;
                let ow = items_mut(rw(&out_w), "out_w")?;
                let oa = match &out_a {
                    Some(x) => Some(items_mut(rw(x), "out_a")?),
                    None => None,
                };
                let (qq, ww) = (items(ro(&q), "q")?, items(ro(&w), "w")?);
                let aa = match &a {
                    Some(x) => Some(items(ro(x), "a")?),
                    None => None,
                };
                let p = flat(ro(&parents), "parents")?;
                run!(py, core::decompose::angular_chain_into::<T>(ow, oa, qq, ww, aa, p, fr))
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
                m.add_function(wrap_pyfunction!(slerp_native, &m)?)?;
                m.add_function(wrap_pyfunction!(nlerp, &m)?)?;
                m.add_function(wrap_pyfunction!(lerp, &m)?)?;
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
                m.add_function(wrap_pyfunction!(rotate, &m)?)?;
                m.add_function(wrap_pyfunction!(from_euler_axes, &m)?)?;
                m.add_function(wrap_pyfunction!(check_axes, &m)?)?;
                m.add_function(wrap_pyfunction!(from_two_vectors, &m)?)?;
                m.add_function(wrap_pyfunction!(check_forward_axis, &m)?)?;
                m.add_function(wrap_pyfunction!(look_rotation, &m)?)?;
                m.add_function(wrap_pyfunction!(align_vectors, &m)?)?;
                m.add_function(wrap_pyfunction!(mean, &m)?)?;
                m.add_function(wrap_pyfunction!(swing_twist, &m)?)?;
                m.add_function(wrap_pyfunction!(heading, &m)?)?;
                m.add_function(wrap_pyfunction!(remove_heading, &m)?)?;
                m.add_function(wrap_pyfunction!(angular_chain, &m)?)?;
                crate::add_submodule(parent, &m)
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
