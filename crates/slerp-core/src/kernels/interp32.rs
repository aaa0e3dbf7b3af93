//! Slerp of float32 quaternions in float32 arithmetic: the formula of
//! [`crate::interp::slerp_lane_full`] on [`crate::fastmath32`], in blocks of [`LANES32`]
//! (16 lanes per AVX-512 register, twice the f64 kernel's).
//!
//! Validation keeps the f64 kernel's rule exactly: the f32 norm test is a little stricter than
//! the tolerance, and an item it flags is decided by the f64 check ([`super::interp`]'s
//! driver), then either refused or recomputed in f64 arithmetic (as is an item whose
//! `(t − ½)Ω` leaves the f32 sine's range).

use crate::batch::at;
use crate::fastmath32;

/// Lanes per block of the native float32 kernels.
pub const LANES32: usize = 16;

type Q32 = [f32; 4];

#[inline(always)]
fn dot(a: Q32, b: Q32) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

#[inline(always)]
fn scale(a: Q32, s: f32) -> Q32 {
    [a[0] * s, a[1] * s, a[2] * s, a[3] * s]
}

#[inline(always)]
fn add(a: Q32, b: Q32) -> Q32 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

#[inline(always)]
fn sub(a: Q32, b: Q32) -> Q32 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

/// `1/sqrt(x)` near 1 by its Taylor series to order 2 in `e = x − 1` (the order-3 term is
/// below 1e-14 for a squared norm that passes the f32 tolerance, far below an f32 ulp).
#[inline(always)]
fn rsqrt_near_one(x: f32) -> f32 {
    let e = x - 1.0;
    1.0 - e * (0.5 - e * 0.375)
}

/// Squared-norm bounds of the f32 test: the f64 kernel's bounds for `f32::UNIT_TOL`, pulled
/// in by 1e-6 (more than the f32 dot's rounding), so that it never passes an item the f64 rule
/// refuses; the items between are flagged and decided in f64.
#[inline(always)]
fn bounds32(tol: f64) -> (f32, f32) {
    let (lo, hi) = crate::interp::unit_bounds(tol);
    ((lo + 1e-6) as f32, (hi - 1e-6) as f32)
}

/// The branch-free f32 slerp of one pair: the result and whether the item needs the f64
/// driver's attention (norm near or past the tolerance, non-finite, `|q0·q1| < 1e-6`,
/// `Ω > π/2`, or `(t − ½)Ω` beyond the f32 sine's range).
#[inline(always)]
pub(crate) fn slerp_lane32(q0: Q32, q1: Q32, t: f32, short: bool, lo: f32, hi: f32) -> (Q32, bool) {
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
    let dn = dd2.sqrt();
    let sn = ss2.sqrt();
    let om = 2.0 * fastmath32::atan2_pos(dn, sn);
    let ph = (t - 0.5) * om;
    let (sp, cp) = fastmath32::sin_cos(ph);
    let u = 1.0 - t;
    let hc = cp / sn;
    let hs = sp / dn;
    let small = om < 1e-8;
    let ca = if small { u } else { hc - hs };
    let cb = if small { t } else { hc + hs };
    // the result (ca·a + cb·b)/|...| formed from the inputs themselves (a = r0·q0, b = r1·e1):
    // the weights carry the normalisations, so each output component has two roundings
    let (r0, r1) = (rsqrt_near_one(x0), rsqrt_near_one(x1));
    let (wa, wb) = (ca * r0, cb * r1);
    let rr = (wa * wa) * x0 + (wb * wb) * x1 + 2.0 * (wa * wb) * (sgn * d01);
    let k = 1.0 / rr.sqrt();
    let r = add(scale(q0, wa * k), scale(e1, wb * k));
    let r = if t == 0.0 {
        q0
    } else if t == 1.0 {
        e1
    } else {
        r
    };
    let far = !(ph.abs() <= fastmath32::SIN_RANGE);
    // decided in f64: the short path's flip where the f32 dot's sign is not certain (its
    // rounding is below 1e-6), and arcs past a quarter turn (oriented path only), where the
    // ends' f32 rounding is amplified by 1/|a + b|
    let f64_needed = (d01.abs() < 1e-6) | !(ss2 >= 2.0);
    let bad = !((x0 >= lo) & (x0 <= hi)) | !((x1 >= lo) & (x1 <= hi)) | !t.is_finite();
    (r, bad | far | f64_needed)
}

