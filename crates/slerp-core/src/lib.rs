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
pub(crate) mod arcs;
pub mod batch;
pub mod controls;
pub mod convert;
pub mod error;
pub mod euler;
pub mod euler_axes;
pub mod fastmath;
pub mod fk;
pub mod glm;
pub(crate) mod hermite;
pub mod interp;
pub mod jet;
pub mod lanes;
pub mod matrix;
pub mod ops;
pub mod par;
pub mod quat;
pub mod real;
pub mod reduce;
pub mod rotate;
pub(crate) mod rspline;
pub mod series;
pub mod skeleton;
pub mod stats;
pub mod track;
pub mod vectors;
pub mod vtrack;

pub use anim::clip;
pub(crate) use anim::multi;

pub use error::{CoreError, Result};
pub use interp::Path;
pub use quat::Quat;
pub use real::Real;
