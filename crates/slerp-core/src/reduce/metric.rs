//! The object-space metric: world matrices, shell vertices and errors, and the budgets and
//! lever arms of a channel from its subtree.

use super::*;

/// World matrices (row-major 4×4) of every joint-sample of `pose`.
pub(super) fn world(skeleton: &Skeleton, pose: PoseRef<'_>) -> Result<Vec<[f64; 16]>> {
    let n = pose.rotations.len();
    let mut wr = vec![[0.0; 4]; n];
    let mut wp = vec![[0.0; 3]; n];
    let mut wm = vec![[0.0; 16]; n];
    forward_kinematics_into(
        skeleton,
        pose.rotations,
        pose.translations,
        pose.scales,
        &mut wr,
        &mut wp,
        Some(&mut wm),
    )?;
    Ok(wm)
}

#[inline(always)]
pub(super) fn vertex(m: &[f64; 16], shell: f64, k: usize) -> [f64; 3] {
    if k == 0 {
        [m[3], m[7], m[11]]
    } else {
        let c = k - 1;
        [
            m[3] + shell * m[c],
            m[7] + shell * m[4 + c],
            m[11] + shell * m[8 + c],
        ]
    }
}

#[inline(always)]
pub(super) fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

pub(super) fn errors_from(
    reference: &[[f64; 16]],
    candidate: &[[f64; 16]],
    shell: f64,
    out: &mut [f64],
) {
    for ((o, a), b) in out.iter_mut().zip(reference).zip(candidate) {
        let mut e: f64 = 0.0;
        for k in 0..4 {
            e = e.max(dist(vertex(a, shell, k), vertex(b, shell, k)));
        }
        *o = e;
    }
}

pub(super) fn check_shell(shell: f64) -> Result<()> {
    if !(shell.is_finite() && shell >= 0.0) {
        return Err(CoreError::InvalidArgument {
            arg: "shell",
            what: format!("must be finite and >= 0, got {shell}"),
        });
    }
    Ok(())
}

/// Per joint-sample (`F·J`, frame major), the largest distance between the candidate's and the
/// reference's object-space vertices (the joint's position and its three shell vertices at
/// `shell` along its local axes), both posed by [`forward_kinematics_into`] on `skeleton`.
pub fn shell_errors_into(
    skeleton: &Skeleton,
    reference: PoseRef<'_>,
    candidate: PoseRef<'_>,
    shell: f64,
    out: &mut [f64],
) -> Result<()> {
    check_shell(shell)?;
    let n = reference.rotations.len();
    crate::batch::check_len("candidate.rotations", candidate.rotations, n)?;
    crate::batch::check_len("errors", out, n)?;
    let nj = skeleton.len();
    let whole = |p: PoseRef<'_>| p.translations.len() == n && p.scales.len() == n;
    if nj > 0
        && n.is_multiple_of(nj)
        && whole(reference)
        && whole(candidate)
        && shell_errors_chunked(skeleton, reference, candidate, shell, out).is_ok()
    {
        return Ok(());
    }
    // a bad input: forward kinematics of the whole arrays names it (item `f·J + j`)
    let a = world(skeleton, reference)?;
    let b = world(skeleton, candidate)?;
    errors_from(&a, &b, shell, out);
    Ok(())
}

/// Frames posed at a time by [`shell_errors_chunked`].
const ERROR_FRAMES: usize = 64;

