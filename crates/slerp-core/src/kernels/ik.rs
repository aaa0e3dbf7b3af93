//! Analytic two-bone inverse kinematics: the world-space rotations of a chain's upper and lower
//! bones (a thigh and a shin, an upper arm and a forearm) that put its end on a target, the
//! middle joint (knee, elbow) in the plane of a pole direction.
//!
//! ## The solution
//! With the root `a`, middle `b`, end `c`, bone lengths `l1 = |b − a|`, `l2 = |c − b|`, the
//! target `t` and the pole direction `P`:
//! 1. the reach `D = clamp(|t − a|, |l1 − l2|, l1 + l2)` along `d̂ = (t − a)/|t − a|`: a target
//!    beyond reach is met by the chain fully stretched towards it, one too near by the chain
//!    folded as far as the lengths allow, still along `d̂`; the new end is `e = a + D d̂`;
//! 2. the knee's side `p̂`, the unit part of `P` perpendicular to `d̂`;
//! 3. the knee by the law of cosines: `x = (l1² − l2² + D²)/(2D)` along `d̂`,
//!    `h = √((l1 − x)(l1 + x))` along `p̂`: `k = a + x d̂ + h p̂`;
//! 4. the deltas, each the shortest rotation that turns a bone onto its new direction (as
//!    Unreal's two-bone IK): `q_u` takes `b − a` to `k − a`; `q_l = s ⊗ q_u`, where `s` takes
//!    `q_u (c − b)` (the shin as the thigh carried it) to `e − k`, so that the shin's twist
//!    follows the thigh's.
//!
//! The deltas are **world-space and total**: the new world rotation of the upper bone is
//! `q_u ⊗ W_u`, of the lower bone `q_l ⊗ W_l`; the new middle joint is `a + q_u (b − a)` and
//! the new end `b' + q_l (c − b)`. The lengths are kept exactly (rotations); the end reaches
//! a reachable target to rounding (`≤ 1e-12` of the chain's length in f64).
//!
//! ## Degenerate inputs (each gives finite unit quaternions)
//! * target on the root (`|t − a| = 0`): `d̂` is the current end's direction `c − a` (the
//!   upper bone's, `b − a`, when the end is on the root too), the chain folded along it;
//! * pole parallel to `d̂`, or zero: the knee keeps its current side, `(b − a)` perpendicular
//!   to `d̂`; for a straight chain along `d̂` as well, a fixed perpendicular of `d̂` (the unit
//!   axis zero in `d̂`'s smallest component): arbitrary but deterministic;
//! * a straight chain (`h = 0`: the target at or beyond full reach): the knee on the line;
//! * a bone of zero length has no direction to rotate: an error.

use crate::batch::{at, check_finite_n, check_len};
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat};
use crate::real::{load, store, Real};
use crate::vectors::{from_two_vectors, norm3};

/// A 3-vector.
pub type Vec3 = [f64; 3];

/// The largest `|P⊥| / |P|` (the sine of the pole's angle to the target line) treated as a
/// pole along that line, which then gives no side: the knee keeps its current side.
pub const POLE_MIN_SINE: f64 = 1e-9;

#[inline(always)]
fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn axpy(s: f64, x: Vec3, y: Vec3) -> Vec3 {
    [s * x[0] + y[0], s * x[1] + y[1], s * x[2] + y[2]]
}

#[inline(always)]
fn scale(s: f64, x: Vec3) -> Vec3 {
    [s * x[0], s * x[1], s * x[2]]
}

/// The unit part of `v` perpendicular to the unit `d`, or None when that part is below
/// `min_sine · |v|` (or `v` is zero).
fn perpendicular(v: Vec3, d: Vec3, min_sine: f64) -> Option<Vec3> {
    let n = norm3(v);
    if !(n > 0.0) {
        return None;
    }
    let w = axpy(-dot(v, d), d, v);
    let m = norm3(w);
    if m > min_sine * n {
        Some(quat::unit3(w))
    } else {
        None
    }
}

/// A fixed unit perpendicular of the unit `d`: zero in `d`'s smallest component (the first
/// such), the other two `(d[i+2], −d[i+1])`.
fn any_perpendicular(d: Vec3) -> Vec3 {
    let mut i = 0;
    for k in 1..3 {
        if d[k].abs() < d[i].abs() {
            i = k;
        }
    }
    let mut r = [0.0; 3];
    r[(i + 1) % 3] = d[(i + 2) % 3];
    r[(i + 2) % 3] = -d[(i + 1) % 3];
    quat::unit3(r)
}

