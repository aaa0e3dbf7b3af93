//! Shared plumbing of the batch kernels: broadcasting by length and input validation.
//!
//! Every batch kernel writes `out.len()` items; each input has either `out.len()` items or one
//! item, which is then used for every output ("length-1 broadcasting"). General numpy
//! broadcasting is done by the caller (the Python layer, or the binding's small-call path
//! through [`broadcast_shape`] and [`broadcast_into`]), which hands the kernels contiguous
//! slices.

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

/// The numpy broadcast of batch shapes (right-aligned; a dimension of 1 stretches), or `None`
/// when they do not broadcast together.
pub fn broadcast_shape(shapes: &[&[usize]]) -> Option<Vec<usize>> {
    let nd = shapes.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut out = vec![1usize; nd];
    for s in shapes {
        for (o, &d) in out[nd - s.len()..].iter_mut().zip(s.iter()) {
            if *o == 1 {
                *o = d;
            } else if d != 1 && d != *o {
                return None;
            }
        }
    }
    Some(out)
}

/// Copy `src`, an array of batch shape `from` (C order, items of `item` scalars), into `out`
/// as the array of batch shape `to` that numpy's `broadcast_to(src, to)` would be, in C
/// order: the copy a partially broadcast argument needs before a kernel reads it. `from`
/// must broadcast to `to` (at most as many dimensions, each 1 or equal): else
/// `CoreError::Length` and `out` untouched, as when `src` or `out` has another size.
pub fn broadcast_into<X: Copy>(
    arg: &'static str,
    out: &mut [X],
    src: &[X],
    from: &[usize],
    to: &[usize],
    item: usize,
) -> Result<()> {
    let fits = from.len() <= to.len()
        && from
            .iter()
            .zip(&to[to.len() - from.len()..])
            .all(|(&f, &t)| f == t || f == 1);
    let n_from: usize = from.iter().product();
    let n_to: usize = to.iter().product();
    if !fits || src.len() != n_from * item || out.len() != n_to * item {
        return Err(CoreError::Length {
            arg,
            expected: format!("an array of batch shape {from:?} broadcast to {to:?}"),
            got: src.len(),
        });
    }
    if n_to == 0 {
        return Ok(());
    }
    // the source stride of every output dimension (0 where the source is stretched or absent)
    let lead = to.len() - from.len();
    let mut stride = vec![0usize; to.len()];
    let mut s = item;
    for k in (0..from.len()).rev() {
        stride[lead + k] = if from[k] == 1 { 0 } else { s };
        s *= from[k];
    }
    let mut idx = vec![0usize; to.len()];
    let mut at = 0usize;
    for o in out.chunks_exact_mut(item) {
        o.copy_from_slice(&src[at..at + item]);
        // advance the odometer
        for k in (0..to.len()).rev() {
            idx[k] += 1;
            at += stride[k];
            if idx[k] < to[k] {
                break;
            }
            at -= stride[k] * idx[k];
            idx[k] = 0;
        }
    }
    Ok(())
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

/// Whether every quaternion of a block is finite and unit within `tol` by the plain norm
/// `dot(q, q).sqrt()` with `quat::plain_norm_ok` (then it is `quat::norm`): true proves the
/// block good under `check_unit`'s own test; false sends it to that test. Branch-free, so it
/// vectorises at the target's baseline width (this layer is below `simd`'s `dispatch!`).
#[inline]
fn unit_block<T: Real>(s: &[[T; 4]], tol: f64) -> bool {
    let mut ok = true;
    for q in s {
        let v = load4(q);
        let d = crate::quat::dot(v, v);
        ok &= crate::quat::plain_norm_ok(d) & ((d.sqrt() - 1.0).abs() <= tol);
    }
    ok
}

/// Every quaternion finite and unit within `T::UNIT_TOL`.
///
/// Blocks of 256 are first checked by the plain norm, branch-free (`unit_block`); a block that
/// does not pass is checked item by item, which reports its first bad item.
pub fn check_unit<T: Real>(arg: &'static str, s: &[[T; 4]]) -> Result<()> {
    for (b, blk) in s.chunks(256).enumerate() {
        if !unit_block(blk, T::UNIT_TOL) {
            check_unit_items(arg, blk, b * 256)?;
        }
    }
    Ok(())
}

/// [`check_unit`] item by item, indices from `first`.
fn check_unit_items<T: Real>(arg: &'static str, s: &[[T; 4]], first: usize) -> Result<()> {
    for (k, q) in s.iter().enumerate() {
        let index = first + k;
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

#[cfg(test)]
mod broadcast_tests {
    use super::{broadcast_into, broadcast_shape};

    #[test]
    fn shapes() {
        assert_eq!(broadcast_shape(&[&[3, 1], &[5]]), Some(vec![3, 5]));
        assert_eq!(broadcast_shape(&[&[], &[2, 2]]), Some(vec![2, 2]));
        assert_eq!(broadcast_shape(&[&[0], &[1]]), Some(vec![0]));
        assert_eq!(broadcast_shape(&[&[2], &[3]]), None);
        assert_eq!(broadcast_shape(&[]), Some(vec![]));
    }

    #[test]
    fn copies_as_numpy_broadcast_to() {
        // src of batch shape (3, 1), items of 2: rows a, b, c; to (2, 3, 4)
        let src: Vec<i32> = (0..6).collect();
        let mut out = vec![-1; 2 * 3 * 4 * 2];
        broadcast_into("x", &mut out, &src, &[3, 1], &[2, 3, 4], 2).unwrap();
        for i in 0..2 {
            for j in 0..3 {
                for k in 0..4 {
                    let o = ((i * 3 + j) * 4 + k) * 2;
                    assert_eq!(&out[o..o + 2], &src[j * 2..j * 2 + 2]);
                }
            }
        }
        // (1, 4) to (3, 4): each row copied
        let src: Vec<i32> = (0..4).collect();
        let mut out = vec![0; 12];
        broadcast_into("x", &mut out, &src, &[1, 4], &[3, 4], 1).unwrap();
        assert_eq!(out, [0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3]);
        assert!(broadcast_into("x", &mut out, &src, &[2, 4], &[3, 4], 1).is_err());
        assert!(broadcast_into("x", &mut out, &src, &[4], &[3, 4], 2).is_err());
        let mut empty: Vec<i32> = vec![];
        broadcast_into("x", &mut empty, &src, &[1, 4], &[0, 4], 1).unwrap();
    }
}
