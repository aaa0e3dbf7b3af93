//! Curves through keyframes: [`track`] (`Track`, the rotation curve of every method), its
//! controls ([`controls`]: Squad, Bézier, Kochanek–Bartels), the segment kinds (`arcs`,
//! `hermite`, `rspline`: slerp arcs, glTF's cubic spline, the C2 rotation spline), exact
//! derivatives ([`jet`]), vector channels ([`vtrack`]) and key series ([`series`]: frames by
//! angle, the local speed, Double / Bisect); keyed rigid motions ([`rigid_track`]: `RigidTrack`,
//! ScLERP piecewise or C1, on [`crate::kernels::rigid`]).
//!
//! May use: [`crate::base`], [`crate::simd`], [`crate::kernels`].

pub(crate) mod arcs;
pub mod controls;
pub(crate) mod hermite;
pub mod jet;
pub mod rigid_track;
pub(crate) mod rspline;
pub mod series;
pub mod track;
pub mod vtrack;
