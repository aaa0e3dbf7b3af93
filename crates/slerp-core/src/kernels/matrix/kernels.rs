//! The vectorised half of [`super`]: branch-free per-item lanes of `as_matrix` and the
//! closed-form nearest rotation (Shepperd plus one power step), and their block runners.

use super::*;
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
    pub(super) fn as_mat3_chunk<T: Real>(out: &mut [[T; 9]], q: &[[T; 4]], start: usize, flagged: &mut Vec<usize>) -> () {
        let (lo, hi) = unit_bounds(T::UNIT_TOL);
        map_blocks(out, q, start, AsMat3 { lo, hi }, |i| flagged.push(i))
    }
}

crate::dispatch! {
    pub(super) fn as_mat4_chunk<T: Real>(out: &mut [[T; 16]], q: &[[T; 4]], start: usize, flagged: &mut Vec<usize>) -> () {
        let (lo, hi) = unit_bounds(T::UNIT_TOL);
        map_blocks(out, q, start, AsMat4 { lo, hi }, |i| flagged.push(i))
    }
}

/// Largest `‖MᵀM − I‖_max` (and `|det M − 1|`) for which `from_matrix_fast` is used: the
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
    pub(super) fn from_mat3_chunk<T: Real>(out: &mut [[T; 4]], m: &[[T; 9]], start: usize, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, m, start, FromMat3, |i| flagged.push(i))
    }
}

crate::dispatch! {
    pub(super) fn from_mat4_chunk<T: Real>(out: &mut [[T; 4]], m: &[[T; 16]], start: usize, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, m, start, FromMat4, |i| flagged.push(i))
    }
}