/// [`shell_errors_into`] on valid inputs (every length `n`, a multiple of the joints), in
/// chunks of [`ERROR_FRAMES`] frames: each chunk's world matrices live in a buffer of its
/// thread's, so no `F·J` array of matrices is made (two of 11 MB on CMU 01_01, three calls
/// per clip). The same arithmetic per frame, so the same errors. Split into one contiguous
/// run of frames per thread ([`crate::par::threads`]); an error (a bad input) is left to the
/// caller to name.
fn shell_errors_chunked(
    skeleton: &Skeleton,
    reference: PoseRef<'_>,
    candidate: PoseRef<'_>,
    shell: f64,
    out: &mut [f64],
) -> Result<()> {
    let nj = skeleton.len();
    let frames = out.len() / nj;
    let run = |f0: usize, out: &mut [f64]| -> Result<()> {
        let m = ERROR_FRAMES.min(out.len() / nj) * nj;
        let (mut wr, mut wp) = (vec![[0.0; 4]; m], vec![[0.0; 3]; m]);
        let (mut a, mut b) = (vec![[0.0; 16]; m], vec![[0.0; 16]; m]);
        for (c, o) in out.chunks_mut(m.max(1)).enumerate() {
            let i0 = f0 * nj + c * m;
            let r = i0..i0 + o.len();
            for (pose, w) in [(reference, &mut a), (candidate, &mut b)] {
                forward_kinematics_into(
                    skeleton,
                    &pose.rotations[r.clone()],
                    &pose.translations[r.clone()],
                    &pose.scales[r.clone()],
                    &mut wr[..o.len()],
                    &mut wp[..o.len()],
                    Some(&mut w[..o.len()]),
                )?;
            }
            errors_from(&a[..o.len()], &b[..o.len()], shell, o);
        }
        Ok(())
    };
    let th = crate::par::threads();
    if th <= 1 || out.len() < crate::par::MIN_PARALLEL {
        return run(0, out);
    }
    let per = frames.div_ceil(th);
    out.par_chunks_mut(per * nj)
        .enumerate()
        .try_for_each(|(k, o)| run(k * per, o))
}

/// Subtree members of every joint (itself first).
pub(super) fn subtrees(skeleton: &Skeleton) -> Vec<Vec<usize>> {
    let nj = skeleton.len();
    let mut sub: Vec<Vec<usize>> = (0..nj).map(|j| vec![j]).collect();
    for j in (0..nj).rev() {
        if let Some(p) = skeleton.parents()[j] {
            let mine = sub[j].clone();
            sub[p].extend(mine);
        }
    }
    sub
}

/// Joints on the chain from the root to `j` (itself included).
pub(super) fn chain(skeleton: &Skeleton, j: usize) -> Vec<usize> {
    let mut out = vec![j];
    let mut k = j;
    while let Some(p) = skeleton.parents()[k] {
        out.push(p);
        k = p;
    }
    out
}

/// Lever arms of a rotation channel per frame: the offsets from the joint to the vertices of
/// its subtree, in its parent's frame, divided by each vertex's tolerance (see
/// [`levers_at`]), **longest first** (`local_error` stops at the first arm too short to
/// matter). `None` for translations and scales.
pub(super) type Levers = Option<Arms>;

/// Frames per block of [`Arms`] (each block is made by one task).
const ARM_BLOCK: usize = 128;

/// The lever arms of one channel, frame by frame, in blocks of [`ARM_BLOCK`] frames: frame
/// `f`'s are `arms[f]` (a slice, longest first).
#[derive(Clone, Debug, Default)]
pub(crate) struct Arms {
    blocks: Vec<ArmBlock>,
}

/// The arms of consecutive frames in one buffer.
#[derive(Clone, Debug, Default)]
pub(crate) struct ArmBlock {
    data: Vec<[f64; 3]>,
    /// `data[start[i]..start[i + 1]]` are the block's frame `i`'s (one more entry than frames).
    start: Vec<usize>,
}

impl ArmBlock {
    fn with_capacity(frames: usize) -> ArmBlock {
        let mut start = Vec::with_capacity(frames + 1);
        start.push(0);
        ArmBlock {
            data: Vec::with_capacity(frames * LEVERS),
            start,
        }
    }
}

