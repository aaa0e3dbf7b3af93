//! Interpolation between two rotations: Lerp, nlerp, Slerp (on unit quaternions and in R^n).
//!
//! All arithmetic is f64. Angles come from `2·atan2(|p0−p1|, |p0+p1|)`, which is accurate at
//! every angle (the textbook `acos(p0·p1)` loses half the digits near 0), and the Slerp weights
//! are written with `sinc(x) = sin(x)/x`, so there is no "switch to linear" zone: near Ω = 0 the
//! weights tend to (1−t, t) to rounding.

use crate::batch::{at, check_finite, check_len};
use crate::error::{CoreError, Result};
use crate::fastmath;
use crate::lanes::{pair_blocks, PairLane};
use crate::par;
use crate::quat::{add, dot, neg, scale, sinc, sub, Quat};
use crate::real::{load4, Real};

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
    /// The names [`Path::parse`] accepts, in this order.
    pub const NAMES: &'static [&'static str] = &["short", "oriented"];

    /// Parse `"short"` or `"oriented"`.
    pub fn parse(s: &str) -> Result<Path> {
        match s {
            "short" => Ok(Path::Short),
            "oriented" => Ok(Path::Oriented),
            _ => Err(crate::error::one_of("path", Path::NAMES, s)),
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
///   exactly antipodal ends have no answer and give a meaningless result (NaN or an arbitrary
///   point): check first, as [`slerp_into`] does, which rejects them.
#[inline(always)]
pub fn slerp(q0: Quat, q1: Quat, t: f64, path: Path) -> Quat {
    let (r, _, far) = slerp_lane_full(q0, q1, t, path == Path::Short, 0.0);
    if far && t.is_finite() {
        return slerp_libm(q0, q1, t, path);
    }
    r
}

/// `1/sqrt(x)` by its Taylor series to order 3 in `e = x − 1`: no square root, no division.
/// The truncation error is about `(35/128) e⁴`: for the squared norm of an input that passes
/// validation (`|e| ≤ 2.1e-5` at the f32 tolerance, `2e-6` at f64's) below 5e-20 resp. 5e-24,
/// far below rounding. For other `x` the value is meaningless; such items are flagged bad by
/// the same lane and never reach the output.
#[inline(always)]
pub(crate) fn rsqrt_near_one(x: f64) -> f64 {
    let e = x - 1.0;
    1.0 - e * (0.5 - e * (0.375 - e * 0.3125))
}

/// Bounds on the squared norm equivalent to `|‖q‖ − 1| ≤ tol`.
#[inline(always)]
pub(crate) fn unit_bounds(tol: f64) -> (f64, f64) {
    let lo = 1.0 - tol;
    let hi = 1.0 + tol;
    (lo * lo, hi * hi)
}

/// The branch-free body of every slerp kernel: the result, and whether the item needs
/// attention (bad input: not unit within `tol`, non-finite, or antipodal on the oriented
/// path; or beyond the fast sine's range). Written with selects only, on
/// [`crate::fastmath`] functions, so that loops over it vectorise.
#[inline(always)]
pub(crate) fn slerp_lane_tol(q0: Quat, q1: Quat, t: f64, short: bool, tol: f64) -> (Quat, bool) {
    let (r, bad, far) = slerp_lane_full(q0, q1, t, short, tol);
    (r, bad | far)
}

/// [`slerp_lane_tol`] with its two flags apart: bad input, and `(t − ½)Ω` outside the fast
/// sine's range.
#[inline(always)]
pub(crate) fn slerp_lane_full(
    q0: Quat,
    q1: Quat,
    t: f64,
    short: bool,
    tol: f64,
) -> (Quat, bool, bool) {
    let (lo, hi) = unit_bounds(tol);
    let x0 = dot(q0, q0);
    let x1 = dot(q1, q1);
    let d01 = dot(q0, q1);
    let sgn = if short && d01 < 0.0 { -1.0 } else { 1.0 };
    let e1 = scale(q1, sgn);
    let a = scale(q0, rsqrt_near_one(x0));
    let b = scale(e1, rsqrt_near_one(x1));
    let dd = sub(a, b);
    let ss = add(a, b);
    let dd2 = dot(dd, dd);
    let ss2 = dot(ss, ss);
    // |a−b| = 2 sin(Ω/2), |a+b| = 2 cos(Ω/2): Ω = 2·atan2(|a−b|, |a+b|). With φ = (t − ½)Ω,
    // sin((1−t)Ω) = sin(Ω/2)cos φ − cos(Ω/2) sin φ and sin(tΩ) = sin(Ω/2)cos φ + cos(Ω/2) sin φ,
    // so the weights need one sin/cos pair and no cancellation worse than eps·Ω (relative to
    // sin Ω: a few ulps at every Ω, including extrapolation).
    let dn = dd2.sqrt();
    let sn = ss2.sqrt();
    let om = 2.0 * fastmath::atan2_pos(dn, sn);
    let (sp, cp) = fastmath::sin_cos((t - 0.5) * om);
    let u = 1.0 - t;
    let hc = cp / sn;
    let hs = sp / dn;
    // below Ω = 1e-8 the weights equal (1−t, t) to rounding (sin x/sin Ω = x/Ω there)
    let small = om < 1e-8;
    let ca = if small { u } else { hc - hs };
    let cb = if small { t } else { hc + hs };
    let r = add(scale(a, ca), scale(b, cb));
    let k = 1.0 / dot(r, r).sqrt();
    let r = scale(r, k);
    let r = if t == 0.0 {
        q0
    } else if t == 1.0 {
        e1
    } else {
        r
    };
    let far = !((t - 0.5).abs() * om <= fastmath::SIN_RANGE);
    let bad =
        !((x0 >= lo) & (x0 <= hi)) | !((x1 >= lo) & (x1 <= hi)) | !t.is_finite() | (ss2 == 0.0);
    (r, bad, far)
}

/// Slerp with libm's trigonometry: the path for the rare items the fast kernel flags (an
/// extrapolation so far that `(t − ½)Ω` leaves [`fastmath::SIN_RANGE`]). Same formula.
pub(crate) fn slerp_libm(q0: Quat, q1: Quat, t: f64, path: Path) -> Quat {
    let q1 = path_end(q0, q1, path);
    if t == 0.0 {
        return q0;
    }
    if t == 1.0 {
        return q1;
    }
    let a = crate::quat::normalize(q0);
    let b = crate::quat::normalize(q1);
    let dn = crate::quat::norm(sub(a, b));
    let sn = crate::quat::norm(add(a, b));
    let om = 2.0 * dn.atan2(sn);
    let (sp, cp) = ((t - 0.5) * om).sin_cos();
    let (ca, cb) = if om < 1e-8 {
        (1.0 - t, t)
    } else {
        (cp / sn - sp / dn, cp / sn + sp / dn)
    };
    crate::quat::normalize(add(scale(a, ca), scale(b, cb)))
}

/// Normalised linear interpolation, no checks: `((1−t) q0 + t q1') / |(1−t) q0 + t q1'|` with
/// `q1'` the path end. Exact endpoints as [`slerp`]. Follows the same great arc as Slerp but not
/// at constant speed (fastest in the middle).
#[inline]
pub fn nlerp(q0: Quat, q1: Quat, t: f64, path: Path) -> Quat {
    nlerp_lane(q0, q1, t, path == Path::Short, f64::INFINITY).0
}

/// The raw straight line in H: `(1−t) q0 + t q1`. Not unit inside (0, 1): the lecture's point.
#[inline]
pub fn lerp(q0: Quat, q1: Quat, t: f64) -> Quat {
    add(scale(q0, 1.0 - t), scale(q1, t))
}

/// Batch [`slerp`]: `out[i] = slerp(q0[i], q1[i], t[i])` with length-1 broadcasting.
///
/// Errors: non-finite or non-unit quaternions, non-finite `t`, and (oriented path) antipodal
/// ends; the error names the lowest-index bad item. Runs on several threads above
/// [`par::MIN_PARALLEL`] items, in SIMD on every thread.
pub fn slerp_into<T: Real>(
    out: &mut [[T; 4]],
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    path: Path,
) -> Result<()> {
    pair_into(out, q0, q1, t, Pair::Slerp, path)
}

/// Which pair kernel a block runs.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pair {
    Slerp,
    Nlerp,
    Lerp,
}

crate::dispatch! {
    fn pair_chunk<T: Real>(out: &mut [[T; 4]], q0: &[[T; 4]], q1: &[[T; 4]], t: &[T], start: usize, kind: Pair, short: bool, flagged: &mut Vec<usize>) -> () {
        let tol = T::UNIT_TOL;
        match kind {
            Pair::Slerp => pair_blocks(out, q0, q1, t, start, SlerpLane { short, tol }, flagged),
            Pair::Nlerp => pair_blocks(out, q0, q1, t, start, NlerpLane { short, tol }, flagged),
            Pair::Lerp => pair_blocks(out, q0, q1, t, start, LerpLane { tol }, flagged),
        }
    }
}

/// The one driver of the pair kernels (slerp, nlerp, lerp): check lengths, run the blocks on
/// each thread's chunk, then deal with the flagged items. A flagged item is bad input (the
/// error names the first), or, for slerp only, an item whose `(t − ½)Ω` leaves the fast
/// sine's range, which is recomputed with libm.
fn pair_into<T: Real>(
    out: &mut [[T; 4]],
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    kind: Pair,
    path: Path,
) -> Result<()> {
    let n = out.len();
    check_len("q0", q0, n)?;
    check_len("q1", q1, n)?;
    check_len("t", t, n)?;
    let short = path == Path::Short;
    par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        pair_chunk(chunk, q0, q1, t, start, kind, short, &mut flagged);
        for i in flagged {
            if kind != Pair::Slerp {
                // nlerp and lerp flag bad input only: report the first bad item
                return diagnose_pair(q0, q1, t, i, chunk.len() + start - i, path);
            }
            diagnose_pair(q0, q1, t, i, 1, path)?;
            let r = slerp_libm(load4(at(q0, i)), load4(at(q1, i)), at(t, i).to_f64(), path);
            chunk[i - start] = crate::real::store4(r);
        }
        Ok(())
    })
}