/// Run [`slerp_lane32`] over `out` in blocks of [`LANES32`] (length-1 broadcasting of the
/// inputs), pushing the index of every flagged item onto `flagged`, in order. One or two items
/// run the lane function item by item (the same bits as in a block).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn blocks32(
    out: &mut [Q32],
    q0: &[Q32],
    q1: &[Q32],
    t: &[f32],
    start: usize,
    short: bool,
    tol: f64,
    flagged: &mut Vec<usize>,
) {
    let (lo, hi) = bounds32(tol);
    let n = out.len();
    if n <= 2 {
        for (l, o) in out.iter_mut().enumerate() {
            let i = start + l;
            let (q, e) = slerp_lane32(*at(q0, i), *at(q1, i), *at(t, i), short, lo, hi);
            *o = q;
            if e {
                flagged.push(i);
            }
        }
        return;
    }
    let mut k = 0;
    while k < n {
        let m = LANES32.min(n - k);
        let mut a = [[0.0f32; LANES32]; 4];
        let mut b = [[0.0f32; LANES32]; 4];
        let mut tt = [0.0f32; LANES32];
        if m == LANES32 && q0.len() > 1 && q1.len() > 1 && t.len() > 1 {
            let i = start + k;
            let (x, y, z) = (&q0[i..i + LANES32], &q1[i..i + LANES32], &t[i..i + LANES32]);
            for l in 0..LANES32 {
                for c in 0..4 {
                    a[c][l] = x[l][c];
                    b[c][l] = y[l][c];
                }
                tt[l] = z[l];
            }
        } else {
            for l in 0..LANES32 {
                let i = start + k + l.min(m - 1);
                let (x, y) = (at(q0, i), at(q1, i));
                for c in 0..4 {
                    a[c][l] = x[c];
                    b[c][l] = y[c];
                }
                tt[l] = *at(t, i);
            }
        }
        let mut r = [[0.0f32; LANES32]; 4];
        let mut bl = [false; LANES32];
        for l in 0..LANES32 {
            let (q, e) = slerp_lane32(
                [a[0][l], a[1][l], a[2][l], a[3][l]],
                [b[0][l], b[1][l], b[2][l], b[3][l]],
                tt[l],
                short,
                lo,
                hi,
            );
            for c in 0..4 {
                r[c][l] = q[c];
            }
            bl[l] = e;
        }
        let o = &mut out[k..k + m];
        for l in 0..m {
            o[l] = [r[0][l], r[1][l], r[2][l], r[3][l]];
        }
        if bl.iter().fold(false, |x, y| x | *y) {
            for (l, &e) in bl.iter().enumerate().take(m) {
                if e {
                    flagged.push(start + k + l);
                }
            }
        }
        k += LANES32;
    }
}

crate::dispatch! {
    /// One chunk of the native f32 slerp kernel, run by the copy compiled for the SIMD path
    /// [`crate::par::simd`] names.
    pub(crate) fn slerp32_chunk(
        out: &mut [Q32],
        q0: &[Q32],
        q1: &[Q32],
        t: &[f32],
        start: usize,
        short: bool,
        tol: f64,
        flagged: &mut Vec<usize>,
    ) {
        blocks32(out, q0, q1, t, start, short, tol, flagged)
    }
}

#[cfg(test)]
mod tests {
    use crate::interp::{slerp, Path};
    use crate::quat::{add, dot, norm, sub, Quat};

