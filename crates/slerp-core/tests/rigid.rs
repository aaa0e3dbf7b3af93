//! Rigid motions as unit dual quaternions (`slerp_core::rigid`): conversions, log / exp,
//! ScLERP (endpoints, constant screw velocity, pure limits, short screw), DLB, blends,
//! validation and `RigidTrack`.

mod support;

use slerp_core::rigid::{self, Dq, RigidMethod, RigidTrack};
use slerp_core::track::Extrapolate;
use support::*;

fn translation() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-10.0f64..10.0)
}

fn motion() -> impl Strategy<Value = Dq> {
    (any_unit_quat(), translation()).prop_map(|(r, t)| rigid::from_rt(r, t))
}

fn real(a: &Dq) -> Quat {
    [a[0], a[1], a[2], a[3]]
}

/// Distance between two motions as the same rigid motion: rotation angle and translation
/// difference (q and -q agree).
fn motion_dist(a: &Dq, b: &Dq) -> (f64, f64) {
    let (ra, ta) = rigid::to_rt(a);
    let (rb, tb) = rigid::to_rt(b);
    let dt = [ta[0] - tb[0], ta[1] - tb[1], ta[2] - tb[2]];
    (
        rot_dist(ra, rb),
        (dt[0] * dt[0] + dt[1] * dt[1] + dt[2] * dt[2]).sqrt(),
    )
}

fn close(a: &Dq, b: &Dq, rot: f64, tr: f64) -> bool {
    let (r, t) = motion_dist(a, b);
    r <= rot && t <= tr
}

/// Unit dual quaternion to rounding: |r| = 1 and r·d = 0.
fn unit_err(a: &Dq) -> f64 {
    let r = real(a);
    let d = [a[4], a[5], a[6], a[7]];
    (quat::norm(r) - 1.0)
        .abs()
        .max(quat::dot(r, d).abs() / quat::norm(d).max(1.0))
}

