//! Forward kinematics and pose blending over `(M, J)` poses (frames × joints of a
//! [`Skeleton`]).
//!
//! Local transforms compose as glTF's `T · R · S` and world transforms as `parent × local`:
//! `A_w = A_p · R_l · diag(s_l)`, `t_w = A_p · t_l + t_p`. World positions are `t_w`, exact in
//! every case. The world rotation is `q_p ⊗ q_l` while every scale on the chain is uniform and
//! positive (then `A_w` is a rotation times a scale); otherwise it is the rotation of the polar
//! decomposition of `A_w` (the nearest rotation, [`crate::matrix::from_matrix`]), of `−A_w`
//! when `det A_w < 0` (an odd number of negative scales).

use crate::batch::{check_finite_n, check_unit};
use crate::error::{CoreError, Result};
use crate::interp::{self, Path};
use crate::matrix::{self, Mat3, MatrixProblem};
use crate::quat::{self, Quat};
use crate::skeleton::Skeleton;

/// Frames per parallel task unit.
const FRAMES_MIN: usize = 64;

#[inline(always)]
fn local_linear(q: Quat, s: [f64; 3]) -> Mat3 {
    let r = matrix::as_matrix(q);
    [
        r[0] * s[0],
        r[1] * s[1],
        r[2] * s[2],
        r[3] * s[0],
        r[4] * s[1],
        r[5] * s[2],
        r[6] * s[0],
        r[7] * s[1],
        r[8] * s[2],
    ]
}

#[inline(always)]
fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|k| {
        let (r, c) = (k / 3, k % 3);
        a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c]
    })
}

#[inline(always)]
fn mat_vec(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| a[r * 3] * v[0] + a[r * 3 + 1] * v[1] + a[r * 3 + 2] * v[2])
}

/// `q v q*` for a unit `q`, as `v + w τ + u × τ` with `τ = 2 u × v` (`u` the vector part).
#[inline(always)]
fn rotate(q: Quat, v: [f64; 3]) -> [f64; 3] {
    let (u, w) = ([q[0], q[1], q[2]], q[3]);
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let c = cross(u, v);
    let tau = [2.0 * c[0], 2.0 * c[1], 2.0 * c[2]];
    let d = cross(u, tau);
    std::array::from_fn(|k| v[k] + w * tau[k] + d[k])
}

fn polar(a: &Mat3, index: usize) -> Result<Quat> {
    let det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6])
        + a[2] * (a[3] * a[7] - a[4] * a[6]);
    let m: Mat3 = if det < 0.0 { a.map(|v| -v) } else { *a };
    matrix::from_matrix(&m).map_err(|p| CoreError::Degenerate {
        arg: "scales",
        index,
        what: match p {
            MatrixProblem::NotUnique => {
                "make this joint's world transform (nearly) singular: its world rotation is \
                 not unique"
                    .into()
            }
            MatrixProblem::Reflection => "make this joint's world transform a reflection".into(),
        },
    })
}

