//! Helpers and proptest strategies shared by the test files of `slerp-core` (each file in
//! `tests/` is its own crate and includes this module with `mod support;`).

#![allow(dead_code, unused_imports)]

pub use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

pub use proptest::prelude::*;
pub use slerp_core::convert;
pub use slerp_core::euler::{self, EulerSeq};
pub use slerp_core::glm::{self, GlmOp};
pub use slerp_core::interp::{self, Path};
pub use slerp_core::matrix::{self, Mat3, MatrixProblem};
pub use slerp_core::ops;
pub use slerp_core::quat::{self, Quat, IDENTITY};
pub use slerp_core::real::{load4, store4, Real};
pub use slerp_core::CoreError;

pub const CASES: u32 = 256;

/// `CASES` random cases per property; no regression files written next to the tests.
pub fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(CASES)
    }
}

pub const SEQS: [&str; 12] = [
    "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ",
];

// ---------------------------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------------------------

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Rotation angle between two (not necessarily normalised) quaternions.
pub fn rot_dist(p: Quat, q: Quat) -> f64 {
    quat::angle_between(quat::normalize(p), quat::normalize(q))
}

/// `| |q| - 1 |`, measured with an error-free sum of squares so that the measurement itself
/// does not add rounding of the size being checked.
pub fn norm_err_exact(q: Quat) -> f64 {
    // double-double accumulation of sum x_i^2
    let (mut hi, mut lo) = (0.0f64, 0.0f64);
    for &x in &q {
        let p = x * x;
        let e = x.mul_add(x, -p);
        let s = hi + p;
        let bp = s - hi;
        let err = (hi - (s - bp)) + (p - bp);
        hi = s;
        lo += err + e;
    }
    // |q| - 1 = (s - 1) / (|q| + 1)
    let s_minus_1 = (hi - 1.0) + lo;
    (s_minus_1 / ((hi + lo).sqrt() + 1.0)).abs()
}

/// Distance of `r` from the plane spanned by `a` and `b` in R^4.
pub fn plane_residual(r: Quat, a: Quat, b: Quat) -> f64 {
    let e0 = quat::normalize(a);
    let b_perp = quat::sub(b, quat::scale(e0, quat::dot(b, e0)));
    let mut res = quat::sub(r, quat::scale(e0, quat::dot(r, e0)));
    let nb = quat::norm(b_perp);
    if nb > 1e-300 {
        let e1 = quat::scale(b_perp, 1.0 / nb);
        res = quat::sub(res, quat::scale(e1, quat::dot(res, e1)));
    }
    quat::norm(res)
}

pub fn short_end(q0: Quat, q1: Quat) -> Quat {
    interp::path_end(q0, q1, Path::Short)
}

pub fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|k| {
        let (i, j) = (k / 3, k % 3);
        (0..3).map(|l| a[i * 3 + l] * b[l * 3 + j]).sum()
    })
}

pub fn diag(a: f64, b: f64, c: f64) -> Mat3 {
    [a, 0.0, 0.0, 0.0, b, 0.0, 0.0, 0.0, c]
}

/// Wrapped difference of two angles, in [0, pi].
pub fn ang_diff(a: f64, b: f64) -> f64 {
    ((a - b + PI).rem_euclid(2.0 * PI) - PI).abs()
}

pub fn is_proper(seq: EulerSeq) -> bool {
    seq.axes[0] == seq.axes[2]
}

pub fn seq_name(k: usize, lower: bool) -> String {
    if lower {
        SEQS[k].to_ascii_lowercase()
    } else {
        SEQS[k].to_string()
    }
}

// ---- storage helpers for the batch tests

pub fn st4<T: Real>(q: Quat) -> [T; 4] {
    store4(q)
}

pub fn ld4<T: Real>(q: &[T; 4]) -> Quat {
    load4(q)
}

pub fn bits4<T: Real>(q: &[T; 4]) -> [u64; 4] {
    q.map(|v| v.to_f64().to_bits())
}

pub fn ld<T: Real>(s: &[T]) -> Vec<f64> {
    s.iter().map(|v| v.to_f64()).collect()
}

pub fn st<T: Real>(s: &[f64]) -> Vec<T> {
    s.iter().map(|&v| T::from_f64(v)).collect()
}

