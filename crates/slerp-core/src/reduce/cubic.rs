//! CUBICSPLINE channels after the FK rounds ([`Settings::cubic`]): per reduced channel, a
//! cubic Hermite curve with glTF's `CUBICSPLINE` semantics replaces the linear keys when it
//! keeps fewer keys and the subtree's object-space error stays within [`LOCAL_MARGIN`] of
//! every tolerance at every grid frame.
//!
//! **The curve** (glTF 2.0, Appendix C): between keys `k` and `k+1`, `Δ = t_{k+1} − t_k`,
//! `u = (t − t_k)/Δ`, `p(u) = (2u³−3u²+1) v_k + Δ(u³−2u²+u) b_k + (−2u³+3u²) v_{k+1} +
//! Δ(u³−u²) a_{k+1}` with `b_k` the out-tangent of key `k` and `a_{k+1}` the in-tangent of
//! key `k+1` (per unit time); a rotation is `p/‖p‖`. In- and out-tangents are independent, so
//! a segment's `(b_k, a_{k+1}, v_{k+1})` are its own once `v_k` is fixed.
//!
//! **The fit** ([`greedy_cubic`]): from each kept key (its value fixed), the farthest next key
//! (the doubling + bisection of [`farthest`]) whose segment, fitted to the samples it spans, is
//! within the channel's budget (the final per-frame budgets of the FK rounds, lever arms
//! included) at every frame and at every midpoint between frames (against the samples played
//! linearly there, by the budgets of both its frames). A segment's fit is weighted linear least
//! squares on the components at those frames and midpoints (the samples sign-aligned, weights
//! `1/budget²` as [`solve`]'s), its unknowns the offsets of `v_{k+1}`, `Δ b_k`, `Δ a_{k+1}` from
//! the chord line (a tiny ridge towards the chord keeps short segments determined); a
//! rotation's end value is then normalised and quantised, and the two tangents fitted again
//! with it fixed. A one-frame segment follows the slerp arc (its tangents the arc's
//! derivative). With `quantize`, tangents are clamped to `[-1, 1]` (what a normalised integer
//! holds) and rounded as the file rounds them, inside the check.
//!
//! **The check** ([`cubic_pass`]): the cubic channel is played at every grid frame and halfway
//! between frames into the candidate pose, and its joint's subtree measured frame by frame
//! ([`frame_ratios`], [`pose_subtree`]'s arithmetic) against the reference there (halfway:
//! the reference played linearly, what a BVH or LINEAR input plays; a continuous input has a
//! dense grid, and the caller measures it densely again). Where the subtree is over — often
//! where this channel's linear error offset its children's — the curve is drawn to the accepted
//! linear candidate's value at that frame with [`DRAWN`] of the budget (halved at each later
//! failure there), and the channel fitted again after its unchanged segments, up to
//! [`CUBIC_TRIES`] times; else it stays linear. Accepted channels update the candidate pose and
//! world matrices (frames and midpoints), so later channels are checked against them.

use super::*;

/// In- and out-tangents of each key of a cubic channel (glTF's `a_k`, `b_k`, per unit time;
/// translations and scales use the first three components).
pub type Tangents = (Vec<[f64; 4]>, Vec<[f64; 4]>);

/// Fits of one channel (the budget tightened after each failed check) before it stays linear.
pub const CUBIC_TRIES: usize = 8;

/// The share of its budget a frame keeps when the curve is drawn to the linear candidate's
/// value there (see [`cubic_pass`]).
const DRAWN: f64 = 0.25;

/// Ridge of a segment's least squares towards the chord, relative to its total weight.
const RIDGE: f64 = 1e-9;

/// The Hermite weights of `(v_k, Δ b_k, v_{k+1}, Δ a_{k+1})` at `u` in `[0, 1]`.
#[inline(always)]
fn basis(u: f64) -> [f64; 4] {
    let (u2, u3) = (u * u, u * u * u);
    [
        2.0 * u3 - 3.0 * u2 + 1.0,
        u3 - 2.0 * u2 + u,
        3.0 * u2 - 2.0 * u3,
        u3 - u2,
    ]
}

