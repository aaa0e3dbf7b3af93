//! Axis-angle and rotation-vector conversions (scalar).

mod support;

use support::*;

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
