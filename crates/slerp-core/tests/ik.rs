//! Properties of the analytic two-bone IK (`slerp_core::ik`): the end on reachable targets,
//! the lengths kept, unreachable targets met stretched (or folded) along the target line, the
//! knee in the pole's half-plane, the degenerate chains finite, the batch kernel's errors.

use proptest::prelude::*;
use slerp_core::ik::{two_bone_ik, two_bone_ik_into};
use slerp_core::quat::{self, Quat};
use slerp_core::CoreError;

type V = [f64; 3];

fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        cases: std::env::var("IK_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(512),
        ..ProptestConfig::default()
    }
}

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(v: V) -> f64 {
    dot(v, v).sqrt()
}
fn unit(v: V) -> V {
    let n = norm(v);
    [v[0] / n, v[1] / n, v[2] / n]
}
fn dist(a: V, b: V) -> f64 {
    norm(sub(a, b))
}

/// The chain after the deltas: (new mid, new end).
fn apply(a: V, b: V, c: V, qu: Quat, ql: Quat) -> (V, V) {
    let b2 = add(a, quat::rotate(qu, sub(b, a)));
    let c2 = add(b2, quat::rotate(ql, sub(c, b)));
    (b2, c2)
}

fn point() -> impl Strategy<Value = V> {
    prop::array::uniform3(-2.0f64..2.0)
}

fn dir() -> impl Strategy<Value = V> {
    prop::array::uniform3(-1.0f64..1.0).prop_filter("a direction", |v| norm(*v) > 0.1)
}

/// A chain: root, bone lengths in [0.1, 2], directions anywhere.
fn chain() -> impl Strategy<Value = (V, V, V)> {
    (point(), dir(), dir(), 0.1f64..2.0, 0.1f64..2.0).prop_map(|(a, u, v, l1, l2)| {
        let b = add(
            a,
            [
                u[0] * l1 / norm(u),
                u[1] * l1 / norm(u),
                u[2] * l1 / norm(u),
            ],
        );
        let c = add(
            b,
            [
                v[0] * l2 / norm(v),
                v[1] * l2 / norm(v),
                v[2] * l2 / norm(v),
            ],
        );
        (a, b, c)
    })
}

