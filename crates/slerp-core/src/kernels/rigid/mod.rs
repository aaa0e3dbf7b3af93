//! Rigid motions as unit dual quaternions: conversions, composition, screw-linear
//! interpolation (ScLERP), dual-quaternion linear blending (DLB) and keyed rigid tracks.
//!
//! ## Layout
//! A dual quaternion `σ = r + ε d` is `[f64; 8]`: the **real part `r` then the dual part `d`,
//! each (x, y, z, w)** (scalar last, as every quaternion in this crate). The rigid motion
//! `x ↦ R(r) x + t` (rotate, then translate) is the unit dual quaternion
//! `σ = r + ε ½ (t, 0) r`: `r` a unit quaternion and `d = ½ t r`, so that `|r| = 1` and
//! `r·d = 0`; `t = 2 vec(d r*)`. `σ` and `−σ` are the same motion. Products compose as
//! quaternions do: `a b` applies `b` first, then `a`.
//!
//! ## Screws
//! Every rigid motion is a screw: a rotation by θ about a line and a slide `s` along it
//! (Chasles). Its logarithm is the pure dual quaternion `½ (ω + ε v)` with the *twist*
//! `(ω, v)`: `ω` the rotation vector and `v` the linear velocity of the body point at the
//! origin, so that `σ = exp(½ (ω + ε v))` and the matrix is the SE(3) exponential of the
//! twist (scipy's `exp_coords`). [`log`] and [`exp`] are written with `sinc` forms that are
//! exact at θ = 0 (a pure translation: `ω = 0`, `v = t`) and stay well conditioned up to the
//! half-turn θ = π (the branch with `r_w ≥ 0` is taken, so the half-angle is at most π/2 and
//! `sinc` at least 2/π: no division by a small number anywhere).
//!
//! * ScLERP: `sclerp(σ0, σ1, t) = σ0 (σ0* σ1)^t = σ0 exp(t log(σ0* σ1))`, the screw motion at
//!   constant angular and linear velocity; its real part is exactly the slerp of the rotations.
//! * DLB (Kavan et al. 2007): `Σ wᵢ σᵢ` (signs aligned with a pivot), normalised as a dual
//!   number: `r = b_r/|b_r|`, `t = 2 vec(b_d b_r*)/|b_r|²` — the rigid analogue of nlerp. For
//!   two motions at weights `(1 − t, t)` it meets ScLERP at `t = ½` exactly (in exact
//!   arithmetic) and at both ends.

use crate::error::{CoreError, Result};
use crate::interp::Path;
use crate::quat::{self, sinc, Quat};
use crate::real::{load, Real};

/// A dual quaternion `[r_x, r_y, r_z, r_w, d_x, d_y, d_z, d_w]`: real part, then dual part.
pub type Dq = [f64; 8];

/// The identity motion.
pub const IDENTITY: Dq = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];

/// A 4×4 homogeneous matrix, row-major, acting on column vectors.
pub type Mat4 = [f64; 16];

#[inline(always)]
pub(crate) fn real(a: &Dq) -> Quat {
    [a[0], a[1], a[2], a[3]]
}

#[inline(always)]
fn dual(a: &Dq) -> Quat {
    [a[4], a[5], a[6], a[7]]
}

#[inline(always)]
fn join(r: Quat, d: Quat) -> Dq {
    [r[0], r[1], r[2], r[3], d[0], d[1], d[2], d[3]]
}

#[inline(always)]
fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn norm3(v: [f64; 3]) -> f64 {
    quat::norm([v[0], v[1], v[2], 0.0])
}

#[inline(always)]
pub(crate) fn scale3(v: [f64; 3], s: f64) -> [f64; 3] {
    [v[0] * s, v[1] * s, v[2] * s]
}

#[inline(always)]
fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn vec_of(q: Quat) -> [f64; 3] {
    [q[0], q[1], q[2]]
}

/// The unit dual quaternion of `x ↦ R(r) x + t` (`r` a unit quaternion): `r + ε ½ (t, 0) r`.
#[inline]
pub fn from_rt(r: Quat, t: [f64; 3]) -> Dq {
    let d = quat::scale(quat::mul([t[0], t[1], t[2], 0.0], r), 0.5);
    join(r, d)
}

/// The rotation (the real part, as stored) and translation `t = 2 vec(d r*)` of a unit dual
/// quaternion.
#[inline]
pub fn to_rt(a: &Dq) -> (Quat, [f64; 3]) {
    let r = real(a);
    let t = quat::mul(dual(a), quat::conj(r));
    (r, [2.0 * t[0], 2.0 * t[1], 2.0 * t[2]])
}

