//! Key removal after the FK rounds: the greedy selection leaves slack (most frames are well
//! under their tolerance), so interior keys are tried one by one and dropped where the FK of
//! the channel's subtree over the merged segment stays within every tolerance.
//!
//! For each reduced channel (roots first, then joint order; rotation, translation, scale) and
//! each interior key, from the left: the key is removed and the channel played between its two
//! neighbours; if the subtree's error ratio over the frames between them (the arithmetic of
//! [`pose_subtree`], stopping at the first vertex over) is at most [`LOCAL_MARGIN`], the
//! removal is kept. Otherwise the two neighbours' values are refitted to the samples of the
//! frames they span (weighted least squares, the outer keys fixed; a Gauss–Newton step in the
//! tangent space for rotations, then quantised as the file stores them) and the wider range is
//! checked the same way (unless the plain removal was over by more than [`REFIT_WITHIN`]
//! times). An accepted change updates the candidate pose and its world matrices
//! (`cm`) over the subtree and frames it touched, so later checks build on it. Passes repeat
//! while keys go (at most [`PRUNE_PASSES`]). Channels are taken in joint order (roots first: on CMU 01_01
//! that keeps slightly fewer keys than leaves first, and the refit about 18% fewer than
//! plain removal alone). Without [`Settings::refit`] only plain removals are tried, so every
//! key keeps a sample.
//!
//! **Parallel, with the sequential result.** A channel's tries read and write only its
//! joint's samples and its subtree's world matrices, and read its parent's: so once a
//! joint's channels are done, its children's subtrees are pruned at once ([`prune_tree`],
//! rayon), each in the same order as before. Channels whose order matters (an ancestor and a
//! descendant) keep it, so the keys do not depend on the thread count (the test compares one
//! thread with two). On CMU 01_01 the subtrees of the legs, arms and neck run beside each
//! other. A long channel (at least 2 × [`BLOCK`] keys: the hips, the spine) is also cut
//! into blocks of keys pruned at once, its tries reading and writing only frames inside their
//! block; the keys next to the cuts are tried after, in order ([`prune_channel`]).

use super::shell::Twins;
use super::*;

/// Passes over all channels (the second finds about a tenth of the first's keys, a third
/// hardly any).
pub const PRUNE_PASSES: usize = 2;
/// A plain removal found this far over (the ratio at the first vertex over) is not tried
/// again with its neighbours refitted: a local refit hardly ever makes up for so much.
const REFIT_WITHIN: f64 = 2.0;

/// Per-frame weights of a channel's fits: the squared longest lever arm of a rotation with
/// levers (its error moves that vertex by `|E − I|` times the arm, in tolerances), else the
/// inverse squared base budget.
fn weights(w: &Work) -> Vec<f64> {
    match &w.levers {
        Some(l) => l.longest_squared().map(|r2| r2.max(1e-300)).collect(),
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
        quant.apply(quat::normalize(quat::mul(
            v,
            quat::exp([d[0], d[1], d[2], 0.0]),
        )))
    } else {
        [v[0] + d[0], v[1] + d[1], v[2] + d[2], 0.0]
    }
}

/// The keys `k` / values `v` played at the frames `f0..f1` (within `k[0]..=k[last]`), one
/// segment's interpolant ([`Seg`]) at a time: `visit(f, value, s, u)` with `s` the segment
/// (the last key's frame belongs to the last segment, at `u` = 1) and `u` the hat weight of
/// its end.
fn sweep(
    path: usize,
    times: &[f64],
    k: &[usize],
    v: &[[f64; 4]],
    (f0, f1): (usize, usize),
    mut visit: impl FnMut(usize, [f64; 4], usize, f64),
) {
    let mut s = k.partition_point(|&x| x <= f0).clamp(1, k.len() - 1) - 1;
    let mut seg = Seg::new(path, v[s], v[s + 1]);
    for f in f0..f1 {
        while s + 2 < k.len() && f >= k[s + 1] {
            s += 1;
            seg = Seg::new(path, v[s], v[s + 1]);
        }
        let (a, c) = (k[s], k[s + 1]);
        let u = ((times[f] - times[a]) / (times[c] - times[a])).clamp(0.0, 1.0);
        visit(f, seg.at(u), s, u);
    }
}

