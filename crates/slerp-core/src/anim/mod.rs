//! The animation runtime: [`skeleton`] (joints, parents before children, rest poses),
//! [`clip`] (per-joint channels sampled in one pass; `multi` gathers the queries of many
//! tracks into shared SIMD blocks) and [`fk`] (forward kinematics and blending).
//!
//! May use: [`crate::base`], [`crate::simd`], [`crate::kernels`], [`crate::curves`].

pub mod clip;
pub mod fk;
pub(crate) mod multi;
pub mod skeleton;
