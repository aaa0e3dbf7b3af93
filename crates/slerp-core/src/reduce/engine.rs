//! The one reduction engine: key selection per channel, verification, local repair,
//! tightening and pruning, through an error metric ([`Metric`], the Animation Compression
//! Library's `itransform_error_metric` idea: one pipeline, the metric an object).
//!
//! Two metrics implement it: the object-space shell metric of [`reduce`](super::reduce)
//! (forward kinematics of the whole skeleton, lever arms, budgets from the hierarchy;
//! `shell.rs`) and the per-channel rotation angle of [`reduce_angles`](super::reduce_angles)
//! (each track against its own reference frames, no FK; `angle.rs`).
//!
//! **The rounds** ([`run`]): every dirty channel is solved under its budget (base budget times
//! its multipliers, [`Metric::solve`]) and played into the metric's candidate
//! ([`Metric::update`]); the metric measures the whole candidate ([`Metric::measure`]) and
//! returns the check frames over their tolerance, per *unit* (a joint, or a track). Where some
//! are: after [`Rounds::full_rounds`] rounds, a local repair ([`split_worst`]: per violation,
//! the channel on the unit's chain that spends the largest share of its budget there gets a
//! key at that frame, one per segment and round); and the multipliers of every channel on a
//! violated unit's chain are tightened over the segment holding the violation (by the ratio,
//! times [`TIGHTEN`]), the channels solved again where no repair was made. After
//! [`Rounds::max_rounds`] rounds every channel on a chain still over keeps every frame.
//! Once no unit is over, [`Metric::prune`] removes the keys it can; if the metric then finds a
//! frame over (its local check and its full measure disagree), the rounds go on from there,
//! and after [`Rounds::passes`] prunings the last converged keys are kept as they are.

use super::*;

/// A check frame over its unit's tolerance: `frame` is the channel frame a key there would
/// fix (the frame itself, or the one a held step needs), `ratio` tolerance / error.
#[derive(Clone, Copy, Debug)]
pub(super) struct Over {
    pub(super) frame: usize,
    pub(super) unit: usize,
    pub(super) ratio: f64,
    pub(super) error: f64,
}

impl Over {
    /// The violation of `unit` at `frame` with `error` over `tolerance` (`None` within).
    #[inline]
    pub(super) fn check(frame: usize, unit: usize, error: f64, tolerance: f64) -> Option<Over> {
        (error > tolerance).then(|| Over {
            frame,
            unit,
            ratio: if error > 0.0 { tolerance / error } else { 0.0 },
            error,
        })
    }
}

/// What the engine asks of an error metric. A metric owns its candidate (what the channels
/// play) and its reference; the channels ([`Work`]) are the engine's.
pub(super) trait Metric: Sync {
    /// Keys and values of channel `w` within `budget` (per frame) of its samples.
    fn solve(&self, w: &Work, budget: &[f64]) -> (Vec<usize>, Vec<[f64; 4]>);
    /// The value a key of `w` at frame `f` holds (its sample, as the output stores it).
    fn key_value(&self, w: &Work, f: usize) -> [f64; 4];
    /// The share of its base budget that `w`'s error at frame `f` spends (which channel of a
    /// chain a local repair splits).
    fn share(&self, w: &Work, f: usize) -> f64;
    /// The channels (indices into the work) whose error reaches `unit`.
    fn chain(&self, unit: usize) -> &[usize];
    /// Play `w`'s keys into the candidate.
    fn update(&mut self, w: &Work);
    /// Measure the whole candidate: every check frame over its unit's tolerance.
    fn measure(&mut self, work: &[Work]) -> Result<Vec<Over>>;
    /// Remove keys while the candidate stays within every tolerance (the candidate follows);
    /// the keys removed.
    fn prune(&mut self, work: &mut [Work]) -> usize;
}