fn is_unit(q: Quat) -> bool {
    (quat::norm(q) - 1.0).abs() <= 1e-14 && q.iter().all(|x| x.is_finite())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn reachable_targets_are_reached_lengths_kept(
        (a, b, c) in chain(), td in dir(), f in 0.0f64..1.0, pole in dir(),
    ) {
        let (l1, l2) = (dist(a, b), dist(b, c));
        let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
        // a distance strictly inside the reachable shell
        let r = lo + (hi - lo) * (0.001 + 0.998 * f);
        let t = add(a, [unit(td)[0] * r, unit(td)[1] * r, unit(td)[2] * r]);
        let (qu, ql) = two_bone_ik(a, b, c, t, pole).unwrap();
        prop_assert!(is_unit(qu) && is_unit(ql));
        prop_assert!(qu[3] >= 0.0 && ql[3] >= 0.0);
        let (b2, c2) = apply(a, b, c, qu, ql);
        prop_assert!(dist(c2, t) <= 1e-9, "end {:?} target {:?}: {}", c2, t, dist(c2, t));
        prop_assert!((dist(a, b2) - l1).abs() <= 1e-12 * (1.0 + l1));
        prop_assert!((dist(b2, c2) - l2).abs() <= 1e-12 * (1.0 + l2));
        // the knee is in the plane of the target line and the pole, on the pole's side
        let d = unit(sub(t, a));
        let pp = sub(pole, [d[0] * dot(pole, d), d[1] * dot(pole, d), d[2] * dot(pole, d)]);
        let k = sub(b2, a);
        if norm(pp) > 1e-6 {
            let n = unit(cross(d, pp));
            prop_assert!(dot(k, n).abs() <= 1e-9, "knee off the pole's plane by {}", dot(k, n));
            prop_assert!(dot(k, pp) >= -1e-9);
        }
    }

    #[test]
    fn unreachable_targets_stretch_or_fold_towards_them(
        (a, b, c) in chain(), td in dir(), far in 1.0001f64..5.0, pole in dir(),
    ) {
        let (l1, l2) = (dist(a, b), dist(b, c));
        let d = unit(td);
        // beyond reach: stretched along d
        let t = add(a, [d[0] * (l1 + l2) * far, d[1] * (l1 + l2) * far, d[2] * (l1 + l2) * far]);
        let (qu, ql) = two_bone_ik(a, b, c, t, pole).unwrap();
        let (b2, c2) = apply(a, b, c, qu, ql);
        let want = add(a, [d[0] * (l1 + l2), d[1] * (l1 + l2), d[2] * (l1 + l2)]);
        prop_assert!(dist(c2, want) <= 1e-9 * (1.0 + l1 + l2), "{}", dist(c2, want));
        prop_assert!(dist(b2, add(a, [d[0] * l1, d[1] * l1, d[2] * l1])) <= 1e-6);
        // too near: folded to |l1 − l2| along d
        let lo = (l1 - l2).abs();
        let t = add(a, [d[0] * lo / far, d[1] * lo / far, d[2] * lo / far]);
        let (qu, ql) = two_bone_ik(a, b, c, t, pole).unwrap();
        let (_, c2) = apply(a, b, c, qu, ql);
        let want = add(a, [d[0] * lo, d[1] * lo, d[2] * lo]);
        prop_assert!(dist(c2, want) <= 1e-9 * (1.0 + l1 + l2), "{}", dist(c2, want));
    }

    #[test]
    fn the_current_end_as_target_with_the_knees_side_is_the_identity((a, b, c) in chain()) {
        let d = unit(sub(c, a));
        let side = sub(sub(b, a), [d[0] * dot(sub(b, a), d), d[1] * dot(sub(b, a), d), d[2] * dot(sub(b, a), d)]);
        prop_assume!(norm(side) > 1e-3);
        let (qu, ql) = two_bone_ik(a, b, c, c, side).unwrap();
        prop_assert!(quat::angle_between(qu, quat::IDENTITY) <= 1e-7, "{:?}", qu);
        prop_assert!(quat::angle_between(ql, quat::IDENTITY) <= 1e-7, "{:?}", ql);
    }

    #[test]
    fn f32_storage_is_the_f64_answer_rounded((a, b, c) in chain(), t in point(), pole in dir()) {
        let r = |v: V| [v[0] as f32 as f64, v[1] as f32 as f64, v[2] as f32 as f64];
        let (a, b, c, t, pole) = (r(a), r(b), r(c), r(t), r(pole));
        prop_assume!(dist(a, b) > 0.0 && dist(b, c) > 0.0);
        let f = |v: V| [[v[0] as f32, v[1] as f32, v[2] as f32]];
        let (mut u32_, mut l32) = ([[0f32; 4]], [[0f32; 4]]);
        two_bone_ik_into::<f32>(&mut u32_, &mut l32, &f(a), &f(b), &f(c), &f(t), &f(pole)).unwrap();
        let (qu, ql) = two_bone_ik(a, b, c, t, pole).unwrap();
        for k in 0..4 {
            prop_assert_eq!(u32_[0][k], qu[k] as f32);
            prop_assert_eq!(l32[0][k], ql[k] as f32);
        }
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn degenerate_chains_give_unit_rotations_and_keep_lengths(
        a in point(), u in dir(), l1 in 0.1f64..2.0, l2 in 0.1f64..2.0, f in 0.0f64..3.0,
        back in any::<bool>(), pole in dir(), which in 0usize..3,
    ) {
        // a straight (or folded-back) chain along u
        let uh = unit(u);
        let b = add(a, [uh[0] * l1, uh[1] * l1, uh[2] * l1]);
        let s = if back { -l2 } else { l2 };
        let c = add(b, [uh[0] * s, uh[1] * s, uh[2] * s]);
        // the target on the root, along the chain, or anywhere; the pole along the target line
        let t = match which {
            0 => a,
            1 => add(a, [uh[0] * f, uh[1] * f, uh[2] * f]),
            _ => add(a, pole),
        };
        let p = if which == 2 { pole } else { u };
        let (qu, ql) = two_bone_ik(a, b, c, t, p).unwrap();
        prop_assert!(is_unit(qu) && is_unit(ql), "{:?} {:?}", qu, ql);
        let (b2, c2) = apply(a, b, c, qu, ql);
        prop_assert!((dist(a, b2) - l1).abs() <= 1e-12 * (1.0 + l1));
        prop_assert!((dist(b2, c2) - l2).abs() <= 1e-12 * (1.0 + l2));
        // the end as near the target as the lengths allow
        let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
        let want = dist(a, t).clamp(lo, hi);
        prop_assert!((dist(a, c2) - want).abs() <= 1e-9, "{} vs {}", dist(a, c2), want);
        if dist(a, t) > 0.0 {
            prop_assert!((dist(c2, t) - (dist(a, t) - want).abs()).abs() <= 1e-9);
        }
    }
}

#[test]
fn a_known_answer_bends_a_straight_leg_towards_the_pole() {
    // a leg hanging straight down, lengths 1 and 1; target 2·sin 60° below the hip: the
    // knee at 30° from the vertical, forward (+z), the shin at 30° back the other way
    let (a, b, c) = ([0.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]);
    let h = 2.0 * (60f64).to_radians().sin();
    let t = [0.0, 2.0 - h, 0.0];
    let (qu, ql) = two_bone_ik(a, b, c, t, [0.0, 0.0, 1.0]).unwrap();
    let (b2, c2) = apply(a, b, c, qu, ql);
    let s = (30f64).to_radians();
    assert!(dist(b2, [0.0, 2.0 - s.cos(), s.sin()]) <= 1e-15, "{b2:?}");
    assert!(dist(c2, t) <= 1e-15, "{c2:?}");
    // the thigh turned 30° about x (forward), the shin −30° about x
    let want_u = [(-s / 2.0).sin(), 0.0, 0.0, (s / 2.0).cos()];
    let want_l = [(s / 2.0).sin(), 0.0, 0.0, (s / 2.0).cos()];
    assert!(quat::angle_between(qu, want_u) <= 1e-15, "{qu:?}");
    assert!(quat::angle_between(ql, want_l) <= 1e-15, "{ql:?}");
}

#[test]
fn degenerate_chains_are_finite() {
    let (a, b, c) = ([0.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]);
    let ok = |(qu, ql): (Quat, Quat)| is_unit(qu) && is_unit(ql);
    // straight leg, the pole along the leg: a fixed perpendicular (deterministic)
    let r1 = two_bone_ik(a, b, c, [0.0, 0.5, 0.0], [0.0, 1.0, 0.0]).unwrap();
    assert!(ok(r1));
    assert_eq!(
        r1,
        two_bone_ik(a, b, c, [0.0, 0.5, 0.0], [0.0, 1.0, 0.0]).unwrap()
    );
    let (b2, c2) = apply(a, b, c, r1.0, r1.1);
    assert!(dist(c2, [0.0, 0.5, 0.0]) <= 1e-12 && (dist(a, b2) - 1.0).abs() <= 1e-15);
    // the zero pole: the knee keeps its current side
    let bent = [0.0, 1.0, 0.3];
    let (qu, ql) = two_bone_ik(a, bent, c, [0.0, 0.5, 0.0], [0.0; 3]).unwrap();
    let (b2, c2) = apply(a, bent, c, qu, ql);
    assert!(b2[2] > 0.0 && dist(c2, [0.0, 0.5, 0.0]) <= 1e-12);
    // target on the root: folded along the current end's direction (equal lengths: on the root)
    let (qu, ql) = two_bone_ik(a, b, c, a, [0.0, 0.0, 1.0]).unwrap();
    assert!(is_unit(qu) && is_unit(ql));
    let (_, c2) = apply(a, b, c, qu, ql);
    assert!(dist(c2, a) <= 1e-12, "{c2:?}");
    // target on the root with unequal lengths: |l1 − l2| along the end's old direction
    let c3 = [0.0, 0.5, 0.0];
    let (qu, ql) = two_bone_ik(a, b, c3, a, [0.0, 0.0, 1.0]).unwrap();
    let (_, c2) = apply(a, b, c3, qu, ql);
    assert!(dist(c2, [0.0, 1.5, 0.0]) <= 1e-12, "{c2:?}");
    // the end on the root already, target on the root
    let (qu, ql) = two_bone_ik(a, b, a, a, [1.0, 0.0, 0.0]).unwrap();
    assert!(is_unit(qu) && is_unit(ql));
    // the leg folded back onto itself, target far: stretched
    let (qu, ql) = two_bone_ik(a, b, a, [0.0, -9.0, 0.0], [0.0, 0.0, 1.0]).unwrap();
    let (_, c2) = apply(a, b, a, qu, ql);
    assert!(dist(c2, [0.0, 0.0, 0.0]) <= 1e-12, "{c2:?}");
    // zero-length bones: None
    assert!(two_bone_ik(a, a, c, c, [0.0, 0.0, 1.0]).is_none());
    assert!(two_bone_ik(a, b, b, c, [0.0, 0.0, 1.0]).is_none());
}

#[test]
fn the_batch_kernel_names_bad_items() {
    let a = [[0.0f64, 2.0, 0.0]];
    let b = [[0.0, 1.0, 0.0], [0.0, 2.0, 0.0]];
    let c = [[0.0f64, 0.0, 0.0]];
    let t = [[0.0f64, 0.5, 0.0]];
    let p = [[0.0f64, 0.0, 1.0]];
    let (mut u, mut l) = ([[0.0; 4]; 2], [[0.0; 4]; 2]);
    match two_bone_ik_into::<f64>(&mut u, &mut l, &a, &b, &c, &t, &p) {
        Err(CoreError::Degenerate {
            arg: "mid",
            index: 1,
            ..
        }) => {}
        e => panic!("{e:?}"),
    }
    let bad = [[0.0, 0.5, 0.0], [f64::NAN, 0.0, 0.0]];
    match two_bone_ik_into::<f64>(&mut u, &mut l, &a, &b[..1], &c, &bad, &p) {
        Err(CoreError::NonFinite {
            arg: "target",
            index: 1,
        }) => {}
        e => panic!("{e:?}"),
    }
    let mut l1 = [[0.0; 4]; 1];
    assert!(matches!(
        two_bone_ik_into::<f64>(&mut u, &mut l1, &a, &b[..1], &c, &t, &p),
        Err(CoreError::Length { arg: "lower", .. })
    ));
    // broadcasting: two items from one chain and two targets
    let tt = [[0.0, 0.5, 0.0], [0.0, 1.0, 0.5]];
    two_bone_ik_into::<f64>(&mut u, &mut l, &a, &b[..1], &c, &tt, &p).unwrap();
    for i in 0..2 {
        let (_, c2) = apply(a[0], b[0], c[0], u[i], l[i]);
        assert!(dist(c2, tt[i]) <= 1e-12);
    }
}
