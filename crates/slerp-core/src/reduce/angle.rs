//! The per-channel angle metric ([`reduce_angles`]): each rotation track kept within an angle of
//! its own reference frames, channels independent, no forward kinematics — the angle mode of
//! `slerp simplify --tolerance 0.5deg`, on the same engine as the object-space reduction.
//!
//! **The error** of a candidate (the kept keys, played by the chosen method) at a reference
//! frame is the rotation angle between it and the frame (the kernels' `angle_between`). The
//! candidate is always played by [`Track`] itself (extrapolation clamped): the same code, so
//! the same bits, as `slerp.Track` over the same keys, for every method — squad's inner points
//! and Bézier's controls from the neighbouring kept keys included. With `held` (step only:
//! the frames are samples of a continuous curve) the error at a frame is also measured just
//! before it (`t.next_down()`), where a step still holds the previous key.
//!
//! **The search**, through the engine ([`engine::run`]):
//! * slerp, nlerp and step — whose segments depend on their two end keys only — start from
//!   the greedy choice: from each kept key, the farthest next key whose segment (a two-key
//!   [`Track`]) stays within the tolerance at every frame it spans (doubling steps from 2,
//!   then bisection: [`farthest`]);
//! * squad and Bézier — whose controls use the neighbouring keys — start from the two end keys.
//!
//! Then the rounds measure the whole candidate at every frame; in every key interval still
//! over the bound its worst frame becomes a key (the engine's local repair, one key per
//! segment and round: Douglas–Peucker, all intervals at once), until no frame is over. Then
//! the pruning: every interior key, from the left, is removed where the track without it stays
//! within the bound at the frames the removal can change (between the keys one place either
//! side for slerp, nlerp and step; two for squad and Bézier, whose controls reach one key
//! further; the window's track is built from the keys two, resp. three, places either side, so
//! its controls there are the whole track's). The whole track is then measured again; where it
//! is over, the rounds go on (at most [`AngleSettings::passes`] prunings).
//!
//! A frame that no key can fix is not a violation: with `held`, a key frame whose previous
//! frame is a key too (the jump between them is the samples' own). Its error is returned as
//! measured, above the tolerance: the caller reports it.

use super::engine::{self, Metric, Over, Rounds};
use super::*;
use crate::track::{Extrapolate, Method, Track};

/// The methods [`reduce_angles`] plays, by name (those `slerp simplify` offers).
pub const ANGLE_METHODS: [&str; 5] = ["slerp", "nlerp", "step", "squad", "bezier"];

/// Prunings at most, by default ([`AngleSettings::passes`]).
pub const ANGLE_PASSES: usize = 64;

/// The settings of [`reduce_angles`].
#[derive(Clone, Copy, Debug)]
pub struct AngleSettings {
    /// The largest angle (radians) between the candidate and a reference frame.
    pub tolerance: f64,
    /// How the kept keys are played: [`Method::Step`], [`Method::Nlerp`], [`Method::Slerp`],
    /// [`Method::Squad`] or [`Method::Bezier`].
    pub method: Method,
    /// Step only: the frames sample a continuous curve, so the step is also measured just
    /// before each frame.
    pub held: bool,
    /// Prunings at most (0: none; see the module docs).
    pub passes: usize,
}

/// One track: its reference frames (times strictly increasing, unit rotations).
#[derive(Clone, Copy, Debug)]
pub struct AngleTrack<'a> {
    pub times: &'a [f64],
    pub rotations: &'a [Quat],
}

/// What [`reduce_angles`] returns per track: the frames kept as keys (their values are the
/// frames' rotations), the error at every frame (radians, measured on those keys) and the
/// engine's rounds.
#[derive(Clone, Debug, PartialEq)]
pub struct AngleReduced {
    pub keys: Vec<usize>,
    pub errors: Vec<f64>,
    pub rounds: usize,
}

/// Keys on each side of a key that its removal can change: 1 for the methods whose segments
/// depend on their end keys only, 2 for those whose controls use the neighbours.
fn reach(method: Method) -> usize {
    match method {
        Method::Squad | Method::Bezier(_) => 2,
        _ => 1,
    }
}

