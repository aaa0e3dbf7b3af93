//! Properties of `decompose`: the swing–twist decomposition, headings and their removal, and
//! the angular rates of a hierarchy composed from local rates.

use proptest::prelude::*;
use slerp_core::convert::from_axis_angle;
use slerp_core::decompose::{
    angular_chain_into, heading_into, remove_heading_into, swing_twist, swing_twist_into,
    RateFrame, TwistOrder,
};
use slerp_core::quat::{self, Quat, IDENTITY};
use slerp_core::CoreError;

fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        cases: 512,
        ..ProptestConfig::default()
    }
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("not tiny", |q| quat::norm(*q) > 0.1)
        .prop_map(quat::normalize)
}

fn unit3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0f64..1.0)
        .prop_filter("not tiny", |v| norm(*v) > 0.1)
        .prop_map(|v| {
            let n = norm(v);
            [v[0] / n, v[1] / n, v[2] / n]
        })
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn close(a: Quat, b: Quat, tol: f64) -> bool {
    (0..4).all(|k| (a[k] - b[k]).abs() <= tol)
}

fn vec(q: Quat) -> [f64; 3] {
    [q[0], q[1], q[2]]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn swing_times_twist_is_q(q in unit_quat(), a in unit3()) {
        for order in [TwistOrder::SwingTwist, TwistOrder::TwistSwing] {
            let (s, t) = swing_twist(q, a, order);
            let back = match order {
                TwistOrder::SwingTwist => quat::mul(s, t),
                TwistOrder::TwistSwing => quat::mul(t, s),
            };
            prop_assert!(close(back, q, 2e-16 * 8.0), "{back:?} vs {q:?}");
            // the twist is about the axis, the swing about an axis perpendicular to it
            prop_assert!(norm(cross(vec(t), a)) <= 1e-15);
            prop_assert!(dot3(vec(s), a).abs() <= 1e-15);
            prop_assert!((quat::norm(s) - 1.0).abs() <= 1e-15);
            prop_assert!((quat::norm(t) - 1.0).abs() <= 1e-15);
            prop_assert!(t[3] >= 0.0);
        }
    }

    #[test]
    fn twist_is_the_same_for_q_and_minus_q(q in unit_quat(), a in unit3()) {
        let (s, t) = swing_twist(q, a, TwistOrder::SwingTwist);
        let (s2, t2) = swing_twist(quat::neg(q), a, TwistOrder::SwingTwist);
        prop_assert!(close(t, t2, 0.0));
        prop_assert!(close(s2, quat::neg(s), 0.0));
    }

    #[test]
    fn a_rotation_about_the_axis_is_all_twist(a in unit3(), ang in -3.1f64..3.1) {
        let q = from_axis_angle(a, ang);
        let (s, t) = swing_twist(q, a, TwistOrder::SwingTwist);
        prop_assert!(close(t, quat::canonical(q), 1e-15));
        prop_assert!(quat::angle_between(s, IDENTITY) <= 1e-14);
    }

    #[test]
    fn heading_of_a_turn_about_up_is_its_angle(
        up in unit3(), f in unit3(), ang in -3.1f64..3.1, tilt in -1.0f64..1.0
    ) {
        prop_assume!(norm(cross(up, f)) > 0.2);
        // a tilt about the body forward axis keeps the forward direction: heading unchanged
        let q = quat::mul(from_axis_angle(up, ang), from_axis_angle(f, tilt));
        let mut h = [0.0f64];
        heading_into(&mut h, &[q], &[up], &[f]).unwrap();
        prop_assert!((h[0] - ang).abs() <= 1e-13, "{} vs {ang}", h[0]);
        let mut hn = [0.0f64];
        heading_into(&mut hn, &[quat::neg(q)], &[up], &[f]).unwrap();
        prop_assert!(h[0] == hn[0]);
    }

    #[test]
    fn removing_the_heading_leaves_none(q in unit_quat(), up in unit3(), f in unit3()) {
        prop_assume!(norm(cross(up, f)) > 0.2);
        let fw = quat::rotate(q, f);
        prop_assume!(norm(cross(fw, up)) > 1e-6);
        let mut r = [[0.0f64; 4]];
        remove_heading_into(&mut r, &[q], &[up], &[f]).unwrap();
        let mut h = [1.0f64];
        heading_into(&mut h, &r, &[up], &[f]).unwrap();
        prop_assert!(h[0].abs() <= 1e-9 / norm(cross(fw, up)), "{}", h[0]);
        // what was removed is a rotation about up: q = h ⊗ r with h about up
        let d = quat::mul(q, quat::conj(r[0]));
        prop_assert!(norm(cross(vec(d), up)) <= 1e-14);
    }
}

