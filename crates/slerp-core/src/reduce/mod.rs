//! Simplification of whole clips under an object-space bound (the Animation Compression
//! Library's error metric), measured by forward kinematics of the whole skeleton; and of
//! rotation tracks one by one under an angle ([`reduce_angles`], `angle.rs`).
//!
//! **One engine, two metrics.** The rounds below (solve, verify, repair, tighten, prune)
//! are `engine.rs`'s, written once against an error metric (the `Metric` trait, as ACL's
//! `itransform_error_metric`): the object-space shell metric of [`reduce`] (`shell.rs`:
//! FK, lever arms, budgets; `prune.rs` its pruning) and the per-channel angle metric of
//! [`reduce_angles`] (`angle.rs`: each track against its own frames, played by
//! [`crate::track::Track`] itself, channels independent).
//!
//! **The metric.** For a joint `p` at a frame, its *vertices* are its object-space position
//! `x_p` and the three shell vertices `x_p + d·A_p e_k` (`k` = x, y, z; `A_p` its world linear
//! part, scale included; `d` the shell distance): the points a skinned vertex at distance `d`
//! along the joint's local axes would follow. The error of a candidate pose is, per frame and
//! joint, the largest distance between a vertex of the candidate and the same vertex of the
//! reference ([`shell_errors_into`]).
//!
//! **The reduction** ([`reduce`]) picks keys among the frames of a grid (the reference pose's
//! times) for every channel marked for reduction, plays rotations by slerp and translations /
//! scales linearly between them, and returns keys whose FK error is at most each joint's
//! tolerance at every grid frame:
//! 1. *Budgets from the hierarchy* (ozz-animation's idea): a rotation error of angle `a` at a
//!    joint `j` moves a point at distance `r` from `j` by at most `2 sin(a/2)·r`; a translation
//!    error `δ` moves the subtree by at most `σ_parent·|δ|` (`σ`: the parent's largest world
//!    axis scale); a scale error `Δs` moves a point by at most `|Δs|/s_j·r`. Per frame, `r` is
//!    the distance from `x_j` to each vertex of `j`'s subtree and the tolerance that vertex's
//!    joint has: the budget of a channel is the largest local error (angle, or length) that
//!    keeps every vertex of the subtree within its tolerance, times a multiplier `m(f)`.
//!    With `levers` (the default), a rotation channel is measured more exactly, by its
//!    *lever arms* ([`rotation_levers_of`]): the displacement `|(E − I) w_p|` each candidate
//!    error rotation `E` gives the subtree's vertices, direction included (a twist about a
//!    bone moves the points on its axis not at all), against the multiplier alone.
//! 2. *Greedy key selection per channel* under its per-frame budget (from each kept key, the
//!    farthest next key whose segment stays within the budget at every frame it spans:
//!    exponential then binary search), keys holding the samples. With `refit` and without
//!    `prune`, each candidate segment's end value is instead fitted to the frames it spans
//!    (weighted least squares with its start value fixed; a Gauss–Newton step in the
//!    tangent space for slerp rotations), and the chosen keys are then refitted all
//!    together (key times fixed, Lawson's reweighting towards the minimax fit), kept only
//!    where that lowers the largest error/budget ratio without passing any budget. With
//!    `prune` (the default) the rounds only need keys within the bound, and the pruning
//!    pass does the refitting: on CMU 01_01 at 1 cm the plain rounds converge in 6 FK
//!    rounds instead of 10 (float) or 20 (int16), in a third of the time, and the pruned
//!    result keeps as few keys (5169 rotation keys as int16 either way; Fox.glb 1–2% more,
//!    test_freebvh 1–2% fewer).
//! 3. *Verification by FK*: every frame and joint of the candidate is measured against the
//!    reference; where a joint's vertex exceeds its tolerance, the multipliers of every
//!    reduced channel on its chain (itself and its ancestors) are scaled down by the ratio (and
//!    [`TIGHTEN`]) over the segment of that channel containing the frame, and step 2 runs
//!    again for those channels. After [`FULL_ROUNDS`] such rounds the repair is local
//!    (`split_worst`): per violation, the channel on the chain whose local error there spends
//!    the largest share of its budget gets a key at that frame holding the sample (one per
//!    segment and round), nothing else is solved again (a round costs one FK instead of a
//!    greedy sweep and refit of every channel on the chain; the multipliers are still
//!    tightened, so a channel solved again later keeps the fix); a round where no key can be
//!    inserted solves again as before. After [`MAX_ROUNDS`] rounds every channel on a chain
//!    still over keeps every frame (exact values), until no joint is over (or every such
//!    channel is exact: what is left is the quantisation's).
//! 4. *Pruning* ([`Settings::prune`], once no joint is over): see `prune.rs`. The errors
//!    returned are those a full FK measures on the final keys.
//!
//! **Both sides of a step.** A kept channel (step or constant) holds its value between grid
//! frames, so the pose just before a frame where one changes (the kept channels of the frame
//! before, the others at the frame) is checked too, as a *twin* frame of that frame (its FK,
//! its lever arms and budgets, its pruning: `shell.rs`).
//!
//! `quantize` rounds rotation keys as glTF's normalised integers do (then renormalises, to a
//! value that the same rounding maps back to itself), inside the loop, so the bound includes
//! the quantisation.

