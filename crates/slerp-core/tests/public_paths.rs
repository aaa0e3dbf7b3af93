//! The public paths of the crate: the flat ones of before the strata folders
//! (`slerp_core::quat::mul`, `slerp_core::track::Track`, ...) and the folders' own
//! (`slerp_core::base::quat::mul`, `slerp_core::curves::track::Track`, ...) name the same items.
//! A move that drops a re-export fails to compile here; a re-export of a different item (a
//! copy, a shadowing name) fails the asserts: two functions or types are the same item exactly
//! when their item types have the same `TypeId` (every fn item has a type of its own).

use std::any::{Any, TypeId};

fn id<T: Any>(_: &T) -> TypeId {
    TypeId::of::<T>()
}

/// Each `old => new` pair of functions (or constants' types) is one item.
macro_rules! same_fns {
    ($($old:path => $new:path),* $(,)?) => {{
        let mut n = 0;
        $(
            assert_eq!(
                id(&$old),
                id(&$new),
                "{} is not {}",
                stringify!($old),
                stringify!($new)
            );
            n += 1;
        )*
        n
    }};
}

/// Each `old => new` pair of types is one type.
macro_rules! same_types {
    ($($old:ty => $new:ty),* $(,)?) => {{
        let mut n = 0;
        $(
            assert_eq!(
                TypeId::of::<$old>(),
                TypeId::of::<$new>(),
                "{} is not {}",
                stringify!($old),
                stringify!($new)
            );
            n += 1;
        )*
        n
    }};
}

#[test]
fn base_paths() {
    use slerp_core as c;
    let n = same_fns![
        c::quat::mul => c::base::quat::mul,
        c::quat::power => c::base::quat::power,
        c::quat::canonical => c::base::quat::canonical,
        c::batch::check_finite::<f64> => c::base::batch::check_finite::<f64>,
        c::batch::check_unit::<f32> => c::base::batch::check_unit::<f32>,
        c::real::store::<f32, 4> => c::base::real::store::<f32, 4>,
    ];
    let m = same_types![
        c::Quat => c::base::quat::Quat,
        c::CoreError => c::base::error::CoreError,
        c::error::CoreError => c::base::error::CoreError,
        c::Result<()> => c::base::error::Result<()>,
    ];
    assert_eq!((n, m), (6, 4));
    // the root's own re-exports of the base
    fn real_of<T: c::Real>(x: T) -> f64 {
        x.to_f64()
    }
    assert_eq!(real_of(0.5f32), c::base::real::Real::to_f64(0.5f32));
    assert_eq!(
        c::base::quat::mul([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0]),
        [1.0, 0.0, 0.0, 0.0]
    );
}

#[test]
fn simd_paths() {
    use slerp_core as c;
    let n = same_fns![
        c::fastmath::sin => c::simd::fastmath::sin,
        c::fastmath::atan2_pos => c::simd::fastmath::atan2_pos,
        c::par::threads => c::simd::par::threads,
        c::par::set_threads => c::simd::par::set_threads,
        c::par::simd_level => c::simd::par::simd_level,
    ];
    assert_eq!(n, 5);
    assert_eq!(c::lanes::LANES, c::simd::lanes::LANES);
    assert_eq!(c::fastmath::SIN_RANGE, c::simd::fastmath::SIN_RANGE);
}

#[test]
fn kernel_paths() {
    use slerp_core as c;
    let n = same_fns![
        c::interp::slerp => c::kernels::interp::slerp,
        c::interp::nlerp => c::kernels::interp::nlerp,
        c::interp::lerp => c::kernels::interp::lerp,
        c::interp::slerp_into::<f64> => c::kernels::interp::slerp_into::<f64>,
        c::interp::nlerp_into::<f32> => c::kernels::interp::nlerp_into::<f32>,
        c::interp::lerp_into::<f64> => c::kernels::interp::lerp_into::<f64>,
        c::interp::slerp_nd_into::<f64> => c::kernels::interp::slerp_nd_into::<f64>,
        c::euler::from_euler_into::<f64> => c::kernels::euler::from_euler_into::<f64>,
        c::euler::as_euler_into::<f64> => c::kernels::euler::as_euler_into::<f64>,
        c::euler::lin_euler_into::<f64> => c::kernels::euler::lin_euler_into::<f64>,
        c::euler::as_euler => c::kernels::euler::as_euler,
        c::euler_axes::from_euler_axes_into::<f64> => c::kernels::euler_axes::from_euler_axes_into::<f64>,
        c::matrix::as_matrix_into::<f64> => c::kernels::matrix::as_matrix_into::<f64>,
        c::matrix::from_matrix_into::<f64> => c::kernels::matrix::from_matrix_into::<f64>,
        c::matrix::lin_mat_into::<f64> => c::kernels::matrix::lin_mat_into::<f64>,
        c::convert::from_rotvec_into::<f64> => c::kernels::convert::from_rotvec_into::<f64>,
        c::convert::as_rotvec_into::<f64> => c::kernels::convert::as_rotvec_into::<f64>,
        c::convert::from_axis_angle_into::<f64> => c::kernels::convert::from_axis_angle_into::<f64>,
        c::convert::as_axis_angle_into::<f64> => c::kernels::convert::as_axis_angle_into::<f64>,
        c::ops::multiply_into::<f64> => c::kernels::ops::multiply_into::<f64>,
        c::ops::angle_between_into::<f64> => c::kernels::ops::angle_between_into::<f64>,
        c::ops::power_into::<f64> => c::kernels::ops::power_into::<f64>,
        c::rotate::rotate_into::<f64> => c::kernels::rotate::rotate_into::<f64>,
        c::vectors::align_vectors::<f64> => c::kernels::vectors::align_vectors::<f64>,
        c::vectors::from_two_vectors_into::<f64> => c::kernels::vectors::from_two_vectors_into::<f64>,
        c::vectors::look_rotation_into::<f64> => c::kernels::vectors::look_rotation_into::<f64>,
        c::stats::mean_into::<f64> => c::kernels::stats::mean_into::<f64>,
        c::glm::mix::<f32> => c::kernels::glm::mix::<f32>,
        c::glm::glm_into::<f32> => c::kernels::glm::glm_into::<f32>,
        c::ik::two_bone_ik_into::<f64> => c::kernels::ik::two_bone_ik_into::<f64>,
    ];
    let m = same_types![
        c::Path => c::kernels::interp::Path,
        c::interp::Path => c::kernels::interp::Path,
        c::euler::EulerSeq => c::kernels::euler::EulerSeq,
        c::euler_axes::AxesSeq => c::kernels::euler_axes::AxesSeq,
        c::glm::GlmOp => c::kernels::glm::GlmOp,
        c::vectors::ForwardAxis => c::kernels::vectors::ForwardAxis,
    ];
    assert_eq!((n, m), (30, 6));
    let (a, b) = ([0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0]);
    assert_eq!(
        c::interp::slerp(a, b, 0.25, c::Path::Short),
        c::kernels::interp::slerp(a, b, 0.25, c::kernels::interp::Path::Short)
    );
}