proptest! {
    #![proptest_config(config())]

    /// (r, t) → σ → (r, t) and σ → matrix → σ, to rounding; σ is unit.
    #[test]
    fn test_round_trips(r in any_unit_quat(), t in translation()) {
        let s = rigid::from_rt(r, t);
        prop_assert!(unit_err(&s) < 1e-15);
        let (r2, t2) = rigid::to_rt(&s);
        prop_assert_eq!(r2, r);
        prop_assert!(max_abs_diff(&t2, &t) < 1e-14);
        let m = rigid::as_matrix(&s);
        prop_assert_eq!(&m[12..], &[0.0, 0.0, 0.0, 1.0]);
        let s2 = rigid::from_matrix(&m).unwrap();
        prop_assert!(close(&s, &s2, 1e-14, 1e-13));
        // the matrix maps points as the dual quaternion does
        let x = [0.3, -1.2, 2.0];
        let y = rigid::transform(&s, x, false);
        let ym = [
            m[0] * x[0] + m[1] * x[1] + m[2] * x[2] + m[3],
            m[4] * x[0] + m[5] * x[1] + m[6] * x[2] + m[7],
            m[8] * x[0] + m[9] * x[1] + m[10] * x[2] + m[11],
        ];
        prop_assert!(max_abs_diff(&y, &ym) < 1e-13);
        prop_assert!(max_abs_diff(&rigid::transform(&s, y, true), &x) < 1e-13);
    }

    /// The product composes motions (b first, then a); the conjugate inverts.
    #[test]
    fn test_product(a in motion(), b in motion()) {
        let x = [1.0, 2.0, -0.5];
        let ab = rigid::mul(&a, &b);
        let y = rigid::transform(&ab, x, false);
        let z = rigid::transform(&a, rigid::transform(&b, x, false), false);
        prop_assert!(max_abs_diff(&y, &z) < 1e-12);
        let id = rigid::mul(&a, &rigid::conj(&a));
        prop_assert!(close(&id, &rigid::IDENTITY, 1e-14, 1e-13));
    }

    /// exp(log σ) = ±σ; log(exp(a, b)) = (a, b) for |a| < π/2; exp coordinates are twice the
    /// logarithm and match the SE(3) exponential's closed form.
    #[test]
    fn test_log_exp(s in motion(), a in prop::array::uniform3(-0.9f64..0.9), b in translation()) {
        let (la, lb) = rigid::log(&s);
        prop_assert!(quat::norm([la[0], la[1], la[2], 0.0]) <= FRAC_PI_2 + 1e-15);
        prop_assert!(close(&rigid::exp(la, lb), &s, 1e-14, 1e-12));
        let (a2, b2) = rigid::log(&rigid::exp(a, b));
        prop_assert!(max_abs_diff(&a2, &a) < 1e-14, "{:?} {:?}", a2, a);
        prop_assert!(max_abs_diff(&b2, &b) < 1e-12, "{:?} {:?}", b2, b);
        let x = rigid::as_exp_coords(&s);
        prop_assert!(close(&rigid::from_exp_coords(x), &s, 1e-14, 1e-12));
        // translation of exp(ω, v) is V v with V = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²
        let w = [x[0], x[1], x[2]];
        let v = [x[3], x[4], x[5]];
        let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        if th > 1e-3 {
            let c1 = (1.0 - th.cos()) / (th * th);
            let c2 = (th - th.sin()) / (th * th * th);
            let cr = |p: [f64; 3], q: [f64; 3]| [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]];
            let wv = cr(w, v);
            let wwv = cr(w, wv);
            let tv: [f64; 3] = std::array::from_fn(|k| v[k] + c1 * wv[k] + c2 * wwv[k]);
            let (_, t) = rigid::to_rt(&s);
            prop_assert!(max_abs_diff(&tv, &t) < 1e-11, "{:?} {:?}", tv, t);
        }
    }

    /// ScLERP: exact endpoints, unit results, real part = slerp of the rotations, and a
    /// constant screw velocity (equal relative motions over equal steps).
    #[test]
    fn test_sclerp(s0 in motion(), s1 in motion(), t in 0.0f64..1.0) {
        prop_assert_eq!(rigid::sclerp(&s0, &s1, 0.0, Path::Short), s0);
        let end = rigid::path_end(&s0, &s1, Path::Short);
        prop_assert_eq!(rigid::sclerp(&s0, &s1, 1.0, Path::Short), end);
        let st = rigid::sclerp(&s0, &s1, t, Path::Short);
        prop_assert!(unit_err(&st) < 1e-14);
        let q = interp::slerp(real(&s0), real(&s1), t, Path::Short);
        prop_assert!(rot_dist(real(&st), q) < 1e-14);
        let h = 0.125;
        let steps: Vec<Dq> = (0..=8).map(|k| rigid::sclerp(&s0, &s1, k as f64 * h, Path::Short)).collect();
        let d0 = rigid::mul(&rigid::conj(&steps[0]), &steps[1]);
        for k in 1..8 {
            let dk = rigid::mul(&rigid::conj(&steps[k]), &steps[k + 1]);
            prop_assert!(close(&dk, &d0, 1e-13, 1e-12), "step {} differs", k);
        }
    }

    /// q vs −q: the short screw does not depend on the signs of the ends (as a motion).
    #[test]
    fn test_sclerp_short_screw(s0 in motion(), s1 in motion(), t in 0.0f64..1.0) {
        // at a tie (real parts orthogonal: a half-turn screw) both signs are short screws
        prop_assume!(quat::dot(real(&s0), real(&s1)).abs() > 1e-9);
        let a = rigid::sclerp(&s0, &s1, t, Path::Short);
        let b = rigid::sclerp(&s0, &rigid::neg(&s1), t, Path::Short);
        let c = rigid::sclerp(&rigid::neg(&s0), &s1, t, Path::Short);
        prop_assert!(close(&a, &b, 1e-14, 1e-12));
        prop_assert!(close(&a, &c, 1e-14, 1e-12));
        // the short screw turns by at most a half turn over the segment
        let d = rigid::mul(&rigid::conj(&s0), &rigid::path_end(&s0, &s1, Path::Short));
        prop_assert!(d[3] >= 0.0);
    }

    /// Pure limits: equal rotations move the translation linearly; rotations about the
    /// origin (zero translations) keep it zero and slerp the rotation.
    #[test]
    fn test_sclerp_pure(r in any_unit_quat(), r1 in any_unit_quat(), t0 in translation(), t1 in translation(), t in 0.0f64..1.0) {
        let a = rigid::from_rt(r, t0);
        let b = rigid::from_rt(r, t1);
        let (rr, tt) = rigid::to_rt(&rigid::sclerp(&a, &b, t, Path::Short));
        prop_assert!(rot_dist(rr, r) < 1e-15);
        let lin: [f64; 3] = std::array::from_fn(|k| (1.0 - t) * t0[k] + t * t1[k]);
        prop_assert!(max_abs_diff(&tt, &lin) < 1e-13);
        let a = rigid::from_rt(r, [0.0; 3]);
        let b = rigid::from_rt(r1, [0.0; 3]);
        let (rr, tt) = rigid::to_rt(&rigid::sclerp(&a, &b, t, Path::Short));
        prop_assert!(rot_dist(rr, interp::slerp(r, r1, t, Path::Short)) < 1e-14);
        prop_assert!(max_abs_diff(&tt, &[0.0; 3]) < 1e-15);
    }

    /// DLB: unit; the ends; ScLERP at ½; the rotation part is nlerp of the rotations.
    #[test]
    fn test_dlb(s0 in motion(), s1 in motion(), t in 0.0f64..1.0) {
        prop_assert_eq!(rigid::dlb(&s0, &s1, 0.0, Path::Short), s0);
        prop_assert_eq!(rigid::dlb(&s0, &s1, 1.0, Path::Short), rigid::path_end(&s0, &s1, Path::Short));
        let d = rigid::dlb(&s0, &s1, t, Path::Short);
        prop_assert!(unit_err(&d) < 1e-14);
        prop_assert!(rot_dist(real(&d), interp::nlerp(real(&s0), real(&s1), t, Path::Short)) < 1e-14);
        let half = rigid::dlb(&s0, &s1, 0.5, Path::Short);
        let sc = rigid::sclerp(&s0, &s1, 0.5, Path::Short);
        prop_assert!(close(&half, &sc, 1e-13, 1e-12), "{:?}", motion_dist(&half, &sc));
        // the weighted blend of the pair is the same DLB
        let b = rigid::blend(&[s0, s1], |i| if i == 0 { 1.0 - t } else { t }).unwrap();
        prop_assert!(close(&b, &d, 1e-14, 1e-12));
    }

    /// A blend ignores the signs of its items and refuses weights that sum to zero.
    #[test]
    fn test_blend(s in prop::collection::vec(motion(), 1..6), w in prop::collection::vec(0.1f64..2.0, 6)) {
        let pivot = (0..s.len()).fold(0, |p, i| if w[i] > w[p] { i } else { p });
        // no item at a sign tie with the pivot (half a turn away)
        prop_assume!(s.iter().all(|x| quat::dot(real(x), real(&s[pivot])).abs() > 1e-9));
        let b = rigid::blend(&s, |i| w[i]).unwrap();
        prop_assert!(unit_err(&b) < 1e-14);
        let flipped: Vec<Dq> = s.iter().enumerate().map(|(i, x)| if i % 2 == 1 { rigid::neg(x) } else { *x }).collect();
        let b2 = rigid::blend(&flipped, |i| w[i]).unwrap();
        prop_assert!(close(&b, &b2, 1e-14, 1e-12));
        let zero_sum = |i: usize| match i { 0 => 1.0, 1 => -1.0, _ => 0.0 };
        if s.len() >= 2 {
            prop_assert!(rigid::blend(&s, zero_sum).is_none());
        }
    }
}

