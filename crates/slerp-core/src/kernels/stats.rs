//! Statistics of rotations: the chordal L2 mean (Markley's eigenvector method, scipy's
//! `Rotation.mean`).

use crate::batch::{at, check_finite, check_unit};
use crate::error::{CoreError, Result};
use crate::matrix::jacobi4;
use crate::quat::{self, Quat};
use crate::real::{load, store, Real};

/// Smallest gap between the two largest eigenvalues of `M = Σ wᵢ qᵢ qᵢᵀ`, relative to the
/// largest, for which [`mean`] calls the mean unique. Two rotations 180° apart with equal
/// weights have gap 0: every rotation on the arc between them is equally a mean.
pub const MEAN_MIN_GAP: f64 = 1e-12;

/// The weighted chordal mean of unit quaternions (Markley et al. 2007): the rotation whose
/// matrix minimises `Σ wᵢ ‖Rᵢ − R‖²_F`, i.e. the dominant eigenvector of `M = Σ wᵢ qᵢ qᵢᵀ`.
/// `M` does not change when any `qᵢ` is negated, so neither does the mean. Returns the
/// canonical sign (w ≥ 0), or `None` when the mean is not unique (eigenvalue gap below
/// [`MEAN_MIN_GAP`] of the largest, including all weights zero).
///
/// `weight(i)` is the weight of `q[i]`.
#[allow(clippy::needless_range_loop)]
pub fn mean(q: &[Quat], weight: impl Fn(usize) -> f64) -> Option<Quat> {
    let mut m = [[0.0f64; 4]; 4];
    for (i, qi) in q.iter().enumerate() {
        let w = weight(i);
        for (r, row) in m.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate().skip(r) {
                *cell += w * qi[r] * qi[c];
            }
        }
    }
    for r in 1..4 {
        for c in 0..r {
            let v = m[c][r];
            m[r][c] = v;
        }
    }
    let (vals, vecs) = jacobi4(m);
    let mut order = [0usize, 1, 2, 3];
    order.sort_by(|&x, &y| vals[y].total_cmp(&vals[x]));
    let (l1, l2) = (vals[order[0]], vals[order[1]]);
    if !(l1 > 0.0 && l1 - l2 > MEAN_MIN_GAP * l1) {
        return None;
    }
    let c = order[0];
    Some(quat::canonical(quat::normalize([
        vecs[0][c], vecs[1][c], vecs[2][c], vecs[3][c],
    ])))
}

/// Batch [`mean`]: `q` holds `out.len()` groups of `len` consecutive unit quaternions, and
/// `out[g]` is the mean of group `g`. `weights` has one value per quaternion of `q`, or one
/// value for all, or none (all 1); weights must be finite and ≥ 0.
///
/// Errors: non-unit or non-finite quaternions (`q`, flat index), NaN, infinite or negative
/// weights (`weights`), an empty group, and a group whose mean is not unique (`q`, index of
/// the group's first quaternion): [`CoreError::Degenerate`].
pub fn mean_into<T: Real>(
    out: &mut [[T; 4]],
    q: &[[T; 4]],
    weights: Option<&[T]>,
    len: usize,
) -> Result<()> {
    if len == 0 {
        return Err(CoreError::Length {
            arg: "q",
            expected: "at least 1 rotation per mean".into(),
            got: 0,
        });
    }
    if q.len() != out.len() * len {
        return Err(CoreError::Length {
            arg: "q",
            expected: (out.len() * len).to_string(),
            got: q.len(),
        });
    }
    check_unit("q", q)?;
    if let Some(w) = weights {
        if w.len() != q.len() && w.len() != 1 {
            return Err(CoreError::Length {
                arg: "weights",
                expected: format!("{} or 1", q.len()),
                got: w.len(),
            });
        }
        check_finite("weights", w)?;
        if let Some(index) = w.iter().position(|v| v.to_f64() < 0.0) {
            return Err(CoreError::Degenerate {
                arg: "weights",
                index,
                what: format!("is negative ({:?}); weights must be >= 0", w[index]),
            });
        }
    }
    crate::par::run(out, |start, chunk| {
        let mut buf: Vec<Quat> = Vec::with_capacity(len);
        for (k, o) in chunk.iter_mut().enumerate() {
            let g = start + k;
            let first = g * len;
            buf.clear();
            buf.extend(
                q[first..first + len]
                    .iter()
                    .map(|x| quat::normalize(load(x))),
            );
            let w = |i: usize| match weights {
                None => 1.0,
                Some(w) => at(w, first + i).to_f64(),
            };
            match mean(&buf, w) {
                Some(m) => *o = store(m),
                None => {
                    return Err(CoreError::Degenerate {
                        arg: "q",
                        index: first,
                        what: "starts a set of rotations whose mean is not unique (e.g. two \
                               rotations 180 degrees apart with equal weights, or all weights \
                               zero)"
                            .into(),
                    })
                }
            }
        }
        Ok(())
    })
}
