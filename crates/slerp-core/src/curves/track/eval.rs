//! Evaluating a track: the cursor, where a query falls (extrapolation included), the curve of
//! a segment on any scalar, single values and [`Track::eval_into`].

use super::lanes::{eval_arcs, eval_hermite, eval_rspline};
use super::{At, Data, Extrapolate, Method, Track};
use crate::arcs::Curve;
use crate::error::{num, CoreError, Result};
use crate::euler::EulerSeq;
use crate::hermite;
use crate::interp::{self, Path};
use crate::jet::{gmul, gnormalize, gscale, gslerp, lift, value, GQuat, Scalar};
use crate::matrix;
use crate::par;
use crate::quat::{self, Quat};
use crate::real::{store, Real};

/// The eigen-decomposition of a lin_mat blend: eigenvalues, eigenvectors (columns), the
/// index of the largest eigenvalue, and the scale `s` the blend was multiplied by.
type LinMatEig = ([f64; 4], [[f64; 4]; 4], usize, f64);

/// The segment `i` with `ts[i] <= t < ts[i + 1]` for `ts[0] <= t < ts[last]`: the cursor's
/// segment or the next one when they hold `t` (sorted queries, O(1)), else a binary search;
/// the cursor moves there. Shared by rotation tracks and vector channels.
#[inline(always)]
pub(crate) fn cursor_segment(ts: &[f64], t: f64, cur: &mut usize) -> usize {
    let last = ts.len() - 1;
    let c = *cur;
    let i = if c < last && ts[c] <= t && t < ts[c + 1] {
        c
    } else if c + 2 <= last && ts[c + 1] <= t && t < ts[c + 2] {
        c + 1
    } else {
        ts.partition_point(|&x| x <= t) - 1
    };
    *cur = i;
    i
}

/// After this many queries of one batch that the cursor does not hold, [`Finder`] builds its
/// [`Grid`] (when the track has at least [`GRID_MIN_KEYS`] keys): unsorted queries then cost
/// O(1) each instead of a binary search.
const GRID_AFTER: usize = 32;

/// Fewest keys for which a [`Grid`] is built (below, the binary search is as fast).
const GRID_MIN_KEYS: usize = 16;

/// The cursor of a batch of queries, with a [`Grid`] built once the queries prove unsorted.
/// It finds the same segment as [`cursor_segment`] for every query (the grid only gives the
/// place to start looking), so results are the same bits in any order.
#[derive(Default)]
pub(crate) struct Finder {
    cur: usize,
    misses: usize,
    grid: Option<Grid>,
}

impl Finder {
    /// The segment `i` with `ts[i] <= t < ts[i + 1]`, for `ts[0] <= t < ts[last]`.
    #[inline(always)]
    pub(crate) fn segment(&mut self, ts: &[f64], t: f64) -> usize {
        if let Some(g) = &self.grid {
            // unsorted queries: the grid straight away (the cursor's tests mispredict)
            return g.segment(ts, t);
        }
        let last = ts.len() - 1;
        let c = self.cur;
        let i = if c < last && ts[c] <= t && t < ts[c + 1] {
            c
        } else if c + 2 <= last && ts[c + 1] <= t && t < ts[c + 2] {
            c + 1
        } else {
            self.misses += 1;
            if self.misses == GRID_AFTER && ts.len() >= GRID_MIN_KEYS {
                self.grid = Grid::new(ts);
            }
            ts.partition_point(|&x| x <= t) - 1
        };
        self.cur = i;
        i
    }
}

/// Equal-width buckets over a track's time range, each with the segment holding its lower
/// edge: where to start looking for a query's segment.
pub(crate) struct Grid {
    t0: f64,
    scale: f64,
    first: Vec<usize>,
}

impl Grid {
    /// Two buckets per segment (at most 2^16), or None for a range that is not finite and
    /// positive.
    fn new(ts: &[f64]) -> Option<Grid> {
        let last = ts.len() - 1;
        let (t0, span) = (ts[0], ts[last] - ts[0]);
        if !(span.is_finite() && span > 0.0) {
            return None;
        }
        let nb = (2 * last).clamp(1, 1 << 16);
        let scale = nb as f64 / span;
        let mut first = Vec::new();
        first.try_reserve_exact(nb).ok()?;
        let mut i = 0;
        for b in 0..nb {
            let edge = t0 + b as f64 / scale;
            while i + 1 < last && ts[i + 1] <= edge {
                i += 1;
            }
            first.push(i);
        }
        Some(Grid { t0, scale, first })
    }

