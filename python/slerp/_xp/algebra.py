"""The quaternion algebra (``slerp.algebra``) in any array-API namespace.

The same formulas as the core (``crates/slerp-core/src/base/quat.rs``); the numpy functions'
docstrings state them. Differentiable: ``‖v‖`` of the vector part goes through
:func:`~slerp._xp._base.safe_norm` and ``sin‖v‖/‖v‖`` through ``sinc`` of ``‖v‖²``, so the
gradients at the identity are finite and exact.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from slerp._xp._base import (
    Args,
    batch,
    broadcast,
    check_core,
    not_finite,
    not_unit,
    safe_norm,
    sinc_sq,
    sumsq,
    unstack4,
)

_Q = "quaternions in (x, y, z, w) order"


def _np() -> Any:
    """The numpy twins (for their errors): the public module that called here, already
    loaded (looked up, not imported: no import circle)."""
    return sys.modules["slerp.algebra"]


def mul(xp: Any, p: Any, q: Any) -> Any:
    """Hamilton product of (x, y, z, w) arrays (broadcasting)."""
    px, py, pz, pw = unstack4(p)
    qx, qy, qz, qw = unstack4(q)
    return xp.stack(
        [
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz,
        ],
        axis=-1,
    )


def conj(xp: Any, q: Any) -> Any:
    return xp.concat([-q[..., :3], q[..., 3:]], axis=-1)


def _two(xp: Any, p: Any, q: Any) -> tuple[Args, Any, Any]:
    a = Args(xp, p, q)
    p_, q_ = a.values
    check_core(p_, "p", (4,), _Q)
    check_core(q_, "q", (4,), _Q)
    broadcast({"p": batch(p_, 1), "q": batch(q_, 1)})
    return a, p_, q_


def _one(xp: Any, q: Any) -> tuple[Args, Any]:
    a = Args(xp, q)
    (q_,) = a.values
    check_core(q_, "q", (4,), _Q)
    return a, q_


def multiply(xp: Any, p: Any, q: Any) -> Any:
    a, p_, q_ = _two(xp, p, q)
    r = mul(xp, p_, q_)
    bad = not_finite(xp, p_, 1) | not_finite(xp, q_, 1)
    return a.finish(r, bad, _np().multiply, p, q)


def dot(xp: Any, p: Any, q: Any) -> Any:
    a, p_, q_ = _two(xp, p, q)
    r = xp.sum(p_ * q_, axis=-1)
    bad = not_finite(xp, p_, 1) | not_finite(xp, q_, 1)
    return a.finish(r, bad, _np().dot, p, q)


def arc(xp: Any, p: Any, q: Any) -> Any:
    """Ω = 2·atan2(‖p−q‖, ‖p+q‖) in [0, π] (gradient 0 at p = q, the subgradient)."""
    return 2.0 * xp.atan2(safe_norm(xp, p - q), safe_norm(xp, p + q))


def angle(xp: Any, p: Any, q: Any) -> Any:
    """4·atan2(min(‖p−q‖, ‖p+q‖), max(...)); at p = ±q the subgradient 0, not NaN."""
    d = safe_norm(xp, p - q)
    s = safe_norm(xp, p + q)
    return 4.0 * xp.atan2(xp.minimum(d, s), xp.maximum(d, s))


def angle_between(xp: Any, p: Any, q: Any) -> Any:
    a, p_, q_ = _two(xp, p, q)
    r = angle(xp, p_, q_)
    bad = not_unit(xp, p_, a.unit_tol) | not_unit(xp, q_, a.unit_tol)
    return a.finish(r, bad, _np().angle_between, p, q)


def conjugate(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q)
    return a.finish(conj(xp, q_), not_finite(xp, q_, 1), _np().conjugate, q)


def inverse(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q)
    n2 = sumsq(xp, q_)
    zero = n2 == 0
    r = conj(xp, q_) / xp.where(zero, xp.ones_like(n2), n2)[..., None]
    return a.finish(r, zero | not_finite(xp, q_, 1), _np().inverse, q)


def unit(xp: Any, q: Any) -> Any:
    """``q / ‖q‖`` with the division guarded (zero rows give 0, not NaN)."""
    n = safe_norm(xp, q)
    return q / xp.where(n > 0, n, xp.ones_like(n))[..., None]


def normalize(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q)
    bad = (sumsq(xp, q_) == 0) | not_finite(xp, q_, 1)
    return a.finish(unit(xp, q_), bad, _np().normalize, q)


def qexp(xp: Any, q: Any) -> Any:
    """``e^w (cos‖v‖ + v̂ sin‖v‖)``, smooth at ``v = 0``."""
    v2 = sumsq(xp, q[..., :3])
    ew = xp.exp(q[..., 3])
    s = ew * sinc_sq(xp, v2)
    # cos‖v‖ = cos of √v²: smooth through its own series near 0
    small = v2 < 1e-8
    v2s = xp.where(small, xp.ones_like(v2), v2)
    c = xp.where(small, 1.0 - v2 / 2.0 + v2 * v2 / 24.0, xp.cos(xp.sqrt(v2s)))
    return xp.concat([q[..., :3] * s[..., None], (ew * c)[..., None]], axis=-1)


def qlog(xp: Any, q: Any) -> Any:
    """``ln‖q‖ + v̂ atan2(‖v‖, w)``; ``v = 0``: ``v/w`` for ``w > 0`` (exact: zero) and the
    x axis ``(π, 0, 0)`` for a negative real ``q``, as the core."""
    v = q[..., :3]
    w = q[..., 3]
    a = safe_norm(xp, v)
    n2 = sumsq(xp, q)
    pos = a > 0
    a_s = xp.where(pos, a, xp.ones_like(a))
    # angle / |v|: atan2(a, w)/a, with its limit 1/w as a → 0 for w > 0 (smooth there)
    factor = xp.where(pos, xp.atan2(a, w) / a_s, 1.0 / xp.where(w != 0, w, xp.ones_like(w)))
    vec = v * factor[..., None]
    negreal = (~pos) & (w <= 0)
    pi_x = xp.stack([xp.full_like(w, math.pi), xp.zeros_like(w), xp.zeros_like(w)], axis=-1)
    vec = xp.where(negreal[..., None], pi_x, vec)
    ln = 0.5 * xp.log(xp.where(n2 > 0, n2, xp.ones_like(n2)))
    return xp.concat([vec, ln[..., None]], axis=-1)


def exp(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q)
    return a.finish(qexp(xp, q_), not_finite(xp, q_, 1), _np().exp, q)


def log(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q)
    bad = (sumsq(xp, q_) == 0) | not_finite(xp, q_, 1)
    return a.finish(qlog(xp, q_), bad, _np().log, q)


def power(xp: Any, q: Any, t: Any) -> Any:
    a = Args(xp, q, t)
    q_, t_ = a.values
    check_core(q_, "q", (4,), _Q)
    broadcast({"q": batch(q_, 1), "t": tuple(t_.shape)})
    r = qexp(xp, qlog(xp, q_) * t_[..., None])
    bad = (sumsq(xp, q_) == 0) | not_finite(xp, q_, 1) | ~xp.isfinite(t_)
    return a.finish(r, bad, _np().power, q, t)


def canonical_sign(xp: Any, q: Any) -> Any:
    """+1 or −1 per quaternion: the sign that makes ``w > 0`` (else the first non-zero of x,
    y, z positive)."""
    x, y, z, w = unstack4(q)
    key = xp.where(w != 0, w, xp.where(x != 0, x, xp.where(y != 0, y, z)))
    return xp.where(key < 0, -xp.ones_like(key), xp.ones_like(key))


def canonical(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q)
    r = q_ * canonical_sign(xp, q_)[..., None]
    return a.finish(r, not_finite(xp, q_, 1), _np().canonical, q)


def unflip(xp: Any, q: Any, axis: int = 0) -> Any:
    """Sign-continuous along ``axis``: the parity of the sign changes so far (a cumulative
    sum: no loop, so it runs under jit)."""
    a, q_ = _one(xp, q)
    if not isinstance(axis, int) or isinstance(axis, bool):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    nd = q_.ndim - 1
    if nd == 0:
        from slerp.errors import InvalidArgumentError

        raise InvalidArgumentError("q must have at least one axis besides the last, got shape (4,)")
    ax = axis + q_.ndim if axis < 0 else axis
    if not 0 <= ax < nd:
        from slerp.errors import InvalidArgumentError

        raise InvalidArgumentError(
            f"axis {axis} is out of range for q of shape {tuple(q_.shape)} (an axis of q other "
            "than the last, which holds x, y, z, w)"
        )
    m = xp.moveaxis(q_, ax, -2)
    d = xp.sum(m[..., 1:, :] * m[..., :-1, :], axis=-1)
    neg = xp.astype(d < 0, a.dtype)
    zero = xp.zeros_like(neg[..., :1])
    flips = xp.cumulative_sum(xp.concat([zero, neg], axis=-1), axis=-1)
    sign = 1.0 - 2.0 * (flips - 2.0 * xp.floor(flips / 2.0))
    r = xp.moveaxis(m * sign[..., None], -2, ax)
    return a.finish(r, not_finite(xp, q_, 1), _np().unflip, q, axis)
