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

/// `out = p q` (Hamilton product). Any finite quaternions.
pub fn multiply_into<T: Real>(out: &mut [[T; 4]], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    check_finite_n("p", p)?;
    check_finite_n("q", q)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store(quat::mul(load(at(p, i)), load(at(q, i))));
    }
    check_out_finite("p", out, "times q overflows the floating-point range")
}

/// `out = conj(q)`.
pub fn conjugate_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_finite_n("q", q)?;
    map1(out, q, quat::conj)
}

/// `out = q⁻¹`; the zero quaternion is an error.
pub fn inverse_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_nonzero("q", q)?;
    map1(out, q, quat::inverse)?;
    check_out_finite("q", out, "is too small to invert in this precision")
}

/// `out = q / |q|`; the zero quaternion is an error.
pub fn normalize_into<T: Real>(out: &mut [[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_nonzero("q", q)?;
    map1(out, q, quat::normalize)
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