#[test]
fn test_sclerp_near_identity_and_half_turn() {
    // a slide of 1 with a rotation of 1e-12 rad: still the screw (translation linear)
    let r1 = convert::from_axis_angle([0.0, 0.0, 1.0], 1e-12);
    let a = rigid::IDENTITY;
    let b = rigid::from_rt(r1, [1.0, 0.0, 0.0]);
    let (_, t) = rigid::to_rt(&rigid::sclerp(&a, &b, 0.5, Path::Short));
    assert!((t[0] - 0.5).abs() < 1e-15 && t[1].abs() < 1e-12, "{t:?}");
    // a half-turn screw about z through (1, 0, 0), sliding 2 along it: midway a quarter turn
    // about the same line, slid 1
    let rz = convert::from_axis_angle([0.0, 0.0, 1.0], PI);
    // x ↦ Rz(π)(x − c) + c + (0, 0, 2) with c = (1, 0, 0): t = c − Rz c + (0, 0, 2) = (2, 0, 2)
    let b = rigid::from_rt(rz, [2.0, 0.0, 2.0]);
    let m = rigid::sclerp(&a, &b, 0.5, Path::Short);
    let (r, t) = rigid::to_rt(&m);
    let rq = convert::from_axis_angle([0.0, 0.0, 1.0], FRAC_PI_2);
    assert!(rot_dist(r, rq) < 1e-15 || rot_dist(r, quat::conj(rq)) < 1e-15);
    // quarter turn about the line through c: t = c − R c + (0, 0, 1) = (1, ∓1, 1)
    assert!(
        (t[0] - 1.0).abs() < 1e-15
            && (t[1].abs() - 1.0).abs() < 1e-15
            && (t[2] - 1.0).abs() < 1e-15,
        "{t:?}"
    );
}

