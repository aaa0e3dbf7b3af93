//! Property and edge-case tests of the public `slerp-core` API.
//!
//! Layout (after glam-rs's test suite):
//! * helpers and proptest strategies;
//! * scalar (f64) tests of `quat`, `interp`, `euler`, `matrix`, named after the property they
//!   check, each a proptest property and/or a set of hand-picked edge cases;
//! * one macro body, `impl_batch_tests!`, instantiated for `f32` and `f64` storage, that drives
//!   the batch `*_into` kernels (the scalar kernels are f64-only).
//!
//! Quaternions are `[x, y, z, w]`, Hamilton product.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

use proptest::prelude::*;
use slerp_core::convert;
use slerp_core::euler::{self, EulerSeq};
use slerp_core::glm::{self, GlmOp};
use slerp_core::interp::{self, Path};
use slerp_core::matrix::{self, Mat3, MatrixProblem};
use slerp_core::ops;
use slerp_core::quat::{self, Quat, IDENTITY};
use slerp_core::real::{load4, store4, Real};
use slerp_core::CoreError;

const CASES: u32 = 256;

/// `CASES` random cases per property; no regression files written next to the tests.
fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(CASES)
    }
}

const SEQS: [&str; 12] = [
    "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ",
];

// ---------------------------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------------------------

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Rotation angle between two (not necessarily normalised) quaternions.
fn rot_dist(p: Quat, q: Quat) -> f64 {
    quat::angle_between(quat::normalize(p), quat::normalize(q))
}

/// `| |q| - 1 |`, measured with an error-free sum of squares so that the measurement itself
/// does not add rounding of the size being checked.
fn norm_err_exact(q: Quat) -> f64 {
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
fn plane_residual(r: Quat, a: Quat, b: Quat) -> f64 {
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

fn short_end(q0: Quat, q1: Quat) -> Quat {
    interp::path_end(q0, q1, Path::Short)
}

fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|k| {
        let (i, j) = (k / 3, k % 3);
        (0..3).map(|l| a[i * 3 + l] * b[l * 3 + j]).sum()
    })
}

fn diag(a: f64, b: f64, c: f64) -> Mat3 {
    [a, 0.0, 0.0, 0.0, b, 0.0, 0.0, 0.0, c]
}

/// Wrapped difference of two angles, in [0, pi].
fn ang_diff(a: f64, b: f64) -> f64 {
    ((a - b + PI).rem_euclid(2.0 * PI) - PI).abs()
}

fn is_proper(seq: EulerSeq) -> bool {
    seq.axes[0] == seq.axes[2]
}

fn seq_name(k: usize, lower: bool) -> String {
    if lower {
        SEQS[k].to_ascii_lowercase()
    } else {
        SEQS[k].to_string()
    }
}

// ---- storage helpers for the batch tests

fn st4<T: Real>(q: Quat) -> [T; 4] {
    store4(q)
}

fn ld4<T: Real>(q: &[T; 4]) -> Quat {
    load4(q)
}

fn bits4<T: Real>(q: &[T; 4]) -> [u64; 4] {
    q.map(|v| v.to_f64().to_bits())
}

fn ld<T: Real>(s: &[T]) -> Vec<f64> {
    s.iter().map(|v| v.to_f64()).collect()
}

fn st<T: Real>(s: &[f64]) -> Vec<T> {
    s.iter().map(|&v| T::from_f64(v)).collect()
}

// ---------------------------------------------------------------------------------------------
// strategies
// ---------------------------------------------------------------------------------------------

