//! Many tracks at once: the queries of several [`Track`]s (a clip's rotation channels at one
//! time, or at each frame of a block) gathered into shared blocks of [`LANES`], one lane per
//! (track, query), so that one pose of 31 slerp channels costs 4 SIMD blocks instead of 31.
//!
//! Every lane runs the same per-lane function as [`Track::eval_into`]'s SIMD path (the lanes
//! of a block are independent: the arithmetic of a lane reads only that lane's inputs, and no
//! fused multiply-add or reassociation is ever used), queries that hit a key return the key,
//! and lanes flagged by the block take the track's own scalar path; so each value is bit for
//! bit what the track alone gives at that time, whatever shares its block.

use crate::arcs::{ArcLanes, Curve};
use crate::error::Result;
use crate::hermite::HermLanes;
use crate::lanes::LANES;
use crate::quat::Quat;
use crate::rspline::RsLanes;
use crate::track::{arc_block_eval, At, LaneKind, Track};

/// One kind of block (its lanes) and how to evaluate it.
trait Lanes: Default {
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]);
}

/// Slerp, squad or bézier: up to three arcs per segment.
#[derive(Default)]
struct ArcL<const C: u8>([ArcLanes; 3]);

impl<const C: u8> ArcL<C> {
    const CURVE: Curve = match C {
        0 => Curve::Slerp,
        1 => Curve::Squad,
        _ => Curve::Bezier,
    };
    const USED: usize = C as usize + 1;
}

impl<const C: u8> Lanes for ArcL<C> {
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        arc_block_eval(Self::CURVE, &self.0, u, out, bad);
    }
}

impl Lanes for HermLanes {
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        HermLanes::eval(self, u, out, bad);
    }
}

impl Lanes for RsLanes {
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        RsLanes::eval(self, u, out, bad);
    }
}

/// A block being filled: per lane, the query's segment and parameter, its output slot and
/// item index (for errors), and its track (for the scalar path of a flagged lane).
struct Pending<'a, L> {
    lanes: L,
    n: usize,
    u: [f64; LANES],
    seg: [usize; LANES],
    dst: [usize; LANES],
    index: [usize; LANES],
    track: [Option<&'a Track>; LANES],
}

impl<L: Lanes> Default for Pending<'_, L> {
    fn default() -> Self {
        Pending {
            lanes: L::default(),
            n: 0,
            u: [0.5; LANES],
            seg: [0; LANES],
            dst: [0; LANES],
            index: [0; LANES],
            track: [None; LANES],
        }
    }
}

impl<'a, L: Lanes> Pending<'a, L> {
    /// Claim the next lane for a query; the caller fills `lanes` at the returned lane.
    #[inline(always)]
    fn claim(&mut self, tr: &'a Track, seg: usize, u: f64, dst: usize, index: usize) -> usize {
        let l = self.n;
        self.u[l] = u;
        self.seg[l] = seg;
        self.dst[l] = dst;
        self.index[l] = index;
        self.track[l] = Some(tr);
        self.n += 1;
        l
    }

    /// Evaluate the lanes filled so far into `out[dst]`, and empty the block.
    #[inline(always)]
    fn flush(&mut self, out: &mut [Quat]) -> Result<()> {
        let m = self.n;
        if m == 0 {
            return Ok(());
        }
        let mut res = [[0.0f64; LANES]; 4];
        let mut bad = [false; LANES];
        self.lanes.eval(&self.u, &mut res, &mut bad);
        for l in 0..m {
            out[self.dst[l]] = if bad[l] {
                let tr = self.track[l].expect("a claimed lane has its track");
                tr.value_at(At::Seg(self.seg[l], self.u[l]), self.index[l])?
            } else {
                [res[0][l], res[1][l], res[2][l], res[3][l]]
            };
        }
        self.n = 0;
        Ok(())
    }
}

/// Gathers rotation-track queries into blocks by kind and writes their values into one
/// output slice (`out[dst]`): [`Gather::push`] each query, then [`Gather::finish`].
#[derive(Default)]
pub(crate) struct Gather<'a> {
    slerp: Pending<'a, ArcL<0>>,
    squad: Pending<'a, ArcL<1>>,
    bezier: Pending<'a, ArcL<2>>,
    herm: Pending<'a, HermLanes>,
    rs: Pending<'a, RsLanes>,
}

impl<'a> Gather<'a> {
    /// Query `tr` at `t` (finite; `cur` its cursor, `index` the item index errors name) for
    /// `out[dst]`: written now when the query hits a key or the track has no SIMD path, else
    /// when its block is full or at [`Gather::finish`].
    #[inline(always)]
    pub fn push(
        &mut self,
        tr: &'a Track,
        t: f64,
        cur: &mut usize,
        index: usize,
        dst: usize,
        out: &mut [Quat],
    ) -> Result<()> {
        let (seg, u) = match tr.locate(t, cur, index)? {
            At::Key(k) => {
                out[dst] = tr.keys()[k];
                return Ok(());
            }
            At::Seg(s, u) => (s, u),
        };
        macro_rules! arcs {
            ($p:expr, $arcs:expr, $used:expr) => {{
                let p = $p;
                let l = p.claim(tr, seg, u, dst, index);
                let ar = &$arcs[seg * $used..(seg + 1) * $used];
                for (lanes, arc) in p.lanes.0.iter_mut().zip(ar) {
                    lanes.set(l, arc);
                }
                if p.n == LANES {
                    p.flush(out)?;
                }
            }};
        }
        match tr.lane_kind() {
            LaneKind::Arcs(Curve::Slerp, a) => arcs!(&mut self.slerp, a, ArcL::<0>::USED),
            LaneKind::Arcs(Curve::Squad, a) => arcs!(&mut self.squad, a, ArcL::<1>::USED),
            LaneKind::Arcs(Curve::Bezier, a) => arcs!(&mut self.bezier, a, ArcL::<2>::USED),
            LaneKind::Hermite(segs) => {
                let p = &mut self.herm;
                let l = p.claim(tr, seg, u, dst, index);
                p.lanes.set(l, &segs[seg]);
                if p.n == LANES {
                    p.flush(out)?;
                }
            }
            LaneKind::RotationSpline(segs) => {
                let p = &mut self.rs;
                let l = p.claim(tr, seg, u, dst, index);
                p.lanes.set(l, &tr.keys()[seg], &segs[seg]);
                if p.n == LANES {
                    p.flush(out)?;
                }
            }
            LaneKind::Scalar => out[dst] = tr.value_at(At::Seg(seg, u), index)?,
        }
        Ok(())
    }

    /// Evaluate every partly filled block.
    #[inline(always)]
    pub fn finish(&mut self, out: &mut [Quat]) -> Result<()> {
        self.slerp.flush(out)?;
        self.squad.flush(out)?;
        self.bezier.flush(out)?;
        self.herm.flush(out)?;
        self.rs.flush(out)
    }
}