/// The settings of [`run`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Rounds {
    /// Rounds before every channel on a chain still over keeps every frame.
    pub(super) max_rounds: usize,
    /// Rounds that tighten budgets and solve the channels again before local repairs.
    pub(super) full_rounds: usize,
    /// Prunings at most (0: none); see the module docs.
    pub(super) passes: usize,
    /// A local repair splits each segment of the keys the round measured at most once
    /// (Douglas–Peucker: the errors of the others were measured on other keys), instead of
    /// each segment of the keys as the repair makes them.
    pub(super) measured_segments: bool,
}

/// The rounds, then the pruning (see the module docs); the rounds it took. On return the
/// metric's candidate plays the channels' keys, and its last measure is of that candidate.
pub(super) fn run<M: Metric>(m: &mut M, work: &mut [Work], s: Rounds) -> Result<usize> {
    let mut rounds = 0;
    let mut passes = 0;
    let mut round = 0;
    // violations carried from a measure after pruning into the next round's repair
    let mut carried: Option<Vec<Over>> = None;
    loop {
        let over = match carried.take() {
            Some(o) => o,
            None => {
                rounds = round + 1;
                solve_dirty(m, work);
                for w in work.iter_mut().filter(|w| w.dirty) {
                    w.dirty = false;
                    m.update(w);
                }
                m.measure(work)?
            }
        };
        if over.is_empty() {
            if passes < s.passes {
                passes += 1;
                if m.prune(work) > 0 {
                    for w in work.iter() {
                        m.update(w);
                    }
                    let after = m.measure(work)?;
                    if !after.is_empty() {
                        carried = Some(after);
                        continue;
                    }
                }
            }
            break;
        }
        if round >= s.max_rounds {
            // every channel on a chain still over keeps every frame, exactly
            let mut marked = false;
            for o in &over {
                for &wi in m.chain(o.unit) {
                    if !work[wi].exact {
                        work[wi].exact = true;
                        work[wi].dirty = true;
                        marked = true;
                    }
                }
            }
            if !marked {
                break; // all exact already: what is left is the quantisation's
            }
            round += 1;
            continue;
        }
        // after the first full rounds, a local repair (a key at the worst frame of the
        // segment that spends the most) where it can; the budgets are tightened all the same,
        // so that a channel solved again later keeps what the repair fixed
        let repaired =
            round >= s.full_rounds && split_worst(m, work, &over, s.measured_segments) > 0;
        tighten(m, work, &over, repaired);
        round += 1;
    }
    Ok(rounds)
}

/// Solve every dirty channel (in parallel): a patched one keeps its keys, an exact one takes
/// every frame.
fn solve_dirty<M: Metric>(m: &M, work: &mut [Work]) {
    work.par_iter_mut().filter(|w| w.dirty).for_each(|w| {
        if w.patched {
            w.patched = false;
            return;
        }
        let frames = w.samples.len();
        if w.exact {
            w.keys = (0..frames).collect();
            w.values = (0..frames).map(|f| m.key_value(w, f)).collect();
            return;
        }
        let budget: Vec<f64> = w.base.iter().zip(&w.mult).map(|(b, m)| b * m).collect();
        let (k, v) = m.solve(w, &budget);
        w.keys = k;
        w.values = v;
    });
}

/// Per channel and frame, the smallest ratio tolerance / error of the violations there on the
/// chains it is on; the factor its multipliers get: over the segment of its keys that holds a
/// violation (both keys included), [`TIGHTEN`] times the smallest ratio held there (a key's
/// frame belongs to the segment it starts; the last key's to itself alone). Channels with a
/// violation are solved again unless a repair was made this round.
fn tighten<M: Metric>(m: &M, work: &mut [Work], over: &[Over], repaired: bool) {
    let mut low: Vec<Vec<f64>> = work.iter().map(|_| Vec::new()).collect();
    for o in over {
        for &wi in m.chain(o.unit) {
            let l = &mut low[wi];
            if l.is_empty() {
                l.resize(work[wi].samples.len(), f64::INFINITY);
            }
            l[o.frame] = l[o.frame].min(o.ratio);
        }
    }
    for (w, l) in work.iter_mut().zip(low) {
        if l.is_empty() {
            continue;
        }
        debug_assert_eq!(w.keys.first(), Some(&0));
        let frames = w.samples.len();
        let mut fa = vec![1.0f64; frames];
        let k = &w.keys;
        for s in 0..k.len() {
            let (lo, end, hi) = match k.get(s + 1) {
                Some(&hi) => (k[s], hi, hi),
                None => (k[s], k[s] + 1, k[s]),
            };
            let m = l[lo..end].iter().fold(f64::INFINITY, |a, &b| a.min(b));
            if m < f64::INFINITY {
                let x = m * TIGHTEN;
                for v in &mut fa[lo..=hi] {
                    *v = v.min(x);
                }
            }
        }
        w.dirty |= !repaired;
        for (m, x) in w.mult.iter_mut().zip(fa) {
            *m *= x;
        }
    }
}

