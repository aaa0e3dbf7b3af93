//! Interpolation between two rotations: Lerp, nlerp, Slerp (on unit quaternions and in R^n).
//!
//! All arithmetic is f64. Angles come from `2·atan2(|p0−p1|, |p0+p1|)`, which is accurate at
//! every angle (the textbook `acos(p0·p1)` loses half the digits near 0), and the Slerp weights
//! are written with `sinc(x) = sin(x)/x`, so there is no "switch to linear" zone: near Ω = 0 the
//! weights tend to (1−t, t) to rounding.

use crate::batch::{at, check_finite, check_len, check_unit};
use crate::error::{CoreError, Result};
use crate::quat::{self, add, arc, dot, neg, normalize, scale, sinc, Quat};
use crate::real::{load4, store4, Real};

/// Which of the two arcs between `q0` and `q1` (or `q0` and `-q1`) a quaternion interpolator
/// follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The shortest rotation: when `q0·q1 < 0`, `q1` is replaced by `-q1` (same rotation). The
    /// end at `t = 1` is then `-q1`. When `q0·q1 == 0` exactly (rotations 180° apart) no flip is
    /// made.
    Short,
    /// The quaternions as given (GLM's `mix`): when `q0·q1 < 0` the rotation takes the long way
    /// (more than 180°).
    Oriented,
}

impl Path {
    /// Parse `"short"` or `"oriented"`.
    pub fn parse(s: &str) -> Result<Path> {
        match s {
            "short" => Ok(Path::Short),
            "oriented" => Ok(Path::Oriented),
            _ => Err(CoreError::InvalidArgument {
                arg: "path",
                what: format!("must be 'short' or 'oriented', got {s:?}"),
            }),
        }
    }
}

/// The two Slerp weights `(sin((1−t)Ω)/sin Ω, sin(tΩ)/sin Ω)` for `Ω` in [0, π), written as
/// `((1−t)·sinc((1−t)Ω)/sinc Ω, t·sinc(tΩ)/sinc Ω)`. Exactly (1, 0) at t = 0 and (0, 1) at t = 1;
/// (1−t, t) at Ω = 0.
#[inline(always)]
pub fn slerp_weights(omega: f64, t: f64) -> (f64, f64) {
    let s = sinc(omega);
    let u = 1.0 - t;
    (u * sinc(u * omega) / s, t * sinc(t * omega) / s)
}

/// The end the path goes to: `q1`, or `-q1` for the short path when `q0·q1 < 0`.
#[inline(always)]
pub fn path_end(q0: Quat, q1: Quat, path: Path) -> Quat {
    if path == Path::Short && dot(q0, q1) < 0.0 {
        neg(q1)
    } else {
        q1
    }
}

/// Slerp between unit quaternions, no checks: `q0 (q0⁻¹ q1)^t`.
///
/// * `t = 0` returns `q0` and `t = 1` returns the path end (`q1`, or `-q1` on the short path
///   when `q0·q1 < 0`), bit for bit, as given.
/// * Other `t` (extrapolation included) return a unit quaternion (to 1–2 ulps) on the great
///   circle through the two ends, at angle `tΩ` from `q0`.
/// * Near Ω = 0 the weights tend smoothly to (1−t, t); equal inputs give `q0` for every `t`.
/// * Near Ω = π (only reachable with [`Path::Oriented`]) the arc is ill-determined by its ends;
///   exactly antipodal ends give a meaningless (finite) result: [`slerp_into`] rejects them.
#[inline]
pub fn slerp(q0: Quat, q1: Quat, t: f64, path: Path) -> Quat {
    let q1 = path_end(q0, q1, path);
    if t == 0.0 {
        return q0;
    }
    if t == 1.0 {
        return q1;
    }
    let n0 = normalize(q0);
    let n1 = normalize(q1);
    let (a, b) = slerp_weights(arc(n0, n1), t);
    normalize(add(scale(n0, a), scale(n1, b)))
}

/// Normalised linear interpolation, no checks: `((1−t) q0 + t q1') / |(1−t) q0 + t q1'|` with
/// `q1'` the path end. Exact endpoints as [`slerp`]. Follows the same great arc as Slerp but not
/// at constant speed (fastest in the middle).
#[inline]
pub fn nlerp(q0: Quat, q1: Quat, t: f64, path: Path) -> Quat {
    let q1 = path_end(q0, q1, path);
    if t == 0.0 {
        return q0;
    }
    if t == 1.0 {
        return q1;
    }
    normalize(add(scale(q0, 1.0 - t), scale(q1, t)))
}

/// The raw straight line in H: `(1−t) q0 + t q1`. Not unit inside (0, 1): the lecture's point.
#[inline]
pub fn lerp(q0: Quat, q1: Quat, t: f64) -> Quat {
    add(scale(q0, 1.0 - t), scale(q1, t))
}

fn check_pair<T: Real>(out_len: usize, q0: &[[T; 4]], q1: &[[T; 4]], t: &[T]) -> Result<()> {
    check_len("q0", q0, out_len)?;
    check_len("q1", q1, out_len)?;
    check_len("t", t, out_len)?;
    check_unit("q0", q0)?;
    check_unit("q1", q1)?;
    check_finite("t", t)
}

fn check_not_antipodal<T: Real>(n: usize, q0: &[[T; 4]], q1: &[[T; 4]]) -> Result<()> {
    for i in 0..n {
        let a = load4(at(q0, i));
        let b = load4(at(q1, i));
        if quat::norm(add(normalize(a), normalize(b))) == 0.0 {
            return Err(CoreError::Degenerate {
                arg: "q1",
                index: i,
                what: "is antipodal to q0 (q1 = -q0): with path='oriented' the arc between \
                       them is not unique"
                    .into(),
            });
        }
    }
    Ok(())
}

