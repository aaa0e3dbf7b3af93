//! Vector channels: translation and scale keyframes (glTF's `translation` / `scale` paths),
//! interpolated as glTF defines them: STEP, LINEAR (componentwise lerp) or CUBICSPLINE
//! (cubic Hermite with per-key in / out tangents, not normalised), sampled with a cursor.

use crate::batch::check_finite_n;
use crate::error::{CoreError, Result};
use crate::track::Extrapolate;

/// How a vector channel interpolates between its keys (glTF's sampler interpolation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VecInterp {
    /// Hold each key until the next.
    Step,
    /// Componentwise `(1 − u) v_k + u v_{k+1}`.
    Linear,
    /// glTF's cubic Hermite spline with in / out tangents (per unit time).
    CubicSpline,
}

impl VecInterp {
    /// Parse `"step"`, `"linear"` or `"cubicspline"` (the names of
    /// `slerp.options.VECTOR_INTERPOLATIONS`).
    pub fn parse(s: &str) -> Result<VecInterp> {
        match s {
            "step" => Ok(VecInterp::Step),
            "linear" => Ok(VecInterp::Linear),
            "cubicspline" => Ok(VecInterp::CubicSpline),
            _ => Err(CoreError::InvalidArgument {
                arg: "interpolation",
                what: format!("must be one of 'step', 'linear', 'cubicspline', got {s:?}"),
            }),
        }
    }
}

/// CUBICSPLINE tangents: `(in_tangents, out_tangents)`, one each per key.
pub type Tangents<'a> = (&'a [[f64; 3]], &'a [[f64; 3]]);

/// A validated 3-vector keyframe channel.
#[derive(Clone, Debug)]
pub struct VecTrack {
    times: Vec<f64>,
    values: Vec<[f64; 3]>,
    /// CUBICSPLINE: in-tangent `a_k` of each key (empty otherwise)
    tin: Vec<[f64; 3]>,
    /// CUBICSPLINE: out-tangent `b_k` of each key (empty otherwise)
    tout: Vec<[f64; 3]>,
    interp: VecInterp,
}

/// Where a query falls on a channel.
#[derive(Clone, Copy, Debug)]
pub(crate) enum VAt {
    Key(usize),
    Seg(usize, f64),
}

