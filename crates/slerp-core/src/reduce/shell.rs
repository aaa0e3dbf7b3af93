//! The object-space shell metric as the engine sees it ([`Metric`]): channels solved under
//! budgets from the hierarchy (lever arms for rotations), the candidate pose measured by a full
//! forward kinematics of the skeleton (a joint over its tolerance is a violation on the chain
//! of channels from the root to it), pruned subtree by subtree (`prune.rs`).
//!
//! **Both sides of a step** ([`Twins`]). A kept channel (a step or a constant) holds its value
//! from one grid frame to the next, so just before a frame `k` where one changes, the pose is
//! the kept channels of frame `k − 1` with the continuous channels (reference and candidate
//! alike) at frame `k`: a pose no grid frame holds, where descendants of a step see their
//! reduced ancestors in another orientation. Each such left side is a *twin* frame of `k`,
//! appended after the grid in the reference, the candidate and their world matrices: the FK
//! measure checks it (a violation there is frame `k`'s: a key at `k` fixes both sides), a
//! channel's budget at `k` is the tighter of both sides' (its lever arms at `k` are both
//! sides' arms), and the pruning checks the twins of the frames a removal changes.

use super::engine::{Metric, Over};
use super::*;

/// The twin frames of a grid (see the module docs): twin `v` is frame `frames + v`, the left
/// side of grid frame `of[v]` (increasing).
#[derive(Clone, Debug, Default)]
pub(super) struct Twins {
    pub(super) frames: usize,
    pub(super) of: Vec<usize>,
}

impl Twins {
    /// The grid frames `k ≥ 1` where a kept channel's value differs from frame `k − 1`'s.
    pub(super) fn find(roles: &[[Role; 3]], reference: PoseRef<'_>, frames: usize) -> Twins {
        let nj = roles.len();
        let kept: Vec<(usize, usize)> = (0..nj)
            .flat_map(|j| (0..3).map(move |p| (j, p)))
            .filter(|&(j, p)| roles[j][p] == Role::Keep)
            .collect();
        let of = (1..frames)
            .filter(|&k| {
                kept.iter().any(|&(j, p)| {
                    pose_value(reference, p, k * nj + j)
                        != pose_value(reference, p, (k - 1) * nj + j)
                })
            })
            .collect();
        Twins { frames, of }
    }

    pub(super) fn is_empty(&self) -> bool {
        self.of.is_empty()
    }

    /// The grid frames and their twins, frame major: the reference with every twin appended
    /// (reduced channels from its frame, the others from the frame before).
    pub(super) fn extend(
        &self,
        roles: &[[Role; 3]],
        p: PoseRef<'_>,
    ) -> (Vec<Quat>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let nj = roles.len();
        let (mut r, mut t, mut s) = (
            p.rotations.to_vec(),
            p.translations.to_vec(),
            p.scales.to_vec(),
        );
        for &k in &self.of {
            for (j, role) in roles.iter().enumerate() {
                let at = |path: usize| {
                    let f = if role[path] == Role::Reduce { k } else { k - 1 };
                    f * nj + j
                };
                r.push(p.rotations[at(0)]);
                t.push(p.translations[at(1)]);
                s.push(p.scales[at(2)]);
            }
        }
        (r, t, s)
    }

    /// The twins of the grid frames `f0..f1`, as indices `v` (frame `frames + v`).
    pub(super) fn within(&self, f0: usize, f1: usize) -> std::ops::Range<usize> {
        self.of.partition_point(|&k| k < f0)..self.of.partition_point(|&k| k < f1)
    }

    /// Per grid frame, the tighter of its own budget and its twin's (`base`: frames and twins).
    pub(super) fn fold_min(&self, mut base: Vec<f64>) -> Vec<f64> {
        for (v, &k) in self.of.iter().enumerate() {
            base[k] = base[k].min(base[self.frames + v]);
        }
        base.truncate(self.frames);
        base
    }

    /// Per grid frame, the lever arms of both its sides, longest first (`arms`: frames and
    /// twins).
    pub(super) fn fold_arms(&self, arms: Arms) -> Arms {
        if self.is_empty() {
            return arms;
        }
        let mut twin = vec![None; self.frames];
        for (v, &k) in self.of.iter().enumerate() {
            twin[k] = Some(self.frames + v);
        }
        let len2 = |o: &[f64; 3]| o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
        Arms::from_fn(self.frames, |f, out| {
            out.extend_from_slice(&arms[f]);
            if let Some(t) = twin[f] {
                out.extend_from_slice(&arms[t]);
                out.sort_by(|a, b| len2(b).total_cmp(&len2(a)));
            }
        })
    }
}

