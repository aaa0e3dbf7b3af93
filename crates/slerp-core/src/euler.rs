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

// ---- vectorised kernels ---------------------------------------------------------------------

use crate::fastmath;
use crate::interp::{rsqrt_near_one, unit_bounds};
use crate::lanes::{map_blocks, MapLane};

/// One-hot masks of an axis index, so that lanes pick components without indexing.
#[inline(always)]
fn onehot(a: usize) -> [f64; 3] {
    [
        (a == 0) as u8 as f64,
        (a == 1) as u8 as f64,
        (a == 2) as u8 as f64,
    ]
}

#[derive(Clone, Copy)]
struct FromEulerLane {
    m: [[f64; 3]; 3],
    intrinsic: bool,
    scale: f64,
}

#[inline(always)]
fn qmul(p: Quat, q: Quat) -> Quat {
    crate::quat::mul(p, q)
}

impl MapLane<3, 4> for FromEulerLane {
    #[inline(always)]
    fn lane(self, a: [f64; 3]) -> ([f64; 4], bool) {
        let mut e = [[0.0; 4]; 3];
        let mut far = false;
        for k in 0..3 {
            let h = 0.5 * self.scale * a[k];
            far |= !(h.abs() <= fastmath::SIN_RANGE);
            let (s, c) = fastmath::sin_cos(h);
            e[k] = [s * self.m[k][0], s * self.m[k][1], s * self.m[k][2], c];
        }
        let q = if self.intrinsic {
            qmul(qmul(e[0], e[1]), e[2])
        } else {
            qmul(qmul(e[2], e[1]), e[0])
        };
        (q, far)
    }
}

crate::dispatch! {
    fn from_euler_chunk<T: Real>(out: &mut [[T; 4]], angles: &[[T; 3]], start: usize, lane: FromEulerLane, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, angles, start, lane, |i| flagged.push(i))
    }
}

/// Batch [`from_euler`]; `degrees` selects the unit of `angles`. Vectorised; angles whose
/// half exceeds the fast sine's range (and non-finite ones, which are an error) take the
/// libm path.
pub fn from_euler_into<T: Real>(
    out: &mut [[T; 4]],
    angles: &[[T; 3]],
    seq: EulerSeq,
    degrees: bool,
) -> Result<()> {
    check_len("angles", angles, out.len())?;
    let lane = FromEulerLane {
        m: [
            onehot(seq.axes[0]),
            onehot(seq.axes[1]),
            onehot(seq.axes[2]),
        ],
        intrinsic: seq.intrinsic,
        scale: if degrees {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        },
    };
    crate::par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        from_euler_chunk(chunk, angles, start, lane, &mut flagged);
        for i in flagged {
            let mut a = load(at(angles, i));
            if !a.iter().all(|v| v.is_finite()) {
                return Err(CoreError::NonFinite {
                    arg: "angles",
                    index: i,
                });
            }
            if degrees {
                a = a.map(f64::to_radians);
            }
            chunk[i - start] = store(from_euler(seq, a));
        }
        Ok(())
    })
}

#[derive(Clone, Copy)]
struct AsEulerLane {
    i: usize,
    j: usize,
    k: usize,
    sign: f64,
    symmetric: bool,
    extrinsic: bool,
    first0: bool,
    scale: f64,
    lo: f64,
    hi: f64,
}

/// `atan2(y, x)` for all signs, branch-free (about 1 ulp), with libm's signed-zero rules
/// (`atan2(±0, −0) = ±π`, `atan2(±0, +0) = ±0`).
#[inline(always)]
fn atan2_any(y: f64, x: f64) -> f64 {
    let a = fastmath::atan2_pos(y.abs(), x.abs());
    let a = if x.is_sign_negative() {
        (std::f64::consts::PI - a) + 1.224_646_799_147_353_2e-16
    } else {
        a
    };
    a.copysign(y)
}