impl Arms {
    /// The arms of `frames` frames: `arms_of(f, out)` appends frame `f`'s to `out` (empty),
    /// longest first.
    pub(super) fn from_fn(
        frames: usize,
        mut arms_of: impl FnMut(usize, &mut Vec<[f64; 3]>),
    ) -> Arms {
        let mut blocks = Vec::with_capacity(frames.div_ceil(ARM_BLOCK));
        let mut buf = Vec::new();
        for f0 in (0..frames).step_by(ARM_BLOCK) {
            let f1 = (f0 + ARM_BLOCK).min(frames);
            let mut b = ArmBlock::with_capacity(f1 - f0);
            for f in f0..f1 {
                buf.clear();
                arms_of(f, &mut buf);
                b.data.extend_from_slice(&buf);
                b.start.push(b.data.len());
            }
            blocks.push(b);
        }
        Arms { blocks }
    }

    /// The arms of frame by frame lists (the tests' form).
    #[cfg(test)]
    pub(super) fn from_frames(frames: Vec<Vec<[f64; 3]>>) -> Arms {
        let mut blocks = Vec::new();
        for chunk in frames.chunks(ARM_BLOCK) {
            let mut b = ArmBlock::with_capacity(chunk.len());
            for f in chunk {
                b.data.extend(f);
                b.start.push(b.data.len());
            }
            blocks.push(b);
        }
        Arms { blocks }
    }

    /// Per frame, in frame order, the squared length of its longest arm (its first; 0 for a
    /// frame without arms).
    pub(super) fn longest_squared(&self) -> impl Iterator<Item = f64> + '_ {
        self.blocks.iter().flat_map(|b| {
            b.start.windows(2).map(move |w| {
                b.data[w[0]..w[1]]
                    .first()
                    .map_or(0.0, |v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            })
        })
    }
}

impl std::ops::Index<usize> for Arms {
    type Output = [[f64; 3]];

    #[inline(always)]
    fn index(&self, f: usize) -> &[[f64; 3]] {
        let b = &self.blocks[f / ARM_BLOCK];
        let i = f % ARM_BLOCK;
        &b.data[b.start[i]..b.start[i + 1]]
    }
}

/// Most lever arms kept per frame (the longest: the others are checked by the FK pass).
pub(super) const LEVERS: usize = 24;

pub(super) fn inverse3(a: &[f64; 9]) -> Option<[f64; 9]> {
    let det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6])
        + a[2] * (a[3] * a[7] - a[4] * a[6]);
    if !(det.abs() > 1e-300 && det.is_finite()) {
        return None;
    }
    let c = [
        a[4] * a[8] - a[5] * a[7],
        a[2] * a[7] - a[1] * a[8],
        a[1] * a[5] - a[2] * a[4],
        a[5] * a[6] - a[3] * a[8],
        a[0] * a[8] - a[2] * a[6],
        a[2] * a[3] - a[0] * a[5],
        a[3] * a[7] - a[4] * a[6],
        a[1] * a[6] - a[0] * a[7],
        a[0] * a[4] - a[1] * a[3],
    ];
    Some(c.map(|v| v / det))
}

/// The lever arms ([`levers_at`], per frame) of each joint of `joints` (`None` entries stay
/// `None`), computed frame by frame for all of them (each frame's world matrices are read
/// once, from cache), over chunks of frames in parallel.
pub(super) fn rotation_levers_of(
    skeleton: &Skeleton,
    frames: usize,
    wm: &[[f64; 16]],
    settings: &Settings,
    subs: &[Vec<usize>],
    joints: &[Option<usize>],
) -> Vec<Levers> {
    let chunks: Vec<usize> = (0..frames.div_ceil(ARM_BLOCK)).collect();
    let parts: Vec<Vec<Option<ArmBlock>>> = chunks
        .par_iter()
        .map(|&c| {
            let (f0, f1) = (c * ARM_BLOCK, ((c + 1) * ARM_BLOCK).min(frames));
            let mut out: Vec<Option<ArmBlock>> = joints
                .iter()
                .map(|j| j.map(|_| ArmBlock::with_capacity(f1 - f0)))
                .collect();
            let mut scratch = LeverScratch::default();
            for f in f0..f1 {
                for (o, j) in out.iter_mut().zip(joints) {
                    let (Some(v), Some(j)) = (o.as_mut(), j) else {
                        continue;
                    };
                    if !levers_at(skeleton, wm, settings, &subs[*j], *j, f, &mut scratch, v) {
                        *o = None;
                    }
                }
            }
            out
        })
        .collect();
    // each channel's blocks in frame order (moved, not copied)
    let mut out: Vec<Levers> = joints.iter().map(|j| j.map(|_| Arms::default())).collect();
    for part in parts {
        for (o, p) in out.iter_mut().zip(part) {
            match (o.as_mut(), p) {
                (Some(v), Some(p)) => v.blocks.push(p),
                _ => *o = None,
            }
        }
    }
    out
}

