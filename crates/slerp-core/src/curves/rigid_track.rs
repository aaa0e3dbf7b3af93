//! Keyed rigid motions: [`RigidTrack`].

use crate::batch::check_finite;
use crate::error::{one_of, CoreError, Result};
use crate::interp::Path;
use crate::kernels::rigid::*;
use crate::quat;
use crate::real::{store, Real};
use crate::track::Extrapolate;
// ---------------------------------------------------------------------------------------------
// keyed rigid motions
// ---------------------------------------------------------------------------------------------

/// How a [`RigidTrack`] joins its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RigidMethod {
    /// Piecewise ScLERP: constant screw velocity per segment, C0 at keys.
    Sclerp,
    /// Cubic Bézier curves of dual quaternions by De Casteljau with ScLERP, controls from one
    /// twist velocity per key: C1 at interior keys.
    Bezier,
}

impl RigidMethod {
    /// The names [`RigidMethod::parse`] accepts, in this order.
    pub const NAMES: &'static [&'static str] = &["sclerp", "bezier"];

    /// Parse `"sclerp"` or `"bezier"`.
    pub fn parse(s: &str) -> Result<RigidMethod> {
        match s {
            "sclerp" => Ok(RigidMethod::Sclerp),
            "bezier" => Ok(RigidMethod::Bezier),
            _ => Err(one_of("method", RigidMethod::NAMES, s)),
        }
    }
}

/// Rigid motions at key times, interpolated by screws.
///
/// Keys are sign-aligned at construction (each key takes the sign whose real part is nearer its
/// predecessor's), so every segment is the short screw. `"sclerp"`: segment i is
/// `sclerp(σ_i, σ_{i+1}, u)` with `u = (t − t_i)/h_i`. `"bezier"`: segment i is the cubic
/// `σ_i, a_i, b_{i+1}, σ_{i+1}` evaluated by De Casteljau with ScLERP, with `a_i = σ_i exp(h_i
/// V_i/3)` and `b_i = σ_i exp(−h_{i−1} V_i/3)`, where `V_i` (half-twist per time unit, body
/// frame) is `(h_i (−L⁻)/h_{i−1} + h_{i−1} L⁺/h_i)/(h_{i−1} + h_i)`, `L± = log(σ_i* σ_{i±1})`
/// (the chord velocities weighted by the opposite step), and at the ends the end chord's
/// velocity: the velocity leaving a key equals the one arriving (C1) for any spacing.
#[derive(Clone, Debug)]
pub struct RigidTrack {
    times: Vec<f64>,
    keys: Vec<Dq>,
    method: RigidMethod,
    extrapolate: Extrapolate,
    /// Bézier only: per segment `(a_i, b_{i+1})`.
    controls: Vec<(Dq, Dq)>,
}

impl RigidTrack {
    /// Build a track from `times` (finite, strictly increasing, at least 2) and unit dual
    /// quaternions `keys`; `extrapolate` is "error", "clamp" or "extend" ("cycle" is refused).
    pub fn new(
        times: &[f64],
        keys: &[[f64; 8]],
        method: RigidMethod,
        extrapolate: Extrapolate,
    ) -> Result<RigidTrack> {
        if times.len() != keys.len() {
            return Err(CoreError::Length {
                arg: "keys",
                expected: times.len().to_string(),
                got: keys.len(),
            });
        }
        if times.len() < 2 {
            return Err(CoreError::Times {
                arg: "times",
                index: 0,
                what: format!("has {} key(s); a rigid track needs at least 2", times.len()),
            });
        }
        check_finite("times", times)?;
        for i in 1..times.len() {
            if !(times[i] > times[i - 1]) {
                return Err(CoreError::Times {
                    arg: "times",
                    index: i,
                    what: format!(
                        "is {} but the key before it is at {}: times must be strictly increasing",
                        times[i],
                        times[i - 1]
                    ),
                });
            }
        }
        if extrapolate == Extrapolate::Cycle {
            return Err(CoreError::InvalidArgument {
                arg: "extrapolate",
                what: "must be 'error', 'clamp' or 'extend' for a rigid track, got 'cycle'".into(),
            });
        }
        check_unit_dq("keys", keys)?;
        let mut k: Vec<Dq> = keys.iter().map(normalize).collect();
        for i in 1..k.len() {
            if quat::dot(real(&k[i - 1]), real(&k[i])) < 0.0 {
                k[i] = neg(&k[i]);
            }
        }
        let mut tr = RigidTrack {
            times: times.to_vec(),
            keys: k,
            method,
            extrapolate,
            controls: Vec::new(),
        };
        if method == RigidMethod::Bezier {
            tr.controls = tr.bezier_controls();
        }
        Ok(tr)
    }

