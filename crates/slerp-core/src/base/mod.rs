//! The base every layer stands on: [`error`] (`CoreError`, the message helpers), [`real`]
//! (f32 / f64 storage), [`quat`] (the quaternion algebra on `[f64; 4]`) and [`batch`] (the
//! slice checks every kernel's validation runs).
//!
//! May use: nothing else in the crate.

pub mod batch;
pub mod error;
pub mod quat;
pub mod real;
