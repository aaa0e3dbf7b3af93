//! Keyframe tracks: raw keys → validated track (sign-aligned, except glTF's cubic spline)
//! with per-segment controls built once → sampling with a cursor (sorted queries cost
//! O(K + M)), values and exact derivatives.
//!
//! This file holds the types ([`Method`], [`Extrapolate`], [`Track`] and the per-method data
//! it builds); the work is split by concern:
//! * `build`: validation, sign alignment and the per-method data (`Track::new`, ...);
//! * `eval`: the cursor, locating a query, the segment curves, `Track::eval_into`;
//! * `lanes`: the SIMD path of `eval_into` (segments gathered into blocks of lanes), shared
//!   with the multi-track gather of `crate::multi`;
//! * `angular`: exact angular velocity and acceleration (`Track::angular_into`, jets).

mod angular;
mod build;
mod eval;
mod lanes;

pub(crate) use eval::cursor_segment;
pub(crate) use lanes::{arc_block_eval, LaneKind};

use crate::arcs::Arc;
use crate::controls::Placement;
use crate::error::{one_of, CoreError, Result};
use crate::euler::EulerSeq;
use crate::hermite;
use crate::quat::Quat;

/// How a track interpolates between its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Hold each key until the next (piecewise constant).
    Step,
    /// Piecewise nlerp (C0).
    Nlerp,
    /// Piecewise slerp (C0: the angular velocity jumps at keys).
    Slerp,
    /// Shoemake's Squad with inner points corrected for non-uniform times (C1).
    Squad,
    /// The lecture's spherical Bézier, evaluated by De Casteljau with slerp (C1).
    Bezier(Placement),
    /// Piecewise LinEuler in the given sequence (for comparison).
    LinEuler(EulerSeq),
    /// Piecewise LinMat with projection (for comparison).
    LinMat,
    /// glTF's `CUBICSPLINE`: Hermite on the components with per-key in- and out-tangents,
    /// then normalised (C1 where the tangents agree). Keys and tangents are used as given
    /// (not sign-aligned); see [`Track::with_tangents`].
    CubicSpline,
    /// scipy's `RotationSpline` solved to convergence: rotation vectors cubic in time per
    /// segment, angular velocity and acceleration continuous (C2); see `crate::rspline`.
    RotationSpline,
}

impl Method {
    /// The method names [`Method::parse`] accepts, in this order.
    pub const NAMES: &'static [&'static str] = &[
        "step",
        "nlerp",
        "slerp",
        "squad",
        "bezier",
        "lin_euler",
        "lin_mat",
        "cubicspline",
        "rotation_spline",
    ];

    /// The name [`Method::parse`] reads this method from.
    pub fn name(self) -> &'static str {
        match self {
            Method::Step => "step",
            Method::Nlerp => "nlerp",
            Method::Slerp => "slerp",
            Method::Squad => "squad",
            Method::Bezier(_) => "bezier",
            Method::LinEuler(_) => "lin_euler",
            Method::LinMat => "lin_mat",
            Method::CubicSpline => "cubicspline",
            Method::RotationSpline => "rotation_spline",
        }
    }

    /// Parse a method name (`placement` is used by `"bezier"` only, `seq` by `"lin_euler"`).
    pub fn parse(
        name: &str,
        placement: Option<Placement>,
        seq: Option<EulerSeq>,
    ) -> Result<Method> {
        let m = match name {
            "step" => Method::Step,
            "nlerp" => Method::Nlerp,
            "slerp" => Method::Slerp,
            "squad" => Method::Squad,
            "bezier" => Method::Bezier(placement.unwrap_or(Placement::Third)),
            "lin_euler" => Method::LinEuler(seq.ok_or_else(|| CoreError::InvalidArgument {
                arg: "seq",
                what:
                    "is needed by method 'lin_euler' (the Euler sequence to interpolate in)".into(),
            })?),
            "lin_mat" => Method::LinMat,
            "cubicspline" => Method::CubicSpline,
            "rotation_spline" => Method::RotationSpline,
            _ => return Err(one_of("method", Method::NAMES, name)),
        };
        if placement.is_some() && !matches!(m, Method::Bezier(_)) {
            return Err(CoreError::InvalidArgument {
                arg: "placement",
                what: format!("is only used by method 'bezier', not {name:?}"),
            });
        }
        if seq.is_some() && !matches!(m, Method::LinEuler(_)) {
            return Err(CoreError::InvalidArgument {
                arg: "seq",
                what: format!("is only used by method 'lin_euler', not {name:?}"),
            });
        }
        Ok(m)
    }
}

