//! Batch kernels of [`super`]: `*_into(out, ...)` over f32 / f64 storage, each input holding
//! `out.len()` items or one, validated first (the first bad item is named).

use super::*;
use crate::batch::{at, check_finite, check_finite_n, check_len, check_unit};
use crate::error::{CoreError, Result};
use crate::interp::Path;
use crate::quat;
use crate::real::{load, store, Real};
// ---------------------------------------------------------------------------------------------
// batch kernels
// ---------------------------------------------------------------------------------------------

/// Batch [`from_rt`]: `r` (named `q` in errors) unit quaternions, `t` finite translations (each `out.len()` items or
/// one).
pub fn from_rt_into<T: Real>(out: &mut [[T; 8]], r: &[[T; 4]], t: &[[T; 3]]) -> Result<()> {
    check_len("q", r, out.len())?;
    check_len("t", t, out.len())?;
    check_unit("q", r)?;
    check_finite_n("t", t)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            *o = store(from_rt(quat::normalize(load(at(r, i))), load(at(t, i))));
        }
        Ok(())
    })
}

/// Batch [`to_rt`] of unit dual quaternions.
pub fn to_rt_into<T: Real>(r: &mut [[T; 4]], t: &mut [[T; 3]], s: &[[T; 8]]) -> Result<()> {
    check_len("s", s, r.len())?;
    if t.len() != r.len() {
        return Err(CoreError::Length {
            arg: "t",
            expected: r.len().to_string(),
            got: t.len(),
        });
    }
    check_unit_dq("s", s)?;
    for i in 0..r.len() {
        let (q, v) = to_rt(&load(at(s, i)));
        r[i] = store(q);
        t[i] = store(v);
    }
    Ok(())
}

/// Batch [`mul`] of any finite dual quaternions.
pub fn multiply_into<T: Real>(out: &mut [[T; 8]], a: &[[T; 8]], b: &[[T; 8]]) -> Result<()> {
    check_len("a", a, out.len())?;
    check_len("b", b, out.len())?;
    check_finite_n("a", a)?;
    check_finite_n("b", b)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            *o = store(mul(&load(at(a, i)), &load(at(b, i))));
        }
        Ok(())
    })
}

/// Batch [`conj`] of any finite dual quaternions.
pub fn conjugate_into<T: Real>(out: &mut [[T; 8]], s: &[[T; 8]]) -> Result<()> {
    check_len("s", s, out.len())?;
    check_finite_n("s", s)?;
    for (i, o) in out.iter_mut().enumerate() {
        *o = store(conj(&load(at(s, i))));
    }
    Ok(())
}

/// Batch [`normalize`]: finite dual quaternions with a non-zero real part.
pub fn normalize_into<T: Real>(out: &mut [[T; 8]], s: &[[T; 8]]) -> Result<()> {
    check_len("s", s, out.len())?;
    check_finite_n("s", s)?;
    for (i, o) in out.iter_mut().enumerate() {
        let x = load(at(s, i));
        if quat::norm(real(&x)) == 0.0 {
            return Err(CoreError::Degenerate {
                arg: "s",
                index: i,
                what: "has a zero real part, which is no rotation: it cannot be normalised".into(),
            });
        }
        *o = store(normalize(&x));
    }
    Ok(())
}

/// Batch [`transform`] of points `x` by unit dual quaternions `s` (`inverse`: the inverse
/// motions).
pub fn transform_into<T: Real>(
    out: &mut [[T; 3]],
    s: &[[T; 8]],
    x: &[[T; 3]],
    inverse: bool,
) -> Result<()> {
    check_len("s", s, out.len())?;
    check_len("x", x, out.len())?;
    check_unit_dq("s", s)?;
    check_finite_n("x", x)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            *o = store(transform(&load(at(s, i)), load(at(x, i)), inverse));
        }
        Ok(())
    })
}