fn check(tracks: &[AngleTrack<'_>], s: &AngleSettings) -> Result<()> {
    if !(s.tolerance.is_finite() && s.tolerance >= 0.0) {
        return Err(CoreError::InvalidArgument {
            arg: "tolerance",
            what: format!("must be a finite angle >= 0 (radians), got {}", s.tolerance),
        });
    }
    let m = s.method;
    if !matches!(
        m,
        Method::Step | Method::Nlerp | Method::Slerp | Method::Squad | Method::Bezier(_)
    ) {
        return Err(crate::error::one_of("method", &ANGLE_METHODS, m.name()));
    }
    if s.held && m != Method::Step {
        return Err(CoreError::InvalidArgument {
            arg: "held",
            what: format!("applies to method 'step' only, not {:?}", m.name()),
        });
    }
    for t in tracks {
        crate::batch::check_finite("times", t.times)?;
        if let Some(i) = (1..t.times.len()).find(|&i| !(t.times[i] > t.times[i - 1])) {
            return Err(CoreError::Times {
                arg: "times",
                index: i,
                what: format!(
                    "is {} after {} at index {}: the frames must be strictly increasing",
                    t.times[i],
                    t.times[i - 1],
                    i - 1
                ),
            });
        }
        crate::batch::check_len("rotations", t.rotations, t.times.len())?;
        crate::batch::check_unit("rotations", t.rotations)?;
    }
    Ok(())
}

/// Reduce each track to the fewest keys the search finds (see the module docs) within
/// `settings.tolerance` at every one of its frames. A track of at most two frames keeps them
/// (unless `held`).
pub fn reduce_angles(
    tracks: &[AngleTrack<'_>],
    settings: &AngleSettings,
) -> Result<Vec<AngleReduced>> {
    check(tracks, settings)?;
    let short = |t: &AngleTrack<'_>| t.times.len() < 2 || (t.times.len() == 2 && !settings.held);
    let mut out: Vec<Option<AngleReduced>> = tracks
        .iter()
        .map(|t| {
            short(t).then(|| AngleReduced {
                keys: (0..t.times.len()).collect(),
                errors: vec![0.0; t.times.len()],
                rounds: 0,
            })
        })
        .collect();
    let long: Vec<AngleTrack<'_>> = tracks.iter().filter(|t| !short(t)).copied().collect();
    if long.is_empty() {
        return Ok(out.into_iter().flatten().collect());
    }
    let tol = settings.tolerance;
    let mut work: Vec<Work> = long
        .iter()
        .enumerate()
        .map(|(u, t)| {
            let n = t.times.len();
            Work {
                joint: u,
                path: 0,
                samples: t.rotations.to_vec(),
                base: vec![tol; n],
                mult: vec![1.0; n],
                keys: Vec::new(),
                values: Vec::new(),
                dirty: true,
                exact: false,
                patched: false,
                levers: None,
            }
        })
        .collect();
    let mut metric = AngleMetric {
        units: (0..long.len()).collect(),
        errors: vec![Vec::new(); long.len()],
        overs: vec![Vec::new(); long.len()],
        stale: vec![true; long.len()],
        tracks: long,
        settings: *settings,
    };
    let rounds = Rounds {
        // no fallback to every frame: each round puts a key in every interval over the bound
        // (a frame no key fixes is no violation), so the rounds between two prunings end
        // within a track's frames, and the prunings are at most `passes`
        max_rounds: usize::MAX,
        full_rounds: 0,
        passes: settings.passes,
        measured_segments: true,
    };
    let rounds = engine::run(&mut metric, &mut work, rounds)?;
    let mut done = work
        .into_iter()
        .zip(metric.errors)
        .map(|(w, e)| AngleReduced {
            keys: w.keys,
            errors: e,
            rounds,
        });
    for o in out.iter_mut().filter(|o| o.is_none()) {
        *o = done.next();
    }
    Ok(out.into_iter().flatten().collect())
}

/// The angle between each of `got` and the same item of `want`, into `out` (same length): the
/// kernel behind `slerp.angle_between`, so the bits the caller measures.
fn angles_into(out: &mut [f64], got: &[Quat], want: &[Quat]) -> Result<()> {
    crate::ops::angle_between_into(out, got, want)
}

/// The engine's view of [`reduce_angles`]: per unit (a track, its work index) its reference
/// frames, and the errors and violations of its last measure.
struct AngleMetric<'a> {
    tracks: Vec<AngleTrack<'a>>,
    settings: AngleSettings,
    /// `0..units`: each unit's chain is itself.
    units: Vec<usize>,
    errors: Vec<Vec<f64>>,
    overs: Vec<Vec<Over>>,
    /// Units whose keys changed since their last measure.
    stale: Vec<bool>,
}

impl AngleMetric<'_> {
    /// The candidate of keys `keys` (frames of `t`) with values `values`, played as a track.
    fn track(&self, t: &AngleTrack<'_>, keys: &[usize], values: &[Quat]) -> Result<Track> {
        let times: Vec<f64> = keys.iter().map(|&k| t.times[k]).collect();
        Track::new(
            &times,
            values,
            self.settings.method,
            Extrapolate::Clamp,
            None,
        )
    }

    /// The error of `track` at the frames `range` of `t` (with `held`, the larger of it at the
    /// frame and just before), into `out` (cleared first).
    fn errors_into(
        &self,
        track: &Track,
        t: &AngleTrack<'_>,
        range: std::ops::Range<usize>,
        out: &mut Vec<f64>,
    ) -> Result<()> {
        let at = &t.times[range.clone()];
        let want = &t.rotations[range];
        let mut got = vec![[0.0; 4]; at.len()];
        track.eval_into(&mut got, at)?;
        out.clear();
        out.resize(at.len(), 0.0);
        angles_into(out, &got, want)?;
        if self.settings.held {
            let before: Vec<f64> = at.iter().map(|x| x.next_down()).collect();
            track.eval_into(&mut got, &before)?;
            let mut e = vec![0.0; at.len()];
            angles_into(&mut e, &got, want)?;
            for (o, x) in out.iter_mut().zip(e) {
                *o = o.max(x);
            }
        }
        Ok(())
    }

    /// Whether `track` is within `budget` at the frames `range` of `t` (false when it cannot
    /// be evaluated).
    fn within(
        &self,
        track: &Track,
        t: &AngleTrack<'_>,
        range: std::ops::Range<usize>,
        budget: impl Fn(usize) -> f64,
    ) -> bool {
        let mut e = Vec::new();
        let f0 = range.start;
        self.errors_into(track, t, range, &mut e).is_ok()
            && e.iter().enumerate().all(|(i, &x)| x <= budget(f0 + i))
    }

    /// Keys `a` and `c` alone (a two-key track) within `budget` at every frame strictly
    /// between them, and at `c` itself (just before it) for a held step.
    fn segment_ok(&self, w: &Work, t: &AngleTrack<'_>, budget: &[f64], a: usize, c: usize) -> bool {
        let held = self.settings.held;
        if c <= a + 1 && !held {
            return true;
        }
        let Ok(track) = self.track(t, &[a, c], &[w.samples[a], w.samples[c]]) else {
            return false;
        };
        let end = if held { c + 1 } else { c };
        self.within(&track, t, a + 1..end, |f| budget[f])
    }

    /// One unit's errors and violations, measured on its keys.
    fn measure_unit(&self, w: &Work) -> Result<(Vec<f64>, Vec<Over>)> {
        let t = &self.tracks[w.joint];
        let track = self.track(t, &w.keys, &w.values)?;
        let mut e = Vec::new();
        self.errors_into(&track, t, 0..t.times.len(), &mut e)?;
        let tol = self.settings.tolerance;
        let is_key = |f: usize| w.keys.binary_search(&f).is_ok();
        let over = e
            .iter()
            .enumerate()
            .filter_map(|(f, &x)| {
                let o = Over::check(f, w.joint, x, tol)?;
                if self.settings.held && is_key(f) {
                    // over just before a key: a key at the frame before fixes it, if that
                    // frame is not a key already (then the jump is the samples' own)
                    if f == 0 || is_key(f - 1) {
                        return None;
                    }
                    return Some(Over { frame: f - 1, ..o });
                }
                Some(o)
            })
            .collect();
        Ok((e, over))
    }

    /// One removal pass over `w`'s keys (see the module docs). Returns the keys removed.
    fn prune_unit(&self, w: &mut Work) -> usize {
        let t = &self.tracks[w.joint];
        let (held, tol, nb) = (
            self.settings.held,
            self.settings.tolerance,
            reach(self.settings.method),
        );
        let (mut keys, mut values) = (std::mem::take(&mut w.keys), std::mem::take(&mut w.values));
        let gone = engine::removal_pass(&mut keys, &mut values, (1, 1), None, |k, v, s| {
            let last = k.len() - 1;
            let (lo, hi) = (s.saturating_sub(nb + 1), (s + nb + 1).min(last));
            let (a, b) = (k[s.saturating_sub(nb)], k[(s + nb).min(last)]);
            let wk: Vec<usize> = k[lo..s].iter().chain(&k[s + 1..=hi]).copied().collect();
            let wv: Vec<Quat> = v[lo..s].iter().chain(&v[s + 1..=hi]).copied().collect();
            let Ok(track) = self.track(t, &wk, &wv) else {
                return false;
            };
            // a held step's frame `a` (a key) keeps its left side: not measured again
            let from = if held { a + 1 } else { a };
            if !self.within(&track, t, from..b + 1, |_| tol) {
                return false;
            }
            k.remove(s);
            v.remove(s);
            true
        });
        w.keys = keys;
        w.values = values;
        gone
    }
}