/// The four slices of a pair kernel as `f32`, if `T` is `f32`.
#[allow(clippy::type_complexity)]
fn as_f32<'a, T: Real>(
    out: &'a mut [[T; 4]],
    q0: &'a [[T; 4]],
    q1: &'a [[T; 4]],
    t: &'a [T],
) -> Option<(
    &'a mut [[f32; 4]],
    &'a [[f32; 4]],
    &'a [[f32; 4]],
    &'a [f32],
)> {
    if std::any::TypeId::of::<T>() != std::any::TypeId::of::<f32>() {
        return None;
    }
    // SAFETY: `T` is `f32` (same type, so same layout); the lengths and lifetimes are kept.
    unsafe {
        Some((
            std::slice::from_raw_parts_mut(out.as_mut_ptr().cast(), out.len()),
            std::slice::from_raw_parts(q0.as_ptr().cast(), q0.len()),
            std::slice::from_raw_parts(q1.as_ptr().cast(), q1.len()),
            std::slice::from_raw_parts(t.as_ptr().cast(), t.len()),
        ))
    }
}

/// [`slerp_into`] computed in the storage type's own arithmetic: for `f64` the same function;
/// for `f32`, float32 arithmetic in lanes of 16 ([`crate::kernels::interp32`]), 2–3.7× the
/// rate of [`slerp_into`] on float32 data, at about 2.6× its error.
///
/// Accuracy for `f32` (rotation angle to the exact slerp of the same inputs, in units of
/// `f32::EPSILON` = 1.19e-7 rad; `interp32`'s test, 2,304 pairs × 21 t per case): at most
/// 2.6 (3.1e-7 rad) for t in [0, 1], growing with Ω (1.25, 1.5e-7 rad, for Ω ≤ 5e-4; 2.6 near
/// Ω = π/2, the short path's largest), 5.6 relative to 1 + |t| at |t| ≤ 5 (6.7e-7 rad);
/// [`slerp_into`] on the same data: 0.80 (9.5e-8 rad), the output's own rounding. So it does
/// not hold [`slerp_into`]'s float32 bound (README: 1.4e-7 rad) at any angle, and is not the
/// default (float32 keeps f64 arithmetic unless asked).
///
/// Endpoints (t = 0, 1) are the inputs bit for bit; validation is [`slerp_into`]'s rule
/// exactly. Items the f32 lane cannot decide (the short path's flip where the f32 dot's sign
/// is uncertain, `|q0·q1| < 1e-6`; arcs past a quarter turn on the oriented path, Ω → π,
/// where f32 rounding of the ends is amplified; norms within 1e-6 of the tolerance;
/// `(t − ½)Ω` past the f32 sine's range) are computed by [`slerp_into`]'s f64 lane instead.
pub fn slerp_native_into<T: Real>(
    out: &mut [[T; 4]],
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    path: Path,
) -> Result<()> {
    match as_f32(out, q0, q1, t) {
        Some((o, a, b, s)) => slerp32_run(o, a, b, s, path),
        None => slerp_into(out, q0, q1, t, path),
    }
}