/// The frames `f0..f1` from `first` outwards: by distance to `first`, the earlier of two
/// frames at the same distance first.
fn outwards(f0: usize, f1: usize, first: usize) -> impl Iterator<Item = usize> {
    // the next frame down (at most `first`) and up (after it)
    let mut down = first.min(f1.saturating_sub(1)) as isize;
    let mut up = (first + 1).max(f0);
    std::iter::from_fn(move || {
        let d_ok = down >= f0 as isize && f1 > f0;
        let u_ok = up < f1;
        let take_down = match (d_ok, u_ok) {
            (false, false) => return None,
            (true, false) => true,
            (false, true) => false,
            (true, true) => first - down as usize <= up - first,
        };
        if take_down {
            down -= 1;
            Some((down + 1) as usize)
        } else {
            up += 1;
            Some(up - 1)
        }
    })
}

/// Refit the values `v[free.0]` and `v[free.1]` (two neighbouring keys of the window `k` /
/// `v`; the window's other keys stay fixed) to the samples `x` over `k[0]..=k[last]`: one
/// Gauss–Newton step of weighted least squares (weights `wt` per frame) on the hat-function
/// model, in the tangent space for a rotation (then stored as `quant` stores it).
#[allow(clippy::too_many_arguments)]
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
    // the normal equations of the deltas of v[free.0], v[free.1]
    let (mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0);
    let (mut b1, mut b2) = ([0.0; 3], [0.0; 3]);
    sweep(
        path,
        times,
        k,
        v,
        (k[0], k[k.len() - 1] + 1),
        |f, g, s, u| {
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
        },
    );
    let det = a11 * a22 - a12 * a12;
    if !(det > 1e-12 * a11 * a22 && det.is_finite()) {
        return;
    }
    let d1: [f64; 3] = std::array::from_fn(|m| (a22 * b1[m] - a12 * b2[m]) / det);
    let d2: [f64; 3] = std::array::from_fn(|m| (a11 * b2[m] - a12 * b1[m]) / det);
    v[free.0] = nudge(path, v[free.0], d1, quant);
    v[free.1] = nudge(path, v[free.1], d2, quant);
}

/// 0 when every joint of `sub` stays within [`LOCAL_MARGIN`] of its tolerance at the frames
/// `f0..f1` and at the frames `extra` (twins, see `shell.rs`), else the error/tolerance ratio
/// of the first vertex found over: [`pose_subtree`]'s arithmetic (the same [`compose`] and
/// vertices; the test checks they agree), the frames taken from `first` outwards (where a
/// removal changes most), then `extra`, stopping at the first vertex over. On 0, `scratch`
/// holds the subtree's new world matrices as `subtree_ratio` leaves them (its first
/// `(f1 − f0)·sub.len()` entries), then those of `extra`'s frames.
#[allow(clippy::too_many_arguments)]
fn subtree_within(
    skeleton: &Skeleton,
    sub: &[usize],
    local: &[Option<usize>],
    (f0, f1): (usize, usize),
    first: usize,
    extra: &[usize],
    cand: &impl Posed,
    wm: &[[f64; 16]],
    settings: &Settings,
    scratch: &mut Vec<[f64; 16]>,
) -> f64 {
    let nj = skeleton.len();
    let ns = sub.len();
    // every entry read is written first (parents before children, frame by frame): grow it
    // without clearing (zeroing it at every try cost a third of the pass)
    let need = (f1 - f0 + extra.len()) * ns;
    if scratch.len() < need {
        scratch.resize(need, [0.0; 16]);
    }
    let rows = outwards(f0, f1, first)
        .map(|f| (f, f - f0))
        .chain(extra.iter().enumerate().map(|(i, &f)| (f, f1 - f0 + i)));
    for (f, r) in rows {
        let row = &mut scratch[r * ns..(r + 1) * ns];
        let mut over = 0.0;
        let within = pose_subtree(skeleton, sub, local, f, cand, row, |i, m| {
            let p = sub[i];
            let r = ratio(&wm[f * nj + p], m, settings.shell, settings.tolerances[p]);
            if r > LOCAL_MARGIN {
                over = r / LOCAL_MARGIN;
            }
            over == 0.0
        });
        if !within {
            return over;
        }
    }
    0.0
}

