//! scipy's conventions reproduced, for the `slerp.scipy` façade (as [`crate::glm`] reproduces
//! GLM's): the arithmetic is this crate's, the conventions where scipy's results differ from
//! this crate's own are scipy's.
//!
//! * [`as_matrix`]: the rotation matrix in the homogeneous form
//!   `(w² + x² − y² − z², 2(xy − zw), …) / |q|²`, which is exact where the quaternion's
//!   components are equal in magnitude (a quarter turn about an axis gives exact zeros on the
//!   diagonal, as scipy's); [`crate::matrix::as_matrix`] uses `1 − 2(y² + z²)`.
//! * [`from_matrix_into`]: the nearest rotation ([`crate::matrix::from_matrix_into`]) with
//!   scipy's sign (Shepperd's: the component of largest magnitude positive, the first of
//!   x, y, z, w among equals) instead of `w ≥ 0`, and scipy's refusal of a non-positive
//!   determinant (a singular matrix too, which has a nearest rotation).
//! * [`compose_into`]: the product renormalised, as scipy's composition.
//! * [`approx_equal_into`]: scipy's shape-(1,) answer for one pair is the caller's; the
//!   angle is [`crate::ops::angle_between_into`]'s.
//! * [`as_euler_into`]: this crate's exact angles, and whether any is within scipy's 1e-7 rad
//!   of gimbal lock ([`near_lock`]), where scipy warns.

use crate::batch::{at, check_finite_n, check_len};
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat};
use crate::real::{load, store, Real};

/// The rotation matrix (row-major) of a non-zero quaternion in the homogeneous form, divided
/// by `|q|²`.
#[inline]
pub fn as_matrix(q: Quat) -> [f64; 9] {
    let [x, y, z, w] = q;
    let (xx, yy, zz, ww) = (x * x, y * y, z * z, w * w);
    let s = 1.0 / (xx + yy + zz + ww);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (xw, yw, zw) = (x * w, y * w, z * w);
    [
        (ww + xx - yy - zz) * s,
        2.0 * (xy - zw) * s,
        2.0 * (xz + yw) * s,
        2.0 * (xy + zw) * s,
        (ww - xx + yy - zz) * s,
        2.0 * (yz - xw) * s,
        2.0 * (xz - yw) * s,
        2.0 * (yz + xw) * s,
        (ww - xx - yy + zz) * s,
    ]
}

/// `q` or `−q`: the one whose component of largest magnitude is positive (the first of x, y,
/// z, w among equals): the sign of Shepperd's method, and scipy's `from_matrix`.
#[inline]
pub fn shepperd_sign(q: Quat) -> Quat {
    // branch-free (the largest component of random rotations is unpredictable): the
    // component kept is the first of largest magnitude, as a strict `>` scan finds it
    let (mut best, mut v) = (q[0].abs(), q[0]);
    for &c in &q[1..] {
        let gt = c.abs() > best;
        best = if gt { c.abs() } else { best };
        v = if gt { c } else { v };
    }
    if v < 0.0 {
        quat::neg(q)
    } else {
        q
    }
}

/// `e` with its item index moved by `by` (an error of the items from `by` on).
fn shifted(e: CoreError, by: usize) -> CoreError {
    match e {
        CoreError::NonFinite { arg, index } => CoreError::NonFinite {
            arg,
            index: index + by,
        },
        CoreError::Degenerate { arg, index, what } => CoreError::Degenerate {
            arg,
            index: index + by,
            what,
        },
        other => other,
    }
}

/// Batch [`as_matrix`] of unit quaternions into 3×3 row-major matrices
/// (`out.len() == 9 · q.len()`).
pub fn as_matrix_into<T: Real>(out: &mut [T], q: &[[T; 4]]) -> Result<()> {
    if out.len() != 9 * q.len() {
        return Err(CoreError::Length {
            arg: "out",
            expected: (9 * q.len()).to_string(),
            got: out.len(),
        });
    }
    crate::batch::check_unit("q", q)?;
    let (chunks, _) = out.as_chunks_mut::<9>();
    crate::par::run(chunks, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            *o = store(as_matrix(load(&q[start + k])));
        }
        Ok(())
    })
}

