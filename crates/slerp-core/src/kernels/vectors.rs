//! Rotations from vectors: the shortest rotation between two directions, a "look" rotation
//! from a forward direction and an up hint, and the least-squares rotation between two sets
//! of vectors (Wahba's problem, scipy's `align_vectors`).

use crate::batch::{at, check_finite, check_finite_n, check_len};
use crate::error::{CoreError, Result};
use crate::matrix::{jacobi4, k_matrix, Mat3};
use crate::quat::{self, Quat, IDENTITY};
use crate::real::{load, store, Real};

/// A 3-vector.
pub type Vec3 = [f64; 3];

#[inline(always)]
fn dot3(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm without overflow or underflow for any finite vector.
#[inline(always)]
pub fn norm3(v: Vec3) -> f64 {
    quat::norm([v[0], v[1], v[2], 0.0])
}

pub use crate::quat::unit3;

/// The axis scipy's `align_vectors` picks for a half-turn between exactly antiparallel unit
/// vectors, built from the vector `p` it aligns onto: zero at the component of `p` with the
/// smallest magnitude (the first such), the other two `(p[i-2], -p[i-1])` (indices mod 3).
fn antiparallel_axis(p: Vec3) -> Vec3 {
    let mut i = 0;
    for k in 1..3 {
        if p[k].abs() < p[i].abs() {
            i = k;
        }
    }
    let mut r = [0.0; 3];
    r[(i + 2) % 3] = p[(i + 1) % 3];
    r[(i + 1) % 3] = -p[(i + 2) % 3];
    unit3(r)
}

/// The shortest rotation taking the direction of `a` to the direction of `b` (both non-zero
/// and finite): the rotation about `a × b` by the angle between them, with `w ≥ 0`.
///
/// Accurate at every angle: the axis is `â × (b̂ ∓ â)` and the half-angle's sine and cosine
/// are `|b̂ − â|/2` and `|b̂ + â|/2`, where the small one of `b̂ ∓ â` is computed without
/// cancellation, so that near-antiparallel inputs still map `â` onto `b̂` to rounding. For
/// exactly antiparallel inputs the half-turn axis is scipy's choice (see
/// `align_vectors([b], [a])`): perpendicular to `b`, zero in `b`'s smallest component.
pub fn from_two_vectors(a: Vec3, b: Vec3) -> Quat {
    let ah = unit3(a);
    let bh = unit3(b);
    let c = dot3(ah, bh);
    let dm = [bh[0] - ah[0], bh[1] - ah[1], bh[2] - ah[2]];
    let dp = [bh[0] + ah[0], bh[1] + ah[1], bh[2] + ah[2]];
    let axis = cross(ah, if c >= 0.0 { dm } else { dp });
    let s = 0.5 * norm3(dm);
    let co = 0.5 * norm3(dp);
    let an = norm3(axis);
    if an > 0.0 {
        let k = s / an;
        quat::normalize([axis[0] * k, axis[1] * k, axis[2] * k, co])
    } else if c > 0.0 {
        IDENTITY
    } else {
        let r = antiparallel_axis(bh);
        [r[0], r[1], r[2], 0.0]
    }
}

fn first_zero<T: Real>(arg: &'static str, v: &[[T; 3]]) -> Result<()> {
    match v.iter().position(|x| norm3(load(x)) == 0.0) {
        None => Ok(()),
        Some(index) => Err(CoreError::Degenerate {
            arg,
            index,
            what: "is the zero vector, which has no direction".into(),
        }),
    }
}

/// Batch [`from_two_vectors`] with length-1 broadcasting. Errors: non-finite or zero vectors.
pub fn from_two_vectors_into<T: Real>(
    out: &mut [[T; 4]],
    a: &[[T; 3]],
    b: &[[T; 3]],
) -> Result<()> {
    check_len("a", a, out.len())?;
    check_len("b", b, out.len())?;
    check_finite_n("a", a)?;
    check_finite_n("b", b)?;
    first_zero("a", a)?;
    first_zero("b", b)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store(from_two_vectors(load(at(a, i)), load(at(b, i))));
    }
    Ok(())
}

/// Which body axis a look rotation turns towards `forward`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardAxis {
    /// Body −z (cameras in glTF, three.js, OpenGL; GLM's `quatLookAtRH`).
    NegZ,
    /// Body +z (glTF models, Unity's `LookRotation`; GLM's `quatLookAtLH`).
    PosZ,
}

impl ForwardAxis {
    /// Parse `"-z"` or `"+z"` (the names in `slerp.options.FORWARD_AXES`).
    pub fn parse(s: &str) -> Result<ForwardAxis> {
        match s {
            "-z" => Ok(ForwardAxis::NegZ),
            "+z" => Ok(ForwardAxis::PosZ),
            _ => Err(CoreError::InvalidArgument {
                arg: "forward_axis",
                what: format!("must be one of '-z', '+z', got {s:?}"),
            }),
        }
    }
}

