//! The C2 rotation spline (`Method::RotationSpline`): interpolation of the keys, C2 at every
//! interior key (one-sided exact angular accelerations agree), also with steps near π and at a
//! cyclic seam; scipy's end conditions; construction errors.

mod support;

use proptest::prelude::*;
use slerp_core::track::{Extrapolate, Method, Track};
use support::*;

/// Keys whose steps have angles in `[lo, hi]` (random axes), times with steps in [0.3, 2].
fn keys(k: usize, seed: u64, lo: f64, hi: f64) -> (Vec<f64>, Vec<Quat>) {
    let mut s = seed;
    let mut r = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut q = vec![IDENTITY];
    let mut t = vec![0.0];
    for i in 1..k {
        let ax = quat::normalize([2.0 * r() - 1.0, 2.0 * r() - 1.0, 2.0 * r() - 1.0, 0.0]);
        let ang = lo + (hi - lo) * r();
        let (sn, c) = (0.5 * ang).sin_cos();
        let step = [ax[0] * sn, ax[1] * sn, ax[2] * sn, c];
        q.push(quat::normalize(quat::mul(q[i - 1], step)));
        t.push(t[i - 1] + 0.3 + 1.7 * r());
    }
    (t, q)
}

fn rates(tr: &Track, t: &[f64]) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let mut w = vec![[0.0; 3]; t.len()];
    let mut a = vec![[0.0; 3]; t.len()];
    tr.angular_into(&mut w, Some(&mut a), t).unwrap();
    (w, a)
}

fn rel(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
    let n = (0..3).map(|k| a[k].powi(2)).sum::<f64>().sqrt();
    d / n.max(1.0)
}

/// One-sided angular velocity and acceleration at every interior key (t_k ± 1e-9) agree.
fn check_c2(tr: &Track, t: &[f64], tol: f64) {
    let mut q = Vec::new();
    for &tk in &t[1..t.len() - 1] {
        q.push(tk - 1e-9);
        q.push(tk + 1e-9);
    }
    let (w, a) = rates(tr, &q);
    for i in 0..q.len() / 2 {
        assert!(
            rel(w[2 * i], w[2 * i + 1]) < 1e-6,
            "omega jumps at key {}",
            i + 1
        );
        assert!(
            rel(a[2 * i], a[2 * i + 1]) < tol,
            "alpha jumps at key {}: {:?} vs {:?}",
            i + 1,
            a[2 * i],
            a[2 * i + 1]
        );
    }
}

#[test]
fn interpolates_the_keys_and_is_c2() {
    let (t, q) = keys(40, 7, 0.5, 1.5);
    let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Error, None).unwrap();
    let mut out = vec![[0.0; 4]; t.len()];
    tr.eval_into(&mut out, &t).unwrap();
    for (o, k) in out.iter().zip(tr.keys()) {
        assert!(quat::angle_between(*o, *k) < 1e-12);
    }
    // just before each key the curve reaches it (continuity, no sign jump)
    let before: Vec<f64> = t[1..].iter().map(|x| x - 1e-12).collect();
    let mut ob = vec![[0.0; 4]; before.len()];
    tr.eval_into(&mut ob, &before).unwrap();
    for (o, k) in ob.iter().zip(&tr.keys()[1..]) {
        assert!(quat::dot(*o, *k) > 1.0 - 1e-9);
    }
    check_c2(&tr, &t, 1e-6);
}

#[test]
fn c2_with_steps_near_pi() {
    let (t, q) = keys(30, 11, 2.9, 3.1);
    let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Error, None).unwrap();
    check_c2(&tr, &t, 1e-6);
}

#[test]
fn end_conditions_are_scipys() {
    // the body rate at each end is the end step's rotation vector over its duration
    let (t, q) = keys(6, 3, 0.5, 1.5);
    let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Error, None).unwrap();
    let (w, _) = rates(&tr, &[t[0], t[5]]);
    for (i, (a, b)) in [(0, 1), (4, 5)].into_iter().enumerate() {
        let step = quat::mul(quat::conj(tr.keys()[a]), tr.keys()[b]);
        let l = quat::log(step);
        let h = t[b] - t[a];
        // world frame: R v/h with v in the frame of either end key (v is its own rotation's axis)
        let v = quat::mul(
            quat::mul(
                tr.keys()[a],
                [2.0 * l[0] / h, 2.0 * l[1] / h, 2.0 * l[2] / h, 0.0],
            ),
            quat::conj(tr.keys()[a]),
        );
        assert!(
            rel(w[i], [v[0], v[1], v[2]]) < 1e-12,
            "{:?} vs {:?}",
            w[i],
            v
        );
    }
}

