//! Clips: per joint of a [`Skeleton`], optional rotation, translation and scale channels, each
//! with its own key times and interpolation, sampled all at once into poses.
//!
//! A rotation channel is a core [`Track`] (any of its methods; glTF's LINEAR rotation is
//! [`Method::Slerp`], STEP is [`Method::Step`]); translation and scale channels are
//! [`VecTrack`]s. A joint without a channel takes its rest value from the skeleton.

use std::sync::Arc;

use crate::error::{try_vec, CoreError, Result};
use crate::multi::Gather;
use crate::quat::Quat;
use crate::skeleton::Skeleton;
use crate::track::{Extrapolate, Method, Track};
use crate::vtrack::VecTrack;

/// A rotation channel: a track, or one key (glTF allows one-key samplers: a constant).
#[derive(Clone, Debug)]
pub enum RotChannel {
    /// Two or more keys: a core [`Track`] (built with [`Extrapolate::Clamp`]; sampling with
    /// another rule rebuilds it with that rule).
    Track(Arc<Track>),
    /// A single key at a time.
    Const(f64, Quat),
}

impl RotChannel {
    /// Key times.
    pub fn times(&self) -> &[f64] {
        match self {
            RotChannel::Track(t) => t.times(),
            RotChannel::Const(t, _) => std::slice::from_ref(t),
        }
    }
}

/// A glTF CUBICSPLINE rotation channel: a [`Track`] of method [`Method::CubicSpline`] with the
/// keys' in / out tangents, clamped (glTF's rule; sampling may ask for another extrapolation).
pub fn cubicspline_rotation_track(
    times: &[f64],
    keys: &[Quat],
    in_tangents: &[[f64; 4]],
    out_tangents: &[[f64; 4]],
) -> Result<Track> {
    Track::with_tangents(
        times,
        keys,
        Method::CubicSpline,
        Extrapolate::Clamp,
        None,
        Some((in_tangents, out_tangents)),
    )
}

/// The channels of one joint.
#[derive(Clone, Debug, Default)]
pub struct JointChannels {
    pub rotation: Option<RotChannel>,
    pub translation: Option<VecTrack>,
    pub scale: Option<VecTrack>,
}

/// A named clip on a skeleton.
#[derive(Clone, Debug)]
pub struct Clip {
    skeleton: Arc<Skeleton>,
    name: String,
    channels: Vec<JointChannels>,
    start: f64,
    end: f64,
}

/// Frames per block: the unit of work inside a thread (and of error reporting).
const BLOCK: usize = 64;

/// A clip's rotation tracks prepared for one (method, extrapolate) choice.
#[derive(Clone, Debug)]
pub struct Sampler {
    rot: Vec<Option<RotChannel>>,
    extrapolate: Extrapolate,
}

impl Clip {
    /// Build a clip: `channels` has one entry per joint of `skeleton` (`JointChannels::default()`
    /// for a joint without channels).
    pub fn new(
        skeleton: Arc<Skeleton>,
        name: String,
        channels: Vec<JointChannels>,
    ) -> Result<Clip> {
        if channels.len() != skeleton.len() {
            return Err(CoreError::Length {
                arg: "channels",
                expected: format!("{} (one entry per joint of the skeleton)", skeleton.len()),
                got: channels.len(),
            });
        }
        let (mut start, mut end) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in &channels {
            let ts = [
                c.rotation.as_ref().map(|r| r.times()),
                c.translation.as_ref().map(|v| v.times()),
                c.scale.as_ref().map(|v| v.times()),
            ];
            for t in ts.into_iter().flatten() {
                start = start.min(t[0]);
                end = end.max(t[t.len() - 1]);
            }
        }
        if start > end {
            start = 0.0;
            end = 0.0;
        }
        Ok(Clip {
            skeleton,
            name,
            channels,
            start,
            end,
        })
    }

    /// The skeleton.
    pub fn skeleton(&self) -> &Arc<Skeleton> {
        &self.skeleton
    }
    /// The clip's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Channels per joint.
    pub fn channels(&self) -> &[JointChannels] {
        &self.channels
    }
    /// Earliest key time of any channel (0 without channels).
    pub fn start(&self) -> f64 {
        self.start
    }
    /// Latest key time of any channel (0 without channels).
    pub fn end(&self) -> f64 {
        self.end
    }
    /// `end − start`.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }

    /// Prepare the rotation tracks for sampling with `method` (None: each channel's own) and
    /// `extrapolate`. On failure, the joint whose channel could not be built and the error.
    pub fn sampler(
        &self,
        method: Option<Method>,
        extrapolate: Extrapolate,
    ) -> std::result::Result<Sampler, (usize, CoreError)> {
        let mut rot = Vec::with_capacity(self.channels.len());
        for (j, c) in self.channels.iter().enumerate() {
            rot.push(match &c.rotation {
                None => None,
                Some(RotChannel::Const(t, q)) => Some(RotChannel::Const(*t, *q)),
                Some(RotChannel::Track(tr)) => {
                    let m = method.unwrap_or(tr.method());
                    if m == tr.method() && extrapolate == Extrapolate::Clamp {
                        Some(RotChannel::Track(tr.clone()))
                    } else {
                        // a cubic spline keeps its tangents (another method ignores them)
                        let tangents = if m == Method::CubicSpline {
                            tr.tangents()
                        } else {
                            None
                        };
                        let t = Track::with_tangents(
                            tr.times(),
                            tr.keys(),
                            m,
                            extrapolate,
                            None,
                            tangents,
                        )
                        .map_err(|e| (j, e))?;
                        Some(RotChannel::Track(Arc::new(t)))
                    }
                }
            });
        }
        Ok(Sampler { rot, extrapolate })
    }