/// The buffers [`levers_at`] reuses: every arm with its length, and an order of them.
#[derive(Default)]
struct LeverScratch {
    arms: Vec<([f64; 3], f64)>,
    idx: Vec<(usize, f64)>,
}

/// The lever arms of joint `j`'s rotation (subtree `sub`) at frame `f`: for every vertex of
/// its subtree (each joint's position and shell vertices), `σ · A⁻¹ (v − x_j) / tol` with `A`
/// the parent's world linear part (identity for a root) and `σ` its largest axis scale, so
/// that a local rotation error `E` moves that vertex by at most `tol · |(E − I) w|`; the
/// longest [`LEVERS`] (and those at least half as long as the longest), longest first,
/// appended to `out` as its next frame. False (and nothing appended) when a parent's
/// transform is singular. `arms` and `idx` are scratch.
#[allow(clippy::too_many_arguments)]
fn levers_at(
    skeleton: &Skeleton,
    wm: &[[f64; 16]],
    settings: &Settings,
    sub: &[usize],
    j: usize,
    f: usize,
    scratch: &mut LeverScratch,
    out: &mut ArmBlock,
) -> bool {
    let LeverScratch { arms, idx } = scratch;
    let nj = skeleton.len();
    let shell = settings.shell;
    let base = f * nj;
    let (inv, sigma) = match skeleton.parents()[j] {
        None => ([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], 1.0),
        Some(p) => {
            let m = &wm[base + p];
            let a = [m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]];
            let sigma = (0..3)
                .map(|c| (a[c] * a[c] + a[3 + c] * a[3 + c] + a[6 + c] * a[6 + c]).sqrt())
                .fold(0.0, f64::max);
            let Some(inv) = inverse3(&a) else {
                return false;
            };
            (inv, sigma)
        }
    };
    let xj = vertex(&wm[base + j], shell, 0);
    arms.clear();
    for &p in sub {
        let k = sigma / settings.tolerances[p].max(1e-150);
        for v in 0..4 {
            let x = vertex(&wm[base + p], shell, v);
            let d = [x[0] - xj[0], x[1] - xj[1], x[2] - xj[2]];
            let o = [
                k * (inv[0] * d[0] + inv[1] * d[1] + inv[2] * d[2]),
                k * (inv[3] * d[0] + inv[4] * d[1] + inv[5] * d[2]),
                k * (inv[6] * d[0] + inv[7] * d[1] + inv[8] * d[2]),
            ];
            let r = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
            if r > 0.0 {
                arms.push((o, r));
            }
        }
    }
    // the longest LEVERS (ties: the first found, as a stable sort by length would keep)
    // and any other at least half as long as the longest, longest first
    let order = |a: &(usize, f64), b: &(usize, f64)| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0));
    idx.clear();
    idx.extend(arms.iter().enumerate().map(|(i, a)| (i, a.1)));
    if idx.len() > LEVERS {
        idx.select_nth_unstable_by(LEVERS - 1, order);
    }
    let head = idx.len().min(LEVERS);
    let top = idx[..head].iter().map(|a| a.1).fold(0.0, f64::max);
    // the head, then the others at least half as long as the longest, moved up behind it
    let mut keep = head;
    for i in head..idx.len() {
        if idx[i].1 >= 0.5 * top {
            idx.swap(keep, i);
            keep += 1;
        }
    }
    idx[..keep].sort_unstable_by(order);
    out.data.extend(idx[..keep].iter().map(|a| arms[a.0].0));
    out.start.push(out.data.len());
    true
}

