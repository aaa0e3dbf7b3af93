//! Vectorised evaluation of the keyframe curves built from slerps: per-segment arcs
//! precomputed once (so a fixed arc costs one sin/cos pair per query), variable arcs
//! computed per query, all branch-free so blocks of queries run in SIMD.

use crate::fastmath;
use crate::lanes::LANES;
use crate::quat::{add, dot, scale, sub, Quat};

/// A great arc between two unit quaternions with its constants: `Ω = 2·atan2(|a−b|, |a+b|)`,
/// `1/|a+b| = 1/(2 cos(Ω/2))`, `1/|a−b| = 1/(2 sin(Ω/2))`.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Arc {
    pub a: Quat,
    pub b: Quat,
    pub om: f64,
    pub isn: f64,
    pub idn: f64,
}

impl Arc {
    /// The arc from `a` to `b` (normalised first), followed as given (no sign flip).
    pub fn new(a: Quat, b: Quat) -> Arc {
        let a = crate::quat::normalize(a);
        let b = crate::quat::normalize(b);
        let dd = sub(a, b);
        let ss = add(a, b);
        let dn = dot(dd, dd).sqrt();
        let sn = dot(ss, ss).sqrt();
        Arc {
            a,
            b,
            om: 2.0 * fastmath::atan2_pos(dn, sn),
            isn: 1.0 / sn,
            idn: 1.0 / dn,
        }
    }
}

/// Point at parameter `u` of the arc with constants `(a, b, om, isn, idn)`, before
/// normalisation: the slerp weights `sin((1−u)Ω)/sin Ω`, `sin(uΩ)/sin Ω` from one sin/cos pair
/// of `(u − ½)Ω` (see `interp::slerp_lane_tol`). Unit to a few ulps already (the weights are
/// exact to a few ulps), which is all the inner points of a De Casteljau or Squad evaluation
/// need; the outermost result is normalised.
#[inline(always)]
pub(crate) fn arc_at_raw(a: Quat, b: Quat, om: f64, isn: f64, idn: f64, u: f64) -> Quat {
    let (sp, cp) = fastmath::sin_cos((u - 0.5) * om);
    let hc = cp * isn;
    let hs = sp * idn;
    let small = om < 1e-8;
    let ca = if small { 1.0 - u } else { hc - hs };
    let cb = if small { u } else { hc + hs };
    add(scale(a, ca), scale(b, cb))
}

/// Slerp of unit quaternions followed as given, arc computed on the spot.
#[inline(always)]
pub(crate) fn slerp_var(a: Quat, b: Quat, u: f64) -> Quat {
    let r = slerp_var_raw(a, b, u);
    scale(r, 1.0 / dot(r, r).sqrt())
}

/// [`slerp_var`] without the final normalisation (see [`arc_at_raw`]).
#[inline(always)]
pub(crate) fn slerp_var_raw(a: Quat, b: Quat, u: f64) -> Quat {
    let dd = sub(a, b);
    let ss = add(a, b);
    let dn = dot(dd, dd).sqrt();
    let sn = dot(ss, ss).sqrt();
    let om = 2.0 * fastmath::atan2_pos(dn, sn);
    arc_at_raw(a, b, om, 1.0 / sn, 1.0 / dn, u)
}

/// Structure-of-arrays copy of `N` arcs for a block of lanes.
#[derive(Clone, Copy)]
pub(crate) struct ArcLanes {
    pub a: [[f64; LANES]; 4],
    pub b: [[f64; LANES]; 4],
    pub om: [f64; LANES],
    pub isn: [f64; LANES],
    pub idn: [f64; LANES],
}

impl Default for ArcLanes {
    fn default() -> Self {
        ArcLanes {
            a: [[0.0; LANES]; 4],
            b: [[0.0; LANES]; 4],
            om: [0.0; LANES],
            isn: [0.0; LANES],
            idn: [0.0; LANES],
        }
    }
}

impl ArcLanes {
    #[inline(always)]
    pub fn set(&mut self, l: usize, arc: &Arc) {
        for c in 0..4 {
            self.a[c][l] = arc.a[c];
            self.b[c][l] = arc.b[c];
        }
        self.om[l] = arc.om;
        self.isn[l] = arc.isn;
        self.idn[l] = arc.idn;
    }
    #[inline(always)]
    pub fn at(&self, l: usize, u: f64) -> Quat {
        let r = self.raw(l, u);
        scale(r, 1.0 / dot(r, r).sqrt())
    }
    #[inline(always)]
    pub fn raw(&self, l: usize, u: f64) -> Quat {
        arc_at_raw(
            [self.a[0][l], self.a[1][l], self.a[2][l], self.a[3][l]],
            [self.b[0][l], self.b[1][l], self.b[2][l], self.b[3][l]],
            self.om[l],
            self.isn[l],
            self.idn[l],
            u,
        )
    }
}

/// Which curve a block evaluates.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Curve {
    Slerp,
    Squad,
    Bezier,
}

/// Evaluate a block: `arcs[k]` holds, per lane, the k-th precomputed arc of the lane's
/// segment (slerp: the keys; squad: keys, inner points; bézier: q→a, a→b, b→q).
#[inline(always)]
pub(crate) fn block(
    curve: Curve,
    arcs: &[ArcLanes; 3],
    u: &[f64; LANES],
    out: &mut [[f64; LANES]; 4],
) {
    match curve {
        Curve::Slerp => {
            for l in 0..LANES {
                let r = arcs[0].at(l, u[l]);
                for c in 0..4 {
                    out[c][l] = r[c];
                }
            }
        }
        Curve::Squad => {
            for l in 0..LANES {
                let uu = u[l];
                let p = arcs[0].raw(l, uu);
                let q = arcs[1].raw(l, uu);
                let r = slerp_var(p, q, 2.0 * uu * (1.0 - uu));
                for c in 0..4 {
                    out[c][l] = r[c];
                }
            }
        }
        Curve::Bezier => {
            for l in 0..LANES {
                let uu = u[l];
                let p1 = arcs[0].raw(l, uu);
                let p2 = arcs[1].raw(l, uu);
                let p3 = arcs[2].raw(l, uu);
                let r1 = slerp_var_raw(p1, p2, uu);
                let r2 = slerp_var_raw(p2, p3, uu);
                let r = slerp_var(r1, r2, uu);
                for c in 0..4 {
                    out[c][l] = r[c];
                }
            }
        }
    }
}
