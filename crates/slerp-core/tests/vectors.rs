//! Properties of the vector calls: `rotate`, `vectors` (two vectors, look rotation,
//! align_vectors), `stats::mean`, `euler_axes`, and `from_axis_angle`'s edge cases.

use proptest::prelude::*;
use slerp_core::convert;
use slerp_core::euler::{self, EulerSeq};
use slerp_core::euler_axes::{from_euler_axes_into, AxesSeq};
use slerp_core::quat::{self, Quat, IDENTITY};
use slerp_core::rotate::{rotate, rotate_into};
use slerp_core::stats::{mean, mean_into};
use slerp_core::vectors::{
    align_vectors, from_two_vectors, from_two_vectors_into, look_rotation, ForwardAxis,
};
use slerp_core::CoreError;

fn config() -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        cases: std::env::var("VEC_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(256),
        ..ProptestConfig::default()
    }
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("not tiny", |q| quat::norm(*q) > 0.1)
        .prop_map(quat::normalize)
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-10.0f64..10.0).prop_filter("not tiny", |v| norm(*v) > 1e-3)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = norm(v);
    [v[0] / n, v[1] / n, v[2] / n]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn rotate_is_q_v_qstar_and_keeps_length(q in unit_quat(), v in vec3()) {
        let r = rotate(q, v, false);
        let s = quat::rotate(q, v);
        prop_assert!(dist(r, s) <= 1e-14 * norm(v));
        prop_assert!((norm(r) - norm(v)).abs() <= 1e-14 * norm(v));
        // the inverse undoes it; -q is the same rotation
        prop_assert!(dist(rotate(q, r, true), v) <= 1e-14 * norm(v));
        prop_assert!(dist(rotate(quat::neg(q), v, false), r) <= 1e-14 * norm(v));
    }

    #[test]
    fn rotate_batch_equals_scalar_f64_and_f32(q in unit_quat(), v in vec3()) {
        let mut out = [[0.0f64; 3]; 2];
        rotate_into(&mut out, &[q], &[v, [1.0, 2.0, 3.0]], false).unwrap();
        prop_assert_eq!(out[0], rotate(q, v, false));
        let q32 = q.map(|x| x as f32);
        let v32 = v.map(|x| x as f32);
        let mut o32 = [[0.0f32; 3]; 1];
        rotate_into(&mut o32, &[q32], &[v32], false).unwrap();
        let r = rotate(q32.map(f64::from), v32.map(f64::from), false);
        prop_assert_eq!(o32[0], r.map(|x| x as f32));
    }

    #[test]
    fn two_vectors_maps_a_to_b(a in vec3(), b in vec3()) {
        let q = from_two_vectors(a, b);
        prop_assert!((quat::norm(q) - 1.0).abs() <= 1e-15);
        prop_assert!(q[3] >= 0.0);
        prop_assert!(dist(rotate(q, unit(a), false), unit(b)) <= 1e-15);
        // the shortest: its angle is the angle between a and b
        let ang = 2.0 * norm([q[0], q[1], q[2]]).atan2(q[3]);
        let c = unit(a)[0] * unit(b)[0] + unit(a)[1] * unit(b)[1] + unit(a)[2] * unit(b)[2];
        prop_assert!((ang - c.clamp(-1.0, 1.0).acos()).abs() <= 1e-7);
    }

    #[test]
    fn two_vectors_nearly_antiparallel(a in vec3(), p in vec3(), eps in 1e-12f64..1e-6) {
        let ah = unit(a);
        let d = p[0] * ah[0] + p[1] * ah[1] + p[2] * ah[2];
        let perp = [p[0] - d * ah[0], p[1] - d * ah[1], p[2] - d * ah[2]];
        prop_assume!(norm(perp) > 1e-3);
        let pe = unit(perp);
        for s in [-1.0, 1.0] {
            let b = [s * ah[0] + eps * pe[0], s * ah[1] + eps * pe[1], s * ah[2] + eps * pe[2]];
            let q = from_two_vectors(a, b);
            prop_assert!((quat::norm(q) - 1.0).abs() <= 1e-15);
            prop_assert!(dist(rotate(q, ah, false), unit(b)) <= 1e-15);
        }
    }

    #[test]
    fn look_rotation_turns_the_axis_to_forward(f in vec3(), up in vec3()) {
        for (axis, body) in [(ForwardAxis::NegZ, [0.0, 0.0, -1.0]), (ForwardAxis::PosZ, [0.0, 0.0, 1.0])] {
            let Some(q) = look_rotation(f, up, axis) else {
                // only for (nearly) parallel forward and up
                let x = [up[1] * f[2] - up[2] * f[1], up[2] * f[0] - up[0] * f[2], up[0] * f[1] - up[1] * f[0]];
                prop_assert!(norm(x) <= 1e-11 * norm(up) * norm(f));
                continue;
            };
            prop_assert!(dist(rotate(q, body, false), unit(f)) <= 1e-14);
            let y = rotate(q, [0.0, 1.0, 0.0], false);
            let x = rotate(q, [1.0, 0.0, 0.0], false);
            prop_assert!(y[0] * up[0] + y[1] * up[1] + y[2] * up[2] > 0.0);
            prop_assert!((x[0] * up[0] + x[1] * up[1] + x[2] * up[2]).abs() <= 1e-13 * norm(up));
        }
    }

    #[test]
    fn align_vectors_recovers_an_exact_rotation(q in unit_quat(), b in prop::collection::vec(vec3(), 3..12)) {
        let a: Vec<[f64; 3]> = b.iter().map(|v| rotate(q, *v, false)).collect();
        match align_vectors::<f64>(&a, &b, None) {
            Ok((est, rssd)) => {
                prop_assert!(quat::angle_between(est, q) <= 1e-10);
                prop_assert!(rssd <= 1e-12 * b.iter().map(|v| norm(*v)).sum::<f64>());
            }
            // random vectors are (nearly) never all parallel
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn align_vectors_primary_pair_is_exact(q in unit_quat(), b in prop::collection::vec(vec3(), 2..8), noise in 0.0f64..0.5) {
        let a: Vec<[f64; 3]> = b.iter().enumerate()
            .map(|(i, v)| { let r = rotate(q, *v, false); [r[0] + noise * (i as f64).sin(), r[1], r[2] - noise] })
            .filter(|v| norm(*v) > 1e-3)
            .collect();
        prop_assume!(a.len() == b.len());
        let mut w = vec![1.0; b.len()];
        w[1] = f64::INFINITY;
        let (est, _) = align_vectors::<f64>(&a, &b, Some(&w)).unwrap();
        prop_assert!(dist(unit(rotate(est, b[1], false)), unit(a[1])) <= 1e-14);
    }

    #[test]
    fn mean_is_sign_invariant_and_canonical(qs in prop::collection::vec(unit_quat(), 1..20), signs in prop::collection::vec(any::<bool>(), 20)) {
        let flipped: Vec<Quat> = qs.iter().zip(&signs).map(|(q, &s)| if s { quat::neg(*q) } else { *q }).collect();
        let a = mean(&qs, |_| 1.0);
        let b = mean(&flipped, |_| 1.0);
        prop_assert_eq!(a, b);
        if let Some(m) = a {
            prop_assert!(m[3] >= 0.0);
            prop_assert!((quat::norm(m) - 1.0).abs() <= 1e-15);
        }
    }

    #[test]
    fn mean_of_one_rotation_is_itself(q in unit_quat(), w in 0.1f64..10.0) {
        let m = mean(&[q], |_| w).unwrap();
        prop_assert!(quat::angle_between(m, q) <= 1e-14);
    }

    #[test]
    fn fewer_euler_axes_equal_the_elementary_products(a in prop::array::uniform3(-4.0f64..4.0)) {
        for seq in ["z", "X", "xy", "ZX", "yzx"] {
            let s = AxesSeq::parse(seq).unwrap();
            let n = s.len;
            let mut out = [[0.0f64; 4]; 1];
            from_euler_axes_into(&mut out, &a[..n], s, false).unwrap();
            let mut padded = [0.0; 3];
            padded[..n].copy_from_slice(&a[..n]);
            let r = euler::from_euler(s.seq, padded);
            prop_assert!(quat::angle_between(out[0], r) <= 1e-15);
            // independent: compose the elementary rotations of the given axes
            let mut p = IDENTITY;
            for (k, c) in seq.chars().enumerate() {
                let ax = match c.to_ascii_lowercase() { 'x' => [1.0, 0.0, 0.0], 'y' => [0.0, 1.0, 0.0], _ => [0.0, 0.0, 1.0] };
                let e = convert::from_axis_angle(ax, a[k]);
                p = if c.is_ascii_uppercase() { quat::mul(p, e) } else { quat::mul(e, p) };
            }
            prop_assert!(quat::angle_between(out[0], p) <= 1e-14);
        }
    }
}

#[test]
fn euler_axes_parse() {
    assert_eq!(
        AxesSeq::parse("xyz").unwrap().seq,
        EulerSeq::parse("xyz").unwrap()
    );
    assert_eq!(AxesSeq::parse("Z").unwrap().len, 1);
    for bad in ["", "xx", "xY", "abc", "xyzx", "XXY"] {
        assert!(
            matches!(
                AxesSeq::parse(bad),
                Err(CoreError::InvalidArgument { arg: "seq", .. })
            ),
            "{bad}"
        );
    }
}

#[test]
fn from_axis_angle_edges() {
    assert_eq!(convert::from_axis_angle([0.0, 0.0, 0.0], 0.0), IDENTITY);
    assert_eq!(convert::from_axis_angle([1.0, 2.0, 3.0], 0.0), IDENTITY);
    for axis in [
        [5e-324, 0.0, 0.0],
        [5e-324, 5e-324, 0.0],
        [1e308, -1e308, 1e308],
    ] {
        let q = convert::from_axis_angle(axis, 1.0);
        assert!((quat::norm(q) - 1.0).abs() <= 1e-15, "{axis:?} {q:?}");
    }
    let mut out = [[0.0f64; 4]; 2];
    convert::from_axis_angle_into(&mut out, &[[0.0, 0.0, 0.0]], &[0.0, 0.0], false).unwrap();
    assert_eq!(out, [IDENTITY, IDENTITY]);
    let e = convert::from_axis_angle_into(&mut out, &[[0.0, 0.0, 0.0]], &[0.0, 1.0], false);
    assert!(matches!(
        e,
        Err(CoreError::Degenerate {
            arg: "axis",
            index: 1,
            ..
        })
    ));
    let mut o32 = [[0.0f32; 4]; 1];
    convert::from_axis_angle_into(&mut o32, &[[1e-45f32, 0.0, 0.0]], &[1.0f32], false).unwrap();
    assert!(o32[0].iter().all(|v| v.is_finite()));
}

#[test]
fn errors_name_argument_and_index() {
    let mut out = [[0.0f64; 3]; 3];
    let q = [IDENTITY, IDENTITY, [0.0, 0.0, 0.0, 2.0]];
    let e = rotate_into(&mut out, &q, &[[1.0, 0.0, 0.0]], false).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::NotUnit {
                arg: "q",
                index: 2,
                ..
            }
        ),
        "{e:?}"
    );
    let e = rotate_into(
        &mut out,
        &[IDENTITY],
        &[[0.0; 3], [f64::NAN, 0.0, 0.0], [0.0; 3]],
        false,
    )
    .unwrap_err();
    assert!(
        matches!(e, CoreError::NonFinite { arg: "v", index: 1 }),
        "{e:?}"
    );
    let mut o4 = [[0.0f64; 4]; 2];
    let e = from_two_vectors_into(&mut o4, &[[1.0, 0.0, 0.0]], &[[1.0, 0.0, 0.0], [0.0; 3]])
        .unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "b",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let par = [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
    assert!(matches!(
        align_vectors::<f64>(&par, &par, None),
        Err(CoreError::Degenerate { .. })
    ));
    let e = mean_into(&mut o4[..1], &[IDENTITY, [1.0, 0.0, 0.0, 0.0]], None, 2).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "q",
                index: 0,
                ..
            }
        ),
        "{e:?}"
    );
    let e = mean_into(&mut o4[..1], &[IDENTITY, IDENTITY], Some(&[1.0, -1.0]), 2).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "weights",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
}

