//! Keyframe tracks (`track::Track`): the SIMD path against the scalar curve, cursor order,
//! f32 storage, glTF's cubic spline against Hermite written out here, extrapolation modes, and
//! far extrapolation (a unit quaternion or a typed error at any finite t).

mod support;

use slerp_core::controls::Placement;
use slerp_core::track::{Extrapolate, Method, Track};
use support::*;

fn walk(k: usize, seed: u64) -> (Vec<f64>, Vec<Quat>) {
    let mut s = seed;
    let mut r = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut keys = vec![IDENTITY];
    let mut times = vec![0.0];
    for i in 1..k {
        let step = quat::normalize([0.4 * r(), 0.4 * r(), 0.4 * r(), 1.0]);
        keys.push(quat::normalize(quat::mul(keys[i - 1], step)));
        times.push(times[i - 1] + 0.5 + 0.5 * (r() + 1.0));
    }
    (times, keys)
}

fn tangents(k: usize, seed: u64) -> (Vec<Quat>, Vec<Quat>) {
    let (_, a) = walk(k, seed + 1);
    let (_, b) = walk(k, seed + 2);
    let sc = |v: Vec<Quat>| v.into_iter().map(|q| quat::scale(q, 0.3)).collect();
    (sc(a), sc(b))
}

fn eval(tr: &Track, t: &[f64]) -> Vec<Quat> {
    let mut out = vec![[0.0; 4]; t.len()];
    tr.eval_into(&mut out, t).unwrap();
    out
}

fn methods() -> Vec<Method> {
    vec![
        Method::Step,
        Method::Nlerp,
        Method::Slerp,
        Method::Squad,
        Method::Bezier(Placement::Third),
        Method::Bezier(Placement::Literal),
        Method::LinEuler(euler::EulerSeq::parse("ZYX").unwrap()),
        Method::LinMat,
        Method::CubicSpline,
    ]
}

fn build(method: Method, times: &[f64], keys: &[Quat], ex: Extrapolate) -> Track {
    if method == Method::CubicSpline {
        let (a, b) = tangents(keys.len(), 7);
        Track::with_tangents(times, keys, method, ex, None, Some((&a, &b))).unwrap()
    } else {
        Track::new(times, keys, method, ex, None).unwrap()
    }
}

/// glTF 2.0 Appendix C, written out.
fn hermite(times: &[f64], v: &[Quat], a: &[Quat], b: &[Quat], t: f64) -> Quat {
    let k = times.len();
    let i = (times.partition_point(|&x| x <= t).max(1) - 1).min(k - 2);
    let td = times[i + 1] - times[i];
    let u = (t - times[i]) / td;
    let p: Quat = std::array::from_fn(|c| {
        (2.0 * u * u * u - 3.0 * u * u + 1.0) * v[i][c]
            + td * (u * u * u - 2.0 * u * u + u) * b[i][c]
            + (-2.0 * u * u * u + 3.0 * u * u) * v[i + 1][c]
            + td * (u * u * u - u * u) * a[i + 1][c]
    });
    quat::normalize(p)
}

proptest! {
    #![proptest_config(config())]

    /// The blocks of the SIMD path, the cursor and the order of the queries do not change a
    /// value: sorted, reversed and one-at-a-time evaluation agree bit for bit.
    #[test]
    fn test_track_order_and_blocks_do_not_change_values(seed in 0u64..1000, m in 1usize..40) {
        let (times, keys) = walk(6, seed);
        let tl = times[5];
        let ts: Vec<f64> = (0..m).map(|i| tl * i as f64 / m as f64).collect();
        for method in methods() {
            let tr = build(method, &times, &keys, Extrapolate::Error);
            let all = eval(&tr, &ts);
            let rev: Vec<f64> = ts.iter().rev().copied().collect();
            let mut back = eval(&tr, &rev);
            back.reverse();
            prop_assert_eq!(&all, &back);
            for (i, &t) in ts.iter().enumerate() {
                prop_assert_eq!(eval(&tr, &[t])[0], all[i]);
            }
        }
    }

    /// glTF's cubic spline is the Hermite curve of its keys and tangents, normalised.
    #[test]
    fn test_cubicspline_is_hermite_then_normalise(seed in 0u64..1000, t in -1.0f64..1.0) {
        let (times, keys) = walk(5, seed);
        let (a, b) = tangents(5, seed);
        let tr = Track::with_tangents(
            &times, &keys, Method::CubicSpline, Extrapolate::Extend, None, Some((&a, &b)),
        ).unwrap();
        let tq = times[0] + (t + 0.5) / 2.0 * (times[4] - times[0]) * 1.5;
        let got = eval(&tr, &[tq])[0];
        let want = hermite(&times, &keys, &a, &b, tq);
        prop_assert!(max_abs_diff(&got, &want) < 1e-14, "{:?} vs {:?}", got, want);
    }

    /// Far extrapolation: a unit quaternion or a typed error, for every method and t.
    #[test]
    fn test_extend_is_unit_or_times_error(seed in 0u64..100, e in 0.0f64..308.0, neg in any::<bool>()) {
        let (times, keys) = walk(4, seed);
        let t = if neg { -(10f64.powf(e)) } else { 10f64.powf(e) };
        for method in methods() {
            let tr = build(method, &times, &keys, Extrapolate::Extend);
            let mut out = [[0.0; 4]];
            match tr.eval_into(&mut out, &[t]) {
                Ok(()) => prop_assert!((quat::norm(out[0]) - 1.0).abs() < 1e-12, "{:?} {}", method, t),
                Err(CoreError::Times { .. }) => {}
                Err(e) => prop_assert!(false, "{:?} at {}: {}", method, t, e),
            }
            let mut w = [[0.0; 3]];
            match tr.angular_into(&mut w, None, &[t]) {
                Ok(()) => prop_assert!(w[0].iter().all(|x| x.is_finite())),
                Err(CoreError::Times { .. }) => {}
                Err(e) => prop_assert!(false, "{:?} at {}: {}", method, t, e),
            }
        }
    }
}