mod angle;
mod cubic;
mod engine;
mod fit;
mod metric;
mod prune;
mod segment;
mod shell;

use rayon::prelude::*;

use crate::error::{CoreError, Result};
use crate::fk::forward_kinematics_into;
use crate::interp::{self, Path};
use crate::quat::{self, Quat};
use crate::skeleton::Skeleton;

pub use angle::{
    reduce_angles, AngleReduced, AngleSettings, AngleTrack, ANGLE_METHODS, ANGLE_PASSES,
};
pub use cubic::{Tangents, CUBIC_TRIES};
use engine::Rounds;
use fit::*;
pub use metric::shell_errors_into;
use metric::*;
use prune::*;
use segment::*;
use shell::{ShellMetric, Twins};

/// Extra factor applied to the ratio tolerance/error when a chain's budgets are tightened.
pub const TIGHTEN: f64 = 0.95;
/// FK verification rounds before the chains still over their bound keep every frame.
pub const MAX_ROUNDS: usize = 24;
/// FK rounds that solve whole channels again before local repairs take over (see
/// [`Settings::full_rounds`]).
pub const FULL_ROUNDS: usize = 3;
/// Prunings at most ([`Settings::prune`]): a pruning whose result the full FK finds over a
/// tolerance (its local check and the FK differ in the last bits) is repaired by further
/// rounds, and pruned once more; after that the converged keys are kept.
pub const PRUNINGS: usize = 2;
/// Reweighting iterations of one refit.
const REFIT_ITERS: usize = 5;

/// A pose of `F·J` joint-samples, frame major.
#[derive(Clone, Copy)]
pub struct PoseRef<'a> {
    pub rotations: &'a [Quat],
    pub translations: &'a [[f64; 3]],
    pub scales: &'a [[f64; 3]],
}

/// How rotation keys are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantize {
    /// f64 as given (the file's float32 is measured by the caller on the file).
    None,
    /// glTF's normalised signed integers of this many bits (16 or 8).
    Bits(u32),
    /// meshopt's quaternion filter at this many bits per component (4..16), decoded to
    /// SHORT normalised components (`EXT_meshopt_compression`: `codec::meshopt`).
    Meshopt(u32),
}