impl MapLane<4, 3> for AsEulerLane {
    #[inline(always)]
    fn lane(self, q: [f64; 4]) -> ([f64; 3], bool) {
        let x2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
        let r = rsqrt_near_one(x2);
        let q = [q[0] * r, q[1] * r, q[2] * r, q[3] * r];
        // a select on a lane-invariant index (not a one-hot sum, which loses the sign of -0)
        let pick = |a: usize| {
            if a == 0 {
                q[0]
            } else if a == 1 {
                q[1]
            } else {
                q[2]
            }
        };
        let (qi, qj, qk) = (pick(self.i), pick(self.j), pick(self.k) * self.sign);
        let w = q[3];
        let (a, b, c, d) = if self.symmetric {
            (w, qi, qj, qk)
        } else {
            (w - qj, qi + qk, qj + w, qk - qi)
        };
        let hab = (a * a + b * b).sqrt();
        let hcd = (c * c + d * d).sqrt();
        let mid = 2.0 * fastmath::atan2_pos(hcd, hab);
        let hs = atan2_any(b, a);
        let hd = atan2_any(d, c);
        let (g0, g2) = if self.first0 {
            (hs - hd, hs + hd)
        } else {
            (hs + hd, hs - hd)
        };
        let lock0 = hcd == 0.0;
        let lockpi = hab == 0.0;
        let e_sign = if self.extrinsic { -1.0 } else { 1.0 };
        let v0 = if lock0 {
            2.0 * hs
        } else if lockpi {
            2.0 * hd * e_sign
        } else {
            g0
        };
        let v2 = if lock0 | lockpi { 0.0 } else { g2 };
        // Tait–Bryan: the third angle's sign, the middle angle's offset
        let (v0, v2, v1) = if self.symmetric {
            (v0, v2, mid)
        } else if self.first0 {
            (v0, v2 * self.sign, mid - std::f64::consts::FRAC_PI_2)
        } else {
            (v0 * self.sign, v2, mid - std::f64::consts::FRAC_PI_2)
        };
        let wrap = |v: f64| {
            let pi = std::f64::consts::PI;
            if v < -pi {
                v + 2.0 * pi
            } else if v > pi {
                v - 2.0 * pi
            } else {
                v
            }
        };
        (
            [
                wrap(v0) * self.scale,
                wrap(v1) * self.scale,
                wrap(v2) * self.scale,
            ],
            !((x2 >= self.lo) & (x2 <= self.hi)),
        )
    }
}

crate::dispatch! {
    fn as_euler_chunk<T: Real>(out: &mut [[T; 3]], q: &[[T; 4]], start: usize, lane: AsEulerLane, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, q, start, lane, |i| flagged.push(i))
    }
}

/// Batch [`as_euler`]; `degrees` selects the unit of the output. Vectorised.
pub fn as_euler_into<T: Real>(
    out: &mut [[T; 3]],
    q: &[[T; 4]],
    seq: EulerSeq,
    degrees: bool,
) -> Result<()> {
    check_len("q", q, out.len())?;
    let extrinsic = !seq.intrinsic;
    let ax = if extrinsic {
        seq.axes
    } else {
        [seq.axes[2], seq.axes[1], seq.axes[0]]
    };
    let (i, j) = (ax[0], ax[1]);
    let symmetric = ax[0] == ax[2];
    let k = if symmetric { 3 - i - j } else { ax[2] };
    let sign = ((i as i64 - j as i64) * (j as i64 - k as i64) * (k as i64 - i as i64) / 2) as f64;
    let (lo, hi) = unit_bounds(T::UNIT_TOL);
    let lane = AsEulerLane {
        i,
        j,
        k,
        sign,
        symmetric,
        extrinsic,
        first0: extrinsic,
        scale: if degrees {
            180.0 / std::f64::consts::PI
        } else {
            1.0
        },
        lo,
        hi,
    };
    crate::par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        as_euler_chunk(chunk, q, start, lane, &mut flagged);
        if let Some(&i) = flagged.first() {
            crate::batch::check_unit_item("q", q, i)?;
        }
        Ok(())
    })
}
