//! The rotation kernels, scalar and batch: interpolation of two rotations ([`interp`], the
//! lecture's Lerp, nlerp and Slerp), Euler angles ([`euler`], [`euler_axes`]), matrices
//! ([`matrix`], LinMat), axis-angle and rotation vectors ([`convert`]), batch algebra
//! ([`ops`]), rotating vectors ([`rotate`]), rotations from vectors ([`vectors`]), the mean
//! ([`stats`]), swing–twist, headings and a hierarchy's angular rates ([`decompose`]),
//! GLM's `mix` ([`glm`]), analytic two-bone IK ([`ik`]), rigid motions as unit dual quaternions
//! ([`rigid`]: conversions, ScLERP, DLB) and scipy's conventions for `slerp.scipy`
//! ([`scipy_compat`]: homogeneous matrices, scipy's signs).
//!
//! May use: [`crate::base`], [`crate::simd`] and one another.

pub mod convert;
pub mod decompose;
pub mod euler;
pub mod euler_axes;
pub mod glm;
pub mod ik;
pub mod interp;
pub mod interp32;
pub mod matrix;
pub mod ops;
pub mod rigid;
pub mod rotate;
pub mod scipy_compat;
pub mod stats;
pub mod vectors;