/// The shell metric of one [`reduce`] call: the problem, its reference's world matrices, and
/// the candidate pose (with its world matrices and the errors of its last measure).
pub(super) struct ShellMetric<'a> {
    pub(super) skeleton: &'a Skeleton,
    pub(super) times: &'a [f64],
    pub(super) settings: &'a Settings,
    pub(super) wm: Vec<[f64; 16]>,
    pub(super) subs: Vec<Vec<usize>>,
    /// Per joint, the reduced channels on its chain (itself first, then its ancestors; per
    /// joint in path order).
    pub(super) chains: Vec<Vec<usize>>,
    /// Fitted keys inside the rounds ([`Settings::refit`] without [`Settings::prune`]).
    pub(super) refit: bool,
    pub(super) rotations: Vec<Quat>,
    pub(super) translations: Vec<[f64; 3]>,
    pub(super) scales: Vec<[f64; 3]>,
    pub(super) world: Vec<[f64; 16]>,
    /// The errors of the last measure (`F·J`, then the twins').
    pub(super) errors: Vec<f64>,
    pub(super) twins: Twins,
    wr: Vec<Quat>,
    wp: Vec<[f64; 3]>,
}

impl<'a> ShellMetric<'a> {
    /// The metric of `work`'s channels, the candidate starting as `cand` (`F·J`).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        skeleton: &'a Skeleton,
        times: &'a [f64],
        settings: &'a Settings,
        wm: Vec<[f64; 16]>,
        subs: Vec<Vec<usize>>,
        work: &[Work],
        (rotations, translations, scales): (Vec<Quat>, Vec<[f64; 3]>, Vec<[f64; 3]>),
        twins: Twins,
    ) -> ShellMetric<'a> {
        let nj = skeleton.len();
        let mut of_joint: Vec<Vec<usize>> = vec![Vec::new(); nj];
        for (i, w) in work.iter().enumerate() {
            of_joint[w.joint].push(i);
        }
        let chains = (0..nj)
            .map(|j| {
                chain(skeleton, j)
                    .into_iter()
                    .flat_map(|a| of_joint[a].iter().copied())
                    .collect()
            })
            .collect();
        let n = rotations.len();
        ShellMetric {
            skeleton,
            times,
            settings,
            wm,
            subs,
            chains,
            refit: settings.refit && !settings.prune,
            rotations,
            translations,
            scales,
            world: vec![[0.0; 16]; n],
            errors: vec![0.0; n],
            twins,
            wr: vec![[0.0; 4]; n],
            wp: vec![[0.0; 3]; n],
        }
    }

    /// The errors per grid frame and joint (`F·J`): at a frame with a twin, the larger of
    /// both sides'.
    pub(super) fn grid_errors(&self) -> Vec<f64> {
        let nj = self.skeleton.len();
        let f = self.twins.frames;
        let mut e = self.errors[..f * nj].to_vec();
        for (v, &k) in self.twins.of.iter().enumerate() {
            for j in 0..nj {
                e[k * nj + j] = e[k * nj + j].max(self.errors[(f + v) * nj + j]);
            }
        }
        e
    }

    /// Each reduced channel's twin frames set to its value at their grid frames.
    pub(super) fn sync_twins(&mut self, work: &[Work]) {
        let nj = self.skeleton.len();
        let f = self.twins.frames;
        let of = std::mem::take(&mut self.twins.of);
        let mut cand = self.candidate();
        for w in work {
            let mut v = cand.channel(nj, w.joint, w.path, f);
            let t: Vec<[f64; 4]> = of.iter().map(|&k| v[k]).collect();
            v.extend(t);
            cand.set_channel(nj, w.joint, w.path, &v);
        }
        self.twins.of = of;
    }

    /// The candidate pose and its world matrices, for the passes that change it.
    pub(super) fn candidate(&mut self) -> Candidate<'_> {
        Candidate {
            rotations: &mut self.rotations,
            translations: &mut self.translations,
            scales: &mut self.scales,
            world: &mut self.world,
        }
    }

    /// A full FK of the candidate: its world matrices and its errors.
    pub(super) fn measure_errors(&mut self) -> Result<()> {
        let (sk, shell) = (self.skeleton, self.settings.shell);
        let ShellMetric {
            wm, wr, wp, errors, ..
        } = self;
        let (wm, wr, wp, errors) = (&*wm, wr, wp, errors);
        let mut cand = Candidate {
            rotations: &mut self.rotations,
            translations: &mut self.translations,
            scales: &mut self.scales,
            world: &mut self.world,
        };
        cand.measure(sk, wm, shell, wr, wp, errors)
    }
}