/// The two-bone IK deltas `(q_upper, q_lower)` (module docs) for the chain `root → mid → end`,
/// the `target` and the `pole` direction; None when a bone has zero length (`mid == root` or
/// `end == mid`). Inputs finite. The quaternions are unit with `w ≥ 0`.
pub fn two_bone_ik(
    root: Vec3,
    mid: Vec3,
    end: Vec3,
    target: Vec3,
    pole: Vec3,
) -> Option<(Quat, Quat)> {
    let upper = sub(mid, root);
    let lower = sub(end, mid);
    let l1 = norm3(upper);
    let l2 = norm3(lower);
    if !(l1 > 0.0 && l2 > 0.0) {
        return None;
    }
    let to = sub(target, root);
    let dist = norm3(to);
    let reach = sub(end, root);
    let d = if dist > 0.0 {
        quat::unit3(to)
    } else if norm3(reach) > 0.0 {
        quat::unit3(reach)
    } else {
        quat::unit3(upper)
    };
    let lo = (l1 - l2).abs();
    let hi = l1 + l2;
    let dd = dist.clamp(lo, hi);
    let p = perpendicular(pole, d, POLE_MIN_SINE)
        .or_else(|| perpendicular(upper, d, POLE_MIN_SINE))
        .unwrap_or_else(|| any_perpendicular(d));
    // the knee: x along d, h along p (x = 0, h = l1 when the chain folds onto the root)
    let x = if dd > 0.0 {
        ((l1 - l2) * (l1 + l2) / dd + dd) * 0.5
    } else {
        0.0
    };
    let x = x.clamp(-l1, l1);
    let h = ((l1 - x) * (l1 + x)).max(0.0).sqrt();
    let knee_dir = axpy(h, p, scale(x, d)); // k − a
    let shin_dir = axpy(-h, p, scale(dd - x, d)); // e − k
    let qu = quat::canonical(from_two_vectors(upper, knee_dir));
    let carried = quat::rotate(qu, lower);
    let s = from_two_vectors(carried, shin_dir);
    let ql = quat::canonical(quat::normalize(quat::mul(s, qu)));
    Some((qu, ql))
}

/// The error for a zero-length bone of item `index` (named by its far joint), if any.
fn zero_bone(a: Vec3, b: Vec3, c: Vec3, index: usize) -> Option<CoreError> {
    let (arg, what) = if !(norm3(sub(b, a)) > 0.0) {
        (
            "mid",
            "is on the root: the upper bone has zero length and no direction",
        )
    } else if !(norm3(sub(c, b)) > 0.0) {
        (
            "end",
            "is on the middle joint: the lower bone has zero length and no direction",
        )
    } else {
        return None;
    };
    Some(CoreError::Degenerate {
        arg,
        index,
        what: what.into(),
    })
}

/// Batch [`two_bone_ik`] with length-1 broadcasting: `upper[i]`, `lower[i]` for the chain
/// `root[i] → mid[i] → end[i]`, `target[i]`, `pole[i]`. Errors: lengths, non-finite values,
/// a bone of zero length (named by its far joint, `mid` or `end`, and the item).
pub fn two_bone_ik_into<T: Real>(
    upper: &mut [[T; 4]],
    lower: &mut [[T; 4]],
    root: &[[T; 3]],
    mid: &[[T; 3]],
    end: &[[T; 3]],
    target: &[[T; 3]],
    pole: &[[T; 3]],
) -> Result<()> {
    let n = upper.len();
    if lower.len() != n {
        return Err(CoreError::Length {
            arg: "lower",
            expected: format!("{n} (as upper)"),
            got: lower.len(),
        });
    }
    for (arg, s) in [
        ("root", root),
        ("mid", mid),
        ("end", end),
        ("target", target),
        ("pole", pole),
    ] {
        check_len(arg, s, n)?;
        check_finite_n(arg, s)?;
    }
    for i in 0..n {
        if let Some(e) = zero_bone(load(at(root, i)), load(at(mid, i)), load(at(end, i)), i) {
            return Err(e);
        }
    }
    for i in 0..n {
        let (a, b, c) = (load(at(root, i)), load(at(mid, i)), load(at(end, i)));
        match two_bone_ik(a, b, c, load(at(target, i)), load(at(pole, i))) {
            Some((qu, ql)) => {
                upper[i] = store(qu);
                lower[i] = store(ql);
            }
            // not reached: the bones were checked above, from the same values
            None => {
                return Err(zero_bone(a, b, c, i).unwrap_or(CoreError::Degenerate {
                    arg: "mid",
                    index: i,
                    what: "has a bone of zero length".into(),
                }))
            }
        }
    }
    Ok(())
}
