//! Key removal after the FK rounds: the greedy selection leaves slack (most frames are well
//! under their tolerance), so interior keys are tried one by one and dropped where the FK of
//! the channel's subtree over the merged segment stays within every tolerance.
//!
//! For each reduced channel (roots first, then joint order; rotation, translation, scale) and
//! each interior key, from the left: the key is removed and the channel played between its two
//! neighbours; if [`subtree_ratio`] over the frames between them is at most [`LOCAL_MARGIN`],
//! the removal is kept. Otherwise the two neighbours' values are refitted to the samples of the
//! frames they span (weighted least squares, the outer keys fixed; a Gauss–Newton step in the
//! tangent space for rotations, then quantised as the file stores them) and the wider range is
//! checked the same way. An accepted change updates the candidate pose and its world matrices
//! (`cm`) over the subtree and frames it touched, so later checks build on it. Passes repeat
//! while keys go (at most [`PRUNE_PASSES`]). Sequential, so the result does not depend on the
//! thread count.

use super::*;

fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}
static COMPOSES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
/// Most passes over all channels.
pub const PRUNE_PASSES: usize = 4;

/// The candidate pose being pruned and its world matrices.
pub(super) struct Candidate<'a> {
    pub(super) r: &'a mut [Quat],
    pub(super) t: &'a mut [[f64; 3]],
    pub(super) s: &'a mut [[f64; 3]],
    pub(super) cm: &'a mut [[f64; 16]],
}

impl Candidate<'_> {
    fn get(&self, path: usize, i: usize) -> [f64; 4] {
        match path {
            0 => self.r[i],
            1 => {
                let t = self.t[i];
                [t[0], t[1], t[2], 0.0]
            }
            _ => {
                let s = self.s[i];
                [s[0], s[1], s[2], 0.0]
            }
        }
    }

    fn set(&mut self, path: usize, i: usize, v: [f64; 4]) {
        match path {
            0 => self.r[i] = v,
            1 => self.t[i] = v3(v),
            _ => self.s[i] = v3(v),
        }
    }
}

/// Per-frame weights of a channel's fits: the squared longest lever arm of a rotation with
/// levers (its error moves that vertex by `|E − I|` times the arm, in tolerances), else the
/// inverse squared base budget.
fn weights(w: &Work) -> Vec<f64> {
    match &w.levers {
        Some(l) => l
            .iter()
            .map(|o| {
                o.iter()
                    .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                    .fold(0.0, f64::max)
                    .max(1e-300)
            })
            .collect(),
        None => w.base.iter().map(|&b| 1.0 / b.max(1e-12).powi(2)).collect(),
    }
}

/// The residual of the channel's value `g` against the sample `x`: a tangent vector
/// (`log(g⁻¹ x)`, body frame) for a rotation, the difference for a vector.
fn residual(path: usize, g: [f64; 4], x: [f64; 4]) -> [f64; 3] {
    if path == 0 {
        let mut d = quat::mul(quat::conj(g), x);
        if d[3] < 0.0 {
            d = quat::neg(d);
        }
        let l = quat::log(d);
        [l[0], l[1], l[2]]
    } else {
        [x[0] - g[0], x[1] - g[1], x[2] - g[2]]
    }
}

fn nudge(path: usize, v: [f64; 4], d: [f64; 3], quant: Quantize) -> [f64; 4] {
    if path == 0 {
        quant.apply(quat::normalize(quat::mul(v, quat::exp([d[0], d[1], d[2], 0.0]))))
    } else {
        [v[0] + d[0], v[1] + d[1], v[2] + d[2], 0.0]
    }
}

/// The value at frame `f` of keys `k` / values `v` (`k[0] ≤ f ≤ k[last]`), and the hat
/// weights of the segment's two keys: (segment index, weight of its start, weight of its end).
fn at(path: usize, times: &[f64], k: &[usize], v: &[[f64; 4]], f: usize) -> ([f64; 4], usize, f64) {
    let s = k.partition_point(|&x| x <= f).clamp(1, k.len() - 1) - 1;
    let (a, c) = (k[s], k[s + 1]);
    let u = ((times[f] - times[a]) / (times[c] - times[a])).clamp(0.0, 1.0);
    (interp_at(path, v[s], v[s + 1], u), s, u)
}

