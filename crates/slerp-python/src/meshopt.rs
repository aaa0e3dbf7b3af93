//! `_core.meshopt_*`: meshoptimizer's codecs (`slerp_core::codec::meshopt`), bytes in and out,
//! one core call each, the GIL released.

use crate::errors::to_py;
use crate::{flat, ro};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use slerp_core::codec::meshopt::{self as mo, Filter, Mode};

/// Decode one EXT/KHR_meshopt_compression stream: `count` elements of `stride` bytes.
#[pyfunction]
fn meshopt_decode<'py>(
    py: Python<'py>,
    data: &[u8],
    count: usize,
    stride: usize,
    mode: &str,
    filter: &str,
) -> PyResult<Bound<'py, PyBytes>> {
    let mode = Mode::parse(mode).map_err(|e| to_py(py, e))?;
    let filter = Filter::parse(filter).map_err(|e| to_py(py, e))?;
    let out = py
        .detach(|| mo::decode(data, count, stride, mode, filter))
        .map_err(|e| to_py(py, e))?;
    Ok(PyBytes::new(py, &out))
}

/// The vertex codec (ATTRIBUTES) of `data`, elements of `stride` bytes, at `version`.
#[pyfunction]
fn meshopt_encode<'py>(
    py: Python<'py>,
    data: &[u8],
    stride: usize,
    version: i32,
) -> PyResult<Bound<'py, PyBytes>> {
    let out = py
        .detach(|| mo::encode_attributes(data, stride, version))
        .map_err(|e| to_py(py, e))?;
    Ok(PyBytes::new(py, &out))
}

/// The quaternion filter's int16 components (little-endian bytes, 8 per quaternion) of the
/// `(n, 4)` float64 quaternions `q`, `bits` bits per component.
#[pyfunction]
fn meshopt_encode_quaternions<'py>(
    py: Python<'py>,
    q: &Bound<'py, numpy::PyArray2<f64>>,
    bits: u32,
) -> PyResult<Bound<'py, PyBytes>> {
    let q = flat(ro(q), "q")?;
    let out = py
        .detach(|| mo::encode_quaternions(q, bits))
        .map_err(|e| to_py(py, e))?;
    let bytes: Vec<u8> = out.iter().flat_map(|c| c.to_le_bytes()).collect();
    Ok(PyBytes::new(py, &bytes))
}

/// The vertex codec version of a stream's header (None: not a vertex stream).
#[pyfunction]
fn meshopt_vertex_version(data: &[u8]) -> Option<i32> {
    mo::vertex_version(data)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(meshopt_decode, m)?)?;
    m.add_function(wrap_pyfunction!(meshopt_encode, m)?)?;
    m.add_function(wrap_pyfunction!(meshopt_encode_quaternions, m)?)?;
    m.add_function(wrap_pyfunction!(meshopt_vertex_version, m)?)?;
    Ok(())
}
