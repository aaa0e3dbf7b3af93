//! Slerp on S³ (scalar): endpoints, unit output, the great circle, constant speed, symmetry, short path, named edge cases (equal inputs, q vs −q, Ω near 0 and near π).

mod support;

use support::*;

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
        slerp_angle_near_zero(base, axis, log_angle, t)?;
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

/// The check of `test_slerp_angle_near_zero`. The kernel's weights are accurate to a few ulps
/// *relative to sin Ω* (`Ω` half the angle; see `interp::slerp_lane_full`): for `|t| ≪ 1` the
/// component `sin(tΩ)` is the difference of two terms of size `sin(Ω/2)`, so its error is
/// bounded by `1e-12` relative plus a few ulps of `sin Ω` absolute, not by the relative term
/// alone.
fn slerp_angle_near_zero(
    base: usize,
    axis: [f64; 3],
    log_angle: f64,
    t: f64,
) -> Result<(), proptest::test_runner::TestCaseError> {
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
    let ulps_of_sin = 4.0 * f64::EPSILON * (0.5 * theta_stored);
    for k in 0..3 {
        let want = expect * axis[k];
        prop_assert!(
            (rv[k] - want).abs() <= 1e-12 * expect.abs() + ulps_of_sin,
            "component {}: {} vs {}",
            k,
            rv[k],
            want
        );
    }
    let ang = 2.0 * quat::norm([rv[0], rv[1], rv[2], 0.0]).atan2(rel[3].abs());
    prop_assert!(
        (ang - t.abs() * theta_stored).abs() <= 1e-12 * t.abs() * theta_stored + 2.0 * ulps_of_sin
    );
    Ok(())
}

/// The case proptest found where the relative bound alone failed (4.7e-12 relative at
/// t = -1.4e-5, an absolute error of 1.1e-20 against sin Ω = 1.7e-4).
#[test]
fn test_slerp_angle_near_zero_small_t() {
    slerp_angle_near_zero(
        0,
        [0.0, 0.0, -1.0],
        -3.4701547304962905,
        -1.3589663659542252e-5,
    )
    .unwrap();
    // and t that small against every basis q0 and a few angles
    for base in 0..8 {
        for log_angle in [-11.0, -8.0, -5.5, -3.2] {
            for t in [-1e-7, -1.3589663659542252e-5, 3e-6, 1e-3] {
                slerp_angle_near_zero(base, [0.6, 0.0, -0.8], log_angle, t).unwrap();
            }
        }
    }
}
