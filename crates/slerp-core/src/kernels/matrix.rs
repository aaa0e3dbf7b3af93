//! Rotation matrices: quaternion ↔ 3×3 (row-major, acting on column vectors: `v' = M v`), the
//! nearest rotation to any 3×3 matrix, and the lecture's LinMat.

use crate::batch::{at, check_finite, check_len};
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat};
use crate::real::Real;

/// A 3×3 matrix, row-major.
pub type Mat3 = [f64; 9];

/// The rotation matrix of a unit quaternion (normalised first).
#[inline]
pub fn as_matrix(q: Quat) -> Mat3 {
    mat_unit(quat::normalize(q))
}

/// The rotation matrix of an exactly unit quaternion (the formula itself).
#[inline(always)]
fn mat_unit(q: Quat) -> Mat3 {
    let [x, y, z, w] = q;
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (xw, yw, zw) = (x * w, y * w, z * w);
    [
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - zw),
        2.0 * (xz + yw),
        2.0 * (xy + zw),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - xw),
        2.0 * (xz - yw),
        2.0 * (yz + xw),
        1.0 - 2.0 * (xx + yy),
    ]
}

fn det3(m: &Mat3) -> f64 {
    m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
        + m[2] * (m[3] * m[7] - m[4] * m[6])
}

/// Why a matrix has no (unique) nearest rotation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixProblem {
    /// det < 0: a reflection, not a rotation.
    Reflection,
    /// Rank too low: several rotations are equally near.
    NotUnique,
}

impl MatrixProblem {
    fn describe(self) -> &'static str {
        match self {
            MatrixProblem::Reflection => {
                "is a reflection (determinant < 0), not a rotation; it has no nearest rotation \
                 that this function will pick for you"
            }
            MatrixProblem::NotUnique => {
                "has no unique nearest rotation (it is singular: rank < 2, e.g. the element-wise \
                 blend of two rotations 180 degrees apart at t = 0.5)"
            }
        }
    }
}