/// Smallest `|up × forward| / (|up| |forward|)` (the sine of the angle between them) for which
/// a look rotation is defined; below it the body's roll about `forward` is not determined.
pub const LOOK_MIN_SINE: f64 = 1e-12;

/// The rotation that turns the body axis `axis` to the direction `forward` with the body +y
/// axis as near `up` as possible (in the plane through `forward` and `up`): the columns of its
/// matrix are `x̂ = up × ẑ / |up × ẑ|`, `ŷ = ẑ × x̂`, `ẑ = ∓ forward̂`. `None` when `forward` and
/// `up` are parallel (sine of their angle below [`LOOK_MIN_SINE`]). Canonical sign (w ≥ 0).
pub fn look_rotation(forward: Vec3, up: Vec3, axis: ForwardAxis) -> Option<Quat> {
    let f = unit3(forward);
    let z = match axis {
        ForwardAxis::NegZ => [-f[0], -f[1], -f[2]],
        ForwardAxis::PosZ => f,
    };
    let u = unit3(up);
    let x = cross(u, z);
    let xn = norm3(x);
    if xn.is_nan() || xn <= LOOK_MIN_SINE {
        return None;
    }
    let x = [x[0] / xn, x[1] / xn, x[2] / xn];
    let y = cross(z, x);
    let m: Mat3 = [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]];
    let (q, slow) = crate::matrix::from_matrix_fast(m);
    if slow {
        crate::matrix::from_matrix(&m).ok()
    } else {
        Some(q)
    }
}

/// Batch [`look_rotation`] with length-1 broadcasting. Errors: non-finite or zero vectors,
/// `forward` parallel to `up` (named as `forward`).
pub fn look_rotation_into<T: Real>(
    out: &mut [[T; 4]],
    forward: &[[T; 3]],
    up: &[[T; 3]],
    axis: ForwardAxis,
) -> Result<()> {
    check_len("forward", forward, out.len())?;
    check_len("up", up, out.len())?;
    check_finite_n("forward", forward)?;
    check_finite_n("up", up)?;
    first_zero("forward", forward)?;
    first_zero("up", up)?;
    for (i, o) in out.iter_mut().enumerate() {
        match look_rotation(load(at(forward, i)), load(at(up, i)), axis) {
            Some(q) => *o = store(q),
            None => {
                return Err(CoreError::Degenerate {
                    arg: "forward",
                    index: i,
                    what: "is parallel to up, so the roll about it is not determined; \
                           give an up vector that is not parallel to forward"
                        .into(),
                })
            }
        }
    }
    Ok(())
}

/// Smallest eigenvalue gap of Davenport's K, relative to its largest eigenvalue, for which
/// [`align_vectors`] calls its least-squares rotation unique. The gap is `2(σ2 ± σ3)` (the
/// corrected singular values of `B`); scipy warns below `1e-16 σ1`. A gap of `1e-14` leaves
/// the rotation determined to about 1e-2 rad at worst; below it the vectors are parallel to
/// rounding and the rotation about them is arbitrary.
pub const ALIGN_MIN_GAP: f64 = 1e-14;

