//! scipy's conventions (`slerp_core::scipy_compat`) for the `slerp.scipy` façade, added to the
//! `_core.f64` and `_core.f32` submodules as `scipy_*`. No maths here.

macro_rules! compat_kernels {
    ($m:ident, $T:ty) => {
        pub mod $m {
            use numpy::{PyArray2, PyArray3};
            use pyo3::prelude::*;
            use slerp_core::scipy_compat as core;

            use crate::errors::to_py;
            use crate::{flat, flat_mut, items, items_mut, ro, rw};

            type T = $T;

            macro_rules! run {
                ($py:ident, $e:expr) => {
                    $py.detach(move || $e).map_err(|e| to_py($py, e))
                };
            }

            /// Rotation matrices (n, 3, 3) of unit quaternions, scipy's homogeneous form.
            #[pyfunction]
            pub fn scipy_as_matrix(py: Python<'_>, out: Bound<'_, PyArray3<T>>, q: Bound<'_, PyArray2<T>>) -> PyResult<()> {
                let (o, a) = (flat_mut(rw(&out), "out")?, items(ro(&q), "q")?);
                run!(py, core::as_matrix_into::<T>(o, a))
            }

            /// Quaternions (scipy's sign) of the rotations nearest to matrices (n, 3, 3).
            #[pyfunction]
            pub fn scipy_from_matrix(py: Python<'_>, out: Bound<'_, PyArray2<T>>, m: Bound<'_, PyArray3<T>>) -> PyResult<()> {
                let (o, a) = (items_mut(rw(&out), "out")?, flat(ro(&m), "matrix")?);
                run!(py, core::from_matrix_into::<T>(o, a))
            }

            /// `normalize(p q)`.
            #[pyfunction]
            pub fn scipy_compose(py: Python<'_>, out: Bound<'_, PyArray2<T>>, p: Bound<'_, PyArray2<T>>, q: Bound<'_, PyArray2<T>>) -> PyResult<()> {
                let (o, a, b) = (items_mut(rw(&out), "out")?, items(ro(&p), "p")?, items(ro(&q), "q")?);
                run!(py, core::compose_into::<T>(o, a, b))
            }

            pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
                let m = parent.getattr(stringify!($m))?.cast_into::<PyModule>()?;
                m.add_function(wrap_pyfunction!(scipy_as_matrix, &m)?)?;
                m.add_function(wrap_pyfunction!(scipy_from_matrix, &m)?)?;
                m.add_function(wrap_pyfunction!(scipy_compose, &m)?)?;
                Ok(())
            }
        }
    };
}

compat_kernels!(f64, f64);
compat_kernels!(f32, f32);

/// Add the kernels to `_core.f64` / `_core.f32` (created by `kernels::register`, which must
/// run first).
pub fn register(m: &pyo3::Bound<'_, pyo3::types::PyModule>) -> pyo3::PyResult<()> {
    self::f64::register(m)?;
    self::f32::register(m)?;
    Ok(())
}