    fn bezier_controls(&self) -> Vec<(Dq, Dq)> {
        let (t, k) = (&self.times, &self.keys);
        let n = k.len();
        let h: Vec<f64> = (0..n - 1).map(|i| t[i + 1] - t[i]).collect();
        // chord velocities (half-twists per time unit) of each segment, at its start key
        let chord: Vec<([f64; 3], [f64; 3])> = (0..n - 1)
            .map(|i| {
                let (a, b) = log(&mul(&conj(&k[i]), &k[i + 1]));
                (scale3(a, 1.0 / h[i]), scale3(b, 1.0 / h[i]))
            })
            .collect();
        let vel: Vec<([f64; 3], [f64; 3])> = (0..n)
            .map(|i| {
                if i == 0 {
                    chord[0]
                } else if i == n - 1 {
                    // the last chord seen from its end key: -log(σ_n* σ_{n-1})/h
                    let (a, b) = log(&mul(&conj(&k[i]), &k[i - 1]));
                    (scale3(a, -1.0 / h[i - 1]), scale3(b, -1.0 / h[i - 1]))
                } else {
                    let (am, bm) = log(&mul(&conj(&k[i]), &k[i - 1]));
                    let (ap, bp) = chord[i];
                    let (hm, hp) = (h[i - 1], h[i]);
                    let (wm, wp) = (hp / (hm + hp), hm / (hm + hp));
                    let f = |m: [f64; 3], p: [f64; 3]| -> [f64; 3] {
                        std::array::from_fn(|j| -m[j] / hm * wm + p[j] * wp)
                    };
                    (f(am, ap), f(bm, bp))
                }
            })
            .collect();
        (0..n - 1)
            .map(|i| {
                let (v0a, v0b) = vel[i];
                let (v1a, v1b) = vel[i + 1];
                let c = h[i] / 3.0;
                let a = mul(&k[i], &exp(scale3(v0a, c), scale3(v0b, c)));
                let b = mul(&k[i + 1], &exp(scale3(v1a, -c), scale3(v1b, -c)));
                (a, b)
            })
            .collect()
    }

    /// Key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The keys, sign-aligned.
    pub fn keys(&self) -> &[Dq] {
        &self.keys
    }

    /// The method.
    pub fn method(&self) -> RigidMethod {
        self.method
    }

    /// The motion at time `t` (`index`: the query's position, for errors).
    pub fn eval(&self, t: f64, index: usize) -> Result<Dq> {
        if !t.is_finite() {
            return Err(CoreError::NonFinite { arg: "t", index });
        }
        let ts = &self.times;
        let last = ts.len() - 1;
        let (t0, t1) = (ts[0], ts[last]);
        if t < t0 || t > t1 {
            match self.extrapolate {
                Extrapolate::Clamp => {
                    return Ok(if t < t0 {
                        self.keys[0]
                    } else {
                        self.keys[last]
                    });
                }
                Extrapolate::Extend => {}
                _ => {
                    return Err(CoreError::Times {
                        arg: "t",
                        index,
                        what: format!(
                            "is {t}, outside the track's range [{t0}, {t1}] (extrapolate=\"error\")"
                        ),
                    })
                }
            }
        }
        let i = if t >= t1 {
            last - 1
        } else if t < t0 {
            0
        } else {
            ts.partition_point(|&x| x <= t) - 1
        };
        if t == ts[i] {
            return Ok(self.keys[i]);
        }
        if t == ts[i + 1] {
            return Ok(self.keys[i + 1]);
        }
        let u = (t - ts[i]) / (ts[i + 1] - ts[i]);
        let (k0, k1) = (&self.keys[i], &self.keys[i + 1]);
        Ok(match self.method {
            RigidMethod::Sclerp => sclerp(k0, k1, u, Path::Oriented),
            RigidMethod::Bezier => {
                let (a, b) = &self.controls[i];
                let p = Path::Oriented;
                let q0 = sclerp(k0, a, u, p);
                let q1 = sclerp(a, b, u, p);
                let q2 = sclerp(b, k1, u, p);
                let r0 = sclerp(&q0, &q1, u, p);
                let r1 = sclerp(&q1, &q2, u, p);
                sclerp(&r0, &r1, u, p)
            }
        })
    }

    /// [`RigidTrack::eval`] of every query time into `out`.
    pub fn eval_into<T: Real>(&self, out: &mut [[T; 8]], t: &[f64]) -> Result<()> {
        if out.len() != t.len() {
            return Err(CoreError::Length {
                arg: "out",
                expected: t.len().to_string(),
                got: out.len(),
            });
        }
        crate::par::run(out, |start, chunk| {
            for (k, o) in chunk.iter_mut().enumerate() {
                *o = store(self.eval(t[start + k], start + k)?);
            }
            Ok(())
        })
    }
}