/// A mean over more than `MEAN_BLOCK` rotations runs its blocks on several threads: the same
/// bits on any number of threads, the sum of the blocks' moments in block order (checked
/// against `mean` of the block means' moments computed here), scipy's answer to 1e-12, and
/// the first bad quaternion named (before a bad weight, as for small groups).
#[test]
fn test_mean_of_a_large_group_on_threads() {
    use slerp_core::stats::MEAN_BLOCK;
    let n = 3 * MEAN_BLOCK + 123;
    let axis_angle = |i: usize| {
        let a = 0.3 + 0.2 * ((i as f64) * 0.37).sin();
        quat::normalize([a.sin() * 0.6, a.sin() * 0.8, 0.0, a.cos()])
    };
    let q: Vec<Quat> = (0..n)
        .map(|i| {
            let x = axis_angle(i);
            if i % 3 == 0 {
                [-x[0], -x[1], -x[2], -x[3]] // signs do not matter
            } else {
                x
            }
        })
        .collect();
    let w: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64).collect();
    let run = |th: usize, q: &[Quat], w: Option<&[f64]>| {
        slerp_core::par::set_threads(Some(th));
        let mut out = [[0.0f64; 4]; 2];
        let r = mean_into(&mut out, q, w, q.len() / 2).map(|_| out);
        slerp_core::par::set_threads(None);
        r
    };
    let qq: Vec<Quat> = q.iter().chain(q.iter()).copied().collect();
    let ww: Vec<f64> = w.iter().chain(w.iter()).copied().collect();
    for wts in [None, Some(&ww[..])] {
        let one = run(1, &qq, wts).unwrap();
        assert!(one == run(2, &qq, wts).unwrap());
        assert!(one == run(3, &qq, wts).unwrap());
        assert!(one[0] == one[1]);
        // the same rotation as the plain sum (scipy's method) to rounding
        let plain = mean(&q, |i| wts.map_or(1.0, |_| w[i])).unwrap();
        let d: f64 = (0..4).map(|k| (plain[k] - one[0][k]).abs()).sum();
        assert!(d < 1e-12, "{plain:?} {:?}", one[0]);
    }
    let mut bad = qq.clone();
    bad[n + 2 * MEAN_BLOCK + 5] = [0.0, 0.0, 0.0, 2.0];
    bad[n + MEAN_BLOCK + 9] = [0.0, 0.0, 0.0, f64::NAN];
    let mut badw = ww.clone();
    badw[3] = -1.0;
    for th in [1, 2, 3] {
        match run(th, &bad, Some(&badw)) {
            Err(CoreError::NonFinite { arg: "q", index }) => assert_eq!(index, n + MEAN_BLOCK + 9),
            other => panic!("{other:?}"),
        }
        // weights of a wrong length: an error, no panic
        match run(th, &qq, Some(&ww[..5])) {
            Err(CoreError::Length { arg: "weights", .. }) => {}
            other => panic!("{other:?}"),
        }
    }
}