/// The value at `u` of the segment `v0 → v1` with scaled tangents `bb = Δ b_0`, `aa = Δ a_1`
/// (normalised for a rotation).
#[inline(always)]
fn hermite(
    path: usize,
    v0: [f64; 4],
    bb: [f64; 4],
    v1: [f64; 4],
    aa: [f64; 4],
    u: f64,
) -> [f64; 4] {
    let h = basis(u);
    let p: [f64; 4] =
        std::array::from_fn(|k| h[0] * v0[k] + h[1] * bb[k] + h[2] * v1[k] + h[3] * aa[k]);
    if path == 0 {
        quat::normalize(p)
    } else {
        [p[0], p[1], p[2], 0.0]
    }
}

/// A tangent as the file stores it: with `quantize`, clamped to `[-1, 1]` and rounded to the
/// normalised integer (the writer's `round(f · m)`, halves away from zero), decoded.
fn store_tangent(path: usize, t: [f64; 4], quant: Quantize) -> [f64; 4] {
    match quant {
        Quantize::Bits(b) if path == 0 => {
            let m = ((1u64 << (b - 1)) - 1) as f64;
            t.map(|x| (x.clamp(-1.0, 1.0) * m).round() / m)
        }
        _ => t,
    }
}

/// One fitted segment: the end value and the two tangents (per unit time).
#[derive(Clone, Copy)]
struct Seg {
    v1: [f64; 4],
    out0: [f64; 4],
    in1: [f64; 4],
}

/// Weighted least squares of `Σ_f w_f |Σ_i g_i(f) c_i − y_f|² + λ Σ_i |c_i|²` for `N`
/// unknown 4-vectors (`N` = 2 or 3): the normal equations, solved by Gaussian elimination.
fn lsq<const N: usize>(rows: &[([f64; N], f64, [f64; 4])], lambda: f64) -> Option<[[f64; 4]; N]> {
    let mut m = [[0.0; N]; N];
    let mut r = [[0.0; 4]; N];
    for (g, w, y) in rows {
        for i in 0..N {
            for j in 0..N {
                m[i][j] += w * g[i] * g[j];
            }
            for k in 0..4 {
                r[i][k] += w * g[i] * y[k];
            }
        }
    }
    for (i, row) in m.iter_mut().enumerate() {
        row[i] += lambda;
    }
    // elimination with partial pivoting
    for c in 0..N {
        let p = (c..N).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        m.swap(c, p);
        r.swap(c, p);
        if !(m[c][c].abs() > 1e-300) {
            return None;
        }
        for i in c + 1..N {
            let f = m[i][c] / m[c][c];
            for j in c..N {
                m[i][j] -= f * m[c][j];
            }
            for k in 0..4 {
                r[i][k] -= f * r[c][k];
            }
        }
    }
    let mut out = [[0.0; 4]; N];
    for i in (0..N).rev() {
        for k in 0..4 {
            let mut s = r[i][k];
            for j in i + 1..N {
                s -= m[i][j] * out[j][k];
            }
            out[i][k] = s / m[i][i];
        }
    }
    out.iter().flatten().all(|v| v.is_finite()).then_some(out)
}