/// Random unit quaternion: four roughly normal components (sum of three uniforms), normalised,
/// near-zero norms rejected.
fn unit_quat() -> impl Strategy<Value = Quat> {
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
fn sparse_unit_quat() -> impl Strategy<Value = Quat> {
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
fn any_unit_quat() -> impl Strategy<Value = Quat> {
    prop_oneof![4 => unit_quat(), 1 => sparse_unit_quat()]
}

fn unit_vec3() -> impl Strategy<Value = [f64; 3]> {
    unit_quat().prop_filter_map("short", |q| {
        let v = [q[0], q[1], q[2]];
        let n = quat::norm([v[0], v[1], v[2], 0.0]);
        (n > 1e-3).then(|| v.map(|x| x / n))
    })
}

/// Random unit vector in R^dim.
fn unit_vec(dim: usize) -> impl Strategy<Value = Vec<f64>> {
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
fn orthonormal_pair(dim: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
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
fn short_pair() -> impl Strategy<Value = (Quat, Quat)> {
    (any_unit_quat(), any_unit_quat()).prop_map(|(a, b)| (a, short_end(a, b)))
}

/// `(q0, q1 = q0 * rot(axis, angle), axis, angle)`.
fn rel_pair(angle: std::ops::Range<f64>) -> impl Strategy<Value = (Quat, Quat, [f64; 3], f64)> {
    (any_unit_quat(), unit_vec3(), angle).prop_map(|(q0, axis, a)| {
        let q1 = quat::mul(q0, convert::from_axis_angle(axis, a));
        (q0, q1, axis, a)
    })
}

/// A pair with `q0 . q1 == 0` exactly (rotations 180 degrees apart): `q1 = [-b, a, -d, c]`.
fn orthogonal_quat_pair() -> impl Strategy<Value = (Quat, Quat)> {
    any_unit_quat().prop_map(|q| (q, [-q[1], q[0], -q[3], q[2]]))
}

fn t_inside() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..=1.0,
        1 => prop::sample::select(vec![0.0, 1.0, 0.5, 0.25, 0.75, 1e-12, 1.0 - 1e-12]),
    ]
}

// ---------------------------------------------------------------------------------------------
// Slerp on S^3 (scalar)
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// t = 0 gives q0 and t = 1 the path end, bit for bit.
    #[test]
    fn test_slerp_endpoints_exact(q0 in any_unit_quat(), q1 in any_unit_quat()) {
        for path in [Path::Short, Path::Oriented] {
            let end = interp::path_end(q0, q1, path);
            prop_assert_eq!(interp::slerp(q0, q1, 0.0, path).map(f64::to_bits), q0.map(f64::to_bits));
            prop_assert_eq!(interp::slerp(q0, q1, 1.0, path).map(f64::to_bits), end.map(f64::to_bits));
            prop_assert_eq!(interp::nlerp(q0, q1, 0.0, path).map(f64::to_bits), q0.map(f64::to_bits));
            prop_assert_eq!(interp::nlerp(q0, q1, 1.0, path).map(f64::to_bits), end.map(f64::to_bits));
        }
        // the short path goes to -q1 when q0.q1 < 0, and to q1 otherwise
        let expect = if quat::dot(q0, q1) < 0.0 { quat::neg(q1) } else { q1 };
        prop_assert_eq!(interp::slerp(q0, q1, 1.0, Path::Short), expect);
        prop_assert_eq!(interp::slerp(q0, q1, 1.0, Path::Oriented), q1);
    }

    /// slerp(q0, q1, t) == slerp(q1', q0, 1 - t), q1' the path end.
    #[test]
    fn test_slerp_symmetry(q0 in any_unit_quat(), q1 in any_unit_quat(), t in -1.0f64..2.0) {
        for path in [Path::Short, Path::Oriented] {
            // the oriented path is ill-conditioned next to antipodal ends
            if path == Path::Oriented && quat::dot(q0, q1) < -0.99 {
                continue;
            }
            let end = interp::path_end(q0, q1, path);
            let a = interp::slerp(q0, q1, t, path);
            let b = interp::slerp(end, q0, 1.0 - t, path);
            // same quaternion (not only the same rotation), to rounding
            prop_assert!(max_abs_diff(&a, &b) < 1e-14, "{:?} vs {:?}", a, b);
        }
    }

    /// Equal steps of t give equal rotation angles, and angle(q0, slerp(t)) = t * angle(q0, q1).
    #[test]
    fn test_slerp_constant_speed((q0, q1) in short_pair(), n in 2usize..12) {
        let total = quat::angle_between(q0, q1);
        let pts: Vec<Quat> = (0..=n)
            .map(|k| interp::slerp(q0, q1, k as f64 / n as f64, Path::Short))
            .collect();
        for k in 0..n {
            let step = quat::angle_between(pts[k], pts[k + 1]);
            prop_assert!((step - total / n as f64).abs() < 2e-14, "step {} of {}: {} vs {}", k, n, step, total / n as f64);
            let from0 = quat::angle_between(q0, pts[k + 1]);
            let want = total * (k + 1) as f64 / n as f64;
            prop_assert!((from0 - want).abs() < 2e-14, "{} vs {}", from0, want);
        }
    }

    /// The result lies in span{q0, q1}, on the arc at quaternion angle t*Omega from q0.
    #[test]
    fn test_slerp_geodesic(q0 in any_unit_quat(), q1 in any_unit_quat(), t in -1.0f64..2.0) {
        for path in [Path::Short, Path::Oriented] {
            if path == Path::Oriented && quat::dot(q0, q1) < -0.99 {
                continue;
            }
            let end = interp::path_end(q0, q1, path);
            let r = interp::slerp(q0, q1, t, path);
            prop_assert!(plane_residual(r, q0, end) < 1e-14, "residual {}", plane_residual(r, q0, end));
            let omega = quat::arc(q0, end);
            // signed position along the arc: angle to q0, and the side of q0 it lies on
            if (t * omega).abs() < PI - 1e-3 {
                let a = quat::arc(q0, r);
                prop_assert!((a - (t * omega).abs()).abs() < 1e-13, "arc {} vs {}", a, t * omega);
                if t.abs() * omega > 1e-6 {
                    // on the same side of q0 as the end when t > 0, opposite when t < 0
                    let side = quat::dot(quat::sub(r, quat::scale(q0, quat::dot(r, q0))), end);
                    prop_assert!(side * t >= 0.0 || side.abs() < 1e-14);
                }
            }
        }
    }

    /// Short path: the end is within pi/2 of q0 in quaternion space and every point in [0, 1]
    /// has a non-negative dot with q0 (and with the end).
    #[test]
    fn test_slerp_shortest_path(q0 in any_unit_quat(), q1 in any_unit_quat(), t in t_inside()) {
        let end = short_end(q0, q1);
        prop_assert!(quat::dot(q0, end) >= 0.0);
        prop_assert!(quat::arc(q0, end) <= FRAC_PI_2 + 1e-15);
        let r = interp::slerp(q0, q1, t, Path::Short);
        prop_assert!(quat::dot(r, q0) >= -1e-15, "dot {}", quat::dot(r, q0));
        prop_assert!(quat::dot(r, end) >= -1e-15, "dot {}", quat::dot(r, end));
        // it never turns further than the total rotation
        prop_assert!(quat::angle_between(q0, r) <= quat::angle_between(q0, q1) + 1e-14);
    }

    /// On the short path q1 and -q1 are the same input.
    #[test]
    fn test_slerp_q_vs_minus_q(q0 in any_unit_quat(), q1 in any_unit_quat(), t in -1.0f64..2.0) {
        prop_assume!(quat::dot(q0, q1) != 0.0);
        let a = interp::slerp(q0, q1, t, Path::Short);
        let b = interp::slerp(q0, quat::neg(q1), t, Path::Short);
        prop_assert!(quat::angle_between(a, b) < 1e-14);
        // not just the same rotation: the same quaternion (both start at q0)
        prop_assert!(max_abs_diff(&a, &b) < 1e-15);
        let c = interp::nlerp(q0, quat::neg(q1), t, Path::Short);
        let d = interp::nlerp(q0, q1, t, Path::Short);
        prop_assert!(max_abs_diff(&c, &d) < 1e-15);
    }

    /// Equal inputs give q0 for every t.
    #[test]
    fn test_slerp_equal_inputs(q in any_unit_quat(), t in -3.0f64..4.0) {
        for path in [Path::Short, Path::Oriented] {
            let r = interp::slerp(q, q, t, path);
            prop_assert!(max_abs_diff(&r, &q) <= 4.0 * f64::EPSILON, "{:?} vs {:?}", r, q);
        }
    }

    /// Tiny angles (1e-12 .. 1e-3 rad): the angle from q0 is t*angle to high relative accuracy.
    /// q0 is a signed basis quaternion so that the relative rotation is read off exactly.
    #[test]
    fn test_slerp_angle_near_zero(
        base in 0usize..8,
        axis in unit_vec3(),
        log_angle in -12.0f64..-3.0,
        t in -1.0f64..2.0,
    ) {
        let mut q0 = [0.0; 4];
        q0[base % 4] = if base < 4 { 1.0 } else { -1.0 };
        let theta = 10f64.powf(log_angle);
        let delta = convert::from_axis_angle(axis, theta);
        let q1 = quat::mul(q0, delta); // exact: a signed permutation of delta
        // the rotation angle actually stored in delta
        let dv = quat::norm([delta[0], delta[1], delta[2], 0.0]);
        let theta_stored = 2.0 * dv.atan2(delta[3]);
        let r = interp::slerp(q0, q1, t, Path::Short);
        let rel = quat::mul(quat::conj(q0), r); // exact as well
        let rv = [rel[0], rel[1], rel[2]];
        let expect = (0.5 * t * theta_stored).sin();
        for k in 0..3 {
            let want = expect * axis[k];
            prop_assert!(
                (rv[k] - want).abs() <= 1e-12 * expect.abs() + 1e-300,
                "component {}: {} vs {}", k, rv[k], want
            );
        }
        let ang = 2.0 * quat::norm([rv[0], rv[1], rv[2], 0.0]).atan2(rel[3].abs());
        prop_assert!((ang - t.abs() * theta_stored).abs() <= 1e-12 * t.abs() * theta_stored);
    }

    /// Tiny angles from a random q0: correct to a few ulps in absolute terms.
    #[test]
    fn test_slerp_angle_near_zero_general(
        (q0, q1, _axis, _a) in rel_pair(1e-12..1e-3),
        t in 0.0f64..=1.0,
    ) {
        let r = interp::slerp(q0, q1, t, Path::Short);
        let want = t * quat::angle_between(q0, q1);
        let got = quat::angle_between(q0, r);
        prop_assert!((got - want).abs() < 4e-15 + 1e-12 * want, "{} vs {}", got, want);
    }

    /// Rotations 180 degrees apart (q0.q1 == 0): no flip, r = cos(t pi/2) q0 + sin(t pi/2) q1.
    #[test]
    fn test_slerp_pi((q0, q1) in orthogonal_quat_pair(), t in -1.0f64..2.0) {
        prop_assert_eq!(quat::dot(q0, q1), 0.0);
        prop_assert_eq!(interp::path_end(q0, q1, Path::Short), q1);
        let th = t * FRAC_PI_2;
        let want = quat::add(quat::scale(q0, th.cos()), quat::scale(q1, th.sin()));
        for path in [Path::Short, Path::Oriented] {
            let r = interp::slerp(q0, q1, t, path);
            prop_assert!(max_abs_diff(&r, &want) < 1e-15, "{:?} vs {:?}", r, want);
        }
        if (0.0..=1.0).contains(&t) {
            let r = interp::slerp(q0, q1, t, Path::Short);
            prop_assert!((quat::angle_between(q0, r) - t * PI).abs() < 1e-14);
        }
    }

    /// t = -1 and t = 2: angle |t| * angle along the same axis (the other way for t < 0).
    #[test]
    fn test_slerp_extrapolation((q0, q1, axis, a) in rel_pair(1e-6..FRAC_PI_2)) {
        for t in [-1.0, 2.0, -0.5, 1.5] {
            let r = interp::slerp(q0, q1, t, Path::Short);
            prop_assert!((quat::angle_between(q0, r) - t.abs() * a).abs() < 1e-13);
            // same axis: q0^-1 r == rot(axis, t a)
            let rel = quat::mul(quat::conj(q0), r);
            let want = convert::from_axis_angle(axis, t * a);
            prop_assert!(max_abs_diff(&rel, &want) < 1e-14, "t={}: {:?} vs {:?}", t, rel, want);
        }
    }

    /// Unit output to 2 ulps (f64), extrapolation included.
    #[test]
    fn test_slerp_unit_output(q0 in any_unit_quat(), q1 in any_unit_quat(), t in -3.0f64..4.0) {
        prop_assume!(t != 0.0 && t != 1.0);
        for path in [Path::Short, Path::Oriented] {
            // exactly antipodal ends on the oriented path are documented as meaningless
            // (see test_slerp_oriented_antipodal_is_finite)
            if path == Path::Oriented
                && quat::norm(quat::add(quat::normalize(q0), quat::normalize(q1))) == 0.0
            {
                continue;
            }
            let r = interp::slerp(q0, q1, t, path);
            let e = norm_err_exact(r);
            prop_assert!(e <= 2.0 * f64::EPSILON, "| |r| - 1 | = {:e} ({} ulp)", e, e / f64::EPSILON);
        }
    }

    /// q0 (q0^-1 q1)^t = q1 (q1^-1 q0)^(1-t) = (q0 q1^-1)^(1-t) q1 = (q1 q0^-1)^t q0 = slerp.
    #[test]
    fn test_slerp_power_forms((q0, q1) in short_pair(), t in -1.0f64..2.0) {
        use quat::{inverse, mul, power};
        let s = interp::slerp(q0, q1, t, Path::Short);
        let forms = [
            mul(q0, power(mul(inverse(q0), q1), t)),
            mul(q1, power(mul(inverse(q1), q0), 1.0 - t)),
            mul(power(mul(q0, inverse(q1)), 1.0 - t), q1),
            mul(power(mul(q1, inverse(q0)), t), q0),
        ];
        for (k, f) in forms.iter().enumerate() {
            prop_assert!(max_abs_diff(f, &s) < 1e-14 * (1.0 + t.abs()), "form {}: {:?} vs {:?}", k, f, s);
        }
    }

    /// nlerp follows the great arc of slerp: nlerp(t) == slerp(s) for the s at its angle, and
    /// both agree at the ends and the midpoint.
    #[test]
    fn test_nlerp_same_great_arc(q0 in any_unit_quat(), q1 in any_unit_quat(), t in t_inside()) {
        let end = short_end(q0, q1);
        let omega = quat::arc(q0, end);
        prop_assume!(omega > 1e-6);
        let r = interp::nlerp(q0, q1, t, Path::Short);
        prop_assert!(plane_residual(r, q0, end) < 1e-14);
        let s = quat::arc(q0, r) / omega;
        prop_assert!((-1e-12..=1.0 + 1e-12).contains(&s));
        let sl = interp::slerp(q0, q1, s, Path::Short);
        prop_assert!(max_abs_diff(&r, &sl) < 1e-12, "{:?} vs {:?}", r, sl);
        let m1 = interp::nlerp(q0, q1, 0.5, Path::Short);
        let m2 = interp::slerp(q0, q1, 0.5, Path::Short);
        prop_assert!(max_abs_diff(&m1, &m2) < 1e-15);
    }

    /// lerp is the raw chord: |lerp(t = 1/2)| = cos(Omega/2) < 1.
    #[test]
    fn test_lerp_norm((q0, q1) in short_pair()) {
        let m = interp::lerp(q0, q1, 0.5);
        let omega = quat::arc(q0, q1);
        prop_assert!((quat::norm(m) - (0.5 * omega).cos()).abs() < 1e-15);
    }
}

#[test]
fn test_slerp_endpoints_exact_named() {
    // a non-unit q0 is still returned as given at t = 0
    let q0 = [0.1, 0.2, 0.3, 0.9];
    let q1 = [-0.5, -0.5, -0.5, -0.5];
    assert_eq!(interp::slerp(q0, q1, 0.0, Path::Short), q0);
    assert_eq!(
        interp::slerp(q0, q1, 1.0, Path::Short),
        [0.5, 0.5, 0.5, 0.5]
    );
    assert_eq!(interp::slerp(q0, q1, 1.0, Path::Oriented), q1);
    // -0.0 t is t == 0
    assert_eq!(interp::slerp(q0, q1, -0.0, Path::Short), q0);
}

#[test]
fn test_slerp_named_values() {
    // identity -> 90 degrees about z: the midpoint is 45 degrees about z
    let q1 = convert::from_axis_angle([0.0, 0.0, 1.0], FRAC_PI_2);
    let m = interp::slerp(IDENTITY, q1, 0.5, Path::Short);
    let want = convert::from_axis_angle([0.0, 0.0, 1.0], PI / 4.0);
    assert!(
        max_abs_diff(&m, &want) < 4.0 * f64::EPSILON,
        "{m:?} vs {want:?}"
    );
    // the oriented path from identity to -q1 is the long way: 360 - 90 = 270 degrees about z
    let m = interp::slerp(IDENTITY, quat::neg(q1), 0.5, Path::Oriented);
    let want = convert::from_axis_angle([0.0, 0.0, -1.0], 0.75 * PI);
    assert!(rot_dist(m, want) < 1e-15, "{m:?}");
    assert!((quat::angle_between(IDENTITY, m) - 0.75 * PI).abs() < 1e-15);
}

/// The doc of `interp::slerp` says: "exactly antipodal ends give a meaningless (finite)
/// result". With `Path::Oriented` and `q1 == -q0` the two weights are equal at t = 1/2 (and
/// at t = -1/2, 3/2, ...), `a q0 + b q1` is exactly 0 and `normalize(0)` is NaN.
#[test]
fn test_slerp_oriented_antipodal_is_rejected_by_the_batch_kernel() {
    // the scalar kernel documents its result as meaningless (NaN or arbitrary) here; the batch
    // kernel, which is what callers with data use, must reject it, at every t
    let q0 = quat::normalize([0.1, 0.2, 0.3, 0.9]);
    for base in [IDENTITY, [0.0, -1.0, 0.0, 0.0], q0] {
        for t in [0.1, 0.25, 0.5, 0.75, 1.5, -0.5, 2.0, 0.0, 1.0] {
            let mut out = [[0.0f64; 4]];
            let e = interp::slerp_into(&mut out, &[base], &[quat::neg(base)], &[t], Path::Oriented)
                .unwrap_err();
            assert!(
                matches!(
                    e,
                    CoreError::Degenerate {
                        arg: "q1",
                        index: 0,
                        ..
                    }
                ),
                "{e:?}"
            );
        }
    }
}

#[test]
fn test_slerp_equal_inputs_named() {
    for q in [IDENTITY, [1.0, 0.0, 0.0, 0.0], [0.5, -0.5, 0.5, -0.5]] {
        for t in [-2.0, 0.3, 0.5, 0.999, 7.0] {
            assert_eq!(interp::slerp(q, q, t, Path::Short), q, "t = {t}");
        }
    }
}

#[test]
fn test_slerp_angle_near_zero_named() {
    // 1e-12 rad about x from identity: half way is 5e-13 rad
    let q1 = convert::from_axis_angle([1.0, 0.0, 0.0], 1e-12);
    let m = interp::slerp(IDENTITY, q1, 0.5, Path::Short);
    let ang = 2.0 * m[0].atan2(m[3]);
    assert!((ang - 5e-13).abs() < 1e-12 * 5e-13, "{ang:e}");
    assert_eq!(m[1], 0.0);
    assert_eq!(m[2], 0.0);
}

#[test]
fn test_slerp_pi_named() {
    // identity and the half turn about y: the midpoint is the quarter turn about y
    let q1 = [0.0, 1.0, 0.0, 0.0];
    let m = interp::slerp(IDENTITY, q1, 0.5, Path::Short);
    assert!(max_abs_diff(&m, &[0.0, FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2]) < 1e-16);
    // with -0.0 components the dot is -0.0: still no flip
    let q1 = [-0.0, 1.0, -0.0, -0.0];
    assert_eq!(quat::dot(IDENTITY, q1), 0.0);
    assert_eq!(
        interp::slerp(IDENTITY, q1, 1.0, Path::Short).map(f64::to_bits),
        q1.map(f64::to_bits)
    );
}

#[test]
fn test_lerp_not_unit_at_half() {
    let q1 = convert::from_axis_angle([0.0, 0.0, 1.0], FRAC_PI_2);
    let m = interp::lerp(IDENTITY, q1, 0.5);
    assert!((quat::norm(m) - (PI / 8.0).cos()).abs() < 1e-15);
    assert!(quat::norm(m) < 0.93);
    // but nlerp and slerp are unit there
    assert!((quat::norm(interp::nlerp(IDENTITY, q1, 0.5, Path::Short)) - 1.0).abs() < 1e-15);
    assert!((quat::norm(interp::slerp(IDENTITY, q1, 0.5, Path::Short)) - 1.0).abs() < 1e-15);
    // and lerp is exact at its ends
    assert_eq!(interp::lerp(IDENTITY, q1, 0.0), IDENTITY);
    assert_eq!(interp::lerp(IDENTITY, q1, 1.0), q1);
}

#[test]
fn test_slerp_weights() {
    assert_eq!(interp::slerp_weights(1.0, 0.0), (1.0, 0.0));
    assert_eq!(interp::slerp_weights(1.0, 1.0), (0.0, 1.0));
    assert_eq!(interp::slerp_weights(0.0, 0.25), (0.75, 0.25));
    let (a, b) = interp::slerp_weights(FRAC_PI_2, 0.5);
    assert!((a - FRAC_1_SQRT_2).abs() < 1e-15 && (b - FRAC_1_SQRT_2).abs() < 1e-15);
    // general value against the textbook formula
    let (om, t) = (1.1f64, 0.3f64);
    let (a, b) = interp::slerp_weights(om, t);
    assert!((a - ((1.0 - t) * om).sin() / om.sin()).abs() < 1e-15);
    assert!((b - (t * om).sin() / om.sin()).abs() < 1e-15);
}

#[test]
fn test_path_parse() {
    assert_eq!(Path::parse("short"), Ok(Path::Short));
    assert_eq!(Path::parse("oriented"), Ok(Path::Oriented));
    for bad in ["Short", "long", "", "short "] {
        assert!(
            matches!(
                Path::parse(bad),
                Err(CoreError::InvalidArgument { arg: "path", .. })
            ),
            "{bad:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Quaternion algebra (scalar)
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// exp(log q) == q for any non-zero q; log(exp v) == v for |vec v| < pi.
    #[test]
    fn test_exp_log_round_trip(q in any_unit_quat(), s in -3.0f64..3.0, v in prop::array::uniform4(-1.0f64..1.0)) {
        let q = quat::scale(q, 10f64.powf(s));
        let r = quat::exp(quat::log(q));
        prop_assert!(max_abs_diff(&r, &q) <= 1e-15 * quat::norm(q) * 4.0, "{:?} vs {:?}", r, q);
        let l = quat::log(quat::exp(v));
        prop_assert!(max_abs_diff(&l, &v) < 1e-14, "{:?} vs {:?}", l, v);
        // principal branch: vector part of log within [0, pi]
        let lq = quat::log(q);
        prop_assert!(quat::norm([lq[0], lq[1], lq[2], 0.0]) <= PI);
    }

    /// power(q, 1/2)^2 == q, power(q, 1) == q, power(q, 0) == 1, q^a q^b == q^(a+b).
    #[test]
    fn test_power(q in any_unit_quat(), a in -2.0f64..2.0, b in -2.0f64..2.0) {
        let h = quat::power(q, 0.5);
        prop_assert!(max_abs_diff(&quat::mul(h, h), &q) < 1e-15 * 4.0);
        prop_assert!(max_abs_diff(&quat::power(q, 1.0), &q) < 4e-15);
        prop_assert!(max_abs_diff(&quat::power(q, 0.0), &IDENTITY) == 0.0);
        let ab = quat::mul(quat::power(q, a), quat::power(q, b));
        prop_assert!(max_abs_diff(&ab, &quat::power(q, a + b)) < 1e-14);
    }

    /// angle_between: symmetric, same for -q, invariant under a common rotation, and equal to
    /// the angle of q^-1 p.
    #[test]
    fn test_angle_between(p in any_unit_quat(), q in any_unit_quat(), g in any_unit_quat()) {
        let a = quat::angle_between(p, q);
        prop_assert!((0.0..=PI).contains(&a));
        prop_assert_eq!(a, quat::angle_between(q, p));
        prop_assert_eq!(a, quat::angle_between(p, quat::neg(q)));
        prop_assert!((a - quat::angle_between(quat::mul(g, p), quat::mul(g, q))).abs() < 1e-14);
        let (_, ang) = convert::as_axis_angle(quat::mul(quat::conj(q), p));
        prop_assert!((a - ang).abs() < 1e-14);
        prop_assert_eq!(quat::angle_between(p, p), 0.0);
    }

    /// canonical(q) is +-q with w >= 0, and canonical(q) == canonical(-q) bit for bit.
    #[test]
    fn test_canonical(q in any_unit_quat()) {
        let c = quat::canonical(q);
        prop_assert!(c == q || c == quat::neg(q));
        prop_assert!(c[3] >= 0.0);
        prop_assert_eq!(c.map(f64::to_bits), quat::canonical(quat::neg(q)).map(f64::to_bits));
        if c[3] == 0.0 {
            let first = [c[0], c[1], c[2]].into_iter().find(|v| *v != 0.0).unwrap();
            prop_assert!(first > 0.0);
        }
    }

    /// The rotation of q q* v: rotate agrees with the matrix and composes like mul.
    #[test]
    fn test_rotate_and_mul(p in any_unit_quat(), q in any_unit_quat(), v in unit_vec3()) {
        let m = matrix::as_matrix(q);
        prop_assert!(max_abs_diff(&quat::rotate(q, v), &mat_vec(&m, v)) < 1e-15 * 4.0);
        // (p q) v == p (q v): q is applied first
        let a = quat::rotate(quat::mul(p, q), v);
        let b = quat::rotate(p, quat::rotate(q, v));
        prop_assert!(max_abs_diff(&a, &b) < 1e-14);
        prop_assert!(max_abs_diff(&quat::mul(q, quat::inverse(q)), &IDENTITY) < 1e-15);
    }
}

#[test]
fn test_canonical_tie_rule() {
    let c = quat::canonical;
    assert_eq!(c([0.1, 0.2, 0.3, 0.9]), [0.1, 0.2, 0.3, 0.9]);
    assert_eq!(c([0.1, 0.2, 0.3, -0.9]), [-0.1, -0.2, -0.3, 0.9]);
    // w == 0: the first non-zero of x, y, z made positive
    assert_eq!(c([-0.6, 0.8, 0.0, 0.0]), [0.6, -0.8, 0.0, 0.0]);
    assert_eq!(c([0.6, -0.8, 0.0, 0.0]), [0.6, -0.8, 0.0, 0.0]);
    assert_eq!(c([0.0, -0.6, 0.8, 0.0]), [0.0, 0.6, -0.8, 0.0]);
    assert_eq!(c([0.0, 0.0, -1.0, 0.0]), [0.0, 0.0, 1.0, 0.0]);
    // zeros of either sign count as zero
    assert_eq!(c([-0.0, 0.6, -0.8, -0.0]), [-0.0, 0.6, -0.8, -0.0]);
    assert_eq!(c([-0.0, -0.6, 0.8, -0.0])[1], 0.6);
    assert_eq!(c([-0.0, -0.0, -1.0, -0.0])[2], 1.0);
    assert_eq!(c([-0.0, -0.0, 1.0, -0.0])[2], 1.0);
}

#[test]
fn test_log_negative_real() {
    let l = quat::log([0.0, 0.0, 0.0, -2.0]);
    assert_eq!(l, [PI, 0.0, 0.0, 2f64.ln()]);
    let e = quat::exp(l);
    assert!(max_abs_diff(&e, &[0.0, 0.0, 0.0, -2.0]) < 1e-15);
    assert_eq!(quat::log(IDENTITY), [0.0; 4]);
    assert_eq!(quat::log([0.0, 0.0, 0.0, 3.0])[3], 3f64.ln());
}

#[test]
fn test_norm_no_overflow_underflow() {
    assert_eq!(quat::norm([3e300, 4e300, 0.0, 0.0]), 5e300);
    assert!((quat::norm([3e-300, 4e-300, 0.0, 0.0]) - 5e-300).abs() < 1e-314);
    assert_eq!(quat::norm([0.0; 4]), 0.0);
    let n = quat::normalize([1e-200, 0.0, 0.0, 1e-200]);
    assert!(max_abs_diff(&n, &[FRAC_1_SQRT_2, 0.0, 0.0, FRAC_1_SQRT_2]) < 1e-16);
}

#[test]
fn test_angle_between_extremes() {
    assert_eq!(quat::angle_between(IDENTITY, IDENTITY), 0.0);
    assert_eq!(quat::angle_between(IDENTITY, [1.0, 0.0, 0.0, 0.0]), PI);
    // 1e-10 rad: no loss of digits (2 acos |p.q| would give 0 or ~2e-8)
    let q = convert::from_axis_angle([0.0, 1.0, 0.0], 1e-10);
    assert!((quat::angle_between(IDENTITY, q) - 1e-10).abs() < 1e-24);
    // pi - 1e-9
    let q = convert::from_axis_angle([0.0, 1.0, 0.0], PI - 1e-9);
    assert!((quat::angle_between(IDENTITY, q) - (PI - 1e-9)).abs() < 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Euler angles (scalar)
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// q -> angles -> q reproduces the rotation for all 24 sequences; angles in range; the
    /// third angle is 0 at exact gimbal lock.
    #[test]
    fn test_euler_round_trip(q in any_unit_quat(), k in 0usize..12, lower in any::<bool>()) {
        let seq = EulerSeq::parse(&seq_name(k, lower)).unwrap();
        let a = euler::as_euler(seq, q);
        let r = euler::from_euler(seq, a);
        prop_assert!(rot_dist(r, q) < 1e-14, "{}: {:?} -> {:?}: {:e}", seq_name(k, lower), q, a, rot_dist(r, q));
        prop_assert!((-PI..=PI).contains(&a[0]) && (-PI..=PI).contains(&a[2]), "{:?}", a);
        let lock = if is_proper(seq) {
            prop_assert!((0.0..=PI).contains(&a[1]), "{:?}", a);
            a[1] == 0.0 || a[1] == PI
        } else {
            prop_assert!((-FRAC_PI_2..=FRAC_PI_2).contains(&a[1]), "{:?}", a);
            a[1].abs() == FRAC_PI_2
        };
        if lock {
            prop_assert_eq!(a[2], 0.0);
        }
    }

    /// angles -> q -> angles returns the angles (middle angle away from gimbal lock).
    #[test]
    fn test_euler_angles_round_trip(
        k in 0usize..12,
        lower in any::<bool>(),
        a0 in -PI..PI,
        a2 in -PI..PI,
        m in 0.01f64..0.99,
    ) {
        let seq = EulerSeq::parse(&seq_name(k, lower)).unwrap();
        let a1 = if is_proper(seq) { m * PI } else { (m - 0.5) * PI };
        let a = [a0, a1, a2];
        let b = euler::as_euler(seq, euler::from_euler(seq, a));
        for i in 0..3 {
            prop_assert!(ang_diff(a[i], b[i]) < 1e-11, "{}: {:?} vs {:?}", seq_name(k, lower), a, b);
        }
    }

    /// Intrinsic "ABC" with (a, b, c) is extrinsic "cba" with (c, b, a).
    #[test]
    fn test_euler_intrinsic_is_reversed_extrinsic(k in 0usize..12, a in prop::array::uniform3(-PI..PI)) {
        let intr = EulerSeq::parse(SEQS[k]).unwrap();
        let rev: String = SEQS[k].chars().rev().collect::<String>().to_ascii_lowercase();
        let extr = EulerSeq::parse(&rev).unwrap();
        let p = euler::from_euler(intr, a);
        let q = euler::from_euler(extr, [a[2], a[1], a[0]]);
        prop_assert!(max_abs_diff(&p, &q) < 1e-15);
    }
}

#[test]
fn test_euler_parse_all_sequences() {
    for s in SEQS {
        let up = EulerSeq::parse(s).unwrap();
        assert!(up.intrinsic, "{s}");
        let lo = EulerSeq::parse(&s.to_ascii_lowercase()).unwrap();
        assert!(!lo.intrinsic, "{s}");
        assert_eq!(up.axes, lo.axes);
        let want: Vec<usize> = s.chars().map(|c| (c as u8 - b'X') as usize).collect();
        assert_eq!(up.axes.to_vec(), want, "{s}");
    }
}

#[test]
fn test_euler_parse_invalid() {
    for bad in [
        "XXY", "XYY", "xxy", "xyZ", "Xyz", "ab", "XYZW", "", "X", "XY", "XYW", "xyw", "ZZZ", "XÝZ",
    ] {
        match EulerSeq::parse(bad) {
            Err(CoreError::InvalidArgument { arg: "seq", .. }) => {}
            other => panic!("{bad:?} gave {other:?}"),
        }
    }
}

#[test]
fn test_euler_meaning() {
    // a single elementary angle is the rotation about that axis
    for (k, axis) in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        .into_iter()
        .enumerate()
    {
        let s = ["XYZ", "YZX", "ZXY"][k];
        let q = euler::from_euler(EulerSeq::parse(s).unwrap(), [0.7, 0.0, 0.0]);
        assert!(max_abs_diff(&q, &convert::from_axis_angle(axis, 0.7)) < 1e-16);
    }
    // extrinsic xyz with z = 90 deg turns x into y (active rotation)
    let q = euler::from_euler(EulerSeq::parse("xyz").unwrap(), [0.0, 0.0, FRAC_PI_2]);
    assert!(max_abs_diff(&quat::rotate(q, [1.0, 0.0, 0.0]), &[0.0, 1.0, 0.0]) < 1e-15);
    // intrinsic XYZ: R = Rx(a) Ry(b) Rz(c)
    let (a, b, c) = (0.3, -0.4, 1.2);
    let q = euler::from_euler(EulerSeq::parse("XYZ").unwrap(), [a, b, c]);
    let want = quat::mul(
        quat::mul(
            convert::from_axis_angle([1.0, 0.0, 0.0], a),
            convert::from_axis_angle([0.0, 1.0, 0.0], b),
        ),
        convert::from_axis_angle([0.0, 0.0, 1.0], c),
    );
    assert!(max_abs_diff(&q, &want) < 1e-16);
}

#[test]
fn test_euler_gimbal_lock_exact() {
    // proper sequence, middle angle exactly 0: only the sum of the outer angles is defined
    let zxz = EulerSeq::parse("ZXZ").unwrap();
    let q = euler::from_euler(zxz, [0.3, 0.0, 0.4]);
    let a = euler::as_euler(zxz, q);
    assert_eq!(a[1], 0.0);
    assert_eq!(a[2], 0.0);
    assert!((a[0] - 0.7).abs() < 1e-15, "{a:?}");
    // Tait-Bryan, middle angle exactly +-pi/2: Ry(+-90 deg) built from exact components
    for s in ["xyz", "XYZ", "zyx", "ZYX"] {
        let seq = EulerSeq::parse(s).unwrap();
        for sign in [1.0, -1.0] {
            let q = [0.0, sign * FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2];
            let a = euler::as_euler(seq, q);
            assert_eq!(a[1], sign * FRAC_PI_2, "{s} {a:?}");
            assert_eq!(a[2], 0.0, "{s} {a:?}");
            assert!(rot_dist(euler::from_euler(seq, a), q) < 1e-15, "{s} {a:?}");
        }
    }
    // proper, middle angle exactly pi: Rz(0.5) followed by the half turn about x
    let q = quat::mul(
        convert::from_axis_angle([0.0, 0.0, 1.0], 0.5),
        [1.0, 0.0, 0.0, 0.0],
    );
    for s in ["ZXZ", "zxz"] {
        let seq = EulerSeq::parse(s).unwrap();
        let a = euler::as_euler(seq, q);
        assert_eq!(a[1], PI, "{s} {a:?}");
        assert_eq!(a[2], 0.0, "{s} {a:?}");
        assert!(rot_dist(euler::from_euler(seq, a), q) < 1e-15, "{s} {a:?}");
    }
}

#[test]
fn test_euler_near_gimbal_lock() {
    // close to lock the general formula is kept and the rotation is reproduced
    for s in SEQS {
        for lower in [false, true] {
            let name = if lower {
                s.to_ascii_lowercase()
            } else {
                s.to_string()
            };
            let seq = EulerSeq::parse(&name).unwrap();
            let mids: [f64; 2] = if is_proper(seq) {
                [1e-9, PI - 1e-9]
            } else {
                [FRAC_PI_2 - 1e-9, -FRAC_PI_2 + 1e-9]
            };
            for m in mids {
                let q = euler::from_euler(seq, [0.4, m, -1.1]);
                let a = euler::as_euler(seq, q);
                assert!(
                    rot_dist(euler::from_euler(seq, a), q) < 1e-14,
                    "{name} {a:?}"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Matrices (scalar)
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// from_matrix(as_matrix(q)) == +-q with w >= 0.
    #[test]
    fn test_matrix_round_trip(q in any_unit_quat()) {
        let m = matrix::as_matrix(q);
        let r = matrix::from_matrix(&m).unwrap();
        prop_assert!(rot_dist(r, q) < 1e-14, "{:?} vs {:?}", r, q);
        prop_assert!(r[3] >= 0.0);
        prop_assert!((quat::norm(r) - 1.0).abs() < 4.0 * f64::EPSILON);
        // an orthogonal matrix with det 1
        let mmt = mat_mul(&m, &[m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]]);
        prop_assert!(max_abs_diff(&mmt, &diag(1.0, 1.0, 1.0)) < 1e-14);
    }

    /// The nearest rotation of R S (S symmetric positive semi-definite of rank >= 2, any
    /// scale) is R.
    #[test]
    fn test_from_matrix_polar(
        q in any_unit_quat(),
        g in any_unit_quat(),
        s in prop::array::uniform3(0.2f64..5.0),
        log_scale in -50.0f64..50.0,
        rank2 in any::<bool>(),
    ) {
        let r = matrix::as_matrix(q);
        // S = G diag(s) G^T
        let gm = matrix::as_matrix(g);
        let gt = [gm[0], gm[3], gm[6], gm[1], gm[4], gm[7], gm[2], gm[5], gm[8]];
        let d = diag(s[0], s[1], if rank2 { 0.0 } else { s[2] });
        let sm = mat_mul(&mat_mul(&gm, &d), &gt);
        let k = 10f64.powf(log_scale);
        let m = mat_mul(&r, &sm).map(|v| v * k);
        let p = matrix::from_matrix(&m).unwrap();
        prop_assert!(rot_dist(p, q) < 1e-12, "{:e}", rot_dist(p, q));
    }

    /// Reflections are refused, rank-1 matrices have no unique answer.
    #[test]
    fn test_from_matrix_problems(q in any_unit_quat(), u in unit_vec3(), s in 0.1f64..10.0) {
        let r = matrix::as_matrix(q);
        prop_assert_eq!(matrix::from_matrix(&r.map(|v| -v)), Err(MatrixProblem::Reflection));
        let refl = mat_mul(&r, &diag(s, 1.0, -1.0));
        prop_assert_eq!(matrix::from_matrix(&refl), Err(MatrixProblem::Reflection));
        // rank 1: u v^T with v = R e_x
        let v = [r[0], r[3], r[6]];
        let m1: Mat3 = std::array::from_fn(|k| s * u[k / 3] * v[k % 3]);
        prop_assert_eq!(matrix::from_matrix(&m1), Err(MatrixProblem::NotUnique));
    }
}

#[test]
fn test_from_matrix_named() {
    assert_eq!(matrix::from_matrix(&diag(1.0, 1.0, 1.0)), Ok(IDENTITY));
    // scaled rotation
    let q = convert::from_axis_angle([1.0, 2.0, 3.0], 2.0);
    let m = matrix::as_matrix(q).map(|v| 3.5 * v);
    assert!(rot_dist(matrix::from_matrix(&m).unwrap(), q) < 1e-15);
    // half turn about z
    let p = matrix::from_matrix(&diag(-1.0, -1.0, 1.0)).unwrap();
    assert!(max_abs_diff(&p, &[0.0, 0.0, 1.0, 0.0]) < 1e-16, "{p:?}");
    // rank 2: the projection onto the xy plane is nearest to the identity
    let p = matrix::from_matrix(&diag(1.0, 1.0, 0.0)).unwrap();
    assert!(rot_dist(p, IDENTITY) < 1e-15, "{p:?}");
    // reflections
    assert_eq!(
        matrix::from_matrix(&diag(1.0, 1.0, -1.0)),
        Err(MatrixProblem::Reflection)
    );
    assert_eq!(
        matrix::from_matrix(&diag(-1.0, -1.0, -1.0)),
        Err(MatrixProblem::Reflection)
    );
    // rank 1 and 0
    assert_eq!(
        matrix::from_matrix(&diag(0.0, 0.0, 1.0)),
        Err(MatrixProblem::NotUnique)
    );
    assert_eq!(
        matrix::from_matrix(&[0.0; 9]),
        Err(MatrixProblem::NotUnique)
    );
}

#[test]
fn test_as_matrix_named() {
    // 90 degrees about z maps x to y: first column (0, 1, 0)
    let m = matrix::as_matrix(convert::from_axis_angle([0.0, 0.0, 1.0], FRAC_PI_2));
    let want = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    assert!(max_abs_diff(&m, &want) < 1e-15, "{m:?}");
    assert_eq!(matrix::as_matrix(IDENTITY), diag(1.0, 1.0, 1.0));
    // q and -q give the same matrix
    let q = [0.1, -0.7, 0.5, 0.3];
    assert_eq!(matrix::as_matrix(q), matrix::as_matrix(quat::neg(q)));
}

// ---------------------------------------------------------------------------------------------
// Conversions (scalar)
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn test_axis_angle_rotvec_round_trip(q in any_unit_quat()) {
        let (axis, angle) = convert::as_axis_angle(q);
        prop_assert!((0.0..=PI).contains(&angle));
        prop_assert!((quat::norm([axis[0], axis[1], axis[2], 0.0]) - 1.0).abs() < 1e-15);
        prop_assert!(rot_dist(convert::from_axis_angle(axis, angle), q) < 1e-14);
        let v = convert::as_rotvec(q);
        prop_assert!((quat::norm([v[0], v[1], v[2], 0.0]) - angle).abs() < 1e-14);
        prop_assert!(rot_dist(convert::from_rotvec(v), q) < 1e-14);
    }
}

#[test]
fn test_axis_angle_named() {
    assert_eq!(convert::as_axis_angle(IDENTITY), ([1.0, 0.0, 0.0], 0.0));
    assert_eq!(convert::as_rotvec(IDENTITY), [0.0, 0.0, 0.0]);
    // half turn: canonical axis sign
    let (axis, angle) = convert::as_axis_angle([0.0, -1.0, 0.0, 0.0]);
    assert_eq!(angle, PI);
    assert_eq!(axis[1], 1.0);
    // tiny rotation vector
    let q = convert::from_rotvec([1e-20, 0.0, 0.0]);
    assert_eq!(q, [5e-21, 0.0, 0.0, 1.0]);
    assert_eq!(convert::as_rotvec(q), [1e-20, 0.0, 0.0]);
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

#[test]
fn test_error_display() {
    let e = CoreError::NonFinite {
        arg: "q0",
        index: 3,
    };
    assert_eq!(e.to_string(), "q0[3] contains NaN or infinity");
    assert_eq!(e.index(), Some(3));
    let e = CoreError::Length {
        arg: "t",
        expected: "5 or 1".into(),
        got: 2,
    };
    assert_eq!(e.to_string(), "t has 2 items, expected 5 or 1");
    assert_eq!(e.index(), None);
    assert_eq!(e.arg(), "t");
}

// ---------------------------------------------------------------------------------------------
// Batch kernels, one body for f32 and f64 storage
// ---------------------------------------------------------------------------------------------

macro_rules! impl_batch_tests {
    ($t:ty, $tol:expr, $rot_tol:expr, $ang_tol:expr, $glm_tol:expr) => {
        use super::*;

        type T = $t;
        /// Component tolerance of stored results.
        const TOL: f64 = $tol;
        /// Rotation-angle tolerance after a few storage round trips.
        const ROT_TOL: f64 = $rot_tol;
        /// Euler-angle tolerance (radians) away from gimbal lock.
        const ANG_TOL: f64 = $ang_tol;
        /// GLM (storage-precision arithmetic, acos) against the f64 kernels.
        const GLM_TOL: f64 = $glm_tol;

        fn q(v: Quat) -> [T; 4] {
            st4::<T>(v)
        }

        fn tt(v: &[f64]) -> Vec<T> {
            st::<T>(v)
        }

        fn zeros4(n: usize) -> Vec<[T; 4]> {
            vec![[T::from_f64(0.0); 4]; n]
        }

        fn unit_t() -> impl Strategy<Value = [T; 4]> {
            any_unit_quat().prop_map(q)
        }

        // ---- slerp_into / nlerp_into / lerp_into

        proptest! {
            #![proptest_config(config())]

            #[test]
            fn test_slerp_into_endpoints_exact(q0 in unit_t(), q1 in unit_t()) {
                let antipodal = quat::norm(quat::add(quat::normalize(ld4(&q0)), quat::normalize(ld4(&q1)))) == 0.0;
                for path in [Path::Short, Path::Oriented] {
                    if path == Path::Oriented && antipodal {
                        continue;
                    }
                    let mut out = zeros4(2);
                    interp::slerp_into(&mut out, &[q0], &[q1], &tt(&[0.0, 1.0]), path).unwrap();
                    prop_assert_eq!(bits4(&out[0]), bits4(&q0));
                    let end = if path == Path::Short && quat::dot(ld4(&q0), ld4(&q1)) < 0.0 {
                        q(quat::neg(ld4(&q1)))
                    } else {
                        q1
                    };
                    prop_assert_eq!(bits4(&out[1]), bits4(&end));
                }
            }

            /// out[i] = slerp(q0[i], q1[i], t[i]) with length-1 broadcasting, bit for bit the
            /// stored f64 result.
            #[test]
            fn test_slerp_into_matches_scalar(
                q0 in unit_t(),
                q1 in prop::collection::vec(unit_t(), 3),
                t in prop::collection::vec(-1.0f64..2.0, 3),
            ) {
                let t = tt(&t);
                let antipodal = q1.iter().any(|b| {
                    quat::norm(quat::add(quat::normalize(ld4(&q0)), quat::normalize(ld4(b)))) == 0.0
                });
                for path in [Path::Short, Path::Oriented] {
                    if path == Path::Oriented && antipodal {
                        continue;
                    }
                    let mut out = zeros4(3);
                    interp::slerp_into(&mut out, &[q0], &q1, &t, path).unwrap();
                    let mut out2 = zeros4(3);
                    interp::nlerp_into(&mut out2, &q1, &[q0], &t, path).unwrap();
                    for i in 0..3 {
                        let want = q(interp::slerp(ld4(&q0), ld4(&q1[i]), t[i].to_f64(), path));
                        prop_assert_eq!(bits4(&out[i]), bits4(&want));
                        let want = q(interp::nlerp(ld4(&q1[i]), ld4(&q0), t[i].to_f64(), path));
                        prop_assert_eq!(bits4(&out2[i]), bits4(&want));
                    }
                }
            }

            /// Batch output is unit (to storage rounding) and on the slerp arc.
            #[test]
            fn test_slerp_into_unit_and_geodesic(q0 in unit_t(), q1 in unit_t(), t in -1.0f64..2.0) {
                let mut out = zeros4(1);
                interp::slerp_into(&mut out, &[q0], &[q1], &tt(&[t]), Path::Short).unwrap();
                let r = ld4(&out[0]);
                prop_assert!((quat::norm(r) - 1.0).abs() < TOL);
                let end = short_end(ld4(&q0), ld4(&q1));
                prop_assert!(plane_residual(r, ld4(&q0), end) < TOL);
            }

            /// nlerp_into lies on the great arc of slerp_into, in the same order.
            #[test]
            fn test_nlerp_into_same_arc(q0 in unit_t(), q1 in unit_t(), t in 0.0f64..=1.0) {
                let mut a = zeros4(1);
                let mut b = zeros4(1);
                let tv = tt(&[t]);
                interp::nlerp_into(&mut a, &[q0], &[q1], &tv, Path::Short).unwrap();
                interp::slerp_into(&mut b, &[q0], &[q1], &tv, Path::Short).unwrap();
                let (r, s) = (ld4(&a[0]), ld4(&b[0]));
                let (p0, end) = (ld4(&q0), short_end(ld4(&q0), ld4(&q1)));
                prop_assert!(plane_residual(r, p0, end) < TOL);
                prop_assert!(quat::dot(r, p0) >= -TOL && quat::dot(r, end) >= -TOL);
                // nlerp runs ahead of slerp in the first half and behind in the second
                let (ar, as_) = (quat::arc(p0, r), quat::arc(p0, s));
                if t < 0.5 {
                    prop_assert!(ar <= as_ + TOL);
                } else {
                    prop_assert!(ar >= as_ - TOL);
                }
            }

            /// GLM `mix` equals slerp with the oriented path, away from tiny and near-antipodal
            /// angles; GLM `slerp` equals the short path.
            #[test]
            fn test_glm_mix_matches_oriented_slerp(x in unit_t(), y in unit_t(), a in 0.0f64..=1.0) {
                let c = quat::dot(ld4(&x), ld4(&y));
                prop_assume!(c.abs() < 0.95);
                let av = tt(&[a]);
                let mut g = zeros4(1);
                let mut s = zeros4(1);
                glm::glm_into(&mut g, &[x], &[y], &av, GlmOp::Mix).unwrap();
                interp::slerp_into(&mut s, &[x], &[y], &av, Path::Oriented).unwrap();
                let d = max_abs_diff(&ld4(&g[0]), &ld4(&s[0]));
                prop_assert!(d < GLM_TOL, "mix: {:e}", d);
                glm::glm_into(&mut g, &[x], &[y], &av, GlmOp::Slerp).unwrap();
                interp::slerp_into(&mut s, &[x], &[y], &av, Path::Short).unwrap();
                let d = max_abs_diff(&ld4(&g[0]), &ld4(&s[0]));
                prop_assert!(d < GLM_TOL, "slerp: {:e}", d);
                glm::glm_into(&mut g, &[x], &[y], &av, GlmOp::Lerp).unwrap();
                interp::lerp_into(&mut s, &[x], &[y], &av).unwrap();
                let d = max_abs_diff(&ld4(&g[0]), &ld4(&s[0]));
                prop_assert!(d < GLM_TOL, "lerp: {:e}", d);
            }
        }

        proptest! {
            #![proptest_config(config())]

            /// Any combination of lengths gives Ok exactly when every input has `out.len()`
            /// items or one, and never panics.
            #[test]
            fn test_slerp_into_lengths(n in 0usize..4, l0 in 0usize..4, l1 in 0usize..4, lt in 0usize..4) {
                let g = q(IDENTITY);
                let mut out = zeros4(n);
                let ok = [l0, l1, lt].iter().all(|&l| l == n || l == 1);
                let t = tt(&vec![0.5; lt]);
                let r = interp::slerp_into(&mut out, &vec![g; l0], &vec![g; l1], &t, Path::Oriented);
                prop_assert_eq!(r.is_ok(), ok, "{:?}", r);
                let r = interp::lerp_into(&mut out, &vec![g; l0], &vec![g; l1], &t);
                prop_assert_eq!(r.is_ok(), ok, "{:?}", r);
            }

            /// The same for slerp_nd_into, with lengths counted in scalars.
            #[test]
            fn test_slerp_nd_into_lengths(
                dim in 0usize..5,
                n in 0usize..4,
                items in prop::array::uniform2(0usize..4),
                extra in prop::array::uniform3(0usize..2),
                lt in 0usize..4,
            ) {
                let e = |k: usize, x: usize| -> Vec<T> {
                    let mut v: Vec<f64> = (0..k * dim).map(|i| if i % dim.max(1) == 0 { 1.0 } else { 0.0 }).collect();
                    v.extend(std::iter::repeat_n(0.0, x));
                    tt(&v)
                };
                let mut out = e(n, extra[0]);
                let (p0, p1) = (e(items[0], extra[1]), e(items[1], extra[2]));
                let t = tt(&vec![0.5; lt]);
                let ok = dim >= 2
                    && extra == [0, 0, 0]
                    && [items[0], items[1], lt].iter().all(|&m| m == n || m == 1);
                let r = interp::slerp_nd_into(&mut out, &p0, &p1, &t, dim);
                prop_assert_eq!(r.is_ok(), ok, "{:?}", r);
            }
        }

        #[test]
        fn test_conjugate_inverse_dot_into() {
            let a = quat::normalize([0.3, -0.1, 0.5, 0.7]);
            let b = quat::normalize([-0.2, 0.4, 0.1, -0.6]);
            let (qa, qb) = (q(a), q(b));
            let mut c = zeros4(2);
            ops::conjugate_into(&mut c, &[qa, qb]).unwrap();
            let mut i = zeros4(2);
            ops::inverse_into(&mut i, &[qa, qb]).unwrap();
            for k in 0..2 {
                // for unit quaternions the inverse is the conjugate
                assert!(max_abs_diff(&ld4(&c[k]), &ld4(&i[k])) < TOL);
            }
            assert_eq!(ld4(&c[0]), quat::conj(ld4(&qa)));
            let mut d = vec![T::from_f64(0.0); 2];
            ops::dot_into(&mut d, &[qa], &[qa, qb]).unwrap();
            assert!((d[0].to_f64() - 1.0).abs() < TOL);
            assert!((d[1].to_f64() - quat::dot(a, b)).abs() < TOL);
            let mut n = zeros4(1);
            ops::normalize_into(&mut n, &[q([0.0, 3.0, 0.0, 4.0])]).unwrap();
            assert!(max_abs_diff(&ld4(&n[0]), &[0.0, 0.6, 0.0, 0.8]) < TOL);
        }

        #[test]
        fn test_slerp_into_not_unit_index() {
            let good = q(IDENTITY);
            let bad = q([1.0, 0.1, 0.0, 0.0]);
            let mut out = zeros4(4);
            let e = interp::slerp_into(&mut out, &[good, good, bad, good], &[good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            match e {
                CoreError::NotUnit { arg: "q0", index: 2, norm, tol, of: "quaternion" } => {
                    assert!((norm - 1.01f64.sqrt()).abs() < 1e-6, "{norm}");
                    assert_eq!(tol, T::UNIT_TOL);
                }
                other => panic!("{other:?}"),
            }
            let e = interp::slerp_into(&mut out, &[good], &[good, bad, bad, good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q1", index: 1, .. }), "{e:?}");
            // the tolerance is the storage type's: just inside passes, just outside fails
            let inside = [T::from_f64(1.0 + 0.5 * T::UNIT_TOL), T::from_f64(0.0), T::from_f64(0.0), T::from_f64(0.0)];
            let outside = [T::from_f64(1.0 + 1.5 * T::UNIT_TOL), T::from_f64(0.0), T::from_f64(0.0), T::from_f64(0.0)];
            assert!(interp::slerp_into(&mut out, &[inside], &[good], &tt(&[0.5]), Path::Short).is_ok());
            let e = interp::slerp_into(&mut out, &[outside], &[good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q0", index: 0, .. }), "{e:?}");
            // lerp_into validates too
            let e = interp::lerp_into(&mut out, &[good], &[good, good, good, bad], &tt(&[0.5])).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q1", index: 3, .. }), "{e:?}");
        }

        #[test]
        fn test_slerp_into_non_finite_index() {
            let good = q(IDENTITY);
            let nan = T::from_f64(f64::NAN);
            let inf = T::from_f64(f64::INFINITY);
            let z = T::from_f64(0.0);
            let mut out = zeros4(4);
            let e = interp::slerp_into(&mut out, &[good], &[good, good, good, [z, nan, z, z]], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "q1", index: 3 });
            let e = interp::slerp_into(&mut out, &[[z, z, z, -inf]], &[good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "q0", index: 0 });
            let e = interp::slerp_into(&mut out, &[good], &[good], &tt(&[0.0, f64::INFINITY, 0.5, f64::NAN]), Path::Oriented)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 1 });
            let e = interp::nlerp_into(&mut out, &[good], &[good], &tt(&[0.0, 0.1, 0.5, f64::NAN]), Path::Short)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 3 });
            assert!(e.to_string().starts_with("t[3] "), "{e}");
        }

        #[test]
        fn test_slerp_into_length_mismatch() {
            let g = q(IDENTITY);
            let mut out = zeros4(3);
            let e = interp::slerp_into(&mut out, &[g, g], &[g], &tt(&[0.5]), Path::Short).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "q0", expected: "3 or 1".into(), got: 2 });
            let e = interp::slerp_into(&mut out, &[g], &[g; 4], &tt(&[0.5]), Path::Short).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "q1", expected: "3 or 1".into(), got: 4 });
            let e = interp::nlerp_into(&mut out, &[g], &[g], &tt(&[0.5, 0.5]), Path::Short).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "t", expected: "3 or 1".into(), got: 2 });
            let e = interp::lerp_into(&mut out, &[g], &[g], &tt(&[])).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "t", expected: "3 or 1".into(), got: 0 });
            // an empty batch with broadcast inputs is fine
            assert!(interp::slerp_into(&mut zeros4(0), &[g], &[g], &tt(&[0.5]), Path::Short).is_ok());
        }

        #[test]
        fn test_slerp_into_oriented_antipodal() {
            let a = q([0.1, 0.2, 0.3, 0.9]);
            let a = q(quat::normalize(ld4(&a)));
            let b = q(convert::from_axis_angle([0.0, 1.0, 0.0], 1.0));
            let na = q(quat::neg(ld4(&a)));
            let mut out = zeros4(3);
            for t in [0.5, 0.0, 1.0] {
                let e = interp::slerp_into(&mut out, &[b, a, a], &[b, na, a], &tt(&[t]), Path::Oriented)
                    .unwrap_err();
                match &e {
                    CoreError::Degenerate { arg: "q1", index: 1, .. } => {}
                    other => panic!("t = {t}: {other:?}"),
                }
                let e = interp::nlerp_into(&mut out, &[b, a, a], &[b, na, a], &tt(&[t]), Path::Oriented)
                    .unwrap_err();
                assert!(matches!(e, CoreError::Degenerate { arg: "q1", index: 1, .. }), "{e:?}");
            }
            // the short path has no such problem: -a is a, and the result is a for every t
            interp::slerp_into(&mut out, &[b, a, a], &[b, na, a], &tt(&[0.3]), Path::Short).unwrap();
            assert!(max_abs_diff(&ld4(&out[1]), &ld4(&a)) <= TOL);
        }

        #[test]
        fn test_lerp_into_not_unit_at_half() {
            let q0 = q(IDENTITY);
            let q1 = q(convert::from_axis_angle([0.0, 0.0, 1.0], FRAC_PI_2));
            let mut out = zeros4(3);
            interp::lerp_into(&mut out, &[q0], &[q1], &tt(&[0.0, 0.5, 1.0])).unwrap();
            assert_eq!(bits4(&out[0]), bits4(&q0));
            assert_eq!(bits4(&out[2]), bits4(&q1));
            let n = quat::norm(ld4(&out[1]));
            assert!((n - (PI / 8.0).cos()).abs() < TOL, "{n}");
            assert!(n < 0.93);
        }

        // ---- slerp_nd_into

        proptest! {
            #![proptest_config(config())]

            /// Orthogonal ends: p0 cos(t pi/2) + p1 sin(t pi/2), in R^3 and R^5.
            #[test]
            fn test_slerp_nd_orthogonal(
                (a3, b3) in orthonormal_pair(3),
                (a5, b5) in orthonormal_pair(5),
                t in prop::collection::vec(-1.0f64..2.0, 4),
            ) {
                for (dim, a, b) in [(3usize, &a3, &b3), (5, &a5, &b5)] {
                    let (p0, p1) = (tt(a), tt(b));
                    let tv = tt(&t);
                    let mut out = vec![T::from_f64(0.0); dim * t.len()];
                    interp::slerp_nd_into(&mut out, &p0, &p1, &tv, dim).unwrap();
                    for (i, tv) in tv.iter().enumerate() {
                        let th = tv.to_f64() * FRAC_PI_2;
                        let want: Vec<f64> = a.iter().zip(b.iter()).map(|(x, y)| x * th.cos() + y * th.sin()).collect();
                        let got = ld(&out[i * dim..(i + 1) * dim]);
                        prop_assert!(max_abs_diff(&got, &want) < TOL, "dim {} t {:?}: {:?} vs {:?}", dim, tv, got, want);
                    }
                }
            }

            /// In R^4, slerp_nd is quaternion slerp with the oriented path (no sign flip).
            #[test]
            fn test_slerp_nd_is_oriented_quat_slerp(q0 in unit_t(), q1 in unit_t(), t in -1.0f64..2.0) {
                prop_assume!(quat::dot(ld4(&q0), ld4(&q1)) > -0.99);
                let tv = tt(&[t]);
                let mut a = vec![T::from_f64(0.0); 4];
                interp::slerp_nd_into(&mut a, &q0, &q1, &tv, 4).unwrap();
                let mut b = zeros4(1);
                interp::slerp_into(&mut b, &[q0], &[q1], &tv, Path::Oriented).unwrap();
                prop_assert!(max_abs_diff(&ld(&a), &ld4(&b[0])) < TOL);
            }

            /// Exact ends; broadcasting of one p0 against several p1.
            #[test]
            fn test_slerp_nd_endpoints_exact(a in unit_vec(5), b in unit_vec(5), c in unit_vec(5)) {
                let p0 = tt(&a);
                let p1: Vec<T> = tt(&[b.clone(), c.clone()].concat());
                let mut out = vec![T::from_f64(0.0); 10];
                interp::slerp_nd_into(&mut out, &p0, &p1, &tt(&[0.0, 1.0]), 5).unwrap();
                prop_assert_eq!(&out[..5], &p0[..]);
                prop_assert_eq!(&out[5..], &p1[5..]);
            }
        }

        #[test]
        fn test_slerp_nd_antipodal_error() {
            let p0 = tt(&[1.0, 0.0, 0.0, 0.0, 0.6, 0.8]);
            let p1 = tt(&[0.0, 1.0, 0.0, 0.0, -0.6, -0.8]);
            let mut out = vec![T::from_f64(0.0); 6];
            let e = interp::slerp_nd_into(&mut out, &p0, &p1, &tt(&[0.5]), 3).unwrap_err();
            match e {
                CoreError::Degenerate { arg: "p1", index: 1, .. } => {}
                other => panic!("{other:?}"),
            }
        }

        #[test]
        fn test_slerp_nd_errors() {
            let v = tt(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
            let mut out = vec![T::from_f64(0.0); 6];
            let e = interp::slerp_nd_into(&mut out, &v, &v, &tt(&[0.5]), 1).unwrap_err();
            assert!(matches!(e, CoreError::InvalidArgument { arg: "p0", .. }), "{e:?}");
            let e = interp::slerp_nd_into(&mut out[..5], &v, &v, &tt(&[0.5]), 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "out", .. }), "{e:?}");
            let e = interp::slerp_nd_into(&mut out, &v[..4], &v, &tt(&[0.5]), 2).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "p0", expected: "3 or 1".into(), got: 2 });
            let e = interp::slerp_nd_into(&mut out, &v, &v, &tt(&[0.5, 0.5, 0.5]), 3).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "t", expected: "2 or 1".into(), got: 3 });
            let bad = tt(&[1.0, 0.0, 0.0, 0.0, 1.1, 0.0]);
            let e = interp::slerp_nd_into(&mut out, &v, &bad, &tt(&[0.5]), 3).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "p1", index: 1, of: "vector", .. }), "{e:?}");
            let nan = tt(&[1.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]);
            let e = interp::slerp_nd_into(&mut out, &nan, &v, &tt(&[0.5]), 3).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "p0", index: 1 });
            let e = interp::slerp_nd_into(&mut out, &v, &v, &tt(&[0.5, f64::NAN]), 3).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 1 });
        }

        // ---- Euler

        proptest! {
            #![proptest_config(config())]

            /// q -> angles -> q for all 24 sequences, radians and degrees.
            #[test]
            fn test_euler_into_round_trip(
                qs in prop::collection::vec(unit_t(), 4),
                k in 0usize..12,
                lower in any::<bool>(),
                degrees in any::<bool>(),
            ) {
                let seq = EulerSeq::parse(&seq_name(k, lower)).unwrap();
                let mut ang = vec![[T::from_f64(0.0); 3]; 4];
                euler::as_euler_into(&mut ang, &qs, seq, degrees).unwrap();
                let mut back = zeros4(4);
                euler::from_euler_into(&mut back, &ang, seq, degrees).unwrap();
                for i in 0..4 {
                    let d = rot_dist(ld4(&back[i]), ld4(&qs[i]));
                    prop_assert!(d < ROT_TOL, "{} {:?}: {:e}", seq_name(k, lower), ang[i], d);
                    let scalar = euler::as_euler(seq, ld4(&qs[i]));
                    let unit = if degrees { 180.0 / PI } else { 1.0 };
                    for j in 0..3 {
                        // an angle at ±π may come out as +π in one kernel and −π in the other
                        // (rounding decides; both are in range and mean the same rotation)
                        let a = ang[i][j].to_f64() / unit;
                        let d = (a - scalar[j]).rem_euclid(2.0 * PI);
                        let d = d.min(2.0 * PI - d);
                        prop_assert!(d <= 4e-6, "{} {:?}: batch {a} scalar {}", seq_name(k, lower), ld4(&qs[i]), scalar[j]);
                    }
                }
            }

            /// angles -> q -> angles, away from gimbal lock.
            #[test]
            fn test_euler_into_angles_round_trip(
                k in 0usize..12,
                lower in any::<bool>(),
                a0 in -PI..PI,
                a2 in -PI..PI,
                m in 0.05f64..0.95,
            ) {
                let seq = EulerSeq::parse(&seq_name(k, lower)).unwrap();
                let a1 = if is_proper(seq) { m * PI } else { (m - 0.5) * PI };
                let a = [[T::from_f64(a0), T::from_f64(a1), T::from_f64(a2)]];
                let mut qo = zeros4(1);
                euler::from_euler_into(&mut qo, &a, seq, false).unwrap();
                let mut b = vec![[T::from_f64(0.0); 3]];
                euler::as_euler_into(&mut b, &qo, seq, false).unwrap();
                for j in 0..3 {
                    prop_assert!(ang_diff(a[0][j].to_f64(), b[0][j].to_f64()) < ANG_TOL, "{:?} vs {:?}", a, b);
                }
            }
        }

        #[test]
        fn test_euler_into_errors_and_units() {
            let seq = EulerSeq::parse("zyx").unwrap();
            let z = T::from_f64(0.0);
            let mut out = zeros4(3);
            let ang = [[z; 3], [z; 3], [z, T::from_f64(f64::NAN), z]];
            let e = euler::from_euler_into(&mut out, &ang, seq, true).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "angles", index: 2 });
            let e = euler::from_euler_into(&mut out, &ang[..2], seq, true).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "angles", .. }), "{e:?}");
            let mut a = vec![[z; 3]; 2];
            let e = euler::as_euler_into(&mut a, &[q(IDENTITY), q([0.0, 0.0, 0.0, 2.0])], seq, false).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q", index: 1, .. }), "{e:?}");
            // degrees and radians agree
            let mut d = zeros4(1);
            let mut r = zeros4(1);
            euler::from_euler_into(&mut d, &[[T::from_f64(90.0), T::from_f64(-30.0), T::from_f64(45.0)]], seq, true).unwrap();
            euler::from_euler_into(&mut r, &[[T::from_f64(FRAC_PI_2), T::from_f64(-PI / 6.0), T::from_f64(PI / 4.0)]], seq, false).unwrap();
            assert!(max_abs_diff(&ld4(&d[0]), &ld4(&r[0])) < TOL);
        }

        #[test]
        fn test_lin_euler_into() {
            let e0 = [[T::from_f64(0.1), T::from_f64(0.2), T::from_f64(0.3)]];
            let e1 = [[T::from_f64(1.0), T::from_f64(-2.0), T::from_f64(3.0)]];
            let mut out = vec![[T::from_f64(0.0); 3]; 3];
            euler::lin_euler_into(&mut out, &e0, &e1, &tt(&[0.0, 1.0, 0.5])).unwrap();
            assert_eq!(out[0], e0[0]);
            assert_eq!(out[1], e1[0]);
            for k in 0..3 {
                let want = 0.5 * (e0[0][k].to_f64() + e1[0][k].to_f64());
                assert!((out[2][k].to_f64() - want).abs() < TOL);
            }
            let bad = [[T::from_f64(0.0), T::from_f64(f64::NAN), T::from_f64(0.0)]];
            let e = euler::lin_euler_into(&mut out, &e0, &bad, &tt(&[0.5])).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "e1", index: 0 });
        }

        // ---- matrices

        proptest! {
            #![proptest_config(config())]

            /// as_matrix_into / from_matrix_into round trip, 3x3 and homogeneous 4x4.
            #[test]
            fn test_matrix_into_round_trip(qs in prop::collection::vec(unit_t(), 3)) {
                for dim in [3usize, 4] {
                    let sz = dim * dim;
                    let mut m = vec![T::from_f64(7.0); 3 * sz];
                    matrix::as_matrix_into(&mut m, &qs, dim).unwrap();
                    let mut back = zeros4(3);
                    matrix::from_matrix_into(&mut back, &m, dim).unwrap();
                    for i in 0..3 {
                        let d = rot_dist(ld4(&back[i]), ld4(&qs[i]));
                        prop_assert!(d < ROT_TOL, "dim {}: {:e}", dim, d);
                        prop_assert!(back[i][3].to_f64() >= 0.0);
                        let blk = &m[i * sz..(i + 1) * sz];
                        let want = matrix::as_matrix(ld4(&qs[i]));
                        for k in 0..9 {
                            prop_assert!((blk[(k / 3) * dim + k % 3].to_f64() - want[k]).abs() < TOL);
                        }
                        if dim == 4 {
                            let h = ld(&[blk[3], blk[7], blk[11], blk[12], blk[13], blk[14], blk[15]]);
                            prop_assert_eq!(h, vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
                        }
                    }
                }
            }

            /// LinMat with projection at t = 1/2 is the slerp midpoint (short path).
            #[test]
            fn test_lin_mat_projected_midpoint_is_slerp((a, b, _axis, _angle) in rel_pair(0.0..0.9 * PI)) {
                let (q0, q1) = (q(a), q(b));
                let mut m = vec![T::from_f64(0.0); 18];
                matrix::as_matrix_into(&mut m, &[q0, q1], 3).unwrap();
                let mut out = vec![T::from_f64(0.0); 9];
                matrix::lin_mat_into(&mut out, &m[..9], &m[9..], &tt(&[0.5]), 3, true).unwrap();
                let mut s = zeros4(1);
                interp::slerp_into(&mut s, &[q0], &[q1], &tt(&[0.5]), Path::Short).unwrap();
                let want = matrix::as_matrix(ld4(&s[0]));
                prop_assert!(max_abs_diff(&ld(&out), &want) < 10.0 * TOL);
            }
        }

        #[test]
        fn test_from_matrix_into_errors() {
            let i3 = tt(&diag(1.0, 1.0, 1.0));
            let refl = tt(&diag(1.0, -1.0, 1.0));
            let rank1 = tt(&diag(0.0, 2.0, 0.0));
            let mut out = zeros4(3);
            let e = matrix::from_matrix_into(&mut out, &[i3.clone(), i3.clone(), refl].concat(), 3).unwrap_err();
            match &e {
                CoreError::Degenerate { arg: "m", index: 2, what } => assert!(what.contains("reflection"), "{what}"),
                other => panic!("{other:?}"),
            }
            let e = matrix::from_matrix_into(&mut out, &[i3.clone(), rank1, i3.clone()].concat(), 3).unwrap_err();
            match &e {
                CoreError::Degenerate { arg: "m", index: 1, what } => assert!(what.contains("unique"), "{what}"),
                other => panic!("{other:?}"),
            }
            let mut nan = [i3.clone(), i3.clone(), i3.clone()].concat();
            nan[9 + 4] = T::from_f64(f64::NAN);
            let e = matrix::from_matrix_into(&mut out, &nan, 3).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "m", index: 1 });
            let e = matrix::from_matrix_into(&mut out, &i3, 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "m", got: 9, .. }), "{e:?}");
            let e = matrix::from_matrix_into(&mut out, &tt(&[1.0; 12]), 2).unwrap_err();
            assert!(matches!(e, CoreError::InvalidArgument { arg: "m", .. }), "{e:?}");
            // a 4x4 must be homogeneous
            let mut h = tt(&[
                1.0, 0.0, 0.0, 5.0, 0.0, 1.0, 0.0, 6.0, 0.0, 0.0, 1.0, 7.0, 0.0, 0.0, 0.0, 1.0,
            ]);
            let mut one = zeros4(1);
            matrix::from_matrix_into(&mut one, &h, 4).unwrap();
            assert_eq!(ld4(&one[0]), IDENTITY);
            h[13] = T::from_f64(0.5);
            let e = matrix::from_matrix_into(&mut one, &h, 4).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "m", index: 0, .. }), "{e:?}");
            // as_matrix_into validates its quaternions
            let mut m = vec![T::from_f64(0.0); 18];
            let e = matrix::as_matrix_into(&mut m, &[q(IDENTITY), q([0.0, 0.5, 0.0, 0.5])], 3).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q", index: 1, .. }), "{e:?}");
        }

        #[test]
        fn test_lin_mat_into_endpoints() {
            let r0 = matrix::as_matrix(convert::from_axis_angle([1.0, 1.0, 0.0], 0.7));
            let r1 = matrix::as_matrix(convert::from_axis_angle([0.0, 1.0, 2.0], -1.3));
            let (m0, m1) = (tt(&r0), tt(&r1));
            let mut out = vec![T::from_f64(0.0); 27];
            matrix::lin_mat_into(&mut out, &m0, &m1, &tt(&[0.0, 1.0, 0.5]), 3, false).unwrap();
            assert_eq!(&out[..9], &m0[..]);
            assert_eq!(&out[9..18], &m1[..]);
            for k in 0..9 {
                assert!((out[18 + k].to_f64() - 0.5 * (r0[k] + r1[k])).abs() < TOL);
            }
            matrix::lin_mat_into(&mut out, &m0, &m1, &tt(&[0.0, 1.0, 0.5]), 3, true).unwrap();
            assert!(max_abs_diff(&ld(&out[..9]), &r0) < 4.0 * TOL);
            assert!(max_abs_diff(&ld(&out[9..18]), &r1) < 4.0 * TOL);
            // the projected blend is a rotation
            let p: Mat3 = std::array::from_fn(|k| out[18 + k].to_f64());
            let pt = [p[0], p[3], p[6], p[1], p[4], p[7], p[2], p[5], p[8]];
            assert!(max_abs_diff(&mat_mul(&p, &pt), &diag(1.0, 1.0, 1.0)) < 4.0 * TOL);
            // 4x4: the translation is blended, the bottom row kept
            let h0 = tt(&[r0[0], r0[1], r0[2], 1.0, r0[3], r0[4], r0[5], 2.0, r0[6], r0[7], r0[8], 3.0, 0.0, 0.0, 0.0, 1.0]);
            let h1 = tt(&[r1[0], r1[1], r1[2], -1.0, r1[3], r1[4], r1[5], 0.0, r1[6], r1[7], r1[8], 5.0, 0.0, 0.0, 0.0, 1.0]);
            let mut o4 = vec![T::from_f64(9.0); 16];
            matrix::lin_mat_into(&mut o4, &h0, &h1, &tt(&[0.5]), 4, true).unwrap();
            assert_eq!(ld(&[o4[3], o4[7], o4[11]]), vec![0.0, 1.0, 4.0]);
            assert_eq!(ld(&o4[12..]), vec![0.0, 0.0, 0.0, 1.0]);
        }

        #[test]
        fn test_lin_mat_into_half_turn_midpoint_error() {
            // identity and the half turn about z: the blend at 1/2 is diag(0, 0, 1), rank 1
            let m0 = tt(&diag(1.0, 1.0, 1.0));
            let m1 = tt(&diag(-1.0, -1.0, 1.0));
            let mut out = vec![T::from_f64(0.0); 27];
            let t = tt(&[0.25, 0.5, 0.75]);
            let e = matrix::lin_mat_into(&mut out, &m0, &m1, &t, 3, true).unwrap_err();
            match &e {
                CoreError::Degenerate { arg: "t", index: 1, what } => assert!(what.contains("unique"), "{what}"),
                other => panic!("{other:?}"),
            }
            // without projection the raw blend is returned
            matrix::lin_mat_into(&mut out, &m0, &m1, &t, 3, false).unwrap();
            assert_eq!(ld(&out[9..18]), diag(0.0, 0.0, 1.0).to_vec());
            // a quarter of the way the projection is the identity (blend diag(.5, .5, 1))
            let mut one = vec![T::from_f64(0.0); 9];
            matrix::lin_mat_into(&mut one, &m0, &m1, &tt(&[0.25]), 3, true).unwrap();
            assert!(max_abs_diff(&ld(&one), &diag(1.0, 1.0, 1.0)) < TOL);
        }

        // ---- algebra kernels

        proptest! {
            #![proptest_config(config())]

            #[test]
            fn test_exp_log_power_into(qs in prop::collection::vec(unit_t(), 3)) {
                let mut l = zeros4(3);
                ops::log_into(&mut l, &qs).unwrap();
                let mut e = zeros4(3);
                ops::exp_into(&mut e, &l).unwrap();
                let mut h = zeros4(3);
                ops::power_into(&mut h, &qs, &tt(&[0.5])).unwrap();
                let mut hh = zeros4(3);
                ops::multiply_into(&mut hh, &h, &h).unwrap();
                for i in 0..3 {
                    prop_assert!(max_abs_diff(&ld4(&e[i]), &ld4(&qs[i])) < TOL);
                    prop_assert!(max_abs_diff(&ld4(&hh[i]), &ld4(&qs[i])) < TOL);
                }
            }

            #[test]
            fn test_canonical_unflip_into(
                qs in prop::collection::vec(unit_t(), 12),
                flips in prop::collection::vec(any::<bool>(), 12),
                len in prop::sample::select(vec![1usize, 2, 3, 4, 6, 12]),
            ) {
                let mut c = zeros4(12);
                ops::canonical_into(&mut c, &qs).unwrap();
                for i in 0..12 {
                    prop_assert_eq!(bits4(&c[i]), bits4(&q(quat::canonical(ld4(&qs[i])))));
                    prop_assert!(c[i][3].to_f64() >= 0.0);
                }
                // a smooth-ish series with random sign flips
                let mut series = qs.clone();
                for i in 1..12 {
                    let p = ld4(&series[i - 1]);
                    let mut n = quat::normalize(quat::add(p, quat::scale(ld4(&qs[i]), 0.3)));
                    if flips[i] {
                        n = quat::neg(n);
                    }
                    series[i] = q(n);
                }
                let mut u = zeros4(12);
                ops::unflip_into(&mut u, &series, len).unwrap();
                for i in 0..12 {
                    let qi = ld4(&series[i]);
                    if i % len == 0 {
                        prop_assert_eq!(bits4(&u[i]), bits4(&series[i]));
                        continue;
                    }
                    let prev = ld4(&u[i - 1]);
                    let want = if quat::dot(prev, qi) < 0.0 { quat::neg(qi) } else { qi };
                    prop_assert_eq!(bits4(&u[i]), bits4(&q(want)));
                    prop_assert!(quat::dot(prev, ld4(&u[i])) >= 0.0);
                }
            }

            #[test]
            fn test_angle_between_into(p in unit_t(), qs in prop::collection::vec(unit_t(), 3)) {
                let mut out = vec![T::from_f64(0.0); 3];
                ops::angle_between_into(&mut out, &[p], &qs).unwrap();
                for i in 0..3 {
                    let want = quat::angle_between(quat::normalize(ld4(&p)), quat::normalize(ld4(&qs[i])));
                    prop_assert_eq!(out[i].to_f64().to_bits(), T::from_f64(want).to_f64().to_bits());
                }
            }

            #[test]
            fn test_axis_angle_rotvec_into(qs in prop::collection::vec(unit_t(), 3), degrees in any::<bool>()) {
                let z = T::from_f64(0.0);
                let mut axis = vec![[z; 3]; 3];
                let mut angle = vec![z; 3];
                convert::as_axis_angle_into(&mut axis, &mut angle, &qs, degrees).unwrap();
                let mut back = zeros4(3);
                convert::from_axis_angle_into(&mut back, &axis, &angle, degrees).unwrap();
                let mut rv = vec![[z; 3]; 3];
                convert::as_rotvec_into(&mut rv, &qs, degrees).unwrap();
                let mut back2 = zeros4(3);
                convert::from_rotvec_into(&mut back2, &rv, degrees).unwrap();
                for i in 0..3 {
                    prop_assert!(rot_dist(ld4(&back[i]), ld4(&qs[i])) < ROT_TOL);
                    prop_assert!(rot_dist(ld4(&back2[i]), ld4(&qs[i])) < ROT_TOL);
                }
            }
        }

        #[test]
        fn test_unflip_into_errors() {
            let g = q(IDENTITY);
            let mut out = zeros4(4);
            let e = ops::unflip_into(&mut out, &[g; 4], 0).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "q", .. }), "{e:?}");
            let e = ops::unflip_into(&mut out, &[g; 4], 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "q", .. }), "{e:?}");
            let e = ops::unflip_into(&mut out, &[g; 3], 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "q", got: 3, .. }), "{e:?}");
            let nan = T::from_f64(f64::NAN);
            let e = ops::unflip_into(&mut out, &[g, g, [nan; 4], g], 2).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "q", index: 2 });
            // named: a flipped middle item is put back
            let a = q(convert::from_axis_angle([0.0, 0.0, 1.0], 0.1));
            let b = q(quat::neg(convert::from_axis_angle([0.0, 0.0, 1.0], 0.2)));
            let c = q(convert::from_axis_angle([0.0, 0.0, 1.0], 0.3));
            ops::unflip_into(&mut out, &[a, b, c, c], 4).unwrap();
            assert_eq!(bits4(&out[0]), bits4(&a));
            assert_eq!(bits4(&out[1]), bits4(&q(quat::neg(ld4(&b)))));
            assert_eq!(bits4(&out[2]), bits4(&c));
        }

        #[test]
        fn test_ops_degenerate_errors() {
            let g = q(IDENTITY);
            let z = [T::from_f64(0.0); 4];
            let mut out = zeros4(3);
            let e = ops::inverse_into(&mut out, &[g, z, g]).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "q", index: 1, .. }), "{e:?}");
            let e = ops::normalize_into(&mut out, &[g, g, z]).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "q", index: 2, .. }), "{e:?}");
            let e = ops::log_into(&mut out, &[z]).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "q", index: 0, .. }), "{e:?}");
            let e = ops::power_into(&mut out, &[g], &tt(&[0.5, f64::NAN, 0.5])).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 1 });
            let e = ops::multiply_into(&mut out, &[g; 2], &[g]).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "p", .. }), "{e:?}");
            // zero axis
            let mut one = zeros4(1);
            let e = convert::from_axis_angle_into(&mut one, &[[T::from_f64(0.0); 3]], &tt(&[1.0]), false).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "axis", index: 0, .. }), "{e:?}");
        }

        #[test]
        fn test_glm_into_non_finite_is_error() {
            // |x| a little above 1 and y = -x: cos theta < -1, acos gives NaN
            let z = T::from_f64(0.0);
            let x = [T::from_f64(1.001), z, z, z];
            let y = [T::from_f64(-1.001), z, z, z];
            let mut out = zeros4(2);
            let e = glm::glm_into(&mut out, &[q(IDENTITY), x], &[q(IDENTITY), y], &tt(&[0.3]), GlmOp::Mix).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "y", index: 1, .. }), "{e:?}");
            let e = glm::glm_into(&mut out, &[x], &[y], &tt(&[0.3, f64::NAN]), GlmOp::Lerp).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "a", index: 1 });
            // exactly antipodal unit inputs (x.y = -1 < -1 + eps) are refused by mix at any a,
            // even where GLM's formula happens to give a finite number (a = 1/2 gives 0)
            // (components exactly representable, so that x.y is exactly -1 in either precision)
            let u = q([0.5, -0.5, 0.5, 0.5]);
            let nu = q(quat::neg(ld4(&u)));
            for a in [0.5, 0.3] {
                let e = glm::glm_into(&mut out, &[u], &[u, nu], &tt(&[a]), GlmOp::Mix).unwrap_err();
                assert!(matches!(e, CoreError::Degenerate { arg: "y", index: 1, .. }), "{e:?}");
            }
            // GLM's slerp takes the short way and has no such problem: y = -x gives x
            glm::glm_into(&mut out, &[u], &[u, nu], &tt(&[0.3]), GlmOp::Slerp).unwrap();
            assert!(max_abs_diff(&ld4(&out[1]), &ld4(&u)) < TOL);
        }
    };
}

mod batch_f32 {
    impl_batch_tests!(f32, 1e-6, 4e-6, 1e-4, 2e-6);
}

mod batch_f64 {
    impl_batch_tests!(f64, 1e-13, 1e-13, 1e-9, 1e-13);
}
