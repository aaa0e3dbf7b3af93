//! `_core.shell_errors`, `_core.reduce_clip`, `_core.quantize_rotations`, `_core.reduce_angles`:
//! the simplification of `slerp_core::reduce` (the object-space metric, key selection,
//! quantisation; the angle metric of one rotation track).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use slerp_core::reduce::{self, AngleSettings, AngleTrack, PoseRef, Quantize, Role, Settings};
use slerp_core::skeleton::Skeleton as CoreSkeleton;
use slerp_core::track::Method;

use crate::errors::to_py;
use crate::{flat, items, items_mut, quats, ro};

type Pose<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

fn pose<'a>(p: &'a Pose<'_>) -> PyResult<PoseRef<'a>> {
    Ok(PoseRef {
        rotations: items::<f64, 4>(ro(&p.0), "rotations")?,
        translations: items::<f64, 3>(ro(&p.1), "translations")?,
        scales: items::<f64, 3>(ro(&p.2), "scales")?,
    })
}

fn skeleton(
    py: Python<'_>,
    names: Vec<String>,
    parents: &Bound<'_, PyArray1<i64>>,
) -> PyResult<CoreSkeleton> {
    let p = flat(ro(parents), "parents")?;
    CoreSkeleton::new(names, p, None, None, None).map_err(|e| to_py(py, e))
}

/// Per joint-sample (N = frames × joints), the largest object-space distance between the
/// reference's and the candidate's vertices (joint + 3 shell vertices).
#[pyfunction]
fn shell_errors<'py>(
    py: Python<'py>,
    names: Vec<String>,
    parents: Bound<'py, PyArray1<i64>>,
    reference: Pose<'py>,
    candidate: Pose<'py>,
    shell: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let sk = skeleton(py, names, &parents)?;
    let a = pose(&reference)?;
    let b = pose(&candidate)?;
    let out = crate::errors::zeros::<numpy::Ix1>(py, &[a.rotations.len()])?;
    {
        let mut w = out.readwrite();
        let o = w
            .as_slice_mut()
            .map_err(|_| pyo3::exceptions::PyValueError::new_err("internal: errors"))?;
        py.detach(|| reduce::shell_errors_into(&sk, a, b, shell, o))
            .map_err(|e| to_py(py, e))?;
    }
    Ok(out)
}

/// In- and out-tangents (K, 4) of a CUBICSPLINE channel.
type TangentsOut<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// One reduced channel: (joint, path index, kept frame indices (K,), values (K, 4),
/// tangents: None (linear) or (in, out) (K, 4) each, glTF CUBICSPLINE).
type ChannelOut<'py> = (
    usize,
    usize,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray2<f64>>,
    Option<TangentsOut<'py>>,
);

