//! `_core.Skeleton`, `_core.Clip` and the pose kernels (forward kinematics, blend): frozen
//! handles on the core types of `slerp_core::{skeleton, clip, fk}`, f64 inside.

use std::sync::{Arc, Mutex};

use numpy::{
    Ix2, IxDyn, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyFloat;
use slerp_core::clip::{
    cubicspline_rotation_track, Clip as CoreClip, Cursors, JointChannels, RotChannel as CoreRot,
    Sampler,
};
use slerp_core::controls::Placement;
use slerp_core::euler::EulerSeq;
use slerp_core::skeleton::{order_joints as core_order, Skeleton as CoreSkeleton};
use slerp_core::track::{Extrapolate, Method, Track as CoreTrack};
use slerp_core::vtrack::{VecInterp, VecTrack};

use crate::errors::{new_array, to_py, zeros, InvalidArgumentError};
use crate::{flat, items, items_mut, ro, rw};

fn internal(what: &str) -> PyErr {
    PyValueError::new_err(format!("internal: {what}"))
}

fn opt_items<'a, const N: usize>(
    a: &'a Option<Bound<'_, PyArray2<f64>>>,
    name: &str,
) -> PyResult<Option<&'a [[f64; N]]>> {
    match a {
        Some(x) => Ok(Some(items::<f64, N>(ro(x), name)?)),
        None => Ok(None),
    }
}

#[pyclass(frozen, module = "slerp._core")]
pub struct Skeleton {
    inner: Arc<CoreSkeleton>,
}