#[allow(clippy::too_many_arguments)]
pub(super) fn base_budgets(
    skeleton: &Skeleton,
    frames: usize,
    scales: &[[f64; 3]],
    wm: &[[f64; 16]],
    settings: &Settings,
    subs: &[Vec<usize>],
    j: usize,
    path: usize,
) -> Vec<f64> {
    let nj = skeleton.len();
    let shell = settings.shell;
    let tol = &settings.tolerances;
    let mut out = vec![0.0; frames];
    for (f, o) in out.iter_mut().enumerate() {
        let base = f * nj;
        let xj = vertex(&wm[base + j], shell, 0);
        // ρ: smallest tolerance / distance over the subtree's vertices
        let mut rho = f64::INFINITY;
        let mut tmin = f64::INFINITY;
        for &p in &subs[j] {
            tmin = tmin.min(tol[p]);
            for k in 0..4 {
                let d = dist(vertex(&wm[base + p], shell, k), xj);
                if d > 0.0 {
                    rho = rho.min(tol[p] / d);
                }
            }
        }
        *o = match path {
            0 => {
                let h = rho / 2.0;
                if h >= 1.0 {
                    std::f64::consts::PI
                } else {
                    2.0 * h.asin()
                }
            }
            1 => {
                let sigma = match skeleton.parents()[j] {
                    None => 1.0,
                    Some(p) => {
                        let m = &wm[base + p];
                        (0..3)
                            .map(|c| {
                                (m[c] * m[c] + m[4 + c] * m[4 + c] + m[8 + c] * m[8 + c]).sqrt()
                            })
                            .fold(0.0, f64::max)
                    }
                };
                if sigma > 0.0 {
                    tmin / sigma
                } else {
                    f64::INFINITY
                }
            }
            _ => {
                let s = scales[base + j]
                    .iter()
                    .fold(f64::INFINITY, |a, v| a.min(v.abs()));
                if rho.is_infinite() {
                    f64::INFINITY
                } else {
                    rho * s
                }
            }
        };
    }
    out
}

/// World matrix (row-major 4×4) of a joint from its parent's world matrix (`None`: a root)
/// and its local rotation, translation and scale: `M = M_p · [R(q) diag(s) | t]`.
#[inline]
pub(super) fn compose(parent: Option<&[f64; 16]>, q: Quat, t: [f64; 3], s: [f64; 3]) -> [f64; 16] {
    let r = crate::matrix::as_matrix(q);
    let l = [
        r[0] * s[0],
        r[1] * s[1],
        r[2] * s[2],
        t[0],
        r[3] * s[0],
        r[4] * s[1],
        r[5] * s[2],
        t[1],
        r[6] * s[0],
        r[7] * s[1],
        r[8] * s[2],
        t[2],
    ];
    let Some(p) = parent else {
        return [
            l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7], l[8], l[9], l[10], l[11], 0.0, 0.0,
            0.0, 1.0,
        ];
    };
    let mut m = [0.0; 16];
    for row in 0..3 {
        for c in 0..4 {
            let mut v = p[row * 4] * l[c] + p[row * 4 + 1] * l[4 + c] + p[row * 4 + 2] * l[8 + c];
            if c == 3 {
                v += p[row * 4 + 3];
            }
            m[row * 4 + c] = v;
        }
    }
    m[15] = 1.0;
    m
}

/// Safety margin of a local check against the tolerance (the full FK pass and the file's
/// float32 may differ from [`pose_subtree`]'s arithmetic in the last bits).
pub(super) const LOCAL_MARGIN: f64 = 1.0 - 1e-9;

