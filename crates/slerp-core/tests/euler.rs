//! Euler angles (scalar): all 12 sequences, round trips, the meaning of each sequence, gimbal lock exactly and nearby.

mod support;

use support::*;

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
