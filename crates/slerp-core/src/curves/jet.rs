//! Second-order jets: a value with its first and second derivatives with respect to time,
//! `(v, v', v'')`, propagated exactly through every operation (forward-mode automatic
//! differentiation, truncated at order 2).
//!
//! The keyframe curves are written once, generically over [`Scalar`], and evaluated either on
//! `f64` (the rotation) or on [`Jet`] (the rotation with its exact first and second time
//! derivatives, from which angular velocity and acceleration follow). No finite differences.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The scalar operations the curves need.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant.
    fn c(v: f64) -> Self;
    /// The value (order 0).
    fn val(self) -> f64;
    /// Square root (of a positive value).
    fn sqrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
}

impl Scalar for f64 {
    #[inline(always)]
    fn c(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn val(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// `(value, first derivative, second derivative)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    /// value
    pub v: f64,
    /// first derivative
    pub d: f64,
    /// second derivative
    pub dd: f64,
}

impl Jet {
    /// A jet from its three parts.
    pub const fn new(v: f64, d: f64, dd: f64) -> Jet {
        Jet { v, d, dd }
    }
    /// Apply a scalar function with known `f(x), f'(x), f''(x)` (chain rule).
    #[inline(always)]
    fn chain(self, f: f64, f1: f64, f2: f64) -> Jet {
        Jet {
            v: f,
            d: f1 * self.d,
            dd: f2 * self.d * self.d + f1 * self.dd,
        }
    }
}

impl Add for Jet {
    type Output = Jet;
    #[inline(always)]
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}

impl Sub for Jet {
    type Output = Jet;
    #[inline(always)]
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}

impl Neg for Jet {
    type Output = Jet;
    #[inline(always)]
    fn neg(self) -> Jet {
        Jet {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
}

impl Mul for Jet {
    type Output = Jet;
    #[inline(always)]
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}

impl Div for Jet {
    type Output = Jet;
    #[inline(always)]
    fn div(self, o: Jet) -> Jet {
        let r = 1.0 / o.v;
        self * o.chain(r, -r * r, 2.0 * r * r * r)
    }
}

impl Scalar for Jet {
    #[inline(always)]
    fn c(v: f64) -> Self {
        Jet { v, d: 0.0, dd: 0.0 }
    }
    #[inline(always)]
    fn val(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        let y = self;
        let den = x.v * x.v + y.v * y.v;
        let n = x.v * y.d - y.v * x.d;
        let d1 = n / den;
        let n1 = x.v * y.dd - y.v * x.dd;
        let den1 = 2.0 * (x.v * x.d + y.v * y.d);
        Jet {
            v: y.v.atan2(x.v),
            d: d1,
            dd: (n1 * den - n * den1) / (den * den),
        }
    }
}

/// A quaternion `[x, y, z, w]` over any [`Scalar`].
pub type GQuat<S> = [S; 4];

/// Lift a constant quaternion.
#[inline(always)]
pub fn lift<S: Scalar>(q: [f64; 4]) -> GQuat<S> {
    q.map(S::c)
}

/// The value part of a quaternion.
#[inline(always)]
pub fn value<S: Scalar>(q: GQuat<S>) -> [f64; 4] {
    q.map(|s| s.val())
}

/// Hamilton product.
#[inline(always)]
pub fn gmul<S: Scalar>(p: GQuat<S>, q: GQuat<S>) -> GQuat<S> {
    let [px, py, pz, pw] = p;
    let [qx, qy, qz, qw] = q;
    [
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
        pw * qw - px * qx - py * qy - pz * qz,
    ]
}

/// Conjugate.
#[inline(always)]
pub fn gconj<S: Scalar>(q: GQuat<S>) -> GQuat<S> {
    [-q[0], -q[1], -q[2], q[3]]
}

/// `s q`.
#[inline(always)]
pub fn gscale<S: Scalar>(q: GQuat<S>, s: S) -> GQuat<S> {
    [q[0] * s, q[1] * s, q[2] * s, q[3] * s]
}

/// `q / |q|`.
#[inline(always)]
pub fn gnormalize<S: Scalar>(q: GQuat<S>) -> GQuat<S> {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// Below this squared angle the even series are used (their truncation error is < 1e-24).
const SERIES: f64 = 1e-8;

/// `exp` of a pure quaternion `(p, 0)`: `(p sinc|p|, cos|p|)`, smooth at `p = 0`.
#[inline(always)]
pub fn gexp_pure<S: Scalar>(p: [S; 3]) -> GQuat<S> {
    let y = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    let (k, c) = if y.val() > SERIES {
        // |p|² overflows past |p| ≈ 1e154 (a far extrapolation): then scale before squaring
        let n = if y.val() <= 1e300 {
            y.sqrt()
        } else {
            let m = p.iter().fold(S::c(0.0), |m, &x| {
                let a = if x.val() < 0.0 { -x } else { x };
                if a.val() > m.val() {
                    a
                } else {
                    m
                }
            });
            let s: [S; 3] = std::array::from_fn(|i| p[i] / m);
            m * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt()
        };
        (n.sin() / n, n.cos())
    } else {
        (
            S::c(1.0) - y / S::c(6.0) + y * y / S::c(120.0),
            S::c(1.0) - y / S::c(2.0) + y * y / S::c(24.0),
        )
    };
    [p[0] * k, p[1] * k, p[2] * k, c]
}

/// `log` of a unit quaternion with `w > 0`-side principal branch: the vector `v̂ atan2(|v|, w)`,
/// smooth at `v = 0`.
#[inline(always)]
pub fn glog_unit<S: Scalar>(q: GQuat<S>) -> [S; 3] {
    let y = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
    let k = if y.val() > SERIES {
        let n = y.sqrt();
        n.atan2(q[3]) / n
    } else {
        // atan(n/w)/n = (1 − z/3 + z²/5 − …)/w with z = n²/w², exact to 1e-24 here
        let z = y / (q[3] * q[3]);
        (S::c(1.0) - z / S::c(3.0) + z * z / S::c(5.0)) / q[3]
    };
    [q[0] * k, q[1] * k, q[2] * k]
}

/// Slerp `a (a⁻¹ b)^w` of unit quaternions, generic (used for jets and for the keyframe
/// curves' inner evaluations).
#[inline(always)]
pub fn gslerp<S: Scalar>(a: GQuat<S>, b: GQuat<S>, w: S) -> GQuat<S> {
    let l = glog_unit(gmul(gconj(a), b));
    gmul(a, gexp_pure([l[0] * w, l[1] * w, l[2] * w]))
}

/// World-frame angular velocity `vec(2 q' q*)` and acceleration `vec(2 q'' q*)` of a unit
/// quaternion jet (rad per time unit, rad per time unit²).
pub fn angular(q: GQuat<Jet>) -> ([f64; 3], [f64; 3]) {
    let v = q.map(|s| s.v);
    let d = q.map(|s| s.d);
    let dd = q.map(|s| s.dd);
    let c = crate::quat::conj(v);
    let w1 = crate::quat::mul(d, c);
    let w2 = crate::quat::mul(dd, c);
    (
        [2.0 * w1[0], 2.0 * w1[1], 2.0 * w1[2]],
        [2.0 * w2[0], 2.0 * w2[1], 2.0 * w2[2]],
    )
}
