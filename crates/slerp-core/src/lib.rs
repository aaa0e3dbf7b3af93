//! # slerp-core
//!
//! The maths of the slerp toolkit: interpolation of 3D rotations after Ken Shoemake's
//! "Animating rotation with quaternion curves" (SIGGRAPH 1985), in pure Rust, no I/O.
//!
//! ## Conventions
//! * Quaternions are `[x, y, z, w]` (scalar last), Hamilton product, active rotations:
//!   `q v q*` rotates the vector `v`. `q` and `-q` are the same rotation.
//! * Matrices are row-major and act on column vectors.
//! * Scalar kernels work on `[f64; 4]`; batch kernels (`*_into(out, ...)`) read and write `f32`
//!   or `f64` slices and compute in `f64` (see [`real`]). A batch input holds either as many
//!   items as `out` or exactly one, which is then used for every output.
//! * Batch kernels validate their inputs and return [`CoreError`] naming the argument and the
//!   first offending item; they never panic on bad data.
//!
//! ## Layers
//! The source is in seven folders, each a layer that uses only the layers above it in this list
//! (`tests/layers.rs` checks it); every module is also re-exported at the crate root, so
//! `slerp_core::quat` and `slerp_core::base::quat` are the same module.
//!
//! | folder | holds |
//! |---|---|
//! | [`base`] | [`error`], [`real`] (f32 / f64 storage), [`quat`] (the algebra on `[f64; 4]`), [`batch`] (slice checks) |
//! | [`codec`] | [`codec::meshopt`]: meshoptimizer's codecs and filters (glTF's `EXT_meshopt_compression`), bytes only |
//! | [`simd`] | [`lanes`] (structure-of-arrays blocks), [`fastmath`] (branch-free sin / cos / atan2), [`par`] (threads, `dispatch!`) |
//! | [`kernels`] | scalar and batch kernels on rotations: [`interp`], [`euler`], [`euler_axes`], [`matrix`], [`convert`], [`ops`], [`rotate`], [`vectors`], [`stats`], [`decompose`], [`glm`], [`ik`] |
//! | [`curves`] | curves through keys: [`track`], [`controls`], [`jet`], [`vtrack`], [`series`] (and the segment kinds: arcs, Hermite, the rotation spline) |
//! | [`anim`] | the animation runtime: [`skeleton`], [`clip`], [`fk`] |
//! | [`reduce`] | the offline reduction of whole clips (keys removed within an object-space bound) |
//!
//! ## Map of the lecture
//! | lecture | here |
//! |---|---|
//! | LinEuler | [`euler::lin_euler_into`] |
//! | LinMat (+ projection) | [`matrix::lin_mat_into`] |
//! | Lerp | [`interp::lerp`] |
//! | nlerp | [`interp::nlerp`] |
//! | Slerp on S³ | [`interp::slerp`] |
//! | Slerp in R^n | [`interp::slerp_nd_into`] |
//! | GLM `mix` | [`glm::mix`] |
//! | `q0 (q0⁻¹q1)^t` and the other power forms | [`quat::power`], [`quat::mul`] |
//! | keyframe series (step, nlerp, slerp, squad, Bézier, ...) | [`track::Track`] |
//! | Squad inner points, Bézier controls, Double, Bisect | [`controls`] |
//! | frames allocated by angle, V(q_i) | [`series::allocate_frames`], [`series::local_speed_into`] |
//! | exact angular velocity and acceleration | [`jet`], [`track::Track::angular_into`] |
//! | (beyond) rotating vectors, rotations from vectors, the mean | [`rotate`], [`vectors`], [`stats`] |

// `!(x <= y)` is the crate's idiom for "not within bounds, or NaN": the negation is what makes
// NaN count as bad. Index loops over lanes are the form LLVM vectorises.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

pub mod anim;
pub mod base;
pub mod codec;
pub mod curves;
pub mod kernels;
pub mod reduce;
pub mod simd;

// Every module at the crate root too, as in the flat layout before the folders
// (`slerp_core::quat::mul`, `slerp_core::track::Track`, ...): the paths of users, of the
// binding and of the crate itself (`crate::track::...`) keep working.
pub(crate) use anim::multi;
pub use anim::{clip, fk, skeleton};
pub use base::{batch, error, quat, real};
pub(crate) use curves::{arcs, hermite, rspline};
pub use curves::{controls, jet, series, track, vtrack};
/// Rigid motions: the dual-quaternion kernels ([`kernels::rigid`]) and keyed motions
/// ([`curves::rigid_track`]) under one path, `slerp_core::rigid`.
pub mod rigid {
    pub use crate::curves::rigid_track::{RigidMethod, RigidTrack};
    pub use crate::kernels::rigid::*;
}
pub use kernels::{
    convert, decompose, euler, euler_axes, glm, ik, interp, interp32, matrix, ops, rotate,
    scipy_compat, stats, vectors,
};
pub use simd::{fastmath, fastmath32, lanes, par};

pub use error::{CoreError, Result};
pub use interp::Path;
pub use quat::Quat;
pub use real::Real;