/// Local repair of a candidate over its bound: for every violation (worst first), the channel
/// on the unit's chain whose error there spends the largest share of its budget
/// ([`Metric::share`]) gets a key at that frame holding the sample ([`Metric::key_value`]),
/// one key per segment and round (with `measured`, per segment of the keys as the round
/// found them); the segment is split, the rest of the channel is left as it is. Returns the
/// keys inserted.
pub(super) fn split_worst<M: Metric>(
    m: &M,
    work: &mut [Work],
    over: &[Over],
    measured: bool,
) -> usize {
    let mut inserted = 0;
    let mut order: Vec<&Over> = over.iter().collect();
    order.sort_by(|a, b| b.error.total_cmp(&a.error));
    // per channel, the segments (by start key) split this round, and with `measured` its
    // keys as the round found them
    let mut split: Vec<std::collections::HashSet<usize>> = vec![Default::default(); work.len()];
    let mut found: Vec<Option<Vec<usize>>> = vec![None; work.len()];
    for o in order {
        let f = o.frame;
        let mut best: Option<(f64, usize)> = None;
        for &wi in m.chain(o.unit) {
            let w = &work[wi];
            if w.exact || w.keys.binary_search(&f).is_ok() {
                continue;
            }
            let s = w.keys.partition_point(|&k| k <= f);
            if s == 0 || s >= w.keys.len() {
                continue;
            }
            let r = m.share(w, f);
            if best.is_none_or(|(b, _)| r > b) {
                best = Some((r, wi));
            }
        }
        let Some((_, wi)) = best else { continue };
        let v = m.key_value(&work[wi], f);
        let w = &mut work[wi];
        let s = w.keys.partition_point(|&k| k <= f);
        let start = if measured {
            let keys = found[wi].get_or_insert_with(|| w.keys.clone());
            keys[keys.partition_point(|&k| k <= f) - 1]
        } else {
            w.keys[s - 1]
        };
        if !split[wi].insert(start) {
            continue; // measured again next round
        }
        w.keys.insert(s, f);
        w.values.insert(s, v);
        w.dirty = true;
        w.patched = true;
        inserted += 1;
    }
    inserted
}

/// One removal pass over the keys `k` / `v` of a channel: from index `first` while `tail`
/// keys are left after it, `try_remove(k, v, s)` removes key `s` (and may change its
/// neighbours) when the metric allows it, returning true; a removed key's place is tried again
/// (the next key moved there). Only the keys `todo` marks are tried (all without it; it
/// follows the removals). Returns the keys removed.
pub(super) fn removal_pass(
    k: &mut Vec<usize>,
    v: &mut Vec<[f64; 4]>,
    (first, tail): (usize, usize),
    mut todo: Option<&mut Vec<bool>>,
    mut try_remove: impl FnMut(&mut Vec<usize>, &mut Vec<[f64; 4]>, usize) -> bool,
) -> usize {
    let mut gone = 0;
    let mut s = first;
    while s + tail < k.len() {
        if let Some(t) = todo.as_deref() {
            if !t[s] {
                s += 1;
                continue;
            }
        }
        if try_remove(k, v, s) {
            gone += 1;
            if let Some(t) = todo.as_deref_mut() {
                // the next key, now at `s`, is tried with its new window
                t.remove(s);
                t[s] = true;
            }
        } else {
            s += 1;
        }
    }
    gone
}
