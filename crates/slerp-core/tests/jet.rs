//! Second-order jets (`jet`): every operation carries exact first and second derivatives,
//! checked against closed forms; the slerp jet has the constant angular velocity Ω/h.

mod support;

use slerp_core::jet::{angular, gslerp, lift, Jet, Scalar};
use support::*;

/// (f(x), f'(x), f''(x)) from the jet of f at x = Jet(x, 1, 0).
fn d(f: impl Fn(Jet) -> Jet, x: f64) -> (f64, f64, f64) {
    let j = f(Jet::new(x, 1.0, 0.0));
    (j.v, j.d, j.dd)
}

fn close(a: (f64, f64, f64), b: (f64, f64, f64)) -> bool {
    let e = |x: f64, y: f64| (x - y).abs() <= 1e-12 * (1.0 + y.abs());
    e(a.0, b.0) && e(a.1, b.1) && e(a.2, b.2)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn test_jet_elementary_functions(x in 0.1f64..3.0) {
        prop_assert!(close(d(|j| j.sin(), x), (x.sin(), x.cos(), -x.sin())));
        prop_assert!(close(d(|j| j.cos(), x), (x.cos(), -x.sin(), -x.cos())));
        let s = x.sqrt();
        prop_assert!(close(d(|j| j.sqrt(), x), (s, 0.5 / s, -0.25 / (s * x))));
        prop_assert!(close(d(|j| Jet::c(1.0) / j, x), (1.0 / x, -1.0 / (x * x), 2.0 / (x * x * x))));
        prop_assert!(close(d(|j| j * j * j, x), (x * x * x, 3.0 * x * x, 6.0 * x)));
        // atan2(x, 1) = atan x and atan2(1, x) = π/2 − atan x (x > 0): both arguments' paths
        let g = 1.0 / (1.0 + x * x);
        let at = (x.atan(), g, -2.0 * x * g * g);
        prop_assert!(close(d(|j| j.atan2(Jet::c(1.0)), x), at));
        let got = d(|j| Jet::c(1.0).atan2(j), x);
        prop_assert!(close(got, (std::f64::consts::FRAC_PI_2 - at.0, -at.1, -at.2)), "{:?}", got);
    }

    /// Slerp over time h: constant angular velocity Ω/h about the arc's axis, no acceleration.
    #[test]
    fn test_slerp_jet_has_constant_velocity((q0, q1) in short_pair(), u in 0.0f64..1.0, h in 0.1f64..10.0) {
        prop_assume!(quat::dot(q0, q1) > 1e-3); // 180° apart: either way round is right
        let r = quat::mul(q1, quat::conj(q0));
        let (axis, angle) = convert::as_axis_angle(r);
        let q = gslerp(lift(q0), lift(q1), Jet::new(u, 1.0 / h, 0.0));
        let (w, a) = angular(q);
        let want = axis.map(|x| x * angle / h);
        prop_assert!(max_abs_diff(&w, &want) < 1e-9 * (1.0 + angle / h));
        prop_assert!(a.iter().all(|x| x.abs() < 1e-9 * (1.0 + angle / h).powi(2)));
    }
}
