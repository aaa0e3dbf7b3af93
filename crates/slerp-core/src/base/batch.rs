//! Shared plumbing of the batch kernels: broadcasting by length and input validation.
//!
//! Every batch kernel writes `out.len()` items; each input has either `out.len()` items or one
//! item, which is then used for every output ("length-1 broadcasting"). General numpy
//! broadcasting is done by the Python layer, which hands the core contiguous slices.

use crate::error::{CoreError, Result};
use crate::real::{load4, Real};

/// Check that an input has `n` items or one.
pub fn check_len<X>(arg: &'static str, s: &[X], n: usize) -> Result<()> {
    if s.len() == n || s.len() == 1 {
        Ok(())
    } else {
        Err(CoreError::Length {
            arg,
            expected: format!("{n} or 1"),
            got: s.len(),
        })
    }
}

/// Item `i` of a length-1-broadcast input.
#[inline(always)]
pub fn at<X>(s: &[X], i: usize) -> &X {
    if s.len() == 1 {
        &s[0]
    } else {
        &s[i]
    }
}

/// Every scalar finite.
pub fn check_finite<T: Real>(arg: &'static str, s: &[T]) -> Result<()> {
    match s.iter().position(|v| !v.to_f64().is_finite()) {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite { arg, index }),
    }
}

/// Every item of an array of N-vectors finite.
pub fn check_finite_n<T: Real, const N: usize>(arg: &'static str, s: &[[T; N]]) -> Result<()> {
    match s
        .iter()
        .position(|q| q.iter().any(|v| !v.to_f64().is_finite()))
    {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite { arg, index }),
    }
}

/// Every quaternion finite and unit within `T::UNIT_TOL`.
pub fn check_unit<T: Real>(arg: &'static str, s: &[[T; 4]]) -> Result<()> {
    for (index, q) in s.iter().enumerate() {
        let q = load4(q);
        if !q.iter().all(|v| v.is_finite()) {
            return Err(CoreError::NonFinite { arg, index });
        }
        let norm = crate::quat::norm(q);
        if (norm - 1.0).abs() > T::UNIT_TOL {
            return Err(CoreError::NotUnit {
                arg,
                index,
                norm,
                tol: T::UNIT_TOL,
                of: "quaternion",
            });
        }
    }
    Ok(())
}

/// Every quaternion finite and non-zero.
pub fn check_nonzero<T: Real>(arg: &'static str, s: &[[T; 4]]) -> Result<()> {
    check_finite_n(arg, s)?;
    match s.iter().position(|q| crate::quat::norm(load4(q)) == 0.0) {
        None => Ok(()),
        Some(index) => Err(CoreError::Degenerate {
            arg,
            index,
            what: "is the zero quaternion, which has no inverse or direction".into(),
        }),
    }
}

/// Validate item `i` of a length-1-broadcast array of quaternions that must be unit, reporting
/// it as item `i` (the diagnosis step of the fused kernels, which flag items in bulk).
pub fn check_unit_item<T: Real>(arg: &'static str, s: &[[T; 4]], i: usize) -> Result<()> {
    let j = if s.len() == 1 { 0 } else { i };
    check_unit(arg, &s[j..j + 1]).map_err(|e| match e {
        CoreError::NonFinite { arg, .. } => CoreError::NonFinite { arg, index: i },
        CoreError::NotUnit {
            arg, norm, tol, of, ..
        } => CoreError::NotUnit {
            arg,
            index: i,
            norm,
            tol,
            of,
        },
        other => other,
    })
}
