//! Keyframe tracks: raw keys → validated track (sign-aligned, except glTF's cubic spline)
//! with per-segment controls built once → sampling with a cursor (sorted queries cost
//! O(K + M)), values and exact derivatives.

use crate::arcs::{block, Arc, ArcLanes, Curve};
use crate::batch::{check_finite, check_finite_n, check_unit};
use crate::controls::{bezier_controls, squad_controls, Neighbours, Placement, Tcb};
use crate::error::{num, one_of, CoreError, Result};
use crate::euler::EulerSeq;
use crate::hermite::{self, HermLanes};
use crate::interp::{self, Path};
use crate::jet::{angular, gmul, gnormalize, gscale, gslerp, lift, value, GQuat, Jet, Scalar};
use crate::lanes::LANES;
use crate::matrix;
use crate::par;
use crate::quat::{self, Quat};
use crate::real::{store, Real};

/// The eigen-decomposition of a lin_mat blend: eigenvalues, eigenvectors (columns), the
/// index of the largest eigenvalue, and the scale `s` the blend was multiplied by.
type LinMatEig = ([f64; 4], [[f64; 4]; 4], usize, f64);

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
    /// segment, angular velocity and acceleration continuous (C2); see [`crate::rspline`].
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

/// The segment `i` with `ts[i] <= t < ts[i + 1]` for `ts[0] <= t < ts[last]`: the cursor's
/// segment or the next one when they hold `t` (sorted queries, O(1)), else a binary search;
/// the cursor moves there. Shared by rotation tracks and vector channels.
#[inline(always)]
pub(crate) fn cursor_segment(ts: &[f64], t: f64, cur: &mut usize) -> usize {
    let last = ts.len() - 1;
    let c = *cur;
    let i = if c < last && ts[c] <= t && t < ts[c + 1] {
        c
    } else if c + 2 <= last && ts[c + 1] <= t && t < ts[c + 2] {
        c + 1
    } else {
        ts.partition_point(|&x| x <= t) - 1
    };
    *cur = i;
    i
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
    /// Build a track from key times and unit quaternions.
    ///
    /// * `times`: finite, strictly increasing, at least two.
    /// * `keys`: unit quaternions (validated as in every kernel). They are made
    ///   sign-continuous once, here: the first key gets the canonical sign (w ≥ 0), each next
    ///   one the sign nearer to its predecessor. Keys given with other signs give the same track.
    /// * `euler`: for [`Method::LinEuler`], the angles (radians) to interpolate, one triple per
    ///   key; `None` derives them from the keys (`as_euler`, then unwrapped so that no angle
    ///   jumps by more than π between keys).
    ///
    /// [`Method::CubicSpline`] needs tangents: use [`Track::with_tangents`].
    pub fn new(
        times: &[f64],
        keys: &[Quat],
        method: Method,
        extrapolate: Extrapolate,
        euler: Option<&[[f64; 3]]>,
    ) -> Result<Track> {
        Track::with_tangents(times, keys, method, extrapolate, euler, None)
    }

    /// [`Track::new`] with, for [`Method::CubicSpline`] only, the glTF tangents
    /// `(in_tangents, out_tangents)`, one finite 4-vector each per key (per time unit, as glTF
    /// stores them). For this method the keys and tangents are used exactly as given: no sign
    /// alignment (the tangents belong to the keys' stored signs), so [`Track::keys`] returns
    /// the keys as given.
    pub fn with_tangents(
        times: &[f64],
        keys: &[Quat],
        method: Method,
        extrapolate: Extrapolate,
        euler: Option<&[[f64; 3]]>,
        tangents: Option<(&[Quat], &[Quat])>,
    ) -> Result<Track> {
        Track::build(
            times,
            keys,
            method,
            extrapolate,
            euler,
            tangents,
            Tcb::default(),
        )
    }

    /// [`Track::new`] for [`Method::Squad`] and [`Method::Bezier`] with Kochanek–Bartels
    /// tension, continuity and bias per key (see [`Tcb`] for the formulas; empty slices are
    /// 0). Any other method refuses parameters that are given.
    pub fn with_tcb(
        times: &[f64],
        keys: &[Quat],
        method: Method,
        extrapolate: Extrapolate,
        tcb: Tcb<'_>,
    ) -> Result<Track> {
        Track::build(times, keys, method, extrapolate, None, None, tcb)
    }

    fn build(
        times: &[f64],
        keys: &[Quat],
        method: Method,
        extrapolate: Extrapolate,
        euler: Option<&[[f64; 3]]>,
        tangents: Option<(&[Quat], &[Quat])>,
        tcb: Tcb<'_>,
    ) -> Result<Track> {
        check_finite("times", times)?;
        if times.len() < 2 {
            return Err(CoreError::Times {
                arg: "times",
                index: times.len().saturating_sub(1),
                what: format!("has {} key(s); a track needs at least two", times.len()),
            });
        }
        if keys.len() != times.len() {
            return Err(CoreError::Length {
                arg: "rotations",
                expected: format!("{} (one per time)", times.len()),
                got: keys.len(),
            });
        }
        if let Some(i) = (1..times.len()).find(|&i| !(times[i] > times[i - 1])) {
            return Err(CoreError::Times {
                arg: "times",
                index: i,
                what: format!(
                    "is {} after {} at index {}: key times must be strictly increasing",
                    times[i],
                    times[i - 1],
                    i - 1
                ),
            });
        }
        check_unit::<f64>("rotations", keys)?;
        if let Some(arg) = tcb.first_given() {
            if !matches!(method, Method::Squad | Method::Bezier(_)) {
                return Err(CoreError::InvalidArgument {
                    arg,
                    what: format!(
                        "(Kochanek-Bartels) is only used by methods 'squad' and 'bezier', not {:?}",
                        method.name()
                    ),
                });
            }
            tcb.check(keys.len(), extrapolate == Extrapolate::Cycle)?;
        }
        match (method, tangents) {
            (Method::CubicSpline, None) => {
                return Err(CoreError::InvalidArgument {
                    arg: "in_tangents",
                    what: "and out_tangents are needed by method 'cubicspline' (glTF's \
                           in-tangent and out-tangent of every key)"
                        .into(),
                })
            }
            (Method::CubicSpline, Some((ins, outs))) => {
                for (arg, v) in [("in_tangents", ins), ("out_tangents", outs)] {
                    if v.len() != keys.len() {
                        return Err(CoreError::Length {
                            arg,
                            expected: format!("{} (one per key)", keys.len()),
                            got: v.len(),
                        });
                    }
                    check_finite_n(arg, v)?;
                }
            }
            (_, Some(_)) => {
                return Err(CoreError::InvalidArgument {
                    arg: "in_tangents",
                    what: format!(
                        "and out_tangents are only used by method 'cubicspline', not {:?}",
                        method.name()
                    ),
                })
            }
            (_, None) => {}
        }
        let k: Vec<Quat> = if method == Method::CubicSpline {
            keys.to_vec()
        } else {
            let mut k: Vec<Quat> = Vec::with_capacity(keys.len());
            for (i, q) in keys.iter().enumerate() {
                let q = if i == 0 { quat::canonical(*q) } else { *q };
                let q = if i > 0 && quat::dot(k[i - 1], q) < 0.0 {
                    quat::neg(q)
                } else {
                    q
                };
                k.push(q);
            }
            k
        };
        let last = k.len() - 1;
        if extrapolate == Extrapolate::Cycle {
            let a = quat::angle_between(quat::normalize(k[0]), quat::normalize(k[last]));
            if a > CYCLE_TOL {
                return Err(CoreError::Degenerate {
                    arg: "rotations",
                    index: last,
                    what: format!(
                        "must be the same rotation as rotations[0] for extrapolate='cycle' (the \
                         track loops from its last key to its first); they are {:.6} degrees apart",
                        a.to_degrees()
                    ),
                });
            }
        }
        let nb = Neighbours {
            keys: &k,
            times,
            cyclic: extrapolate == Extrapolate::Cycle,
        };
        let segs = 0..last;
        let data = match method {
            Method::Step | Method::Nlerp => Data::Keys,
            Method::Slerp => Data::Slerp {
                arcs: segs.map(|i| Arc::new(k[i], k[i + 1])).collect(),
            },
            Method::Squad => {
                let (s_out, s_in) = squad_controls(&nb, &tcb)?;
                let arcs = segs
                    .flat_map(|i| [Arc::new(k[i], k[i + 1]), Arc::new(s_out[i], s_in[i + 1])])
                    .collect();
                Data::Squad { s_out, s_in, arcs }
            }
            Method::Bezier(p) => {
                let (a, b) = bezier_controls(&nb, p, &tcb)?;
                let arcs = segs
                    .flat_map(|i| {
                        [
                            Arc::new(k[i], a[i]),
                            Arc::new(a[i], b[i + 1]),
                            Arc::new(b[i + 1], k[i + 1]),
                        ]
                    })
                    .collect();
                Data::Bezier { a, b, arcs }
            }
            Method::LinEuler(seq) => Data::LinEuler {
                angles: match euler {
                    Some(e) => {
                        if e.len() != k.len() {
                            return Err(CoreError::Length {
                                arg: "angles",
                                expected: k.len().to_string(),
                                got: e.len(),
                            });
                        }
                        e.to_vec()
                    }
                    None => {
                        unwrap_angles(k.iter().map(|q| crate::euler::as_euler(seq, *q)).collect())
                    }
                },
            },
            Method::LinMat => {
                for i in segs {
                    let a = quat::angle_between(quat::normalize(k[i]), quat::normalize(k[i + 1]));
                    if (std::f64::consts::PI - a).abs() < 1e-12 {
                        return Err(CoreError::Degenerate {
                            arg: "rotations",
                            index: i + 1,
                            what: format!(
                                "is 180 degrees from rotations[{i}]: with method 'lin_mat' their \
                                 blend has no unique nearest rotation half-way"
                            ),
                        });
                    }
                }
                Data::LinMat {
                    k: k.iter()
                        .map(|q| matrix::k_matrix(&matrix::as_matrix(*q)))
                        .collect(),
                }
            }
            Method::CubicSpline => {
                let (ins, outs) = tangents.expect("checked above");
                let segs = segs
                    .map(|i| {
                        hermite::segment(
                            k[i],
                            outs[i],
                            k[i + 1],
                            ins[i + 1],
                            times[i + 1] - times[i],
                        )
                    })
                    .collect();
                Data::CubicSpline {
                    ins: ins.to_vec(),
                    outs: outs.to_vec(),
                    segs,
                }
            }
            Method::RotationSpline => Data::RotationSpline {
                segs: crate::rspline::build(times, &k, extrapolate == Extrapolate::Cycle)?,
            },
        };
        Ok(Track {
            times: times.to_vec(),
            keys: k,
            method,
            extrapolate,
            data,
        })
    }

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

    /// Locate `t`; `cur` is the cursor (segment of the previous query).
    #[inline(always)]
    pub(crate) fn locate(&self, t: f64, cur: &mut usize, index: usize) -> Result<At> {
        let ts = &self.times;
        let last = ts.len() - 1;
        let (t0, tl) = (ts[0], ts[last]);
        let t = if t < t0 || t > tl {
            match self.extrapolate {
                Extrapolate::Error => {
                    return Err(CoreError::Times {
                        arg: "t",
                        index,
                        what: format!(
                            "is {}, outside the track's time range [{t0}, {tl}]; pass \
                             extrapolate='clamp', 'extend' or 'cycle' to allow it",
                            num(t)
                        ),
                    })
                }
                Extrapolate::Clamp => return Ok(At::Key(if t < t0 { 0 } else { last })),
                Extrapolate::Extend => {
                    let i = if t < t0 { 0 } else { last - 1 };
                    if self.method == Method::Step {
                        return Ok(At::Key(if t < t0 { 0 } else { last }));
                    }
                    return Ok(At::Seg(i, (t - ts[i]) / (ts[i + 1] - ts[i])));
                }
                Extrapolate::Cycle => {
                    let w = t0 + (t - t0).rem_euclid(tl - t0);
                    if w >= tl {
                        t0
                    } else {
                        w
                    }
                }
            }
        } else {
            t
        };
        if t == tl {
            return Ok(At::Key(last));
        }
        let i = cursor_segment(ts, t, cur);
        if t == ts[i] {
            return Ok(At::Key(i));
        }
        if self.method == Method::Step {
            return Ok(At::Key(i));
        }
        Ok(At::Seg(i, (t - ts[i]) / (ts[i + 1] - ts[i])))
    }

    /// The curve of segment `i` at local parameter `u`, on any scalar.
    fn segment<S: Scalar>(&self, i: usize, u: S) -> GQuat<S> {
        let a: GQuat<S> = lift(self.keys[i]);
        let b: GQuat<S> = lift(self.keys[i + 1]);
        let one = S::c(1.0);
        match (&self.data, self.method) {
            (_, Method::Step) => a,
            (_, Method::Slerp) => gslerp(a, b, u),
            (_, Method::Nlerp) => {
                // beyond |u| = 1e100 scale the line by 1/|u| (its squared norm would overflow)
                let s = if u.val().abs() > 1e100 {
                    one / (if u.val() < 0.0 { -u } else { u })
                } else {
                    one
                };
                let s: GQuat<S> = std::array::from_fn(|k| a[k] * ((one - u) * s) + b[k] * (u * s));
                gnormalize(s)
            }
            (Data::Squad { s_out, s_in, .. }, _) => {
                let p = gslerp(a, b, u);
                let q = gslerp(lift(s_out[i]), lift(s_in[i + 1]), u);
                gslerp(p, q, S::c(2.0) * u * (one - u))
            }
            (Data::Bezier { a: ca, b: cb, .. }, _) => {
                let c1: GQuat<S> = lift(ca[i]);
                let c2: GQuat<S> = lift(cb[i + 1]);
                let p1 = gslerp(a, c1, u);
                let p2 = gslerp(c1, c2, u);
                let p3 = gslerp(c2, b, u);
                let r1 = gslerp(p1, p2, u);
                let r2 = gslerp(p2, p3, u);
                gslerp(r1, r2, u)
            }
            (Data::LinEuler { angles }, Method::LinEuler(seq)) => {
                let (e0, e1) = (angles[i], angles[i + 1]);
                let e: [S; 3] = std::array::from_fn(|k| S::c(e0[k]) * (one - u) + S::c(e1[k]) * u);
                let q = g_from_euler(seq, e);
                // keep the track's sign convention
                if quat::dot(value(q), self.keys[i]) < 0.0 {
                    gscale(q, S::c(-1.0))
                } else {
                    q
                }
            }
            (Data::CubicSpline { segs, .. }, _) => gnormalize(hermite::raw(&segs[i], u)),
            (Data::RotationSpline { segs }, _) => crate::rspline::eval(a, &segs[i], u),
            _ => unreachable!("lin_mat is evaluated by lin_mat_value / lin_mat_jet"),
        }
    }

    /// The error for a query where the curve has no rotation: a cubic spline through zero, or
    /// an extrapolation so far (`extend`) that the curve's angle overflows.
    fn no_rotation(&self, t: f64, index: usize) -> CoreError {
        if self.method == Method::CubicSpline {
            return CoreError::Degenerate {
                arg: "t",
                index,
                what: format!(
                    "is {}, where the cubic spline passes through zero (p(u) = 0): no \
                     rotation there",
                    num(t)
                ),
            };
        }
        let (t0, tl) = (self.times[0], self.times[self.times.len() - 1]);
        CoreError::Times {
            arg: "t",
            index,
            what: format!(
                "is {}, too far outside the track's time range [{t0}, {tl}] for \
                 extrapolate='extend' to give a rotation (the curve's angle overflows there)",
                num(t)
            ),
        }
    }

    /// The time of segment `i` at local parameter `u` (for messages).
    fn time_of(&self, i: usize, u: f64) -> f64 {
        self.times[i] + u * (self.times[i + 1] - self.times[i])
    }

    pub(crate) fn value_at(&self, at: At, index: usize) -> Result<Quat> {
        let (i, u) = match at {
            At::Key(i) => return Ok(self.keys[i]),
            At::Seg(i, 1.0) => return Ok(self.keys[i + 1]),
            At::Seg(i, u) => (i, u),
        };
        let q = match (&self.data, self.method) {
            (_, Method::Slerp) => interp::slerp(self.keys[i], self.keys[i + 1], u, Path::Oriented),
            (_, Method::LinMat) => self.lin_mat_value(i, u, index)?,
            (Data::CubicSpline { segs, .. }, _) => hermite::value(&segs[i], u)
                .ok_or_else(|| self.no_rotation(self.time_of(i, u), index))?,
            _ => self.segment::<f64>(i, u),
        };
        // unit output or a typed error, whatever the query
        if !((quat::dot(q, q) - 1.0).abs() <= 1e-6) {
            return Err(self.no_rotation(self.time_of(i, u), index));
        }
        Ok(q)
    }

    fn kmat(&self) -> &[[[f64; 4]; 4]] {
        match &self.data {
            Data::LinMat { k } => k,
            _ => unreachable!("only lin_mat tracks have K matrices"),
        }
    }

    /// The blended K matrix `s·((1 − u) K_i + u K_{i+1})` and its scale `s = 1 / max(1, |u|)`:
    /// the nearest rotation (the top eigenvector) does not depend on `s`, and far extrapolation
    /// (|u| up to 1e308) would overflow the products and the eigen-solve without it. Within
    /// the segment and near it (`|u| ≤ 1`) `s = 1` and the arithmetic is unscaled.
    fn blend_k(&self, i: usize, u: f64) -> ([[f64; 4]; 4], f64) {
        let km = self.kmat();
        let (a, b) = (&km[i], &km[i + 1]);
        if u.abs() <= 1.0 {
            let k =
                std::array::from_fn(|r| std::array::from_fn(|c| (1.0 - u) * a[r][c] + u * b[r][c]));
            return (k, 1.0);
        }
        let s = 1.0 / u.abs();
        let (wa, wb) = ((1.0 - u) * s, u * s);
        (
            std::array::from_fn(|r| std::array::from_fn(|c| wa * a[r][c] + wb * b[r][c])),
            s,
        )
    }

    fn lin_mat_eig(&self, i: usize, u: f64, index: usize) -> Result<LinMatEig> {
        let (k, scale) = self.blend_k(i, u);
        let (vals, vecs) = matrix::jacobi4(k);
        let mut order = [0usize, 1, 2, 3];
        order.sort_by(|&x, &y| vals[y].total_cmp(&vals[x]));
        if vals[order[0]] - vals[order[1]] <= 1e-12 * vals[order[0]].abs().max(f64::MIN_POSITIVE) {
            return Err(CoreError::Degenerate {
                arg: "t",
                index,
                what: "falls where the lin_mat blend of two keys has no unique nearest rotation"
                    .into(),
            });
        }
        Ok((vals, vecs, order[0], scale))
    }

    fn lin_mat_value(&self, i: usize, u: f64, index: usize) -> Result<Quat> {
        let (_, v, c, _) = self.lin_mat_eig(i, u, index)?;
        let q = quat::normalize([v[0][c], v[1][c], v[2][c], v[3][c]]);
        Ok(if quat::dot(q, self.keys[i]) < 0.0 {
            quat::neg(q)
        } else {
            q
        })
    }

    /// Exact jet of the lin_mat curve: eigenvector perturbation of the blended K matrix,
    /// `x' = −(K−λ)⁺ K' x`, `x'' = −2 (K−λ)⁺ (K' − λ') x' − |x'|² x` (K'' = 0).
    fn lin_mat_jet(&self, i: usize, u: f64, dudt: f64, index: usize) -> Result<GQuat<Jet>> {
        // vals are those of the scaled blend: scale dK/dt alike (the jet is homogeneous)
        let (vals, v, c, scale) = self.lin_mat_eig(i, u, index)?;
        let col = |j: usize| [v[0][j], v[1][j], v[2][j], v[3][j]];
        let mut x = quat::normalize(col(c));
        if quat::dot(x, self.keys[i]) < 0.0 {
            x = quat::neg(x);
        }
        let km = self.kmat();
        let (a, b) = (&km[i], &km[i + 1]);
        let kd: [[f64; 4]; 4] =
            std::array::from_fn(|r| std::array::from_fn(|cc| (b[r][cc] - a[r][cc]) * dudt * scale));
        let mv = |m: &[[f64; 4]; 4], y: Quat| -> Quat {
            std::array::from_fn(|r| (0..4).map(|k| m[r][k] * y[k]).sum())
        };
        let lam = vals[c];
        let pinv = |y: Quat| -> Quat {
            let mut o = [0.0; 4];
            for j in (0..4).filter(|&j| j != c) {
                let vj = col(j);
                let s = quat::dot(vj, y) / (vals[j] - lam);
                for k in 0..4 {
                    o[k] += s * vj[k];
                }
            }
            o
        };
        let kx = mv(&kd, x);
        let dl = quat::dot(x, kx);
        let x1 = quat::scale(pinv(kx), -1.0);
        let kx1 = mv(&kd, x1);
        let y: Quat = std::array::from_fn(|k| kx1[k] - dl * x1[k]);
        let p = pinv(y);
        let n1 = quat::dot(x1, x1);
        let x2: Quat = std::array::from_fn(|k| -2.0 * p[k] - n1 * x[k]);
        Ok(std::array::from_fn(|k| Jet::new(x[k], x1[k], x2[k])))
    }

    /// Evaluate the track at every `t` (any order; sorted times use the cursor, O(K + M)).
    /// Runs on several threads for large batches; slerp, squad, bezier, cubicspline and
    /// rotation_spline in SIMD.
    pub fn eval_into<T: Real>(&self, out: &mut [[T; 4]], t: &[T]) -> Result<()> {
        if t.len() != out.len() {
            return Err(CoreError::Length {
                arg: "t",
                expected: out.len().to_string(),
                got: t.len(),
            });
        }
        par::run(out, |start, chunk| {
            let tc = &t[start..start + chunk.len()];
            match &self.data {
                Data::Slerp { arcs } => eval_arcs(self, Curve::Slerp, arcs, chunk, tc, start),
                Data::Squad { arcs, .. } => eval_arcs(self, Curve::Squad, arcs, chunk, tc, start),
                Data::Bezier { arcs, .. } => eval_arcs(self, Curve::Bezier, arcs, chunk, tc, start),
                Data::CubicSpline { segs, .. } => eval_hermite(self, segs, chunk, tc, start),
                Data::RotationSpline { segs } => eval_rspline(self, segs, chunk, tc, start),
                _ => {
                    let mut cur = 0usize;
                    for (k, (o, tv)) in chunk.iter_mut().zip(tc).enumerate() {
                        let i = start + k;
                        let tv = tv.to_f64();
                        if !tv.is_finite() {
                            return Err(CoreError::NonFinite { arg: "t", index: i });
                        }
                        let at = self.locate(tv, &mut cur, i)?;
                        *o = store(self.value_at(at, i)?);
                    }
                    Ok(())
                }
            }
        })
    }

    /// World-frame angular velocity (rad per time unit) and, if asked, acceleration (rad per
    /// time unit²) at every `t`: exact derivatives of the curve that [`Track::eval_into`]
    /// evaluates. At a key time the derivative is the one of the segment that starts there
    /// (right-sided), except at the last key (left-sided). Clamped regions and `Step` have
    /// zero velocity. Where the curve has no rotation (a cubic spline through zero, an
    /// `extend` so far that the angle overflows) the error says so.
    pub fn angular_into<T: Real>(
        &self,
        omega: &mut [[T; 3]],
        mut alpha: Option<&mut [[T; 3]]>,
        t: &[T],
    ) -> Result<()> {
        if t.len() != omega.len() || alpha.as_ref().is_some_and(|a| a.len() != t.len()) {
            return Err(CoreError::Length {
                arg: "t",
                expected: omega.len().to_string(),
                got: t.len(),
            });
        }
        check_finite("t", t)?;
        let mut cur = 0usize;
        let last = self.times.len() - 1;
        for i in 0..t.len() {
            let tv = t[i].to_f64();
            let at = self.locate(tv, &mut cur, i)?;
            let seg = match at {
                At::Seg(s, u) => Some((s, u)),
                At::Key(_) if self.method == Method::Step => None,
                At::Key(k) => {
                    let clamped = (tv < self.times[0] || tv > self.times[last])
                        && self.extrapolate == Extrapolate::Clamp;
                    if clamped {
                        None
                    } else if k == last {
                        Some((last - 1, 1.0))
                    } else {
                        Some((k, 0.0))
                    }
                }
            };
            let (w, a) = match seg {
                None => ([0.0; 3], [0.0; 3]),
                Some((s, u)) => {
                    let h = self.times[s + 1] - self.times[s];
                    let q = if self.method == Method::LinMat {
                        self.lin_mat_jet(s, u, 1.0 / h, i)?
                    } else {
                        self.segment(s, Jet::new(u, 1.0 / h, 0.0))
                    };
                    let (w, a) = angular(q);
                    if !w.iter().chain(&a).all(|x| x.is_finite()) {
                        return Err(self.no_rotation(tv, i));
                    }
                    (w, a)
                }
            };
            omega[i] = store(w);
            if let Some(al) = alpha.as_deref_mut() {
                al[i] = store(a);
            }
        }
        Ok(())
    }
}