/// The rotation `C` that best maps the vectors `b` onto `a` in least squares,
/// `argmin Σ wᵢ |aᵢ − C bᵢ|²` (Wahba's problem), and the root of that sum at the optimum
/// ("rssd"), with scipy's `align_vectors` semantics:
///
/// * one pair (and no weights, or one weight of any value), or one infinite weight: the
///   primary pair is aligned exactly (the shortest rotation), then the remaining pairs fix the
///   rotation about the primary vector; `rssd` counts the finite-weight pairs only (for one
///   pair with a finite weight, that pair);
/// * otherwise Davenport's q-method: the dominant eigenvector of the symmetric 4×4 K of
///   `B = Σ wᵢ aᵢ bᵢᵀ` (the rotation factor of `B`, proper even when det B < 0, as Kabsch's),
///   `rssd = sqrt(Σ wᵢ |aᵢ − C bᵢ|²)`, summed directly (scipy's equal
///   `sqrt(max(Σ wᵢ(|aᵢ|² + |bᵢ|²) − 2 λ_max, 0))` cancels when the fit is good).
///
/// `weights` has one value per pair (or is `None`: all 1). Errors: non-finite vectors,
/// negative or NaN weights, more than one infinite weight, zero primary vectors, mismatched
/// lengths, no pairs, and a rotation that the vectors do not determine (all parallel to
/// rounding, or all weights zero): [`CoreError::Degenerate`]. The result has `w ≥ 0`.
pub fn align_vectors<T: Real>(
    a: &[[T; 3]],
    b: &[[T; 3]],
    weights: Option<&[T]>,
) -> Result<(Quat, f64)> {
    let n = a.len();
    if n == 0 {
        return Err(CoreError::Length {
            arg: "a",
            expected: "at least 1".into(),
            got: 0,
        });
    }
    if b.len() != n {
        return Err(CoreError::Length {
            arg: "b",
            expected: n.to_string(),
            got: b.len(),
        });
    }
    check_finite_n("a", a)?;
    check_finite_n("b", b)?;
    let w: Vec<f64> = match weights {
        None => vec![1.0; n],
        Some(w) => {
            if w.len() != n {
                return Err(CoreError::Length {
                    arg: "weights",
                    expected: n.to_string(),
                    got: w.len(),
                });
            }
            let w: Vec<f64> = w.iter().map(|v| v.to_f64()).collect();
            if let Some(index) = w.iter().position(|v| v.is_nan() || *v < 0.0) {
                return Err(if w[index].is_nan() {
                    CoreError::NonFinite {
                        arg: "weights",
                        index,
                    }
                } else {
                    CoreError::Degenerate {
                        arg: "weights",
                        index,
                        what: format!("is negative ({}); weights must be >= 0", w[index]),
                    }
                });
            }
            w
        }
    };
    let av: Vec<Vec3> = a.iter().map(load).collect();
    let bv: Vec<Vec3> = b.iter().map(load).collect();
    let infs: Vec<usize> = (0..n).filter(|&i| w[i] == f64::INFINITY).collect();
    if infs.len() > 1 {
        return Err(CoreError::Degenerate {
            arg: "weights",
            index: infs[1],
            what: "is a second infinite weight; at most one pair can be primary".into(),
        });
    }
    if n == 1 || infs.len() == 1 {
        let p = if n == 1 { 0 } else { infs[0] };
        return align_primary(&av, &bv, &w, p);
    }
    check_finite("weights", &w)?;
    let mut bm = [0.0f64; 9];
    for i in 0..n {
        for j in 0..3 {
            for k in 0..3 {
                bm[3 * j + k] += w[i] * av[i][j] * bv[i][k];
            }
        }
    }
    let (vals, vecs) = jacobi4(k_matrix(&bm));
    let mut order = [0usize, 1, 2, 3];
    order.sort_by(|&x, &y| vals[y].total_cmp(&vals[x]));
    let (l1, l2) = (vals[order[0]], vals[order[1]]);
    let gap = l1 - l2;
    if gap.is_nan() || gap <= ALIGN_MIN_GAP * l1.abs() {
        return Err(CoreError::Degenerate {
            arg: "a",
            index: 0,
            what: "and b do not determine a unique rotation (the vectors with non-zero \
                   weight are parallel, or there are none)"
                .into(),
        });
    }
    let c = order[0];
    let q = quat::canonical(quat::normalize([
        vecs[0][c], vecs[1][c], vecs[2][c], vecs[3][c],
    ]));
    // rssd summed directly: `ssq − 2 λ_max` (scipy's formula, the same number) cancels when
    // the fit is good
    let m = crate::matrix::as_matrix(q);
    let mut ss = 0.0;
    for i in 0..n {
        let e = [
            m[0] * bv[i][0] + m[1] * bv[i][1] + m[2] * bv[i][2],
            m[3] * bv[i][0] + m[4] * bv[i][1] + m[5] * bv[i][2],
            m[6] * bv[i][0] + m[7] * bv[i][1] + m[8] * bv[i][2],
        ];
        let d = [av[i][0] - e[0], av[i][1] - e[1], av[i][2] - e[2]];
        ss += w[i] * dot3(d, d);
    }
    Ok((q, ss.sqrt()))
}

/// scipy's primary-vector solution: the shortest rotation of `b[p]` onto `a[p]`, then the
/// rotation about `â[p]` that best aligns the other pairs in the plane normal to it.
fn align_primary(a: &[Vec3], b: &[Vec3], w: &[f64], p: usize) -> Result<(Quat, f64)> {
    for (arg, v) in [("a", a), ("b", b)] {
        if norm3(v[p]) == 0.0 {
            return Err(CoreError::Degenerate {
                arg,
                index: p,
                what: "is a zero primary vector, which has no direction".into(),
            });
        }
    }
    let qp = from_two_vectors(b[p], a[p]);
    let ap = unit3(a[p]);
    let (mut sn, mut cs) = (0.0, 0.0);
    for i in (0..a.len()).filter(|&i| i != p) {
        if !w[i].is_finite() {
            continue;
        }
        let c = crate::rotate::rotate(qp, b[i], false);
        sn += w[i] * dot3(cross(c, a[i]), ap);
        cs += w[i] * (dot3(c, a[i]) - dot3(c, ap) * dot3(a[i], ap));
    }
    let q = if a.len() == 1 {
        qp
    } else {
        let phi = sn.atan2(cs);
        let h = 0.5 * phi;
        let s = h.sin();
        quat::mul([ap[0] * s, ap[1] * s, ap[2] * s, h.cos()], qp)
    };
    let q = quat::canonical(q);
    // rssd: every pair but an infinitely weighted primary
    let mut ss = 0.0;
    for i in 0..a.len() {
        if w[i] == f64::INFINITY {
            continue;
        }
        let e = crate::rotate::rotate(q, b[i], false);
        let d = [a[i][0] - e[0], a[i][1] - e[1], a[i][2] - e[2]];
        ss += w[i] * dot3(d, d);
    }
    Ok((q, ss.sqrt()))
}
