//! The lecture's series helpers (`series`): frames allocated by angle and the local speed V.

mod support;

use slerp_core::series;
use support::*;

proptest! {
    #![proptest_config(config())]

    /// Largest-remainder rounding: the counts sum to the total and each is within one frame of
    /// its exact share.
    #[test]
    fn test_allocate_frames_sums_exactly(angles in proptest::collection::vec(0.0f64..3.0, 1..20),
                                        total in 0u64..10_000) {
        let c = series::allocate_frames(&angles, total);
        prop_assert_eq!(c.iter().sum::<u64>(), total);
        let sum: f64 = angles.iter().sum();
        if sum > 0.0 {
            for (n, a) in c.iter().zip(&angles) {
                let share = total as f64 * a / sum;
                prop_assert!((*n as f64 - share).abs() < 1.0 + 1e-9);
            }
        }
    }

    /// V sees rotations, not signs: flipping any sample does not change it.
    #[test]
    fn test_local_speed_ignores_signs(q in proptest::collection::vec(unit_quat(), 2..8),
                                      flip in proptest::collection::vec(any::<bool>(), 8)) {
        let f: Vec<Quat> = q.iter().zip(&flip).map(|(x, &s)| if s { quat::neg(*x) } else { *x }).collect();
        let mut a = vec![0.0; q.len()];
        let mut b = vec![0.0; q.len()];
        series::local_speed_into(&mut a, &q, q.len()).unwrap();
        series::local_speed_into(&mut b, &f, q.len()).unwrap();
        prop_assert!(max_abs_diff(&a, &b) < 1e-15);
    }
}

#[test]
fn test_allocate_frames_named() {
    let deg = |d: f64| d.to_radians();
    assert_eq!(
        series::allocate_frames(&[deg(90.0), deg(30.0), deg(60.0)], 60),
        vec![30, 10, 20]
    );
    // zero angles: shared out evenly, earlier intervals first
    assert_eq!(series::allocate_frames(&[0.0, 0.0, 0.0], 4), vec![2, 1, 1]);
    assert!(series::allocate_frames(&[], 5).is_empty());
}

#[test]
fn test_local_speed_constant_for_even_steps_ends_included() {
    let q: Vec<Quat> = (0..5)
        .map(|i| convert::from_axis_angle([0.0, 0.0, 1.0], 0.25 * i as f64))
        .collect();
    let mut v = vec![0.0; 5];
    series::local_speed_into(&mut v, &q, 5).unwrap();
    let chord = 2.0 * (0.25f64 / 4.0).sin();
    for x in v {
        assert!((x - chord).abs() < 1e-15);
    }
}

#[test]
fn test_local_speed_rejects_bad_lengths() {
    let mut v = vec![0.0; 3];
    let e = series::local_speed_into(&mut v, &[IDENTITY; 3], 2).unwrap_err();
    assert!(matches!(e, CoreError::Length { .. }));
}
