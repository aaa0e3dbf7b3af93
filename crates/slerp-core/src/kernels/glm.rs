//! GLM's quaternion `mix`, `slerp` and `lerp`, reproduced operation for operation in the
//! storage precision (f32 arithmetic for f32), so that numbers from C++ code written with GLM
//! can be reproduced. These are *compatibility* functions: they keep GLM's choices, including
//! `acos` of the dot product and a switch to component-wise linear interpolation when
//! `cos θ > 1 − ε` (ε the type's machine epsilon). Prefer [`crate::interp`] for new work.
//!
//! | GLM | here | path | near θ = 0 |
//! |---|---|---|---|
//! | `mix(x, y, a)` | [`mix`] | as given (long way when x·y < 0) | linear blend, not normalised |
//! | `slerp(x, y, a)` | [`slerp`] | shortest (negates y when x·y < 0) | linear blend, not normalised |
//! | `lerp(x, y, a)` | [`lerp`] | as given | always linear, not normalised |
//!
//! GLM asserts `0 ≤ a ≤ 1` in `lerp` (debug builds only); here `lerp` computes the same
//! expression for any `a`. For (nearly) antipodal inputs, `x·y < −1 + ε` — the mirror image of
//! GLM's own linear-branch cutoff — GLM's `mix` divides by `sin(acos(x·y)) ≈ 0` and returns
//! garbage (a finite meaningless quaternion, inf or NaN). The scalar functions here return what
//! GLM computes; [`glm_into`] rejects such inputs with an error instead.

use num_traits::Float;

use crate::batch::{at, check_finite, check_finite_n, check_len};
use crate::error::{CoreError, Result};

/// GLM's `dot` for quaternions: `(w·w' + x·x') + (y·y' + z·z')`, in that order.
#[inline]
fn gdot<F: Float>(p: [F; 4], q: [F; 4]) -> F {
    (p[3] * q[3] + p[0] * q[0]) + (p[1] * q[1] + p[2] * q[2])
}

#[inline]
fn gmix<F: Float>(x: F, y: F, a: F) -> F {
    x * (F::one() - a) + y * a
}

#[inline]
fn sin_blend<F: Float>(x: [F; 4], y: [F; 4], a: F, cos_theta: F) -> [F; 4] {
    let angle = cos_theta.acos();
    let s0 = ((F::one() - a) * angle).sin();
    let s1 = (a * angle).sin();
    let d = angle.sin();
    std::array::from_fn(|k| (s0 * x[k] + s1 * y[k]) / d)
}

/// GLM `mix(x, y, a)`.
pub fn mix<F: Float>(x: [F; 4], y: [F; 4], a: F) -> [F; 4] {
    let c = gdot(x, y);
    if c > F::one() - F::epsilon() {
        std::array::from_fn(|k| gmix(x[k], y[k], a))
    } else {
        sin_blend(x, y, a, c)
    }
}

/// GLM `slerp(x, y, a)` (shortest path).
pub fn slerp<F: Float>(x: [F; 4], y: [F; 4], a: F) -> [F; 4] {
    let mut z = y;
    let mut c = gdot(x, y);
    if c < F::zero() {
        z = y.map(|v| -v);
        c = -c;
    }
    if c > F::one() - F::epsilon() {
        std::array::from_fn(|k| gmix(x[k], z[k], a))
    } else {
        sin_blend(x, z, a, c)
    }
}

/// GLM `lerp(x, y, a)`: `x (1 − a) + y a`.
pub fn lerp<F: Float>(x: [F; 4], y: [F; 4], a: F) -> [F; 4] {
    std::array::from_fn(|k| x[k] * (F::one() - a) + y[k] * a)
}

/// Which GLM function a batch call runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GlmOp {
    /// `mix`
    Mix,
    /// `slerp`
    Slerp,
    /// `lerp`
    Lerp,
}

/// Batch GLM op with length-1 broadcasting, in the storage precision. Inputs must be finite
/// (GLM itself does not require unit quaternions, and neither does this).
pub fn glm_into<F: Float + crate::real::Real>(
    out: &mut [[F; 4]],
    x: &[[F; 4]],
    y: &[[F; 4]],
    a: &[F],
    op: GlmOp,
) -> Result<()> {
    let n = out.len();
    check_len("x", x, n)?;
    check_len("y", y, n)?;
    check_len("a", a, n)?;
    check_finite_n("x", x)?;
    check_finite_n("y", y)?;
    check_finite("a", a)?;
    if op == GlmOp::Mix {
        let lim = F::epsilon() - F::one();
        if let Some(index) = (0..n).find(|&i| gdot(*at(x, i), *at(y, i)) <= lim) {
            return Err(CoreError::Degenerate {
                arg: "y",
                index,
                what: "is (nearly) antipodal to x (x·y <= -1 + eps): GLM's mix divides by \
                       sin(acos(x·y)) ~ 0 here and its result is meaningless"
                    .into(),
            });
        }
    }
    for (i, o) in out.iter_mut().enumerate() {
        let (p, q, s) = (*at(x, i), *at(y, i), *at(a, i));
        *o = match op {
            GlmOp::Mix => mix(p, q, s),
            GlmOp::Slerp => slerp(p, q, s),
            GlmOp::Lerp => lerp(p, q, s),
        };
    }
    if let Some(index) = out.iter().position(|q| q.iter().any(|v| !v.is_finite())) {
        return Err(CoreError::Degenerate {
            arg: "y",
            index,
            what: "is (nearly) antipodal to x: GLM's formula divides by sin(pi) here and gives a \
                   non-finite result"
                .into(),
        });
    }
    Ok(())
}