/// The segment from `(a, v0)` to frame `c` fitted to the frames `a < f ≤ c` of `x` (samples
/// sign-aligned) and to the midpoints `xm` between the frames it spans (what the input plays
/// there: slerp / lerp of the samples), stored as `quant` stores it; and whether it is then
/// within `budget` at every frame and midpoint it spans (a midpoint by the budgets and lever
/// arms of both its frames).
#[allow(clippy::too_many_arguments)]
fn fit_segment(
    path: usize,
    lev: &Levers,
    times: &[f64],
    (x, xm): (&[[f64; 4]], &[[f64; 4]]),
    w: &[f64],
    budget: &[f64],
    a: usize,
    v0: [f64; 4],
    c: usize,
    quant: Quantize,
) -> (Seg, bool) {
    let dt = times[c] - times[a];
    let value = |v: [f64; 4]| {
        if path == 0 {
            quant.apply(quat::normalize(v))
        } else {
            v
        }
    };
    let sub = |p: [f64; 4], q: [f64; 4]| -> [f64; 4] { std::array::from_fn(|k| p[k] - q[k]) };
    let add = |p: [f64; 4], q: [f64; 4]| -> [f64; 4] { std::array::from_fn(|k| p[k] + q[k]) };
    let scale = |p: [f64; 4], s: f64| -> [f64; 4] { p.map(|v| v * s) };
    let tangents = |v1: [f64; 4], bb: [f64; 4], aa: [f64; 4]| Seg {
        v1,
        out0: store_tangent(path, scale(bb, 1.0 / dt), quant),
        in1: store_tangent(path, scale(aa, 1.0 / dt), quant),
    };
    let u_of = |t: f64| (t - times[a]) / dt;
    let mid = |m: usize| 0.5 * (times[m] + times[m + 1]);
    let check = |s: &Seg| {
        let (bb, aa) = (scale(s.out0, dt), scale(s.in1, dt));
        let at = |u: f64| hermite(path, v0, bb, s.v1, aa, u);
        (a + 1..=c).all(|f| local_error(path, lev, f, at(u_of(times[f])), x[f]) <= budget[f])
            && (a..c).all(|m| {
                let g = at(u_of(mid(m)));
                local_error(path, lev, m, g, xm[m]) <= budget[m]
                    && local_error(path, lev, m + 1, g, xm[m]) <= budget[m + 1]
            })
    };
    if c == a + 1 {
        // one step: a rotation follows the slerp arc (tangents its derivative at both ends),
        // a vector the line
        let v1 = if path == 0 { quant.apply(x[c]) } else { x[c] };
        let (bb, aa) = if path == 0 {
            let mut r = quat::mul(quat::conj(v0), v1);
            if r[3] < 0.0 {
                r = quat::neg(r);
            }
            let l = quat::log(r);
            (quat::mul(v0, l), quat::mul(v1, l))
        } else {
            (sub(v1, v0), sub(v1, v0))
        };
        let s = tangents(v1, bb, aa);
        return (s, true);
    }
    let weight = |f: usize| w[f];
    let total: f64 = (a + 1..=c).map(weight).sum();
    let (uniform, lambda) = if total > 0.0 && total.is_finite() {
        (false, RIDGE * total)
    } else {
        (true, RIDGE * (c - a) as f64)
    };
    let weight = |f: usize| if uniform { 1.0 } else { w[f] };
    // the points fitted: the frames after a, and the midpoints (weighted as the tighter of
    // their two frames)
    let points: Vec<(f64, f64, [f64; 4])> = (a + 1..=c)
        .map(|f| (u_of(times[f]), weight(f), x[f]))
        .chain((a..c).map(|m| (u_of(mid(m)), weight(m).max(weight(m + 1)), xm[m])))
        .collect();
    let chord = sub(x[c], v0);
    // unknowns: v1 − x_c, Δ b_0 − chord, Δ a_1 − chord; the base curve is the chord line
    let rows: Vec<([f64; 3], f64, [f64; 4])> = points
        .iter()
        .map(|&(u, wt, y)| {
            let h = basis(u);
            let y = std::array::from_fn(|k| y[k] - (v0[k] + u * chord[k]));
            ([h[2], h[1], h[3]], wt, y)
        })
        .collect();
    let Some(d) = lsq::<3>(&rows, lambda) else {
        return (tangents(value(x[c]), chord, chord), false);
    };
    let mut v1 = value(add(x[c], d[0]));
    let (mut bb, mut aa) = (add(chord, d[1]), add(chord, d[2]));
    if path == 0 {
        // the tangents again, with the stored (unit, quantised) end value fixed
        let ch = sub(v1, v0);
        let rows: Vec<([f64; 2], f64, [f64; 4])> = points
            .iter()
            .map(|&(u, wt, y)| {
                let h = basis(u);
                let y = std::array::from_fn(|k| {
                    y[k] - (h[0] * v0[k] + h[2] * v1[k] + (h[1] + h[3]) * ch[k])
                });
                ([h[1], h[3]], wt, y)
            })
            .collect();
        match lsq::<2>(&rows, lambda) {
            Some(e) => {
                bb = add(ch, e[0]);
                aa = add(ch, e[1]);
            }
            None => v1 = value(x[c]),
        }
    }
    let s = tangents(v1, bb, aa);
    let ok = check(&s);
    (s, ok)
}