/// The quaternions (scipy's sign, [`shepperd_sign`]) of the rotations nearest to 3×3
/// matrices (`m.len() == 9 · out.len()`), refusing a non-positive determinant
/// ([`crate::rigid::check_frames`]).
pub fn from_matrix_into<T: Real>(out: &mut [[T; 4]], m: &[T]) -> Result<()> {
    if m.len() != 9 * out.len() {
        return Err(CoreError::Length {
            arg: "matrix",
            expected: (9 * out.len()).to_string(),
            got: m.len(),
        });
    }
    // the frames checked in parallel (out only splits the items; the first bad one named)
    crate::par::run(out, |start, chunk| {
        let part = &m[start * 9..(start + chunk.len()) * 9];
        crate::rigid::check_frames("matrix", part, 3).map_err(|e| shifted(e, start))
    })?;
    crate::matrix::from_matrix_into(out, m, 3)?;
    crate::par::run(out, |_, chunk| {
        for o in chunk.iter_mut() {
            *o = store(shepperd_sign(load(o)));
        }
        Ok(())
    })
}

/// scipy's gimbal-lock threshold: a middle Euler angle within this many radians of a lock
/// value.
pub const GIMBAL: f64 = 1e-7;

/// Whether a middle Euler angle `b` (radians, or degrees with `degrees`) is within [`GIMBAL`]
/// rad of its lock values: 0 and π for proper sequences (`proper`: first axis = third), ±π/2
/// for Tait–Bryan ones. (The threshold in degrees is Python's `math.degrees(1e-7)`, bit for
/// bit, as the façade's own check on arrays.) NaN is near nothing.
#[inline]
pub fn near_lock(b: f64, proper: bool, degrees: bool) -> bool {
    let (eps, half) = if degrees {
        ((180.0 / std::f64::consts::PI) * GIMBAL, 90.0)
    } else {
        (GIMBAL, std::f64::consts::FRAC_PI_2)
    };
    if proper {
        b <= eps || b >= 2.0 * half - eps
    } else {
        b <= -(half - eps) || b >= half - eps
    }
}

/// [`crate::euler::as_euler_into`], returning whether any middle angle is [`near_lock`].
pub fn as_euler_into<T: Real>(
    out: &mut [[T; 3]],
    q: &[[T; 4]],
    seq: crate::euler::EulerSeq,
    degrees: bool,
) -> Result<bool> {
    crate::euler::as_euler_into(out, q, seq, degrees)?;
    let proper = seq.axes[0] == seq.axes[2];
    Ok(out
        .iter()
        .any(|e| near_lock(e[1].to_f64(), proper, degrees)))
}

/// `out[i] = angle(p_i, q_i) < tol` (scipy's `approx_equal`): the angles of
/// [`crate::ops::angle_between_into`] (unit quaternions; each input `out.len()` items or one);
/// a NaN `tol` is equal to nothing.
pub fn approx_equal_into<T: Real>(
    out: &mut [bool],
    p: &[[T; 4]],
    q: &[[T; 4]],
    tol: f64,
) -> Result<()> {
    let mut ang = crate::error::try_vec("out", out.len(), T::from_f64(0.0))?;
    crate::ops::angle_between_into(&mut ang, p, q)?;
    for (o, a) in out.iter_mut().zip(&ang) {
        *o = a.to_f64() < tol;
    }
    Ok(())
}

/// `out = normalize(p q)`: scipy's composition (any finite non-zero quaternions).
pub fn compose_into<T: Real>(out: &mut [[T; 4]], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    check_finite_n("p", p)?;
    check_finite_n("q", q)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            let r = quat::mul(load(at(p, i)), load(at(q, i)));
            let n = quat::norm(r);
            if !(n > 0.0 && n.is_finite()) {
                return Err(crate::error::CoreError::Degenerate {
                    arg: "p",
                    index: i,
                    what: "times q is zero or overflows: no rotation".into(),
                });
            }
            *o = store(quat::scale(r, 1.0 / n));
        }
        Ok(())
    })
}