#[test]
fn test_cubicspline_keys_exact_and_not_aligned() {
    let (times, mut keys) = walk(4, 3);
    keys[2] = quat::neg(keys[2]);
    let (a, b) = tangents(4, 3);
    let tr = Track::with_tangents(
        &times,
        &keys,
        Method::CubicSpline,
        Extrapolate::Error,
        None,
        Some((&a, &b)),
    )
    .unwrap();
    assert_eq!(tr.keys(), &keys[..]);
    assert_eq!(eval(&tr, &times), keys);
    assert_eq!(tr.tangents(), Some((&a[..], &b[..])));
}

#[test]
fn test_cubicspline_cycle_and_clamp() {
    let (times, mut keys) = walk(4, 5);
    keys[3] = keys[0];
    let (a, b) = tangents(4, 5);
    let mk = |ex| {
        Track::with_tangents(&times, &keys, Method::CubicSpline, ex, None, Some((&a, &b))).unwrap()
    };
    let period = times[3] - times[0];
    let cyc = mk(Extrapolate::Cycle);
    let t = [0.3, 1.1, times[3] - 0.2];
    let shifted: Vec<f64> = t.iter().map(|x| x + 3.0 * period).collect();
    let (p, q) = (eval(&cyc, &t), eval(&cyc, &shifted));
    for (x, y) in p.iter().zip(&q) {
        assert!(max_abs_diff(x, y) < 1e-13);
    }
    let cl = mk(Extrapolate::Clamp);
    assert_eq!(eval(&cl, &[-5.0, 50.0]), vec![keys[0], keys[3]]);
    let mut w = [[1.0; 3]; 2];
    let mut al = [[1.0; 3]; 2];
    cl.angular_into(&mut w, Some(&mut al), &[-5.0, 50.0])
        .unwrap();
    assert_eq!(w, [[0.0; 3]; 2]);
    assert_eq!(al, [[0.0; 3]; 2]);
}

#[test]
fn test_cubicspline_through_zero_is_degenerate() {
    let keys = [IDENTITY, quat::neg(IDENTITY)];
    let z = [[0.0; 4]; 2];
    let tr = Track::with_tangents(
        &[0.0, 1.0],
        &keys,
        Method::CubicSpline,
        Extrapolate::Error,
        None,
        Some((&z, &z)),
    )
    .unwrap();
    let mut out = [[0.0; 4]; 3];
    let e = tr.eval_into(&mut out, &[0.1, 0.2, 0.5]).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Degenerate {
                arg: "t",
                index: 2,
                ..
            }
        ),
        "{e}"
    );
    let mut w = [[0.0; 3]];
    let e = tr.angular_into(&mut w, None, &[0.5]).unwrap_err();
    assert!(matches!(e, CoreError::Degenerate { .. }));
}

#[test]
fn test_tangents_only_with_cubicspline() {
    let (times, keys) = walk(3, 1);
    let (a, b) = tangents(3, 1);
    let e = Track::with_tangents(
        &times,
        &keys,
        Method::Slerp,
        Extrapolate::Error,
        None,
        Some((&a, &b)),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("only used by method 'cubicspline'"),
        "{e}"
    );
    let e = Track::new(&times, &keys, Method::CubicSpline, Extrapolate::Error, None).unwrap_err();
    assert!(
        e.to_string().contains("needed by method 'cubicspline'"),
        "{e}"
    );
    let mut bad = a.clone();
    bad[1][2] = f64::NAN;
    let e = Track::with_tangents(
        &times,
        &keys,
        Method::CubicSpline,
        Extrapolate::Error,
        None,
        Some((&bad, &b)),
    )
    .unwrap_err();
    assert_eq!(
        e,
        CoreError::NonFinite {
            arg: "in_tangents",
            index: 1
        }
    );
}