/// Batch [`from_matrix`] over 4×4 row-major matrices (`m.len() == 16 · out.len()`): finite,
/// last row `[0, 0, 0, 1]` (to 1e-6), 3×3 block not a reflection and of rank ≥ 2. The
/// rotations are [`crate::matrix::from_matrix_into`]'s (its vectorised closed form for
/// orthonormal blocks, the eigen method for the others; the error messages are its own).
pub fn from_matrix_into<T: Real>(out: &mut [[T; 8]], m: &[T]) -> Result<()> {
    if m.len() != out.len() * 16 {
        return Err(CoreError::Length {
            arg: "m",
            expected: (out.len() * 16).to_string(),
            got: m.len(),
        });
    }
    let mut q: Vec<[T; 4]> = vec![[T::from_f64(0.0); 4]; out.len()];
    crate::matrix::from_matrix_into(&mut q, m, 4)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            let t = [m[i * 16 + 3], m[i * 16 + 7], m[i * 16 + 11]].map(|v| v.to_f64());
            *o = store(from_rt(quat::normalize(load(&q[i])), t));
        }
        Ok(())
    })
}

/// `out = a b` of rigid 4×4 row-major matrices (`[[R, t], [0, 1]]`, each `16 · n` scalars
/// or 16): `[[R_a R_b, R_a t_b + t_a], [0, 1]]`, the last row written exactly. Any finite
/// matrices (their last rows are checked finite, not read). One pass: each item is checked
/// as it is read (the first non-finite matrix is named, `a` before `b` at one index).
pub fn frames_multiply_into<T: Real>(out: &mut [T], a: &[T], b: &[T]) -> Result<()> {
    let (o, _) = out.as_chunks_mut::<16>();
    let (x, _) = a.as_chunks::<16>();
    let (y, _) = b.as_chunks::<16>();
    check_len("a", x, o.len())?;
    check_len("b", y, o.len())?;
    crate::par::run(o, |start, chunk| {
        for (k, r) in chunk.iter_mut().enumerate() {
            let i = start + k;
            let p = at(x, i).map(|v| v.to_f64());
            let q = at(y, i).map(|v| v.to_f64());
            if !p.iter().all(|v| v.is_finite()) {
                return Err(CoreError::NonFinite { arg: "a", index: i });
            }
            if !q.iter().all(|v| v.is_finite()) {
                return Err(CoreError::NonFinite { arg: "b", index: i });
            }
            let mut z = [0.0f64; 16];
            for row in 0..3 {
                for col in 0..4 {
                    let mut acc = p[row * 4] * q[col] + p[row * 4 + 1] * q[4 + col];
                    acc += p[row * 4 + 2] * q[8 + col];
                    if col == 3 {
                        acc += p[row * 4 + 3];
                    }
                    z[row * 4 + col] = acc;
                }
            }
            z[15] = 1.0;
            *r = store(z);
        }
        Ok(())
    })
}

/// Twists `(ω, v)` (scipy's exponential coordinates) of 4×4 homogeneous matrices
/// (`m.len() == 16 · out.len()`): [`as_exp_coords`] of [`from_matrix_into`]'s dual
/// quaternions, in one pass over blocks of items (the rotations of a block on the stack, no
/// intermediate array): the same values bit for bit, the same checks and errors.
pub fn frames_as_exp_coords_into<T: Real>(out: &mut [[T; 6]], m: &[T]) -> Result<()> {
    const BLOCK: usize = 256;
    if m.len() != out.len() * 16 {
        return Err(CoreError::Length {
            arg: "m",
            expected: (out.len() * 16).to_string(),
            got: m.len(),
        });
    }
    crate::par::run(out, |start, chunk| {
        let mut q = [[T::from_f64(0.0); 4]; BLOCK];
        for (b, oc) in chunk.chunks_mut(BLOCK).enumerate() {
            let s = start + b * BLOCK;
            let qb = &mut q[..oc.len()];
            crate::matrix::from_matrix_block(qb, &m[s * 16..(s + oc.len()) * 16], s, 4)?;
            for (k, o) in oc.iter_mut().enumerate() {
                let i = s + k;
                let t = [m[i * 16 + 3], m[i * 16 + 7], m[i * 16 + 11]].map(|v| v.to_f64());
                // as from_matrix_into stores it, then as as_exp_coords_into reads it
                let d: [T; 8] = store(from_rt(quat::normalize(load(&qb[k])), t));
                *o = store(as_exp_coords(&quat_norm_dq(load(&d))));
            }
        }
        Ok(())
    })
}