#[test]
fn curve_paths() {
    use slerp_core as c;
    let n = same_fns![
        c::track::Track::new => c::curves::track::Track::new,
        c::track::Track::with_tangents => c::curves::track::Track::with_tangents,
        c::track::Track::with_tcb => c::curves::track::Track::with_tcb,
        c::track::Track::eval_into::<f64> => c::curves::track::Track::eval_into::<f64>,
        c::track::Track::angular_into::<f64> => c::curves::track::Track::angular_into::<f64>,
        c::track::Method::parse => c::curves::track::Method::parse,
        c::track::Extrapolate::parse => c::curves::track::Extrapolate::parse,
        c::controls::double => c::curves::controls::double,
        c::controls::bisect => c::curves::controls::bisect,
        c::series::allocate_frames => c::curves::series::allocate_frames,
        c::series::allocate_frames_for::<f64> => c::curves::series::allocate_frames_for::<f64>,
        c::series::local_speed_into::<f64> => c::curves::series::local_speed_into::<f64>,
        c::series::double_into::<f64> => c::curves::series::double_into::<f64>,
        c::series::bisect_into::<f64> => c::curves::series::bisect_into::<f64>,
        c::jet::angular => c::curves::jet::angular,
    ];
    let m = same_types![
        c::track::Track => c::curves::track::Track,
        c::track::Method => c::curves::track::Method,
        c::track::Extrapolate => c::curves::track::Extrapolate,
        c::controls::Placement => c::curves::controls::Placement,
        c::controls::Tcb<'static> => c::curves::controls::Tcb<'static>,
        c::jet::Jet => c::curves::jet::Jet,
        c::vtrack::VecTrack => c::curves::vtrack::VecTrack,
        c::vtrack::VecInterp => c::curves::vtrack::VecInterp,
    ];
    assert_eq!((n, m), (15, 8));
    assert_eq!(c::track::CYCLE_TOL, c::curves::track::CYCLE_TOL);
    // a track built through the old path evaluates through the new one
    let q = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.0]];
    let tr = c::track::Track::new(
        &[0.0, 1.0],
        &q,
        c::track::Method::Slerp,
        c::curves::track::Extrapolate::Clamp,
        None,
    )
    .unwrap();
    let tr: &c::curves::track::Track = &tr;
    let mut out = [[0.0f64; 4]; 1];
    tr.eval_into(&mut out, &[0.5]).unwrap();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((out[0][2] - h).abs() < 1e-15 && (out[0][3] - h).abs() < 1e-15);
}

#[test]
fn anim_and_reduce_paths() {
    use slerp_core as c;
    let n = same_fns![
        c::fk::forward_kinematics_into => c::anim::fk::forward_kinematics_into,
        c::fk::blend_into => c::anim::fk::blend_into,
        c::skeleton::order_joints => c::anim::skeleton::order_joints,
        c::skeleton::Skeleton::new => c::anim::skeleton::Skeleton::new,
        c::clip::cubicspline_rotation_track => c::anim::clip::cubicspline_rotation_track,
        c::reduce::shell_errors_into => c::reduce::shell_errors_into,
    ];
    let m = same_types![
        c::skeleton::Skeleton => c::anim::skeleton::Skeleton,
        c::clip::Clip => c::anim::clip::Clip,
        c::clip::Sampler => c::anim::clip::Sampler,
        c::clip::Cursors => c::anim::clip::Cursors,
        c::clip::JointChannels => c::anim::clip::JointChannels,
        c::clip::RotChannel => c::anim::clip::RotChannel,
        c::reduce::Settings => c::reduce::Settings,
        c::reduce::Quantize => c::reduce::Quantize,
        c::reduce::Role => c::reduce::Role,
    ];
    assert_eq!((n, m), (6, 9));
}

#[test]
fn distinct_items_are_told_apart() {
    // the check itself: two functions of one signature, or two types, are not "the same"
    use slerp_core as c;
    assert_ne!(id(&c::interp::slerp), id(&c::interp::nlerp));
    assert_ne!(id(&c::base::quat::mul), id(&c::quat::power));
    assert_ne!(
        TypeId::of::<c::track::Method>(),
        TypeId::of::<c::track::Extrapolate>()
    );
}