impl Quantize {
    /// The option names ("int16", "int8").
    pub const NAMES: [&'static str; 2] = ["int16", "int8"];

    /// `None` or one of [`Quantize::NAMES`].
    pub fn parse(s: Option<&str>) -> Result<Quantize> {
        match s {
            None => Ok(Quantize::None),
            Some("int16") => Ok(Quantize::Bits(16)),
            Some("int8") => Ok(Quantize::Bits(8)),
            Some(m) if m.starts_with("meshopt:") => match m["meshopt:".len()..].parse::<u32>() {
                Ok(b) if (4..=16).contains(&b) => Ok(Quantize::Meshopt(b)),
                _ => Err(CoreError::InvalidArgument {
                    arg: "quantize",
                    what: format!("'meshopt:BITS' needs BITS in 4..16, got {m:?}"),
                }),
            },
            Some(other) => Err(CoreError::InvalidArgument {
                arg: "quantize",
                what: format!("must be None, 'int16' or 'int8', got {other:?}"),
            }),
        }
    }

    /// `q` as the file will hold it: each component rounded to `c / (2^(b−1) − 1)`, decoded
    /// and renormalised; repeated until rounding the renormalised value gives the same
    /// integers (usually at once), so that writing the result again changes nothing.
    pub fn apply(self, q: Quat) -> Quat {
        if let Quantize::Meshopt(b) = self {
            use crate::codec::meshopt::quaternion_round_trip as filter;
            let dec = |c: [i16; 4]| quat::normalize(c.map(|x| (x as f64 / 32767.0).max(-1.0)));
            let mut c = filter(q, b);
            for _ in 0..6 {
                let n = filter(dec(c), b);
                if n == c {
                    break;
                }
                c = n;
            }
            return dec(c);
        }
        let Quantize::Bits(b) = self else { return q };
        let m = ((1u64 << (b - 1)) - 1) as f64;
        let enc = |v: Quat| -> [f64; 4] { v.map(|x| (x * m).round().clamp(-m, m)) };
        let dec = |c: [f64; 4]| -> Quat { quat::normalize(c.map(|x| (x / m).max(-1.0))) };
        let mut c = enc(q);
        for _ in 0..6 {
            let n = enc(dec(c));
            if n == c {
                break;
            }
            c = n;
        }
        dec(c)
    }

    /// [`Quantize::apply`] to every rotation of `q`, into `out` (same length).
    pub fn apply_into(self, out: &mut [Quat], q: &[Quat]) -> Result<()> {
        crate::batch::check_len("out", out, q.len())?;
        for (o, r) in out.iter_mut().zip(q) {
            *o = self.apply(*r);
        }
        Ok(())
    }
}

/// What [`reduce`] does with one channel (per joint and path).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// No channel: the rest value (the reference holds it).
    Rest,
    /// Kept as it is (a constant or a step channel); a rotation is quantised.
    Keep,
    /// Reduced.
    Reduce,
}

impl Role {
    /// The role of code 0 (rest), 1 (keep) or 2 (reduce): the binding's encoding.
    pub fn from_code(code: i64) -> Result<Role> {
        match code {
            0 => Ok(Role::Rest),
            1 => Ok(Role::Keep),
            2 => Ok(Role::Reduce),
            _ => Err(CoreError::InvalidArgument {
                arg: "roles",
                what: format!("must be 0 (rest), 1 (keep) or 2 (reduce), got {code}"),
            }),
        }
    }
}

/// One reduced channel: its joint, path (0 rotation, 1 translation, 2 scale), the grid frames
/// kept as keys and their values (translations / scales use the first three components).
#[derive(Clone, Debug)]
pub struct Channel {
    pub joint: usize,
    pub path: usize,
    pub keys: Vec<usize>,
    pub values: Vec<[f64; 4]>,
    /// `Some`: a glTF CUBICSPLINE channel ([`Settings::cubic`]), the in- and out-tangents of
    /// each key; `None`: linear (slerp for rotations).
    pub tangents: Option<Tangents>,
}

/// What [`reduce`] returns: the channels (in joint, then path order), the final error per
/// frame and joint (`F·J`), and the FK rounds it took.
#[derive(Clone, Debug)]
pub struct Reduced {
    pub channels: Vec<Channel>,
    pub errors: Vec<f64>,
    pub rounds: usize,
}

/// The settings of [`reduce`].
#[derive(Clone, Debug)]
pub struct Settings {
    /// Shell distance (object-space units).
    pub shell: f64,
    /// Tolerance per joint (object-space units), on the joint's four vertices.
    pub tolerances: Vec<f64>,
    /// Refit key values by least squares: with `prune`, the two neighbours of each key the
    /// pruning pass tries to remove; without, in the rounds' greedy selection (fitted segment
    /// ends, then the keys of each channel all together).
    pub refit: bool,
    /// How rotation keys are stored.
    pub quantize: Quantize,
    /// Initial budget multiplier (1: each channel may use its whole chain's tolerance).
    pub start: f64,
    /// FK verification rounds before the chains still over keep every frame (0: the first
    /// selection, unverified; [`MAX_ROUNDS`] is the default).
    pub max_rounds: usize,
    /// Measure a rotation channel's error by its lever arms (the displacement of each subtree
    /// vertex, direction included) instead of its angle times the longest arm.
    pub levers: bool,
    /// FK rounds that tighten budgets and solve the channels again; later rounds (up to
    /// `max_rounds`) repair locally instead, by a key at the worst frame (`split_worst`).
    pub full_rounds: usize,
    /// After the rounds, write a channel as glTF CUBICSPLINE where that keeps fewer keys
    /// within the same bound (see `cubic.rs`). Opt-in: a cubic key stores three values (in-
    /// tangent, value, out-tangent), so fewer keys may still mean more bytes.
    pub cubic: bool,
    /// After the rounds converge (no joint over), remove the keys whose removal keeps every
    /// joint of the channel's subtree within its tolerance ([`prune`](prune::prune)).
    pub prune: bool,
    /// How each joint's rotation channel is stored, per joint (empty: [`Settings::quantize`]
    /// for every joint): a channel kept at every frame ([`Role::Keep`], stored densely) or
    /// reduced, at its own bit depth (`slerp.keyframes.storage`), is measured and its keys
    /// chosen as the file holds it.
    pub kept: Vec<Quantize>,
}