/// The float32 driver of [`slerp_native_into`]: a flagged item is decided by the f64 rule
/// (bad input is the error); any other is recomputed by the f64 kernel's lane (libm beyond
/// its range).
pub(crate) fn slerp32_run(
    out: &mut [[f32; 4]],
    q0: &[[f32; 4]],
    q1: &[[f32; 4]],
    t: &[f32],
    path: Path,
) -> Result<()> {
    let n = out.len();
    check_len("q0", q0, n)?;
    check_len("q1", q1, n)?;
    check_len("t", t, n)?;
    let short = path == Path::Short;
    par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        crate::kernels::interp32::slerp32_chunk(
            chunk,
            q0,
            q1,
            t,
            start,
            short,
            f32::UNIT_TOL,
            &mut flagged,
        );
        for i in flagged {
            diagnose_pair(q0, q1, t, i, 1, path)?;
            let (a, b, s) = (load4(at(q0, i)), load4(at(q1, i)), at(t, i).to_f64());
            let (r, _, far) = slerp_lane_full(a, b, s, short, f64::INFINITY);
            let r = if far { slerp_libm(a, b, s, path) } else { r };
            chunk[i - start] = crate::real::store4(r);
        }
        Ok(())
    })
}

#[derive(Clone, Copy)]
struct SlerpLane {
    short: bool,
    tol: f64,
}