/// Refit the values `v[1]` and `v[2]` of the window `k` (4 keys; `k[0]`, `k[3]` fixed, or 3
/// keys with a free end: `free_first` / the last) to the samples `x` over `k[0]..=k[last]`.
fn refit_pair(
    path: usize,
    times: &[f64],
    x: &[[f64; 4]],
    wt: &[f64],
    k: &[usize],
    v: &mut [[f64; 4]],
    free: (usize, usize),
    quant: Quantize,
) {
    let gn: usize = std::env::var("SLERP_PRUNE_GN").ok().and_then(|v| v.parse().ok()).unwrap_or(2);
    for _ in 0..gn {
        // normal equations of the deltas of v[free.0], v[free.1]
        let (mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0);
        let (mut b1, mut b2) = ([0.0; 3], [0.0; 3]);
        for f in k[0]..=k[k.len() - 1] {
            let (g, s, u) = at(path, times, k, v, f);
            let r = residual(path, g, x[f]);
            let phi = |i: usize| -> f64 {
                if i == s {
                    1.0 - u
                } else if i == s + 1 {
                    u
                } else {
                    0.0
                }
            };
            let (p, q) = (phi(free.0), phi(free.1));
            let w = wt[f];
            a11 += w * p * p;
            a12 += w * p * q;
            a22 += w * q * q;
            for m in 0..3 {
                b1[m] += w * p * r[m];
                b2[m] += w * q * r[m];
            }
        }
        let det = a11 * a22 - a12 * a12;
        if !(det.abs() > 1e-300 * (a11 * a22).max(1e-300) && det.is_finite()) {
            return;
        }
        let d1: [f64; 3] = std::array::from_fn(|m| (a22 * b1[m] - a12 * b2[m]) / det);
        let d2: [f64; 3] = std::array::from_fn(|m| (a11 * b2[m] - a12 * b1[m]) / det);
        v[free.0] = nudge(path, v[free.0], d1, quant);
        v[free.1] = nudge(path, v[free.1], d2, quant);
    }
}

/// Per member of a subtree (`sub`, parents first), its parent's place in `sub` (`None`: the
/// subtree's root, whose parent's matrices come from `cm`).
fn local_parents(skeleton: &Skeleton, sub: &[usize]) -> Vec<Option<usize>> {
    let parents = skeleton.parents();
    sub.iter()
        .enumerate()
        .map(|(i, &p)| {
            if i == 0 {
                return None;
            }
            let q = parents[p]?;
            sub[..i].iter().position(|&x| x == q)
        })
        .collect()
}

/// Whether every joint of `sub` stays within [`LOCAL_MARGIN`] of its tolerance at the frames
/// `f0..f1`: [`subtree_ratio`]'s arithmetic (the same [`compose`] and vertices), frames
/// taken from `first` outwards (where a removal changes most), stopping at the first joint
/// over. On `true`, `scratch` holds the subtree's new world matrices as `subtree_ratio`
/// leaves them.
#[allow(clippy::too_many_arguments)]
fn subtree_within(
    skeleton: &Skeleton,
    sub: &[usize],
    local: &[Option<usize>],
    (f0, f1): (usize, usize),
    first: usize,
    cand: PoseRef<'_>,
    cm: &[[f64; 16]],
    wm: &[[f64; 16]],
    settings: &Settings,
    scratch: &mut Vec<[f64; 16]>,
) -> f64 {
    let nj = skeleton.len();
    let parents = skeleton.parents();
    let ns = sub.len();
    scratch.clear();
    scratch.resize((f1 - f0) * ns, [0.0; 16]);
    let first = first.clamp(f0, f1 - 1);
    let (below, above) = (first - f0, f1 - 1 - first);
    for d in 0..=below.max(above) {
        for f in [first + d, first.wrapping_sub(d)] {
            if f < f0 || f >= f1 || (d == 0 && f != first) {
                continue;
            }
            if d > 0 && f == first + d && f == first.wrapping_sub(d) {
                continue;
            }
            let row = (f - f0) * ns;
            for (i, &p) in sub.iter().enumerate() {
                let at = f * nj + p;
                let parent = match (parents[p], local[i]) {
                    (None, _) => None,
                    (Some(_), Some(k)) => Some(scratch[row + k]),
                    (Some(q), None) => Some(cm[f * nj + q]),
                };
                let m = compose(
                    parent.as_ref(),
                    cand.rotations[at],
                    cand.translations[at],
                    cand.scales[at],
                );
                scratch[row + i] = m;
                COMPOSES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let t = settings.tolerances[p] * LOCAL_MARGIN;
                let t2 = t * t;
                for k in 0..4 {
                    let (a, b) = (vertex(&wm[at], settings.shell, k), vertex(&m, settings.shell, k));
                    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
                    let e2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if e2 > t2 {
                        return if t > 0.0 { e2.sqrt() / t } else { f64::INFINITY };
                    }
                }
            }
        }
    }
    0.0
}