/// `from_euler` on any scalar (the jets of LinEuler).
fn g_from_euler<S: Scalar>(seq: EulerSeq, a: [S; 3]) -> GQuat<S> {
    let el = |axis: usize, ang: S| -> GQuat<S> {
        let h = ang / S::c(2.0);
        let mut q = [S::c(0.0), S::c(0.0), S::c(0.0), h.cos()];
        q[axis] = h.sin();
        q
    };
    let q: [GQuat<S>; 3] = std::array::from_fn(|k| el(seq.axes[k], a[k]));
    if seq.intrinsic {
        gmul(gmul(q[0], q[1]), q[2])
    } else {
        gmul(gmul(q[2], q[1]), q[0])
    }
}

/// Shift each angle channel by multiples of 2π so that no angle moves by more than π between
/// consecutive keys.
fn unwrap_angles(mut e: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
    let tau = 2.0 * std::f64::consts::PI;
    for i in 1..e.len() {
        for k in 0..3 {
            let d = e[i][k] - e[i - 1][k];
            e[i][k] -= tau * (d / tau).round();
        }
    }
    e
}

/// A block of segments gathered into lanes: what the SIMD path of [`Track::eval_into`]
/// evaluates.
trait SegLanes {
    /// Put segment `seg` in lane `l`.
    fn set(&mut self, l: usize, seg: usize);
    /// Evaluate every lane at its `u`; flag in `bad` the lanes to evaluate by the scalar path
    /// ([`Track::value_at`], which also reports a query with no rotation).
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]);
}

