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
//! included) at every frame. A segment's fit is weighted linear least squares on the components
//! (the samples sign-aligned, weights `1/budget²` as [`solve`]'s), its unknowns the offsets of
//! `v_{k+1}`, `Δ b_k`, `Δ a_{k+1}` from the chord line (a tiny ridge towards the chord keeps
//! short segments determined); a rotation's end value is then normalised and quantised, and the
//! two tangents fitted again with it fixed. With `quantize`, tangents are clamped to `[-1, 1]`
//! (what a normalised integer holds) and rounded as the file rounds them, inside the check.
//!
//! **The check** ([`cubic_pass`]): the cubic channel is played at every grid frame into the
//! candidate pose and its joint's subtree measured by [`subtree_ratio`] (per segment); if a
//! segment is over, the budget there is tightened by the ratio (and [`TIGHTEN`]) and the
//! channel fitted again, up to [`CUBIC_TRIES`] times; accepted channels update the candidate
//! pose and world matrices, so later channels are checked against them.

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
/// sign-aligned), stored as `quant` stores it; and whether it is then within `budget` at every
/// frame it spans.
#[allow(clippy::too_many_arguments)]
fn fit_segment(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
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
    let scale = |p: [f64; 4], s: f64| -> [f64; 4] { p.map(|v| v * s) };
    let tangents = |v1: [f64; 4], bb: [f64; 4], aa: [f64; 4]| Seg {
        v1,
        out0: store_tangent(path, scale(bb, 1.0 / dt), quant),
        in1: store_tangent(path, scale(aa, 1.0 / dt), quant),
    };
    let check = |s: &Seg| {
        let (bb, aa) = (scale(s.out0, dt), scale(s.in1, dt));
        (a + 1..=c).all(|f| {
            let u = (times[f] - times[a]) / dt;
            local_error(path, lev, f, hermite(path, v0, bb, s.v1, aa, u), x[f]) <= budget[f]
        })
    };
    let chord_seg = |v1: [f64; 4]| {
        let ch = sub(v1, v0);
        tangents(v1, ch, ch)
    };
    if c == a + 1 {
        // a line to the sample (what the linear greedy accepts as its shortest step)
        let v1 = if path == 0 { quant.apply(x[c]) } else { x[c] };
        return (chord_seg(v1), true);
    }
    let total: f64 = w[a + 1..=c].iter().sum();
    let (wf, lambda) = if total > 0.0 && total.is_finite() {
        (1.0, RIDGE * total)
    } else {
        (0.0, RIDGE * (c - a) as f64)
    };
    let weight = |f: usize| if wf > 0.0 { w[f] } else { 1.0 };
    let chord = sub(x[c], v0);
    // unknowns: v1 − x_c, Δ b_0 − chord, Δ a_1 − chord; the base curve is the chord line
    let rows: Vec<([f64; 3], f64, [f64; 4])> = (a + 1..=c)
        .map(|f| {
            let u = (times[f] - times[a]) / dt;
            let h = basis(u);
            let y = std::array::from_fn(|k| x[f][k] - (v0[k] + u * chord[k]));
            ([h[2], h[1], h[3]], weight(f), y)
        })
        .collect();
    let Some(d) = lsq::<3>(&rows, lambda) else {
        return (chord_seg(value(x[c])), false);
    };
    let add = |p: [f64; 4], q: [f64; 4]| -> [f64; 4] { std::array::from_fn(|k| p[k] + q[k]) };
    let mut v1 = value(add(x[c], d[0]));
    let (mut bb, mut aa) = (add(chord, d[1]), add(chord, d[2]));
    if path == 0 {
        // the tangents again, with the stored (unit, quantised) end value fixed
        let ch = sub(v1, v0);
        let rows: Vec<([f64; 2], f64, [f64; 4])> = (a + 1..=c)
            .map(|f| {
                let u = (times[f] - times[a]) / dt;
                let h = basis(u);
                let y = std::array::from_fn(|k| {
                    x[f][k] - (h[0] * v0[k] + h[2] * v1[k] + (h[1] + h[3]) * ch[k])
                });
                ([h[1], h[3]], weight(f), y)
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

/// The angle-like budget that weights the fits: with levers, the angle that moves the
/// longest lever by its budget (as [`solve`] weights its fits).
fn iso_budget(lev: &Levers, budget: &[f64]) -> Vec<f64> {
    match lev {
        Some(l) => l
            .iter()
            .zip(budget)
            .map(|(o, b)| {
                let r = o
                    .iter()
                    .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
                    .fold(0.0, f64::max);
                if r > 0.0 {
                    b / r
                } else {
                    f64::INFINITY
                }
            })
            .collect(),
        None => budget.to_vec(),
    }
}

/// A cubic channel: key frames, values, and tangents.
pub(super) struct Cubic {
    pub(super) keys: Vec<usize>,
    pub(super) values: Vec<[f64; 4]>,
    pub(super) tangents: Tangents,
}

/// Greedy cubic keys of one channel within `budget` (see the module docs).
pub(super) fn greedy_cubic(
    path: usize,
    lev: &Levers,
    times: &[f64],
    samples: &[[f64; 4]],
    budget: &[f64],
    quant: Quantize,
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
    let w: Vec<f64> = iso_budget(lev, budget)
        .iter()
        .map(|&b| 1.0 / b.max(1e-12).powi(2))
        .collect();
    let first = if path == 0 { quant.apply(x[0]) } else { x[0] };
    let mut out = Cubic {
        keys: vec![0],
        values: vec![first],
        tangents: (vec![[0.0; 4]], Vec::new()),
    };
    let mut a = 0;
    let mut guess = 2;
    while a + 1 < n {
        let v0 = *out.values.last().unwrap_or(&first);
        let fit = |c: usize| fit_segment(path, lev, times, &x, &w, budget, a, v0, c, quant);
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

/// The candidate pose the pass updates, with its world matrices.
pub(super) struct Candidate<'a> {
    pub(super) rotations: &'a mut [Quat],
    pub(super) translations: &'a mut [[f64; 3]],
    pub(super) scales: &'a mut [[f64; 3]],
    pub(super) world: &'a mut [[f64; 16]],
}

impl Candidate<'_> {
    fn set(&mut self, nj: usize, j: usize, path: usize, v: &[[f64; 4]]) {
        for (f, g) in v.iter().enumerate() {
            let i = f * nj + j;
            match path {
                0 => self.rotations[i] = *g,
                1 => self.translations[i] = v3(*g),
                _ => self.scales[i] = v3(*g),
            }
        }
    }

    fn get(&self, nj: usize, j: usize, path: usize, frames: usize) -> Vec<[f64; 4]> {
        (0..frames)
            .map(|f| {
                let i = f * nj + j;
                match path {
                    0 => self.rotations[i],
                    1 => {
                        let t = self.translations[i];
                        [t[0], t[1], t[2], 0.0]
                    }
                    _ => {
                        let s = self.scales[i];
                        [s[0], s[1], s[2], 0.0]
                    }
                }
            })
            .collect()
    }

    fn pose(&self) -> PoseRef<'_> {
        PoseRef {
            rotations: self.rotations,
            translations: self.translations,
            scales: self.scales,
        }
    }
}

/// The cubic pass (see the module docs): channels of `work` that go cubic get their keys and
/// values replaced; returns their tangents (`None`: the channel stays linear). `cand` must be
/// the pose the channels play (and `cand.world` its world matrices); both are updated.
pub(super) fn cubic_pass(
    skeleton: &Skeleton,
    times: &[f64],
    work: &mut [Work],
    cand: &mut Candidate<'_>,
    wm: &[[f64; 16]],
    settings: &Settings,
    subs: &[Vec<usize>],
) -> Vec<Option<Tangents>> {
    let nj = skeleton.len();
    let frames = times.len();
    let quant = settings.quantize;
    let budget =
        |w: &Work| -> Vec<f64> { w.base.iter().zip(&w.mult).map(|(b, m)| b * m).collect() };
    let eligible = |w: &Work| !w.exact && w.keys.len() > 2 && frames > 2;
    // first fits, in parallel, under each channel's final budgets
    let first: Vec<Option<Cubic>> = work
        .par_iter()
        .map(|w| {
            eligible(w)
                .then(|| greedy_cubic(w.path, &w.levers, times, &w.samples, &budget(w), quant))
        })
        .collect();
    let mut out: Vec<Option<Tangents>> = (0..work.len()).map(|_| None).collect();
    let mut scratch = Vec::new();
    for (wi, fit) in first.into_iter().enumerate() {
        let Some(mut fit) = fit else { continue };
        let w = &work[wi];
        let (j, path) = (w.joint, w.path);
        let mut b = budget(w);
        let old = cand.get(nj, j, path, frames);
        let mut target = w.samples.clone();
        let mut drawn = vec![false; frames];
        for attempt in 0..CUBIC_TRIES {
            if fit.keys.len() >= w.keys.len() {
                break;
            }
            let played = play_cubic(path, times, &fit);
            cand.set(nj, j, path, &played);
            let ratios: Vec<f64> = fit
                .keys
                .windows(2)
                .map(|k| {
                    subtree_ratio(
                        skeleton,
                        &subs[j],
                        (k[0], k[1] + 1),
                        cand.pose(),
                        cand.world,
                        wm,
                        settings,
                        &mut scratch,
                    )
                })
                .collect();
            if ratios.iter().all(|&r| r <= LOCAL_MARGIN) {
                // accepted: the subtree's world matrices follow
                subtree_ratio(
                    skeleton,
                    &subs[j],
                    (0, frames),
                    cand.pose(),
                    cand.world,
                    wm,
                    settings,
                    &mut scratch,
                );
                let ns = subs[j].len();
                for f in 0..frames {
                    for (i, &p) in subs[j].iter().enumerate() {
                        cand.world[f * nj + p] = scratch[f * ns + i];
                    }
                }
                let w = &mut work[wi];
                w.keys = fit.keys;
                w.values = fit.values;
                out[wi] = Some(fit.tangents);
                break;
            }
            // where the subtree is over (often where this channel's linear error offset its
            // children's), the curve is drawn to the linear candidate's value there, which the
            // FK rounds accepted, with a share of the budget that halves at each failure
            let mut seen = vec![false; frames];
            for (k, r) in fit.keys.windows(2).zip(&ratios) {
                if *r <= LOCAL_MARGIN {
                    continue;
                }
                for f in k[0]..=k[1] {
                    if std::mem::replace(&mut seen[f], true) {
                        continue;
                    }
                    let rf = subtree_ratio(
                        skeleton,
                        &subs[j],
                        (f, f + 1),
                        cand.pose(),
                        cand.world,
                        wm,
                        settings,
                        &mut scratch,
                    );
                    if rf > LOCAL_MARGIN {
                        if drawn[f] {
                            b[f] *= 0.5;
                        } else {
                            drawn[f] = true;
                            target[f] = old[f];
                            b[f] *= DRAWN;
                        }
                    }
                }
            }
            cand.set(nj, j, path, &old);
            if attempt + 1 == CUBIC_TRIES {
                break;
            }
            fit = greedy_cubic(path, &w.levers, times, &target, &b, quant);
        }
    }
    out
}

#[cfg(test)]
mod tests {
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
            let c = greedy_cubic(0, &None, &times, &q, &b, quant);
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
        let c = greedy_cubic(0, &None, &times, &q, &[0.0; 40], Quantize::None);
        let got = play_cubic(0, &times, &c);
        assert!(got
            .iter()
            .zip(&q)
            .all(|(g, x)| quat::angle_between(*g, *x) == 0.0));
    }
}