    /// The segment of `t` (`ts[0] <= t < ts[last]`): exactly `cursor_segment`'s, whatever the
    /// rounding of the bucket edges, because the start is checked and the search goes on from
    /// there.
    #[inline(always)]
    fn segment(&self, ts: &[f64], t: f64) -> usize {
        let b = (((t - self.t0) * self.scale) as usize).min(self.first.len() - 1);
        let mut i = self.first[b];
        if ts[i] > t {
            return ts[..i].partition_point(|&x| x <= t) - 1;
        }
        // one step without a branch (two buckets a segment: usually enough), then a search
        i += usize::from(ts[i + 1] <= t);
        for _ in 0..8 {
            if ts[i + 1] > t {
                return i;
            }
            i += 1;
        }
        i + ts[i..].partition_point(|&x| x <= t) - 1
    }
}

impl Track {
    /// Locate `t`; `cur` is the cursor (segment of the previous query).
    #[inline(always)]
    pub(crate) fn locate(&self, t: f64, cur: &mut usize, index: usize) -> Result<At> {
        self.locate_by(t, index, |ts, t| cursor_segment(ts, t, cur))
    }

    /// Locate `t` with a [`Finder`] (a batch of queries in any order).
    #[inline(always)]
    pub(crate) fn locate_in(&self, t: f64, f: &mut Finder, index: usize) -> Result<At> {
        self.locate_by(t, index, |ts, t| f.segment(ts, t))
    }

    /// Locate `t`, `seg` finding its segment within the range.
    #[inline(always)]
    fn locate_by(
        &self,
        t: f64,
        index: usize,
        seg: impl FnOnce(&[f64], f64) -> usize,
    ) -> Result<At> {
        let ts = &self.times;
        let last = ts.len() - 1;
        let (t0, tl) = (ts[0], ts[last]);
        let t = if t < t0 || t > tl {
            match self.extrapolate {
                Extrapolate::Error => {
                    return Err(CoreError::Times {
                        arg: "t",
                        index,
                        what: format!(
                            "is {}, outside the track's time range [{t0}, {tl}]; pass \
                             extrapolate='clamp', 'extend' or 'cycle' to allow it",
                            num(t)
                        ),
                    })
                }
                Extrapolate::Clamp => return Ok(At::Key(if t < t0 { 0 } else { last })),
                Extrapolate::Extend => {
                    let i = if t < t0 { 0 } else { last - 1 };
                    if self.method == Method::Step {
                        return Ok(At::Key(if t < t0 { 0 } else { last }));
                    }
                    return Ok(At::Seg(i, (t - ts[i]) / (ts[i + 1] - ts[i])));
                }
                Extrapolate::Cycle => {
                    let w = t0 + (t - t0).rem_euclid(tl - t0);
                    if w >= tl {
                        t0
                    } else {
                        w
                    }
                }
            }
        } else {
            t
        };
        if t == tl {
            return Ok(At::Key(last));
        }
        let i = seg(ts, t);
        if t == ts[i] {
            return Ok(At::Key(i));
        }
        if self.method == Method::Step {
            return Ok(At::Key(i));
        }
        Ok(At::Seg(i, (t - ts[i]) / (ts[i + 1] - ts[i])))
    }