#[test]
fn named_edge_cases_of_swing_twist() {
    let z = [0.0, 0.0, 1.0];
    // identity
    assert_eq!(
        swing_twist(IDENTITY, z, TwistOrder::SwingTwist),
        (IDENTITY, IDENTITY)
    );
    // a half turn about the axis: all twist (canonical sign), no swing
    let (s, t) = swing_twist([0.0, 0.0, -1.0, 0.0], z, TwistOrder::SwingTwist);
    assert_eq!(t, [0.0, 0.0, 1.0, 0.0]);
    assert!(close(quat::canonical(s), IDENTITY, 0.0));
    // a half turn about a perpendicular axis: the twist is undefined; identity, swing = q
    let q = [1.0, 0.0, 0.0, 0.0];
    assert_eq!(swing_twist(q, z, TwistOrder::SwingTwist), (q, IDENTITY));
    assert_eq!(swing_twist(q, z, TwistOrder::TwistSwing), (q, IDENTITY));
    // f32 storage: computed in f64, rounded once
    let q32 = [0.3f32, 0.1, 0.5, 0.8062258];
    let (mut s32, mut t32) = ([[0.0f32; 4]], [[0.0f32; 4]]);
    swing_twist_into(
        &mut s32,
        &mut t32,
        &[q32],
        &[[0.0f32, 0.0, 2.0]],
        TwistOrder::SwingTwist,
    )
    .unwrap();
    let qd = quat::normalize(q32.map(|c| c as f64));
    let (s, t) = swing_twist(qd, z, TwistOrder::SwingTwist);
    assert_eq!(s32[0], s.map(|c| c as f32));
    assert_eq!(t32[0], t.map(|c| c as f32));
}

#[test]
fn bad_inputs_are_named() {
    let (mut s, mut t) = ([[0.0f64; 4]; 2], [[0.0f64; 4]; 2]);
    let e = swing_twist_into(
        &mut s,
        &mut t,
        &[IDENTITY, [0.0, 0.0, 0.0, 2.0]],
        &[[0.0, 0.0, 1.0]],
        TwistOrder::SwingTwist,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::NotUnit {
                arg: "q",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let e = swing_twist_into(
        &mut s,
        &mut t,
        &[IDENTITY],
        &[[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]],
        TwistOrder::SwingTwist,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "axis",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let mut h = [0.0f64; 2];
    let up = [[0.0, 1.0, 0.0]];
    let fw = [[0.0, 0.0, 1.0]];
    // forward parallel to up: no ground direction
    let e = heading_into(&mut h, &[IDENTITY], &up, &[[0.0, -2.0, 0.0]]).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "forward",
                index: 0,
                ..
            }
        ),
        "{e:?}"
    );
    // looking straight up: -90 degrees about x takes +z to +y
    let look_up = from_axis_angle([1.0, 0.0, 0.0], -std::f64::consts::FRAC_PI_2);
    let e = heading_into(&mut h, &[IDENTITY, look_up], &up, &fw).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "q",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let mut r = [[0.0f64; 4]; 2];
    let e = remove_heading_into(&mut r, &[IDENTITY, look_up], &up, &fw).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "q",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
    // a half turn about up is a heading of π (not −π)
    heading_into(&mut h[..1], &[[0.0, 1.0, 0.0, 0.0]], &up, &fw).unwrap();
    assert_eq!(h[0], std::f64::consts::PI);
}

#[test]
fn chain_rates_compose_the_parents() {
    // joint 0 turns about z at 1 rad/s (accelerating at 0.5), joint 1 about its parent's x at 2
    let th = 0.7f64;
    let q0 = from_axis_angle([0.0, 0.0, 1.0], th);
    let q1 = from_axis_angle([1.0, 0.0, 0.0], 0.3);
    let q = [q0, q1];
    let w = [[0.0, 0.0, 1.0], [2.0, 0.0, 0.0]];
    let a = [[0.0, 0.0, 0.5], [0.0, 0.0, 0.0]];
    let (mut ow, mut oa) = ([[0.0f64; 3]; 2], [[0.0f64; 3]; 2]);
    angular_chain_into(
        &mut ow,
        Some(&mut oa),
        &q,
        &w,
        Some(&a),
        &[-1, 0],
        RateFrame::World,
    )
    .unwrap();
    let rw = quat::rotate(q0, [2.0, 0.0, 0.0]);
    let want_w = [rw[0], rw[1], 1.0 + rw[2]];
    let c = cross([0.0, 0.0, 1.0], rw);
    let want_a = [c[0], c[1], 0.5 + c[2]];
    for k in 0..3 {
        assert!((ow[1][k] - want_w[k]).abs() <= 1e-15);
        assert!((oa[1][k] - want_a[k]).abs() <= 1e-15);
    }
    assert_eq!(ow[0], [0.0, 0.0, 1.0]);
    // body: the world rate in the joint's own coordinates
    let mut ob = [[0.0f64; 3]; 2];
    angular_chain_into(&mut ob, None, &q, &w, None, &[-1, 0], RateFrame::Body).unwrap();
    let qw = quat::mul(q0, q1);
    let back = quat::rotate(qw, ob[1]);
    for k in 0..3 {
        assert!((back[k] - want_w[k]).abs() <= 1e-15);
    }
    // a parent after its child
    let e = angular_chain_into(&mut ob, None, &q, &w, None, &[1, -1], RateFrame::Body).unwrap_err();
    assert!(
        matches!(e, CoreError::InvalidArgument { arg: "parents", .. }),
        "{e:?}"
    );
    let e =
        angular_chain_into(&mut ob, None, &q, &w, Some(&a), &[-1, 0], RateFrame::Body).unwrap_err();
    assert!(
        matches!(e, CoreError::InvalidArgument { arg: "a", .. }),
        "{e:?}"
    );
}
