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
    let a = world(skeleton, reference)?;
    let b = world(skeleton, candidate)?;
    errors_from(&a, &b, shell, out);
    Ok(())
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
/// [`rotation_levers`]). `None` for translations and scales.
pub(super) type Levers = Option<Vec<Vec<[f64; 3]>>>;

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

/// Per frame, the lever arms of joint `j`'s rotation: for every vertex of its subtree (each
/// joint's position and shell vertices), `σ · A⁻¹ (v − x_j) / tol` with `A` the parent's world
/// linear part (identity for a root) and `σ` its largest axis scale, so that a local rotation
/// error `E` moves that vertex by at most `tol · |(E − I) w|`; the longest [`LEVERS`] (and
/// those at least half as long as the longest). `None` when a parent's transform is singular.
pub(super) fn rotation_levers(
    skeleton: &Skeleton,
    frames: usize,
    wm: &[[f64; 16]],
    settings: &Settings,
    subs: &[Vec<usize>],
    j: usize,
) -> Levers {
    let nj = skeleton.len();
    let shell = settings.shell;
    let mut out = Vec::with_capacity(frames);
    for f in 0..frames {
        let base = f * nj;
        let (inv, sigma) = match skeleton.parents()[j] {
            None => ([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], 1.0),
            Some(p) => {
                let m = &wm[base + p];
                let a = [m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]];
                let sigma = (0..3)
                    .map(|c| (a[c] * a[c] + a[3 + c] * a[3 + c] + a[6 + c] * a[6 + c]).sqrt())
                    .fold(0.0, f64::max);
                (inverse3(&a)?, sigma)
            }
        };
        let xj = vertex(&wm[base + j], shell, 0);
        let mut arms: Vec<([f64; 3], f64)> = Vec::new();
        for &p in &subs[j] {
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
        arms.sort_by(|a, b| b.1.total_cmp(&a.1));
        let top = arms.first().map_or(0.0, |a| a.1);
        out.push(
            arms.iter()
                .enumerate()
                .take_while(|(i, a)| *i < LEVERS || a.1 >= 0.5 * top)
                .map(|(_, a)| a.0)
                .collect(),
        );
    }
    Some(out)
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
