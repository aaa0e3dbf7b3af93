//! Rotating vectors: `v' = q v q*` (and its inverse `q* v q`), scalar and batch.
//!
//! The batch kernel works like the others (see [`crate::lanes`]): items are gathered in blocks
//! of [`LANES`], a branch-free per-item function computes them and flags items that need
//! attention (a non-unit or non-finite quaternion, a non-finite vector, an overflowing result);
//! flagged items are diagnosed afterwards, so that the error names the lowest such index.

use crate::batch::{check_len, check_unit_item};
use crate::error::{CoreError, Result};
use crate::lanes::LANES;
use crate::quat::Quat;
use crate::real::Real;

/// The rotation matrix of `q` scaled by `2 / |q|²` (so any non-zero `q` acts as the rotation
/// it represents), row-major, transposed when `inverse`.
#[inline(always)]
fn matrix(q: Quat, inverse: bool) -> [f64; 9] {
    let [x, y, z, w] = q;
    let n = x * x + y * y + z * z + w * w;
    let s = 2.0 / n;
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (xw, yw, zw) = (x * w, y * w, z * w);
    // the skew (antisymmetric) part changes sign under transposition
    let k = if inverse { -1.0 } else { 1.0 };
    [
        1.0 - s * (yy + zz),
        s * (xy - k * zw),
        s * (xz + k * yw),
        s * (xy + k * zw),
        1.0 - s * (xx + zz),
        s * (yz - k * xw),
        s * (xz - k * yw),
        s * (yz + k * xw),
        1.0 - s * (xx + yy),
    ]
}

#[inline(always)]
fn apply(m: &[f64; 9], v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

/// Rotate `v` by the rotation of the non-zero quaternion `q`: `q v q*` for unit `q`
/// (`q* v q` when `inverse`). `q` is normalised implicitly (the matrix is scaled by `2/|q|²`).
#[inline]
pub fn rotate(q: Quat, v: [f64; 3], inverse: bool) -> [f64; 3] {
    apply(&matrix(q, inverse), v)
}

crate::dispatch! {
    fn rotate_chunk<T: Real>(out: &mut [[T; 3]], q: &[[T; 4]], v: &[[T; 3]], start: usize, inverse: bool, lo: f64, hi: f64, flagged: &mut Vec<usize>) -> () {
        let n = out.len();
        let mut k = 0;
        let mut qa = [[0.0f64; LANES]; 4];
        let mut va = [[0.0f64; LANES]; 3];
        let mut ya = [[0.0f64; LANES]; 3];
        let mut fl = [false; LANES];
        while k < n {
            let m = LANES.min(n - k);
            for l in 0..LANES {
                let i = start + k + l.min(m - 1);
                let qs = if q.len() == 1 { &q[0] } else { &q[i] };
                let vs = if v.len() == 1 { &v[0] } else { &v[i] };
                for c in 0..4 {
                    qa[c][l] = qs[c].to_f64();
                }
                for c in 0..3 {
                    va[c][l] = vs[c].to_f64();
                }
            }
            for l in 0..LANES {
                let qi = [qa[0][l], qa[1][l], qa[2][l], qa[3][l]];
                let nn = qi[0] * qi[0] + qi[1] * qi[1] + qi[2] * qi[2] + qi[3] * qi[3];
                let r = apply(&matrix(qi, inverse), [va[0][l], va[1][l], va[2][l]]);
                let ok = nn >= lo && nn <= hi;
                for c in 0..3 {
                    ya[c][l] = r[c];
                }
                fl[l] = !ok;
            }
            for l in 0..m {
                let o = [T::from_f64(ya[0][l]), T::from_f64(ya[1][l]), T::from_f64(ya[2][l])];
                out[k + l] = o;
                // a non-finite vector, or a result beyond the storage type's range
                let finite = o.iter().all(|c| c.to_f64().abs() <= f64::MAX);
                if fl[l] || !finite {
                    flagged.push(start + k + l);
                }
            }
            k += LANES;
        }
    }
}

/// Batch [`rotate`]: `out[i] = q[i] v[i] q[i]*` (`q[i]* v[i] q[i]` when `inverse`), with
/// length-1 broadcasting of `q` and `v`.
///
/// Errors: a quaternion that is not finite or not unit within `T::UNIT_TOL` (`q`), a
/// non-finite vector (`v`), a result beyond the floating-point range (`v`, for vectors within
/// a factor √3 of the largest float).
pub fn rotate_into<T: Real>(
    out: &mut [[T; 3]],
    q: &[[T; 4]],
    v: &[[T; 3]],
    inverse: bool,
) -> Result<()> {
    check_len("q", q, out.len())?;
    check_len("v", v, out.len())?;
    let (lo, hi) = {
        let (a, b) = (1.0 - T::UNIT_TOL, 1.0 + T::UNIT_TOL);
        (a * a, b * b)
    };
    crate::par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        rotate_chunk(chunk, q, v, start, inverse, lo, hi, &mut flagged);
        match flagged.first() {
            None => Ok(()),
            Some(&i) => {
                check_unit_item("q", q, i)?;
                let vi = if v.len() == 1 { &v[0] } else { &v[i] };
                if !vi.iter().all(|c| c.to_f64().is_finite()) {
                    return Err(CoreError::NonFinite { arg: "v", index: i });
                }
                Err(CoreError::Degenerate {
                    arg: "v",
                    index: i,
                    what: "rotated overflows the floating-point range".into(),
                })
            }
        }
    })
}