impl Settings {
    /// How joint `j`'s rotation keys are stored ([`Settings::kept`], else
    /// [`Settings::quantize`]).
    pub fn quantize_of(&self, j: usize) -> Quantize {
        self.kept.get(j).copied().unwrap_or(self.quantize)
    }
}

/// The candidate pose that the passes after the rounds update (prune, cubic), with its world
/// matrices (`F·J`, frame major).
pub(super) struct Candidate<'a> {
    pub(super) rotations: &'a mut [Quat],
    pub(super) translations: &'a mut [[f64; 3]],
    pub(super) scales: &'a mut [[f64; 3]],
    pub(super) world: &'a mut [[f64; 16]],
}

/// The value of joint-sample `i` of a pose for `path` (0 rotation, 1 translation, 2 scale;
/// translations and scales in the first three components).
#[inline]
pub(super) fn pose_value(pose: PoseRef<'_>, path: usize, i: usize) -> [f64; 4] {
    match path {
        0 => pose.rotations[i],
        1 => {
            let t = pose.translations[i];
            [t[0], t[1], t[2], 0.0]
        }
        _ => {
            let s = pose.scales[i];
            [s[0], s[1], s[2], 0.0]
        }
    }
}

impl Candidate<'_> {
    pub(super) fn pose(&self) -> PoseRef<'_> {
        PoseRef {
            rotations: self.rotations,
            translations: self.translations,
            scales: self.scales,
        }
    }

    /// The value of joint-sample `i` for `path`.
    fn value_at(&self, path: usize, i: usize) -> [f64; 4] {
        pose_value(self.pose(), path, i)
    }

    /// Set joint-sample `i` for `path`.
    fn set_at(&mut self, path: usize, i: usize, v: [f64; 4]) {
        match path {
            0 => self.rotations[i] = v,
            1 => self.translations[i] = v3(v),
            _ => self.scales[i] = v3(v),
        }
    }

    /// Joint `j`'s channel `path` at `frames` frames (`nj` joints).
    pub(super) fn channel(&self, nj: usize, j: usize, path: usize, frames: usize) -> Vec<[f64; 4]> {
        (0..frames)
            .map(|f| self.value_at(path, f * nj + j))
            .collect()
    }

    /// Set joint `j`'s channel `path` to `v`, one value a frame.
    pub(super) fn set_channel(&mut self, nj: usize, j: usize, path: usize, v: &[[f64; 4]]) {
        for (f, g) in v.iter().enumerate() {
            self.set_at(path, f * nj + j, *g);
        }
    }

    /// The world matrices of the candidate by a full FK, and its errors against `wm`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn measure(
        &mut self,
        skeleton: &Skeleton,
        wm: &[[f64; 16]],
        shell: f64,
        wr: &mut [Quat],
        wp: &mut [[f64; 3]],
        errors: &mut [f64],
    ) -> Result<()> {
        forward_kinematics_into(
            skeleton,
            self.rotations,
            self.translations,
            self.scales,
            wr,
            wp,
            Some(self.world),
        )?;
        errors_from(wm, self.world, shell, errors);
        Ok(())
    }
}

/// A channel's samples on the grid and its base budget per frame.
pub(super) struct Work {
    pub(super) joint: usize,
    pub(super) path: usize,
    pub(super) samples: Vec<[f64; 4]>,
    pub(super) base: Vec<f64>,
    pub(super) mult: Vec<f64>,
    pub(super) keys: Vec<usize>,
    pub(super) values: Vec<[f64; 4]>,
    pub(super) dirty: bool,
    pub(super) exact: bool,
    /// Keys patched in place by [`split_worst`] (no new solve this round).
    pub(super) patched: bool,
    pub(super) levers: Levers,
}