/// What a track does outside `[t_0, t_{K−1}]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extrapolate {
    /// Raise an error naming the valid range.
    Error,
    /// Hold the first / last key (glTF's rule).
    Clamp,
    /// Continue the first / last segment's curve.
    Extend,
    /// Loop with period `t_{K−1} − t_0`; needs the last key to be the first key's rotation.
    Cycle,
}

impl Extrapolate {
    /// The names [`Extrapolate::parse`] accepts, in this order.
    pub const NAMES: &'static [&'static str] = &["error", "clamp", "extend", "cycle"];

    /// Parse `"error"`, `"clamp"`, `"extend"` or `"cycle"`.
    pub fn parse(s: &str) -> Result<Extrapolate> {
        match s {
            "error" => Ok(Extrapolate::Error),
            "clamp" => Ok(Extrapolate::Clamp),
            "extend" => Ok(Extrapolate::Extend),
            "cycle" => Ok(Extrapolate::Cycle),
            _ => Err(one_of("extrapolate", Extrapolate::NAMES, s)),
        }
    }
}

/// Largest angle (rad) between the first and last keys of a cyclic track.
pub const CYCLE_TOL: f64 = 1e-6;

/// A validated keyframe track.
#[derive(Clone, Debug)]
pub struct Track {
    times: Vec<f64>,
    keys: Vec<Quat>,
    method: Method,
    extrapolate: Extrapolate,
    data: Data,
}

/// What a method builds at construction. `arcs` hold each segment's fixed arcs (1 for slerp,
/// 2 for squad, 3 for bezier, segment after segment), precomputed for the SIMD path.
#[derive(Clone, Debug)]
enum Data {
    /// step, nlerp: the keys alone.
    Keys,
    /// slerp: the arc between the keys.
    Slerp { arcs: Vec<Arc> },
    /// squad: the outgoing inner points `s⁺_i` and the incoming `s⁻_i` (equal unless
    /// Kochanek–Bartels continuity/bias/tension say otherwise); arcs key → key, s⁺_i → s⁻_{i+1}.
    Squad {
        s_out: Vec<Quat>,
        s_in: Vec<Quat>,
        arcs: Vec<Arc>,
    },
    /// bezier: the outgoing controls `a_i`, incoming `b_i`; arcs q_i → a_i → b_{i+1} → q_{i+1}.
    Bezier {
        a: Vec<Quat>,
        b: Vec<Quat>,
        arcs: Vec<Arc>,
    },
    /// lin_euler: angles per key (radians).
    LinEuler { angles: Vec<[f64; 3]> },
    /// lin_mat: Bar-Itzhack's K matrix per key.
    LinMat { k: Vec<[[f64; 4]; 4]> },
    /// cubicspline: the tangents as given, and each segment's four Hermite vectors.
    CubicSpline {
        ins: Vec<Quat>,
        outs: Vec<Quat>,
        segs: Vec<hermite::Segment>,
    },
    /// rotation_spline: each segment's cubic rotation vector.
    RotationSpline { segs: Vec<crate::rspline::Segment> },
}

/// Where a query falls.
pub(crate) enum At {
    /// A constant key (clamped, step, or exactly a key).
    Key(usize),
    /// Segment `i` at local parameter `u` (may be outside [0, 1] when extending).
    Seg(usize, f64),
}

impl Track {
    /// Key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// The keys the track interpolates: sign-aligned, except for [`Method::CubicSpline`]
    /// (as given).
    pub fn keys(&self) -> &[Quat] {
        &self.keys
    }
    /// Outgoing controls: Squad's inner points `s⁺_i` or Bézier's `a_i` (empty for other
    /// methods); segment i uses those of key i.
    pub fn controls_a(&self) -> &[Quat] {
        match &self.data {
            Data::Squad { s_out, .. } => s_out,
            Data::Bezier { a, .. } => a,
            _ => &[],
        }
    }
    /// Incoming controls: Squad's inner points `s⁻_i` or Bézier's `b_i` (empty for other
    /// methods); segment i uses those of key i + 1.
    pub fn controls_b(&self) -> &[Quat] {
        match &self.data {
            Data::Squad { s_in, .. } => s_in,
            Data::Bezier { b, .. } => b,
            _ => &[],
        }
    }
    /// Cubic-spline in-tangents and out-tangents, as given (`None` for other methods).
    pub fn tangents(&self) -> Option<(&[Quat], &[Quat])> {
        match &self.data {
            Data::CubicSpline { ins, outs, .. } => Some((ins, outs)),
            _ => None,
        }
    }
    /// The interpolation method.
    pub fn method(&self) -> Method {
        self.method
    }
}