#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN-safe: NaN is already refused
/// Check key times: finite, strictly increasing, at least `min` of them.
pub(crate) fn check_times(times: &[f64], min: usize) -> Result<()> {
    crate::batch::check_finite("times", times)?;
    if times.len() < min {
        return Err(CoreError::Times {
            arg: "times",
            index: times.len().saturating_sub(1),
            what: format!("has {} key(s); a channel needs at least {min}", times.len()),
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
    Ok(())
}

/// Map a query time onto `[t0, tl]` under an extrapolation rule: `Ok(Some(t))` inside (or
/// wrapped by `Cycle`), `Ok(None)` when it lies outside under `Extend` (the caller continues
/// the end segment), an error under `Error`. `Clamp` clamps.
#[inline(always)]
pub(crate) fn map_time(
    t: f64,
    t0: f64,
    tl: f64,
    ex: Extrapolate,
    index: usize,
) -> Result<Option<f64>> {
    if t >= t0 && t <= tl {
        return Ok(Some(t));
    }
    match ex {
        Extrapolate::Error => Err(CoreError::Times {
            arg: "t",
            index,
            what: format!(
                "is {t}, outside the channel's time range [{t0}, {tl}]; pass \
                 extrapolate='clamp', 'extend' or 'cycle' to allow it"
            ),
        }),
        Extrapolate::Clamp => Ok(Some(if t < t0 { t0 } else { tl })),
        Extrapolate::Extend => Ok(None),
        Extrapolate::Cycle => {
            if tl == t0 {
                return Ok(Some(t0));
            }
            let w = t0 + (t - t0).rem_euclid(tl - t0);
            Ok(Some(if w >= tl { t0 } else { w }))
        }
    }
}

impl VecTrack {
    /// Build a channel. `times`: finite, strictly increasing, at least one (a single key is a
    /// constant channel). `values`: finite, one per time. `tangents`: for
    /// [`VecInterp::CubicSpline`] only, `(in_tangents, out_tangents)`, one each per key,
    /// finite (glTF's `a_k`, `b_k`, per unit time: the spline multiplies them by the segment's
    /// duration).
    pub fn new(
        times: &[f64],
        values: &[[f64; 3]],
        interp: VecInterp,
        tangents: Option<Tangents<'_>>,
    ) -> Result<VecTrack> {
        check_times(times, 1)?;
        if values.len() != times.len() {
            return Err(CoreError::Length {
                arg: "values",
                expected: format!("{} (one per time)", times.len()),
                got: values.len(),
            });
        }
        check_finite_n("values", values)?;
        let (tin, tout) = match (interp, tangents) {
            (VecInterp::CubicSpline, Some((a, b))) => {
                for (name, s) in [("in_tangents", a), ("out_tangents", b)] {
                    if s.len() != times.len() {
                        return Err(CoreError::Length {
                            arg: name,
                            expected: format!("{} (one per time)", times.len()),
                            got: s.len(),
                        });
                    }
                }
                check_finite_n("in_tangents", a)?;
                check_finite_n("out_tangents", b)?;
                (a.to_vec(), b.to_vec())
            }
            (VecInterp::CubicSpline, None) => {
                return Err(CoreError::InvalidArgument {
                    arg: "in_tangents",
                    what: "and out_tangents are needed by interpolation 'cubicspline'".into(),
                })
            }
            (_, Some(_)) => {
                return Err(CoreError::InvalidArgument {
                    arg: "in_tangents",
                    what: "and out_tangents are only used by interpolation 'cubicspline'".into(),
                })
            }
            (_, None) => (vec![], vec![]),
        };
        Ok(VecTrack {
            times: times.to_vec(),
            values: values.to_vec(),
            tin,
            tout,
            interp,
        })
    }

    /// Key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// Key values.
    pub fn values(&self) -> &[[f64; 3]] {
        &self.values
    }
    /// In-tangents (CUBICSPLINE; empty otherwise).
    pub fn in_tangents(&self) -> &[[f64; 3]] {
        &self.tin
    }
    /// Out-tangents (CUBICSPLINE; empty otherwise).
    pub fn out_tangents(&self) -> &[[f64; 3]] {
        &self.tout
    }
    /// The interpolation.
    pub fn interp(&self) -> VecInterp {
        self.interp
    }

    #[inline(always)]
    pub(crate) fn locate(
        &self,
        t: f64,
        ex: Extrapolate,
        cur: &mut usize,
        index: usize,
    ) -> Result<VAt> {
        let ts = &self.times;
        let last = ts.len() - 1;
        if !t.is_finite() {
            return Err(CoreError::NonFinite { arg: "t", index });
        }
        let (t0, tl) = (ts[0], ts[last]);
        let t = match map_time(t, t0, tl, ex, index)? {
            Some(t) => t,
            None => {
                // extend: continue the first / last segment (a constant for step or one key)
                if last == 0 || self.interp == VecInterp::Step {
                    return Ok(VAt::Key(if t < t0 { 0 } else { last }));
                }
                let i = if t < t0 { 0 } else { last - 1 };
                return Ok(VAt::Seg(i, (t - ts[i]) / (ts[i + 1] - ts[i])));
            }
        };
        if t == tl {
            return Ok(VAt::Key(last));
        }
        let i = crate::track::cursor_segment(ts, t, cur);
        if t == ts[i] || self.interp == VecInterp::Step {
            return Ok(VAt::Key(i));
        }
        Ok(VAt::Seg(i, (t - ts[i]) / (ts[i + 1] - ts[i])))
    }

    /// The value at a located point.
    #[inline(always)]
    pub(crate) fn value_at(&self, at: VAt) -> [f64; 3] {
        match at {
            VAt::Key(i) => self.values[i],
            VAt::Seg(i, u) => {
                let (a, b) = (self.values[i], self.values[i + 1]);
                match self.interp {
                    VecInterp::Step => a,
                    VecInterp::Linear => std::array::from_fn(|k| (1.0 - u) * a[k] + u * b[k]),
                    VecInterp::CubicSpline => {
                        let td = self.times[i + 1] - self.times[i];
                        let (u2, u3) = (u * u, u * u * u);
                        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
                        let h10 = (u3 - 2.0 * u2 + u) * td;
                        let h01 = -2.0 * u3 + 3.0 * u2;
                        let h11 = (u3 - u2) * td;
                        let (bo, ai) = (self.tout[i], self.tin[i + 1]);
                        std::array::from_fn(|k| h00 * a[k] + h10 * bo[k] + h01 * b[k] + h11 * ai[k])
                    }
                }
            }
        }
    }

    /// Evaluate at every `t` (any order; sorted times cost O(K + M) by a cursor).
    pub fn eval_into(&self, out: &mut [[f64; 3]], t: &[f64], ex: Extrapolate) -> Result<()> {
        if t.len() != out.len() {
            return Err(CoreError::Length {
                arg: "t",
                expected: out.len().to_string(),
                got: t.len(),
            });
        }
        let mut cur = 0usize;
        for (i, (o, &tv)) in out.iter_mut().zip(t).enumerate() {
            *o = self.value_at(self.locate(tv, ex, &mut cur, i)?);
        }
        Ok(())
    }
}