/// Dual-quaternion product `a b` (`b` first, then `a`): `a_r b_r + ε (a_r b_d + a_d b_r)`.
#[inline]
pub fn mul(a: &Dq, b: &Dq) -> Dq {
    let (ar, ad, br, bd) = (real(a), dual(a), real(b), dual(b));
    join(
        quat::mul(ar, br),
        quat::add(quat::mul(ar, bd), quat::mul(ad, br)),
    )
}

/// The quaternion conjugate of both parts, `r* + ε d*`: the inverse of a unit dual quaternion.
#[inline]
pub fn conj(a: &Dq) -> Dq {
    join(quat::conj(real(a)), quat::conj(dual(a)))
}

/// `−σ`, the same motion.
#[inline]
pub fn neg(a: &Dq) -> Dq {
    a.map(|v| -v)
}

/// Normalise as a dual number: `r' = r/|r|`, `d' = d/|r| − (r'·d/|r|) r'` (unit real part, dual
/// part orthogonal to it; the translation `2 vec(d r*)/|r|²` is kept). The real part must be
/// non-zero (batch callers check).
#[inline]
pub fn normalize(a: &Dq) -> Dq {
    let n = quat::norm(real(a));
    let r = quat::scale(real(a), 1.0 / n);
    let d = quat::scale(dual(a), 1.0 / n);
    let d = quat::sub(d, quat::scale(r, quat::dot(r, d)));
    join(r, d)
}

/// Rigid motion of a point: `R x + t`, or the inverse motion `R*(x − t)`.
#[inline]
pub fn transform(a: &Dq, x: [f64; 3], inverse: bool) -> [f64; 3] {
    let (r, t) = to_rt(a);
    if inverse {
        crate::rotate::rotate(r, sub3(x, t), true)
    } else {
        let y = crate::rotate::rotate(r, x, false);
        [y[0] + t[0], y[1] + t[1], y[2] + t[2]]
    }
}

/// `(cos φ − sinc φ)/φ²` (the derivative of `sinc` over φ), by its series below 0.5 (no
/// cancellation), else directly; −1/3 at φ = 0.
#[inline]
fn sinc_slope(phi: f64) -> f64 {
    let x = phi * phi;
    if phi.abs() < 0.5 {
        // Σ_{k≥1} (−1)^k 2k x^{k−1} / (2k+1)!, to k = 7 (error below 1e-16 relative at 0.5)
        let c = [
            -1.0 / 3.0,
            1.0 / 30.0,
            -1.0 / 840.0,
            1.0 / 45360.0,
            -1.0 / 3991680.0,
            1.0 / 518918400.0,
            -1.0 / 93405312000.0,
        ];
        let mut s = 0.0;
        for k in (0..c.len()).rev() {
            s = s * x + c[k];
        }
        s
    } else {
        (phi.cos() - sinc(phi)) / x
    }
}

/// The logarithm `(a, b)` of a unit dual quaternion, `σ = exp(a + ε b)`: `a` is half the
/// rotation vector and `b` half the twist's linear velocity. The branch with `r_w ≥ 0` is used
/// (`−σ` is taken when `r_w < 0`), so `|a| ≤ π/2`: the shortest screw. With `φ = |a|`:
/// `a·b = −d_w / sinc φ` and `b = (vec d − (a·b) a (cos φ − sinc φ)/φ²) / sinc φ`.
#[inline]
pub fn log(s: &Dq) -> ([f64; 3], [f64; 3]) {
    let s = if s[3] < 0.0 { neg(s) } else { *s };
    log_branch(&s)
}

/// [`log`] without the sign choice: the real part as given, `φ` in [0, π]. Exactly at
/// `φ = π` (`r = (0, 0, 0, −1)`) the axis is undefined (callers reject it).
#[inline]
fn log_branch(s: &Dq) -> ([f64; 3], [f64; 3]) {
    let r = real(s);
    let v = vec_of(r);
    let sn = norm3(v);
    let phi = sn.atan2(r[3]);
    let a = if sn > 0.0 {
        scale3(quat::unit3(v), phi)
    } else {
        [0.0; 3]
    };
    let sc = sinc(phi);
    let ab = -s[7] / sc;
    let b = scale3(
        sub3([s[4], s[5], s[6]], scale3(a, ab * sinc_slope(phi))),
        1.0 / sc,
    );
    (a, b)
}

/// The exponential of the pure dual quaternion `a + ε b`: `(sinc φ a, cos φ) + ε (sinc φ b +
/// (a·b) a (cos φ − sinc φ)/φ², −sinc φ (a·b))`, `φ = |a|`; a unit dual quaternion.
#[inline]
pub fn exp(a: [f64; 3], b: [f64; 3]) -> Dq {
    let phi = norm3(a);
    let sc = sinc(phi);
    let ab = dot3(a, b);
    let k = ab * sinc_slope(phi);
    [
        sc * a[0],
        sc * a[1],
        sc * a[2],
        phi.cos(),
        sc * b[0] + k * a[0],
        sc * b[1] + k * a[1],
        sc * b[2] + k * a[2],
        -sc * ab,
    ]
}

