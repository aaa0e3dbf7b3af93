//! Rigid motions (`slerp_core::rigid`): the dual-quaternion kernels, added to the `_core.f64`
//! and `_core.f32` submodules (generated from one macro body), and `_core.RigidTrack`.
//!
//! Dual quaternions cross this boundary as `(n, 8)` arrays: **real part then dual part, each
//! x, y, z, w**. No maths here.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use slerp_core::rigid::{RigidMethod, RigidTrack as CoreRigidTrack};
use slerp_core::track::Extrapolate;

use crate::errors::to_py;
use crate::{flat, items, items_mut, ro, rw};

macro_rules! rigid_kernels {
    ($m:ident, $T:ty) => {
        pub mod $m {
            use numpy::{PyArray1, PyArray2, PyArray3};
            use pyo3::prelude::*;
            use slerp_core::rigid as core;

            use crate::errors::to_py;
            use crate::{flat, flat_mut, items, items_mut, ro, rw};

            type T = $T;
            type A<'py> = Bound<'py, PyArray2<T>>;
            type S<'py> = Bound<'py, PyArray1<T>>;
            type M<'py> = Bound<'py, PyArray3<T>>;

            macro_rules! run {
                ($py:ident, $e:expr) => {
                    $py.detach(move || $e).map_err(|e| to_py($py, e))
                };
            }

            fn path(py: Python<'_>, p: &str) -> PyResult<slerp_core::Path> {
                slerp_core::Path::parse(p).map_err(|e| to_py(py, e))
            }

            #[pyfunction]
            pub fn dq_from_rt(py: Python<'_>, out: A<'_>, r: A<'_>, t: A<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&r), "r")?, items(ro(&t), "t")?);
                run!(py, core::from_rt_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn dq_to_rt(py: Python<'_>, r: A<'_>, t: A<'_>, s: A<'_>) -> PyResult<()> {
                let (a, b, x) = (items_mut(rw(&r), "r")?, items_mut(rw(&t), "t")?, items(ro(&s), "s")?);
                run!(py, core::to_rt_into::<T>(a, b, x))
            }

            #[pyfunction]
            pub fn dq_multiply(py: Python<'_>, out: A<'_>, a: A<'_>, b: A<'_>) -> PyResult<()> {
                let (o, x, y) = (items_mut(rw(&out), "out")?, items(ro(&a), "a")?, items(ro(&b), "b")?);
                run!(py, core::multiply_into::<T>(o, x, y))
            }

            #[pyfunction]
            pub fn dq_unary(py: Python<'_>, op: &str, out: A<'_>, s: A<'_>) -> PyResult<()> {
                let (o, x) = (items_mut(rw(&out), "out")?, items(ro(&s), "s")?);
                let f: fn(&mut [[T; 8]], &[[T; 8]]) -> slerp_core::Result<()> = match op {
                    "conjugate" => core::conjugate_into::<T>,
                    "normalize" => core::normalize_into::<T>,
                    _ => return Err(pyo3::exceptions::PyValueError::new_err(format!("internal: unknown op {op:?}"))),
                };
                run!(py, f(o, x))
            }

            #[pyfunction]
            pub fn dq_check_unit(py: Python<'_>, s: A<'_>) -> PyResult<()> {
                let x = items(ro(&s), "s")?;
                run!(py, core::check_unit_dq::<T>("s", x))
            }

            #[pyfunction]
            pub fn dq_transform(py: Python<'_>, out: A<'_>, s: A<'_>, x: A<'_>, inverse: bool) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&s), "s")?, items(ro(&x), "x")?);
                run!(py, core::transform_into::<T>(o, a, b, inverse))
            }

            #[pyfunction]
            pub fn dq_from_matrix(py: Python<'_>, out: A<'_>, m: M<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, flat(ro(&m), "m")?);
                run!(py, core::from_matrix_into::<T>(o, a))
            }

            #[pyfunction]
            pub fn dq_as_matrix(py: Python<'_>, out: M<'_>, s: A<'_>) -> PyResult<()> {
                let (o, a) = (flat_mut(rw(&out), "out")?, items(ro(&s), "s")?);
                run!(py, core::as_matrix_into::<T>(o, a))
            }

            #[pyfunction]
            pub fn dq_as_exp_coords(py: Python<'_>, out: A<'_>, s: A<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&s), "s")?);
                run!(py, core::as_exp_coords_into::<T>(o, a))
            }

            #[pyfunction]
            pub fn dq_from_exp_coords(py: Python<'_>, out: A<'_>, x: A<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, items(ro(&x), "x")?);
                run!(py, core::from_exp_coords_into::<T>(o, a))
            }

            #[pyfunction]
            pub fn dq_power(py: Python<'_>, out: A<'_>, s: A<'_>, u: S<'_>) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&s), "s")?, flat(ro(&u), "u")?);
                run!(py, core::power_into::<T>(o, a, b))
            }

            #[pyfunction]
            pub fn sclerp(py: Python<'_>, out: A<'_>, s0: A<'_>, s1: A<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, u) = (items_mut(rw(&out), "out")?, items(ro(&s0), "s0")?, items(ro(&s1), "s1")?, flat(ro(&t), "t")?);
                run!(py, core::sclerp_into::<T>(o, a, b, u, p))
            }

            #[pyfunction]
            pub fn dlb(py: Python<'_>, out: A<'_>, s0: A<'_>, s1: A<'_>, t: S<'_>, path: &str) -> PyResult<()> {
                let p = self::path(py, path)?;
                let (o, a, b, u) = (items_mut(rw(&out), "out")?, items(ro(&s0), "s0")?, items(ro(&s1), "s1")?, flat(ro(&t), "t")?);
                run!(py, core::dlb_into::<T>(o, a, b, u, p))
            }

            #[pyfunction]
            pub fn dq_blend(py: Python<'_>, out: A<'_>, s: A<'_>, weights: S<'_>, len: usize) -> PyResult<()> {
                let (o, a, w) = (items_mut(rw(&out), "out")?, items(ro(&s), "s")?, flat(ro(&weights), "weights")?);
                run!(py, core::blend_into::<T>(o, a, w, len))
            }

            #[pyfunction]
            pub fn frames_multiply(py: Python<'_>, out: M<'_>, a: M<'_>, b: M<'_>) -> PyResult<()> {
                let (o, x, y) = (flat_mut(rw(&out), "out")?, flat(ro(&a), "a")?, flat(ro(&b), "b")?);
                run!(py, core::frames_multiply_into::<T>(o, x, y))
            }

            #[pyfunction]
            pub fn frames_as_exp_coords(py: Python<'_>, out: A<'_>, m: M<'_>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, flat(ro(&m), "m")?);
                run!(py, core::frames_as_exp_coords_into::<T>(o, a))
            }

            #[pyfunction]
            pub fn frames_apply(py: Python<'_>, out: A<'_>, m: M<'_>, x: A<'_>, inverse: bool) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, flat(ro(&m), "matrix")?, items(ro(&x), "x")?);
                run!(py, core::frames_apply_into::<T>(o, a, b, inverse))
            }

            /// Matrices `(n, d, d)` (d = 3 or 4) that are proper frames: positive determinant,
            /// and for d = 4 the last row exactly [0, 0, 0, 1].
            #[pyfunction]
            pub fn check_frames(py: Python<'_>, m: M<'_>) -> PyResult<()> {
                let dim = numpy::PyUntypedArrayMethods::shape(&m)[1];
                let a = flat(ro(&m), "matrix")?;
                run!(py, core::check_frames_into::<T>(a, dim))
            }

            pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
                let m = parent.getattr(stringify!($m))?.cast_into::<PyModule>()?;
                m.add_function(wrap_pyfunction!(dq_from_rt, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_to_rt, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_multiply, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_unary, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_check_unit, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_transform, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_from_matrix, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_as_matrix, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_as_exp_coords, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_from_exp_coords, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_power, &m)?)?;
                m.add_function(wrap_pyfunction!(sclerp, &m)?)?;
                m.add_function(wrap_pyfunction!(dlb, &m)?)?;
                m.add_function(wrap_pyfunction!(dq_blend, &m)?)?;
                m.add_function(wrap_pyfunction!(check_frames, &m)?)?;
                m.add_function(wrap_pyfunction!(frames_multiply, &m)?)?;
                m.add_function(wrap_pyfunction!(frames_apply, &m)?)?;
                m.add_function(wrap_pyfunction!(frames_as_exp_coords, &m)?)?;
                Ok(())
            }
        }
    };
}