fn check_pose(
    n: usize,
    r: &[Quat],
    t: &[[f64; 3]],
    s: &[[f64; 3]],
    names: [&'static str; 3],
) -> Result<()> {
    for (arg, got) in [
        (names[0], r.len()),
        (names[1], t.len()),
        (names[2], s.len()),
    ] {
        if got != n {
            return Err(CoreError::Length {
                arg,
                expected: format!("{n} (frames × joints)"),
                got,
            });
        }
    }
    check_unit::<f64>(names[0], r)?;
    check_finite_n(names[1], t)?;
    check_finite_n(names[2], s)?;
    Ok(())
}

/// Validate one joint-sample (the FK loop does it as it goes, on every thread): a finite unit
/// rotation, a finite translation and scale; `index` is the flat item index `m·J + j`.
#[inline(always)]
fn check_item(q: Quat, t: [f64; 3], s: [f64; 3], index: usize) -> Result<()> {
    let n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    // |‖q‖ − 1| ≤ tol  ⇔  (1 − tol)² ≤ ‖q‖² ≤ (1 + tol)² (NaN fails both)
    let tol = <f64 as crate::real::Real>::UNIT_TOL;
    if !(n2 >= (1.0 - tol) * (1.0 - tol) && n2 <= (1.0 + tol) * (1.0 + tol)) {
        check_unit::<f64>("rotations", std::slice::from_ref(&q)).map_err(|e| shift_to(e, index))?;
    }
    if !(t.iter().chain(s.iter()).all(|v| v.is_finite())) {
        check_finite_n("translations", std::slice::from_ref(&t)).map_err(|e| shift_to(e, index))?;
        check_finite_n("scales", std::slice::from_ref(&s)).map_err(|e| shift_to(e, index))?;
    }
    Ok(())
}

fn shift_to(e: CoreError, index: usize) -> CoreError {
    match e {
        CoreError::NonFinite { arg, .. } => CoreError::NonFinite { arg, index },
        CoreError::NotUnit {
            arg, norm, tol, of, ..
        } => CoreError::NotUnit {
            arg,
            index,
            norm,
            tol,
            of,
        },
        e => e,
    }
}

/// Run `f(frame0, frames)` over frame chunks split between threads (above 32 Ki
/// joint-frames); the error of the lowest chunk wins.
fn run_frames<F>(frames: usize, nj: usize, f: F) -> Result<()>
where
    F: Fn(usize, usize) -> Result<()> + Sync,
{
    let th = crate::par::threads();
    if th <= 1 || frames * nj < crate::par::MIN_PARALLEL || frames < 2 * FRAMES_MIN {
        return f(0, frames);
    }
    let per = frames.div_ceil(th).max(FRAMES_MIN);
    let chunks = frames.div_ceil(per);
    let mut errs: Vec<Option<CoreError>> = vec![None; chunks];
    rayon::scope(|s| {
        for (k, slot) in errs.iter_mut().enumerate() {
            let f = &f;
            s.spawn(move |_| {
                let f0 = k * per;
                if let Err(e) = f(f0, per.min(frames - f0)) {
                    *slot = Some(e);
                }
            });
        }
    });
    match errs.into_iter().flatten().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// A raw pointer that may cross threads (each task writes its own disjoint frames).
#[derive(Clone, Copy)]
struct Out<T>(*mut T);
unsafe impl<T> Send for Out<T> {}
unsafe impl<T> Sync for Out<T> {}
impl<T> Out<T> {
    /// SAFETY: callers write disjoint ranges only.
    #[inline(always)]
    unsafe fn slice<'a>(self, start: usize, len: usize) -> &'a mut [T] {
        std::slice::from_raw_parts_mut(self.0.add(start), len)
    }
}

/// Forward kinematics of poses `(M, J)` (`rotations`, `translations`, `scales`, flat, frame
/// major) on `skeleton`: world rotations (M·J quaternions) and world positions (M·J
/// 3-vectors), and, when given, world matrices (M·J row-major homogeneous 4×4, 16 scalars
/// each). Every input is validated (unit rotations, finite translations and scales; item
/// index `m·J + j`).
pub fn forward_kinematics_into(
    skeleton: &Skeleton,
    rotations: &[Quat],
    translations: &[[f64; 3]],
    scales: &[[f64; 3]],
    world_rotations: &mut [Quat],
    world_positions: &mut [[f64; 3]],
    matrices: Option<&mut [[f64; 16]]>,
) -> Result<()> {
    let nj = skeleton.len();
    let n = rotations.len();
    if nj == 0 {
        return if n == 0 {
            Ok(())
        } else {
            Err(CoreError::Length {
                arg: "rotations",
                expected: "0 (the skeleton has no joints)".into(),
                got: n,
            })
        };
    }
    if !n.is_multiple_of(nj) {
        return Err(CoreError::Length {
            arg: "rotations",
            expected: format!("a multiple of {nj} (frames × joints)"),
            got: n,
        });
    }
    for (arg, got) in [
        ("translations", translations.len()),
        ("scales", scales.len()),
        ("world_rotations", world_rotations.len()),
        ("world_positions", world_positions.len()),
    ] {
        if got != n {
            return Err(CoreError::Length {
                arg,
                expected: n.to_string(),
                got,
            });
        }
    }
    if let Some(m) = &matrices {
        if m.len() != n {
            return Err(CoreError::Length {
                arg: "matrices",
                expected: n.to_string(),
                got: m.len(),
            });
        }
    }
    let frames = n / nj;
    let parents = skeleton.parents();
    let wr = Out(world_rotations.as_mut_ptr());
    let wp = Out(world_positions.as_mut_ptr());
    let wm = matrices.map(|m| Out(m.as_mut_ptr()));
    run_frames(frames, nj, |f0, count| {
        // SAFETY: frames [f0, f0 + count) belong to this task alone.
        let (wr, wp) = unsafe { (wr.slice(f0 * nj, count * nj), wp.slice(f0 * nj, count * nj)) };
        let mut wm = wm.map(|m| unsafe { m.slice(f0 * nj, count * nj) });
        let mut lin: Vec<Mat3> = vec![[0.0; 9]; nj];
        let mut similar = vec![true; nj];
        // world uniform scale of a joint on a uniform chain (the fast path's state, where
        // `lin` is not built)
        let mut wscale = vec![0.0f64; nj];
        let fast = wm.is_none();
        for f in 0..count {
            let base = (f0 + f) * nj;
            for j in 0..nj {
                let (q, t, s) = (
                    rotations[base + j],
                    translations[base + j],
                    scales[base + j],
                );
                check_item(q, t, s, base + j)?;
                let uniform = s[0] == s[1] && s[1] == s[2] && s[0] > 0.0;
                let o = f * nj + j;
                // uniform chain, no matrices asked: A_w = σ_w R(q_w) is never formed;
                // q_w = q_p ⊗ q, t_w = t_p + σ_p R(q_p) t, σ_w = σ_p s
                if fast && uniform && parents[j].is_none_or(|p| similar[p]) {
                    (wr[o], wp[o], wscale[j]) = match parents[j] {
                        None => (q, t, s[0]),
                        Some(p) => {
                            let (qp, tp, sp) = (wr[f * nj + p], wp[f * nj + p], wscale[p]);
                            // R(q_p) of the normalised product: inputs are unit only to
                            // the storage tolerance, R(q) as the matrix path has it
                            let v = rotate(quat::normalize(qp), t);
                            (
                                quat::mul(qp, q),
                                std::array::from_fn(|k| tp[k] + sp * v[k]),
                                sp * s[0],
                            )
                        }
                    };
                    similar[j] = true;
                    continue;
                }
                let l = local_linear(q, s);
                let (a, pos, sim, qw) = match parents[j] {
                    None => (l, t, uniform, q),
                    Some(p) => {
                        if fast && similar[p] {
                            // the parent took the fast path: its linear part σ R(q)
                            lin[p] = local_linear(wr[f * nj + p], [wscale[p]; 3]);
                        }
                        let ap = &lin[p];
                        let tp = wp[f * nj + p];
                        let a = mat_mul(ap, &l);
                        let at = mat_vec(ap, t);
                        let pos = [at[0] + tp[0], at[1] + tp[1], at[2] + tp[2]];
                        let sim = uniform && similar[p];
                        let qw = if sim { quat::mul(wr[f * nj + p], q) } else { q };
                        (a, pos, sim, qw)
                    }
                };
                wr[o] = if sim { qw } else { polar(&a, base + j)? };
                wp[o] = pos;
                lin[j] = a;
                similar[j] = sim;
                if let Some(m) = wm.as_deref_mut() {
                    m[o] = [
                        a[0], a[1], a[2], pos[0], a[3], a[4], a[5], pos[1], a[6], a[7], a[8],
                        pos[2], 0.0, 0.0, 0.0, 1.0,
                    ];
                }
            }
        }
        Ok(())
    })
}

/// Blend two poses of `n` joint-samples: rotations by slerp on the shorter arc, translations
/// and scales by lerp, with weight `w` (0 gives pose a, 1 pose b, both exactly; `weights` holds
/// `n` weights or one), only where `mask` (n flags or one, or none: everywhere) is true; other
/// joint-samples are pose a's, exactly.
#[allow(clippy::too_many_arguments)]
pub fn blend_into(
    a: (&[Quat], &[[f64; 3]], &[[f64; 3]]),
    b: (&[Quat], &[[f64; 3]], &[[f64; 3]]),
    weights: &[f64],
    mask: Option<&[bool]>,
    rotations: &mut [Quat],
    translations: &mut [[f64; 3]],
    scales: &mut [[f64; 3]],
) -> Result<()> {
    let n = rotations.len();
    check_pose(
        n,
        a.0,
        a.1,
        a.2,
        ["a.rotations", "a.translations", "a.scales"],
    )?;
    check_pose(
        n,
        b.0,
        b.1,
        b.2,
        ["b.rotations", "b.translations", "b.scales"],
    )?;
    crate::batch::check_len("weight", weights, n)?;
    crate::batch::check_finite("weight", weights)?;
    if let Some(m) = mask {
        crate::batch::check_len("mask", m, n)?;
    }
    for (arg, got) in [
        ("translations", translations.len()),
        ("scales", scales.len()),
    ] {
        if got != n {
            return Err(CoreError::Length {
                arg,
                expected: n.to_string(),
                got,
            });
        }
    }
    let lerp = |x: [f64; 3], y: [f64; 3], w: f64| -> [f64; 3] {
        std::array::from_fn(|k| (1.0 - w) * x[k] + w * y[k])
    };
    for i in 0..n {
        let w = *crate::batch::at(weights, i);
        let on = mask.is_none_or(|m| *crate::batch::at(m, i));
        if !on || w == 0.0 {
            rotations[i] = a.0[i];
            translations[i] = a.1[i];
            scales[i] = a.2[i];
        } else if w == 1.0 {
            rotations[i] = b.0[i];
            translations[i] = b.1[i];
            scales[i] = b.2[i];
        } else {
            rotations[i] = interp::slerp(a.0[i], b.0[i], w, Path::Short);
            translations[i] = lerp(a.1[i], b.1[i], w);
            scales[i] = lerp(a.2[i], b.2[i], w);
        }
    }
    Ok(())
}
