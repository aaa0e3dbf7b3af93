//! Batch kernels of the quaternion algebra (see [`crate::quat`] for the scalar maths).
//!
//! Every kernel writes `out.len()` items and accepts inputs of that length or of length 1.

use crate::batch::{at, check_finite, check_finite_n, check_len, check_nonzero, check_unit};
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat};
use crate::real::{load, store, Real};

fn check_out_finite<T: Real, const N: usize>(
    arg: &'static str,
    out: &[[T; N]],
    what: &str,
) -> Result<()> {
    match out
        .iter()
        .position(|q| q.iter().any(|v| !v.to_f64().is_finite()))
    {
        None => Ok(()),
        Some(index) => Err(CoreError::Degenerate {
            arg,
            index,
            what: what.to_string(),
        }),
    }
}

fn map1<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]], f: impl Fn(Quat) -> Quat) -> Result<()> {
    check_len("q", q, out.len())?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store(f(load(at(q, i))));
    }
    Ok(())
}

/// Items per block of the fused kernels: each block is computed, then checked while it is
/// still in L1.
const BLOCK: usize = 256;

/// Every scalar finite (no short cut: the loop vectorises).
#[inline(always)]
fn all_finite<T: Real, const N: usize>(s: &[[T; N]]) -> bool {
    let mut bad = false;
    for v in s.as_flattened() {
        bad |= !v.to_f64().is_finite();
    }
    !bad
}

crate::dispatch! {
    /// `out[i] = p[i] q[i]` over one chunk of the output (`start`: its first item), inputs
    /// of the output's length or 1; true when every output scalar is finite.
    fn mul_chunk<T: Real>(out: &mut [[T; 4]], p: &[[T; 4]], q: &[[T; 4]], start: usize) -> bool {
        let mut ok = true;
        for (b, ob) in out.chunks_mut(BLOCK).enumerate() {
            let s = start + b * BLOCK;
            let e = s + ob.len();
            match (p.len() == 1, q.len() == 1) {
                (false, false) => {
                    for ((o, x), y) in ob.iter_mut().zip(&p[s..e]).zip(&q[s..e]) {
                        *o = store(quat::mul(load(x), load(y)));
                    }
                }
                (true, false) => {
                    let x = load(&p[0]);
                    for (o, y) in ob.iter_mut().zip(&q[s..e]) {
                        *o = store(quat::mul(x, load(y)));
                    }
                }
                (false, true) => {
                    let y = load(&q[0]);
                    for (o, x) in ob.iter_mut().zip(&p[s..e]) {
                        *o = store(quat::mul(load(x), y));
                    }
                }
                (true, true) => {
                    let r = store(quat::mul(load(&p[0]), load(&q[0])));
                    ob.fill(r);
                }
            }
            ok &= all_finite(ob);
        }
        ok
    }
}

/// The unary maps of [`unary_chunk`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum Unary {
    Conjugate,
    Inverse,
    Normalize,
}

crate::dispatch! {
    /// `out[i] = op(q[i])` over one chunk of the output (`start`: its first item); true when
    /// every output scalar is finite.
    fn unary_chunk<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]], start: usize, op: Unary) -> bool {
        let mut ok = true;
        for (b, ob) in out.chunks_mut(BLOCK).enumerate() {
            let s = start + b * BLOCK;
            let src = if q.len() == 1 { &q[..1] } else { &q[s..s + ob.len()] };
            macro_rules! each {
                ($f:path) => {
                    if src.len() == ob.len() {
                        for (o, x) in ob.iter_mut().zip(src) {
                            *o = store($f(load(x)));
                        }
                    } else {
                        ob.fill(store($f(load(&src[0]))));
                    }
                };
            }
            // inverse / normalize over whole blocks: the plain norm `dot(q, q).sqrt()` in
            // lanes where every item of the block allows it (quat::norm's own fast branch,
            // so the same bits), else item by item
            let plain = op != Unary::Conjugate && src.len() == ob.len() && {
                let mut all = true;
                for x in src {
                    let v = load(x);
                    all &= quat::plain_norm_ok(quat::dot(v, v));
                }
                all
            };
            match op {
                Unary::Conjugate => each!(quat::conj),
                Unary::Inverse if plain => {
                    for (o, x) in ob.iter_mut().zip(src) {
                        let v = load(x);
                        let n = quat::dot(v, v).sqrt();
                        let c = quat::conj(v);
                        *o = store([c[0] / n / n, c[1] / n / n, c[2] / n / n, c[3] / n / n]);
                    }
                }
                Unary::Normalize if plain => {
                    for (o, x) in ob.iter_mut().zip(src) {
                        let v = load(x);
                        let n = quat::dot(v, v).sqrt();
                        *o = store([v[0] / n, v[1] / n, v[2] / n, v[3] / n]);
                    }
                }
                Unary::Inverse => each!(quat::inverse),
                Unary::Normalize => each!(quat::normalize),
            }
            ok &= all_finite(ob);
        }
        ok
    }
}

