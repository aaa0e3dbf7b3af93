//! Control points of the smooth keyframe curves: Shoemake's Squad inner points and the
//! lecture's spherical Bézier controls (`Double`, `Bisect`).
//!
//! All functions take keys that are already sign-continuous (hemisphere-aligned); neighbours
//! reached through a cyclic wrap are aligned again here. Inner arcs are never flipped.

use crate::error::{CoreError, Result};
use crate::interp::{slerp, Path};
use crate::quat::{self, add, dot, neg, normalize, scale, sub, Quat};

/// `Double(p, q) = 2 (p·q) q − p`: the reflection of `p` through `q` on the great circle
/// through both, i.e. the point as far beyond `q` as `p` is before it.
#[inline]
pub fn double(p: Quat, q: Quat) -> Quat {
    sub(scale(q, 2.0 * dot(p, q)), p)
}

/// `Bisect(p, q) = (p + q) / ‖p + q‖`: the midpoint of the arc. `None` for antipodal inputs.
#[inline]
pub fn bisect(p: Quat, q: Quat) -> Option<Quat> {
    let s = add(p, q);
    let n = quat::norm(s);
    if n == 0.0 {
        None
    } else {
        Some(scale(s, 1.0 / n))
    }
}

fn align(q: Quat, to: Quat) -> Quat {
    if dot(q, to) < 0.0 {
        neg(q)
    } else {
        q
    }
}

/// Vector part of `log(p* q)` for unit quaternions (the half-angle rotation vector from p to q
/// in p's frame).
fn log_rel(p: Quat, q: Quat) -> [f64; 3] {
    let l = quat::log(quat::mul(quat::conj(p), q));
    [l[0], l[1], l[2]]
}

/// Neighbour lookup: (previous key, time step before, next key, time step after) of key `i`,
/// or `None` at an open end.
pub(crate) struct Neighbours<'a> {
    pub keys: &'a [Quat],
    pub times: &'a [f64],
    pub cyclic: bool,
}

impl Neighbours<'_> {
    pub(crate) fn prev(&self, i: usize) -> Option<(Quat, f64)> {
        let k = self.keys.len();
        if i > 0 {
            Some((self.keys[i - 1], self.times[i] - self.times[i - 1]))
        } else if self.cyclic && k >= 2 {
            // key K-1 is the same rotation as key 0: the one before key 0 is key K-2
            Some((self.keys[k - 2], self.times[k - 1] - self.times[k - 2]))
        } else {
            None
        }
    }
    pub(crate) fn next(&self, i: usize) -> Option<(Quat, f64)> {
        let k = self.keys.len();
        if i + 1 < k {
            Some((self.keys[i + 1], self.times[i + 1] - self.times[i]))
        } else if self.cyclic && k >= 2 {
            Some((self.keys[1], self.times[1] - self.times[0]))
        } else {
            None
        }
    }
}

/// Squad inner points `s_i` (Shoemake 1987), corrected for non-uniform key times.
///
/// `s_i = q_i exp(X_i / 2)` with `X_i = −(h_i L⁻ + h_{i−1} L⁺)/(h_{i−1} + h_i)`, where
/// `L⁺ = log(q_i⁻¹ q_{i+1})`, `L⁻ = log(q_i⁻¹ q_{i−1})` and `h` the time steps. For uniform
/// times this is Shoemake's `q_i exp(−(L⁺ + L⁻)/4)`; in general it is the one choice that
/// makes the curve C1 *in time*, with velocity `(L⁺ − L⁻)/(h_{i−1} + h_i)` (times 2, in rad) at
/// the key. Open ends: `s_0 = q_0`, `s_{K−1} = q_{K−1}` (the end segments start/finish at the
/// slerp velocity). Cyclic tracks use the wrap-around neighbours.
pub(crate) fn squad_controls(n: &Neighbours<'_>) -> Vec<Quat> {
    (0..n.keys.len())
        .map(|i| {
            let q = n.keys[i];
            match (n.prev(i), n.next(i)) {
                (Some((p, hp)), Some((x, hn))) => {
                    let lm = log_rel(q, align(p, q));
                    let lp = log_rel(q, align(x, q));
                    let x2: [f64; 3] =
                        std::array::from_fn(|k| -(hn * lm[k] + hp * lp[k]) / (hp + hn) / 2.0);
                    normalize(quat::mul(q, quat::exp([x2[0], x2[1], x2[2], 0.0])))
                }
                _ => q,
            }
        })
        .collect()
}