/// Points `x` (3-vectors) moved by rigid 4×4 row-major matrices `m`: `R x + t`, or with
/// `inverse` `Rᵀ (x − t)`; each input `n` items or one. Any finite values.
pub fn frames_apply_into<T: Real>(
    out: &mut [[T; 3]],
    m: &[T],
    x: &[[T; 3]],
    inverse: bool,
) -> Result<()> {
    let (mm, _) = m.as_chunks::<16>();
    check_len("matrix", mm, out.len())?;
    check_len("x", x, out.len())?;
    check_finite_n("matrix", mm)?; // (per matrix: the error names the item)
    check_finite_n("x", x)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            let a = at(mm, i).map(|v| v.to_f64());
            let v = load(at(x, i));
            *o = store(if inverse {
                let d = [v[0] - a[3], v[1] - a[7], v[2] - a[11]];
                std::array::from_fn(|c| a[c] * d[0] + a[4 + c] * d[1] + a[8 + c] * d[2])
            } else {
                std::array::from_fn(|r| {
                    a[r * 4] * v[0] + a[r * 4 + 1] * v[1] + a[r * 4 + 2] * v[2] + a[r * 4 + 3]
                })
            });
        }
        Ok(())
    })
}

/// Batch [`as_matrix`] into 4×4 row-major matrices (`out.len() == 16 · s.len()`).
pub fn as_matrix_into<T: Real>(out: &mut [T], s: &[[T; 8]]) -> Result<()> {
    if out.len() != s.len() * 16 {
        return Err(CoreError::Length {
            arg: "out",
            expected: (s.len() * 16).to_string(),
            got: out.len(),
        });
    }
    check_unit_dq("s", s)?;
    for (i, x) in s.iter().enumerate() {
        let m = as_matrix(&load(x));
        for j in 0..16 {
            out[i * 16 + j] = T::from_f64(m[j]);
        }
    }
    Ok(())
}

/// Batch [`as_exp_coords`] (twists `(ω, v)`) of unit dual quaternions.
pub fn as_exp_coords_into<T: Real>(out: &mut [[T; 6]], s: &[[T; 8]]) -> Result<()> {
    check_len("s", s, out.len())?;
    check_unit_dq("s", s)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            *o = store(as_exp_coords(&quat_norm_dq(load(at(s, start + k)))));
        }
        Ok(())
    })
}

/// Batch [`from_exp_coords`] of finite twists.
pub fn from_exp_coords_into<T: Real>(out: &mut [[T; 8]], x: &[[T; 6]]) -> Result<()> {
    check_len("x", x, out.len())?;
    check_finite_n("x", x)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            *o = store(from_exp_coords(load(at(x, start + k))));
        }
        Ok(())
    })
}

/// Batch [`power`]: `σ^u` for unit dual quaternions and finite exponents.
pub fn power_into<T: Real>(out: &mut [[T; 8]], s: &[[T; 8]], u: &[T]) -> Result<()> {
    check_len("s", s, out.len())?;
    check_len("u", u, out.len())?;
    check_unit_dq("s", s)?;
    check_finite("u", u)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            *o = store(power(&quat_norm_dq(load(at(s, i))), at(u, i).to_f64()));
        }
        Ok(())
    })
}

/// A validated unit dual quaternion made unit to rounding (the tolerance admits 1e-6).
#[inline(always)]
fn quat_norm_dq(s: Dq) -> Dq {
    normalize(&s)
}

/// The items of a pair kernel: both ends unit dual quaternions, `t` finite; on the oriented
/// path a full turn between the ends (`r0* r1 = −1`) has no unique screw.
fn check_pair<T: Real>(n: usize, s0: &[[T; 8]], s1: &[[T; 8]], t: &[T], path: Path) -> Result<()> {
    check_len("s0", s0, n)?;
    check_len("s1", s1, n)?;
    check_len("t", t, n)?;
    check_unit_dq("s0", s0)?;
    check_unit_dq("s1", s1)?;
    check_finite("t", t)?;
    if path == Path::Oriented {
        for i in 0..n {
            let a = real(&load(at(s0, i)));
            let b = real(&load(at(s1, i)));
            let d = quat::mul(quat::conj(a), b);
            if d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0 && d[3] < 0.0 {
                return Err(CoreError::Degenerate {
                    arg: "s1",
                    index: i,
                    what: "is a full turn from s0 on the oriented path (real parts antipodal): \
                           no unique screw joins them; use path=\"short\""
                        .into(),
                });
            }
        }
    }
    Ok(())
}

