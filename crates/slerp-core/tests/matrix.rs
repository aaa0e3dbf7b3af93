//! Rotation matrices (scalar): round trips, the nearest rotation of any matrix, named cases.

mod support;

use support::*;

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
// scipy's conventions (slerp_core::scipy_compat)
// ---------------------------------------------------------------------------------------------

/// Shepperd's sign as scipy states it: the first component of largest magnitude positive.
fn shepperd_naive(q: Quat) -> Quat {
    let mut k = 0;
    for i in 1..4 {
        if q[i].abs() > q[k].abs() {
            k = i;
        }
    }
    if q[k] < 0.0 {
        quat::neg(q)
    } else {
        q
    }
}

proptest! {
    #![proptest_config(config())]

    /// The branch-free `shepperd_sign` is the scan, bit for bit, ties included (components
    /// of equal magnitude: quarter and half turns, the identity, signed zeros).
    #[test]
    fn test_shepperd_sign_is_the_scan(
        q in any_unit_quat(),
        tie in prop::sample::select(vec![0usize, 1, 2, 3, 4]),
        signs in prop::array::uniform4(any::<bool>()),
    ) {
        let q = match tie {
            0 => q,
            1 => [0.5, -0.5, 0.5, -0.5],
            2 => [FRAC_1_SQRT_2, 0.0, -FRAC_1_SQRT_2, 0.0],
            3 => [-0.0, 0.0, -0.0, 1.0],
            _ => [0.0, -1.0, 0.0, 0.0],
        };
        let q: Quat = std::array::from_fn(|i| if signs[i] { -q[i] } else { q[i] });
        let (a, b) = (slerp_core::scipy_compat::shepperd_sign(q), shepperd_naive(q));
        prop_assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }
}

/// scipy's `from_matrix_into` checks its frames in parallel: on a batch split across threads
/// the first bad item is named (a reflection after it, a singular block later still), and a
/// good batch gives the nearest rotations with Shepperd's sign on any number of threads.
#[test]
fn test_scipy_from_matrix_names_the_first_bad_item_on_threads() {
    use slerp_core::scipy_compat as sc;
    let n = 70_000; // above the parallel threshold
    let q: Vec<Quat> = (0..n)
        .map(|i| quat::normalize([(i as f64).sin(), (i as f64 * 0.3).cos(), 0.2, -0.5]))
        .collect();
    let mut m = vec![0.0f64; 9 * n];
    for (i, x) in q.iter().enumerate() {
        m[9 * i..9 * i + 9].copy_from_slice(&matrix::as_matrix(*x));
    }
    let run = |th: usize, m: &[f64]| {
        slerp_core::par::set_threads(Some(th));
        let mut out = vec![[0.0f64; 4]; n];
        let r = sc::from_matrix_into(&mut out, m).map(|_| out);
        slerp_core::par::set_threads(None);
        r
    };
    let one = run(1, &m).unwrap();
    assert!(one == run(3, &m).unwrap());
    for i in [0, 1234, n - 1] {
        assert!(rot_dist(one[i], q[i]) < 1e-14);
        assert_eq!(one[i], shepperd_naive(one[i]));
    }
    let mut bad = m.clone();
    for k in 0..3 {
        bad[9 * 50_001 + k] = -bad[9 * 50_001 + k]; // a reflection (row negated)
    }
    bad[9 * 65_000..9 * 65_001].fill(0.0); // singular
    bad[9 * 60_000] = f64::NAN;
    for th in [1, 2, 3] {
        match run(th, &bad) {
            Err(CoreError::Degenerate {
                arg: "matrix",
                index,
                ..
            }) => assert_eq!(index, 50_001),
            other => panic!("{th} threads: {other:?}"),
        }
    }
    let e = sc::from_matrix_into(&mut [[0.0f64; 4]; 2], &m[..9]).unwrap_err();
    assert!(matches!(e, CoreError::Length { arg: "matrix", .. }));
}

/// scipy's gimbal-lock rule: within 1e-7 rad of 0 and π (proper) or ±π/2 (Tait–Bryan), in
/// radians and degrees; NaN near nothing. And `as_euler_into`'s flag is that rule.
#[test]
fn test_scipy_near_lock_and_as_euler_flag() {
    use slerp_core::scipy_compat::{as_euler_into, near_lock};
    let d = 1e-7f64.to_degrees();
    for (b, proper, deg, want) in [
        (0.0, true, false, true),
        (1e-7, true, false, true),
        (2e-7, true, false, false),
        (PI - 5e-8, true, false, true),
        (PI - 2e-7, true, false, false),
        (FRAC_PI_2 - 5e-8, false, false, true),
        (-FRAC_PI_2 + 5e-8, false, false, true),
        (FRAC_PI_2 - 2e-7, false, false, false),
        (0.0, false, false, false),
        (90.0 - d / 2.0, false, true, true),
        (90.0 - 2.0 * d, false, true, false),
        (180.0 - d / 2.0, true, true, true),
        (f64::NAN, true, false, false),
        (f64::NAN, false, true, false),
    ] {
        assert_eq!(near_lock(b, proper, deg), want, "{b} {proper} {deg}");
    }
    let seq = EulerSeq::parse("xyz").unwrap();
    let at_lock = euler::from_euler(seq, [0.3, FRAC_PI_2 - 5e-8, -0.2]);
    let away = euler::from_euler(seq, [0.3, 1.0, -0.2]);
    let mut out = [[0.0f64; 3]; 2];
    assert!(!as_euler_into(&mut out, &[away, away], seq, false).unwrap());
    assert!(as_euler_into(&mut out, &[away, at_lock], seq, true).unwrap());
    let mut want = [[0.0f64; 3]; 2];
    euler::as_euler_into(&mut want, &[away, at_lock], seq, true).unwrap();
    assert_eq!(out, want);
}

/// scipy's `approx_equal`: the angle below `tol`, q and −q the same rotation, one item
/// broadcast, a NaN tolerance equal to nothing.
#[test]
fn test_scipy_approx_equal_into() {
    use slerp_core::scipy_compat::approx_equal_into;
    let q = quat::normalize([0.1, -0.7, 0.2, 0.4]);
    let r = quat::normalize([0.1, -0.7, 0.2 + 1e-6, 0.4]);
    let mut out = [false; 3];
    approx_equal_into(&mut out, &[q], &[q, quat::neg(q), r], 1e-12).unwrap();
    assert_eq!(out, [true, true, false]);
    approx_equal_into(&mut out, &[q], &[q, quat::neg(q), r], 1e-5).unwrap();
    assert_eq!(out, [true, true, true]);
    approx_equal_into(&mut out, &[q], &[q, q, q], f64::NAN).unwrap();
    assert_eq!(out, [false; 3]);
    let e = approx_equal_into(&mut out, &[q, q], &[q, q, q], 1.0).unwrap_err();
    assert!(matches!(e, CoreError::Length { .. }));
}
