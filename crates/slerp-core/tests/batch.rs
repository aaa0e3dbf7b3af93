//! Batch kernels `*_into`, one macro body instantiated for f32 and f64 storage: agreement with the scalar kernels, validation (the lowest bad index whatever the thread count), length-1 broadcasting, the SIMD paths against libm.

mod support;

use support::*;

// ---------------------------------------------------------------------------------------------
// Batch kernels, one body for f32 and f64 storage
// ---------------------------------------------------------------------------------------------

macro_rules! impl_batch_tests {
    ($t:ty, $tol:expr, $rot_tol:expr, $ang_tol:expr, $glm_tol:expr) => {
        use super::*;

        type T = $t;
        /// Component tolerance of stored results.
        const TOL: f64 = $tol;
        /// Rotation-angle tolerance after a few storage round trips.
        const ROT_TOL: f64 = $rot_tol;
        /// Euler-angle tolerance (radians) away from gimbal lock.
        const ANG_TOL: f64 = $ang_tol;
        /// GLM (storage-precision arithmetic, acos) against the f64 kernels.
        const GLM_TOL: f64 = $glm_tol;

        fn q(v: Quat) -> [T; 4] {
            st4::<T>(v)
        }

        fn tt(v: &[f64]) -> Vec<T> {
            st::<T>(v)
        }

        fn zeros4(n: usize) -> Vec<[T; 4]> {
            vec![[T::from_f64(0.0); 4]; n]
        }

        fn unit_t() -> impl Strategy<Value = [T; 4]> {
            any_unit_quat().prop_map(q)
        }

        // ---- slerp_into / nlerp_into / lerp_into

        proptest! {
            #![proptest_config(config())]

            #[test]
            fn test_slerp_into_endpoints_exact(q0 in unit_t(), q1 in unit_t()) {
                let antipodal = quat::norm(quat::add(quat::normalize(ld4(&q0)), quat::normalize(ld4(&q1)))) == 0.0;
                for path in [Path::Short, Path::Oriented] {
                    if path == Path::Oriented && antipodal {
                        continue;
                    }
                    let mut out = zeros4(2);
                    interp::slerp_into(&mut out, &[q0], &[q1], &tt(&[0.0, 1.0]), path).unwrap();
                    prop_assert_eq!(bits4(&out[0]), bits4(&q0));
                    let end = if path == Path::Short && quat::dot(ld4(&q0), ld4(&q1)) < 0.0 {
                        q(quat::neg(ld4(&q1)))
                    } else {
                        q1
                    };
                    prop_assert_eq!(bits4(&out[1]), bits4(&end));
                }
            }

            /// out[i] = slerp(q0[i], q1[i], t[i]) with length-1 broadcasting, bit for bit the
            /// stored f64 result.
            #[test]
            fn test_slerp_into_matches_scalar(
                q0 in unit_t(),
                q1 in prop::collection::vec(unit_t(), 3),
                t in prop::collection::vec(-1.0f64..2.0, 3),
            ) {
                let t = tt(&t);
                let antipodal = q1.iter().any(|b| {
                    quat::norm(quat::add(quat::normalize(ld4(&q0)), quat::normalize(ld4(b)))) == 0.0
                });
                for path in [Path::Short, Path::Oriented] {
                    if path == Path::Oriented && antipodal {
                        continue;
                    }
                    let mut out = zeros4(3);
                    interp::slerp_into(&mut out, &[q0], &q1, &t, path).unwrap();
                    let mut out2 = zeros4(3);
                    interp::nlerp_into(&mut out2, &q1, &[q0], &t, path).unwrap();
                    for i in 0..3 {
                        let want = q(interp::slerp(ld4(&q0), ld4(&q1[i]), t[i].to_f64(), path));
                        prop_assert_eq!(bits4(&out[i]), bits4(&want));
                        let want = q(interp::nlerp(ld4(&q1[i]), ld4(&q0), t[i].to_f64(), path));
                        prop_assert_eq!(bits4(&out2[i]), bits4(&want));
                    }
                }
            }

            /// Batch output is unit (to storage rounding) and on the slerp arc.
            #[test]
            fn test_slerp_into_unit_and_geodesic(q0 in unit_t(), q1 in unit_t(), t in -1.0f64..2.0) {
                let mut out = zeros4(1);
                interp::slerp_into(&mut out, &[q0], &[q1], &tt(&[t]), Path::Short).unwrap();
                let r = ld4(&out[0]);
                prop_assert!((quat::norm(r) - 1.0).abs() < TOL);
                let end = short_end(ld4(&q0), ld4(&q1));
                prop_assert!(plane_residual(r, ld4(&q0), end) < TOL);
            }

            /// nlerp_into lies on the great arc of slerp_into, in the same order.
            #[test]
            fn test_nlerp_into_same_arc(q0 in unit_t(), q1 in unit_t(), t in 0.0f64..=1.0) {
                let mut a = zeros4(1);
                let mut b = zeros4(1);
                let tv = tt(&[t]);
                interp::nlerp_into(&mut a, &[q0], &[q1], &tv, Path::Short).unwrap();
                interp::slerp_into(&mut b, &[q0], &[q1], &tv, Path::Short).unwrap();
                let (r, s) = (ld4(&a[0]), ld4(&b[0]));
                let (p0, end) = (ld4(&q0), short_end(ld4(&q0), ld4(&q1)));
                prop_assert!(plane_residual(r, p0, end) < TOL);
                prop_assert!(quat::dot(r, p0) >= -TOL && quat::dot(r, end) >= -TOL);
                // nlerp runs ahead of slerp in the first half and behind in the second
                let (ar, as_) = (quat::arc(p0, r), quat::arc(p0, s));
                if t < 0.5 {
                    prop_assert!(ar <= as_ + TOL);
                } else {
                    prop_assert!(ar >= as_ - TOL);
                }
            }

            /// GLM `mix` equals slerp with the oriented path, away from tiny and near-antipodal
            /// angles; GLM `slerp` equals the short path.
            #[test]
            fn test_glm_mix_matches_oriented_slerp(x in unit_t(), y in unit_t(), a in 0.0f64..=1.0) {
                let c = quat::dot(ld4(&x), ld4(&y));
                prop_assume!(c.abs() < 0.95);
                let av = tt(&[a]);
                let mut g = zeros4(1);
                let mut s = zeros4(1);
                glm::glm_into(&mut g, &[x], &[y], &av, GlmOp::Mix).unwrap();
                interp::slerp_into(&mut s, &[x], &[y], &av, Path::Oriented).unwrap();
                let d = max_abs_diff(&ld4(&g[0]), &ld4(&s[0]));
                prop_assert!(d < GLM_TOL, "mix: {:e}", d);
                glm::glm_into(&mut g, &[x], &[y], &av, GlmOp::Slerp).unwrap();
                interp::slerp_into(&mut s, &[x], &[y], &av, Path::Short).unwrap();
                let d = max_abs_diff(&ld4(&g[0]), &ld4(&s[0]));
                prop_assert!(d < GLM_TOL, "slerp: {:e}", d);
                glm::glm_into(&mut g, &[x], &[y], &av, GlmOp::Lerp).unwrap();
                interp::lerp_into(&mut s, &[x], &[y], &av).unwrap();
                let d = max_abs_diff(&ld4(&g[0]), &ld4(&s[0]));
                prop_assert!(d < GLM_TOL, "lerp: {:e}", d);
            }
        }

        proptest! {
            #![proptest_config(config())]

            /// Any combination of lengths gives Ok exactly when every input has `out.len()`
            /// items or one, and never panics.
            #[test]
            fn test_slerp_into_lengths(n in 0usize..4, l0 in 0usize..4, l1 in 0usize..4, lt in 0usize..4) {
                let g = q(IDENTITY);
                let mut out = zeros4(n);
                let ok = [l0, l1, lt].iter().all(|&l| l == n || l == 1);
                let t = tt(&vec![0.5; lt]);
                let r = interp::slerp_into(&mut out, &vec![g; l0], &vec![g; l1], &t, Path::Oriented);
                prop_assert_eq!(r.is_ok(), ok, "{:?}", r);
                let r = interp::lerp_into(&mut out, &vec![g; l0], &vec![g; l1], &t);
                prop_assert_eq!(r.is_ok(), ok, "{:?}", r);
            }

            /// The same for slerp_nd_into, with lengths counted in scalars.
            #[test]
            fn test_slerp_nd_into_lengths(
                dim in 0usize..5,
                n in 0usize..4,
                items in prop::array::uniform2(0usize..4),
                extra in prop::array::uniform3(0usize..2),
                lt in 0usize..4,
            ) {
                let e = |k: usize, x: usize| -> Vec<T> {
                    let mut v: Vec<f64> = (0..k * dim).map(|i| if i % dim.max(1) == 0 { 1.0 } else { 0.0 }).collect();
                    v.extend(std::iter::repeat_n(0.0, x));
                    tt(&v)
                };
                let mut out = e(n, extra[0]);
                let (p0, p1) = (e(items[0], extra[1]), e(items[1], extra[2]));
                let t = tt(&vec![0.5; lt]);
                let ok = dim >= 2
                    && extra == [0, 0, 0]
                    && [items[0], items[1], lt].iter().all(|&m| m == n || m == 1);
                let r = interp::slerp_nd_into(&mut out, &p0, &p1, &t, dim);
                prop_assert_eq!(r.is_ok(), ok, "{:?}", r);
            }
        }

        #[test]
        fn test_conjugate_inverse_dot_into() {
            let a = quat::normalize([0.3, -0.1, 0.5, 0.7]);
            let b = quat::normalize([-0.2, 0.4, 0.1, -0.6]);
            let (qa, qb) = (q(a), q(b));
            let mut c = zeros4(2);
            ops::conjugate_into(&mut c, &[qa, qb]).unwrap();
            let mut i = zeros4(2);
            ops::inverse_into(&mut i, &[qa, qb]).unwrap();
            for k in 0..2 {
                // for unit quaternions the inverse is the conjugate
                assert!(max_abs_diff(&ld4(&c[k]), &ld4(&i[k])) < TOL);
            }
            assert_eq!(ld4(&c[0]), quat::conj(ld4(&qa)));
            let mut d = vec![T::from_f64(0.0); 2];
            ops::dot_into(&mut d, &[qa], &[qa, qb]).unwrap();
            assert!((d[0].to_f64() - 1.0).abs() < TOL);
            assert!((d[1].to_f64() - quat::dot(a, b)).abs() < TOL);
            let mut n = zeros4(1);
            ops::normalize_into(&mut n, &[q([0.0, 3.0, 0.0, 4.0])]).unwrap();
            assert!(max_abs_diff(&ld4(&n[0]), &[0.0, 0.6, 0.0, 0.8]) < TOL);
        }

        #[test]
        fn test_slerp_into_not_unit_index() {
            let good = q(IDENTITY);
            let bad = q([1.0, 0.1, 0.0, 0.0]);
            let mut out = zeros4(4);
            let e = interp::slerp_into(&mut out, &[good, good, bad, good], &[good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            match e {
                CoreError::NotUnit { arg: "q0", index: 2, norm, tol, of: "quaternion" } => {
                    assert!((norm - 1.01f64.sqrt()).abs() < 1e-6, "{norm}");
                    assert_eq!(tol, T::UNIT_TOL);
                }
                other => panic!("{other:?}"),
            }
            let e = interp::slerp_into(&mut out, &[good], &[good, bad, bad, good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q1", index: 1, .. }), "{e:?}");
            // the tolerance is the storage type's: just inside passes, just outside fails
            let inside = [T::from_f64(1.0 + 0.5 * T::UNIT_TOL), T::from_f64(0.0), T::from_f64(0.0), T::from_f64(0.0)];
            let outside = [T::from_f64(1.0 + 1.5 * T::UNIT_TOL), T::from_f64(0.0), T::from_f64(0.0), T::from_f64(0.0)];
            assert!(interp::slerp_into(&mut out, &[inside], &[good], &tt(&[0.5]), Path::Short).is_ok());
            let e = interp::slerp_into(&mut out, &[outside], &[good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q0", index: 0, .. }), "{e:?}");
            // lerp_into validates too
            let e = interp::lerp_into(&mut out, &[good], &[good, good, good, bad], &tt(&[0.5])).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q1", index: 3, .. }), "{e:?}");
        }

        #[test]
        fn test_slerp_into_non_finite_index() {
            let good = q(IDENTITY);
            let nan = T::from_f64(f64::NAN);
            let inf = T::from_f64(f64::INFINITY);
            let z = T::from_f64(0.0);
            let mut out = zeros4(4);
            let e = interp::slerp_into(&mut out, &[good], &[good, good, good, [z, nan, z, z]], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "q1", index: 3 });
            let e = interp::slerp_into(&mut out, &[[z, z, z, -inf]], &[good], &tt(&[0.5]), Path::Short)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "q0", index: 0 });
            let e = interp::slerp_into(&mut out, &[good], &[good], &tt(&[0.0, f64::INFINITY, 0.5, f64::NAN]), Path::Oriented)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 1 });
            let e = interp::nlerp_into(&mut out, &[good], &[good], &tt(&[0.0, 0.1, 0.5, f64::NAN]), Path::Short)
                .unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 3 });
            assert!(e.to_string().starts_with("t[3] "), "{e}");
        }

        #[test]
        fn test_slerp_into_length_mismatch() {
            let g = q(IDENTITY);
            let mut out = zeros4(3);
            let e = interp::slerp_into(&mut out, &[g, g], &[g], &tt(&[0.5]), Path::Short).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "q0", expected: "3 or 1".into(), got: 2 });
            let e = interp::slerp_into(&mut out, &[g], &[g; 4], &tt(&[0.5]), Path::Short).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "q1", expected: "3 or 1".into(), got: 4 });
            let e = interp::nlerp_into(&mut out, &[g], &[g], &tt(&[0.5, 0.5]), Path::Short).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "t", expected: "3 or 1".into(), got: 2 });
            let e = interp::lerp_into(&mut out, &[g], &[g], &tt(&[])).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "t", expected: "3 or 1".into(), got: 0 });
            // an empty batch with broadcast inputs is fine
            assert!(interp::slerp_into(&mut zeros4(0), &[g], &[g], &tt(&[0.5]), Path::Short).is_ok());
        }

        #[test]
        fn test_slerp_into_oriented_antipodal() {
            let a = q([0.1, 0.2, 0.3, 0.9]);
            let a = q(quat::normalize(ld4(&a)));
            let b = q(convert::from_axis_angle([0.0, 1.0, 0.0], 1.0));
            let na = q(quat::neg(ld4(&a)));
            let mut out = zeros4(3);
            for t in [0.5, 0.0, 1.0] {
                let e = interp::slerp_into(&mut out, &[b, a, a], &[b, na, a], &tt(&[t]), Path::Oriented)
                    .unwrap_err();
                match &e {
                    CoreError::Degenerate { arg: "q1", index: 1, .. } => {}
                    other => panic!("t = {t}: {other:?}"),
                }
                let e = interp::nlerp_into(&mut out, &[b, a, a], &[b, na, a], &tt(&[t]), Path::Oriented)
                    .unwrap_err();
                assert!(matches!(e, CoreError::Degenerate { arg: "q1", index: 1, .. }), "{e:?}");
            }
            // the short path has no such problem: -a is a, and the result is a for every t
            interp::slerp_into(&mut out, &[b, a, a], &[b, na, a], &tt(&[0.3]), Path::Short).unwrap();
            assert!(max_abs_diff(&ld4(&out[1]), &ld4(&a)) <= TOL);
        }

        #[test]
        fn test_lerp_into_not_unit_at_half() {
            let q0 = q(IDENTITY);
            let q1 = q(convert::from_axis_angle([0.0, 0.0, 1.0], FRAC_PI_2));
            let mut out = zeros4(3);
            interp::lerp_into(&mut out, &[q0], &[q1], &tt(&[0.0, 0.5, 1.0])).unwrap();
            assert_eq!(bits4(&out[0]), bits4(&q0));
            assert_eq!(bits4(&out[2]), bits4(&q1));
            let n = quat::norm(ld4(&out[1]));
            assert!((n - (PI / 8.0).cos()).abs() < TOL, "{n}");
            assert!(n < 0.93);
        }

        // ---- slerp_nd_into

        proptest! {
            #![proptest_config(config())]

            /// Orthogonal ends: p0 cos(t pi/2) + p1 sin(t pi/2), in R^3 and R^5.
            #[test]
            fn test_slerp_nd_orthogonal(
                (a3, b3) in orthonormal_pair(3),
                (a5, b5) in orthonormal_pair(5),
                t in prop::collection::vec(-1.0f64..2.0, 4),
            ) {
                for (dim, a, b) in [(3usize, &a3, &b3), (5, &a5, &b5)] {
                    let (p0, p1) = (tt(a), tt(b));
                    let tv = tt(&t);
                    let mut out = vec![T::from_f64(0.0); dim * t.len()];
                    interp::slerp_nd_into(&mut out, &p0, &p1, &tv, dim).unwrap();
                    for (i, tv) in tv.iter().enumerate() {
                        let th = tv.to_f64() * FRAC_PI_2;
                        let want: Vec<f64> = a.iter().zip(b.iter()).map(|(x, y)| x * th.cos() + y * th.sin()).collect();
                        let got = ld(&out[i * dim..(i + 1) * dim]);
                        prop_assert!(max_abs_diff(&got, &want) < TOL, "dim {} t {:?}: {:?} vs {:?}", dim, tv, got, want);
                    }
                }
            }

            /// In R^4, slerp_nd is quaternion slerp with the oriented path (no sign flip).
            #[test]
            fn test_slerp_nd_is_oriented_quat_slerp(q0 in unit_t(), q1 in unit_t(), t in -1.0f64..2.0) {
                prop_assume!(quat::dot(ld4(&q0), ld4(&q1)) > -0.99);
                let tv = tt(&[t]);
                let mut a = vec![T::from_f64(0.0); 4];
                interp::slerp_nd_into(&mut a, &q0, &q1, &tv, 4).unwrap();
                let mut b = zeros4(1);
                interp::slerp_into(&mut b, &[q0], &[q1], &tv, Path::Oriented).unwrap();
                prop_assert!(max_abs_diff(&ld(&a), &ld4(&b[0])) < TOL);
            }

            /// Exact ends; broadcasting of one p0 against several p1.
            #[test]
            fn test_slerp_nd_endpoints_exact(a in unit_vec(5), b in unit_vec(5), c in unit_vec(5)) {
                let p0 = tt(&a);
                let p1: Vec<T> = tt(&[b.clone(), c.clone()].concat());
                let mut out = vec![T::from_f64(0.0); 10];
                interp::slerp_nd_into(&mut out, &p0, &p1, &tt(&[0.0, 1.0]), 5).unwrap();
                prop_assert_eq!(&out[..5], &p0[..]);
                prop_assert_eq!(&out[5..], &p1[5..]);
            }
        }

        #[test]
        fn test_slerp_nd_antipodal_error() {
            let p0 = tt(&[1.0, 0.0, 0.0, 0.0, 0.6, 0.8]);
            let p1 = tt(&[0.0, 1.0, 0.0, 0.0, -0.6, -0.8]);
            let mut out = vec![T::from_f64(0.0); 6];
            let e = interp::slerp_nd_into(&mut out, &p0, &p1, &tt(&[0.5]), 3).unwrap_err();
            match e {
                CoreError::Degenerate { arg: "p1", index: 1, .. } => {}
                other => panic!("{other:?}"),
            }
        }

        #[test]
        fn test_slerp_nd_errors() {
            let v = tt(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
            let mut out = vec![T::from_f64(0.0); 6];
            let e = interp::slerp_nd_into(&mut out, &v, &v, &tt(&[0.5]), 1).unwrap_err();
            assert!(matches!(e, CoreError::InvalidArgument { arg: "p0", .. }), "{e:?}");
            let e = interp::slerp_nd_into(&mut out[..5], &v, &v, &tt(&[0.5]), 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "out", .. }), "{e:?}");
            let e = interp::slerp_nd_into(&mut out, &v[..4], &v, &tt(&[0.5]), 2).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "p0", expected: "3 or 1".into(), got: 2 });
            let e = interp::slerp_nd_into(&mut out, &v, &v, &tt(&[0.5, 0.5, 0.5]), 3).unwrap_err();
            assert_eq!(e, CoreError::Length { arg: "t", expected: "2 or 1".into(), got: 3 });
            let bad = tt(&[1.0, 0.0, 0.0, 0.0, 1.1, 0.0]);
            let e = interp::slerp_nd_into(&mut out, &v, &bad, &tt(&[0.5]), 3).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "p1", index: 1, of: "vector", .. }), "{e:?}");
            let nan = tt(&[1.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]);
            let e = interp::slerp_nd_into(&mut out, &nan, &v, &tt(&[0.5]), 3).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "p0", index: 1 });
            let e = interp::slerp_nd_into(&mut out, &v, &v, &tt(&[0.5, f64::NAN]), 3).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 1 });
        }

        // ---- Euler

        proptest! {
            #![proptest_config(config())]

            /// q -> angles -> q for all 24 sequences, radians and degrees.
            #[test]
            fn test_euler_into_round_trip(
                qs in prop::collection::vec(unit_t(), 4),
                k in 0usize..12,
                lower in any::<bool>(),
                degrees in any::<bool>(),
            ) {
                let seq = EulerSeq::parse(&seq_name(k, lower)).unwrap();
                let mut ang = vec![[T::from_f64(0.0); 3]; 4];
                euler::as_euler_into(&mut ang, &qs, seq, degrees).unwrap();
                let mut back = zeros4(4);
                euler::from_euler_into(&mut back, &ang, seq, degrees).unwrap();
                for i in 0..4 {
                    let d = rot_dist(ld4(&back[i]), ld4(&qs[i]));
                    prop_assert!(d < ROT_TOL, "{} {:?}: {:e}", seq_name(k, lower), ang[i], d);
                    let scalar = euler::as_euler(seq, ld4(&qs[i]));
                    let unit = if degrees { 180.0 / PI } else { 1.0 };
                    for j in 0..3 {
                        // an angle at ±π may come out as +π in one kernel and −π in the other
                        // (rounding decides; both are in range and mean the same rotation)
                        let a = ang[i][j].to_f64() / unit;
                        let d = (a - scalar[j]).rem_euclid(2.0 * PI);
                        let d = d.min(2.0 * PI - d);
                        prop_assert!(d <= 4e-6, "{} {:?}: batch {a} scalar {}", seq_name(k, lower), ld4(&qs[i]), scalar[j]);
                    }
                }
            }

            /// angles -> q -> angles, away from gimbal lock.
            #[test]
            fn test_euler_into_angles_round_trip(
                k in 0usize..12,
                lower in any::<bool>(),
                a0 in -PI..PI,
                a2 in -PI..PI,
                m in 0.05f64..0.95,
            ) {
                let seq = EulerSeq::parse(&seq_name(k, lower)).unwrap();
                let a1 = if is_proper(seq) { m * PI } else { (m - 0.5) * PI };
                let a = [[T::from_f64(a0), T::from_f64(a1), T::from_f64(a2)]];
                let mut qo = zeros4(1);
                euler::from_euler_into(&mut qo, &a, seq, false).unwrap();
                let mut b = vec![[T::from_f64(0.0); 3]];
                euler::as_euler_into(&mut b, &qo, seq, false).unwrap();
                for j in 0..3 {
                    prop_assert!(ang_diff(a[0][j].to_f64(), b[0][j].to_f64()) < ANG_TOL, "{:?} vs {:?}", a, b);
                }
            }
        }

        #[test]
        fn test_euler_into_errors_and_units() {
            let seq = EulerSeq::parse("zyx").unwrap();
            let z = T::from_f64(0.0);
            let mut out = zeros4(3);
            let ang = [[z; 3], [z; 3], [z, T::from_f64(f64::NAN), z]];
            let e = euler::from_euler_into(&mut out, &ang, seq, true).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "angles", index: 2 });
            let e = euler::from_euler_into(&mut out, &ang[..2], seq, true).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "angles", .. }), "{e:?}");
            let mut a = vec![[z; 3]; 2];
            let e = euler::as_euler_into(&mut a, &[q(IDENTITY), q([0.0, 0.0, 0.0, 2.0])], seq, false).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q", index: 1, .. }), "{e:?}");
            // degrees and radians agree
            let mut d = zeros4(1);
            let mut r = zeros4(1);
            euler::from_euler_into(&mut d, &[[T::from_f64(90.0), T::from_f64(-30.0), T::from_f64(45.0)]], seq, true).unwrap();
            euler::from_euler_into(&mut r, &[[T::from_f64(FRAC_PI_2), T::from_f64(-PI / 6.0), T::from_f64(PI / 4.0)]], seq, false).unwrap();
            assert!(max_abs_diff(&ld4(&d[0]), &ld4(&r[0])) < TOL);
        }

        #[test]
        fn test_lin_euler_into() {
            let e0 = [[T::from_f64(0.1), T::from_f64(0.2), T::from_f64(0.3)]];
            let e1 = [[T::from_f64(1.0), T::from_f64(-2.0), T::from_f64(3.0)]];
            let mut out = vec![[T::from_f64(0.0); 3]; 3];
            euler::lin_euler_into(&mut out, &e0, &e1, &tt(&[0.0, 1.0, 0.5])).unwrap();
            assert_eq!(out[0], e0[0]);
            assert_eq!(out[1], e1[0]);
            for k in 0..3 {
                let want = 0.5 * (e0[0][k].to_f64() + e1[0][k].to_f64());
                assert!((out[2][k].to_f64() - want).abs() < TOL);
            }
            let bad = [[T::from_f64(0.0), T::from_f64(f64::NAN), T::from_f64(0.0)]];
            let e = euler::lin_euler_into(&mut out, &e0, &bad, &tt(&[0.5])).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "e1", index: 0 });
        }

        // ---- matrices

        proptest! {
            #![proptest_config(config())]

            /// as_matrix_into / from_matrix_into round trip, 3x3 and homogeneous 4x4.
            #[test]
            fn test_matrix_into_round_trip(qs in prop::collection::vec(unit_t(), 3)) {
                for dim in [3usize, 4] {
                    let sz = dim * dim;
                    let mut m = vec![T::from_f64(7.0); 3 * sz];
                    matrix::as_matrix_into(&mut m, &qs, dim).unwrap();
                    let mut back = zeros4(3);
                    matrix::from_matrix_into(&mut back, &m, dim).unwrap();
                    for i in 0..3 {
                        let d = rot_dist(ld4(&back[i]), ld4(&qs[i]));
                        prop_assert!(d < ROT_TOL, "dim {}: {:e}", dim, d);
                        prop_assert!(back[i][3].to_f64() >= 0.0);
                        let blk = &m[i * sz..(i + 1) * sz];
                        let want = matrix::as_matrix(ld4(&qs[i]));
                        for k in 0..9 {
                            prop_assert!((blk[(k / 3) * dim + k % 3].to_f64() - want[k]).abs() < TOL);
                        }
                        if dim == 4 {
                            let h = ld(&[blk[3], blk[7], blk[11], blk[12], blk[13], blk[14], blk[15]]);
                            prop_assert_eq!(h, vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
                        }
                    }
                }
            }

            /// LinMat with projection at t = 1/2 is the slerp midpoint (short path).
            #[test]
            fn test_lin_mat_projected_midpoint_is_slerp((a, b, _axis, _angle) in rel_pair(0.0..0.9 * PI)) {
                let (q0, q1) = (q(a), q(b));
                let mut m = vec![T::from_f64(0.0); 18];
                matrix::as_matrix_into(&mut m, &[q0, q1], 3).unwrap();
                let mut out = vec![T::from_f64(0.0); 9];
                matrix::lin_mat_into(&mut out, &m[..9], &m[9..], &tt(&[0.5]), 3, true).unwrap();
                let mut s = zeros4(1);
                interp::slerp_into(&mut s, &[q0], &[q1], &tt(&[0.5]), Path::Short).unwrap();
                let want = matrix::as_matrix(ld4(&s[0]));
                prop_assert!(max_abs_diff(&ld(&out), &want) < 10.0 * TOL);
            }
        }

        #[test]
        fn test_from_matrix_into_errors() {
            let i3 = tt(&diag(1.0, 1.0, 1.0));
            let refl = tt(&diag(1.0, -1.0, 1.0));
            let rank1 = tt(&diag(0.0, 2.0, 0.0));
            let mut out = zeros4(3);
            let e = matrix::from_matrix_into(&mut out, &[i3.clone(), i3.clone(), refl].concat(), 3).unwrap_err();
            match &e {
                CoreError::Degenerate { arg: "m", index: 2, what } => assert!(what.contains("reflection"), "{what}"),
                other => panic!("{other:?}"),
            }
            let e = matrix::from_matrix_into(&mut out, &[i3.clone(), rank1, i3.clone()].concat(), 3).unwrap_err();
            match &e {
                CoreError::Degenerate { arg: "m", index: 1, what } => assert!(what.contains("unique"), "{what}"),
                other => panic!("{other:?}"),
            }
            let mut nan = [i3.clone(), i3.clone(), i3.clone()].concat();
            nan[9 + 4] = T::from_f64(f64::NAN);
            let e = matrix::from_matrix_into(&mut out, &nan, 3).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "m", index: 1 });
            let e = matrix::from_matrix_into(&mut out, &i3, 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "m", got: 9, .. }), "{e:?}");
            let e = matrix::from_matrix_into(&mut out, &tt(&[1.0; 12]), 2).unwrap_err();
            assert!(matches!(e, CoreError::InvalidArgument { arg: "m", .. }), "{e:?}");
            // a 4x4 must be homogeneous
            let mut h = tt(&[
                1.0, 0.0, 0.0, 5.0, 0.0, 1.0, 0.0, 6.0, 0.0, 0.0, 1.0, 7.0, 0.0, 0.0, 0.0, 1.0,
            ]);
            let mut one = zeros4(1);
            matrix::from_matrix_into(&mut one, &h, 4).unwrap();
            assert_eq!(ld4(&one[0]), IDENTITY);
            h[13] = T::from_f64(0.5);
            let e = matrix::from_matrix_into(&mut one, &h, 4).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "m", index: 0, .. }), "{e:?}");
            // as_matrix_into validates its quaternions
            let mut m = vec![T::from_f64(0.0); 18];
            let e = matrix::as_matrix_into(&mut m, &[q(IDENTITY), q([0.0, 0.5, 0.0, 0.5])], 3).unwrap_err();
            assert!(matches!(e, CoreError::NotUnit { arg: "q", index: 1, .. }), "{e:?}");
        }

        #[test]
        fn test_lin_mat_into_endpoints() {
            let r0 = matrix::as_matrix(convert::from_axis_angle([1.0, 1.0, 0.0], 0.7));
            let r1 = matrix::as_matrix(convert::from_axis_angle([0.0, 1.0, 2.0], -1.3));
            let (m0, m1) = (tt(&r0), tt(&r1));
            let mut out = vec![T::from_f64(0.0); 27];
            matrix::lin_mat_into(&mut out, &m0, &m1, &tt(&[0.0, 1.0, 0.5]), 3, false).unwrap();
            assert_eq!(&out[..9], &m0[..]);
            assert_eq!(&out[9..18], &m1[..]);
            for k in 0..9 {
                assert!((out[18 + k].to_f64() - 0.5 * (r0[k] + r1[k])).abs() < TOL);
            }
            matrix::lin_mat_into(&mut out, &m0, &m1, &tt(&[0.0, 1.0, 0.5]), 3, true).unwrap();
            assert!(max_abs_diff(&ld(&out[..9]), &r0) < 4.0 * TOL);
            assert!(max_abs_diff(&ld(&out[9..18]), &r1) < 4.0 * TOL);
            // the projected blend is a rotation
            let p: Mat3 = std::array::from_fn(|k| out[18 + k].to_f64());
            let pt = [p[0], p[3], p[6], p[1], p[4], p[7], p[2], p[5], p[8]];
            assert!(max_abs_diff(&mat_mul(&p, &pt), &diag(1.0, 1.0, 1.0)) < 4.0 * TOL);
            // 4x4: the translation is blended, the bottom row kept
            let h0 = tt(&[r0[0], r0[1], r0[2], 1.0, r0[3], r0[4], r0[5], 2.0, r0[6], r0[7], r0[8], 3.0, 0.0, 0.0, 0.0, 1.0]);
            let h1 = tt(&[r1[0], r1[1], r1[2], -1.0, r1[3], r1[4], r1[5], 0.0, r1[6], r1[7], r1[8], 5.0, 0.0, 0.0, 0.0, 1.0]);
            let mut o4 = vec![T::from_f64(9.0); 16];
            matrix::lin_mat_into(&mut o4, &h0, &h1, &tt(&[0.5]), 4, true).unwrap();
            assert_eq!(ld(&[o4[3], o4[7], o4[11]]), vec![0.0, 1.0, 4.0]);
            assert_eq!(ld(&o4[12..]), vec![0.0, 0.0, 0.0, 1.0]);
        }

        #[test]
        fn test_lin_mat_into_half_turn_midpoint_error() {
            // identity and the half turn about z: the blend at 1/2 is diag(0, 0, 1), rank 1
            let m0 = tt(&diag(1.0, 1.0, 1.0));
            let m1 = tt(&diag(-1.0, -1.0, 1.0));
            let mut out = vec![T::from_f64(0.0); 27];
            let t = tt(&[0.25, 0.5, 0.75]);
            let e = matrix::lin_mat_into(&mut out, &m0, &m1, &t, 3, true).unwrap_err();
            match &e {
                CoreError::Degenerate { arg: "t", index: 1, what } => assert!(what.contains("unique"), "{what}"),
                other => panic!("{other:?}"),
            }
            // without projection the raw blend is returned
            matrix::lin_mat_into(&mut out, &m0, &m1, &t, 3, false).unwrap();
            assert_eq!(ld(&out[9..18]), diag(0.0, 0.0, 1.0).to_vec());
            // a quarter of the way the projection is the identity (blend diag(.5, .5, 1))
            let mut one = vec![T::from_f64(0.0); 9];
            matrix::lin_mat_into(&mut one, &m0, &m1, &tt(&[0.25]), 3, true).unwrap();
            assert!(max_abs_diff(&ld(&one), &diag(1.0, 1.0, 1.0)) < TOL);
        }

        // ---- algebra kernels

        proptest! {
            #![proptest_config(config())]

            #[test]
            fn test_exp_log_power_into(qs in prop::collection::vec(unit_t(), 3)) {
                let mut l = zeros4(3);
                ops::log_into(&mut l, &qs).unwrap();
                let mut e = zeros4(3);
                ops::exp_into(&mut e, &l).unwrap();
                let mut h = zeros4(3);
                ops::power_into(&mut h, &qs, &tt(&[0.5])).unwrap();
                let mut hh = zeros4(3);
                ops::multiply_into(&mut hh, &h, &h).unwrap();
                for i in 0..3 {
                    prop_assert!(max_abs_diff(&ld4(&e[i]), &ld4(&qs[i])) < TOL);
                    prop_assert!(max_abs_diff(&ld4(&hh[i]), &ld4(&qs[i])) < TOL);
                }
            }

            #[test]
            fn test_canonical_unflip_into(
                qs in prop::collection::vec(unit_t(), 12),
                flips in prop::collection::vec(any::<bool>(), 12),
                len in prop::sample::select(vec![1usize, 2, 3, 4, 6, 12]),
            ) {
                let mut c = zeros4(12);
                ops::canonical_into(&mut c, &qs).unwrap();
                for i in 0..12 {
                    prop_assert_eq!(bits4(&c[i]), bits4(&q(quat::canonical(ld4(&qs[i])))));
                    prop_assert!(c[i][3].to_f64() >= 0.0);
                }
                // a smooth-ish series with random sign flips
                let mut series = qs.clone();
                for i in 1..12 {
                    let p = ld4(&series[i - 1]);
                    let mut n = quat::normalize(quat::add(p, quat::scale(ld4(&qs[i]), 0.3)));
                    if flips[i] {
                        n = quat::neg(n);
                    }
                    series[i] = q(n);
                }
                let mut u = zeros4(12);
                ops::unflip_into(&mut u, &series, len).unwrap();
                for i in 0..12 {
                    let qi = ld4(&series[i]);
                    if i % len == 0 {
                        prop_assert_eq!(bits4(&u[i]), bits4(&series[i]));
                        continue;
                    }
                    let prev = ld4(&u[i - 1]);
                    let want = if quat::dot(prev, qi) < 0.0 { quat::neg(qi) } else { qi };
                    prop_assert_eq!(bits4(&u[i]), bits4(&q(want)));
                    prop_assert!(quat::dot(prev, ld4(&u[i])) >= 0.0);
                }
            }

            #[test]
            fn test_angle_between_into(p in unit_t(), qs in prop::collection::vec(unit_t(), 3)) {
                let mut out = vec![T::from_f64(0.0); 3];
                ops::angle_between_into(&mut out, &[p], &qs).unwrap();
                for i in 0..3 {
                    let want = quat::angle_between(quat::normalize(ld4(&p)), quat::normalize(ld4(&qs[i])));
                    prop_assert_eq!(out[i].to_f64().to_bits(), T::from_f64(want).to_f64().to_bits());
                }
            }

            #[test]
            fn test_axis_angle_rotvec_into(qs in prop::collection::vec(unit_t(), 3), degrees in any::<bool>()) {
                let z = T::from_f64(0.0);
                let mut axis = vec![[z; 3]; 3];
                let mut angle = vec![z; 3];
                convert::as_axis_angle_into(&mut axis, &mut angle, &qs, degrees).unwrap();
                let mut back = zeros4(3);
                convert::from_axis_angle_into(&mut back, &axis, &angle, degrees).unwrap();
                let mut rv = vec![[z; 3]; 3];
                convert::as_rotvec_into(&mut rv, &qs, degrees).unwrap();
                let mut back2 = zeros4(3);
                convert::from_rotvec_into(&mut back2, &rv, degrees).unwrap();
                for i in 0..3 {
                    prop_assert!(rot_dist(ld4(&back[i]), ld4(&qs[i])) < ROT_TOL);
                    prop_assert!(rot_dist(ld4(&back2[i]), ld4(&qs[i])) < ROT_TOL);
                }
            }
        }

        #[test]
        fn test_unflip_into_errors() {
            let g = q(IDENTITY);
            let mut out = zeros4(4);
            let e = ops::unflip_into(&mut out, &[g; 4], 0).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "q", .. }), "{e:?}");
            let e = ops::unflip_into(&mut out, &[g; 4], 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "q", .. }), "{e:?}");
            let e = ops::unflip_into(&mut out, &[g; 3], 3).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "q", got: 3, .. }), "{e:?}");
            let nan = T::from_f64(f64::NAN);
            let e = ops::unflip_into(&mut out, &[g, g, [nan; 4], g], 2).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "q", index: 2 });
            // named: a flipped middle item is put back
            let a = q(convert::from_axis_angle([0.0, 0.0, 1.0], 0.1));
            let b = q(quat::neg(convert::from_axis_angle([0.0, 0.0, 1.0], 0.2)));
            let c = q(convert::from_axis_angle([0.0, 0.0, 1.0], 0.3));
            ops::unflip_into(&mut out, &[a, b, c, c], 4).unwrap();
            assert_eq!(bits4(&out[0]), bits4(&a));
            assert_eq!(bits4(&out[1]), bits4(&q(quat::neg(ld4(&b)))));
            assert_eq!(bits4(&out[2]), bits4(&c));
        }

        #[test]
        fn test_ops_degenerate_errors() {
            let g = q(IDENTITY);
            let z = [T::from_f64(0.0); 4];
            let mut out = zeros4(3);
            let e = ops::inverse_into(&mut out, &[g, z, g]).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "q", index: 1, .. }), "{e:?}");
            let e = ops::normalize_into(&mut out, &[g, g, z]).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "q", index: 2, .. }), "{e:?}");
            let e = ops::log_into(&mut out, &[z]).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "q", index: 0, .. }), "{e:?}");
            let e = ops::power_into(&mut out, &[g], &tt(&[0.5, f64::NAN, 0.5])).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "t", index: 1 });
            let e = ops::multiply_into(&mut out, &[g; 2], &[g]).unwrap_err();
            assert!(matches!(e, CoreError::Length { arg: "p", .. }), "{e:?}");
            // zero axis
            let mut one = zeros4(1);
            let e = convert::from_axis_angle_into(&mut one, &[[T::from_f64(0.0); 3]], &tt(&[1.0]), false).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "axis", index: 0, .. }), "{e:?}");
        }

        #[test]
        fn test_glm_into_non_finite_is_error() {
            // |x| a little above 1 and y = -x: cos theta < -1, acos gives NaN
            let z = T::from_f64(0.0);
            let x = [T::from_f64(1.001), z, z, z];
            let y = [T::from_f64(-1.001), z, z, z];
            let mut out = zeros4(2);
            let e = glm::glm_into(&mut out, &[q(IDENTITY), x], &[q(IDENTITY), y], &tt(&[0.3]), GlmOp::Mix).unwrap_err();
            assert!(matches!(e, CoreError::Degenerate { arg: "y", index: 1, .. }), "{e:?}");
            let e = glm::glm_into(&mut out, &[x], &[y], &tt(&[0.3, f64::NAN]), GlmOp::Lerp).unwrap_err();
            assert_eq!(e, CoreError::NonFinite { arg: "a", index: 1 });
            // exactly antipodal unit inputs (x.y = -1 < -1 + eps) are refused by mix at any a,
            // even where GLM's formula happens to give a finite number (a = 1/2 gives 0)
            // (components exactly representable, so that x.y is exactly -1 in either precision)
            let u = q([0.5, -0.5, 0.5, 0.5]);
            let nu = q(quat::neg(ld4(&u)));
            for a in [0.5, 0.3] {
                let e = glm::glm_into(&mut out, &[u], &[u, nu], &tt(&[a]), GlmOp::Mix).unwrap_err();
                assert!(matches!(e, CoreError::Degenerate { arg: "y", index: 1, .. }), "{e:?}");
            }
            // GLM's slerp takes the short way and has no such problem: y = -x gives x
            glm::glm_into(&mut out, &[u], &[u, nu], &tt(&[0.3]), GlmOp::Slerp).unwrap();
            assert!(max_abs_diff(&ld4(&out[1]), &ld4(&u)) < TOL);
        }
    };
}

mod batch_f32 {
    impl_batch_tests!(f32, 1e-6, 4e-6, 1e-4, 2e-6);
}

mod batch_f64 {
    impl_batch_tests!(f64, 1e-13, 1e-13, 1e-9, 1e-13);
}
