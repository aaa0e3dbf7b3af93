//! The angle metric of the reduction engine (`reduce::reduce_angles`), through the public
//! paths: the bound at every frame for random tracks of each method (measured here by a
//! `Track` over the kept keys), the errors it returns equal to that measure, equal inputs,
//! keys given as q or −q, and steps near a half turn.

mod support;

use slerp_core::controls::Placement;
use slerp_core::reduce::{reduce_angles, AngleSettings, AngleTrack, ANGLE_PASSES};
use slerp_core::track::{Extrapolate, Method, Track};
use support::*;

fn methods() -> [Method; 5] {
    [
        Method::Slerp,
        Method::Nlerp,
        Method::Step,
        Method::Squad,
        Method::Bezier(Placement::Third),
    ]
}

/// A random walk of `n` frames: steps of up to `step` radians about random axes, times at
/// uneven intervals; every frame's sign random when `flips`.
fn walk(n: usize, seed: u64, step: f64) -> (Vec<f64>, Vec<Quat>) {
    let mut s = seed;
    let mut r = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut q = vec![quat::normalize([r(), r(), r(), 1.0])];
    let mut t = vec![0.0];
    // a slowly turning angular velocity, so the curve has long smooth stretches and bends
    let mut w = [r(), r(), r()];
    for i in 1..n {
        for c in &mut w {
            *c = (*c + 0.3 * r()).clamp(-1.0, 1.0);
        }
        let h = 0.5 * step;
        let e = quat::exp([h * w[0], h * w[1], h * w[2], 0.0]);
        q.push(quat::normalize(quat::mul(q[i - 1], e)));
        t.push(t[i - 1] + 0.02 + 0.02 * (r() + 1.0));
    }
    (t, q)
}

fn settings(tolerance: f64, method: Method, held: bool) -> AngleSettings {
    AngleSettings {
        tolerance,
        method,
        held,
        passes: ANGLE_PASSES,
    }
}

fn reduce(t: &[f64], q: &[Quat], s: &AngleSettings) -> (Vec<usize>, Vec<f64>) {
    let r = reduce_angles(
        &[AngleTrack {
            times: t,
            rotations: q,
        }],
        s,
    )
    .unwrap();
    let r = r.into_iter().next().unwrap();
    (r.keys, r.errors)
}

/// The angle of the kernels' `angle_between`, of one pair.
fn angle(a: Quat, b: Quat) -> f64 {
    let mut out = [0.0];
    ops::angle_between_into(&mut out, &[quat::normalize(a)], &[quat::normalize(b)]).unwrap();
    out[0]
}

/// The error at every frame of the keys `keys` played by `method` (a `Track`, clamped), and,
/// for a held step, just before every frame.
fn measure(t: &[f64], q: &[Quat], keys: &[usize], method: Method) -> (Vec<f64>, Vec<f64>) {
    let kt: Vec<f64> = keys.iter().map(|&k| t[k]).collect();
    let kq: Vec<Quat> = keys.iter().map(|&k| q[k]).collect();
    let tr = Track::new(&kt, &kq, method, Extrapolate::Clamp, None).unwrap();
    let at = |ts: &[f64]| -> Vec<f64> {
        let mut got = vec![[0.0; 4]; ts.len()];
        tr.eval_into(&mut got, ts).unwrap();
        // the kernel over the whole track, as `slerp.angle_between` measures it (one item at
        // a time the last bit may differ: the kernel's loop is vectorised)
        let mut e = vec![0.0; ts.len()];
        ops::angle_between_into(&mut e, &got, q).unwrap();
        e
    };
    let before: Vec<f64> = t.iter().map(|x| x.next_down()).collect();
    (at(t), at(&before))
}

fn check_bound(t: &[f64], q: &[Quat], tol: f64, method: Method, held: bool) -> usize {
    let n = t.len();
    let (keys, errors) = reduce(t, q, &settings(tol, method, held));
    assert_eq!(keys[0], 0);
    assert_eq!(*keys.last().unwrap(), n - 1);
    assert!(keys.windows(2).all(|w| w[0] < w[1]), "{keys:?}");
    let (at, before) = measure(t, q, &keys, method);
    let is_key = |f: usize| keys.binary_search(&f).is_ok();
    for f in 0..n {
        assert!(at[f] <= tol, "{method:?} frame {f}: {} > {tol}", at[f]);
        let want = if held { at[f].max(before[f]) } else { at[f] };
        // the errors returned are this measure, bit for bit (the same Track code)
        assert_eq!(errors[f].to_bits(), want.to_bits(), "{method:?} frame {f}");
        if held && before[f] > tol {
            // only where no key can help: the frame and the one before are both keys
            assert!(f > 0 && is_key(f) && is_key(f - 1), "held frame {f} over");
            assert!((before[f] - angle(q[f - 1], q[f])).abs() <= 1e-14);
        }
    }
    keys.len()
}

