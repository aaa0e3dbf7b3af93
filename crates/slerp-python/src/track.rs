//! `_core.Track`: a frozen handle on a core [`slerp_core::track::Track`] (f64 inside).

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use slerp_core::controls::{Placement, Tcb};
use slerp_core::euler::EulerSeq;
use slerp_core::track::{Extrapolate, Method, Track as CoreTrack};

use crate::errors::to_py;
use crate::{flat, flat_mut, items, items_mut, quats, ro, rw};

#[pyclass(frozen, module = "slerp._core")]
pub struct Track {
    inner: CoreTrack,
}

/// A Kochanek–Bartels parameter as a slice (empty when not given: 0 at every key).
fn per_key<'a>(a: Option<&'a Bound<'_, PyArray1<f64>>>, name: &str) -> PyResult<&'a [f64]> {
    match a {
        Some(x) => flat(ro(x), name),
        None => Ok(&[]),
    }
}

#[pymethods]
impl Track {
    #[new]
    #[pyo3(signature = (times, keys, method, extrapolate, placement=None, seq=None, euler=None, in_tangents=None, out_tangents=None, tension=None, continuity=None, bias=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        times: Bound<'_, PyArray1<f64>>,
        keys: Bound<'_, PyArray2<f64>>,
        method: &str,
        extrapolate: &str,
        placement: Option<&str>,
        seq: Option<&str>,
        euler: Option<Bound<'_, PyArray2<f64>>>,
        in_tangents: Option<Bound<'_, PyArray2<f64>>>,
        out_tangents: Option<Bound<'_, PyArray2<f64>>>,
        tension: Option<Bound<'_, PyArray1<f64>>>,
        continuity: Option<Bound<'_, PyArray1<f64>>>,
        bias: Option<Bound<'_, PyArray1<f64>>>,
    ) -> PyResult<Self> {
        let e = |r| to_py(py, r);
        let placement = placement.map(Placement::parse).transpose().map_err(e)?;
        let seq = seq
            .map(EulerSeq::parse)
            .transpose()
            .map_err(|r| to_py(py, r))?;
        let method = Method::parse(method, placement, seq).map_err(|r| to_py(py, r))?;
        let extrapolate = Extrapolate::parse(extrapolate).map_err(|r| to_py(py, r))?;
        let t = flat(ro(&times), "times")?;
        let k = items::<f64, 4>(ro(&keys), "keys")?;
        let ang = match &euler {
            Some(a) => Some(items::<f64, 3>(ro(a), "angles")?),
            None => None,
        };
        let ins = match &in_tangents {
            Some(a) => Some(items::<f64, 4>(ro(a), "in_tangents")?),
            None => None,
        };
        let outs = match &out_tangents {
            Some(a) => Some(items::<f64, 4>(ro(a), "out_tangents")?),
            None => None,
        };
        let tangents = match (ins, outs) {
            (Some(a), Some(b)) => Some((a, b)),
            (None, None) => None,
            (a, _) => {
                let (given, missing) = if a.is_some() {
                    ("in_tangents", "out_tangents")
                } else {
                    ("out_tangents", "in_tangents")
                };
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "{given} given without {missing}: method 'cubicspline' needs both"
                )));
            }
        };
        let tcb = Tcb {
            tension: per_key(tension.as_ref(), "tension")?,
            continuity: per_key(continuity.as_ref(), "continuity")?,
            bias: per_key(bias.as_ref(), "bias")?,
        };
        let inner = py
            .detach(|| {
                if tcb.is_default() {
                    CoreTrack::with_tangents(t, k, method, extrapolate, ang, tangents)
                } else {
                    CoreTrack::with_tcb(t, k, method, extrapolate, tcb)
                }
            })
            .map_err(|r| to_py(py, r))?;
        Ok(Track { inner })
    }

    fn eval(
        &self,
        py: Python<'_>,
        out: Bound<'_, PyArray2<f64>>,
        t: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<()> {
        let o = items_mut::<f64, 4>(rw(&out), "out")?;
        let tt = flat(ro(&t), "t")?;
        py.detach(|| self.inner.eval_into(o, tt))
            .map_err(|r| to_py(py, r))
    }

    #[pyo3(signature = (omega, alpha, t))]
    fn angular(
        &self,
        py: Python<'_>,
        omega: Bound<'_, PyArray2<f64>>,
        alpha: Option<Bound<'_, PyArray2<f64>>>,
        t: Bound<'_, PyArray1<f64>>,
    ) -> PyResult<()> {
        let w = items_mut::<f64, 3>(rw(&omega), "omega")?;
        let a = match alpha.as_ref() {
            Some(x) => Some(items_mut::<f64, 3>(rw(x), "alpha")?),
            None => None,
        };
        let tt = flat(ro(&t), "t")?;
        py.detach(|| self.inner.angular_into(w, a, tt))
            .map_err(|r| to_py(py, r))
    }

    #[getter]
    fn keys<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        quats(py, self.inner.keys())
    }

    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let t = self.inner.times();
        crate::errors::array_from::<numpy::Ix1>(py, t, &[t.len()])
    }

    #[getter]
    fn controls_a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        quats(py, self.inner.controls_a())
    }

    #[getter]
    fn controls_b<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        quats(py, self.inner.controls_b())
    }
}

/// Frame counts per interval (see `slerp_core::series::allocate_frames`).
#[pyfunction]
pub fn allocate_frames(
    py: Python<'_>,
    keys: Bound<'_, PyArray2<f64>>,
    total: u64,
) -> PyResult<Vec<u64>> {
    let k = items::<f64, 4>(ro(&keys), "rotations")?;
    py.detach(|| slerp_core::series::allocate_frames_for(k, total))
        .map_err(|r| to_py(py, r))
}

/// V(q_i) along series of `len` samples.
#[pyfunction]
pub fn local_speed(
    py: Python<'_>,
    out: Bound<'_, PyArray1<f64>>,
    q: Bound<'_, PyArray2<f64>>,
    len: usize,
) -> PyResult<()> {
    let o = flat_mut(rw(&out), "out")?;
    let s = items::<f64, 4>(ro(&q), "samples")?;
    py.detach(|| slerp_core::series::local_speed_into(o, s, len))
        .map_err(|r| to_py(py, r))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Track>()?;
    m.add_function(wrap_pyfunction!(allocate_frames, m)?)?;
    m.add_function(wrap_pyfunction!(local_speed, m)?)?;
    Ok(())
}
