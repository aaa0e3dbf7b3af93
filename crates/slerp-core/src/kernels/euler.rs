//! Euler angles: all 12 sequences, intrinsic (`"XYZ"`, upper case: rotations about the moving
//! body axes) and extrinsic (`"xyz"`, lower case: about the fixed world axes), named as scipy
//! names them. Angles in radians unless a function says otherwise.
//!
//! Quaternion → angles uses the direct method of Bernardes & Zwaan (2022), the one scipy uses:
//! one `atan2` per angle, accurate everywhere, no matrix in between.

use std::f64::consts::PI;

use crate::batch::{at, check_finite, check_len};
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat};
use crate::real::{load, store, Real};

/// A parsed Euler sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EulerSeq {
    /// Axis indices (0 = x, 1 = y, 2 = z) in the order the angles are given.
    pub axes: [usize; 3],
    /// `true` for intrinsic (upper-case) sequences.
    pub intrinsic: bool,
}

impl EulerSeq {
    /// Parse a sequence such as `"ZYX"` (intrinsic) or `"xyz"` (extrinsic).
    ///
    /// Valid: three letters from x, y, z, all upper or all lower case, no letter equal to its
    /// neighbour (`"XYX"` and `"XYZ"` are valid; `"XXY"` is not).
    pub fn parse(seq: &str) -> Result<EulerSeq> {
        let bad = |why: &str| CoreError::InvalidArgument {
            arg: "seq",
            what: format!(
                "must be 3 letters from x, y, z, all upper case (intrinsic, e.g. 'XYZ') or all \
                 lower case (extrinsic, e.g. 'xyz'), with no axis repeated next to itself; got \
                 {seq:?} ({why})"
            ),
        };
        let chars: Vec<char> = seq.chars().collect();
        if chars.len() != 3 {
            return Err(bad("not 3 letters"));
        }
        let upper = chars.iter().all(|c| matches!(c, 'X' | 'Y' | 'Z'));
        let lower = chars.iter().all(|c| matches!(c, 'x' | 'y' | 'z'));
        if !upper && !lower {
            return Err(bad("letters outside x, y, z or mixed case"));
        }
        let idx = |c: char| match c.to_ascii_lowercase() {
            'x' => 0,
            'y' => 1,
            _ => 2,
        };
        let axes = [idx(chars[0]), idx(chars[1]), idx(chars[2])];
        if axes[0] == axes[1] || axes[1] == axes[2] {
            return Err(bad("an axis repeated next to itself"));
        }
        Ok(EulerSeq {
            axes,
            intrinsic: upper,
        })
    }
}

fn elementary(axis: usize, angle: f64) -> Quat {
    let mut q = [0.0, 0.0, 0.0, (angle / 2.0).cos()];
    q[axis] = (angle / 2.0).sin();
    q
}

/// Rotation of the Euler angles `a` (radians) in sequence `seq`.
///
/// Intrinsic `"ABC"`: `R = R_A(a0) R_B(a1) R_C(a2)`; extrinsic `"abc"`: `R = R_c(a2) R_b(a1) R_a(a0)`.
pub fn from_euler(seq: EulerSeq, a: [f64; 3]) -> Quat {
    let q: [Quat; 3] = std::array::from_fn(|k| elementary(seq.axes[k], a[k]));
    if seq.intrinsic {
        quat::mul(quat::mul(q[0], q[1]), q[2])
    } else {
        quat::mul(quat::mul(q[2], q[1]), q[0])
    }
}

/// Euler angles (radians) of a unit quaternion in sequence `seq`.
///
/// Ranges: first and third angles in [−π, π]; the second in [0, π] for proper sequences
/// (`"ZXZ"`, ...) and in [−π/2, π/2] for Tait–Bryan ones (`"XYZ"`, ...). At gimbal lock exactly
/// (second angle exactly 0 or π, resp. ±π/2) the split between the first and third angles is not
/// unique: the third angle is set to 0 (scipy's rule). Near gimbal lock the general formula is
/// kept, so the angles always reproduce the rotation to rounding.
pub fn as_euler(seq: EulerSeq, q: Quat) -> [f64; 3] {
    let q = quat::normalize(q);
    let extrinsic = !seq.intrinsic;
    let (ax, first, third) = if extrinsic {
        (seq.axes, 0, 2)
    } else {
        ([seq.axes[2], seq.axes[1], seq.axes[0]], 2, 0)
    };
    let (i, j) = (ax[0], ax[1]);
    let symmetric = ax[0] == ax[2];
    let k = if symmetric { 3 - i - j } else { ax[2] };
    let sign = ((i as i64 - j as i64) * (j as i64 - k as i64) * (k as i64 - i as i64) / 2) as f64;
    let w = q[3];
    let (a, b, c, d) = if symmetric {
        (w, q[i], q[j], q[k] * sign)
    } else {
        (w - q[j], q[i] + q[k] * sign, q[j] + w, q[k] * sign - q[i])
    };
    let hab = a.hypot(b);
    let hcd = c.hypot(d);
    let mut ang = [0.0f64; 3];
    ang[1] = 2.0 * hcd.atan2(hab);
    let half_sum = b.atan2(a);
    let half_diff = d.atan2(c);
    if hcd == 0.0 {
        ang[2] = 0.0;
        ang[0] = 2.0 * half_sum;
    } else if hab == 0.0 {
        ang[2] = 0.0;
        ang[0] = 2.0 * half_diff * if extrinsic { -1.0 } else { 1.0 };
    } else {
        ang[first] = half_sum - half_diff;
        ang[third] = half_sum + half_diff;
    }
    if !symmetric {
        ang[third] *= sign;
        ang[1] -= PI / 2.0;
    }
    for v in ang.iter_mut() {
        if *v < -PI {
            *v += 2.0 * PI;
        } else if *v > PI {
            *v -= 2.0 * PI;
        }
    }
    ang
}

fn first_nonfinite<T: Real>(arg: &'static str, s: &[[T; 3]]) -> CoreError {
    let index = s
        .iter()
        .position(|a| a.iter().any(|v| !v.to_f64().is_finite()))
        .unwrap_or(0);
    CoreError::NonFinite { arg, index }
}

/// The lecture's LinEuler: the component-wise line `(1−t) e0 + t e1` between Euler triples.
///
/// The line itself does not depend on the sequence or the unit; `seq` is part of the signature
/// so that a caller states which rotations the triples mean (the result is meant for
/// [`from_euler`] with the same `seq`). Endpoints exact at t = 0 and t = 1.
pub fn lin_euler_into<T: Real>(
    out: &mut [[T; 3]],
    e0: &[[T; 3]],
    e1: &[[T; 3]],
    t: &[T],
) -> Result<()> {
    let n = out.len();
    check_len("e0", e0, n)?;
    check_len("e1", e1, n)?;
    check_len("t", t, n)?;
    check_finite("e0", e0.as_flattened()).map_err(|_| first_nonfinite("e0", e0))?;
    check_finite("e1", e1.as_flattened()).map_err(|_| first_nonfinite("e1", e1))?;
    check_finite("t", t)?;
    for (i, o) in out.iter_mut().enumerate() {
        let a = load(at(e0, i));
        let b = load(at(e1, i));
        let tv = at(t, i).to_f64();
        *o = store(std::array::from_fn(|k| {
            if tv == 0.0 {
                a[k]
            } else if tv == 1.0 {
                b[k]
            } else {
                (1.0 - tv) * a[k] + tv * b[k]
            }
        }));
    }
    Ok(())
}

mod kernels;

pub use kernels::{as_euler_into, from_euler_into};