/// The twist `(ω, v)` of a unit dual quaternion (scipy's exponential coordinates): `2 log σ`,
/// `ω` of length θ in [0, π].
#[inline]
pub fn as_exp_coords(s: &Dq) -> [f64; 6] {
    let (a, b) = log(s);
    [
        2.0 * a[0],
        2.0 * a[1],
        2.0 * a[2],
        2.0 * b[0],
        2.0 * b[1],
        2.0 * b[2],
    ]
}

/// The unit dual quaternion of the twist `(ω, v)`: `exp(½ (ω + ε v))`.
#[inline]
pub fn from_exp_coords(x: [f64; 6]) -> Dq {
    exp(
        [0.5 * x[0], 0.5 * x[1], 0.5 * x[2]],
        [0.5 * x[3], 0.5 * x[4], 0.5 * x[5]],
    )
}

/// `σ^u = exp(u log σ)` (shortest screw): the screw of `σ` scaled to the fraction `u` of its
/// angle and slide.
#[inline]
pub fn power(s: &Dq, u: f64) -> Dq {
    let (a, b) = log(s);
    exp(scale3(a, u), scale3(b, u))
}

/// The end the path goes to: `σ1`, or `−σ1` on the short path when `r0·r1 < 0`.
#[inline]
pub fn path_end(s0: &Dq, s1: &Dq, path: Path) -> Dq {
    if path == Path::Short && quat::dot(real(s0), real(s1)) < 0.0 {
        neg(s1)
    } else {
        *s1
    }
}

/// Screw-linear interpolation `σ0 exp(t log(σ0* σ1'))` with `σ1'` the path end; no checks.
///
/// * `t = 0` returns `σ0` and `t = 1` the path end, bit for bit as given.
/// * The motion is a screw at constant angular and linear velocity (for any real `t`,
///   extrapolation included); its real part is the slerp of `r0` and `r1'`.
/// * A pure translation between the ends (`r0 = r1'`) moves the translation linearly; a pure
///   rotation about an axis through the origin keeps `t = 0` and slerps the rotation.
/// * The oriented path with `r0* r1 = −1` exactly (a full turn) has no unique screw: the
///   result is meaningless; [`sclerp_into`] rejects it.
#[inline]
pub fn sclerp(s0: &Dq, s1: &Dq, t: f64, path: Path) -> Dq {
    let e1 = path_end(s0, s1, path);
    if t == 0.0 {
        return *s0;
    }
    if t == 1.0 {
        return e1;
    }
    let delta = mul(&conj(s0), &e1);
    let (a, b) = log_branch(&delta);
    mul(s0, &exp(scale3(a, t), scale3(b, t)))
}

/// Normalised linear blend of two motions at weights `(1 − t, t)` (DLB of a pair, the rigid
/// nlerp): `normalize((1 − t) σ0 + t σ1')`; `t = 0` and `t = 1` return the ends bit for bit.
#[inline]
pub fn dlb(s0: &Dq, s1: &Dq, t: f64, path: Path) -> Dq {
    let e1 = path_end(s0, s1, path);
    if t == 0.0 {
        return *s0;
    }
    if t == 1.0 {
        return e1;
    }
    let u = 1.0 - t;
    let b: Dq = std::array::from_fn(|k| u * s0[k] + t * e1[k]);
    normalize(&b)
}

/// Dual-quaternion linear blending (Kavan et al. 2007) of `items` with `weights`: every item
/// is sign-aligned with the pivot (the item of largest |weight|, the first among equals:
/// negated when its real part has a negative dot product with the pivot's), summed with its
/// weight and normalised ([`normalize`]). `None` when the weights sum to zero or the blended
/// real part is zero (no rotation).
pub fn blend(items: &[Dq], weight: impl Fn(usize) -> f64) -> Option<Dq> {
    let mut pivot = 0;
    let mut wmax = -1.0;
    let mut wsum = 0.0;
    for i in 0..items.len() {
        let w = weight(i);
        wsum += w;
        if w.abs() > wmax {
            wmax = w.abs();
            pivot = i;
        }
    }
    if items.is_empty() || wsum == 0.0 {
        return None;
    }
    let pr = real(&items[pivot]);
    let mut b = [0.0; 8];
    for (i, s) in items.iter().enumerate() {
        let w = weight(i);
        let w = if quat::dot(real(s), pr) < 0.0 { -w } else { w };
        for k in 0..8 {
            b[k] += w * s[k];
        }
    }
    if quat::norm(real(&b)) == 0.0 {
        return None;
    }
    Some(normalize(&b))
}