/// Where the Bézier control points sit along the tangent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// A third of the way to the lecture's `a_n` (the Catmull–Rom analogue): constant speed on
    /// evenly spaced keys about one axis. The default.
    Third,
    /// The lecture's `a_n = Bisect(Double(q_{n−1}, q_n), q_{n+1})` itself: on evenly spaced
    /// coaxial keys it lands on `q_{n+1}` (and `b_{n+1}` on `q_n`), so the speed within a
    /// segment is `3 (1 − 2u)²` times its mean: three times the mean at the keys, zero half-way.
    Literal,
}

impl Placement {
    /// The names [`Placement::parse`] accepts, in this order.
    pub const NAMES: &'static [&'static str] = &["third", "literal"];

    /// Parse `"third"` or `"literal"`.
    pub fn parse(s: &str) -> Result<Placement> {
        match s {
            "third" => Ok(Placement::Third),
            "literal" => Ok(Placement::Literal),
            _ => Err(crate::error::one_of("placement", Placement::NAMES, s)),
        }
    }
    fn factor(self) -> f64 {
        match self {
            Placement::Third => 1.0 / 3.0,
            Placement::Literal => 1.0,
        }
    }
}

/// The lecture's spherical Bézier controls: for each key `n`, the outgoing control `a_n` (used
/// by segment n) and the incoming control `b_n` (used by segment n−1).
///
/// Construction, with `f` = 1/3 ([`Placement::Third`]) or 1 ([`Placement::Literal`]):
/// * `c = Double(q_{n−1}, q_n)`, generalised to non-uniform times as the point the incoming
///   arc reaches after the outgoing step's duration: `slerp(q_{n−1}, q_n; 1 + h_n/h_{n−1})`
///   (exactly `Double` when `h_n = h_{n−1}`);
/// * `â_n = Bisect(c, q_{n+1})` (the lecture's `a_n`);
/// * `a_n = slerp(q_n, â_n; f)`, `b_n = slerp(q_n, â_n; −f h_{n−1}/h_n)` — for uniform times
///   `b_n = Double(a_n, q_n)`, the lecture's `b_n`. The velocity leaving and reaching `q_n` is
///   then the same per unit time: the curve is C1 in time.
/// * Open ends: the missing neighbour is the mirror image, so `â_0 = q_1` and
///   `b̂_{K−1} = q_{K−2}`: the end segments start by heading straight for their neighbour key.
///
/// Errors when `c` and `q_{n+1}` are antipodal (a reversal by 180°: no midpoint).
pub(crate) fn bezier_controls(
    n: &Neighbours<'_>,
    placement: Placement,
) -> Result<(Vec<Quat>, Vec<Quat>)> {
    let f = placement.factor();
    let k = n.keys.len();
    let mut a = Vec::with_capacity(k);
    let mut b = Vec::with_capacity(k);
    for i in 0..k {
        let q = n.keys[i];
        match (n.prev(i), n.next(i)) {
            (Some((p, hp)), Some((x, hn))) => {
                let p = align(p, q);
                let x = align(x, q);
                let c = align(slerp(p, q, 1.0 + hn / hp, Path::Oriented), x);
                let hat = bisect(c, x).ok_or_else(|| CoreError::Degenerate {
                    arg: "rotations",
                    index: i,
                    what: "reverses by 180 degrees here: the Bezier control Bisect(Double(q[n-1], \
                           q[n]), q[n+1]) is undefined"
                        .into(),
                })?;
                let hat = align(hat, q);
                a.push(slerp(q, hat, f, Path::Oriented));
                b.push(slerp(q, hat, -f * hp / hn, Path::Oriented));
            }
            (None, Some((x, _))) => {
                let x = align(x, q);
                a.push(slerp(q, x, f, Path::Oriented));
                b.push(slerp(q, x, -f, Path::Oriented));
            }
            (Some((p, _)), None) => {
                let p = align(p, q);
                b.push(slerp(q, p, f, Path::Oriented));
                a.push(slerp(q, p, -f, Path::Oriented));
            }
            (None, None) => {
                a.push(q);
                b.push(q);
            }
        }
    }
    Ok((a, b))
}