proptest! {
    #![proptest_config(config())]

    /// Every method holds the bound at every frame (a held step also just before every
    /// frame, except at jumps the samples make themselves), with the errors it returns.
    #[test]
    fn test_reduce_angles_holds_the_bound_at_every_frame(
        seed in 0u64..10_000,
        n in 3usize..90,
        step in 0.002f64..0.6,
        tol in 0.0005f64..0.2,
    ) {
        let (t, q) = walk(n, seed, step);
        for method in methods() {
            check_bound(&t, &q, tol, method, false);
        }
        check_bound(&t, &q, tol, Method::Step, true);
    }

    /// A key given as q or as −q is the same rotation: the same keys and errors.
    #[test]
    fn test_reduce_angles_ignores_the_sign_of_keys(
        seed in 0u64..10_000,
        n in 3usize..60,
        tol in 0.001f64..0.1,
        flips in any::<u64>(),
    ) {
        let (t, q) = walk(n, seed, 0.2);
        let flipped: Vec<Quat> = q
            .iter()
            .enumerate()
            .map(|(i, v)| if flips >> (i % 64) & 1 == 1 { quat::neg(*v) } else { *v })
            .collect();
        for method in methods() {
            let s = settings(tol, method, false);
            prop_assert_eq!(reduce(&t, &q, &s), reduce(&t, &flipped, &s));
        }
    }
}

#[test]
fn equal_frames_keep_the_two_ends() {
    let t: Vec<f64> = (0..40).map(|f| f as f64 * 0.1).collect();
    let r = quat::normalize([0.3, -0.1, 0.5, 0.8]);
    // the same rotation, some frames stored as −q
    let q: Vec<Quat> = (0..40)
        .map(|f| if f % 3 == 0 { quat::neg(r) } else { r })
        .collect();
    for method in methods() {
        for tol in [1e-9, 0.1] {
            let (keys, errors) = reduce(&t, &q, &settings(tol, method, false));
            assert_eq!(keys, vec![0, 39], "{method:?} at {tol}");
            // slerp's arc between equal keys is the key to a few ulps
            assert!(errors.iter().all(|&e| e < 1e-14), "{method:?}");
        }
        // a tolerance of 0: those ulps count
        check_bound(&t, &q, 0.0, method, false);
    }
    let (keys, _) = reduce(&t, &q, &settings(0.0, Method::Step, true));
    assert_eq!(keys, vec![0, 39]);
}

#[test]
fn steps_near_a_half_turn_hold_the_bound() {
    // about z, 179.5° a frame, then 90°, then 0.1° a frame: slerp takes the short way each step
    let mut a = vec![0.0f64];
    for f in 1..60 {
        let d: f64 = match f {
            1..=20 => 179.5,
            21..=30 => 90.0,
            _ => 0.1,
        };
        a.push(a[f - 1] + d.to_radians());
    }
    let t: Vec<f64> = (0..60).map(|f| f as f64 / 30.0).collect();
    let q: Vec<Quat> = a
        .iter()
        .map(|x| [0.0, 0.0, (x / 2.0).sin(), (x / 2.0).cos()])
        .collect();
    for method in methods() {
        for tol in [1e-4, 0.01, 0.5] {
            let kept = check_bound(&t, &q, tol, method, false);
            // a step cannot skip frames 0.1° apart at 1e-4 rad
            if method != Method::Step || tol > 0.01 {
                assert!(kept < 60, "{method:?} at {tol}: {kept}");
            }
        }
    }
    // a held step cannot hold half turns between samples: the jumps are reported
    let (keys, errors) = reduce(&t, &q, &settings(0.01, Method::Step, true));
    assert!(errors.iter().any(|&e| e > 3.0));
    check_bound(&t, &q, 0.01, Method::Step, true);
    assert!(keys.len() < 60);
}

#[test]
fn several_tracks_at_once_are_each_reduced_alone() {
    let (t1, q1) = walk(50, 1, 0.1);
    let (t2, q2) = walk(80, 2, 0.3);
    let s = settings(0.01, Method::Squad, false);
    let both = reduce_angles(
        &[
            AngleTrack {
                times: &t1,
                rotations: &q1,
            },
            AngleTrack {
                times: &t2[..2],
                rotations: &q2[..2],
            },
            AngleTrack {
                times: &t2,
                rotations: &q2,
            },
        ],
        &s,
    )
    .unwrap();
    assert_eq!(both.len(), 3);
    assert_eq!(both[1].keys, vec![0, 1]);
    let one = |t: &[f64], q: &[Quat]| reduce(t, q, &s);
    assert_eq!(
        (both[0].keys.clone(), both[0].errors.clone()),
        one(&t1, &q1)
    );
    assert_eq!(
        (both[2].keys.clone(), both[2].errors.clone()),
        one(&t2, &q2)
    );
}

#[test]
fn bad_rotations_are_named() {
    let t = [0.0, 1.0, 2.0];
    let q = [IDENTITY, [0.0, 0.0, 0.0, 2.0], IDENTITY];
    let e = reduce_angles(
        &[AngleTrack {
            times: &t,
            rotations: &q,
        }],
        &settings(0.1, Method::Slerp, false),
    )
    .unwrap_err();
    assert!(e.to_string().contains("rotations[1]"), "{e}");
    let e = reduce_angles(
        &[AngleTrack {
            times: &t,
            rotations: &q[..2],
        }],
        &settings(0.1, Method::Slerp, false),
    )
    .unwrap_err();
    assert!(e.to_string().contains("rotations"), "{e}");
}