#[test]
fn test_validation() {
    let bad = [0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0];
    let e = rigid::check_unit_dq::<f64>("s", &[rigid::IDENTITY, bad]).unwrap_err();
    assert!(matches!(e, CoreError::NotUnit { index: 1, .. }), "{e:?}");
    let skew = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5];
    let e = rigid::check_unit_dq::<f64>("s", &[skew]).unwrap_err();
    assert!(matches!(e, CoreError::Degenerate { index: 0, .. }), "{e:?}");
    let nan = [f64::NAN; 8];
    assert!(matches!(
        rigid::check_unit_dq::<f64>("s", &[nan]),
        Err(CoreError::NonFinite { .. })
    ));
    // frames: reflection, singular, bad last row
    let mut m = [0.0f64; 16];
    m[0] = -1.0;
    m[5] = 1.0;
    m[10] = 1.0;
    m[15] = 1.0;
    assert!(matches!(
        rigid::check_frames("matrix", &m, 4),
        Err(CoreError::Degenerate { index: 0, .. })
    ));
    m[0] = 0.0;
    assert!(rigid::check_frames("matrix", &m, 4).is_err());
    m[0] = 1.0;
    assert!(rigid::check_frames("matrix", &m, 4).is_ok());
    m[12] = 1e-300;
    assert!(rigid::check_frames("matrix", &m, 4).is_err());
    // oriented full turn refused; weights summing to zero refused
    let full = rigid::from_rt([0.0, 0.0, 0.0, -1.0], [1.0, 0.0, 0.0]);
    let mut out = [[0.0f64; 8]; 1];
    let e = rigid::sclerp_into(
        &mut out,
        &[rigid::IDENTITY],
        &[full],
        &[0.5],
        Path::Oriented,
    )
    .unwrap_err();
    assert!(
        matches!(e, CoreError::Degenerate { arg: "s1", .. }),
        "{e:?}"
    );
    assert!(rigid::sclerp_into(&mut out, &[rigid::IDENTITY], &[full], &[0.5], Path::Short).is_ok());
    let e = rigid::blend_into(&mut out, &[rigid::IDENTITY, full], &[1.0, -1.0], 2).unwrap_err();
    assert!(
        matches!(e, CoreError::Degenerate { arg: "weights", .. }),
        "{e:?}"
    );
}