#[pymethods]
impl Skeleton {
    #[new]
    #[pyo3(signature = (names, parents, translations=None, rotations=None, scales=None))]
    fn new(
        py: Python<'_>,
        names: Vec<String>,
        parents: Bound<'_, PyArray1<i64>>,
        translations: Option<Bound<'_, PyArray2<f64>>>,
        rotations: Option<Bound<'_, PyArray2<f64>>>,
        scales: Option<Bound<'_, PyArray2<f64>>>,
    ) -> PyResult<Self> {
        let p = flat(ro(&parents), "parents")?;
        let t = opt_items::<3>(&translations, "translations")?;
        let r = opt_items::<4>(&rotations, "rotations")?;
        let s = opt_items::<3>(&scales, "scales")?;
        let inner = CoreSkeleton::new(names, p, t, r, s).map_err(|e| to_py(py, e))?;
        Ok(Skeleton {
            inner: Arc::new(inner),
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

/// Stable parents-first order of joints given in any order (see `order_joints`).
#[pyfunction]
fn order_joints(py: Python<'_>, names: Vec<String>, parents: Vec<i64>) -> PyResult<Vec<usize>> {
    core_order(&names, &parents).map_err(|e| to_py(py, e))
}

/// A rotation channel under construction (a track or one key).
#[pyclass(frozen, module = "slerp._core")]
pub struct RotChannel {
    inner: CoreRot,
}

/// A rotation channel: `times` (K,), `keys` (K, 4); K = 1 gives a constant channel.
#[pyfunction]
#[pyo3(signature = (times, keys, method, placement=None, seq=None, in_tangents=None, out_tangents=None))]
#[allow(clippy::too_many_arguments)]
fn rotation_channel(
    py: Python<'_>,
    times: Bound<'_, PyArray1<f64>>,
    keys: Bound<'_, PyArray2<f64>>,
    method: &str,
    placement: Option<&str>,
    seq: Option<&str>,
    in_tangents: Option<Bound<'_, PyArray2<f64>>>,
    out_tangents: Option<Bound<'_, PyArray2<f64>>>,
) -> PyResult<RotChannel> {
    let e = |r| to_py(py, r);
    let t = flat(ro(&times), "times")?;
    let k = items::<f64, 4>(ro(&keys), "rotations")?;
    if method == "cubicspline" {
        let a = opt_items::<4>(&in_tangents, "in_tangents")?.unwrap_or(&[]);
        let b = opt_items::<4>(&out_tangents, "out_tangents")?.unwrap_or(&[]);
        let tr = cubicspline_rotation_track(t, k, a, b).map_err(e)?;
        return Ok(RotChannel {
            inner: CoreRot::Track(Arc::new(tr)),
        });
    }
    let placement = placement.map(Placement::parse).transpose().map_err(e)?;
    let seq = seq.map(EulerSeq::parse).transpose().map_err(e)?;
    let m = Method::parse(method, placement, seq).map_err(e)?;
    if t.len() == 1 && k.len() == 1 {
        // one key: a constant (validated like a track's keys)
        slerp_core::batch::check_finite::<f64>("times", t).map_err(e)?;
        slerp_core::batch::check_unit::<f64>("rotations", k).map_err(e)?;
        return Ok(RotChannel {
            inner: CoreRot::Const(t[0], k[0]),
        });
    }
    let tr = CoreTrack::new(t, k, m, Extrapolate::Clamp, None).map_err(e)?;
    Ok(RotChannel {
        inner: CoreRot::Track(Arc::new(tr)),
    })
}

#[pyclass(frozen, module = "slerp._core")]
pub struct VecChannel {
    inner: VecTrack,
}

/// A translation or scale channel.
#[pyfunction]
#[pyo3(signature = (times, values, interpolation, in_tangents=None, out_tangents=None))]
fn vector_channel(
    py: Python<'_>,
    times: Bound<'_, PyArray1<f64>>,
    values: Bound<'_, PyArray2<f64>>,
    interpolation: &str,
    in_tangents: Option<Bound<'_, PyArray2<f64>>>,
    out_tangents: Option<Bound<'_, PyArray2<f64>>>,
) -> PyResult<VecChannel> {
    let e = |r| to_py(py, r);
    let interp = VecInterp::parse(interpolation).map_err(e)?;
    let t = flat(ro(&times), "times")?;
    let v = items::<f64, 3>(ro(&values), "values")?;
    let a = opt_items::<3>(&in_tangents, "in_tangents")?;
    let b = opt_items::<3>(&out_tangents, "out_tangents")?;
    let tan = match (a, b) {
        (Some(a), Some(b)) => Some((a, b)),
        (None, None) => None,
        _ => {
            return Err(to_py(
                py,
                slerp_core::CoreError::InvalidArgument {
                    arg: "in_tangents",
                    what: "and out_tangents must be given together".into(),
                },
            ))
        }
    };
    let inner = VecTrack::new(t, v, interp, tan).map_err(e)?;
    Ok(VecChannel { inner })
}

/// A prepared sampler for one (method, extrapolate) choice (a handful per clip at most).
struct SamplerEntry {
    method: Option<String>,
    extrapolate: String,
    sampler: Arc<Sampler>,
}

#[pyclass(frozen, module = "slerp._core")]
pub struct Clip {
    inner: Arc<CoreClip>,
    samplers: Mutex<Vec<SamplerEntry>>,
    /// the sampler of (each channel's own method, clamp): the playback path's
    default: Arc<Sampler>,
    /// the playback path's channel cursors (a hint kept between calls)
    cursors: Mutex<Cursors>,
}

/// Check that `names` are the option names the core parses (the options test).
#[pyfunction]
fn parse_vector_interpolation(py: Python<'_>, name: &str) -> PyResult<()> {
    VecInterp::parse(name).map(|_| ()).map_err(|e| to_py(py, e))
}

fn sampler_error(py: Python<'_>, j: usize, e: slerp_core::CoreError) -> PyErr {
    let err = to_py(py, e);
    let _ = err.value(py).setattr("joint", j);
    err
}

impl Clip {
    /// The playback path's one pose at `t` into `ro`, `to`, `so` (J items each), with the
    /// clip's cursors (fresh ones, the same values, when another thread holds them).
    fn write_one(
        &self,
        t: f64,
        ro: &mut [[f64; 4]],
        to: &mut [[f64; 3]],
        so: &mut [[f64; 3]],
    ) -> slerp_core::Result<()> {
        match self.cursors.try_lock() {
            Ok(mut cur) => self.inner.sample_at(&self.default, t, &mut cur, ro, to, so),
            Err(_) => {
                let mut cur = Cursors::new(self.inner.skeleton().len());
                self.inner.sample_at(&self.default, t, &mut cur, ro, to, so)
            }
        }
    }

    fn sampler(
        &self,
        py: Python<'_>,
        method: Option<&str>,
        extrapolate: &str,
    ) -> PyResult<Arc<Sampler>> {
        {
            let cache = self.samplers.lock().map_err(|_| internal("lock"))?;
            let hit = cache
                .iter()
                .find(|e| e.method.as_deref() == method && e.extrapolate == extrapolate);
            if let Some(e) = hit {
                return Ok(e.sampler.clone());
            }
        }
        let ex = Extrapolate::parse(extrapolate).map_err(|e| to_py(py, e))?;
        let m = method
            .map(|m| Method::parse(m, None, None))
            .transpose()
            .map_err(|e| to_py(py, e))?;
        let s = Arc::new(
            self.inner
                .sampler(m, ex)
                .map_err(|(j, e)| sampler_error(py, j, e))?,
        );
        self.samplers
            .lock()
            .map_err(|_| internal("lock"))?
            .push(SamplerEntry {
                method: method.map(str::to_string),
                extrapolate: extrapolate.to_string(),
                sampler: s.clone(),
            });
        Ok(s)
    }
}

type PoseArrays<'py> = (
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
);

/// One pose: (rotations (J, 4), translations (J, 3), scales (J, 3)).
type Pose2<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

#[pymethods]
impl Clip {
    #[new]
    fn new(
        py: Python<'_>,
        skeleton: &Skeleton,
        name: String,
        rotations: Vec<Option<PyRef<'_, RotChannel>>>,
        translations: Vec<Option<PyRef<'_, VecChannel>>>,
        scales: Vec<Option<PyRef<'_, VecChannel>>>,
    ) -> PyResult<Self> {
        let n = skeleton.inner.len();
        if rotations.len() != n || translations.len() != n || scales.len() != n {
            return Err(internal("one channel slot per joint"));
        }
        let channels = (0..n)
            .map(|j| JointChannels {
                rotation: rotations[j].as_ref().map(|c| c.inner.clone()),
                translation: translations[j].as_ref().map(|c| c.inner.clone()),
                scale: scales[j].as_ref().map(|c| c.inner.clone()),
            })
            .collect();
        let inner =
            CoreClip::new(skeleton.inner.clone(), name, channels).map_err(|e| to_py(py, e))?;
        let default = Arc::new(
            inner
                .sampler(None, Extrapolate::Clamp)
                .map_err(|(j, e)| sampler_error(py, j, e))?,
        );
        Ok(Clip {
            inner: Arc::new(inner),
            samplers: Mutex::new(Vec::new()),
            default,
            cursors: Mutex::new(Cursors::new(n)),
        })
    }

    #[getter]
    fn start(&self) -> f64 {
        self.inner.start()
    }

    #[getter]
    fn end(&self) -> f64 {
        self.inner.end()
    }

    /// One pose at time `t` with each channel's own method, clamped (the playback path:
    /// channel cursors kept between calls). Returns (rotations (J, 4), translations (J, 3),
    /// scales (J, 3)), bit for bit what `sample` gives.
    fn sample_one<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Pose2<'py>> {
        let nj = self.inner.skeleton().len();
        // SAFETY: new arrays, fully written below before they are returned (on error they are
        // dropped unread).
        let (r, tr, sc) = unsafe {
            (
                new_array::<Ix2>(py, &[nj, 4])?,
                new_array::<Ix2>(py, &[nj, 3])?,
                new_array::<Ix2>(py, &[nj, 3])?,
            )
        };
        {
            // SAFETY: the three arrays are new, C-contiguous and referenced nowhere else.
            let (ro, to, so) = unsafe {
                (
                    items_mut::<f64, 4>(r.as_slice_mut(), "rotations")?,
                    items_mut::<f64, 3>(tr.as_slice_mut(), "translations")?,
                    items_mut::<f64, 3>(sc.as_slice_mut(), "scales")?,
                )
            };
            self.write_one(t, ro, to, so).map_err(|e| to_py(py, e))?;
        }
        Ok((r, tr, sc))
    }

    /// `sample_one(t)` written into the caller's arrays (a reused `Pose`: playback without an
    /// allocation per frame, the checks included): rotations (J, 4), translations (J, 3),
    /// scales (J, 3), each an exact float64 numpy array, C-contiguous, writeable, not
    /// overlapping the others; else the error `_out_arrays` of clip.py raises for it.
    fn sample_one_into(
        &self,
        py: Python<'_>,
        t: f64,
        rotations: &Bound<'_, PyAny>,
        translations: &Bound<'_, PyAny>,
        scales: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let nj = self.inner.skeleton().len();
        let r = out_array(rotations, "rotations", nj, 4)?;
        let tr = out_array(translations, "translations", nj, 3)?;
        let sc = out_array(scales, "scales", nj, 3)?;
        let span = |a: &Bound<'_, PyArray2<f64>>| {
            let p = a.data() as usize;
            (p, p + a.len() * std::mem::size_of::<f64>())
        };
        let (x, y, z) = (span(&r), span(&tr), span(&sc));
        let meet = |a: (usize, usize), b: (usize, usize)| a.0 < b.1 && b.0 < a.1;
        if meet(x, y) || meet(x, z) || meet(y, z) {
            return Err(InvalidArgumentError::new_err(
                "out's rotations, translations and scales must not overlap",
            ));
        }
        let ro = items_mut::<f64, 4>(rw(&r), "rotations")?;
        let to = items_mut::<f64, 3>(rw(&tr), "translations")?;
        let so = items_mut::<f64, 3>(rw(&sc), "scales")?;
        self.write_one(t, ro, to, so).map_err(|e| to_py(py, e))
    }

    /// Sample all joints at `t` (a Python float: shapes (J, ·); a 1-D float64 array of M
    /// times: (M, J, ·)). Returns (rotations, translations, scales).
    #[pyo3(signature = (t, method=None, extrapolate="clamp"))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        method: Option<&str>,
        extrapolate: &str,
    ) -> PyResult<PoseArrays<'py>> {
        let sampler = self.sampler(py, method, extrapolate)?;
        let nj = self.inner.skeleton().len();
        let one;
        let arr;
        let (ts, lead): (&[f64], Vec<usize>) = if let Ok(v) = t.cast::<PyFloat>() {
            one = [v.value()];
            (&one, vec![])
        } else {
            let a = t
                .cast::<PyArray1<f64>>()
                .map_err(|_| internal("t must be a float or a 1-D float64 array"))?;
            arr = a;
            let s = flat(ro(arr), "t")?;
            (s, vec![s.len()])
        };
        let shape = |k: usize| {
            let mut s = lead.clone();
            s.extend([nj, k]);
            s
        };
        // SAFETY: new arrays, fully written below before they are returned (on error they are
        // dropped unread).
        let (r, tr, sc) = unsafe {
            (
                new_array::<IxDyn>(py, &shape(4))?,
                new_array::<IxDyn>(py, &shape(3))?,
                new_array::<IxDyn>(py, &shape(3))?,
            )
        };
        {
            // SAFETY: the three arrays are new, C-contiguous and referenced nowhere else; the
            // GIL is held or, while detached, no Python code can reach them.
            let (ro, to, so) = unsafe {
                (
                    items_mut::<f64, 4>(r.as_slice_mut(), "rotations")?,
                    items_mut::<f64, 3>(tr.as_slice_mut(), "translations")?,
                    items_mut::<f64, 3>(sc.as_slice_mut(), "scales")?,
                )
            };
            let inner = &self.inner;
            let res = if ts.len() * nj < 4096 {
                inner.sample_into(&sampler, ts, ro, to, so)
            } else {
                py.detach(|| inner.sample_into(&sampler, ts, ro, to, so))
            };
            res.map_err(|e| to_py(py, e))?;
        }
        Ok((r, tr, sc))
    }
}

