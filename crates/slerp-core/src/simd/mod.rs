//! The plumbing of the batch kernels: [`lanes`] (structure-of-arrays blocks of `LANES`
//! items), [`fastmath`] (branch-free sin / cos / atan2 that vectorise) and [`par`] (the
//! thread pool, chunked runs and the `dispatch!` macro choosing AVX-512 / AVX2 / baseline at
//! run time).
//!
//! May use: [`crate::base`].

pub mod fastmath;
pub mod fastmath32;
pub mod lanes;
pub mod par;