#[test]
fn test_batch_kernels_f32_f64() {
    let r = convert::from_axis_angle([1.0, 2.0, 3.0], 0.7);
    let t = [1.0, -2.0, 0.5];
    let s = rigid::from_rt(r, t);
    let mut o64 = [[0.0f64; 8]; 2];
    rigid::from_rt_into(&mut o64, &[r, IDENTITY], &[t]).unwrap();
    assert_eq!(o64[0], s);
    let mut o32 = [[0.0f32; 8]; 1];
    rigid::from_rt_into(&mut o32, &[r.map(|v| v as f32)], &[t.map(|v| v as f32)]).unwrap();
    assert!(max_abs_diff(&o32[0].map(f64::from), &s) < 1e-6);
    let mut rr = [[0.0f64; 4]; 2];
    let mut tt = [[0.0f64; 3]; 2];
    rigid::to_rt_into(&mut rr, &mut tt, &o64).unwrap();
    assert!(max_abs_diff(&tt[0], &t) < 1e-15);
    let mut m = [0.0f64; 32];
    rigid::as_matrix_into(&mut m, &o64).unwrap();
    let mut back = [[0.0f64; 8]; 2];
    rigid::from_matrix_into(&mut back, &m).unwrap();
    assert!(close(&back[0], &s, 1e-15, 1e-15));
    let mut x = [[0.0f64; 6]; 2];
    rigid::as_exp_coords_into(&mut x, &o64).unwrap();
    let mut e = [[0.0f64; 8]; 2];
    rigid::from_exp_coords_into(&mut e, &x).unwrap();
    assert!(close(&e[0], &s, 1e-15, 1e-14));
    let e = rigid::to_rt_into(&mut rr, &mut tt, &[[0.0f64; 8], s]).unwrap_err();
    assert!(matches!(
        e,
        CoreError::NotUnit {
            arg: "s",
            index: 0,
            ..
        }
    ));
}

fn keys() -> (Vec<f64>, Vec<Dq>) {
    let times = vec![0.0, 1.0, 1.5, 3.0, 3.2];
    let k = vec![
        rigid::from_rt(IDENTITY, [0.0, 0.0, 0.0]),
        rigid::from_rt(
            convert::from_axis_angle([0.0, 0.0, 1.0], 0.8),
            [1.0, 0.0, 0.5],
        ),
        rigid::from_rt(
            convert::from_axis_angle([1.0, 1.0, 0.0], 1.9),
            [1.5, 1.0, 0.0],
        ),
        // given with the other sign: the track aligns it
        rigid::neg(&rigid::from_rt(
            convert::from_axis_angle([0.0, 1.0, 0.2], 2.5),
            [0.0, 2.0, 1.0],
        )),
        rigid::from_rt(
            convert::from_axis_angle([0.0, 1.0, 0.2], 2.6),
            [0.2, 2.0, 1.1],
        ),
    ];
    (times, k)
}

/// Twist velocity (body frame, half-twist per time unit) by a central difference.
fn velocity(tr: &RigidTrack, t: f64, h: f64) -> [f64; 6] {
    let a = tr.eval(t - h, 0).unwrap();
    let b = tr.eval(t + h, 0).unwrap();
    let c = tr.eval(t, 0).unwrap();
    let (la, lb) = rigid::log(&rigid::mul(&rigid::conj(&a), &b));
    let _ = c;
    [la[0], la[1], la[2], lb[0], lb[1], lb[2]].map(|v| v / (2.0 * h))
}