/// Reduce the channels whose role is [`Role::Reduce`] (see the module docs). `times` (F,
/// strictly increasing) is the grid, `reference` the pose at those times (`F·J`), `roles` per
/// joint (rotation, translation, scale).
pub fn reduce(
    skeleton: &Skeleton,
    times: &[f64],
    reference: PoseRef<'_>,
    roles: &[[Role; 3]],
    settings: &Settings,
) -> Result<Reduced> {
    let nj = skeleton.len();
    let frames = times.len();
    check_shell(settings.shell)?;
    crate::batch::check_len("roles", roles, nj)?;
    crate::batch::check_len("tolerances", &settings.tolerances, nj)?;
    crate::batch::check_finite("times", times)?;
    if let Some(i) = (1..frames).find(|&i| !(times[i] > times[i - 1])) {
        return Err(CoreError::Times {
            arg: "times",
            index: i,
            what: "is not after the one before: the grid must be strictly increasing".into(),
        });
    }
    if let Some(j) = settings
        .tolerances
        .iter()
        .position(|t| !(t.is_finite() && *t >= 0.0))
    {
        return Err(CoreError::InvalidArgument {
            arg: "tolerances",
            what: format!("of {} must be finite and >= 0", skeleton.describe(j)),
        });
    }
    if !(settings.start > 0.0 && settings.start.is_finite()) {
        return Err(CoreError::InvalidArgument {
            arg: "start",
            what: format!("must be finite and > 0, got {}", settings.start),
        });
    }
    let n = frames * nj;
    crate::batch::check_len("reference.rotations", reference.rotations, n)?;
    crate::batch::check_len("reference.translations", reference.translations, n)?;
    crate::batch::check_len("reference.scales", reference.scales, n)?;
    if frames == 0 {
        return Ok(Reduced {
            channels: Vec::new(),
            errors: Vec::new(),
            rounds: 0,
        });
    }
    // the grid frames, then the left side of each frame where a kept channel changes
    let twins = Twins::find(roles, reference, frames);
    let ext;
    let pose = if twins.is_empty() {
        reference
    } else {
        ext = twins.extend(roles, reference);
        PoseRef {
            rotations: &ext.0,
            translations: &ext.1,
            scales: &ext.2,
        }
    };
    let all = frames + twins.of.len();
    let wm = world(skeleton, pose)?;
    let subs = subtrees(skeleton);
    let sample = |j: usize, path: usize| -> Vec<[f64; 4]> {
        (0..frames)
            .map(|f| pose_value(reference, path, f * nj + j))
            .collect()
    };
    let todo: Vec<(usize, usize)> = roles
        .iter()
        .enumerate()
        .flat_map(|(j, r)| {
            (0..3)
                .filter(move |&p| r[p] == Role::Reduce)
                .map(move |p| (j, p))
        })
        .collect();
    let lever_joints: Vec<Option<usize>> = todo
        .iter()
        .map(|&(j, path)| (path == 0 && settings.levers).then_some(j))
        .collect();
    let all_levers = rotation_levers_of(skeleton, all, &wm, settings, &subs, &lever_joints);
    let mut work: Vec<Work> = todo
        .par_iter()
        .zip(all_levers)
        .map(|(&(j, path), levers)| {
            let levers = levers.map(|a| twins.fold_arms(a));
            let base = if levers.is_some() {
                vec![1.0; frames]
            } else {
                twins.fold_min(base_budgets(
                    skeleton,
                    all,
                    pose.scales,
                    &wm,
                    settings,
                    &subs,
                    j,
                    path,
                ))
            };
            Work {
                joint: j,
                path,
                samples: sample(j, path),
                base,
                mult: vec![settings.start; frames],
                keys: Vec::new(),
                values: Vec::new(),
                dirty: true,
                exact: false,
                patched: false,
                levers,
            }
        })
        .collect();
    // the candidate pose: reference, with kept rotation channels quantised
    let mut cand_r = pose.rotations.to_vec();
    if !settings.kept.is_empty() {
        crate::batch::check_len("kept", &settings.kept, nj)?;
    }
    for (j, r) in roles.iter().enumerate() {
        let q = settings.quantize_of(j);
        if r[0] == Role::Keep && q != Quantize::None {
            for f in 0..all {
                cand_r[f * nj + j] = q.apply(cand_r[f * nj + j]);
            }
        }
    }
    let cand = (cand_r, pose.translations.to_vec(), pose.scales.to_vec());
    let mut metric = ShellMetric::new(skeleton, times, settings, wm, subs, &work, cand, twins);
    let rounds = Rounds {
        max_rounds: settings.max_rounds,
        full_rounds: settings.full_rounds,
        passes: if settings.prune { PRUNINGS } else { 0 },
        measured_segments: false,
    };
    let rounds = engine::run(&mut metric, &mut work, rounds)?;
    // CUBICSPLINE where it keeps fewer keys (after the other passes on the linear keys); the
    // engine's last measure is of the final linear keys (its world matrices the pass's start)
    let mut tangents: Vec<Option<Tangents>> = (0..work.len()).map(|_| None).collect();
    if settings.cubic {
        tangents = metric.cubic(reference, &mut work)?;
        // the errors returned: a full FK of the final candidate
        if tangents.iter().any(Option::is_some) {
            metric.measure_errors()?;
        }
    }
    Ok(Reduced {
        channels: work
            .into_iter()
            .zip(tangents)
            .map(|(w, tangents)| Channel {
                joint: w.joint,
                path: w.path,
                keys: w.keys,
                values: w.values,
                tangents,
            })
            .collect(),
        errors: metric.grid_errors(),
        rounds,
    })
}