/// A cubic channel: key frames, values, and tangents.
pub(super) struct Cubic {
    pub(super) keys: Vec<usize>,
    pub(super) values: Vec<[f64; 4]>,
    pub(super) tangents: Tangents,
}

impl Cubic {
    /// The keys up to the last one before frame `f` (at least the first): the segments that
    /// end before `f`, which a change of the targets or budgets at frames `>= f` leaves as
    /// they are; the last key's out-tangent dropped (the next segment's).
    fn before(mut self, f: usize) -> Cubic {
        let k = self.keys.partition_point(|&k| k < f).max(1);
        self.keys.truncate(k);
        self.values.truncate(k);
        self.tangents.0.truncate(k);
        self.tangents.1.truncate(k - 1);
        self
    }
}

/// Greedy cubic keys of one channel within `budget` (see the module docs), after the keys of
/// `prefix` (from the first frame when `None`).
pub(super) fn greedy_cubic(
    path: usize,
    lev: &Levers,
    times: &[f64],
    samples: &[[f64; 4]],
    budget: &[f64],
    quant: Quantize,
    prefix: Option<Cubic>,
) -> Cubic {
    let n = times.len();
    // sign-aligned samples (each nearer its predecessor): the curve is fitted on components
    let mut x = samples.to_vec();
    if path == 0 {
        for f in 1..n {
            if quat::dot(x[f - 1], x[f]) < 0.0 {
                x[f] = quat::neg(x[f]);
            }
        }
    }
    // what the input plays halfway between frames (slerp / lerp of the samples)
    let xm: Vec<[f64; 4]> = (0..n.saturating_sub(1))
        .map(|f| interp_at(path, x[f], x[f + 1], 0.5))
        .map(|m| if path == 0 { quat::normalize(m) } else { m })
        .collect();
    let w: Vec<f64> = iso_budget(lev, budget)
        .iter()
        .map(|&b| 1.0 / b.max(1e-12).powi(2))
        .collect();
    let first = if path == 0 { quant.apply(x[0]) } else { x[0] };
    let mut out = prefix.unwrap_or_else(|| Cubic {
        keys: vec![0],
        values: vec![first],
        tangents: (vec![[0.0; 4]], Vec::new()),
    });
    let mut a = *out.keys.last().unwrap_or(&0);
    let mut guess = 2;
    while a + 1 < n {
        let v0 = *out.values.last().unwrap_or(&first);
        let fit = |c: usize| fit_segment(path, lev, times, (&x, &xm), &w, budget, a, v0, c, quant);
        let (c, s) = farthest(a, n, guess, fit(a + 1).0, |c| {
            let (s, ok) = fit(c);
            ok.then_some(s)
        });
        out.keys.push(c);
        out.values.push(s.v1);
        out.tangents.1.push(s.out0);
        out.tangents.0.push(s.in1);
        guess = c - a;
        a = c;
    }
    out.tangents.1.push([0.0; 4]);
    out
}

/// A cubic channel played at every grid frame.
pub(super) fn play_cubic(path: usize, times: &[f64], c: &Cubic) -> Vec<[f64; 4]> {
    let mut out = Vec::with_capacity(times.len());
    for s in 0..c.keys.len() - 1 {
        let (a, b) = (c.keys[s], c.keys[s + 1]);
        let dt = times[b] - times[a];
        let bb = c.tangents.1[s].map(|v| v * dt);
        let aa = c.tangents.0[s + 1].map(|v| v * dt);
        out.push(c.values[s]);
        for f in a + 1..b {
            let u = (times[f] - times[a]) / dt;
            out.push(hermite(path, c.values[s], bb, c.values[s + 1], aa, u));
        }
    }
    out.push(c.values[c.keys.len() - 1]);
    out
}