/// Reduce the channels with role 2 (0 rest, 1 kept, 2 reduced; roles (J, 3)) on the grid
/// `times`: (channels, errors (F·J,), rounds). `cubic`: channels may come back as glTF
/// CUBICSPLINE (with tangents) where that keeps fewer keys within the bound. `kept`: per
/// joint, how its kept rotation channel (role 1) is stored (None: `quantize`).
#[pyfunction]
#[pyo3(signature = (names, parents, times, reference, roles, tolerances, shell, refit, quantize, start, max_rounds=24, levers=true, full_rounds=3, cubic=false, prune=true, kept=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn reduce_clip<'py>(
    py: Python<'py>,
    names: Vec<String>,
    parents: Bound<'py, PyArray1<i64>>,
    times: Bound<'py, PyArray1<f64>>,
    reference: Pose<'py>,
    roles: Bound<'py, PyArray2<i64>>,
    tolerances: Bound<'py, PyArray1<f64>>,
    shell: f64,
    refit: bool,
    quantize: Option<&str>,
    start: f64,
    max_rounds: usize,
    levers: bool,
    full_rounds: usize,
    cubic: bool,
    prune: bool,
    kept: Option<Vec<Option<String>>>,
) -> PyResult<(Vec<ChannelOut<'py>>, Bound<'py, PyArray1<f64>>, usize)> {
    let sk = skeleton(py, names, &parents)?;
    let t = flat(ro(&times), "times")?;
    let p = pose(&reference)?;
    let rl = items::<i64, 3>(ro(&roles), "roles")?;
    let roles = rl
        .iter()
        .map(|r| {
            Ok([
                Role::from_code(r[0])?,
                Role::from_code(r[1])?,
                Role::from_code(r[2])?,
            ])
        })
        .collect::<slerp_core::error::Result<Vec<[Role; 3]>>>()
        .map_err(|e| to_py(py, e))?;
    debug_assert_eq!(reduce::MAX_ROUNDS, 24, "the signature's default");
    debug_assert_eq!(reduce::FULL_ROUNDS, 3, "the signature's default");
    let quantize = Quantize::parse(quantize).map_err(|e| to_py(py, e))?;
    let settings = Settings {
        shell,
        tolerances: flat(ro(&tolerances), "tolerances")?.to_vec(),
        refit,
        quantize,
        start,
        max_rounds,
        levers,
        full_rounds,
        cubic,
        prune,
        kept: kept
            .unwrap_or_default()
            .iter()
            .map(|q| {
                q.as_deref()
                    .map_or(Ok(quantize), |s| Quantize::parse(Some(s)))
            })
            .collect::<slerp_core::error::Result<Vec<Quantize>>>()
            .map_err(|e| to_py(py, e))?,
    };
    let out = py
        .detach(|| reduce::reduce(&sk, t, p, &roles, &settings))
        .map_err(|e| to_py(py, e))?;
    let channels = out
        .channels
        .into_iter()
        .map(|c| {
            let keys: Vec<i64> = c.keys.iter().map(|&k| k as i64).collect();
            let tangents = match c.tangents.as_ref() {
                Some((a, b)) => Some((quats(py, a)?, quats(py, b)?)),
                None => None,
            };
            Ok((
                c.joint,
                c.path,
                PyArray1::from_vec(py, keys),
                quats(py, &c.values)?,
                tangents,
            ))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let errors = crate::errors::array_from::<numpy::Ix1>(py, &out.errors, &[out.errors.len()])?;
    Ok((channels, errors, out.rounds))
}

/// Rotations (N, 4) as a glTF file stores them with `quantize` ("int16", "int8"), decoded.
#[pyfunction]
fn quantize_rotations<'py>(
    py: Python<'py>,
    rotations: Bound<'py, PyArray2<f64>>,
    quantize: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let q = Quantize::parse(Some(quantize)).map_err(|e| to_py(py, e))?;
    let r = items::<f64, 4>(ro(&rotations), "rotations")?;
    let out = crate::errors::zeros::<numpy::Ix2>(py, &[r.len(), 4])?;
    {
        let mut w = out.readwrite();
        let o = items_mut::<f64, 4>(w.as_slice_mut(), "out")?;
        q.apply_into(o, r).map_err(|e| to_py(py, e))?;
    }
    Ok(out)
}

/// The angle-mode reduction of one rotation track (N frames, strictly increasing `times`, unit
/// `rotations` (N, 4)) played by `method` within `tolerance` radians at every frame (`held`:
/// a step measured just before each frame too): (kept frame indices (K,), the error at every
/// frame (N,), rounds).
#[pyfunction]
#[pyo3(signature = (times, rotations, tolerance, method, held=false, passes=64))]
#[allow(clippy::type_complexity)]
fn reduce_angles<'py>(
    py: Python<'py>,
    times: Bound<'py, PyArray1<f64>>,
    rotations: Bound<'py, PyArray2<f64>>,
    tolerance: f64,
    method: &str,
    held: bool,
    passes: usize,
) -> PyResult<(Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<f64>>, usize)> {
    debug_assert_eq!(reduce::ANGLE_PASSES, 64, "the signature's default");
    let method = Method::parse(method, None, None).map_err(|e| to_py(py, e))?;
    let track = AngleTrack {
        times: flat(ro(&times), "times")?,
        rotations: items::<f64, 4>(ro(&rotations), "rotations")?,
    };
    let settings = AngleSettings {
        tolerance,
        method,
        held,
        passes,
    };
    let mut out = py
        .detach(|| reduce::reduce_angles(&[track], &settings))
        .map_err(|e| to_py(py, e))?;
    let r = out.pop().ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err("internal: reduce_angles returned no track")
    })?;
    let keys: Vec<i64> = r.keys.iter().map(|&k| k as i64).collect();
    Ok((
        PyArray1::from_vec(py, keys),
        PyArray1::from_vec(py, r.errors),
        r.rounds,
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(shell_errors, m)?)?;
    m.add_function(wrap_pyfunction!(reduce_clip, m)?)?;
    m.add_function(wrap_pyfunction!(quantize_rotations, m)?)?;
    m.add_function(wrap_pyfunction!(reduce_angles, m)?)?;
    Ok(())
}