impl ShellMetric<'_> {
    /// The CUBICSPLINE pass on the candidate's grid frames (see `cubic.rs`): the tangents of
    /// each channel that went cubic. The twins then follow their grid frames (the pass checks
    /// the grid and the midpoints; the measure after it, the twins).
    pub(super) fn cubic(
        &mut self,
        reference: PoseRef<'_>,
        work: &mut [Work],
    ) -> Result<Vec<Option<Tangents>>> {
        let (sk, times, settings) = (self.skeleton, self.times, self.settings);
        let n = self.twins.frames * sk.len();
        let ShellMetric { wm, subs, .. } = self;
        let (wm, subs) = (&wm[..n], &*subs);
        let mut cand = Candidate {
            rotations: &mut self.rotations[..n],
            translations: &mut self.translations[..n],
            scales: &mut self.scales[..n],
            world: &mut self.world[..n],
        };
        let out = cubic::cubic_pass(sk, times, reference, work, &mut cand, wm, settings, subs)?;
        if !self.twins.is_empty() {
            self.sync_twins(work);
        }
        Ok(out)
    }
}

impl Metric for ShellMetric<'_> {
    fn solve(&self, w: &Work, budget: &[f64]) -> (Vec<usize>, Vec<[f64; 4]>) {
        solve(
            w.path,
            &w.levers,
            self.times,
            &w.samples,
            budget,
            self.refit,
            self.settings.quantize_of(w.joint),
        )
    }

    fn key_value(&self, w: &Work, f: usize) -> [f64; 4] {
        if w.path == 0 {
            self.settings.quantize_of(w.joint).apply(w.samples[f])
        } else {
            w.samples[f]
        }
    }

    fn share(&self, w: &Work, f: usize) -> f64 {
        let times = self.times;
        let s = w.keys.partition_point(|&k| k <= f);
        let (ka, kc) = (w.keys[s - 1], w.keys[s]);
        let u = (times[f] - times[ka]) / (times[kc] - times[ka]);
        let g = interp_at(w.path, w.values[s - 1], w.values[s], u);
        let e = local_error(w.path, &w.levers, f, g, w.samples[f]);
        if w.base[f] > 0.0 {
            e / w.base[f]
        } else {
            f64::INFINITY
        }
    }

    fn chain(&self, unit: usize) -> &[usize] {
        &self.chains[unit]
    }

    fn update(&mut self, w: &Work) {
        let nj = self.skeleton.len();
        let mut v = play(w.path, self.times, &w.keys, &w.values);
        // a twin's value is its grid frame's
        let t: Vec<[f64; 4]> = self.twins.of.iter().map(|&k| v[k]).collect();
        v.extend(t);
        self.candidate().set_channel(nj, w.joint, w.path, &v);
    }

    fn measure(&mut self, _work: &[Work]) -> Result<Vec<Over>> {
        self.measure_errors()?;
        let nj = self.skeleton.len();
        let (tol, twins) = (&self.settings.tolerances, &self.twins);
        // a twin's violation is its grid frame's (a key there holds both sides)
        let frame = |f: usize| {
            if f < twins.frames {
                f
            } else {
                twins.of[f - twins.frames]
            }
        };
        Ok(self
            .errors
            .iter()
            .enumerate()
            .filter_map(|(i, &e)| Over::check(frame(i / nj), i % nj, e, tol[i % nj]))
            .collect())
    }

    fn prune(&mut self, work: &mut [Work]) -> usize {
        let (sk, times, settings) = (self.skeleton, self.times, self.settings);
        let ShellMetric { wm, subs, .. } = self;
        let (wm, subs) = (&*wm, &*subs);
        let mut cand = Candidate {
            rotations: &mut self.rotations,
            translations: &mut self.translations,
            scales: &mut self.scales,
            world: &mut self.world,
        };
        prune(sk, times, wm, subs, settings, &self.twins, work, &mut cand)
    }
}