/// The candidate pose and its world matrices, shared by the tasks that prune disjoint
/// subtrees at once ([`prune_tree`]): raw pointers into a [`Candidate`]'s slices, borrowed
/// mutably for `'a` (so nothing else touches them meanwhile). Every access is bounds-checked;
/// what makes them free of data races is the order of the tasks ([`Shared::view`]).
struct Shared<'a> {
    r: *mut Quat,
    t: *mut [f64; 3],
    s: *mut [f64; 3],
    w: *mut [f64; 16],
    n: usize,
    _borrow: std::marker::PhantomData<&'a mut [f64]>,
}

// SAFETY: the pointers are only dereferenced through a `View`, whose contract keeps the
// tasks on disjoint joint-samples (see `Shared::view`).
unsafe impl Send for Shared<'_> {}
unsafe impl Sync for Shared<'_> {}

impl<'a> Shared<'a> {
    fn new(c: &'a mut Candidate<'_>) -> Shared<'a> {
        let n = c.rotations.len();
        assert!(c.translations.len() == n && c.scales.len() == n && c.world.len() == n);
        Shared {
            r: c.rotations.as_mut_ptr(),
            t: c.translations.as_mut_ptr(),
            s: c.scales.as_mut_ptr(),
            w: c.world.as_mut_ptr(),
            n,
            _borrow: std::marker::PhantomData,
        }
    }

    /// Access for the task that prunes joint `j`'s channels.
    ///
    /// # Safety
    /// While the view is used, no other thread may write `j`'s samples or the world matrices
    /// of `j`'s subtree or of `j`'s parent, nor read what the task writes: `j`'s samples and
    /// its subtree's world matrices. [`prune_tree`] keeps this: a joint's task starts once its
    /// ancestors' channels are done, and the tasks that run at once are in disjoint subtrees
    /// (a [`Skeleton`]'s parents come before their children, so its children lists make a
    /// tree). The blocks of one channel ([`prune_channel`]) also run at once: each reads and
    /// writes only the frames strictly between its end keys, which no other block's do.
    unsafe fn view(&self) -> View<'_, 'a> {
        View(self)
    }
}

/// [`Shared`] as one task sees it (see [`Shared::view`]).
#[derive(Clone, Copy)]
struct View<'s, 'a>(&'s Shared<'a>);

impl View<'_, '_> {
    fn value_at(self, path: usize, i: usize) -> [f64; 4] {
        assert!(i < self.0.n);
        // SAFETY: in bounds; no other thread writes it (the view's contract)
        unsafe {
            match path {
                0 => self.0.r.add(i).read(),
                1 => {
                    let t = self.0.t.add(i).read();
                    [t[0], t[1], t[2], 0.0]
                }
                _ => {
                    let s = self.0.s.add(i).read();
                    [s[0], s[1], s[2], 0.0]
                }
            }
        }
    }

    fn set_at(self, path: usize, i: usize, v: [f64; 4]) {
        assert!(i < self.0.n);
        // SAFETY: in bounds; this task alone reads or writes it (the view's contract)
        unsafe {
            match path {
                0 => self.0.r.add(i).write(v),
                1 => self.0.t.add(i).write(v3(v)),
                _ => self.0.s.add(i).write(v3(v)),
            }
        }
    }

