//! The object-space shell metric as the engine sees it ([`Metric`]): channels solved under
//! budgets from the hierarchy (lever arms for rotations), the candidate pose measured by a full
//! forward kinematics of the skeleton (a joint over its tolerance is a violation on the chain
//! of channels from the root to it), pruned subtree by subtree (`prune.rs`).

use super::engine::{Metric, Over};
use super::*;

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
    /// The errors of the last measure (`F·J`).
    pub(super) errors: Vec<f64>,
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
            wr: vec![[0.0; 4]; n],
            wp: vec![[0.0; 3]; n],
        }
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
    /// The CUBICSPLINE pass on the candidate (see `cubic.rs`): the tangents of each channel
    /// that went cubic.
    pub(super) fn cubic(
        &mut self,
        reference: PoseRef<'_>,
        work: &mut [Work],
    ) -> Result<Vec<Option<Tangents>>> {
        let (sk, times, settings) = (self.skeleton, self.times, self.settings);
        let ShellMetric { wm, subs, .. } = self;
        let (wm, subs) = (&*wm, &*subs);
        let mut cand = Candidate {
            rotations: &mut self.rotations,
            translations: &mut self.translations,
            scales: &mut self.scales,
            world: &mut self.world,
        };
        cubic::cubic_pass(sk, times, reference, work, &mut cand, wm, settings, subs)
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
            self.settings.quantize,
        )
    }

    fn key_value(&self, w: &Work, f: usize) -> [f64; 4] {
        if w.path == 0 {
            self.settings.quantize.apply(w.samples[f])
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
        let v = play(w.path, self.times, &w.keys, &w.values);
        self.candidate().set_channel(nj, w.joint, w.path, &v);
    }

    fn measure(&mut self, _work: &[Work]) -> Result<Vec<Over>> {
        self.measure_errors()?;
        let nj = self.skeleton.len();
        let tol = &self.settings.tolerances;
        Ok(self
            .errors
            .iter()
            .enumerate()
            .filter_map(|(i, &e)| Over::check(i / nj, i % nj, e, tol[i % nj]))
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
        prune(sk, times, wm, subs, settings, work, &mut cand)
    }
}