/// What the reduction's tests share: two small skeletons with moving poses, and settings.
#[cfg(test)]
pub(super) mod fixtures {
    use super::*;

    /// A pose of `F·J` joint-samples, frame major: rotations, translations, scales.
    pub(crate) type Pose = (Vec<Quat>, Vec<[f64; 3]>, Vec<[f64; 3]>);

    /// The settings the tests start from (override fields with `..settings(...)`).
    pub(crate) fn settings(shell: f64, tolerances: Vec<f64>) -> Settings {
        Settings {
            shell,
            tolerances,
            refit: true,
            quantize: Quantize::None,
            start: 1.0,
            max_rounds: MAX_ROUNDS,
            levers: true,
            full_rounds: FULL_ROUNDS,
            cubic: false,
            prune: true,
            kept: Vec::new(),
        }
    }

    /// A chain a - b - c, bones of length 1 along x.
    pub(crate) fn chain3() -> Skeleton {
        Skeleton::new(
            vec!["a".into(), "b".into(), "c".into()],
            &[-1, 0, 1],
            Some(&[[0.0; 3], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]),
            None,
            None,
        )
        .unwrap()
    }

    /// The chain's motion at `times`: joint j turns by `rotation(sin(x (1 + j)) · 0.8)`, the
    /// root also moves (its translation), the other joints keep their rest translation.
    pub(crate) fn chain_pose(times: &[f64], rotation: impl Fn(f64) -> Quat) -> Pose {
        let (mut r, mut t, mut s) = (Vec::new(), Vec::new(), Vec::new());
        for &x in times {
            for j in 0..3 {
                r.push(rotation((x * (1.0 + j as f64)).sin() * 0.8));
                t.push(if j == 0 {
                    [x, 0.1 * (3.0 * x).sin(), 0.0]
                } else {
                    [1.0, 0.0, 0.0]
                });
                s.push([1.0; 3]);
            }
        }
        (r, t, s)
    }

    /// The chain's roles: every rotation reduced, and the root's translation.
    pub(crate) const CHAIN_ROLES: [[Role; 3]; 3] = [
        [Role::Reduce, Role::Reduce, Role::Rest],
        [Role::Reduce, Role::Rest, Role::Rest],
        [Role::Reduce, Role::Rest, Role::Rest],
    ];

