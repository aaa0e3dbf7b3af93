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

/// Kochanek–Bartels tension, continuity and bias of the keys of a Squad or Bézier track.
///
/// Each slice is empty (0 at every key, the default), of length 1 (one value for every key)
/// or of length K (one value per key); values must be finite. With `L⁻ = log(q_i⁻¹ q_{i−1})`,
/// `L⁺ = log(q_i⁻¹ q_{i+1})` (quaternion logarithms, half-angle rotation vectors in the key's
/// frame) and the four KB weights of key i
///
/// ```text
/// α⁺ = (1−t)(1+b)(1+c)   β⁺ = (1−t)(1−b)(1−c)     (outgoing tangent, "source")
/// α⁻ = (1−t)(1+b)(1−c)   β⁻ = (1−t)(1−b)(1+c)     (incoming tangent, "destination")
/// ```
///
/// the key's outgoing and incoming log-space velocities `V±` (per time unit; the body-frame
/// angular velocity is `2V`) are the Kochanek–Bartels (1984) blends of the incoming chord
/// `−L⁻` and the outgoing chord `L⁺`, with each method's own non-uniform time weighting:
///
/// * Squad (KB's own adjustment, `H = h_{i−1} + h_i`): `V± = (α±·(−L⁻) + β±·L⁺)/H`;
/// * Bézier (the mean of the chord velocities): `V± = (α±·(−L⁻)/h_{i−1} + β±·L⁺/h_i)/2`.
///
/// At (0, 0, 0) both are today's tangents; `t = 1` gives zero tangents; `b = ±1` uses one
/// chord only (`+1`: the incoming one, "follow through"; `−1`: the outgoing one); `c ≠ 0`
/// makes `V⁺ ≠ V⁻` (the angular velocity jumps at the key by `2(V⁺ − V⁻)` in the body frame,
/// `V⁺ − V⁻ = c·(1−t)·((1+b)(−L⁻)w⁻ − (1−b)L⁺w⁺)` with `w⁻ = w⁺ = 2/H` for Squad and
/// `w⁻ = 1/h_{i−1}`, `w⁺ = 1/h_i` for Bézier: with `c = −1` each side follows its own chord).
/// At an open end the missing neighbour is the mirror image of the existing one (both chords
/// equal `Δ`), so `V⁺_0 = (1−t)(1+bc)Δ` and `V⁻_{K−1} = (1−t)(1−bc)Δ`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Tcb<'a> {
    /// Tension `t` (1: zero tangents, the curve stops at the key; negative: rounder).
    pub tension: &'a [f64],
    /// Continuity `c` (0: C1; ≠ 0: separate incoming and outgoing tangents).
    pub continuity: &'a [f64],
    /// Bias `b` (+1: the incoming chord only; −1: the outgoing chord only).
    pub bias: &'a [f64],
}

impl Tcb<'_> {
    fn args(&self) -> [(&'static str, &[f64]); 3] {
        [
            ("tension", self.tension),
            ("continuity", self.continuity),
            ("bias", self.bias),
        ]
    }

    /// Whether every parameter is absent (all keys at (0, 0, 0) by default).
    pub fn is_default(&self) -> bool {
        self.args().iter().all(|(_, v)| v.is_empty())
    }

    /// The first parameter given (for error messages), if any.
    pub fn first_given(&self) -> Option<&'static str> {
        self.args()
            .iter()
            .find(|(_, v)| !v.is_empty())
            .map(|(n, _)| *n)
    }

    /// Check lengths (0, 1 or `k`) and finiteness; with `cyclic`, key `k − 1` is key 0 and
    /// must carry the same values.
    pub(crate) fn check(&self, k: usize, cyclic: bool) -> Result<()> {
        for (arg, v) in self.args() {
            if v.len() > 1 && v.len() != k {
                return Err(CoreError::Length {
                    arg,
                    expected: format!("1 or {k} (one value, or one per key)"),
                    got: v.len(),
                });
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(CoreError::NonFinite { arg, index: i });
            }
            if cyclic && v.len() == k && k >= 2 && v[k - 1] != v[0] {
                return Err(CoreError::InvalidArgument {
                    arg,
                    what: format!(
                        "must be equal at indices 0 and {} with extrapolate='cycle' (the last key \
                         is the first key), got {} and {}",
                        k - 1,
                        v[0],
                        v[k - 1]
                    ),
                });
            }
        }
        Ok(())
    }

    /// `(t, c, b)` of key `i`.
    fn at(&self, i: usize) -> (f64, f64, f64) {
        let g = |v: &[f64]| match v.len() {
            0 => 0.0,
            1 => v[0],
            _ => v[i],
        };
        (g(self.tension), g(self.continuity), g(self.bias))
    }
}