    /// Check every query against every channel's range under `Extrapolate::Error`, naming the
    /// first (query, joint) outside; and that every query is finite.
    fn check_queries(&self, t: &[f64], ex: Extrapolate) -> Result<()> {
        if let Some(i) = t.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::NonFinite { arg: "t", index: i });
        }
        if ex != Extrapolate::Error {
            return Ok(());
        }
        for (i, &tv) in t.iter().enumerate() {
            for (j, c) in self.channels.iter().enumerate() {
                let paths = [
                    ("rotation", c.rotation.as_ref().map(|r| r.times())),
                    ("translation", c.translation.as_ref().map(|v| v.times())),
                    ("scale", c.scale.as_ref().map(|v| v.times())),
                ];
                for (path, ts) in paths {
                    if let Some(ts) = ts {
                        let (t0, tl) = (ts[0], ts[ts.len() - 1]);
                        if tv < t0 || tv > tl {
                            return Err(CoreError::Times {
                                arg: "t",
                                index: i,
                                what: format!(
                                    "is {tv}, outside the time range [{t0}, {tl}] of the {path} \
                                     channel of {}; pass extrapolate='clamp', 'extend' or \
                                     'cycle' to allow it",
                                    self.skeleton.describe(j)
                                ),
                            });
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Sample every joint at every time `t` into poses laid out `(M, J)`: `rotations`
    /// (M·J quaternions), `translations` and `scales` (M·J 3-vectors). One pass: frames are
    /// split between threads (above 32 Ki joint-samples), each channel keeps a cursor, rotation
    /// tracks run their SIMD kernels over blocks of frames. Each value is bit for bit what the
    /// channel's own track gives at that time.
    pub fn sample_into(
        &self,
        sampler: &Sampler,
        t: &[f64],
        rotations: &mut [[f64; 4]],
        translations: &mut [[f64; 3]],
        scales: &mut [[f64; 3]],
    ) -> Result<()> {
        let nj = self.channels.len();
        let n = t.len().checked_mul(nj).ok_or(CoreError::OutOfMemory {
            arg: "t",
            bytes: usize::MAX,
        })?;
        for (arg, got) in [
            ("rotations", rotations.len()),
            ("translations", translations.len()),
            ("scales", scales.len()),
        ] {
            if got != n {
                return Err(CoreError::Length {
                    arg,
                    expected: format!("{n} (frames × joints)"),
                    got,
                });
            }
        }
        if sampler.rot.len() != nj {
            return Err(CoreError::Length {
                arg: "sampler",
                expected: nj.to_string(),
                got: sampler.rot.len(),
            });
        }
        self.check_queries(t, sampler.extrapolate)?;
        if nj == 0 || t.is_empty() {
            return Ok(());
        }
        let frames = t.len();
        let th = crate::par::threads();
        let per = if th <= 1 || n < crate::par::MIN_PARALLEL {
            frames
        } else {
            frames.div_ceil(th).div_ceil(BLOCK) * BLOCK
        };
        let body = |f0: usize, r: &mut [[f64; 4]], tr: &mut [[f64; 3]], sc: &mut [[f64; 3]]| {
            let mut cur = Cursors::new(nj);
            let tc = &t[f0..f0 + r.len() / nj];
            sample_frames::<f64>(self, sampler, f0, tc, &mut cur, r, tr, sc)
        };
        if per >= frames {
            return body(0, rotations, translations, scales);
        }
        let chunks = frames.div_ceil(per);
        let mut errs: Vec<Option<CoreError>> = try_vec("t", chunks, None)?;
        rayon::scope(|s| {
            let it = rotations
                .chunks_mut(per * nj)
                .zip(translations.chunks_mut(per * nj))
                .zip(scales.chunks_mut(per * nj))
                .zip(errs.iter_mut())
                .enumerate();
            for (k, (((r, tr), sc), slot)) in it {
                let body = &body;
                s.spawn(move |_| {
                    if let Err(e) = body(k * per, r, tr, sc) {
                        *slot = Some(e);
                    }
                });
            }
        });
        match errs.into_iter().flatten().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Sample every joint at one time `t` into one pose (`J` rotations, translations and
    /// scales): the playback path. `cursors` (from [`Cursors::new`], kept between calls)
    /// make successive nearby times cost O(1) per channel; any cursor values give the same
    /// result. Bit for bit what [`Clip::sample_into`] gives at that time.
    pub fn sample_at(
        &self,
        sampler: &Sampler,
        t: f64,
        cursors: &mut Cursors,
        rotations: &mut [[f64; 4]],
        translations: &mut [[f64; 3]],
        scales: &mut [[f64; 3]],
    ) -> Result<()> {
        let nj = self.channels.len();
        for (arg, got) in [
            ("rotations", rotations.len()),
            ("translations", translations.len()),
            ("scales", scales.len()),
        ] {
            if got != nj {
                return Err(CoreError::Length {
                    arg,
                    expected: format!("{nj} (one per joint)"),
                    got,
                });
            }
        }
        for (arg, got) in [
            ("sampler", sampler.rot.len()),
            ("cursors", cursors.rot.len()),
        ] {
            if got != nj {
                return Err(CoreError::Length {
                    arg,
                    expected: format!("{nj} (one per joint)"),
                    got,
                });
            }
        }
        let ts = [t];
        self.check_queries(&ts, sampler.extrapolate)?;
        sample_frames::<f64>(
            self,
            sampler,
            0,
            &ts,
            cursors,
            rotations,
            translations,
            scales,
        )
    }
}

/// Per-channel cursors for [`Clip::sample_at`]: the segment each channel's previous query
/// fell in (a hint only: a cursor never changes a value, it only spares the search).
#[derive(Clone, Debug)]
pub struct Cursors {
    rot: Vec<usize>,
    tr: Vec<usize>,
    sc: Vec<usize>,
}

impl Cursors {
    /// Cursors for a clip of `joints` joints, at every channel's first segment.
    pub fn new(joints: usize) -> Cursors {
        Cursors {
            rot: vec![0; joints],
            tr: vec![0; joints],
            sc: vec![0; joints],
        }
    }
}

crate::dispatch! {
    /// Sample frames `f0 ..` (times `t`) into rows of `J` joints: rotation queries share
    /// SIMD blocks across frames and joints (`crate::multi`), translations and scales are
    /// evaluated as they come; every channel keeps its cursor. (`T`, the time type, is f64:
    /// `dispatch!` compiles one generic body per SIMD level.)
    fn sample_frames<T: Real>(
        clip: &Clip,
        sampler: &Sampler,
        f0: usize,
        t: &[T],
        cur: &mut Cursors,
        rotations: &mut [[f64; 4]],
        translations: &mut [[f64; 3]],
        scales: &mut [[f64; 3]],
    ) -> Result<()> {
        let nj = clip.channels.len();
        let sk = &clip.skeleton;
        let ex = sampler.extrapolate;
        let mut g = Gather::default();
        // Rotations by blocks of frames, joint after joint inside a block (each channel's keys
        // are read as a stream: frame after frame across all joints would interleave 30+
        // streams, more than the hardware prefetcher follows) into a joint-major scratch,
        // then transposed so that the output is written frame after frame. One frame needs
        // no transposition: the scratch is the output row.
        let one = t.len() == 1;
        let bl = BLOCK.min(t.len());
        let mut scratch = if one {
            Vec::new()
        } else {
            try_vec("rotations", bl * nj, [0.0f64; 4])?
        };
        for b0 in (0..t.len()).step_by(BLOCK) {
            let tb = &t[b0..(b0 + BLOCK).min(t.len())];
            let m = tb.len();
            {
                let sc: &mut [[f64; 4]] = if one { rotations } else { &mut scratch };
                for j in 0..nj {
                    let run = &mut sc[j * bl..j * bl + m];
                    match &sampler.rot[j] {
                        None => run.fill(sk.rotations()[j]),
                        Some(RotChannel::Const(_, q)) => run.fill(*q),
                        Some(RotChannel::Track(tr)) => {
                            let cr = &mut cur.rot[j];
                            for (f, tv) in tb.iter().enumerate() {
                                g.push(tr, tv.to_f64(), cr, f0 + b0 + f, j * bl + f, sc)?;
                            }
                        }
                    }
                }
                g.finish(sc)?;
            }
            if !one {
                for f in 0..m {
                    let row = (b0 + f) * nj;
                    for j in 0..nj {
                        rotations[row + j] = scratch[j * bl + f];
                    }
                }
            }
            for (f, tv) in tb.iter().enumerate() {
                let (tv, index, row) = (tv.to_f64(), f0 + b0 + f, (b0 + f) * nj);
                for (j, c) in clip.channels.iter().enumerate() {
                    translations[row + j] = match &c.translation {
                        None => sk.translations()[j],
                        Some(v) => v.value_at(v.locate(tv, ex, &mut cur.tr[j], index)?),
                    };
                    scales[row + j] = match &c.scale {
                        None => sk.scales()[j],
                        Some(v) => v.value_at(v.locate(tv, ex, &mut cur.sc[j], index)?),
                    };
                }
            }
        }
        Ok(())
    }
}