    /// The curve of segment `i` at local parameter `u`, on any scalar.
    pub(super) fn segment<S: Scalar>(&self, i: usize, u: S) -> GQuat<S> {
        let a: GQuat<S> = lift(self.keys[i]);
        let b: GQuat<S> = lift(self.keys[i + 1]);
        let one = S::c(1.0);
        match (&self.data, self.method) {
            (_, Method::Step) => a,
            (_, Method::Slerp) => gslerp(a, b, u),
            (_, Method::Nlerp) => {
                // beyond |u| = 1e100 scale the line by 1/|u| (its squared norm would overflow)
                let s = if u.val().abs() > 1e100 {
                    one / (if u.val() < 0.0 { -u } else { u })
                } else {
                    one
                };
                let s: GQuat<S> = std::array::from_fn(|k| a[k] * ((one - u) * s) + b[k] * (u * s));
                gnormalize(s)
            }
            (Data::Squad { s_out, s_in, .. }, _) => {
                let p = gslerp(a, b, u);
                let q = gslerp(lift(s_out[i]), lift(s_in[i + 1]), u);
                gslerp(p, q, S::c(2.0) * u * (one - u))
            }
            (Data::Bezier { a: ca, b: cb, .. }, _) => {
                let c1: GQuat<S> = lift(ca[i]);
                let c2: GQuat<S> = lift(cb[i + 1]);
                let p1 = gslerp(a, c1, u);
                let p2 = gslerp(c1, c2, u);
                let p3 = gslerp(c2, b, u);
                let r1 = gslerp(p1, p2, u);
                let r2 = gslerp(p2, p3, u);
                gslerp(r1, r2, u)
            }
            (Data::LinEuler { angles }, Method::LinEuler(seq)) => {
                let (e0, e1) = (angles[i], angles[i + 1]);
                let e: [S; 3] = std::array::from_fn(|k| S::c(e0[k]) * (one - u) + S::c(e1[k]) * u);
                let q = g_from_euler(seq, e);
                // keep the track's sign convention
                if quat::dot(value(q), self.keys[i]) < 0.0 {
                    gscale(q, S::c(-1.0))
                } else {
                    q
                }
            }
            (Data::CubicSpline { segs, .. }, _) => gnormalize(hermite::raw(&segs[i], u)),
            (Data::RotationSpline { segs }, _) => crate::rspline::eval(a, &segs[i], u),
            _ => unreachable!("lin_mat is evaluated by lin_mat_value / lin_mat_jet"),
        }
    }

    /// The error for a query where the curve has no rotation: a cubic spline through zero, or
    /// an extrapolation so far (`extend`) that the curve's angle overflows.
    pub(super) fn no_rotation(&self, t: f64, index: usize) -> CoreError {
        if self.method == Method::CubicSpline {
            return CoreError::Degenerate {
                arg: "t",
                index,
                what: format!(
                    "is {}, where the cubic spline passes through zero (p(u) = 0): no \
                     rotation there",
                    num(t)
                ),
            };
        }
        let (t0, tl) = (self.times[0], self.times[self.times.len() - 1]);
        CoreError::Times {
            arg: "t",
            index,
            what: format!(
                "is {}, too far outside the track's time range [{t0}, {tl}] for \
                 extrapolate='extend' to give a rotation (the curve's angle overflows there)",
                num(t)
            ),
        }
    }

    /// The time of segment `i` at local parameter `u` (for messages).
    fn time_of(&self, i: usize, u: f64) -> f64 {
        self.times[i] + u * (self.times[i + 1] - self.times[i])
    }

    pub(crate) fn value_at(&self, at: At, index: usize) -> Result<Quat> {
        let (i, u) = match at {
            At::Key(i) => return Ok(self.keys[i]),
            At::Seg(i, 1.0) => return Ok(self.keys[i + 1]),
            At::Seg(i, u) => (i, u),
        };
        let q = match (&self.data, self.method) {
            (_, Method::Slerp) => interp::slerp(self.keys[i], self.keys[i + 1], u, Path::Oriented),
            (_, Method::LinMat) => self.lin_mat_value(i, u, index)?,
            (Data::CubicSpline { segs, .. }, _) => hermite::value(&segs[i], u)
                .ok_or_else(|| self.no_rotation(self.time_of(i, u), index))?,
            _ => self.segment::<f64>(i, u),
        };
        // unit output or a typed error, whatever the query
        if !((quat::dot(q, q) - 1.0).abs() <= 1e-6) {
            return Err(self.no_rotation(self.time_of(i, u), index));
        }
        Ok(q)
    }

    pub(super) fn kmat(&self) -> &[[[f64; 4]; 4]] {
        match &self.data {
            Data::LinMat { k } => k,
            _ => unreachable!("only lin_mat tracks have K matrices"),
        }
    }