// ---------------------------------------------------------------------------------------------
// strategies
// ---------------------------------------------------------------------------------------------

/// Random unit quaternion: four roughly normal components (sum of three uniforms), normalised,
/// near-zero norms rejected.
pub fn unit_quat() -> impl Strategy<Value = Quat> {
    prop::array::uniform4((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)).prop_filter_map(
        "near-zero norm",
        |c| {
            let v = c.map(|(a, b, d)| a + b + d);
            let n = quat::norm(v);
            (n > 1e-3).then(|| quat::scale(v, 1.0 / n))
        },
    )
}

/// Unit quaternion with some components exactly zero: axis-aligned rotations, half turns,
/// exact gimbal-lock orientations.
pub fn sparse_unit_quat() -> impl Strategy<Value = Quat> {
    (
        prop::array::uniform4(-1.0f64..1.0),
        prop::array::uniform4(any::<bool>()),
    )
        .prop_filter_map("all zero", |(v, keep)| {
            let v: Quat = std::array::from_fn(|k| if keep[k] { v[k] } else { 0.0 });
            let n = quat::norm(v);
            (n > 1e-3).then(|| quat::scale(v, 1.0 / n))
        })
}

/// Mostly random, sometimes sparse.
pub fn any_unit_quat() -> impl Strategy<Value = Quat> {
    prop_oneof![4 => unit_quat(), 1 => sparse_unit_quat()]
}

pub fn unit_vec3() -> impl Strategy<Value = [f64; 3]> {
    unit_quat().prop_filter_map("short", |q| {
        let v = [q[0], q[1], q[2]];
        let n = quat::norm([v[0], v[1], v[2], 0.0]);
        (n > 1e-3).then(|| v.map(|x| x / n))
    })
}

/// Random unit vector in R^dim.
pub fn unit_vec(dim: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), dim).prop_filter_map(
        "near-zero norm",
        |c| {
            let v: Vec<f64> = c.into_iter().map(|(a, b, d)| a + b + d).collect();
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            (n > 1e-3).then(|| v.into_iter().map(|x| x / n).collect())
        },
    )
}

/// An orthonormal pair in R^dim.
pub fn orthonormal_pair(dim: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (unit_vec(dim), unit_vec(dim)).prop_filter_map("nearly parallel", |(a, b)| {
        let d: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        let c: Vec<f64> = b.iter().zip(&a).map(|(y, x)| y - d * x).collect();
        let n = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n < 1e-2 {
            return None;
        }
        let c: Vec<f64> = c.into_iter().map(|x| x / n).collect();
        // one more Gram-Schmidt pass for orthogonality to rounding
        let d2: f64 = a.iter().zip(&c).map(|(x, y)| x * y).sum();
        let c: Vec<f64> = c.iter().zip(&a).map(|(y, x)| y - d2 * x).collect();
        let n = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        Some((a, c.into_iter().map(|x| x / n).collect()))
    })
}

/// Two random unit quaternions with `q0 . q1 >= 0` (a short-path pair).
pub fn short_pair() -> impl Strategy<Value = (Quat, Quat)> {
    (any_unit_quat(), any_unit_quat()).prop_map(|(a, b)| (a, short_end(a, b)))
}

/// `(q0, q1 = q0 * rot(axis, angle), axis, angle)`.
pub fn rel_pair(angle: std::ops::Range<f64>) -> impl Strategy<Value = (Quat, Quat, [f64; 3], f64)> {
    (any_unit_quat(), unit_vec3(), angle).prop_map(|(q0, axis, a)| {
        let q1 = quat::mul(q0, convert::from_axis_angle(axis, a));
        (q0, q1, axis, a)
    })
}

/// A pair with `q0 . q1 == 0` exactly (rotations 180 degrees apart): `q1 = [-b, a, -d, c]`.
pub fn orthogonal_quat_pair() -> impl Strategy<Value = (Quat, Quat)> {
    any_unit_quat().prop_map(|q| (q, [-q[1], q[0], -q[3], q[2]]))
}

pub fn t_inside() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..=1.0,
        1 => prop::sample::select(vec![0.0, 1.0, 0.5, 0.25, 0.75, 1e-12, 1.0 - 1e-12]),
    ]
}
