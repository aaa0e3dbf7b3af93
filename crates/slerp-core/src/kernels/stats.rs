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
    mean_of_moments(m)
}

/// The mean from the upper triangle of `M = Σ wᵢ qᵢ qᵢᵀ` (as [`mean`]).
#[allow(clippy::needless_range_loop)]
fn mean_of_moments(mut m: [[f64; 4]; 4]) -> Option<Quat> {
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

/// The 10 entries `(r, c)`, `r ≤ c`, of the upper triangle of a 4×4 matrix, row by row.
const UPPER: [(usize, usize); 10] = [
    (0, 0),
    (0, 1),
    (0, 2),
    (0, 3),
    (1, 1),
    (1, 2),
    (1, 3),
    (2, 2),
    (2, 3),
    (3, 3),
];

/// Lanes of the moment sums: item `i` of a group adds into lane `i % MEAN_LANES`, and the
/// lanes are added in order at the end. The order depends on nothing but the group (not the
/// threads, not the SIMD path), so neither do the bits; the lanes vectorise.
const MEAN_LANES: usize = 8;

crate::dispatch! {
    /// `M = Σ wᵢ q̂ᵢ q̂ᵢᵀ` (upper triangle) of one group `q` (`q̂`: `q` normalised, as
    /// `quat::normalize`), weights `w` of the group's length or one for all, or none (1).
    fn moments<T: Real>(q: &[[T; 4]], w: Option<&[T]>) -> [[f64; 4]; 4] {
        let mut acc = [[0.0f64; MEAN_LANES]; 10];
        let full = q.len() / MEAN_LANES * MEAN_LANES;
        // whole blocks: every loop over the constant lanes, so that it vectorises
        for (b, blk) in q[..full].chunks_exact(MEAN_LANES).enumerate() {
            let mut v = [[0.0f64; MEAN_LANES]; 4];
            let mut plain = true;
            for l in 0..MEAN_LANES {
                let x = load(&blk[l]);
                for c in 0..4 {
                    v[c][l] = x[c];
                }
                plain &= quat::plain_norm_ok(quat::dot(x, x));
            }
            if plain {
                // quat::normalize's bits: its plain branch, in lanes
                for l in 0..MEAN_LANES {
                    let n = (v[0][l] * v[0][l] + v[1][l] * v[1][l] + v[2][l] * v[2][l]
                        + v[3][l] * v[3][l])
                        .sqrt();
                    for c in 0..4 {
                        v[c][l] /= n;
                    }
                }
            } else {
                for l in 0..MEAN_LANES {
                    let x = quat::normalize(load(&blk[l]));
                    for c in 0..4 {
                        v[c][l] = x[c];
                    }
                }
            }
            let mut wl = [1.0f64; MEAN_LANES];
            if let Some(w) = w {
                for l in 0..MEAN_LANES {
                    wl[l] = at(w, b * MEAN_LANES + l).to_f64();
                }
            }
            for (k, &(r, c)) in UPPER.iter().enumerate() {
                for l in 0..MEAN_LANES {
                    acc[k][l] += wl[l] * v[r][l] * v[c][l];
                }
            }
        }
        // the last items, each in its own lane as above
        for (l, x) in q[full..].iter().enumerate() {
            let v = quat::normalize(load(x));
            let wi = w.map_or(1.0, |w| at(w, full + l).to_f64());
            for (k, &(r, c)) in UPPER.iter().enumerate() {
                acc[k][l] += wi * v[r] * v[c];
            }
        }
        let mut m = [[0.0f64; 4]; 4];
        for (k, &(r, c)) in UPPER.iter().enumerate() {
            m[r][c] = acc[k].iter().sum();
        }
        m
    }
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
    // groups of several blocks: their blocks in parallel, the unit check in the same pass
    // (a failed block sends the whole check to `check_unit`, which names the first bad item,
    // before the weights are checked, as for small groups)
    let w_len_ok = weights.is_none_or(|w| w.len() == q.len() || w.len() == 1);
    let big = if len > MEAN_BLOCK && w_len_ok {
        let mut sums = Vec::with_capacity(out.len());
        let mut ok = true;
        for g in 0..out.len() {
            let first = g * len;
            let wg = weights.map(|w| group_weights(w, first, len));
            let (m, good) = group_moments(&q[first..first + len], wg)?;
            ok &= good;
            sums.push(m);
        }
        if !ok {
            check_unit("q", q)?;
        }
        Some(sums)
    } else {
        check_unit("q", q)?;
        None
    };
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
    if let Some(sums) = big {
        for (g, (o, m)) in out.iter_mut().zip(sums).enumerate() {
            *o = store(unique(mean_of_moments(m), g * len)?);
        }
        return Ok(());
    }
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let g = start + k;
            let first = g * len;
            let wg = weights.map(|w| group_weights(w, first, len));
            *o = store(unique(
                mean_of_moments(moments(&q[first..first + len], wg)),
                first,
            )?);
        }
        Ok(())
    })
}

/// The weights of the group of `len` quaternions from `first` (all of them when one).
fn group_weights<T>(w: &[T], first: usize, len: usize) -> &[T] {
    if w.len() == 1 {
        w
    } else {
        &w[first..first + len]
    }
}

/// Items per block of a group's moment sums: a group of more than this many quaternions is
/// summed block by block (each as [`moments`]), then the blocks' sums in block order. The
/// blocks do not depend on the threads, so neither do the bits; the blocks run in parallel.
pub const MEAN_BLOCK: usize = 16 * 1024;

/// The moments of one group of more than [`MEAN_BLOCK`] quaternions, its blocks in
/// parallel, and whether every quaternion passed `check_unit`.
fn group_moments<T: Real>(q: &[[T; 4]], w: Option<&[T]>) -> Result<([[f64; 4]; 4], bool)> {
    let mut blocks = vec![([[0.0f64; 4]; 4], true); q.len().div_ceil(MEAN_BLOCK)];
    crate::par::run_from(&mut blocks, 2, |start, chunk| {
        for (k, (m, good)) in chunk.iter_mut().enumerate() {
            let a = (start + k) * MEAN_BLOCK;
            let b = (a + MEAN_BLOCK).min(q.len());
            let wb = w.map(|w| if w.len() == 1 { w } else { &w[a..b] });
            *good = check_unit("q", &q[a..b]).is_ok();
            *m = moments(&q[a..b], wb);
        }
        Ok(())
    })?;
    let mut m = [[0.0f64; 4]; 4];
    let mut ok = true;
    for (bm, good) in &blocks {
        ok &= good;
        for &(r, c) in &UPPER {
            m[r][c] += bm[r][c];
        }
    }
    Ok((m, ok))
}

/// The mean of a group from `first`, or its error when not unique.
fn unique(m: Option<Quat>, first: usize) -> Result<Quat> {
    m.ok_or_else(|| CoreError::Degenerate {
        arg: "q",
        index: first,
        what: "starts a set of rotations whose mean is not unique (e.g. two rotations 180 \
               degrees apart with equal weights, or all weights zero)"
            .into(),
    })
}