/// The pair loop of [`sclerp_into`] and [`dlb_into`]: `t = 0` gives `s0` as given, `t = 1`
/// the end `path` reaches, any other `t` `mid(s0, s1, t)`.
fn pairs_into<T: Real>(
    out: &mut [[T; 8]],
    s0: &[[T; 8]],
    s1: &[[T; 8]],
    t: &[T],
    path: Path,
    mid: impl Fn(Dq, Dq, f64) -> Dq + Sync,
) -> Result<()> {
    check_pair(out.len(), s0, s1, t, path)?;
    crate::par::run(out, |start, chunk| {
        for (k, o) in chunk.iter_mut().enumerate() {
            let i = start + k;
            let tt = at(t, i).to_f64();
            let (x0, x1) = (at(s0, i), at(s1, i));
            *o = if tt == 0.0 {
                *x0
            } else if tt == 1.0 {
                store(path_end(&load(x0), &load(x1), path))
            } else {
                store(mid(load(x0), load(x1), tt))
            };
        }
        Ok(())
    })
}

/// Batch [`sclerp`]: `s0`, `s1` unit dual quaternions, `t` finite (each `out.len()` items or
/// one). The validated inputs are made unit to rounding before interpolating; `t = 0` and
/// `t = 1` return the ends as given.
pub fn sclerp_into<T: Real>(
    out: &mut [[T; 8]],
    s0: &[[T; 8]],
    s1: &[[T; 8]],
    t: &[T],
    path: Path,
) -> Result<()> {
    pairs_into(out, s0, s1, t, path, |a, b, tt| {
        sclerp(&quat_norm_dq(a), &quat_norm_dq(b), tt, path)
    })
}

/// Batch [`dlb`] of pairs: as [`sclerp_into`].
pub fn dlb_into<T: Real>(
    out: &mut [[T; 8]],
    s0: &[[T; 8]],
    s1: &[[T; 8]],
    t: &[T],
    path: Path,
) -> Result<()> {
    pairs_into(out, s0, s1, t, path, |a, b, tt| dlb(&a, &b, tt, path))
}

/// Batch [`blend`]: `s` holds `out.len()` groups of `len` consecutive unit dual quaternions;
/// `weights` one finite weight per item of `s` (or one for all). A group whose weights sum to
/// zero, or whose blend has a zero real part, is a [`CoreError::Degenerate`] naming the
/// group's first weight.
pub fn blend_into<T: Real>(
    out: &mut [[T; 8]],
    s: &[[T; 8]],
    weights: &[T],
    len: usize,
) -> Result<()> {
    if len == 0 {
        return Err(CoreError::Length {
            arg: "s",
            expected: "at least 1 motion per blend".into(),
            got: 0,
        });
    }
    if s.len() != out.len() * len {
        return Err(CoreError::Length {
            arg: "s",
            expected: (out.len() * len).to_string(),
            got: s.len(),
        });
    }
    if weights.len() != s.len() && weights.len() != 1 {
        return Err(CoreError::Length {
            arg: "weights",
            expected: format!("{} or 1", s.len()),
            got: weights.len(),
        });
    }
    check_unit_dq("s", s)?;
    check_finite("weights", weights)?;
    crate::par::run(out, |start, chunk| {
        let mut buf: Vec<Dq> = Vec::with_capacity(len);
        for (k, o) in chunk.iter_mut().enumerate() {
            let g = start + k;
            let first = g * len;
            buf.clear();
            buf.extend(s[first..first + len].iter().map(|x| quat_norm_dq(load(x))));
            let w = |i: usize| at(weights, first + i).to_f64();
            match blend(&buf, w) {
                Some(b) => *o = store(b),
                None => {
                    return Err(CoreError::Degenerate {
                        arg: "weights",
                        index: if weights.len() == 1 { 0 } else { first },
                        what: "starts a blend whose weights sum to zero (or whose blended \
                               rotation is zero): it has no rigid motion"
                            .into(),
                    })
                }
            }
        }
        Ok(())
    })
}

/// Batch validation [`check_frames`] (kept here for the rigid and scipy-compatible layers).
pub fn check_frames_into<T: Real>(m: &[T], dim: usize) -> Result<()> {
    check_frames("matrix", m, dim)
}