impl Candidate<'_> {
    /// The world matrices of the subtree `sub` from `scratch` ([`pose_subtree`]'s, over all
    /// frames).
    fn adopt(&mut self, sub: &[usize], nj: usize, scratch: &[[f64; 16]]) {
        let ns = sub.len();
        for (f, row) in scratch.chunks_exact(ns).enumerate() {
            for (m, &p) in row.iter().zip(sub) {
                self.world[f * nj + p] = *m;
            }
        }
    }
}

/// Per frame of `cand`, the largest error/tolerance ratio over the joints of the subtree `sub`
/// (parents first) against the reference's world matrices `wm`: [`pose_subtree`] frame by
/// frame in one sweep (the parent map computed once); `mats` gets the subtree's world
/// matrices, frame major, as [`pose_subtree`]'s scratch (for [`Candidate::adopt`]).
fn frame_ratios(
    skeleton: &Skeleton,
    sub: &[usize],
    cand: &Candidate<'_>,
    wm: &[[f64; 16]],
    settings: &Settings,
    mats: &mut Vec<[f64; 16]>,
) -> Vec<f64> {
    let nj = skeleton.len();
    let ns = sub.len();
    let n = cand.rotations.len() / nj.max(1);
    let local = local_parents(skeleton, sub);
    mats.clear();
    mats.resize(n * ns, [0.0; 16]);
    let posed = Sliced {
        pose: cand.pose(),
        world: cand.world,
    };
    (0..n)
        .map(|f| {
            let row = &mut mats[f * ns..(f + 1) * ns];
            let mut worst: f64 = 0.0;
            pose_subtree(skeleton, sub, &local, f, &posed, row, |i, m| {
                let p = sub[i];
                worst = worst.max(ratio(
                    &wm[f * nj + p],
                    m,
                    settings.shell,
                    settings.tolerances[p],
                ));
                true
            });
            worst
        })
        .collect()
}

/// The pose halfway between consecutive frames of `p` (`F·J` → `(F−1)·J`): slerp / lerp of
/// each joint's two samples, what a linear (slerp) channel plays there.
fn midpoints(p: PoseRef<'_>, nj: usize) -> (Vec<Quat>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let n = p.rotations.len().saturating_sub(nj);
    let half = |a: [f64; 3], b: [f64; 3]| std::array::from_fn(|k| 0.5 * (a[k] + b[k]));
    (
        (0..n)
            .map(|i| interp::slerp(p.rotations[i], p.rotations[i + nj], 0.5, Path::Short))
            .collect(),
        (0..n)
            .map(|i| half(p.translations[i], p.translations[i + nj]))
            .collect(),
        (0..n)
            .map(|i| half(p.scales[i], p.scales[i + nj]))
            .collect(),
    )
}

/// A cubic channel played halfway between consecutive grid frames.
fn play_cubic_mid(path: usize, times: &[f64], c: &Cubic) -> Vec<[f64; 4]> {
    let mut out = Vec::with_capacity(times.len().saturating_sub(1));
    for s in 0..c.keys.len() - 1 {
        let (a, b) = (c.keys[s], c.keys[s + 1]);
        let dt = times[b] - times[a];
        let bb = c.tangents.1[s].map(|v| v * dt);
        let aa = c.tangents.0[s + 1].map(|v| v * dt);
        for m in a..b {
            let u = (0.5 * (times[m] + times[m + 1]) - times[a]) / dt;
            out.push(hermite(path, c.values[s], bb, c.values[s + 1], aa, u));
        }
    }
    out
}

