//! Two-bone IK (`slerp_core::ik`), added to the `_core.f64` and `_core.f32` submodules
//! (generated from one macro body, created by `kernels::register`, which must run first).
//! No maths here.

use pyo3::prelude::*;

macro_rules! ik_kernels {
    ($m:ident, $T:ty) => {
        pub mod $m {
            use numpy::PyArray2;
            use pyo3::prelude::*;
            use slerp_core::ik as core;

            use crate::errors::to_py;
            use crate::{items, items_mut, ro, rw};

            type T = $T;
            type A<'py> = Bound<'py, PyArray2<T>>;

            /// Deltas `(n, 4)` of the upper and lower bones into `upper`, `lower`.
            #[pyfunction]
            #[allow(clippy::too_many_arguments)]
            pub fn two_bone_ik(
                py: Python<'_>,
                upper: A<'_>,
                lower: A<'_>,
                root: A<'_>,
                mid: A<'_>,
                end: A<'_>,
                target: A<'_>,
                pole: A<'_>,
            ) -> PyResult<()> {
                let (u, l) = (
                    items_mut(rw(&upper), "upper")?,
                    items_mut(rw(&lower), "lower")?,
                );
                let (a, b, c) = (
                    items(ro(&root), "root")?,
                    items(ro(&mid), "mid")?,
                    items(ro(&end), "end")?,
                );
                let (t, p) = (items(ro(&target), "target")?, items(ro(&pole), "pole")?);
                py.detach(move || core::two_bone_ik_into::<T>(u, l, a, b, c, t, p))
                    .map_err(|e| to_py(py, e))
            }

            pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
                let m = parent.getattr(stringify!($m))?.cast_into::<PyModule>()?;
                m.add_function(wrap_pyfunction!(two_bone_ik, &m)?)?;
                Ok(())
            }
        }
    };
}

ik_kernels!(f64, f64);
ik_kernels!(f32, f32);

/// Add `two_bone_ik` to `_core.f64` / `_core.f32`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    self::f64::register(m)?;
    self::f32::register(m)?;
    Ok(())
}