/// Slerp, squad and bezier: `used` precomputed arcs per segment.
struct ArcBlock<'a> {
    curve: Curve,
    used: usize,
    arcs: &'a [Arc],
    lanes: [ArcLanes; 3],
}

impl SegLanes for ArcBlock<'_> {
    #[inline(always)]
    fn set(&mut self, l: usize, seg: usize) {
        let ar = &self.arcs[seg * self.used..(seg + 1) * self.used];
        for (lanes, arc) in self.lanes.iter_mut().zip(ar) {
            lanes.set(l, arc);
        }
    }
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        arc_block_eval(self.curve, &self.lanes, u, out, bad);
    }
}

/// The lanes of an arc block at `u`: far extrapolation ('extend', beyond the fast sine's
/// range) is flagged in `bad`, for the generic (libm) evaluation of the same curve.
#[inline(always)]
pub(crate) fn arc_block_eval(
    curve: Curve,
    lanes: &[ArcLanes; 3],
    u: &[f64; LANES],
    out: &mut [[f64; LANES]; 4],
    bad: &mut [bool; LANES],
) {
    for l in 0..LANES {
        bad[l] = !(u[l].abs() <= 1e4);
    }
    let uu: [f64; LANES] = std::array::from_fn(|l| if bad[l] { 0.5 } else { u[l] });
    block(curve, lanes, &uu, out);
}