/// The cubic pass (see the module docs): channels of `work` that go cubic get their keys and
/// values replaced; returns their tangents (`None`: the channel stays linear). `cand` must be
/// the pose the channels play (and `cand.world` its world matrices); both are updated. Besides
/// the grid frames, the subtree is checked halfway between them, against the reference played
/// linearly there (what a BVH or a LINEAR input plays), so a curve that meets the samples
/// does not swing between them.
#[allow(clippy::too_many_arguments)]
pub(super) fn cubic_pass(
    skeleton: &Skeleton,
    times: &[f64],
    reference: PoseRef<'_>,
    work: &mut [Work],
    cand: &mut Candidate<'_>,
    wm: &[[f64; 16]],
    settings: &Settings,
    subs: &[Vec<usize>],
) -> Result<Vec<Option<Tangents>>> {
    let nj = skeleton.len();
    let frames = times.len();
    // CUBICSPLINE outputs stay in the clip's one storage (the writer's: a channel's own
    // depth, `Settings::kept`, is for its LINEAR / STEP keys)
    let quant = |_: &Work| settings.quantize;
    let budget =
        |w: &Work| -> Vec<f64> { w.base.iter().zip(&w.mult).map(|(b, m)| b * m).collect() };
    let eligible = |w: &Work| !w.exact && w.keys.len() > 2 && frames > 2;
    let mut out: Vec<Option<Tangents>> = (0..work.len()).map(|_| None).collect();
    if !work.iter().any(eligible) {
        return Ok(out);
    }
    // first fits, in parallel, under each channel's final budgets
    let first: Vec<Option<Cubic>> = work
        .par_iter()
        .map(|w| {
            eligible(w).then(|| {
                greedy_cubic(
                    w.path,
                    &w.levers,
                    times,
                    &w.samples,
                    &budget(w),
                    quant(w),
                    None,
                )
            })
        })
        .collect();
    // the reference and the candidate halfway between frames
    let (rr, rt, rs) = midpoints(reference, nj);
    let wm_mid = world(
        skeleton,
        PoseRef {
            rotations: &rr,
            translations: &rt,
            scales: &rs,
        },
    )?;
    let (mut mr, mut mt, mut ms) = midpoints(cand.pose(), nj);
    let mut mw = world(
        skeleton,
        PoseRef {
            rotations: &mr,
            translations: &mt,
            scales: &ms,
        },
    )?;
    let mut mid = Candidate {
        rotations: &mut mr,
        translations: &mut mt,
        scales: &mut ms,
        world: &mut mw,
    };
    let (mut mats, mut mats_mid) = (Vec::new(), Vec::new());
    // per frame (or midpoint) the largest ratio of j's subtree; its world matrices in `m`
    let ratios = |c: &Candidate<'_>, w: &[[f64; 16]], j: usize, m: &mut Vec<_>| {
        frame_ratios(skeleton, &subs[j], c, w, settings, m)
    };
    for (wi, fit) in first.into_iter().enumerate() {
        let Some(mut fit) = fit else { continue };
        let w = &work[wi];
        let (j, path) = (w.joint, w.path);
        let mut b = budget(w);
        let old = cand.channel(nj, j, path, frames);
        let old_mid = mid.channel(nj, j, path, frames - 1);
        let mut target = w.samples.clone();
        let mut drawn = vec![false; frames];
        for attempt in 0..CUBIC_TRIES {
            if fit.keys.len() >= w.keys.len() {
                break;
            }
            cand.set_channel(nj, j, path, &play_cubic(path, times, &fit));
            mid.set_channel(nj, j, path, &play_cubic_mid(path, times, &fit));
            let rf = ratios(cand, wm, j, &mut mats);
            let rm = ratios(&mid, &wm_mid, j, &mut mats_mid);
            if rf.iter().chain(&rm).all(|&r| r <= LOCAL_MARGIN) {
                // accepted: the subtree's world matrices follow
                cand.adopt(&subs[j], nj, &mats);
                mid.adopt(&subs[j], nj, &mats_mid);
                let w = &mut work[wi];
                w.keys = fit.keys;
                w.values = fit.values;
                out[wi] = Some(fit.tangents);
                break;
            }
            // where the subtree is over (often where this channel's linear error offset its
            // children's), the curve is drawn to the linear candidate's value there, which the
            // FK rounds accepted, with a share of the budget that halves at each failure (a
            // midpoint over: both its frames)
            let mut over: Vec<bool> = rf.iter().map(|&r| r > LOCAL_MARGIN).collect();
            for (m, &r) in rm.iter().enumerate() {
                if r > LOCAL_MARGIN {
                    over[m] = true;
                    over[m + 1] = true;
                }
            }
            for f in (0..frames).filter(|&f| over[f]) {
                if drawn[f] {
                    b[f] *= 0.5;
                } else {
                    drawn[f] = true;
                    target[f] = old[f];
                    b[f] *= DRAWN;
                }
            }
            cand.set_channel(nj, j, path, &old);
            mid.set_channel(nj, j, path, &old_mid);
            if attempt + 1 == CUBIC_TRIES {
                break;
            }
            // the segments that end before the first frame changed stay as they are
            let from = over.iter().position(|&o| o).unwrap_or(frames);
            let prefix = fit.before(from);
            fit = greedy_cubic(path, &w.levers, times, &target, &b, quant(w), Some(prefix));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;

    fn wave(n: usize) -> (Vec<f64>, Vec<[f64; 4]>) {
        let times: Vec<f64> = (0..n).map(|f| f as f64 / 120.0).collect();
        let q = times
            .iter()
            .map(|t| quat::exp([0.4 * (3.0 * t).sin(), 0.3 * (2.0 * t).cos(), 0.1 * t, 0.0]))
            .collect();
        (times, q)
    }

    #[test]
    fn basis_is_gltf_hermite() {
        // the line with chord tangents, and the key values at both ends
        let (v0, v1) = ([1.0, 2.0, 3.0, 0.0], [3.0, 0.0, 1.0, 0.0]);
        let ch = [2.0, -2.0, -2.0, 0.0];
        for u in [0.0, 0.25, 0.5, 1.0] {
            let p = hermite(1, v0, ch, v1, ch, u);
            for k in 0..3 {
                assert!((p[k] - (v0[k] + u * ch[k])).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn cubic_keeps_fewer_keys_than_linear_within_the_budget() {
        let (times, q) = wave(600);
        let b = vec![0.0005; 600];
        let (lin, _) = solve(0, &None, &times, &q, &b, true, Quantize::None);
        for quant in [Quantize::None, Quantize::Bits(16)] {
            let c = greedy_cubic(0, &None, &times, &q, &b, quant, None);
            assert!(
                c.keys.len() < lin.len(),
                "{} vs {}",
                c.keys.len(),
                lin.len()
            );
            let got = play_cubic(0, &times, &c);
            for (g, x) in got.iter().zip(&q) {
                assert!(quat::angle_between(*g, *x) <= 0.0005 + 1e-12);
            }
            if quant != Quantize::None {
                let m = 32767.0;
                for t in c.tangents.0.iter().chain(&c.tangents.1).flatten() {
                    assert!(t.abs() <= 1.0 && ((t * m).round() - t * m).abs() < 1e-9);
                }
                assert!(c.values.iter().all(|v| quant.apply(*v) == *v));
            }
        }
    }

    #[test]
    fn zero_budget_keeps_every_frame() {
        let (times, q) = wave(40);
        let c = greedy_cubic(0, &None, &times, &q, &[0.0; 40], Quantize::None, None);
        let got = play_cubic(0, &times, &c);
        assert!(got
            .iter()
            .zip(&q)
            .all(|(g, x)| quat::angle_between(*g, *x) == 0.0));
    }

    #[test]
    fn reduce_with_cubic_keeps_fewer_keys_within_the_bound() {
        // a - b - c, rotations and the root's translation moving; 3 shell vertices at 0.1
        let sk = chain3();
        let frames = 300;
        let times: Vec<f64> = (0..frames).map(|f| f as f64 / 60.0).collect();
        let (r, t, s) = chain_pose(&times, |a| quat::exp([0.1 * a, 0.0, 0.5 * a, 0.0]));
        let pose = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let roles = CHAIN_ROLES;
        let mut settings = settings(0.1, vec![0.002; 3]);
        let lin = reduce(&sk, &times, pose, &roles, &settings).unwrap();
        assert!(lin.channels.iter().all(|c| c.tangents.is_none()));
        for quant in [Quantize::None, Quantize::Bits(16)] {
            settings.cubic = true;
            settings.quantize = quant;
            let out = reduce(&sk, &times, pose, &roles, &settings).unwrap();
            assert!(out.errors.iter().all(|&e| e <= 0.002));
            let keys = |o: &Reduced| o.channels.iter().map(|c| c.keys.len()).sum::<usize>();
            assert!(keys(&out) < keys(&lin), "{} vs {}", keys(&out), keys(&lin));
            assert!(out.channels.iter().any(|c| c.tangents.is_some()));
            // measured again from the keys and tangents, by the public metric, at the frames
            // and halfway between them (against the reference played linearly there)
            let mut cr = r.clone();
            let mut ct = t.clone();
            let mut mr = midpoints(pose, 3).0;
            let mut mt = midpoints(pose, 3).1;
            for c in &out.channels {
                let (got, mid) = match &c.tangents {
                    Some(tan) => {
                        let cu = Cubic {
                            keys: c.keys.clone(),
                            values: c.values.clone(),
                            tangents: tan.clone(),
                        };
                        (
                            play_cubic(c.path, &times, &cu),
                            play_cubic_mid(c.path, &times, &cu),
                        )
                    }
                    None => {
                        let g = play(c.path, &times, &c.keys, &c.values);
                        let m = (0..frames - 1)
                            .map(|f| interp_at(c.path, g[f], g[f + 1], 0.5))
                            .collect();
                        (g, m)
                    }
                };
                for (f, g) in got.into_iter().enumerate() {
                    match c.path {
                        0 => cr[f * 3 + c.joint] = g,
                        _ => ct[f * 3 + c.joint] = v3(g),
                    }
                }
                for (f, g) in mid.into_iter().enumerate() {
                    match c.path {
                        0 => mr[f * 3 + c.joint] = g,
                        _ => mt[f * 3 + c.joint] = v3(g),
                    }
                }
            }
            let cand = PoseRef {
                rotations: &cr,
                translations: &ct,
                scales: &s,
            };
            let mut e = vec![0.0; 3 * frames];
            shell_errors_into(&sk, pose, cand, 0.1, &mut e).unwrap();
            assert!(e.iter().all(|&v| v <= 0.002 + 1e-12));
            let (rr, rt, rs) = midpoints(pose, 3);
            let refm = PoseRef {
                rotations: &rr,
                translations: &rt,
                scales: &rs,
            };
            let candm = PoseRef {
                rotations: &mr,
                translations: &mt,
                scales: &rs,
            };
            let mut e = vec![0.0; 3 * (frames - 1)];
            shell_errors_into(&sk, refm, candm, 0.1, &mut e).unwrap();
            assert!(e.iter().all(|&v| v <= 0.002 + 1e-12));
        }
    }

    #[test]
    fn frame_ratios_match_subtree_ratio() {
        let (nj, frames) = (4, 5);
        let (sk, (r, t, s)) = branch4(frames);
        let wm = world(
            &sk,
            PoseRef {
                rotations: &r,
                translations: &t,
                scales: &s,
            },
        )
        .unwrap();
        let mut r2 = r.clone();
        for f in 0..frames {
            r2[f * nj + 1] = quat::normalize([0.1 * f as f64, 0.0, 0.0, 1.0]);
        }
        let mut cm = wm.clone();
        let settings = Settings {
            refit: false,
            cubic: true,
            ..settings(0.2, vec![0.5; nj])
        };
        let subs = subtrees(&sk);
        let (mut t2, mut s2) = (t.clone(), s.clone());
        let cand = Candidate {
            rotations: &mut r2,
            translations: &mut t2,
            scales: &mut s2,
            world: &mut cm,
        };
        let mut mats = Vec::new();
        let got = frame_ratios(&sk, &subs[1], &cand, &wm, &settings, &mut mats);
        let mut scratch = Vec::new();
        for f in 0..frames {
            let want = subtree_ratio(
                &sk,
                &subs[1],
                (f, f + 1),
                cand.pose(),
                cand.world,
                &wm,
                &settings,
                &mut scratch,
            );
            assert_eq!(got[f], want);
            assert_eq!(&mats[f * 3..f * 3 + 3], &scratch[..]);
        }
        assert!(got.iter().any(|&g| g > 0.0));
    }
}