/// Eigen-decomposition of a symmetric 4×4 matrix by cyclic Jacobi rotations.
/// Returns (eigenvalues, eigenvectors as columns `v[row][col]`).
pub(crate) fn jacobi4(mut a: [[f64; 4]; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
    let mut v = [[0.0; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..64 {
        let off: f64 = (0..4)
            .flat_map(|p| ((p + 1)..4).map(move |q| (p, q)))
            .map(|(p, q)| a[p][q] * a[p][q])
            .sum();
        let scale: f64 = (0..4).map(|p| a[p][p] * a[p][p]).sum::<f64>() + off;
        if off <= 1e-36 * scale || off == 0.0 {
            break;
        }
        for p in 0..4 {
            for q in (p + 1)..4 {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..4 {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let vkp = row[p];
                    let vkq = row[q];
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ([a[0][0], a[1][1], a[2][2], a[3][3]], v)
}

/// Bar-Itzhack's symmetric 4×4 matrix of a 3×3 matrix, in (x, y, z, w) order: its dominant
/// eigenvector is the quaternion of the nearest rotation. Linear in `m`.
pub(crate) fn k_matrix(m: &Mat3) -> [[f64; 4]; 4] {
    let [m00, m01, m02, m10, m11, m12, m20, m21, m22] = *m;
    [
        [m00 - m11 - m22, m10 + m01, m20 + m02, m21 - m12],
        [m10 + m01, m11 - m00 - m22, m21 + m12, m02 - m20],
        [m20 + m02, m21 + m12, m22 - m00 - m11, m10 - m01],
        [m21 - m12, m02 - m20, m10 - m01, m00 + m11 + m22],
    ]
}

/// The unit quaternion of the rotation nearest to `m` in the Frobenius norm (the rotation
/// factor of its polar decomposition), canonical sign (w ≥ 0).
///
/// Method (Bar-Itzhack 2000): the dominant eigenvector of the symmetric 4×4 matrix K built from
/// `m`; for an exact rotation it is that rotation's quaternion, for any other matrix with
/// det > 0 it is the nearest rotation. Errors when det < 0 (a reflection) or when the
/// nearest rotation is not unique (rank < 2).
pub fn from_matrix(m: &Mat3) -> std::result::Result<Quat, MatrixProblem> {
    let fro2: f64 = m.iter().map(|v| v * v).sum();
    let det = det3(m);
    // det of the matrix scaled to unit Frobenius size per axis
    let scale3 = (fro2 / 3.0).powf(1.5);
    if det < -1e-12 * scale3 {
        return Err(MatrixProblem::Reflection);
    }
    let (vals, vecs) = jacobi4(k_matrix(m));
    let mut order = [0usize, 1, 2, 3];
    order.sort_by(|&a, &b| vals[b].total_cmp(&vals[a]));
    let (l1, l2) = (vals[order[0]], vals[order[1]]);
    // gap = 2 (σ2 + σ3) for det > 0; relative to the size σ1 + σ2 + σ3 of the largest one
    if l1 - l2 <= 1e-12 * l1.abs().max(f64::MIN_POSITIVE) || l1 <= 0.0 {
        return Err(MatrixProblem::NotUnique);
    }
    let c = order[0];
    let q = [vecs[0][c], vecs[1][c], vecs[2][c], vecs[3][c]];
    Ok(quat::canonical(quat::normalize(q)))
}

fn block3<T: Real>(m: &[T], dim: usize) -> Mat3 {
    std::array::from_fn(|k| m[(k / 3) * dim + k % 3].to_f64())
}

fn check_homogeneous<T: Real>(arg: &'static str, m: &[T], count: usize) -> Result<()> {
    for i in 0..count {
        let r = &m[i * 16 + 12..i * 16 + 16];
        let ok =
            r[..3].iter().all(|v| v.to_f64().abs() <= 1e-6) && (r[3].to_f64() - 1.0).abs() <= 1e-6;
        if !ok {
            return Err(CoreError::Degenerate {
                arg,
                index: i,
                what: "is not an affine homogeneous matrix (its bottom row must be [0, 0, 0, 1])"
                    .into(),
            });
        }
    }
    Ok(())
}

fn check_dim(dim: usize) -> Result<()> {
    if dim == 3 || dim == 4 {
        Ok(())
    } else {
        Err(CoreError::InvalidArgument {
            arg: "m",
            what: format!("must be 3x3 or 4x4, got {dim}x{dim}"),
        })
    }
}

/// Batch [`from_matrix`] over `dim`×`dim` row-major matrices (`dim` 3, or 4 for homogeneous
/// matrices, whose translation is ignored and whose bottom row must be [0, 0, 0, 1]).
///
/// Matrices that are rotations to within [`FAST_RESIDUAL`] (every rotation matrix computed in
/// floating point) take the vectorised closed form (`kernels::from_matrix_fast`); the others the
/// eigen method; both give the nearest rotation, to rounding.
pub fn from_matrix_into<T: Real>(out: &mut [[T; 4]], m: &[T], dim: usize) -> Result<()> {
    check_dim(dim)?;
    let sz = dim * dim;
    if m.len() != out.len() * sz {
        return Err(CoreError::Length {
            arg: "m",
            expected: format!("{}", out.len() * sz),
            got: m.len(),
        });
    }
    crate::par::run(out, |start, chunk| {
        let part = &m[start * sz..(start + chunk.len()) * sz];
        from_matrix_block(chunk, part, start, dim)
    })
}

/// [`from_matrix_into`] of one block of items on the calling thread: `m` holds the
/// `out.len()` matrices (`dim` 3 or 4, checked by the caller) of the items from `start` on
/// (errors name `start + k`). For kernels that convert matrices on their way to something
/// else, block by block, without an array of quaternions.
pub(crate) fn from_matrix_block<T: Real>(
    chunk: &mut [[T; 4]],
    m: &[T],
    start: usize,
    dim: usize,
) -> Result<()> {
    let sz = dim * dim;
    let mut flagged = Vec::new();
    if dim == 3 {
        from_mat3_chunk(chunk, m.as_chunks::<9>().0, 0, &mut flagged);
    } else {
        from_mat4_chunk(chunk, m.as_chunks::<16>().0, 0, &mut flagged);
    }
    for k in flagged {
        {
            let i = start + k;
            let mi = &m[k * sz..(k + 1) * sz];
            if mi.iter().any(|v| !v.to_f64().is_finite()) {
                return Err(CoreError::NonFinite { arg: "m", index: i });
            }
            if dim == 4 {
                check_homogeneous("m", mi, 1).map_err(|e| match e {
                    CoreError::Degenerate { arg, what, .. } => CoreError::Degenerate {
                        arg,
                        index: i,
                        what,
                    },
                    other => other,
                })?;
            }
            let q = from_matrix(&block3(mi, dim)).map_err(|p| CoreError::Degenerate {
                arg: "m",
                index: i,
                what: p.describe().into(),
            })?;
            chunk[k] = q.map(T::from_f64);
        }
    }
    Ok(())
}

/// Batch [`as_matrix`] into `dim`×`dim` row-major matrices (4: homogeneous, zero translation).
pub fn as_matrix_into<T: Real>(out: &mut [T], q: &[[T; 4]], dim: usize) -> Result<()> {
    check_dim(dim)?;
    let sz = dim * dim;
    if !out.len().is_multiple_of(sz) {
        return Err(CoreError::Length {
            arg: "out",
            expected: format!("a multiple of {sz}"),
            got: out.len(),
        });
    }
    let n = out.len() / sz;
    check_len("q", q, n)?;
    let first_bad = |flagged: Vec<usize>| -> Result<()> {
        match flagged.first() {
            Some(&i) => crate::batch::check_unit_item("q", q, i),
            None => Ok(()),
        }
    };
    if dim == 3 {
        let o = out.as_chunks_mut::<9>().0;
        crate::par::run(o, |start, chunk| {
            let mut flagged = Vec::new();
            as_mat3_chunk(chunk, q, start, &mut flagged);
            first_bad(flagged)
        })
    } else {
        let o = out.as_chunks_mut::<16>().0;
        crate::par::run(o, |start, chunk| {
            let mut flagged = Vec::new();
            as_mat4_chunk(chunk, q, start, &mut flagged);
            first_bad(flagged)
        })
    }
}

fn write_block<T: Real>(o: &mut [T], r: &Mat3, dim: usize) {
    for k in 0..9 {
        o[(k / 3) * dim + k % 3] = T::from_f64(r[k]);
    }
    if dim == 4 {
        for k in 0..3 {
            o[k * 4 + 3] = T::from_f64(0.0);
            o[12 + k] = T::from_f64(0.0);
        }
        o[15] = T::from_f64(1.0);
    }
}

/// The lecture's LinMat: the element-wise line `(1−t) M0 + t M1` between `dim`×`dim` matrices.
///
/// With `project`, the 3×3 rotation block of each blend is replaced by its nearest rotation
/// ([`from_matrix`]), the lecture's "projection on the unit quaternion sphere"; a 4×4 keeps its
/// blended translation and gets the bottom row [0, 0, 0, 1]. Without `project`, the raw blend
/// (not a rotation in general). Endpoints: the inputs at t = 0, 1 (projected when `project`).
/// Errors: non-finite input, and with `project` a blend that is a reflection or has no unique
/// nearest rotation (two rotations 180° apart at t = 1/2).
pub fn lin_mat_into<T: Real>(
    out: &mut [T],
    m0: &[T],
    m1: &[T],
    t: &[T],
    dim: usize,
    project: bool,
) -> Result<()> {
    check_dim(dim)?;
    let sz = dim * dim;
    if !out.len().is_multiple_of(sz) {
        return Err(CoreError::Length {
            arg: "out",
            expected: format!("a multiple of {sz}"),
            got: out.len(),
        });
    }
    let n = out.len() / sz;
    for (arg, s) in [("m0", m0), ("m1", m1)] {
        if s.len() != n * sz && s.len() != sz {
            return Err(CoreError::Length {
                arg,
                expected: format!("{} or {sz}", n * sz),
                got: s.len(),
            });
        }
        if let Some(p) = s.iter().position(|v| !v.to_f64().is_finite()) {
            return Err(CoreError::NonFinite { arg, index: p / sz });
        }
    }
    check_len("t", t, n)?;
    check_finite("t", t)?;
    let item = |s: &[T], i: usize| -> usize {
        if s.len() == sz {
            0
        } else {
            i * sz
        }
    };
    for i in 0..n {
        let a = &m0[item(m0, i)..item(m0, i) + sz];
        let b = &m1[item(m1, i)..item(m1, i) + sz];
        let tv = at(t, i).to_f64();
        let o = &mut out[i * sz..(i + 1) * sz];
        for k in 0..sz {
            let (x, y) = (a[k].to_f64(), b[k].to_f64());
            o[k] = T::from_f64(if tv == 0.0 {
                x
            } else if tv == 1.0 {
                y
            } else {
                (1.0 - tv) * x + tv * y
            });
        }
        if project {
            let blend: Mat3 = std::array::from_fn(|k| {
                let j = (k / 3) * dim + k % 3;
                if tv == 0.0 || tv == 1.0 {
                    o[j].to_f64()
                } else {
                    (1.0 - tv) * a[j].to_f64() + tv * b[j].to_f64()
                }
            });
            let q = from_matrix(&blend).map_err(|p| CoreError::Degenerate {
                arg: "t",
                index: i,
                what: format!("gives a blend of m0 and m1 that {}", p.describe()),
            })?;
            let tr: [T; 3] = if dim == 4 {
                [o[3], o[7], o[11]]
            } else {
                [T::from_f64(0.0); 3]
            };
            write_block(o, &as_matrix(q), dim);
            if dim == 4 {
                o[3] = tr[0];
                o[7] = tr[1];
                o[11] = tr[2];
            }
        }
    }
    Ok(())
}

mod kernels;

pub(crate) use kernels::from_matrix_fast;
pub use kernels::FAST_RESIDUAL;
use kernels::{as_mat3_chunk, as_mat4_chunk, from_mat3_chunk, from_mat4_chunk};
