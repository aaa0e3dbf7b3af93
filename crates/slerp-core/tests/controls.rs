//! Control points of the smooth curves (`controls`): `Double`, `Bisect`, and through tracks the
//! C1 continuity that Squad's inner points and the Bézier controls are built for.

mod support;

use slerp_core::controls::{self, Placement, Tcb};
use slerp_core::track::{Extrapolate, Method, Track};
use support::*;

proptest! {
    #![proptest_config(config())]

    /// `Double(p, q)` is the point as far beyond q as p is before it: `slerp(p, q; 2)`.
    #[test]
    fn test_double_is_slerp_to_two((p, q) in short_pair()) {
        let d = controls::double(p, q);
        let s = interp::slerp(p, q, 2.0, Path::Oriented);
        prop_assert!(max_abs_diff(&d, &s) < 1e-12);
    }

    /// `Bisect(p, q)` is the arc's midpoint, `slerp(p, q; 1/2)` on the oriented path.
    #[test]
    fn test_bisect_is_slerp_half((p, q) in short_pair()) {
        let b = controls::bisect(p, q).unwrap();
        let s = interp::slerp(p, q, 0.5, Path::Oriented);
        prop_assert!(max_abs_diff(&b, &s) < 1e-12);
    }

    /// Squad and Bézier tracks are C1 in time at interior keys (non-uniform times): the
    /// angular velocity leaving a key equals the one reaching it.
    #[test]
    fn test_smooth_tracks_are_c1_at_keys(q0 in unit_quat(),
                                         steps in proptest::collection::vec((unit_vec3(), 0.05f64..1.5), 3),
                                         h in proptest::collection::vec(0.3f64..2.0, 3)) {
        // keys a walk of steps below 1.5 rad (a reversal by 180° has no Bézier control)
        let mut q = vec![q0];
        for (axis, angle) in &steps {
            let last = *q.last().unwrap();
            q.push(quat::normalize(quat::mul(last, convert::from_axis_angle(*axis, *angle))));
        }
        let times = [0.0, h[0], h[0] + h[1], h[0] + h[1] + h[2]];
        for method in [Method::Squad, Method::Bezier(Placement::Third), Method::Bezier(Placement::Literal)] {
            let tr = match Track::new(&times, &q, method, Extrapolate::Error, None) {
                Ok(tr) => tr,
                Err(CoreError::Degenerate { .. }) => continue, // a 180° reversal: no control
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            };
            for &k in &times[1..3] {
                let eps = 1e-7;
                let mut w = [[0.0; 3]; 2];
                tr.angular_into(&mut w, None, &[k - eps, k]).unwrap();
                let scale = 1.0 + w[1].iter().map(|x| x.abs()).fold(0.0, f64::max);
                prop_assert!(max_abs_diff(&w[0], &w[1]) < 1e-4 * scale, "{:?} at {}: {:?}", method, k, w);
            }
        }
    }
}

#[test]
fn test_bisect_of_antipodes_is_none() {
    assert_eq!(controls::bisect(IDENTITY, quat::neg(IDENTITY)), None);
}

#[test]
fn test_placement_names() {
    for &n in Placement::NAMES {
        Placement::parse(n).unwrap();
    }
    let e = Placement::parse("half").unwrap_err().to_string();
    assert!(e.contains("'third', 'literal'"), "{e}");
}