/// How [`Track::eval_into`]'s SIMD path evaluates a track's segments, for evaluators that
/// gather the queries of several tracks into one block of lanes (`crate::multi`): each lane
/// is the same per-lane function, so a value does not depend on its lane's neighbours.
pub(crate) enum LaneKind<'a> {
    /// `curve.arcs()` precomputed arcs per segment.
    Arcs(Curve, &'a [Arc]),
    /// glTF's cubic spline: four Hermite vectors per segment.
    Hermite(&'a [hermite::Segment]),
    /// The C2 rotation spline: the start key and cubic rotation vector per segment.
    RotationSpline(&'a [crate::rspline::Segment]),
    /// No SIMD path: [`Track::value_at`] per query.
    Scalar,
}

impl Track {
    /// The SIMD path this track's [`Track::eval_into`] takes.
    pub(crate) fn lane_kind(&self) -> LaneKind<'_> {
        match &self.data {
            Data::Slerp { arcs } => LaneKind::Arcs(Curve::Slerp, arcs),
            Data::Squad { arcs, .. } => LaneKind::Arcs(Curve::Squad, arcs),
            Data::Bezier { arcs, .. } => LaneKind::Arcs(Curve::Bezier, arcs),
            Data::CubicSpline { segs, .. } => LaneKind::Hermite(segs),
            Data::RotationSpline { segs } => LaneKind::RotationSpline(segs),
            _ => LaneKind::Scalar,
        }
    }
}

/// glTF's cubic spline: the four Hermite vectors per segment.
struct HermBlock<'a> {
    segs: &'a [hermite::Segment],
    lanes: HermLanes,
}