#[test]
fn two_keys_is_constant_rate() {
    let (t, q) = keys(2, 5, 1.0, 1.0);
    let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Error, None).unwrap();
    let mid = [0.25 * t[1], 0.5 * t[1], 0.75 * t[1]];
    let (w, a) = rates(&tr, &mid);
    for i in 0..3 {
        assert!(rel(w[i], w[0]) < 1e-12);
        assert!(a[i].iter().all(|x| x.abs() < 1e-12));
    }
}

#[test]
fn cyclic_seam_is_c2() {
    let (mut t, mut q) = keys(12, 21, 0.5, 2.5);
    t.push(t[11] + 0.8);
    q.push(q[0]);
    let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Cycle, None).unwrap();
    check_c2(&tr, &t, 1e-6);
    let (t0, tl) = (t[0], t[12]);
    let (w, a) = rates(&tr, &[t0 - 1e-9, t0 + 1e-9, tl - 1e-9]);
    assert!(rel(w[0], w[1]) < 1e-6);
    assert!(rel(a[0], a[1]) < 1e-6, "{:?} vs {:?}", a[0], a[1]);
    assert!(rel(a[2], a[1]) < 1e-6);
}

#[test]
fn cyclic_with_two_and_three_keys() {
    for extra in 1..3 {
        let (mut t, mut q) = keys(extra, 4, 1.0, 2.0);
        t.push(t[extra - 1] + 1.3);
        q.push(q[0]);
        let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Cycle, None).unwrap();
        let (t0, tl) = (t[0], *t.last().unwrap());
        let (w, a) = rates(&tr, &[t0 + 1e-9, tl - 1e-9]);
        assert!(rel(w[0], w[1]) < 1e-6);
        assert!(rel(a[0], a[1]) < 1e-6);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn c2_for_any_keys(seed in 0u64..1_000_000, k in 3usize..20, hi in 0.1f64..3.1) {
        let (t, q) = keys(k, seed, 0.0, hi);
        let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Error, None).unwrap();
        check_c2(&tr, &t, 1e-6);
    }
}

#[test]
fn the_c2_check_discriminates_squad_is_only_c1() {
    let (t, q) = keys(10, 7, 0.5, 1.5);
    let tr = Track::new(&t, &q, Method::Squad, Extrapolate::Error, None).unwrap();
    let r = std::panic::catch_unwind(|| check_c2(&tr, &t, 1e-6));
    assert!(
        r.is_err(),
        "squad's angular acceleration should jump at keys"
    );
}

#[test]
fn simd_path_agrees_with_the_jets_and_far_extension_is_unit() {
    let (t, q) = keys(9, 13, 0.5, 2.0);
    let tr = Track::new(&t, &q, Method::RotationSpline, Extrapolate::Extend, None).unwrap();
    let (t0, tl) = (t[0], t[8]);
    let ts: Vec<f64> = (0..997)
        .map(|i| t0 - 2.0 + (tl - t0 + 4.0) * i as f64 / 996.0)
        .chain([-1e7, 1e9, 1e30])
        .collect();
    let mut out = vec![[0.0; 4]; ts.len()];
    tr.eval_into(&mut out, &ts).unwrap();
    for o in &out {
        assert!((quat::dot(*o, *o) - 1.0).abs() < 1e-12);
    }
    // where the cubic's angle overflows: a typed error, not NaN
    let mut one = [[0.0; 4]];
    assert!(matches!(
        tr.eval_into(&mut one, &[1e300]),
        Err(slerp_core::error::CoreError::Times { .. })
    ));
    // integrate the exact angular velocity from the SIMD values: a short step forward agrees
    let (w, _) = rates(&tr, &ts[..997]);
    let dt = 1e-7;
    let later: Vec<f64> = ts[..997].iter().map(|x| x + dt).collect();
    let mut o2 = vec![[0.0; 4]; later.len()];
    tr.eval_into(&mut o2, &later).unwrap();
    for i in 0..997 {
        let dq = quat::mul(o2[i], quat::conj(out[i]));
        let l = quat::log(dq);
        let est = [2.0 * l[0] / dt, 2.0 * l[1] / dt, 2.0 * l[2] / dt];
        assert!(rel(est, w[i]) < 1e-5, "{i}: {est:?} vs {:?}", w[i]);
    }
}
