//! The SIMD path of [`Track::eval_into`]: the segments of a block of queries gathered into
//! lanes (slerp / squad / bezier arcs, Hermite segments, rotation-spline segments) and
//! evaluated at once; [`LaneKind`] exposes the same per-lane evaluation to `crate::multi`.

use super::{At, Data, Track};
use crate::arcs::{block, Arc, ArcLanes, Curve};
use crate::error::{CoreError, Result};
use crate::hermite::{self, HermLanes};
use crate::lanes::LANES;
use crate::quat::Quat;
use crate::real::{store, Real};

/// A block of segments gathered into lanes: what the SIMD path of [`Track::eval_into`]
/// evaluates.
trait SegLanes {
    /// Put segment `seg` in lane `l`.
    fn set(&mut self, l: usize, seg: usize);
    /// Evaluate every lane at its `u`; flag in `bad` the lanes to evaluate by the scalar path
    /// ([`Track::value_at`], which also reports a query with no rotation).
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]);
}

/// Slerp, squad and bezier: `used` precomputed arcs per segment.
struct ArcBlock<'a> {
    curve: Curve,
    used: usize,
    arcs: &'a [Arc],
    lanes: [ArcLanes; 3],
}

impl SegLanes for ArcBlock<'_> {
    #[inline(always)]
    fn set(&mut self, l: usize, seg: usize) {
        let ar = &self.arcs[seg * self.used..(seg + 1) * self.used];
        for (lanes, arc) in self.lanes.iter_mut().zip(ar) {
            lanes.set(l, arc);
        }
    }
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        arc_block_eval(self.curve, &self.lanes, u, out, bad);
    }
}

/// The lanes of an arc block at `u`: far extrapolation ('extend', beyond the fast sine's
/// range) is flagged in `bad`, for the generic (libm) evaluation of the same curve.
#[inline(always)]
pub(crate) fn arc_block_eval(
    curve: Curve,
    lanes: &[ArcLanes; 3],
    u: &[f64; LANES],
    out: &mut [[f64; LANES]; 4],
    bad: &mut [bool; LANES],
) {
    for l in 0..LANES {
        bad[l] = !(u[l].abs() <= 1e4);
    }
    let uu: [f64; LANES] = std::array::from_fn(|l| if bad[l] { 0.5 } else { u[l] });
    block(curve, lanes, &uu, out);
}

/// How [`Track::eval_into`]'s SIMD path evaluates a track's segments, for evaluators that
/// gather the queries of several tracks into one block of lanes (`crate::multi`): each lane
/// is the same per-lane function, so a value does not depend on its lane's neighbours.
pub(crate) enum LaneKind<'a> {
    /// `curve.arcs()` precomputed arcs per segment.
    Arcs(Curve, &'a [Arc]),
    /// glTF's cubic spline: four Hermite vectors per segment.
    Hermite(&'a [hermite::Segment]),
    /// The C2 rotation spline: the start key and cubic rotation vector per segment.
    RotationSpline(&'a [crate::rspline::Segment]),
    /// No SIMD path: [`Track::value_at`] per query.
    Scalar,
}

impl Track {
    /// The SIMD path this track's [`Track::eval_into`] takes.
    pub(crate) fn lane_kind(&self) -> LaneKind<'_> {
        match &self.data {
            Data::Slerp { arcs } => LaneKind::Arcs(Curve::Slerp, arcs),
            Data::Squad { arcs, .. } => LaneKind::Arcs(Curve::Squad, arcs),
            Data::Bezier { arcs, .. } => LaneKind::Arcs(Curve::Bezier, arcs),
            Data::CubicSpline { segs, .. } => LaneKind::Hermite(segs),
            Data::RotationSpline { segs } => LaneKind::RotationSpline(segs),
            _ => LaneKind::Scalar,
        }
    }
}

/// glTF's cubic spline: the four Hermite vectors per segment.
struct HermBlock<'a> {
    segs: &'a [hermite::Segment],
    lanes: HermLanes,
}