impl SegLanes for HermBlock<'_> {
    #[inline(always)]
    fn set(&mut self, l: usize, seg: usize) {
        self.lanes.set(l, &self.segs[seg]);
    }
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        self.lanes.eval(u, out, bad);
    }
}

/// The C2 rotation spline: start key and cubic rotation vector per segment.
struct RsBlock<'a> {
    keys: &'a [Quat],
    segs: &'a [crate::rspline::Segment],
    lanes: crate::rspline::RsLanes,
}

impl SegLanes for RsBlock<'_> {
    #[inline(always)]
    fn set(&mut self, l: usize, seg: usize) {
        self.lanes.set(l, &self.keys[seg], &self.segs[seg]);
    }
    #[inline(always)]
    fn eval(&mut self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        self.lanes.eval(u, out, bad);
    }
}

/// The SIMD path of [`Track::eval_into`]: locate each query (cursor), gather its segment into
/// lanes, evaluate a block at once; keys hit exactly are copied through, flagged lanes take
/// the scalar path.
#[inline(always)]
fn eval_blocks<T: Real, B: SegLanes>(
    tr: &Track,
    mut b: B,
    out: &mut [[T; 4]],
    t: &[T],
    start: usize,
) -> Result<()> {
    const NONE: usize = usize::MAX;
    let mut cur = 0usize;
    let n = out.len();
    let mut k = 0;
    let mut u = [0.5f64; LANES];
    let mut seg = [0usize; LANES];
    let mut key = [NONE; LANES];
    let mut bad = [false; LANES];
    let mut res = [[0.0f64; LANES]; 4];
    while k < n {
        let m = LANES.min(n - k);
        for l in 0..LANES {
            key[l] = NONE;
            let j = k + l.min(m - 1);
            let tv = t[j].to_f64();
            if !tv.is_finite() {
                return Err(CoreError::NonFinite {
                    arg: "t",
                    index: start + j,
                });
            }
            let (s, uu) = match tr.locate(tv, &mut cur, start + j)? {
                At::Key(q) => {
                    key[l] = q;
                    (q.min(tr.keys.len() - 2), 0.5)
                }
                At::Seg(s, uu) => (s, uu),
            };
            u[l] = uu;
            seg[l] = s;
            b.set(l, s);
        }
        b.eval(&u, &mut res, &mut bad);
        for l in 0..m {
            let q = if key[l] != NONE {
                tr.keys[key[l]]
            } else if bad[l] {
                tr.value_at(At::Seg(seg[l], u[l]), start + k + l)?
            } else {
                [res[0][l], res[1][l], res[2][l], res[3][l]]
            };
            out[k + l] = store(q);
        }
        k += LANES;
    }
    Ok(())
}