    fn set_world(self, i: usize, m: [f64; 16]) {
        assert!(i < self.0.n);
        // SAFETY: in bounds; this task alone reads or writes it (the view's contract)
        unsafe { self.0.w.add(i).write(m) }
    }
}

impl Posed for View<'_, '_> {
    #[inline(always)]
    fn local(&self, i: usize) -> (Quat, [f64; 3], [f64; 3]) {
        assert!(i < self.0.n);
        // SAFETY: in bounds; no other thread writes it (the view's contract)
        unsafe {
            (
                self.0.r.add(i).read(),
                self.0.t.add(i).read(),
                self.0.s.add(i).read(),
            )
        }
    }

    #[inline(always)]
    fn world(&self, i: usize) -> [f64; 16] {
        assert!(i < self.0.n);
        // SAFETY: in bounds; no other thread writes it (the view's contract)
        unsafe { self.0.w.add(i).read() }
    }
}

/// One joint's channels with their fit weights ([`weights`]), behind a lock that only that
/// joint's task takes.
type JointChannels<'w> = std::sync::Mutex<Vec<(&'w mut Work, Vec<f64>)>>;

/// What every pruning task reads: the problem, each joint's children and channels.
struct Ctx<'a, 'w> {
    skeleton: &'a Skeleton,
    twins: &'a Twins,
    times: &'a [f64],
    wm: &'a [[f64; 16]],
    subs: &'a [Vec<usize>],
    settings: &'a Settings,
    children: Vec<Vec<usize>>,
    channels: Vec<JointChannels<'w>>,
}

/// Remove keys of the reduced channels while the candidate stays within every tolerance (see
/// the module docs). `cand.world` must hold the world matrices of the candidate; on return the
/// candidate and `cm` are those of the pruned keys. Returns the keys removed.
#[allow(clippy::too_many_arguments)]
pub(super) fn prune(
    skeleton: &Skeleton,
    times: &[f64],
    wm: &[[f64; 16]],
    subs: &[Vec<usize>],
    settings: &Settings,
    twins: &Twins,
    work: &mut [Work],
    cand: &mut Candidate<'_>,
) -> usize {
    let nj = skeleton.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); nj];
    let mut roots = Vec::new();
    for (j, p) in skeleton.parents().iter().enumerate() {
        match p {
            Some(p) => children[*p].push(j),
            None => roots.push(j),
        }
    }
    let mut channels: Vec<Vec<(&mut Work, Vec<f64>)>> = (0..nj).map(|_| Vec::new()).collect();
    for w in work.iter_mut() {
        let wt = weights(w);
        channels[w.joint].push((w, wt));
    }
    let ctx = Ctx {
        skeleton,
        twins,
        times,
        wm,
        subs,
        settings,
        children,
        channels: channels.into_iter().map(std::sync::Mutex::new).collect(),
    };
    let shared = Shared::new(cand);
    let mut removed = 0;
    for _ in 0..PRUNE_PASSES {
        let gone: usize = roots
            .par_iter()
            .map(|&r| prune_tree(&ctx, &shared, r))
            .sum();
        removed += gone;
        if gone == 0 {
            break;
        }
    }
    removed
}

/// One pass over joint `j`'s channels, then over its children's subtrees, at once (they are
/// disjoint: what one task writes, no other reads). Returns the keys removed.
fn prune_tree(ctx: &Ctx<'_, '_>, shared: &Shared<'_>, j: usize) -> usize {
    let mut gone = 0;
    {
        // SAFETY: `j`'s ancestors' channels are done (this task starts after them) and the
        // tasks running beside this one prune disjoint subtrees (siblings' and theirs), which
        // neither read nor write `j`'s samples, its subtree's or its parent's world matrices
        let view = unsafe { shared.view() };
        let mut mine = ctx.channels[j]
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        for (w, wt) in mine.iter_mut() {
            gone += prune_channel(ctx, view, w, wt);
        }
    }
    gone + ctx.children[j]
        .par_iter()
        .map(|&c| prune_tree(ctx, shared, c))
        .sum::<usize>()
}

