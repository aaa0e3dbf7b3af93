//! glTF's cubic spline (`CUBICSPLINE`, glTF 2.0 Appendix C): Hermite on the quaternion
//! components, then normalised. For a query in segment `k` at `u = (t − t_k)/t_d`,
//!
//! `p(u) = (2u³−3u²+1) v_k + t_d(u³−2u²+u) b_k + (−2u³+3u²) v_{k+1} + t_d(u³−u²) a_{k+1}`,
//! `q = p/‖p‖`,
//!
//! with `b_k` the out-tangent of key `k` and `a_{k+1}` the in-tangent of key `k+1`. A segment
//! stores `(v_k, t_d b_k, v_{k+1}, t_d a_{k+1})`. Beyond `|u| = 1` (extrapolation by
//! `extend`) the basis is written in `w = 1/u` and divided by `|u|³`, a positive factor that
//! normalisation removes: no power of `u` can overflow, at any finite `t`.

use crate::jet::{GQuat, Scalar};
use crate::lanes::LANES;
use crate::quat::Quat;

/// One segment's four vectors: `[v_k, t_d b_k, v_{k+1}, t_d a_{k+1}]`.
pub(crate) type Segment = [Quat; 4];

/// The segment of keys `v0 → v1` with out-tangent `b0` of the first, in-tangent `a1` of the
/// second, over a time step `td`.
pub(crate) fn segment(v0: Quat, b0: Quat, v1: Quat, a1: Quat, td: f64) -> Segment {
    [v0, b0.map(|x| td * x), v1, a1.map(|x| td * x)]
}

/// The Hermite weights of `(v_k, t_d b_k, v_{k+1}, t_d a_{k+1})` at `u`; for `|u| > 1`
/// divided by `|u|³` (see the module doc). Written with selects only, so that it vectorises.
#[inline(always)]
pub(crate) fn basis<S: Scalar>(u: S) -> [S; 4] {
    let one = S::c(1.0);
    let two = S::c(2.0);
    let three = S::c(3.0);
    let far = !(u.val().abs() <= 1.0);
    let x = if far { one / u } else { u };
    let x2 = x * x;
    let x3 = x2 * x;
    let near = [
        two * x3 - three * x2 + one,
        x3 - two * x2 + x,
        three * x2 - two * x3,
        x3 - x2,
    ];
    let s = if u.val() < 0.0 { -one } else { one };
    let beyond = [
        (two - three * x + x3) * s,
        (one - two * x + x2) * s,
        (three * x - two) * s,
        (one - x) * s,
    ];
    std::array::from_fn(|k| if far { beyond[k] } else { near[k] })
}

/// `p(u)` (scaled by a positive factor, see [`basis`]) on any scalar.
#[inline(always)]
pub(crate) fn raw<S: Scalar>(seg: &Segment, u: S) -> GQuat<S> {
    let c = basis(u);
    std::array::from_fn(|k| {
        c[0] * S::c(seg[0][k])
            + c[1] * S::c(seg[1][k])
            + c[2] * S::c(seg[2][k])
            + c[3] * S::c(seg[3][k])
    })
}

/// The rotation at `u`, or `None` where the curve passes through zero (or its vectors are so
/// large that `p` overflows).
pub(crate) fn value(seg: &Segment, u: f64) -> Option<Quat> {
    let p: Quat = raw(seg, u);
    let m = p.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let p = p.map(|x| x / m);
    let n = crate::quat::dot(p, p).sqrt();
    Some(p.map(|x| x / n))
}

/// Structure-of-arrays copy of the segments of a block of lanes.
#[derive(Clone, Copy)]
pub(crate) struct HermLanes {
    q: [[[f64; LANES]; 4]; 4],
}

impl Default for HermLanes {
    fn default() -> Self {
        HermLanes {
            q: [[[0.0; LANES]; 4]; 4],
        }
    }
}

impl HermLanes {
    #[inline(always)]
    pub fn set(&mut self, l: usize, seg: &Segment) {
        for j in 0..4 {
            for c in 0..4 {
                self.q[j][c][l] = seg[j][c];
            }
        }
    }

    /// Evaluate every lane; `bad[l]` is set where `p` is zero or not finite (the caller
    /// takes the scalar path [`value`] there, which reports it).
    #[inline(always)]
    pub fn eval(&self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        for l in 0..LANES {
            let c = basis(u[l]);
            let p: Quat = std::array::from_fn(|k| {
                c[0] * self.q[0][k][l]
                    + c[1] * self.q[1][k][l]
                    + c[2] * self.q[2][k][l]
                    + c[3] * self.q[3][k][l]
            });
            let n2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3];
            let k = 1.0 / n2.sqrt();
            for c in 0..4 {
                out[c][l] = p[c] * k;
            }
            bad[l] = !(n2 > 0.0) | !(n2 <= f64::MAX);
        }
    }
}