/// Batch [`slerp`]: `out[i] = slerp(q0[i], q1[i], t[i])` with length-1 broadcasting.
///
/// Errors: non-finite or non-unit quaternions, non-finite `t`, and (oriented path) antipodal
/// ends.
pub fn slerp_into<T: Real>(
    out: &mut [[T; 4]],
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    path: Path,
) -> Result<()> {
    let n = out.len();
    check_pair(n, q0, q1, t)?;
    if path == Path::Oriented {
        check_not_antipodal(n, q0, q1)?;
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = store4(slerp(
            load4(at(q0, i)),
            load4(at(q1, i)),
            at(t, i).to_f64(),
            path,
        ));
    }
    Ok(())
}

/// Batch [`nlerp`]. Errors as [`slerp_into`]; with the oriented path, antipodal ends are
/// rejected (the line passes through 0 at t = 1/2).
pub fn nlerp_into<T: Real>(
    out: &mut [[T; 4]],
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    path: Path,
) -> Result<()> {
    let n = out.len();
    check_pair(n, q0, q1, t)?;
    if path == Path::Oriented {
        check_not_antipodal(n, q0, q1)?;
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = store4(nlerp(
            load4(at(q0, i)),
            load4(at(q1, i)),
            at(t, i).to_f64(),
            path,
        ));
    }
    Ok(())
}

/// Batch [`lerp`] of unit quaternions.
pub fn lerp_into<T: Real>(out: &mut [[T; 4]], q0: &[[T; 4]], q1: &[[T; 4]], t: &[T]) -> Result<()> {
    let n = out.len();
    check_pair(n, q0, q1, t)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store4(lerp(load4(at(q0, i)), load4(at(q1, i)), at(t, i).to_f64()));
    }
    Ok(())
}

/// Slerp of unit vectors in R^n (any n ≥ 2), the lecture's general formula
/// `sin((1−t)Ω)/sin Ω · p0 + sin(tΩ)/sin Ω · p1`, `cos Ω = p0·p1`.
///
/// `p0`, `p1`, `out` hold `dim` scalars per item; `t` one per item. Endpoints exact at t = 0, 1;
/// no sign flip (in R^n, `-p` is another point). Errors: non-finite values, vectors not unit
/// within `T::UNIT_TOL`, antipodal ends (no unique great arc), `dim < 2`.
pub fn slerp_nd_into<T: Real>(
    out: &mut [T],
    p0: &[T],
    p1: &[T],
    t: &[T],
    dim: usize,
) -> Result<()> {
    if dim < 2 {
        return Err(CoreError::InvalidArgument {
            arg: "p0",
            what: format!("must have at least 2 components in its last axis, got {dim}"),
        });
    }
    for (arg, s) in [("out", out.len()), ("p0", p0.len()), ("p1", p1.len())] {
        if s % dim != 0 {
            return Err(CoreError::Length {
                arg,
                expected: format!("a multiple of {dim}"),
                got: s,
            });
        }
    }
    let n = out.len() / dim;
    let items = |s: &[T]| s.len() / dim;
    for (arg, m) in [("p0", items(p0)), ("p1", items(p1)), ("t", t.len())] {
        if m != n && m != 1 {
            return Err(CoreError::Length {
                arg,
                expected: format!("{n} or 1"),
                got: m,
            });
        }
    }
    let get = |s: &[T], i: usize| -> Vec<f64> {
        let j = if s.len() == dim { 0 } else { i };
        s[j * dim..(j + 1) * dim]
            .iter()
            .map(|v| v.to_f64())
            .collect()
    };
    let nrm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    for (arg, s) in [("p0", p0), ("p1", p1)] {
        for i in 0..items(s) {
            let v = get(s, i);
            if !v.iter().all(|x| x.is_finite()) {
                return Err(CoreError::NonFinite { arg, index: i });
            }
            let nv = nrm(&v);
            if (nv - 1.0).abs() > T::UNIT_TOL {
                return Err(CoreError::NotUnit {
                    arg,
                    index: i,
                    norm: nv,
                    tol: T::UNIT_TOL,
                    of: "vector",
                });
            }
        }
    }
    check_finite("t", t)?;
    for i in 0..n {
        let tv = at(t, i).to_f64();
        let raw0 = get(p0, i);
        let raw1 = get(p1, i);
        let o = &mut out[i * dim..(i + 1) * dim];
        if tv == 0.0 || tv == 1.0 {
            let src = if tv == 0.0 { &raw0 } else { &raw1 };
            for (d, s) in o.iter_mut().zip(src) {
                *d = T::from_f64(*s);
            }
            continue;
        }
        let (n0, n1) = (nrm(&raw0), nrm(&raw1));
        let a: Vec<f64> = raw0.iter().map(|x| x / n0).collect();
        let b: Vec<f64> = raw1.iter().map(|x| x / n1).collect();
        let dn = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt();
        let sn = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x + y) * (x + y))
            .sum::<f64>()
            .sqrt();
        if sn == 0.0 {
            return Err(CoreError::Degenerate {
                arg: "p1",
                index: i,
                what: "is antipodal to p0 (p1 = -p0): the great arc between them is not unique"
                    .into(),
            });
        }
        let (wa, wb) = slerp_weights(2.0 * dn.atan2(sn), tv);
        let r: Vec<f64> = a.iter().zip(&b).map(|(x, y)| wa * x + wb * y).collect();
        let nr = nrm(&r);
        for (d, s) in o.iter_mut().zip(&r) {
            *d = T::from_f64(s / nr);
        }
    }
    Ok(())
}