/// A channel with at least twice this many keys is pruned in blocks of this many keys at once
/// (see [`prune_channel`]).
pub const BLOCK: usize = 64;

/// One pass over the interior keys of one channel (the module docs). Returns the keys removed.
///
/// A long channel is cut into blocks of [`BLOCK`] keys (by key count, so the cut does not
/// depend on the thread count): a try reads and writes only the frames between the keys two
/// places either side of the one it removes, so the tries whose keys all lie inside one block
/// touch frames no other block's tries do, and the blocks run at once (rayon). The keys next
/// to a block's ends are tried after, in order, on the merged keys.
fn prune_channel(ctx: &Ctx<'_, '_>, cand: View<'_, '_>, w: &mut Work, weights: &[f64]) -> usize {
    let settings = ctx.settings;
    let j = w.joint;
    let sub = &ctx.subs[j];
    if sub.iter().any(|&p| settings.tolerances[p] <= 0.0) {
        // a tolerance of 0 asks for the samples exactly: nothing to prune above it
        return 0;
    }
    let local = local_parents(ctx.skeleton, sub);
    let tr = Tries {
        ctx,
        cand,
        j,
        path: w.path,
        sub,
        local: &local,
        samples: &w.samples,
        weights,
    };
    let (mut keys, mut values) = (std::mem::take(&mut w.keys), std::mem::take(&mut w.values));
    let n = keys.len();
    let mut gone = 0;
    let mut todo: Option<Vec<bool>> = None;
    if n >= 2 * BLOCK {
        let mut ends: Vec<usize> = (0..n - 1).step_by(BLOCK).collect();
        ends.push(n - 1);
        let blocks: Vec<(Vec<usize>, Vec<[f64; 4]>)> = ends
            .windows(2)
            .map(|e| (keys[e[0]..=e[1]].to_vec(), values[e[0]..=e[1]].to_vec()))
            .collect();
        let done: Vec<(Vec<usize>, Vec<[f64; 4]>, usize)> = blocks
            .into_par_iter()
            .map(|(mut k, mut v)| {
                let g = tr.run(&mut k, &mut v, (2, 2), None);
                (k, v, g)
            })
            .collect();
        // the blocks merged (each end key once), and what is left to try: the keys next to
        // an end
        keys.clear();
        values.clear();
        let mut left = Vec::with_capacity(n);
        for (b, (k, v, g)) in done.into_iter().enumerate() {
            gone += g;
            let skip = usize::from(b > 0);
            let last = k.len() - 1;
            for (i, (kf, vf)) in k.into_iter().zip(v).enumerate().skip(skip) {
                keys.push(kf);
                values.push(vf);
                left.push(i <= 1 || i + 1 >= last);
            }
        }
        todo = Some(left);
    }
    gone += tr.run(&mut keys, &mut values, (1, 1), todo.as_mut());
    w.keys = keys;
    w.values = values;
    gone
}

/// What the tries of one channel read: the problem, the candidate, the channel (joint `j`,
/// `path`, its subtree and parent map, samples and fit weights).
struct Tries<'t, 'c> {
    ctx: &'t Ctx<'t, 'c>,
    cand: View<'t, 't>,
    j: usize,
    path: usize,
    sub: &'t [usize],
    local: &'t [Option<usize>],
    samples: &'t [[f64; 4]],
    weights: &'t [f64],
}

impl Tries<'_, '_> {
    /// Try the keys of `k` / `v` from index `first` while `tail` keys are left after them (a
    /// removed key's place is tried again: the next key moved there), only those `todo` marks
    /// (all without it; it follows the removals). Returns the keys removed.
    fn run(
        &self,
        k: &mut Vec<usize>,
        v: &mut Vec<[f64; 4]>,
        ends: (usize, usize),
        todo: Option<&mut Vec<bool>>,
    ) -> usize {
        let mut scratch = Vec::new();
        let mut saved: Vec<[f64; 4]> = Vec::new();
        engine::removal_pass(k, v, ends, todo, |k, v, s| {
            self.try_remove(k, v, s, &mut scratch, &mut saved)
        })
    }