#[test]
fn test_track_f32_storage_rounds_the_f64_result() {
    let (times, keys) = walk(5, 11);
    let ts: Vec<f64> = (0..50).map(|i| times[4] * i as f64 / 50.0).collect();
    let ts32: Vec<f32> = ts.iter().map(|&t| t as f32).collect();
    for method in methods() {
        let tr = build(method, &times, &keys, Extrapolate::Error);
        let mut o32 = vec![[0.0f32; 4]; ts.len()];
        tr.eval_into(&mut o32, &ts32).unwrap();
        let wide: Vec<f64> = ts32.iter().map(|&t| t as f64).collect();
        let o64 = eval(&tr, &wide);
        for (a, b) in o32.iter().zip(&o64) {
            let a: Quat = a.map(|x| x as f64);
            assert!(max_abs_diff(&a, b) <= 6e-8, "{method:?}");
        }
    }
}

#[test]
fn test_names_parse_round_trip() {
    for &n in Method::NAMES {
        let m = Method::parse(
            n,
            None,
            (n == "lin_euler").then(|| euler::EulerSeq::parse("XYZ").unwrap()),
        )
        .unwrap();
        assert_eq!(m.name(), n);
    }
    for &n in Extrapolate::NAMES {
        Extrapolate::parse(n).unwrap();
    }
    let e = Method::parse("sqad", None, None).unwrap_err().to_string();
    for n in Method::NAMES {
        assert!(e.contains(&format!("'{n}'")), "{e}");
    }
}

/// lin_mat extrapolated as far as f64 goes (the failing case proptest found: seed 36,
/// t = −7.5e307): the blend is scaled before the eigen-solve, so it does not overflow into a
/// spurious "no unique nearest rotation"; the value is unit and the angular velocity finite.
#[test]
fn test_lin_mat_extend_far_does_not_overflow() {
    let (times, keys) = walk(4, 36);
    let tr = build(Method::LinMat, &times, &keys, Extrapolate::Extend);
    for t in [-7.5e307, -1e300, -1e20, 1e20, 1e300, 1.7e308] {
        let mut out = [[0.0; 4]];
        tr.eval_into(&mut out, &[t]).unwrap();
        assert!(
            (quat::norm(out[0]) - 1.0).abs() < 1e-12,
            "{t}: {:?}",
            out[0]
        );
        let mut w = [[0.0; 3]];
        tr.angular_into(&mut w, None, &[t]).unwrap();
        assert!(w[0].iter().all(|x| x.is_finite()), "{t}: {:?}", w[0]);
    }
}

/// Unsorted queries (which make the cursor build its bucket grid after a few misses) give the
/// same bits as the same queries sorted and as each query alone, for every method: on keys
/// with uneven spacing (a dense cluster of keys within one bucket, long gaps), at the keys
/// exactly, next to them, and outside the range (clamp and extend).
#[test]
fn test_unsorted_queries_are_bit_identical_to_sorted() {
    let (mut times, keys) = walk(300, 11);
    // a cluster of 60 keys in a hundredth of one segment, then the rest shifted on
    for i in 101..161 {
        times[i] = times[100] + (i - 100) as f64 * 1e-4;
    }
    for i in 161..300 {
        times[i] = times[160] + (i - 160) as f64 * 0.7;
    }
    let (t0, tl) = (times[0], times[299]);
    let mut q: Vec<f64> = Vec::new();
    for (i, &t) in times.iter().enumerate() {
        q.push(t);
        q.push(f64::from_bits(t.to_bits() + 1));
        if i > 0 {
            q.push(f64::from_bits(t.to_bits() - 1));
            q.push(0.5 * (t + times[i - 1]));
        }
    }
    let mut s = 5u64;
    for _ in 0..3000 {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        q.push(t0 - 2.0 + u * (tl - t0 + 4.0));
    }
    q.sort_by(f64::total_cmp);
    // a fixed shuffle
    let mut perm: Vec<usize> = (0..q.len()).collect();
    for i in (1..perm.len()).rev() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        perm.swap(i, (s >> 33) as usize % (i + 1));
    }
    let qu: Vec<f64> = perm.iter().map(|&i| q[i]).collect();
    let mut ms = methods();
    ms.push(Method::RotationSpline);
    for ex in [Extrapolate::Clamp, Extrapolate::Extend] {
        for &m in &ms {
            let tr = build(m, &times, &keys, ex);
            let sorted = eval(&tr, &q);
            let unsorted = eval(&tr, &qu);
            for (k, &i) in perm.iter().enumerate() {
                assert!(
                    sorted[i].map(f64::to_bits) == unsorted[k].map(f64::to_bits),
                    "{m:?} {ex:?} t = {}",
                    q[i]
                );
            }
            for &i in perm.iter().step_by(37) {
                let one = eval(&tr, &q[i..i + 1]);
                assert!(
                    one[0].map(f64::to_bits) == sorted[i].map(f64::to_bits),
                    "{m:?} {}",
                    q[i]
                );
            }
        }
    }
}