crate::dispatch! {
    /// The SIMD path of [`Track::eval_into`] for slerp, squad and bezier.
    fn eval_arcs<T: Real>(tr: &Track, curve: Curve, arcs: &[Arc], out: &mut [[T; 4]], t: &[T], start: usize) -> Result<()> {
        let used = match curve {
            Curve::Slerp => 1,
            Curve::Squad => 2,
            Curve::Bezier => 3,
        };
        let b = ArcBlock { curve, used, arcs, lanes: [ArcLanes::default(); 3] };
        eval_blocks(tr, b, out, t, start)
    }
}

crate::dispatch! {
    /// The SIMD path of [`Track::eval_into`] for the cubic spline.
    fn eval_hermite<T: Real>(tr: &Track, segs: &[hermite::Segment], out: &mut [[T; 4]], t: &[T], start: usize) -> Result<()> {
        eval_blocks(tr, HermBlock { segs, lanes: HermLanes::default() }, out, t, start)
    }
}

crate::dispatch! {
    /// The SIMD path of [`Track::eval_into`] for the C2 rotation spline.
    fn eval_rspline<T: Real>(tr: &Track, segs: &[crate::rspline::Segment], out: &mut [[T; 4]], t: &[T], start: usize) -> Result<()> {
        let b = RsBlock { keys: &tr.keys, segs, lanes: crate::rspline::RsLanes::default() };
        eval_blocks(tr, b, out, t, start)
    }
}