impl PairLane for SlerpLane {
    #[inline(always)]
    fn lane(self, q0: Quat, q1: Quat, t: f64) -> (Quat, bool) {
        slerp_lane_tol(q0, q1, t, self.short, self.tol)
    }
}

#[derive(Clone, Copy)]
struct NlerpLane {
    short: bool,
    tol: f64,
}

impl PairLane for NlerpLane {
    #[inline(always)]
    fn lane(self, q0: Quat, q1: Quat, t: f64) -> (Quat, bool) {
        nlerp_lane(q0, q1, t, self.short, self.tol)
    }
}

#[derive(Clone, Copy)]
struct LerpLane {
    tol: f64,
}

impl PairLane for LerpLane {
    #[inline(always)]
    fn lane(self, q0: Quat, q1: Quat, t: f64) -> (Quat, bool) {
        lerp_lane(q0, q1, t, self.tol)
    }
}

#[inline(always)]
fn nlerp_lane(q0: Quat, q1: Quat, t: f64, short: bool, tol: f64) -> (Quat, bool) {
    let (lo, hi) = unit_bounds(tol);
    let x0 = dot(q0, q0);
    let x1 = dot(q1, q1);
    let sgn = if short && dot(q0, q1) < 0.0 {
        -1.0
    } else {
        1.0
    };
    let e1 = scale(q1, sgn);
    // beyond |t| = 1e100 the squared norm of (1−t) q0 + t q1 would overflow: scale by 1/|t|
    // (the direction is the same; below, the bits are those of the plain formula)
    let s = if t.abs() > 1e100 { 1.0 / t.abs() } else { 1.0 };
    let r = add(scale(q0, (1.0 - t) * s), scale(e1, t * s));
    let rr = dot(r, r);
    let r = scale(r, 1.0 / rr.sqrt());
    let r = if t == 0.0 {
        q0
    } else if t == 1.0 {
        e1
    } else {
        r
    };
    let s = add(scale(q0, rsqrt_near_one(x0)), scale(e1, rsqrt_near_one(x1)));
    let bad = !((x0 >= lo) & (x0 <= hi))
        | !((x1 >= lo) & (x1 <= hi))
        | !t.is_finite()
        | (dot(s, s) == 0.0);
    (r, bad)
}