/// The KB weights `(α⁺, β⁺, α⁻, β⁻)` of `(t, c, b)` (all exactly 1 at (0, 0, 0)).
fn kb_weights((t, c, b): (f64, f64, f64)) -> [f64; 4] {
    let s = 1.0 - t;
    [
        s * (1.0 + b) * (1.0 + c),
        s * (1.0 - b) * (1.0 - c),
        s * (1.0 + b) * (1.0 - c),
        s * (1.0 - b) * (1.0 + c),
    ]
}

fn is_zero(p: (f64, f64, f64)) -> bool {
    p.0 == 0.0 && p.1 == 0.0 && p.2 == 0.0
}

/// `q exp(v)` for a vector `v` (a point at log-distance `v` from `q` in `q`'s frame).
/// The control `q exp(v)` of key `index` at log offset `v` (half-angle); an offset of π/2 or
/// more (a control a half turn or more from its key) is refused: the curve would leave the key
/// along the shorter way to that control, not along the tangent asked for.
fn at_log(q: Quat, v: [f64; 3], index: usize) -> Result<Quat> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(n < std::f64::consts::FRAC_PI_2) {
        return Err(CoreError::Degenerate {
            arg: "rotations",
            index,
            what: format!(
                "needs a control {:.1} degrees from this key for its Kochanek-Bartels tangent \
                 (180 or more: no rotation holds that tangent); lower tension / continuity / \
                 bias here, use placement 'third', or add keys",
                (2.0 * n).to_degrees()
            ),
        });
    }
    Ok(normalize(quat::mul(q, quat::exp([v[0], v[1], v[2], 0.0]))))
}