/// The unit dual quaternion of a 4×4 homogeneous matrix: its translation column, and the
/// rotation nearest (Frobenius) to its 3×3 block ([`crate::matrix::from_matrix`]).
pub fn from_matrix(m: &Mat4) -> std::result::Result<Dq, crate::matrix::MatrixProblem> {
    let b: crate::matrix::Mat3 = std::array::from_fn(|k| m[(k / 3) * 4 + k % 3]);
    let r = crate::matrix::from_matrix(&b)?;
    Ok(from_rt(r, [m[3], m[7], m[11]]))
}

/// The 4×4 homogeneous matrix (row-major) of a unit dual quaternion.
pub fn as_matrix(s: &Dq) -> Mat4 {
    let (r, t) = to_rt(s);
    let m = crate::matrix::as_matrix(r);
    [
        m[0], m[1], m[2], t[0], m[3], m[4], m[5], t[1], m[6], m[7], m[8], t[2], 0.0, 0.0, 0.0, 1.0,
    ]
}

// ---------------------------------------------------------------------------------------------
// validation
// ---------------------------------------------------------------------------------------------

/// Every dual quaternion finite and unit within `T::UNIT_TOL`: `| |r| − 1 | ≤ tol` and
/// `|r·d| ≤ tol · max(1, |d|)` (the dual part grows with the translation, and so does the
/// rounding of `r·d`).
pub fn check_unit_dq<T: Real>(arg: &'static str, s: &[[T; 8]]) -> Result<()> {
    for (index, x) in s.iter().enumerate() {
        let x = load(x);
        if !x.iter().all(|v| v.is_finite()) {
            return Err(CoreError::NonFinite { arg, index });
        }
        let n = quat::norm(real(&x));
        if (n - 1.0).abs() > T::UNIT_TOL {
            return Err(CoreError::NotUnit {
                arg,
                index,
                norm: n,
                tol: T::UNIT_TOL,
                of: "dual quaternion (real part)",
            });
        }
        let d = dual(&x);
        let o = quat::dot(real(&x), d);
        if o.abs() > T::UNIT_TOL * quat::norm(d).max(1.0) {
            return Err(CoreError::Degenerate {
                arg,
                index,
                what: format!(
                    "is not a unit dual quaternion: its dual part is not orthogonal to its real \
                     part (r·d = {o:e}; allowed {:e} x max(1, |d|)); normalize it first",
                    T::UNIT_TOL
                ),
            });
        }
    }
    Ok(())
}

/// Rotation or homogeneous matrices that are proper frames: finite, the 3×3 block with a
/// positive determinant (not a reflection, not singular), and for `dim = 4` the last row
/// exactly `[0, 0, 0, 1]`. `m` holds `dim × dim` row-major matrices.
pub fn check_frames<T: Real>(arg: &'static str, m: &[T], dim: usize) -> Result<()> {
    if dim != 3 && dim != 4 {
        return Err(CoreError::InvalidArgument {
            arg,
            what: format!("must hold 3x3 or 4x4 matrices, got {dim}x{dim}"),
        });
    }
    let sz = dim * dim;
    if !m.len().is_multiple_of(sz) {
        return Err(CoreError::Length {
            arg,
            expected: format!("a multiple of {sz}"),
            got: m.len(),
        });
    }
    for (index, x) in m.chunks_exact(sz).enumerate() {
        if x.iter().any(|v| !v.to_f64().is_finite()) {
            return Err(CoreError::NonFinite { arg, index });
        }
        if dim == 4 {
            let last = [x[12], x[13], x[14], x[15]].map(|v| v.to_f64());
            if last != [0.0, 0.0, 0.0, 1.0] {
                return Err(CoreError::Degenerate {
                    arg,
                    index,
                    what: format!(
                        "is not a rigid transform: its last row must be exactly [0, 0, 0, 1], \
                         got {last:?}"
                    ),
                });
            }
        }
        let b: [f64; 9] = std::array::from_fn(|k| x[(k / 3) * dim + k % 3].to_f64());
        let det = b[0] * (b[4] * b[8] - b[5] * b[7]) - b[1] * (b[3] * b[8] - b[5] * b[6])
            + b[2] * (b[3] * b[7] - b[4] * b[6]);
        if !(det > 0.0) {
            return Err(CoreError::Degenerate {
                arg,
                index,
                what: format!(
                    "has a non-positive determinant ({det:e}): a reflection or a singular \
                     matrix, not a rotation"
                ),
            });
        }
    }
    Ok(())
}

mod kernels;

pub use kernels::*;