/// Per member of a subtree (`sub`, parents before children, its root first), its parent's
/// place in `sub` (`None`: the subtree's root, whose parent's matrices come from outside).
pub(super) fn local_parents(skeleton: &Skeleton, sub: &[usize]) -> Vec<Option<usize>> {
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

/// The error/tolerance ratio of one joint-sample: the largest distance between the four
/// vertices of world matrix `m` and the reference's `r`, over `tol` (0 when equal; infinity
/// for a tolerance of 0 with any error).
#[inline]
pub(super) fn ratio(r: &[f64; 16], m: &[f64; 16], shell: f64, tol: f64) -> f64 {
    let mut e: f64 = 0.0;
    for k in 0..4 {
        e = e.max(dist(vertex(r, shell, k), vertex(m, shell, k)));
    }
    if e == 0.0 {
        0.0
    } else if tol > 0.0 {
        e / tol
    } else {
        f64::INFINITY
    }
}

/// Where [`pose_subtree`] reads a candidate: the local rotation, translation and scale of
/// joint-sample `i` (`F·J`, frame major), and its world matrix.
pub(super) trait Posed {
    fn local(&self, i: usize) -> (Quat, [f64; 3], [f64; 3]);
    fn world(&self, i: usize) -> [f64; 16];
}

/// A candidate pose and its world matrices, as slices.
#[derive(Clone, Copy)]
pub(super) struct Sliced<'a> {
    pub(super) pose: PoseRef<'a>,
    pub(super) world: &'a [[f64; 16]],
}

impl Posed for Sliced<'_> {
    #[inline(always)]
    fn local(&self, i: usize) -> (Quat, [f64; 3], [f64; 3]) {
        (
            self.pose.rotations[i],
            self.pose.translations[i],
            self.pose.scales[i],
        )
    }

    #[inline(always)]
    fn world(&self, i: usize) -> [f64; 16] {
        self.world[i]
    }
}

/// The world matrices of the subtree `sub` (`local`: [`local_parents`]) at frame `f` of the
/// candidate `cand` into `row` (`sub.len()`): parents inside the subtree from `row`, the
/// root's parent from the candidate's world matrices (the only ones read).
/// `visit(i, m)` sees each member's matrix as it is made, parents first; it returns false to
/// stop (the rest of `row` is then left as it was), and so does this function.
#[inline]
pub(super) fn pose_subtree(
    skeleton: &Skeleton,
    sub: &[usize],
    local: &[Option<usize>],
    f: usize,
    cand: &impl Posed,
    row: &mut [[f64; 16]],
    mut visit: impl FnMut(usize, &[f64; 16]) -> bool,
) -> bool {
    let nj = skeleton.len();
    let parents = skeleton.parents();
    for (i, &p) in sub.iter().enumerate() {
        let parent = match (parents[p], local[i]) {
            (None, _) => None,
            (Some(_), Some(k)) => Some(row[k]),
            (Some(q), None) => Some(cand.world(f * nj + q)),
        };
        let (q, t, s) = cand.local(f * nj + p);
        let m = compose(parent.as_ref(), q, t, s);
        row[i] = m;
        if !visit(i, &m) {
            return false;
        }
    }
    true
}