/// Remove keys of the reduced channels while the candidate stays within every tolerance (see
/// the module docs). `cm` must hold the world matrices of the candidate; on return the
/// candidate and `cm` are those of the pruned keys. Returns the keys removed.
#[allow(clippy::too_many_arguments)]
pub(super) fn prune(
    skeleton: &Skeleton,
    times: &[f64],
    wm: &[[f64; 16]],
    subs: &[Vec<usize>],
    settings: &Settings,
    work: &mut [Work],
    cand: Candidate<'_>,
) -> usize {
    let nj = skeleton.len();
    let quant = settings.quantize;
    let mut cand = cand;
    let mut order: Vec<usize> = (0..work.len()).collect();
    let mode = std::env::var("SLERP_PRUNE_ORDER").unwrap_or_default();
    if mode == "leaves" {
        order.reverse();
    }
    let refit_on = std::env::var("SLERP_PRUNE_REFIT").map_or(true, |v| v != "0");
    let weights: Vec<Vec<f64>> = work.iter().map(weights).collect();
    let locals: Vec<Vec<Option<usize>>> = work
        .iter()
        .map(|w| local_parents(skeleton, &subs[w.joint]))
        .collect();
    let mut acc = [0usize; 2];
    let mut tm = [0u64; 2];
    let skip1: f64 = std::env::var("SLERP_PRUNE_SKIP1").ok().and_then(|v| v.parse().ok()).unwrap_or(f64::INFINITY);
    // per channel, the joints whose candidate a removal's check reads: its chain (the
    // parent's matrices) and its subtree
    let deps: Vec<Vec<usize>> = work
        .iter()
        .map(|w| {
            if std::env::var("SLERP_PRUNE_OWN").is_ok() {
                return vec![w.joint];
            }
            let mut d = chain(skeleton, w.joint);
            d.extend(subs[w.joint].iter().skip(1));
            d
        })
        .collect();
    // when each joint-sample of the candidate last changed (a clock of acceptances), and per
    // channel key when its removal was last refused (0: never tried): a refused key whose
    // window saw no change since is not tried again
    let mut stamp = vec![0u32; times.len() * nj];
    let mut clock: u32 = 1;
    let mut refused: Vec<Vec<u32>> = work.iter().map(|w| vec![0; w.keys.len()]).collect();
    let mut scratch = Vec::new();
    let mut saved: Vec<[f64; 4]> = Vec::new();
    let mut removed = 0;
    let dbg = std::env::var("SLERP_PRUNE_DEBUG").is_ok();
    let mut tries = [0usize; 2];
    let mut cost = [0usize; 2];
    for _ in 0..PRUNE_PASSES {
        let t0 = cpu_ns();
        let mut gone = 0;
        for &wi in &order {
            let w = &mut work[wi];
            let (j, path) = (w.joint, w.path);
            let sub = &subs[j];
            let mut s = 1;
            let rej = &mut refused[wi];
            while s + 1 < w.keys.len() {
                if rej[s] > 0 {
                    let a = w.keys[s.saturating_sub(2)];
                    let c = w.keys[(s + 2).min(w.keys.len() - 1)];
                    let seen = (a..=c).all(|f| deps[wi].iter().all(|&p| stamp[f * nj + p] <= rej[s]));
                    if seen {
                        s += 1;
                        continue;
                    }
                }
                // first the plain removal, then with the neighbours refitted
                let mut accepted = false;
                for attempt in 0..(1 + refit_on as usize) {
                    let lo_k = if attempt == 0 { s - 1 } else { s.saturating_sub(2) };
                    let hi_k = if attempt == 0 {
                        s + 1
                    } else {
                        (s + 2).min(w.keys.len() - 1)
                    };
                    let mut k: Vec<usize> = w.keys[lo_k..=hi_k].to_vec();
                    let mut v: Vec<[f64; 4]> = w.values[lo_k..=hi_k].to_vec();
                    k.remove(s - lo_k);
                    v.remove(s - lo_k);
                    if attempt == 1 {
                        let (i1, i2) = (s - 1 - lo_k, s - lo_k);
                        let c0 = cpu_ns();
                        refit_pair(path, times, &w.samples, &weights[wi], &k, &mut v, (i1, i2), quant);
                        tm[0] += cpu_ns() - c0;
                    }
                    let (ka, kb) = (s - 1 - lo_k, s - lo_k);
                    if path == 0 && quat::dot(v[ka], v[kb]) < 0.0 {
                        continue;
                    }
                    // frames whose value changes: between the outer keys (the outer keys
                    // themselves only where they were refitted)
                    let f0 = if attempt == 1 && lo_k == s - 1 { k[0] } else { k[0] + 1 };
                    let last = k[k.len() - 1];
                    let f1 = if attempt == 1 && hi_k == s + 1 { last + 1 } else { last };
                    if f1 <= f0 {
                        continue;
                    }
                    saved.clear();
                    for f in f0..f1 {
                        let i = f * nj + j;
                        saved.push(cand.get(path, i));
                        let (g, _, _) = at(path, times, &k, &v, f);
                        cand.set(path, i, g);
                    }
                    tries[attempt] += 1;
                    cost[attempt] += (f1 - f0) * sub.len();
                    let c0 = cpu_ns();
                    let ok = {
                        let pose = PoseRef {
                            rotations: cand.r,
                            translations: cand.t,
                            scales: cand.s,
                        };
                        subtree_within(
                            skeleton,
                            sub,
                            &locals[wi],
                            (f0, f1),
                            w.keys[s],
                            pose,
                            cand.cm,
                            wm,
                            settings,
                            &mut scratch,
                        )
                    };
                    tm[1] += cpu_ns() - c0;
                    if ok > 0.0 && attempt == 0 && ok > skip1 {
                        tm[1] += 0;
                        for (f, old) in (f0..f1).zip(&saved) {
                            cand.set(path, f * nj + j, *old);
                        }
                        break;
                    }
                    if ok == 0.0 {
                        acc[attempt] += 1;
                        let ns = sub.len();
                        for f in f0..f1 {
                            for (m, &p) in sub.iter().enumerate() {
                                cand.cm[f * nj + p] = scratch[(f - f0) * ns + m];
                            }
                        }
                        clock += 1;
                        for f in f0..f1 {
                            stamp[f * nj + j] = clock;
                        }
                        let n_new = k.len();
                        w.keys.splice(lo_k..=hi_k, k);
                        w.values.splice(lo_k..=hi_k, v);
                        rej.splice(lo_k..=hi_k, std::iter::repeat_n(0, n_new));
                        accepted = true;
                        break;
                    }
                    for (f, old) in (f0..f1).zip(&saved) {
                        cand.set(path, f * nj + j, *old);
                    }
                }
                if accepted {
                    gone += 1;
                } else {
                    rej[s] = clock;
                    s += 1;
                }
            }
        }
        removed += gone;
        if dbg {
            eprintln!("prune pass: {gone} gone, {:?} tries {tries:?} cost {cost:?} acc {acc:?} tm {tm:?} composes {}", (cpu_ns() - t0) as f64 * 1e-6, COMPOSES.swap(0, std::sync::atomic::Ordering::Relaxed));
        }
        if gone == 0 {
            break;
        }
    }
    removed
}
