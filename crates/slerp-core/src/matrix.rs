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
/// floating point) take the vectorised closed form [`from_matrix_fast`]; the others the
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
        let mut flagged = Vec::new();
        let part = &m[start * sz..(start + chunk.len()) * sz];
        if dim == 3 {
            from_mat3_chunk(chunk, part.as_chunks::<9>().0, 0, &mut flagged);
        } else {
            from_mat4_chunk(chunk, part.as_chunks::<16>().0, 0, &mut flagged);
        }
        for k in flagged {
            let i = start + k;
            let mi = &m[i * sz..(i + 1) * sz];
            if let Some(_) = mi.iter().position(|v| !v.to_f64().is_finite()) {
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
        Ok(())
    })
}

/// Batch [`as_matrix`] into `dim`×`dim` row-major matrices (4: homogeneous, zero translation).
pub fn as_matrix_into<T: Real>(out: &mut [T], q: &[[T; 4]], dim: usize) -> Result<()> {
    check_dim(dim)?;
    let sz = dim * dim;
    if out.len() % sz != 0 {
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
    if out.len() % sz != 0 {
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

// ---- vectorised kernels ---------------------------------------------------------------------

use crate::interp::{rsqrt_near_one, unit_bounds};
use crate::lanes::{map_blocks, MapLane};

#[derive(Clone, Copy)]
struct AsMat3 {
    lo: f64,
    hi: f64,
}

#[inline(always)]
fn mat_of(q: Quat) -> (Mat3, f64) {
    let x2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    let r = rsqrt_near_one(x2);
    (mat_unit([q[0] * r, q[1] * r, q[2] * r, q[3] * r]), x2)
}

impl MapLane<4, 9> for AsMat3 {
    #[inline(always)]
    fn lane(self, q: [f64; 4]) -> ([f64; 9], bool) {
        let (m, x2) = mat_of(q);
        (m, !((x2 >= self.lo) & (x2 <= self.hi)))
    }
}

#[derive(Clone, Copy)]
struct AsMat4 {
    lo: f64,
    hi: f64,
}

impl MapLane<4, 16> for AsMat4 {
    #[inline(always)]
    fn lane(self, q: [f64; 4]) -> ([f64; 16], bool) {
        let (m, x2) = mat_of(q);
        (
            [
                m[0], m[1], m[2], 0.0, m[3], m[4], m[5], 0.0, m[6], m[7], m[8], 0.0, 0.0, 0.0, 0.0,
                1.0,
            ],
            !((x2 >= self.lo) & (x2 <= self.hi)),
        )
    }
}

crate::dispatch! {
    fn as_mat3_chunk<T: Real>(out: &mut [[T; 9]], q: &[[T; 4]], start: usize, flagged: &mut Vec<usize>) -> () {
        let (lo, hi) = unit_bounds(T::UNIT_TOL);
        map_blocks(out, q, start, AsMat3 { lo, hi }, |i| flagged.push(i))
    }
}

crate::dispatch! {
    fn as_mat4_chunk<T: Real>(out: &mut [[T; 16]], q: &[[T; 4]], start: usize, flagged: &mut Vec<usize>) -> () {
        let (lo, hi) = unit_bounds(T::UNIT_TOL);
        map_blocks(out, q, start, AsMat4 { lo, hi }, |i| flagged.push(i))
    }
}

/// Largest `‖MᵀM − I‖_max` (and `|det M − 1|`) for which [`from_matrix_fast`] is used: the
/// refinement step leaves an error of order its square, far below rounding.
pub const FAST_RESIDUAL: f64 = 1e-8;

/// The nearest rotation of a matrix that is a rotation to within [`FAST_RESIDUAL`]:
/// Shepperd's closed form (the largest of `1 + tr`, `1 + 2m_ii − tr` under the square root),
/// then one step of shifted power iteration on Bar-Itzhack's K, `q ← (K + I) q`, which for
/// such a matrix removes the error to second order (K's other eigenvalues are −1 to within
/// the residual): the result equals the eigenvector [`from_matrix`] finds, to rounding.
/// Returns the quaternion (canonical sign) and whether the matrix was outside the fast case.
#[inline(always)]
pub(crate) fn from_matrix_fast(m: Mat3) -> (Quat, bool) {
    let [m00, m01, m02, m10, m11, m12, m20, m21, m22] = m;
    // residual of orthonormality and the determinant
    let c = |a: usize, b: usize| m[a] * m[b] + m[a + 3] * m[b + 3] + m[a + 6] * m[b + 6];
    let r = [
        c(0, 0) - 1.0,
        c(1, 1) - 1.0,
        c(2, 2) - 1.0,
        c(0, 1),
        c(0, 2),
        c(1, 2),
    ];
    let res = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let det = m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20)
        + m02 * (m10 * m21 - m11 * m20);
    let slow = !(res <= FAST_RESIDUAL) | !((det - 1.0).abs() <= 3.0 * FAST_RESIDUAL);
    // Shepperd: pick the largest pivot among 1 + tr, 1 + 2 m_ii - tr
    let tr = m00 + m11 + m22;
    let p = [
        1.0 + 2.0 * m00 - tr,
        1.0 + 2.0 * m11 - tr,
        1.0 + 2.0 * m22 - tr,
        1.0 + tr,
    ];
    let b01 = p[0] >= p[1];
    let i01 = if b01 { 0.0 } else { 1.0 };
    let p01 = if b01 { p[0] } else { p[1] };
    let b23 = p[2] >= p[3];
    let i23 = if b23 { 2.0 } else { 3.0 };
    let p23 = if b23 { p[2] } else { p[3] };
    let bsel = p01 >= p23;
    let idx = if bsel { i01 } else { i23 };
    let piv = if bsel { p01 } else { p23 };
    let s = 0.5 / piv.sqrt();
    let h = 0.5 * piv.sqrt();
    // the four candidate rows (x, y, z, w) for each pivot, scaled by s, pivot entry h
    let qx = [h, (m01 + m10) * s, (m02 + m20) * s, (m21 - m12) * s];
    let qy = [(m01 + m10) * s, h, (m12 + m21) * s, (m02 - m20) * s];
    let qz = [(m02 + m20) * s, (m12 + m21) * s, h, (m10 - m01) * s];
    let qw = [(m21 - m12) * s, (m02 - m20) * s, (m10 - m01) * s, h];
    let q: Quat = std::array::from_fn(|k| {
        if idx == 0.0 {
            qx[k]
        } else if idx == 1.0 {
            qy[k]
        } else if idx == 2.0 {
            qz[k]
        } else {
            qw[k]
        }
    });
    // one shifted power step with K + I, then normalise
    let k = k_matrix(&m);
    let v: Quat = std::array::from_fn(|r| {
        k[r][0] * q[0] + k[r][1] * q[1] + k[r][2] * q[2] + k[r][3] * q[3] + q[r]
    });
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]).sqrt();
    let v = [v[0] / n, v[1] / n, v[2] / n, v[3] / n];
    // canonical sign: w > 0, ties by x, y, z
    let key = if v[3] != 0.0 {
        v[3]
    } else if v[0] != 0.0 {
        v[0]
    } else if v[1] != 0.0 {
        v[1]
    } else {
        v[2]
    };
    let sg = if key < 0.0 { -1.0 } else { 1.0 };
    ([v[0] * sg, v[1] * sg, v[2] * sg, v[3] * sg], slow)
}

#[derive(Clone, Copy)]
struct FromMat3;

impl MapLane<9, 4> for FromMat3 {
    #[inline(always)]
    fn lane(self, m: [f64; 9]) -> ([f64; 4], bool) {
        from_matrix_fast(m)
    }
}

#[derive(Clone, Copy)]
struct FromMat4;

impl MapLane<16, 4> for FromMat4 {
    #[inline(always)]
    fn lane(self, m: [f64; 16]) -> ([f64; 4], bool) {
        let (q, slow) = from_matrix_fast([m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]]);
        let row_ok = (m[12].abs() <= 1e-6)
            & (m[13].abs() <= 1e-6)
            & (m[14].abs() <= 1e-6)
            & ((m[15] - 1.0).abs() <= 1e-6);
        (q, slow | !row_ok)
    }
}

crate::dispatch! {
    fn from_mat3_chunk<T: Real>(out: &mut [[T; 4]], m: &[[T; 9]], start: usize, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, m, start, FromMat3, |i| flagged.push(i))
    }
}

crate::dispatch! {
    fn from_mat4_chunk<T: Real>(out: &mut [[T; 4]], m: &[[T; 16]], start: usize, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, m, start, FromMat4, |i| flagged.push(i))
    }
}
