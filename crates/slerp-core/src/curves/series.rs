//! The lecture's "series of rotations" helpers: frames allocated by angle, the local speed
//! measure V(q_i), and the batch `Double` / `Bisect` operations.

use crate::batch::{at, check_len, check_unit};
use crate::controls;
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat};
use crate::real::{load, store, Real};

/// Rotation angle between each pair of consecutive keys (radians).
pub fn key_angles(keys: &[Quat]) -> Vec<f64> {
    keys.windows(2)
        .map(|w| quat::angle_between(quat::normalize(w[0]), quat::normalize(w[1])))
        .collect()
}

/// Integer frame counts per interval, proportional to the angle between consecutive keys,
/// summing exactly to `total` (the lecture's reparametrization).
///
/// Largest-remainder rounding: each interval first gets `floor(total·θ_i/Σθ)`, then the
/// frames left over go one each to the intervals with the largest fractional parts, ties
/// (fractional parts equal to 1e-9) to the earlier interval. An interval of zero angle gets 0 frames; if every interval has zero
/// angle, the frames are split as evenly as possible (earlier intervals first).
pub fn allocate_frames(angles: &[f64], total: u64) -> Vec<u64> {
    let n = angles.len();
    if n == 0 {
        return vec![];
    }
    let sum: f64 = angles.iter().sum();
    let weights: Vec<f64> = if sum > 0.0 {
        angles.to_vec()
    } else {
        vec![1.0; n]
    };
    let wsum: f64 = weights.iter().sum();
    let quotas: Vec<f64> = weights.iter().map(|w| total as f64 * w / wsum).collect();
    let mut counts: Vec<u64> = quotas.iter().map(|q| q.floor() as u64).collect();
    let given: u64 = counts.iter().sum();
    let mut order: Vec<usize> = (0..n).collect();
    // fractional parts equal to 1e-9 are ties (angles computed from rotations carry rounding
    // noise of ~1e-16; a tie in exact arithmetic must not be broken by it)
    let frac = |i: usize| ((quotas[i] - quotas[i].floor()) * 1e9).round() as i64;
    order.sort_by(|&a, &b| frac(b).cmp(&frac(a)).then(a.cmp(&b)));
    let left = total.saturating_sub(given) as usize;
    for &i in order.iter().take(left) {
        counts[i] += 1;
    }
    counts
}

/// The lecture's local speed measure along series of `len` samples:
/// `V(q_i) = ‖q_i − q_{i−1}‖/2 + ‖q_i − q_{i+1}‖/2`, each neighbour taken on `q_i`'s
/// hemisphere (the sign of `±q_{i±1}` nearer to `q_i`), so the measure sees rotations, not
/// signs. At the two ends the one existing neighbour counts twice: `V(q_0) = ‖q_0 − q_1‖`,
/// so that a constant-speed series has the same V everywhere. A series of one sample has V = 0.
pub fn local_speed_into<T: Real>(out: &mut [T], q: &[[T; 4]], len: usize) -> Result<()> {
    if q.len() != out.len() || len == 0 || !q.len().is_multiple_of(len) {
        return Err(CoreError::Length {
            arg: "samples",
            expected: format!("a multiple of {len}"),
            got: q.len(),
        });
    }
    check_unit("samples", q)?;
    let chord = |a: Quat, b: Quat| quat::norm(quat::sub(a, b)).min(quat::norm(quat::add(a, b)));
    for (os, qs) in out.chunks_mut(len).zip(q.chunks(len)) {
        let v: Vec<Quat> = qs.iter().map(load).collect();
        for i in 0..len {
            let s = if len == 1 {
                0.0
            } else if i == 0 {
                chord(v[0], v[1])
            } else if i == len - 1 {
                chord(v[i], v[i - 1])
            } else {
                chord(v[i], v[i - 1]) / 2.0 + chord(v[i], v[i + 1]) / 2.0
            };
            os[i] = T::from_f64(s);
        }
    }
    Ok(())
}

/// Batch [`controls::double`] of unit quaternions.
pub fn double_into<T: Real>(out: &mut [[T; 4]], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    check_unit("p", p)?;
    check_unit("q", q)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store(controls::double(load(at(p, i)), load(at(q, i))));
    }
    Ok(())
}

/// Batch [`controls::bisect`] of unit quaternions; antipodal pairs are an error.
pub fn bisect_into<T: Real>(out: &mut [[T; 4]], p: &[[T; 4]], q: &[[T; 4]]) -> Result<()> {
    check_len("p", p, out.len())?;
    check_len("q", q, out.len())?;
    check_unit("p", p)?;
    check_unit("q", q)?;
    for (i, o) in out.iter_mut().enumerate() {
        let r = controls::bisect(load(at(p, i)), load(at(q, i))).ok_or_else(|| {
            CoreError::Degenerate {
                arg: "q",
                index: i,
                what: "is antipodal to p (q = -p): their midpoint is undefined".into(),
            }
        })?;
        *o = store(r);
    }
    Ok(())
}

/// [`allocate_frames`] for keys given as unit quaternions (validated).
pub fn allocate_frames_for<T: Real>(keys: &[[T; 4]], total: u64) -> Result<Vec<u64>> {
    check_unit("rotations", keys)?;
    if keys.len() < 2 {
        return Err(CoreError::InvalidArgument {
            arg: "rotations",
            what: format!(
                "has {} key(s); allocating frames needs at least two",
                keys.len()
            ),
        });
    }
    let k: Vec<Quat> = keys.iter().map(load).collect();
    Ok(allocate_frames(&key_angles(&k), total))
}
