//! Building a track: validation of times, keys, tangents and Kochanek–Bartels parameters,
//! sign alignment, and the data each method precomputes.

use super::{Data, Extrapolate, Method, Track, CYCLE_TOL};
use crate::arcs::Arc;
use crate::batch::{check_finite, check_finite_n, check_unit};
use crate::controls::{bezier_controls, squad_controls, Neighbours, Tcb};
use crate::error::{CoreError, Result};
use crate::hermite;
use crate::matrix;
use crate::quat::{self, Quat};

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
