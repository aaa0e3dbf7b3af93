//! Quaternion algebra (scalar): products, inverse, exp/log, power forms, canonical signs, norms without overflow, angles between rotations.

mod support;

use support::*;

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