/// A pose's three flat slices.
type PoseSlices<'a> = (&'a [[f64; 4]], &'a [[f64; 3]], &'a [[f64; 3]]);

fn pose_items<'a>(
    r: &'a Bound<'_, PyArray2<f64>>,
    t: &'a Bound<'_, PyArray2<f64>>,
    s: &'a Bound<'_, PyArray2<f64>>,
) -> PyResult<PoseSlices<'a>> {
    Ok((
        items::<f64, 4>(ro(r), "rotations")?,
        items::<f64, 3>(ro(t), "translations")?,
        items::<f64, 3>(ro(s), "scales")?,
    ))
}

/// Forward kinematics of (N, ·) poses (N = frames × joints): (world_rotations (N, 4),
/// world_positions (N, 3), matrices (N, 16) or None).
#[pyfunction]
#[pyo3(signature = (skeleton, rotations, translations, scales, matrices=false))]
#[allow(clippy::type_complexity)]
fn forward_kinematics<'py>(
    py: Python<'py>,
    skeleton: &Skeleton,
    rotations: Bound<'py, PyArray2<f64>>,
    translations: Bound<'py, PyArray2<f64>>,
    scales: Bound<'py, PyArray2<f64>>,
    matrices: bool,
) -> PyResult<(
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Option<Bound<'py, PyArrayDyn<f64>>>,
)> {
    let (r, t, s) = pose_items(&rotations, &translations, &scales)?;
    let n = r.len();
    // SAFETY (uninitialised arrays): every item is written by the core on success; on error
    // the arrays are dropped unread.
    let wr = unsafe { new_array::<IxDyn>(py, &[n, 4])? };
    let wp = unsafe { new_array::<IxDyn>(py, &[n, 3])? };
    let wm = match matrices {
        true => Some(unsafe { new_array::<IxDyn>(py, &[n, 16])? }),
        false => None,
    };
    {
        let mut a = wr.readwrite();
        let mut b = wp.readwrite();
        let mut c = wm.as_ref().map(|m| m.readwrite());
        let ro = items_mut::<f64, 4>(a.as_slice_mut(), "world_rotations")?;
        let po = items_mut::<f64, 3>(b.as_slice_mut(), "world_positions")?;
        let mo = match c.as_mut() {
            Some(m) => Some(items_mut::<f64, 16>(m.as_slice_mut(), "matrices")?),
            None => None,
        };
        let sk = &skeleton.inner;
        py.detach(|| slerp_core::fk::forward_kinematics_into(sk, r, t, s, ro, po, mo))
            .map_err(|e| to_py(py, e))?;
    }
    Ok((wr, wp, wm))
}