    /// a - b - c with a branch b - d, and a pose at `frames` frames with non-uniform scales.
    pub(crate) fn branch4(frames: usize) -> (Skeleton, Pose) {
        let sk = Skeleton::new(
            vec!["a".into(), "b".into(), "c".into(), "d".into()],
            &[-1, 0, 1, 1],
            Some(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
            None,
            None,
        )
        .unwrap();
        let (mut r, mut t, mut s) = (Vec::new(), Vec::new(), Vec::new());
        for f in 0..frames {
            for j in 0..4 {
                let a = 0.3 * (f + 2 * j) as f64;
                r.push(quat::normalize([a.sin(), 0.2, a.cos() * 0.5, 1.0]));
                t.push([0.5 + j as f64, 0.1 * f as f64, 0.0]);
                s.push([1.0, 1.0 + 0.1 * j as f64, 0.9]);
            }
        }
        (sk, (r, t, s))
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::*;
    use super::*;

    #[test]
    fn quantize_is_idempotent() {
        let q = quat::normalize([0.3, -0.2, 0.7, 0.5]);
        let a = Quantize::Bits(16).apply(q);
        assert_eq!(Quantize::Bits(16).apply(a), a);
        assert!(quat::angle_between(a, q) < 1e-4);
    }

    #[test]
    fn meshopt_quantize_is_what_the_filter_stores_and_idempotent() {
        for k in 0..200 {
            let x = k as f64 * 0.731;
            let q = quat::normalize([x.sin(), (1.7 * x).cos(), 0.3 - (0.4 * x).sin(), x.cos()]);
            for bits in [16, 12, 8] {
                let a = Quantize::Meshopt(bits).apply(q);
                let step = 1.0 / ((1u32 << (bits - 1)) - 1) as f64;
                // the filter's decode of `a` is `a` itself (what a reader gets, normalised),
                // except where two largest components tie and the filter's choice between
                // them alternates (seen at 8 bits): then within a step
                let c = crate::codec::meshopt::quaternion_round_trip(a, bits);
                let d = quat::normalize(c.map(|x| x as f64 / 32767.0));
                if bits >= 12 {
                    assert_eq!(d, a, "k {k} bits {bits}");
                    assert_eq!(Quantize::Meshopt(bits).apply(a), a, "k {k} bits {bits}");
                } else {
                    assert!(quat::angle_between(d, a) < 2.0 * step, "k {k} bits {bits}");
                }
                assert!(quat::angle_between(a, q) < 4.0 * step, "k {k} bits {bits}");
            }
        }
        assert!(Quantize::parse(Some("meshopt:3")).is_err());
        assert_eq!(
            Quantize::parse(Some("meshopt:14")).unwrap(),
            Quantize::Meshopt(14)
        );
    }

    #[test]
    fn both_sides_of_a_step_stay_within_tolerance() {
        // a - b - c: a turns about a moving axis (reduced), b is a step below it (kept) that
        // turns c's bone by a large angle every 7 frames. Just before a switch b still holds
        // its previous turn while a is already at the frame: a pose no grid frame holds, in
        // which a's error moves c another way. Those left sides are checked by FK here
        // (without the twin frames the worst of them is 1.34 times the tolerance).
        let sk = chain3();
        let frames = 150;
        let times: Vec<f64> = (0..frames).map(|f| f as f64 / 30.0).collect();
        let (mut r, t, s) = chain_pose(&times, |a| {
            quat::exp([0.8 * (2.0 * a).sin(), 0.6 * (3.0 * a).cos(), 0.4 * a, 0.0])
        });
        for f in 0..frames {
            let k = (f / 7) as f64;
            let v = [
                1.5 * (1.7 * k).sin(),
                1.5 * (2.3 * k).cos(),
                1.2 * (0.9 * k).sin(),
            ];
            r[f * 3 + 1] = quat::exp([v[0], v[1], v[2], 0.0]);
        }
        let pose = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let roles = [
            [Role::Reduce, Role::Rest, Role::Rest],
            [Role::Keep, Role::Rest, Role::Rest],
            [Role::Reduce, Role::Rest, Role::Rest],
        ];
        for quantize in [Quantize::None, Quantize::Bits(16)] {
            let settings = Settings {
                quantize,
                ..settings(0.1, vec![0.005; 3])
            };
            let out = reduce(&sk, &times, pose, &roles, &settings).unwrap();
            let mut cr = r.clone();
            for c in &out.channels {
                for (f, g) in play(c.path, &times, &c.keys, &c.values)
                    .into_iter()
                    .enumerate()
                {
                    cr[f * 3 + c.joint] = g;
                }
            }
            for f in 0..frames {
                cr[f * 3 + 1] = quantize.apply(r[f * 3 + 1]);
            }
            // the left side of every switch: b from the frame before
            let (mut lr, mut lc) = (Vec::new(), Vec::new());
            let mut switches = 0;
            for k in (1..frames).filter(|&k| r[k * 3 + 1] != r[(k - 1) * 3 + 1]) {
                switches += 1;
                for j in 0..3 {
                    let f = if j == 1 { k - 1 } else { k };
                    lr.push(r[f * 3 + j]);
                    lc.push(cr[f * 3 + j]);
                }
            }
            assert_eq!(switches, 21);
            let n = lr.len();
            let (lt, ls) = (t[..n].to_vec(), s[..n].to_vec());
            let left = |rot: &[Quat]| -> Vec<f64> {
                let mut e = vec![0.0; n];
                let a = PoseRef {
                    rotations: &lr,
                    translations: &lt,
                    scales: &ls,
                };
                let b = PoseRef {
                    rotations: rot,
                    ..a
                };
                shell_errors_into(&sk, a, b, 0.1, &mut e).unwrap();
                e
            };
            let e = left(&lc);
            let worst = e.iter().fold(0.0f64, |a, &b| a.max(b));
            assert!(worst <= 0.005, "{quantize:?}: {worst}");
            assert!(worst > 0.001, "the left sides are a real test: {worst}");
            // the errors returned hold both sides of each frame
            assert!(out.errors.iter().all(|&x| x <= 0.005));
        }
    }

    #[test]
    fn reduced_chain_stays_within_tolerance() {
        let sk = chain3();
        let frames = 200;
        let times: Vec<f64> = (0..frames).map(|f| f as f64 / 60.0).collect();
        let (r, t, s) = chain_pose(&times, |a| [0.0, 0.0, (a / 2.0).sin(), (a / 2.0).cos()]);
        let pose = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        for (refit, full_rounds) in [(false, FULL_ROUNDS), (true, FULL_ROUNDS), (true, 0)] {
            let settings = Settings {
                refit,
                full_rounds,
                ..settings(0.1, vec![0.01; 3])
            };
            let out = reduce(&sk, &times, pose, &CHAIN_ROLES, &settings).unwrap();
            assert!(out.errors.iter().all(|&e| e <= 0.01));
            // measured again, from the keys, by the public metric
            let (mut cr, mut ct) = (r.clone(), t.clone());
            for c in &out.channels {
                let got = play(c.path, &times, &c.keys, &c.values);
                for (f, g) in got.into_iter().enumerate() {
                    match c.path {
                        0 => cr[f * 3 + c.joint] = g,
                        _ => ct[f * 3 + c.joint] = v3(g),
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
            assert!(e.iter().all(|&v| v <= 0.01 + 1e-12));
            let kept: usize = out.channels.iter().map(|c| c.keys.len()).sum();
            assert!(kept < 4 * frames);
        }
    }

    #[test]
    fn each_joints_own_storage_holds_its_reduced_keys_and_the_bound() {
        // per joint: a reduced rotation channel's keys are what its own storage holds (a
        // joint at 10 filter bits, one at 16, one at int16), and the bound holds as stored
        let sk = chain3();
        let frames = 200;
        let times: Vec<f64> = (0..frames).map(|f| f as f64 / 60.0).collect();
        let (r, t, s) = chain_pose(&times, |a| [0.0, 0.0, (a / 2.0).sin(), (a / 2.0).cos()]);
        let pose = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let own = vec![
            Quantize::Meshopt(10),
            Quantize::Meshopt(16),
            Quantize::Bits(16),
        ];
        let settings = Settings {
            kept: own.clone(),
            ..settings(0.1, vec![0.01; 3])
        };
        let out = reduce(&sk, &times, pose, &CHAIN_ROLES, &settings).unwrap();
        assert!(out.errors.iter().all(|&e| e <= 0.01));
        let (mut cr, mut ct) = (r.clone(), t.clone());
        let mut seen = 0;
        for c in &out.channels {
            if c.path == 0 {
                seen += 1;
                assert_eq!(settings.quantize_of(c.joint), own[c.joint]);
                let held = c.values.iter().all(|v| own[c.joint].apply(*v) == *v);
                assert!(held, "joint {}", c.joint);
            }
            for (f, g) in play(c.path, &times, &c.keys, &c.values)
                .into_iter()
                .enumerate()
            {
                match c.path {
                    0 => cr[f * 3 + c.joint] = g,
                    _ => ct[f * 3 + c.joint] = v3(g),
                }
            }
        }
        assert!(seen >= 2);
        let cand = PoseRef {
            rotations: &cr,
            translations: &ct,
            scales: &s,
        };
        let mut e = vec![0.0; 3 * frames];
        shell_errors_into(&sk, pose, cand, 0.1, &mut e).unwrap();
        assert!(e.iter().all(|&v| v <= 0.01 + 1e-12));
    }
}