#[test]
fn test_rigid_track() {
    let (times, k) = keys();
    for method in [RigidMethod::Sclerp, RigidMethod::Bezier] {
        let tr = RigidTrack::new(&times, &k, method, Extrapolate::Error).unwrap();
        for (i, &t) in times.iter().enumerate() {
            let v = tr.eval(t, 0).unwrap();
            assert!(close(&v, &k[i], 1e-15, 1e-15), "{method:?} key {i}");
        }
        assert!(matches!(
            tr.eval(3.5, 7),
            Err(CoreError::Times { index: 7, .. })
        ));
    }
    // sclerp: each segment is the ScLERP of its keys
    let tr = RigidTrack::new(&times, &k, RigidMethod::Sclerp, Extrapolate::Extend).unwrap();
    let v = tr.eval(1.25, 0).unwrap();
    assert!(close(
        &v,
        &rigid::sclerp(&k[1], &k[2], 0.5, Path::Short),
        1e-15,
        1e-14
    ));
    let v = tr.eval(-0.5, 0).unwrap();
    assert!(close(
        &v,
        &rigid::sclerp(&k[0], &k[1], -0.5, Path::Short),
        1e-15,
        1e-14
    ));
    // bezier: C1 at interior keys (velocity on both sides agree), sclerp is not
    let bz = RigidTrack::new(&times, &k, RigidMethod::Bezier, Extrapolate::Clamp).unwrap();
    let h = 1e-6;
    for &t in &times[1..times.len() - 1] {
        let left = velocity(&bz, t - 10.0 * h, h);
        let right = velocity(&bz, t + 10.0 * h, h);
        assert!(
            max_abs_diff(&left, &right) < 1e-3,
            "bezier at {t}: {left:?} {right:?}"
        );
        let left = velocity(&tr, t - 10.0 * h, h);
        let right = velocity(&tr, t + 10.0 * h, h);
        assert!(
            max_abs_diff(&left, &right) > 1e-2,
            "sclerp at {t} should have a corner"
        );
    }
    assert!(close(&bz.eval(10.0, 0).unwrap(), &k[4], 1e-15, 1e-15));
    assert_eq!(bz.eval(10.0, 0).unwrap(), bz.keys()[4]);
    // errors
    assert!(RigidTrack::new(
        &[0.0, 0.0],
        &k[..2],
        RigidMethod::Sclerp,
        Extrapolate::Error
    )
    .is_err());
    assert!(RigidTrack::new(
        &[0.0, 1.0],
        &k[..2],
        RigidMethod::Sclerp,
        Extrapolate::Cycle
    )
    .is_err());
    assert!(RigidTrack::new(&[0.0], &k[..1], RigidMethod::Sclerp, Extrapolate::Error).is_err());
    assert_eq!(RigidMethod::parse("bezier").unwrap(), RigidMethod::Bezier);
    assert!(RigidMethod::parse("squad").is_err());
}

#[test]
fn test_frames_kernels() {
    let a = rigid::from_rt(
        convert::from_axis_angle([1.0, 2.0, 3.0], 0.7),
        [1.0, -2.0, 0.5],
    );
    let b = rigid::from_rt(
        convert::from_axis_angle([0.0, 1.0, 0.0], -1.2),
        [0.3, 0.0, 4.0],
    );
    let (ma, mb) = (rigid::as_matrix(&a), rigid::as_matrix(&b));
    let mut out = [0.0f64; 16];
    rigid::frames_multiply_into(&mut out, &ma, &mb).unwrap();
    let ab = rigid::as_matrix(&rigid::mul(&a, &b));
    assert!(max_abs_diff(&out, &ab) < 1e-14);
    assert_eq!(out[12..], [0.0, 0.0, 0.0, 1.0]);
    let x = [[0.5, -1.0, 2.0]];
    let mut y = [[0.0f64; 3]];
    rigid::frames_apply_into(&mut y, &ma, &x, false).unwrap();
    assert!(max_abs_diff(&y[0], &rigid::transform(&a, x[0], false)) < 1e-14);
    let mut z = [[0.0f64; 3]];
    rigid::frames_apply_into(&mut z, &ma, &y, true).unwrap();
    assert!(max_abs_diff(&z[0], &x[0]) < 1e-14);
    let bad = [f64::NAN; 16];
    assert!(matches!(
        rigid::frames_multiply_into(&mut out, &bad, &mb),
        Err(CoreError::NonFinite { arg: "a", .. })
    ));
}