/// Blend two (N, ·) poses with N or 1 weights and an optional N- or 1-flag mask.
#[pyfunction]
#[pyo3(signature = (a, b, weight, mask=None))]
#[allow(clippy::type_complexity)]
fn blend<'py>(
    py: Python<'py>,
    a: (
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    ),
    b: (
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    ),
    weight: Bound<'py, PyArray1<f64>>,
    mask: Option<Bound<'py, PyArray1<bool>>>,
) -> PyResult<PoseArrays<'py>> {
    let pa = pose_items(&a.0, &a.1, &a.2)?;
    let pb = pose_items(&b.0, &b.1, &b.2)?;
    let w = flat(ro(&weight), "weight")?;
    let m = match &mask {
        Some(m) => Some(flat(ro(m), "mask")?),
        None => None,
    };
    let n = pa.0.len();
    let r = zeros::<IxDyn>(py, &[n, 4])?;
    let t = zeros::<IxDyn>(py, &[n, 3])?;
    let s = zeros::<IxDyn>(py, &[n, 3])?;
    {
        let mut rw = r.readwrite();
        let mut tw = t.readwrite();
        let mut sw = s.readwrite();
        let ro = items_mut::<f64, 4>(rw.as_slice_mut(), "rotations")?;
        let to = items_mut::<f64, 3>(tw.as_slice_mut(), "translations")?;
        let so = items_mut::<f64, 3>(sw.as_slice_mut(), "scales")?;
        py.detach(|| slerp_core::fk::blend_into(pa, pb, w, m, ro, to, so))
            .map_err(|e| to_py(py, e))?;
    }
    Ok((r, t, s))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Skeleton>()?;
    m.add_class::<Clip>()?;
    m.add_class::<RotChannel>()?;
    m.add_class::<VecChannel>()?;
    m.add_function(wrap_pyfunction!(order_joints, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_channel, m)?)?;
    m.add_function(wrap_pyfunction!(vector_channel, m)?)?;
    m.add_function(wrap_pyfunction!(parse_vector_interpolation, m)?)?;
    m.add_function(wrap_pyfunction!(forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(blend, m)?)?;
    Ok(())
}