    /// Remove key `s` of `k` / `v` if the subtree stays within its tolerances: the plain
    /// removal, then (with refit) with the two neighbours refitted. True if it went.
    fn try_remove(
        &self,
        k_all: &mut Vec<usize>,
        v_all: &mut Vec<[f64; 4]>,
        s: usize,
        scratch: &mut Vec<[f64; 16]>,
        saved: &mut Vec<[f64; 4]>,
    ) -> bool {
        let (ctx, cand, j, path, sub) = (self.ctx, self.cand, self.j, self.path, self.sub);
        let (skeleton, times, settings) = (ctx.skeleton, ctx.times, ctx.settings);
        let nj = skeleton.len();
        for refit in [false, true] {
            if refit && !settings.refit {
                break;
            }
            let last = k_all.len() - 1;
            let (lo_k, hi_k) = if refit {
                (s.saturating_sub(2), (s + 2).min(last))
            } else {
                (s - 1, s + 1)
            };
            let mut k: Vec<usize> = k_all[lo_k..=hi_k].to_vec();
            let mut v: Vec<[f64; 4]> = v_all[lo_k..=hi_k].to_vec();
            k.remove(s - lo_k);
            v.remove(s - lo_k);
            let (ia, ib) = (s - 1 - lo_k, s - lo_k);
            if refit {
                refit_pair(
                    path,
                    times,
                    self.samples,
                    self.weights,
                    &k,
                    &mut v,
                    (ia, ib),
                    settings.quantize_of(j),
                );
            }
            if path == 0 && quat::dot(v[ia], v[ib]) < 0.0 {
                continue;
            }
            // the frames whose value changes: between the outer keys, and an outer key
            // itself where it is a refitted end of the channel
            let f0 = if refit && lo_k == s - 1 {
                k[0]
            } else {
                k[0] + 1
            };
            let kl = k[k.len() - 1];
            let f1 = if refit && hi_k == s + 1 { kl + 1 } else { kl };
            if f1 <= f0 {
                continue;
            }
            saved.clear();
            sweep(path, times, &k, &v, (f0, f1), |f, g, _, _| {
                let i = f * nj + j;
                saved.push(cand.value_at(path, i));
                cand.set_at(path, i, g);
            });
            // the twins of the frames changed: their values follow
            let tw = ctx.twins.within(f0, f1);
            let extra: Vec<usize> = tw.clone().map(|v| ctx.twins.frames + v).collect();
            for (&t, &kf) in extra.iter().zip(&ctx.twins.of[tw]) {
                saved.push(cand.value_at(path, t * nj + j));
                cand.set_at(path, t * nj + j, cand.value_at(path, kf * nj + j));
            }
            let over = subtree_within(
                skeleton,
                sub,
                self.local,
                (f0, f1),
                k_all[s],
                &extra,
                &cand,
                ctx.wm,
                settings,
                scratch,
            );
            if over == 0.0 {
                let ns = sub.len();
                let frames = (f0..f1).chain(extra.iter().copied());
                for (r, f) in frames.enumerate() {
                    for (m, &p) in sub.iter().enumerate() {
                        cand.set_world(f * nj + p, scratch[r * ns + m]);
                    }
                }
                k_all.splice(lo_k..=hi_k, k);
                v_all.splice(lo_k..=hi_k, v);
                return true;
            }
            let frames = (f0..f1).chain(extra.iter().copied());
            for (f, old) in frames.zip(saved.iter()) {
                cand.set_at(path, f * nj + j, *old);
            }
            if over > REFIT_WITHIN {
                break;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A skeleton, its grid and a pose (rotations, translations, scales).
    type Setup = (Skeleton, Vec<f64>, Vec<Quat>, Vec<[f64; 3]>, Vec<[f64; 3]>);

    /// A 4-joint skeleton (a root, a chain of two and a branch) and a moving pose.
    fn setup(frames: usize) -> Setup {
        let sk = Skeleton::new(
            vec!["a".into(), "b".into(), "c".into(), "d".into()],
            &[-1, 0, 1, 0],
            None,
            None,
            None,
        )
        .unwrap();
        let times: Vec<f64> = (0..frames).map(|f| f as f64 / 60.0).collect();
        let (mut r, mut t, mut s) = (Vec::new(), Vec::new(), Vec::new());
        for &x in &times {
            for j in 0..4 {
                let a = (x * (1.0 + 0.7 * j as f64)).sin() * 0.9;
                let b = (x * 2.3 + j as f64).cos() * 0.4;
                r.push(quat::normalize([
                    (b / 2.0).sin(),
                    0.0,
                    (a / 2.0).sin(),
                    1.0,
                ]));
                t.push(match j {
                    0 => [x, 0.1 * (3.0 * x).sin(), 0.0],
                    3 => [0.0, 0.8, 0.0],
                    _ => [1.0, 0.0, 0.0],
                });
                s.push([1.0; 3]);
            }
        }
        (sk, times, r, t, s)
    }

    fn settings(tol: f64, quantize: Quantize, prune: bool) -> Settings {
        Settings {
            quantize,
            prune,
            ..super::super::fixtures::settings(0.1, vec![tol; 4])
        }
    }

    #[test]
    fn outwards_is_the_frames_sorted_by_distance() {
        for (f0, f1) in [(0, 0), (0, 1), (3, 9), (5, 6), (2, 20)] {
            for first in 0..25 {
                let mut want: Vec<usize> = (f0..f1).collect();
                want.sort_by_key(|&f| (f.abs_diff(first), f));
                let got: Vec<usize> = outwards(f0, f1, first).collect();
                assert_eq!(got, want, "{f0}..{f1} from {first}");
            }
        }
    }

    #[test]
    fn sweep_plays_as_interp_at() {
        let times: Vec<f64> = (0..20).map(|f| (f as f64).powf(1.1)).collect();
        let k = [2, 5, 6, 11, 17];
        let v: Vec<[f64; 4]> = (0..5)
            .map(|i| quat::normalize([0.1 * i as f64, 0.3, -0.2 * i as f64, 1.0]))
            .collect();
        let mut n = 0;
        sweep(0, &times, &k, &v, (2, 18), |f, g, s, u| {
            let s2 = k.partition_point(|&x| x <= f).clamp(1, k.len() - 1) - 1;
            let u2 =
                ((times[f] - times[k[s2]]) / (times[k[s2 + 1]] - times[k[s2]])).clamp(0.0, 1.0);
            assert_eq!((s, u), (s2, u2), "frame {f}");
            assert_eq!(g, interp_at(0, v[s2], v[s2 + 1], u2));
            n += 1;
        });
        assert_eq!(n, 16);
    }

    #[test]
    fn the_early_exit_check_agrees_with_subtree_ratio() {
        let (sk, _, r, t, s) = setup(12);
        let reference = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let wm = world(&sk, reference).unwrap();
        let mut r2 = r.clone();
        for f in 0..12 {
            r2[f * 4 + 1] =
                quat::normalize(quat::mul(r[f * 4 + 1], [0.01 * f as f64, 0.0, 0.0, 1.0]));
        }
        let cand = PoseRef {
            rotations: &r2,
            translations: &t,
            scales: &s,
        };
        let cm = world(&sk, cand).unwrap();
        let subs = subtrees(&sk);
        let local = local_parents(&sk, &subs[1]);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        let ratio = subtree_ratio(
            &sk,
            &subs[1],
            (2, 9),
            cand,
            &cm,
            &wm,
            &settings(0.01, Quantize::None, true),
            &mut a,
        );
        assert!(ratio > 0.0);
        // tolerances just above and just below the largest error
        for (scale, within) in [(1.001, true), (0.999, false)] {
            let st = settings(0.01 * ratio * scale, Quantize::None, true);
            let got = subtree_within(
                &sk,
                &subs[1],
                &local,
                (2, 9),
                5,
                &[],
                &Sliced {
                    pose: cand,
                    world: &cm,
                },
                &wm,
                &st,
                &mut b,
            );
            assert_eq!(got == 0.0, within, "{got} at {scale}");
        }
        // on success the scratch holds the same world matrices as subtree_ratio's
        assert!(a.iter().zip(&b).all(|(x, y)| x == y));
    }

    #[test]
    fn prune_keeps_fewer_keys_within_the_bound_whatever_the_threads() {
        // 3000 frames: channels long enough to be pruned in blocks
        for frames in [240, 3000] {
            prune_case(frames);
        }
    }

    fn prune_case(frames: usize) {
        let (sk, times, r, t, s) = setup(frames);
        let pose = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let roles = [
            [Role::Reduce, Role::Reduce, Role::Rest],
            [Role::Reduce, Role::Rest, Role::Rest],
            [Role::Reduce, Role::Rest, Role::Rest],
            [Role::Reduce, Role::Rest, Role::Rest],
        ];
        for quantize in [Quantize::None, Quantize::Bits(16)] {
            let keys = |refit: bool, p: bool, threads: usize| {
                let st = Settings {
                    refit,
                    ..settings(0.005, quantize, p)
                };
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| reduce(&sk, &times, pose, &roles, &st).unwrap())
            };
            // the rounds alone (keys on samples), then pruned: plain removals only, and with
            // the neighbours refitted
            let plain = keys(false, false, 2);
            let longest = plain.channels.iter().map(|c| c.keys.len()).max();
            assert_eq!(
                longest >= Some(2 * BLOCK),
                frames > 1000,
                "{longest:?} keys"
            );
            let removed = keys(false, true, 2);
            let pruned = keys(true, true, 2);
            let count = |o: &Reduced| o.channels.iter().map(|c| c.keys.len()).sum::<usize>();
            assert!(
                count(&pruned) < count(&removed) && count(&removed) < count(&plain),
                "{} vs {} vs {}",
                count(&pruned),
                count(&removed),
                count(&plain)
            );
            // without refitting, every key holds a sample (as the file stores it)
            for c in &removed.channels {
                for (k, v) in c.keys.iter().zip(&c.values) {
                    let x = pose_value(pose, c.path, k * 4 + c.joint);
                    let want = if c.path == 0 { quantize.apply(x) } else { x };
                    assert_eq!(*v, want);
                }
            }
            // the errors returned are the full FK's of the final keys, measured again here
            let (mut cr, mut ct) = (r.clone(), t.clone());
            for c in &pruned.channels {
                for (f, g) in play(c.path, &times, &c.keys, &c.values)
                    .into_iter()
                    .enumerate()
                {
                    match c.path {
                        0 => cr[f * 4 + c.joint] = g,
                        _ => ct[f * 4 + c.joint] = v3(g),
                    }
                }
                if c.path == 0 {
                    assert!(c.values.iter().all(|v| quantize.apply(*v) == *v));
                }
            }
            let cand = PoseRef {
                rotations: &cr,
                translations: &ct,
                scales: &s,
            };
            let mut e = vec![0.0; 4 * frames];
            shell_errors_into(&sk, pose, cand, 0.1, &mut e).unwrap();
            assert!(e.iter().all(|&v| v <= 0.005));
            assert_eq!(e, pruned.errors);
            // one thread or two: the same keys and values
            let one = keys(true, true, 1);
            for (a, b) in one.channels.iter().zip(&pruned.channels) {
                assert_eq!((&a.keys, &a.values), (&b.keys, &b.values));
            }
        }
    }
}