impl SegLanes for HermBlock<'_> {
    #[inline(always)]
    fn set(&mut self, l: usize, seg: usize) {
        self.lanes.set(l, &self.segs[seg]);
    }
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        self.lanes.eval(u, out, bad);
    }
}

/// The C2 rotation spline: start key and cubic rotation vector per segment.
struct RsBlock<'a> {
    keys: &'a [Quat],
    segs: &'a [crate::rspline::Segment],
    lanes: crate::rspline::RsLanes,
}

impl SegLanes for RsBlock<'_> {
    #[inline(always)]
    fn set(&mut self, l: usize, seg: usize) {
        self.lanes.set(l, &self.keys[seg], &self.segs[seg]);
    }
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        self.lanes.eval(u, out, bad);
    }
}

/// The SIMD path of [`Track::eval_into`]: locate each query (cursor), gather its segment into
/// lanes, evaluate a block at once; keys hit exactly are copied through, flagged lanes take
/// the scalar path.
#[inline(always)]
fn eval_blocks<T: Real, B: SegLanes>(
    tr: &Track,
    mut b: B,
    out: &mut [[T; 4]],
    t: &[T],
    start: usize,
) -> Result<()> {
    const NONE: usize = usize::MAX;
    let mut cur = super::eval::Finder::default();
    let n = out.len();
    let mut k = 0;
    let mut u = [0.5f64; LANES];
    let mut seg = [0usize; LANES];
    let mut key = [NONE; LANES];
    let mut bad = [false; LANES];
    let mut res = [[0.0f64; LANES]; 4];
    while k < n {
        let m = LANES.min(n - k);
        for l in 0..LANES {
            key[l] = NONE;
            let j = k + l.min(m - 1);
            let tv = t[j].to_f64();
            if !tv.is_finite() {
                return Err(CoreError::NonFinite {
                    arg: "t",
                    index: start + j,
                });
            }
            let (s, uu) = match tr.locate_in(tv, &mut cur, start + j)? {
                At::Key(q) => {
                    key[l] = q;
                    (q.min(tr.keys.len() - 2), 0.5)
                }
                At::Seg(s, uu) => (s, uu),
            };
            u[l] = uu;
            seg[l] = s;
            b.set(l, s);
        }
        b.eval(&u, &mut res, &mut bad);
        for l in 0..m {
            let q = if key[l] != NONE {
                tr.keys[key[l]]
            } else if bad[l] {
                tr.value_at(At::Seg(seg[l], u[l]), start + k + l)?
            } else {
                [res[0][l], res[1][l], res[2][l], res[3][l]]
            };
            out[k + l] = store(q);
        }
        k += LANES;
    }
    Ok(())
}

crate::dispatch! {
    /// The SIMD path of [`Track::eval_into`] for slerp, squad and bezier.
    pub(super) fn eval_arcs<T: Real>(tr: &Track, curve: Curve, arcs: &[Arc], out: &mut [[T; 4]], t: &[T], start: usize) -> Result<()> {
        let used = match curve {
            Curve::Slerp => 1,
            Curve::Squad => 2,
            Curve::Bezier => 3,
        };
        let b = ArcBlock { curve, used, arcs, lanes: [ArcLanes::default(); 3] };
        eval_blocks(tr, b, out, t, start)
    }
}

crate::dispatch! {
    /// The SIMD path of [`Track::eval_into`] for the cubic spline.
    pub(super) fn eval_hermite<T: Real>(tr: &Track, segs: &[hermite::Segment], out: &mut [[T; 4]], t: &[T], start: usize) -> Result<()> {
        eval_blocks(tr, HermBlock { segs, lanes: HermLanes::default() }, out, t, start)
    }
}

crate::dispatch! {
    /// The SIMD path of [`Track::eval_into`] for the C2 rotation spline.
    pub(super) fn eval_rspline<T: Real>(tr: &Track, segs: &[crate::rspline::Segment], out: &mut [[T; 4]], t: &[T], start: usize) -> Result<()> {
        let b = RsBlock { keys: &tr.keys, segs, lanes: crate::rspline::RsLanes::default() };
        eval_blocks(tr, b, out, t, start)
    }
}