impl Metric for AngleMetric<'_> {
    fn solve(&self, w: &Work, budget: &[f64]) -> (Vec<usize>, Vec<[f64; 4]>) {
        let t = &self.tracks[w.joint];
        let n = t.times.len();
        let keys = if reach(self.settings.method) == 2 {
            vec![0, n - 1]
        } else {
            let mut keys = vec![0];
            let mut a = 0;
            while a < n - 1 {
                let (ok, ()) = farthest(a, n, 2, (), |c| {
                    self.segment_ok(w, t, budget, a, c).then_some(())
                });
                keys.push(ok);
                a = ok;
            }
            keys
        };
        let values = keys.iter().map(|&k| w.samples[k]).collect();
        (keys, values)
    }

    fn key_value(&self, w: &Work, f: usize) -> [f64; 4] {
        w.samples[f]
    }

    fn share(&self, w: &Work, f: usize) -> f64 {
        let e = self.errors[w.joint].get(f).copied().unwrap_or(0.0);
        if w.base[f] > 0.0 {
            e / w.base[f]
        } else {
            f64::INFINITY
        }
    }

    fn chain(&self, unit: usize) -> &[usize] {
        &self.units[unit..=unit]
    }

    fn update(&mut self, w: &Work) {
        self.stale[w.joint] = true;
    }

    fn measure(&mut self, work: &[Work]) -> Result<Vec<Over>> {
        let me = &*self;
        let fresh: Vec<Option<(Vec<f64>, Vec<Over>)>> = work
            .par_iter()
            .map(|w| me.stale[w.joint].then(|| me.measure_unit(w)).transpose())
            .collect::<Result<_>>()?;
        for (w, f) in work.iter().zip(fresh) {
            if let Some((e, o)) = f {
                self.errors[w.joint] = e;
                self.overs[w.joint] = o;
                self.stale[w.joint] = false;
            }
        }
        Ok(self.overs.iter().flatten().copied().collect())
    }

    fn prune(&mut self, work: &mut [Work]) -> usize {
        let me = &*self;
        work.par_iter_mut().map(|w| me.prune_unit(w)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(tolerance: f64, method: Method) -> AngleSettings {
        AngleSettings {
            tolerance,
            method,
            held: false,
            passes: ANGLE_PASSES,
        }
    }

    fn wave(n: usize) -> (Vec<f64>, Vec<Quat>) {
        let times: Vec<f64> = (0..n).map(|f| f as f64 / 30.0).collect();
        let rot = times
            .iter()
            .map(|t| quat::exp([0.4 * (2.0 * t).sin(), 0.3 * (3.1 * t).cos(), 0.1 * t, 0.0]))
            .collect();
        (times, rot)
    }

    #[test]
    fn every_method_holds_the_bound_with_fewer_keys() {
        let (times, rot) = wave(200);
        let tracks = [AngleTrack {
            times: &times,
            rotations: &rot,
        }];
        for method in [
            Method::Slerp,
            Method::Nlerp,
            Method::Step,
            Method::Squad,
            Method::Bezier(crate::controls::Placement::Third),
        ] {
            // a step holds a key: frames about 0.03 apart need a looser bound
            let tol = if method == Method::Step { 0.1 } else { 0.01 };
            let r = &reduce_angles(&tracks, &settings(tol, method)).unwrap()[0];
            assert!(r.keys.len() < times.len(), "{method:?}: {}", r.keys.len());
            assert_eq!((r.keys[0], *r.keys.last().unwrap()), (0, 199));
            assert!(r.errors.iter().all(|&e| e <= tol), "{method:?}");
        }
    }

    #[test]
    fn pruning_keeps_no_more_keys_than_the_rounds() {
        let (times, rot) = wave(300);
        let tracks = [AngleTrack {
            times: &times,
            rotations: &rot,
        }];
        for method in [Method::Slerp, Method::Squad] {
            let pruned = &reduce_angles(&tracks, &settings(0.005, method)).unwrap()[0];
            let plain = &reduce_angles(
                &tracks,
                &AngleSettings {
                    passes: 0,
                    ..settings(0.005, method)
                },
            )
            .unwrap()[0];
            assert!(pruned.keys.len() <= plain.keys.len());
            assert!(plain.errors.iter().all(|&e| e <= 0.005));
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let (times, rot) = wave(5);
        let tr = [AngleTrack {
            times: &times,
            rotations: &rot,
        }];
        let e = reduce_angles(&tr, &settings(f64::NAN, Method::Slerp)).unwrap_err();
        assert!(e.to_string().contains("tolerance"), "{e}");
        let e = reduce_angles(&tr, &settings(0.1, Method::LinMat)).unwrap_err();
        assert!(e.to_string().contains("lin_mat"), "{e}");
        let held = AngleSettings {
            held: true,
            ..settings(0.1, Method::Slerp)
        };
        assert!(reduce_angles(&tr, &held)
            .unwrap_err()
            .to_string()
            .contains("held"));
        let back = [3.0, 1.0, 2.0, 4.0, 5.0];
        let tr = [AngleTrack {
            times: &back,
            rotations: &rot,
        }];
        let e = reduce_angles(&tr, &settings(0.1, Method::Slerp)).unwrap_err();
        assert!(e.to_string().contains("strictly increasing"), "{e}");
    }
}
