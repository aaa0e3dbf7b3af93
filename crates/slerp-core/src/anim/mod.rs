//! The animation runtime: skeletons, clips of channels sampled in one pass, forward kinematics.

pub mod clip;
pub(crate) mod multi;