/// Squad inner points (Shoemake 1987), corrected for non-uniform key times, with
/// Kochanek–Bartels tangents: `(s⁺, s⁻)`, the outgoing point of every key (used by the
/// segment that starts there) and the incoming one (used by the segment that ends there).
///
/// `s±_i = q_i exp(X±_i / 2)`: the Squad curve of segment i leaves `q_i` with log-space
/// velocity `(L⁺ + X⁺_i)/h_i` and segment i−1 reaches it with `−(L⁻ + X⁻_i)/h_{i−1}`, so
/// `X⁺ = h_i V⁺ − L⁺` and `X⁻ = −h_{i−1} V⁻ − L⁻` with `V±` of [`Tcb`] (Squad weighting):
///
/// ```text
/// X⁺ = −(h_i α⁺ L⁻ + (h_{i−1} − h_i (β⁺ − 1)) L⁺) / (h_{i−1} + h_i)
/// X⁻ = −((h_i − h_{i−1} (α⁻ − 1)) L⁻ + h_{i−1} β⁻ L⁺) / (h_{i−1} + h_i)
/// ```
///
/// At (0, 0, 0) both are `X = −(h_i L⁻ + h_{i−1} L⁺)/(h_{i−1} + h_i)` — bit for bit, the
/// weights being exact there — for uniform times Shoemake's `q_i exp(−(L⁺ + L⁻)/4)`, the one
/// choice that makes the curve C1 *in time*, with velocity `(L⁺ − L⁻)/(h_{i−1} + h_i)` (times
/// 2, in rad) at the key. Open ends: `s_0 = q_0`, `s_{K−1} = q_{K−1}` at (0, 0, 0) (the end
/// segments start/finish at the slerp velocity), else the mirror rule of [`Tcb`]. Cyclic
/// tracks use the wrap-around neighbours.
pub(crate) fn squad_controls(n: &Neighbours<'_>, tcb: &Tcb<'_>) -> Result<(Vec<Quat>, Vec<Quat>)> {
    let k = n.keys.len();
    let mut so = Vec::with_capacity(k);
    let mut si = Vec::with_capacity(k);
    for i in 0..k {
        let q = n.keys[i];
        let p = tcb.at(i);
        let [ap, bp, am, bm] = kb_weights(p);
        match (n.prev(i), n.next(i)) {
            (Some((pv, hp)), Some((x, hn))) => {
                let lm = log_rel(q, align(pv, q));
                let lp = log_rel(q, align(x, q));
                let (wm, wp) = (hn * ap, hp - hn * (bp - 1.0));
                let xo: [f64; 3] =
                    std::array::from_fn(|j| -(wm * lm[j] + wp * lp[j]) / (hp + hn) / 2.0);
                so.push(at_log(q, xo, i)?);
                let (wm, wp) = (hn - hp * (am - 1.0), hp * bm);
                let xi: [f64; 3] =
                    std::array::from_fn(|j| -(wm * lm[j] + wp * lp[j]) / (hp + hn) / 2.0);
                si.push(at_log(q, xi, i)?);
            }
            _ if is_zero(p) => {
                so.push(q);
                si.push(q);
            }
            (None, Some((x, _))) => {
                // mirror: L⁻ = −L⁺; X⁺ = ((1−t)(1+bc) − 1) L⁺, X⁻ = (1 − (1−t)(1−bc)) L⁺
                let lp = log_rel(q, align(x, q));
                let (fo, fi) = ((ap + bp) / 2.0 - 1.0, 1.0 - (am + bm) / 2.0);
                so.push(at_log(q, lp.map(|v| fo * v / 2.0), i)?);
                si.push(at_log(q, lp.map(|v| fi * v / 2.0), i)?);
            }
            (Some((pv, _)), None) => {
                // mirror: L⁺ = −L⁻; X⁻ = ((1−t)(1−bc) − 1) L⁻, X⁺ = (1 − (1−t)(1+bc)) L⁻
                let lm = log_rel(q, align(pv, q));
                let (fi, fo) = ((am + bm) / 2.0 - 1.0, 1.0 - (ap + bp) / 2.0);
                so.push(at_log(q, lm.map(|v| fo * v / 2.0), i)?);
                si.push(at_log(q, lm.map(|v| fi * v / 2.0), i)?);
            }
            (None, None) => {
                so.push(q);
                si.push(q);
            }
        }
    }
    Ok((so, si))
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
/// Construction at keys whose Kochanek–Bartels parameters are (0, 0, 0) (all keys by
/// default), with `f` = 1/3 ([`Placement::Third`]) or 1 ([`Placement::Literal`]):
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
/// At a key with other parameters the tangents are Kochanek–Bartels' in log space ([`Tcb`],
/// Bézier weighting): `a_n = q_n exp(f h_n V⁺_n)`, `b_n = q_n exp(−f h_{n−1} V⁻_n)` (the
/// De Casteljau cubic leaves `q_n` with log-velocity `3 log(q_n⁻¹ a_n)/h_n`). At (0, 0, 0) this
/// is `V = (−L⁻/h_{n−1} + L⁺/h_n)/2`, which the lecture's `â_n` matches to third order in the
/// step angles (exactly for keys about one axis).
///
/// Errors when `c` and `q_{n+1}` are antipodal (a reversal by 180°: no midpoint).
pub(crate) fn bezier_controls(
    n: &Neighbours<'_>,
    placement: Placement,
    tcb: &Tcb<'_>,
) -> Result<(Vec<Quat>, Vec<Quat>)> {
    let f = placement.factor();
    let k = n.keys.len();
    let mut a = Vec::with_capacity(k);
    let mut b = Vec::with_capacity(k);
    for i in 0..k {
        let q = n.keys[i];
        let p = tcb.at(i);
        if !is_zero(p) {
            let [ap, bp, am, bm] = kb_weights(p);
            // chord velocities (log space, per time unit) in and out; a missing one mirrored
            let vin = n
                .prev(i)
                .map(|(pv, hp)| (log_rel(q, align(pv, q)).map(|v| -v / hp), hp));
            let vout = n
                .next(i)
                .map(|(x, hn)| (log_rel(q, align(x, q)).map(|v| v / hn), hn));
            let ((di, hp), (dout, hn)) = match (vin, vout) {
                (Some(u), Some(v)) => (u, v),
                (None, Some(v)) => (v, v),
                (Some(u), None) => (u, u),
                (None, None) => (([0.0; 3], 1.0), ([0.0; 3], 1.0)),
            };
            let vo: [f64; 3] = std::array::from_fn(|j| (ap * di[j] + bp * dout[j]) / 2.0);
            let vi: [f64; 3] = std::array::from_fn(|j| (am * di[j] + bm * dout[j]) / 2.0);
            a.push(at_log(q, vo.map(|v| f * hn * v), i)?);
            b.push(at_log(q, vi.map(|v| -f * hp * v), i)?);
            continue;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The Squad inner points as they were built before Kochanek–Bartels keys, verbatim.
    fn squad_before_tcb(n: &Neighbours<'_>) -> Vec<Quat> {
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

    /// A sign-continuous walk of `k` keys with steps up to ~1.6 rad and non-uniform times.
    fn walk(k: usize, seed: u64) -> (Vec<f64>, Vec<Quat>) {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut r = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut t, mut q) = (vec![0.0], vec![quat::IDENTITY]);
        for _ in 1..k {
            t.push(t.last().unwrap() + 0.3 + 1.7 * r());
            let v = [r() - 0.5, r() - 0.5, r() - 0.5, 0.0];
            let step = quat::exp(v);
            q.push(normalize(quat::mul(*q.last().unwrap(), step)));
        }
        (t, q)
    }

    #[test]
    fn squad_at_zero_is_the_old_construction_bit_for_bit() {
        for seed in 0..200 {
            let (t, q) = walk(12, seed);
            for cyclic in [false, true] {
                let mut q = q.clone();
                if cyclic {
                    q[11] = q[0];
                }
                let n = Neighbours {
                    keys: &q,
                    times: &t,
                    cyclic,
                };
                let old = squad_before_tcb(&n);
                let zeros = [0.0; 12];
                for tcb in [
                    Tcb::default(),
                    Tcb {
                        tension: &[0.0],
                        continuity: &zeros,
                        bias: &[0.0],
                    },
                ] {
                    let (so, si) = squad_controls(&n, &tcb).unwrap();
                    assert_eq!(so, old, "seed {seed}");
                    assert_eq!(si, old, "seed {seed}");
                }
            }
        }
    }

    #[test]
    fn kb_weights_are_exact_at_zero() {
        assert_eq!(kb_weights((0.0, 0.0, 0.0)), [1.0; 4]);
        // t = 1: zero tangents whatever c and b
        assert_eq!(kb_weights((1.0, 0.3, -0.7)), [0.0; 4]);
        // b = +1: only the incoming chord; b = −1: only the outgoing one
        let [_, bp, _, bm] = kb_weights((0.0, 0.4, 1.0));
        assert_eq!((bp, bm), (0.0, 0.0));
        let [ap, _, am, _] = kb_weights((0.0, 0.4, -1.0));
        assert_eq!((ap, am), (0.0, 0.0));
    }
}
