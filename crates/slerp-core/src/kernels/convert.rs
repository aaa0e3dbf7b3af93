//! Axis–angle and rotation-vector conversions.

use crate::batch::{at, check_finite, check_finite_n, check_len, check_unit};
use crate::error::{CoreError, Result};
use crate::quat::{self, sinc, Quat};
use crate::real::{load, store, Real};

fn norm3(v: [f64; 3]) -> f64 {
    quat::norm([v[0], v[1], v[2], 0.0])
}

/// Rotation by `angle` (radians) about `axis` (any non-zero finite length, subnormal ones
/// included; it is normalised). An angle of 0 gives the identity for every axis, the zero
/// axis included; a zero axis with any other angle gives NaN (batch callers check).
#[inline]
pub fn from_axis_angle(axis: [f64; 3], angle: f64) -> Quat {
    if angle == 0.0 {
        return quat::IDENTITY;
    }
    let u = crate::vectors::unit3(axis);
    let s = (angle / 2.0).sin();
    [u[0] * s, u[1] * s, u[2] * s, (angle / 2.0).cos()]
}

/// Unit axis and angle in [0, π] of a unit quaternion. The identity gives axis (1, 0, 0) and
/// angle 0; a half-turn gives the axis with the canonical sign (first non-zero component > 0).
#[inline]
pub fn as_axis_angle(q: Quat) -> ([f64; 3], f64) {
    let q = quat::canonical(quat::normalize(q));
    let v = [q[0], q[1], q[2]];
    let s = norm3(v);
    let angle = 2.0 * s.atan2(q[3]);
    if s == 0.0 {
        ([1.0, 0.0, 0.0], 0.0)
    } else {
        ([v[0] / s, v[1] / s, v[2] / s], angle)
    }
}

/// Rotation of the rotation vector `v` (axis × angle in radians).
#[inline]
pub fn from_rotvec(v: [f64; 3]) -> Quat {
    let a = norm3(v);
    let k = 0.5 * sinc(a / 2.0);
    [v[0] * k, v[1] * k, v[2] * k, (a / 2.0).cos()]
}

/// Rotation vector (angle in [0, π]) of a unit quaternion.
#[inline]
pub fn as_rotvec(q: Quat) -> [f64; 3] {
    let q = quat::canonical(quat::normalize(q));
    let s = norm3([q[0], q[1], q[2]]);
    let k = if s > 0.0 {
        2.0 * s.atan2(q[3]) / s
    } else {
        2.0 / q[3]
    };
    [q[0] * k, q[1] * k, q[2] * k]
}

/// Batch [`from_axis_angle`]; `degrees` selects the unit of `angle`. A zero axis is an error
/// unless its angle is 0.
pub fn from_axis_angle_into<T: Real>(
    out: &mut [[T; 4]],
    axis: &[[T; 3]],
    angle: &[T],
    degrees: bool,
) -> Result<()> {
    check_len("axis", axis, out.len())?;
    check_len("angle", angle, out.len())?;
    check_finite_n("axis", axis)?;
    check_finite("angle", angle)?;
    for (i, o) in out.iter_mut().enumerate() {
        let mut a = at(angle, i).to_f64();
        if degrees {
            a = a.to_radians();
        }
        let ax = load(at(axis, i));
        if a != 0.0 && norm3(ax) == 0.0 {
            return Err(CoreError::Degenerate {
                arg: "axis",
                index: i,
                what: "is the zero vector, which has no direction (only an angle of 0 is \
                       defined about it: the identity)"
                    .into(),
            });
        }
        *o = store(from_axis_angle(ax, a));
    }
    Ok(())
}

/// Batch [`as_axis_angle`].
pub fn as_axis_angle_into<T: Real>(
    axis: &mut [[T; 3]],
    angle: &mut [T],
    q: &[[T; 4]],
    degrees: bool,
) -> Result<()> {
    check_len("q", q, axis.len())?;
    if angle.len() != axis.len() {
        return Err(CoreError::Length {
            arg: "angle",
            expected: axis.len().to_string(),
            got: angle.len(),
        });
    }
    check_unit("q", q)?;
    for i in 0..axis.len() {
        let (ax, mut an) = as_axis_angle(load(at(q, i)));
        if degrees {
            an = an.to_degrees();
        }
        axis[i] = store(ax);
        angle[i] = T::from_f64(an);
    }
    Ok(())
}

/// Batch [`from_rotvec`]; `degrees` selects the unit of the vectors' lengths.
pub fn from_rotvec_into<T: Real>(out: &mut [[T; 4]], v: &[[T; 3]], degrees: bool) -> Result<()> {
    check_len("v", v, out.len())?;
    check_finite_n("v", v)?;
    for (i, o) in out.iter_mut().enumerate() {
        let mut r = load(at(v, i));
        if degrees {
            r = r.map(f64::to_radians);
        }
        *o = store(from_rotvec(r));
    }
    Ok(())
}

/// Batch [`as_rotvec`].
pub fn as_rotvec_into<T: Real>(out: &mut [[T; 3]], q: &[[T; 4]], degrees: bool) -> Result<()> {
    check_len("q", q, out.len())?;
    check_unit("q", q)?;
    for (i, o) in out.iter_mut().enumerate() {
        let mut r = as_rotvec(load(at(q, i)));
        if degrees {
            r = r.map(f64::to_degrees);
        }
        *o = store(r);
    }
    Ok(())
}