proptest! {
    /// `frames_as_exp_coords_into` (the façade's one kernel from matrices to twists) is
    /// `as_exp_coords_into(from_matrix_into(m))` bit for bit, on random motions, the first
    /// with its block perturbed off orthonormal (the eigen path of the nearest rotation).
    #[test]
    fn prop_frames_as_exp_coords_is_the_two_kernels(
        s in prop::collection::vec(motion(), 1..6),
        eps in -1e-4f64..1e-4,
    ) {
        let n = s.len();
        let mut m = vec![0.0f64; 16 * n];
        rigid::as_matrix_into(&mut m, &s).unwrap();
        m[0] += eps; // item 0's block off orthonormal (the slow path when |eps| > 1e-8)
        let mut d = vec![[0.0f64; 8]; n];
        rigid::from_matrix_into(&mut d, &m).unwrap();
        let mut want = vec![[0.0f64; 6]; n];
        rigid::as_exp_coords_into(&mut want, &d).unwrap();
        let mut got = vec![[0.0f64; 6]; n];
        rigid::frames_as_exp_coords_into(&mut got, &m).unwrap();
        for i in 0..n {
            prop_assert_eq!(got[i].map(f64::to_bits), want[i].map(f64::to_bits));
        }
    }
}

#[test]
fn test_frames_kernels_name_the_item() {
    let eye: [f64; 16] = rigid::as_matrix(&rigid::IDENTITY);
    let mut three = [eye, eye, eye].concat();
    let mut out = vec![0.0f64; 48];
    three[16 + 5] = f64::NAN; // item 1 of b
    assert!(matches!(
        rigid::frames_multiply_into(&mut out, &[eye, eye, eye].concat(), &three),
        Err(CoreError::NonFinite { arg: "b", index: 1 })
    ));
    // the first bad item is named, whichever argument holds it
    let mut a = [eye, eye, eye].concat();
    a[32] = f64::INFINITY; // item 2 of a
    assert!(matches!(
        rigid::frames_multiply_into(&mut out, &a, &three),
        Err(CoreError::NonFinite { arg: "b", index: 1 })
    ));
    let mut y = [[0.0f64; 3]; 3];
    assert!(matches!(
        rigid::frames_apply_into(&mut y, &three, &[[1.0, 2.0, 3.0]], false),
        Err(CoreError::NonFinite {
            arg: "matrix",
            index: 1
        })
    ));
    let mut x = [[0.0f64; 6]; 3];
    assert!(matches!(
        rigid::frames_as_exp_coords_into(&mut x, &three),
        Err(CoreError::NonFinite { arg: "m", index: 1 })
    ));
    let mut x1 = [[0.0f64; 6]; 1];
    rigid::frames_as_exp_coords_into(&mut x1, &eye).unwrap();
    assert_eq!(x1[0], [0.0; 6]);
}

/// `frames_as_exp_coords_into` over several blocks (256 items) and threads: the two kernels'
/// values bit for bit, and the first bad item named across blocks.
#[test]
fn test_frames_as_exp_coords_blocks_and_threads() {
    let n = 40_000; // above the parallel threshold, many blocks
    let s: Vec<Dq> = (0..n)
        .map(|i| {
            let a = i as f64;
            rigid::from_rt(
                convert::from_axis_angle([a.sin(), 1.0, a.cos()], 0.001 * a - 3.0),
                [a * 0.01, -1.0, 2.0],
            )
        })
        .collect();
    let mut m = vec![0.0f64; 16 * n];
    rigid::as_matrix_into(&mut m, &s).unwrap();
    let mut d = vec![[0.0f64; 8]; n];
    rigid::from_matrix_into(&mut d, &m).unwrap();
    let mut want = vec![[0.0f64; 6]; n];
    rigid::as_exp_coords_into(&mut want, &d).unwrap();
    for th in [1, 3] {
        slerp_core::par::set_threads(Some(th));
        let mut got = vec![[0.0f64; 6]; n];
        let r = rigid::frames_as_exp_coords_into(&mut got, &m);
        slerp_core::par::set_threads(None);
        r.unwrap();
        assert!(got == want, "{th} threads");
    }
    m[16 * 30_001 + 12] = 0.5; // last row off: not a homogeneous matrix
    m[16 * 35_000] = f64::NAN;
    let mut got = vec![[0.0f64; 6]; n];
    match rigid::frames_as_exp_coords_into(&mut got, &m) {
        Err(CoreError::Degenerate {
            arg: "m", index, ..
        }) => assert_eq!(index, 30_001),
        other => panic!("{other:?}"),
    }
}