/// Run a fused kernel over `out` (in parallel above `par::MIN_PARALLEL` items): `Ok(true)`
/// when every output scalar came out finite, `Ok(false)` when some did not (the caller then
/// finds and reports the bad item with the plain checks, so errors are those of one pass of
/// checks per argument, in argument order, whatever the chunks).
fn fused<T: Real>(out: &mut [[T; 4]], f: impl Fn(&mut [[T; 4]], usize) -> bool + Sync) -> bool {
    crate::par::run(out, |start, chunk| {
        if f(chunk, start) {
            Ok(())
        } else {
            Err(CoreError::NonFinite {
                arg: "out",
                index: start,
            })
        }
    })
    .is_ok()
}

/// `out = p q` (Hamilton product). Any finite quaternions.
///
/// One pass per item (multiply, then check the block's outputs while in cache), in SIMD, on
/// several threads above `par::MIN_PARALLEL` items. A non-finite input always gives a
/// non-finite output, so a clean output proves the inputs finite; otherwise the inputs and
/// outputs are checked in order for the error.
pub fn multiply_into<T: Real>(out: &mut [[T; 4]], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    if fused(out, |chunk, start| mul_chunk(chunk, p, q, start)) {
        return Ok(());
    }
    check_finite_n("p", p)?;
    check_finite_n("q", q)?;
    check_out_finite("p", out, "times q overflows the floating-point range")
}

/// `out = conj(q)` (fused as [`multiply_into`]: the output is finite iff the input is).
pub fn conjugate_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("q", q, out.len())?;
    if fused(out, |chunk, start| {
        unary_chunk(chunk, q, start, Unary::Conjugate)
    }) {
        return Ok(());
    }
    check_finite_n("q", q)
}

/// `out = q⁻¹`; the zero quaternion is an error. Fused as [`multiply_into`]: a non-finite or
/// zero input gives a non-finite output.
pub fn inverse_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("q", q, out.len())?;
    if fused(out, |chunk, start| {
        unary_chunk(chunk, q, start, Unary::Inverse)
    }) {
        return Ok(());
    }
    check_nonzero("q", q)?;
    check_out_finite("q", out, "is too small to invert in this precision")
}

/// `out = q / |q|`; the zero quaternion is an error. Fused as [`multiply_into`]: a non-finite
/// or zero input gives a non-finite output.
pub fn normalize_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("q", q, out.len())?;
    if fused(out, |chunk, start| {
        unary_chunk(chunk, q, start, Unary::Normalize)
    }) {
        return Ok(());
    }
    check_nonzero("q", q)
}

/// `out = p·q` in R^4.
pub fn dot_into<T: Real>(out: &mut [T], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    check_finite_n("p", p)?;
    check_finite_n("q", q)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = T::from_f64(quat::dot(load(at(p, i)), load(at(q, i))));
    }
    Ok(())
}

/// `out = exp(q)`.
pub fn exp_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_finite_n("q", q)?;
    map1(out, q, quat::exp)?;
    check_out_finite("q", out, "has an exponential too large for this precision")
}

/// `out = log(q)` (principal branch); the zero quaternion is an error.
pub fn log_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_nonzero("q", q)?;
    map1(out, q, quat::log)
}

/// `out = q^t`; the zero quaternion is an error.
pub fn power_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]], t: &[T]) -> Result<()> {
    check_len("q", q, out.len())?;
    check_len("t", t, out.len())?;
    check_nonzero("q", q)?;
    check_finite("t", t)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store(quat::power(load(at(q, i)), at(t, i).to_f64()));
    }
    check_out_finite("q", out, "raised to t overflows the floating-point range")
}

/// `out = rotation angle between p and q` in [0, π], for unit quaternions.
pub fn angle_between_into<T: Real>(out: &mut [T], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    check_unit("p", p)?;
    check_unit("q", q)?;
    for (i, o) in out.iter_mut().enumerate() {
        let a = quat::normalize(load(at(p, i)));
        let b = quat::normalize(load(at(q, i)));
        *o = T::from_f64(quat::angle_between(a, b));
    }
    Ok(())
}

/// `out = canonical(q)` (w ≥ 0, tie rule of [`quat::canonical`]).
pub fn canonical_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_finite_n("q", q)?;
    map1(out, q, quat::canonical)
}

/// Sign continuity: `q` holds consecutive series of `len` quaternions; within each series,
/// item k is negated when its dot with the (already processed) item k−1 is negative. The
/// first item of each series is kept.
pub fn unflip_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]], len: usize) -> Result<()> {
    if q.len() != out.len() {
        return Err(CoreError::Length {
            arg: "q",
            expected: out.len().to_string(),
            got: q.len(),
        });
    }
    if len == 0 || !q.len().is_multiple_of(len) {
        return Err(CoreError::Length {
            arg: "q",
            expected: format!("a multiple of {len}"),
            got: q.len(),
        });
    }
    check_finite_n("q", q)?;
    for (os, qs) in out.chunks_mut(len).zip(q.chunks(len)) {
        let mut prev = load(&qs[0]);
        os[0] = qs[0];
        for k in 1..len {
            let mut c = load(&qs[k]);
            if quat::dot(prev, c) < 0.0 {
                c = quat::neg(c);
            }
            os[k] = store(c);
            prev = c;
        }
    }
    Ok(())
}