    /// The blended K matrix `s·((1 − u) K_i + u K_{i+1})` and its scale `s = 1 / max(1, |u|)`:
    /// the nearest rotation (the top eigenvector) does not depend on `s`, and far extrapolation
    /// (|u| up to 1e308) would overflow the products and the eigen-solve without it. Within
    /// the segment and near it (`|u| ≤ 1`) `s = 1` and the arithmetic is unscaled.
    fn blend_k(&self, i: usize, u: f64) -> ([[f64; 4]; 4], f64) {
        let km = self.kmat();
        let (a, b) = (&km[i], &km[i + 1]);
        if u.abs() <= 1.0 {
            let k =
                std::array::from_fn(|r| std::array::from_fn(|c| (1.0 - u) * a[r][c] + u * b[r][c]));
            return (k, 1.0);
        }
        let s = 1.0 / u.abs();
        let (wa, wb) = ((1.0 - u) * s, u * s);
        (
            std::array::from_fn(|r| std::array::from_fn(|c| wa * a[r][c] + wb * b[r][c])),
            s,
        )
    }

    pub(super) fn lin_mat_eig(&self, i: usize, u: f64, index: usize) -> Result<LinMatEig> {
        let (k, scale) = self.blend_k(i, u);
        let (vals, vecs) = matrix::jacobi4(k);
        let mut order = [0usize, 1, 2, 3];
        order.sort_by(|&x, &y| vals[y].total_cmp(&vals[x]));
        if vals[order[0]] - vals[order[1]] <= 1e-12 * vals[order[0]].abs().max(f64::MIN_POSITIVE) {
            return Err(CoreError::Degenerate {
                arg: "t",
                index,
                what: "falls where the lin_mat blend of two keys has no unique nearest rotation"
                    .into(),
            });
        }
        Ok((vals, vecs, order[0], scale))
    }

    fn lin_mat_value(&self, i: usize, u: f64, index: usize) -> Result<Quat> {
        let (_, v, c, _) = self.lin_mat_eig(i, u, index)?;
        let q = quat::normalize([v[0][c], v[1][c], v[2][c], v[3][c]]);
        Ok(if quat::dot(q, self.keys[i]) < 0.0 {
            quat::neg(q)
        } else {
            q
        })
    }

    /// Evaluate the track at every `t` (any order; sorted times use the cursor, O(K + M)).
    /// Runs on several threads for large batches; slerp, squad, bezier, cubicspline and
    /// rotation_spline in SIMD.
    pub fn eval_into<T: Real>(&self, out: &mut [[T; 4]], t: &[T]) -> Result<()> {
        if t.len() != out.len() {
            return Err(CoreError::Length {
                arg: "t",
                expected: out.len().to_string(),
                got: t.len(),
            });
        }
        par::run(out, |start, chunk| {
            let tc = &t[start..start + chunk.len()];
            match &self.data {
                Data::Slerp { arcs } => eval_arcs(self, Curve::Slerp, arcs, chunk, tc, start),
                Data::Squad { arcs, .. } => eval_arcs(self, Curve::Squad, arcs, chunk, tc, start),
                Data::Bezier { arcs, .. } => eval_arcs(self, Curve::Bezier, arcs, chunk, tc, start),
                Data::CubicSpline { segs, .. } => eval_hermite(self, segs, chunk, tc, start),
                Data::RotationSpline { segs } => eval_rspline(self, segs, chunk, tc, start),
                _ => {
                    let mut cur = Finder::default();
                    for (k, (o, tv)) in chunk.iter_mut().zip(tc).enumerate() {
                        let i = start + k;
                        let tv = tv.to_f64();
                        if !tv.is_finite() {
                            return Err(CoreError::NonFinite { arg: "t", index: i });
                        }
                        let at = self.locate_in(tv, &mut cur, i)?;
                        *o = store(self.value_at(at, i)?);
                    }
                    Ok(())
                }
            }
        })
    }
}

/// `from_euler` on any scalar (the jets of LinEuler).
fn g_from_euler<S: Scalar>(seq: EulerSeq, a: [S; 3]) -> GQuat<S> {
    let el = |axis: usize, ang: S| -> GQuat<S> {
        let h = ang / S::c(2.0);
        let mut q = [S::c(0.0), S::c(0.0), S::c(0.0), h.cos()];
        q[axis] = h.sin();
        q
    };
    let q: [GQuat<S>; 3] = std::array::from_fn(|k| el(seq.axes[k], a[k]));
    if seq.intrinsic {
        gmul(gmul(q[0], q[1]), q[2])
    } else {
        gmul(gmul(q[2], q[1]), q[0])
    }
}