proptest! {
    #![proptest_config(config())]

    /// Kochanek–Bartels keys: tension 1 stops squad and Bézier tracks at every key, and any
    /// (t, c, b) keeps the keys exact at key times; the jump of the angular velocity at a key
    /// is zero for c = 0 and not for c ≠ 0 (the sizes are checked in tests/test_track_tcb.py).
    #[test]
    fn test_tcb_tracks(q0 in unit_quat(),
                       steps in proptest::collection::vec((unit_vec3(), 0.05f64..1.5), 4),
                       h in proptest::collection::vec(0.3f64..2.0, 4),
                       tb in (-1.0f64..1.0, -1.0f64..1.0),
                       c in 0.05f64..1.0) {
        let mut q = vec![q0];
        for (axis, angle) in &steps {
            let last = *q.last().unwrap();
            q.push(quat::normalize(quat::mul(last, convert::from_axis_angle(*axis, *angle))));
        }
        let mut times = vec![0.0];
        for d in &h {
            times.push(times.last().unwrap() + d);
        }
        let (t, b) = tb;
        for method in [Method::Squad, Method::Bezier(Placement::Third)] {
            let stop = Track::with_tcb(&times, &q, method, Extrapolate::Error, Tcb {
                tension: &[1.0], continuity: &[], bias: &[b],
            }).unwrap();
            let mut w = vec![[0.0; 3]; times.len()];
            stop.angular_into(&mut w, None, &times).unwrap();
            prop_assert!(w.iter().flatten().all(|x| x.abs() < 1e-12), "{:?}: {:?}", method, w);
            for cc in [0.0, c, -c] {
                // a setting whose control would sit a half turn or more from its key is
                // refused, naming it (no rotation holds that tangent)
                let tr = match Track::with_tcb(&times, &q, method, Extrapolate::Error, Tcb {
                    tension: &[t], continuity: &[cc], bias: &[b],
                }) {
                    Ok(tr) => tr,
                    Err(CoreError::Degenerate { what, .. })
                        if what.contains("Kochanek-Bartels tangent") =>
                    {
                        // never for moderate settings: then every control is well within a
                        // half turn (steps <= 1.5 rad, weights <= 2.25, durations within 2x)
                        let (lo, hi) = h.iter().fold((f64::MAX, 0.0f64), |(l, u), &x| (l.min(x), u.max(x)));
                        prop_assert!(
                            !(t >= 0.0 && cc.abs() <= 0.5 && b.abs() <= 0.5 && hi <= 2.0 * lo),
                            "{:?} t={} c={} b={}: {}", method, t, cc, b, what
                        );
                        continue;
                    }
                    Err(e) => panic!("{method:?} t={t} c={cc} b={b}: {e}"),
                };
                let mut at = vec![[0.0; 4]; times.len()];
                tr.eval_into(&mut at, &times).unwrap();
                prop_assert_eq!(&at[..], tr.keys());
                let mut w = [[0.0; 3]; 2];
                for &k in &times[1..4] {
                    tr.angular_into(&mut w, None, &[k - 1e-9, k]).unwrap();
                    let gap = max_abs_diff(&w[0], &w[1]);
                    let scale = 1.0 + w[1].iter().map(|x| x.abs()).fold(0.0, f64::max);
                    if cc == 0.0 {
                        prop_assert!(gap < 1e-5 * scale, "{:?} c=0 at {}: {:?}", method, k, w);
                    }
                }
            }
        }
    }
}

#[test]
fn test_tcb_refused_by_other_methods_and_checked() {
    let times = [0.0, 1.0, 2.0];
    let q = [
        IDENTITY,
        convert::from_axis_angle([0.0, 0.0, 1.0], 0.5),
        IDENTITY,
    ];
    let tcb = Tcb {
        tension: &[0.5],
        continuity: &[],
        bias: &[],
    };
    let e = Track::with_tcb(&times, &q, Method::Slerp, Extrapolate::Error, tcb).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("tension (Kochanek-Bartels) is only used"),
        "{e}"
    );
    let bad = Tcb {
        tension: &[],
        continuity: &[0.0, f64::NAN, 0.0],
        bias: &[],
    };
    let e = Track::with_tcb(&times, &q, Method::Squad, Extrapolate::Error, bad).unwrap_err();
    assert_eq!(
        e,
        CoreError::NonFinite {
            arg: "continuity",
            index: 1
        }
    );
    let short = Tcb {
        tension: &[],
        continuity: &[],
        bias: &[0.0, 0.1],
    };
    let e = Track::with_tcb(&times, &q, Method::Squad, Extrapolate::Error, short).unwrap_err();
    assert!(
        matches!(
            e,
            CoreError::Length {
                arg: "bias",
                got: 2,
                ..
            }
        ),
        "{e}"
    );
}