/// The largest error/tolerance ratio over the joints of `j`'s subtree (`sub` = `subs[j]`,
/// parents before children, `j` first) at the frames `f0..f1` of the candidate pose `cand`
/// (`F·J`, frame major), against the reference's world matrices `wm`; `cm` holds the
/// candidate's current world matrices, of which only `j`'s parent is read. `scratch` (any
/// length) is reused; on return it holds the subtree's new world matrices, frame major
/// (`(f − f0)·sub.len() + i` for `sub[i]`), for the caller to copy into `cm` if it accepts the
/// change. A joint of tolerance 0 with any error gives infinity. The plain form of the
/// sweeps the passes run (prune's early-exit check, cubic's per-frame ratios), which the tests
/// compare with it and with the full FK.
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
pub(super) fn subtree_ratio(
    skeleton: &Skeleton,
    sub: &[usize],
    (f0, f1): (usize, usize),
    cand: PoseRef<'_>,
    cm: &[[f64; 16]],
    wm: &[[f64; 16]],
    settings: &Settings,
    scratch: &mut Vec<[f64; 16]>,
) -> f64 {
    let nj = skeleton.len();
    let ns = sub.len();
    let local = local_parents(skeleton, sub);
    scratch.clear();
    scratch.resize((f1 - f0) * ns, [0.0; 16]);
    let mut worst: f64 = 0.0;
    for f in f0..f1 {
        let row = &mut scratch[(f - f0) * ns..(f - f0 + 1) * ns];
        let posed = Sliced {
            pose: cand,
            world: cm,
        };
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
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::*;
    use super::*;

    #[test]
    fn shell_errors_in_chunks_are_those_of_the_whole_arrays() {
        // 9000 frames of 4 joints: past MIN_PARALLEL (split between threads), 64 frames a chunk
        let (nj, frames) = (4, 9000);
        let (sk, (r, t, s)) = branch4(frames);
        let reference = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let r2: Vec<Quat> = r
            .iter()
            .enumerate()
            .map(|(i, q)| quat::normalize(quat::mul(*q, [1e-3 * (i % 7) as f64, 0.0, 0.0, 1.0])))
            .collect();
        let cand = PoseRef {
            rotations: &r2,
            ..reference
        };
        let mut got = vec![0.0; nj * frames];
        shell_errors_into(&sk, reference, cand, 0.2, &mut got).unwrap();
        let (a, b) = (world(&sk, reference).unwrap(), world(&sk, cand).unwrap());
        let mut want = vec![0.0; nj * frames];
        errors_from(&a, &b, 0.2, &mut want);
        assert_eq!(got, want);
        assert!(got.iter().any(|&e| e > 0.0));
        // a bad rotation deep in the arrays: named by its index over the whole arrays, as the
        // whole-array forward kinematics names it
        let mut r3 = r2.clone();
        r3[7000 * nj + 2] = [0.0; 4];
        let bad = PoseRef {
            rotations: &r3,
            ..reference
        };
        let e = shell_errors_into(&sk, reference, bad, 0.2, &mut got).unwrap_err();
        assert_eq!(e.to_string(), world(&sk, bad).unwrap_err().to_string());
        assert!(e.to_string().contains("28002"), "{e}");
    }

    #[test]
    fn subtree_ratio_matches_the_full_fk() {
        // a - b - c, b - d: the subtree of b at frames 1..3, its parent from `cm`
        let (nj, frames) = (4, 4);
        let (sk, (r, t, s)) = branch4(frames);
        let reference = PoseRef {
            rotations: &r,
            translations: &t,
            scales: &s,
        };
        let wm = world(&sk, reference).unwrap();
        let mut r2 = r.clone();
        for f in 0..frames {
            r2[f * nj + 1] = quat::normalize([0.1, 0.0, 0.0, 1.0]);
        }
        let cand = PoseRef {
            rotations: &r2,
            translations: &t,
            scales: &s,
        };
        let cm = world(&sk, cand).unwrap();
        let settings = Settings {
            refit: false,
            cubic: false,
            ..settings(0.2, vec![0.5; nj])
        };
        let subs = subtrees(&sk);
        let mut scratch = Vec::new();
        // the parent's matrices from the reference: the subtree is posed from scratch
        let got = subtree_ratio(
            &sk,
            &subs[1],
            (1, 3),
            cand,
            &wm,
            &wm,
            &settings,
            &mut scratch,
        );
        let mut e = vec![0.0; nj * frames];
        errors_from(&wm, &cm, settings.shell, &mut e);
        let want = (1..3)
            .flat_map(|f| subs[1].iter().map(move |&p| f * nj + p))
            .map(|i| e[i] / 0.5)
            .fold(0.0, f64::max);
        assert!(want > 0.0);
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        for (k, &p) in subs[1].iter().enumerate() {
            for f in 1..3 {
                let m = scratch[(f - 1) * subs[1].len() + k];
                let w = cm[f * nj + p];
                assert!(m.iter().zip(&w).all(|(a, b)| (a - b).abs() <= 1e-12));
            }
        }
    }
}