    /// Rotation angle between an f32 result and an f64 reference (both normalised).
    fn angle(r: [f32; 4], e: Quat) -> f64 {
        let r: Quat = [r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64];
        let (nr, ne) = (dot(r, r).sqrt(), dot(e, e).sqrt());
        let r = r.map(|c| c / nr);
        let e = e.map(|c| c / ne);
        let (d, s) = (norm(sub(r, e)), norm(add(r, e)));
        4.0 * d.min(s).atan2(d.max(s))
    }

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / (1u64 << 53) as f64 - 0.5
    }

    /// Worst angle error (rad) of the native f32 kernel and of f32 storage with f64
    /// arithmetic, against the f64 slerp of the same f32 inputs, over pairs at each relative
    /// angle (quaternion angle Ω = angle/2) and each t.
    fn worst(angles: &[f64], ts: &[f32], path: Path) -> (f64, f64) {
        let mut s = 7u64;
        let (mut wn, mut w64) = (0.0f64, 0.0f64);
        for &ang in angles {
            for _ in 0..256 {
                let q: Quat = [lcg(&mut s), lcg(&mut s), lcg(&mut s), lcg(&mut s)];
                let q = q.map(|c| c / norm(q));
                let ax = [lcg(&mut s), lcg(&mut s), lcg(&mut s)];
                let na = (ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]).sqrt();
                let h = ang / 2.0;
                let r = [
                    h.sin() * ax[0] / na,
                    h.sin() * ax[1] / na,
                    h.sin() * ax[2] / na,
                    h.cos(),
                ];
                let q1 = crate::quat::mul(q, r);
                let a = q.map(|c| c as f32);
                let b = q1.map(|c| c as f32);
                let n = ts.len();
                let mut o = vec![[0.0f32; 4]; n];
                let mut o64 = vec![[0.0f32; 4]; n];
                super::super::interp::slerp_native_into(&mut o, &[a], &[b], ts, path).unwrap();
                let (a64, b64) = (a.map(|c| c as f64), b.map(|c| c as f64));
                for (i, &t) in ts.iter().enumerate() {
                    let e = slerp(a64, b64, t as f64, path);
                    o64[i] = e.map(|c| c as f32);
                    // beyond |t| = 1, relative to 1 + |t| (as tests/mpref.py measures)
                    let d = if t.abs() > 1.0 {
                        1.0 + t.abs() as f64
                    } else {
                        1.0
                    };
                    wn = wn.max(angle(o[i], e) / d);
                    w64 = w64.max(angle(o64[i], e) / d);
                }
            }
        }
        (wn, w64)
    }

    /// The native kernel's worst errors (in `f32::EPSILON`s of rotation angle, against the
    /// f64 slerp of the same f32 inputs) stay within the documented bounds; `--nocapture`
    /// prints them per angle, beside f32 storage with f64 arithmetic.
    #[test]
    fn native_f32_error_bounds() {
        let pi = std::f64::consts::PI;
        let angles = [
            1e-12,
            1e-9,
            1e-6,
            1e-3,
            1.0,
            2.0,
            pi - 1e-3,
            pi - 1e-6,
            pi - 1e-9,
        ];
        let tin: Vec<f32> = (0..=20).map(|i| i as f32 / 20.0).collect();
        let tout: Vec<f32> = (0..=40).map(|i| -5.0 + i as f32 / 4.0).collect();
        let far = [2.0 * pi - 1e-3, 2.0 * pi - 1e-6, 2.0 * pi - 1e-4];
        for (name, a, t, p) in [
            ("short t in [0,1]", &angles[..], &tin, Path::Short),
            ("short t in [-5,5]", &angles[..], &tout, Path::Short),
            ("oriented, Omega -> pi", &far[..], &tin, Path::Oriented),
        ] {
            for &x in a {
                let (wn, w64) = worst(&[x], t, p);
                eprintln!("  angle {x:.3e}: native {wn:.3e}, f64 arithmetic {w64:.3e}");
            }
            let (wn, w64) = worst(a, t, p);
            let u = f32::EPSILON as f64;
            let bound = match p {
                Path::Oriented => w64 / u, // computed by the f64 lane
                _ if t.len() > 21 => 8.0,
                _ => 3.0,
            };
            assert!(wn / u <= bound, "{name}: {} ulps", wn / u);
            eprintln!(
                "{name}: native {wn:.3e} rad ({:.2} ulps of 1), f64 arithmetic {w64:.3e} ({:.2})",
                wn / u,
                w64 / u
            );
        }
    }
}