/// An `out=` pose's array `out.<name>`: an exact float64 numpy array of shape (J, `k`),
/// writeable and C-contiguous, read without allocating; else the error clip.py's
/// `_out_arrays` raises (the same messages).
fn out_array<'py>(
    x: &Bound<'py, PyAny>,
    name: &str,
    nj: usize,
    k: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let py = x.py();
    // SAFETY: a type check of a live object.
    if unsafe { numpy::npyffi::PyArray_CheckExact(py, x.as_ptr()) } == 0 {
        return Err(PyTypeError::new_err(format!(
            "out.{name} must be a numpy array, got {}",
            x.get_type().name()?
        )));
    }
    let u = x.cast::<numpy::PyUntypedArray>()?;
    let good = u.shape() == [nj, k] && u.dtype().is_equiv_to(&numpy::dtype::<f64>(py));
    if !good {
        let shape = pyo3::types::PyTuple::new(py, u.shape())?;
        return Err(InvalidArgumentError::new_err(format!(
            "out.{name} must have shape ({nj}, {k}) and dtype float64 (the result's), got \
             shape {} and dtype {}",
            shape.repr()?,
            u.dtype()
        )));
    }
    // SAFETY: reading the flags of a live array.
    let flags = unsafe { (*u.as_array_ptr()).flags };
    if flags & numpy::npyffi::flags::NPY_ARRAY_WRITEABLE == 0 {
        return Err(InvalidArgumentError::new_err(format!(
            "out.{name} is not writeable"
        )));
    }
    if !u.is_c_contiguous() {
        return Err(InvalidArgumentError::new_err(format!(
            "out.{name} must be C-contiguous"
        )));
    }
    Ok(x.cast::<PyArray2<f64>>()?.clone())
}