#[inline(always)]
fn lerp_lane(q0: Quat, q1: Quat, t: f64, tol: f64) -> (Quat, bool) {
    let (lo, hi) = unit_bounds(tol);
    let x0 = dot(q0, q0);
    let x1 = dot(q1, q1);
    let r = add(scale(q0, 1.0 - t), scale(q1, t));
    let bad = !((x0 >= lo) & (x0 <= hi)) | !((x1 >= lo) & (x1 <= hi)) | !t.is_finite();
    (r, bad)
}

/// Find the first bad item of a pair kernel in `start..start + len` and return its error
/// (`Ok` if none is bad).
fn diagnose_pair<T: Real>(
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    start: usize,
    len: usize,
    path: Path,
) -> Result<()> {
    for i in start..start + len {
        crate::batch::check_unit_item("q0", q0, i)?;
        crate::batch::check_unit_item("q1", q1, i)?;
        let j = if t.len() == 1 { 0 } else { i };
        if !t[j].to_f64().is_finite() {
            return Err(CoreError::NonFinite { arg: "t", index: i });
        }
        if path == Path::Oriented {
            // the kernels' own normalisation, so that the same pairs count as antipodal
            let a = load4(at(q0, i));
            let b = load4(at(q1, i));
            let s = add(
                scale(a, rsqrt_near_one(dot(a, a))),
                scale(b, rsqrt_near_one(dot(b, b))),
            );
            if dot(s, s) == 0.0 {
                return Err(CoreError::Degenerate {
                    arg: "q1",
                    index: i,
                    what: "is antipodal to q0 (q1 = -q0): with path='oriented' the arc between \
                           them is not unique"
                        .into(),
                });
            }
        }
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
    pair_into(out, q0, q1, t, Pair::Nlerp, path)
}

/// Batch [`lerp`] of unit quaternions.
pub fn lerp_into<T: Real>(out: &mut [[T; 4]], q0: &[[T; 4]], q1: &[[T; 4]], t: &[T]) -> Result<()> {
    pair_into(out, q0, q1, t, Pair::Lerp, Path::Short)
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
        let (n0, n1) = (nrm(&raw0), nrm(&raw1));
        let antipodal = raw0.iter().zip(&raw1).all(|(x, y)| x / n0 + y / n1 == 0.0);
        if antipodal {
            return Err(CoreError::Degenerate {
                arg: "p1",
                index: i,
                what: "is antipodal to p0 (p1 = -p0): the great arc between them is not unique"
                    .into(),
            });
        }
        if tv == 0.0 || tv == 1.0 {
            let src = if tv == 0.0 { &raw0 } else { &raw1 };
            for (d, s) in o.iter_mut().zip(src) {
                *d = T::from_f64(*s);
            }
            continue;
        }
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