rigid_kernels!(f64, f64);
rigid_kernels!(f32, f32);

/// `_core.RigidTrack`: a frozen handle on a core [`CoreRigidTrack`] (f64).
#[pyclass(frozen, module = "slerp._core")]
pub struct RigidTrack {
    inner: CoreRigidTrack,
}

#[pymethods]
impl RigidTrack {
    #[new]
    fn new(
        py: Python<'_>,
        times: Bound<'_, PyArray1<f64>>,
        keys: Bound<'_, PyArray2<f64>>,
        method: &str,
        extrapolate: &str,
    ) -> PyResult<Self> {
        let method = RigidMethod::parse(method).map_err(|e| to_py(py, e))?;
        let extrapolate = Extrapolate::parse(extrapolate).map_err(|e| to_py(py, e))?;
        let t = flat(ro(&times), "times")?;
        let k = items::<f64, 8>(ro(&keys), "keys")?;
        let inner = py
            .detach(|| CoreRigidTrack::new(t, k, method, extrapolate))
            .map_err(|e| to_py(py, e))?;
        Ok(RigidTrack { inner })
    }

    /// The keys as the track holds them (sign-aligned, normalised): a new (K, 8) array.
    #[getter]
    fn keys<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        use numpy::PyArrayMethods;
        let k = self.inner.keys();
        PyArray1::from_slice(py, k.as_flattened())
            .reshape([k.len(), 8])
            .expect("rows of 8")
    }

    /// Evaluate at the query times `t` into `out` (n, 8).
    fn eval(
        &self,
        py: Python<'_>,
        out: Bound<'_, PyArray2<f64>>,
        t: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<()> {
        let o = items_mut::<f64, 8>(rw(&out), "out")?;
        let q = flat(ro(&t), "t")?;
        py.detach(move || self.inner.eval_into(o, q))
            .map_err(|e| to_py(py, e))
    }
}

/// Add the rigid kernels to `_core.f64` / `_core.f32` (created by `kernels::register`, which
/// must run first) and `RigidTrack` to `_core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    self::f64::register(m)?;
    self::f32::register(m)?;
    m.add_class::<RigidTrack>()?;
    Ok(())
}
