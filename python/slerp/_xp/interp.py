"""The two-rotation interpolators (``slerp.interp``) in any array-API namespace.

Slerp as the core computes it: both ends normalised (``a = q0/‖q0‖``, ``b = q1'/‖q1'‖``, with
``q1'`` the path end: ``-q1`` on the short path when ``q0·q1 < 0``, ``q1`` at ``q0·q1 = 0``),
``Ω = 2·atan2(‖a−b‖, ‖a+b‖)`` and the weights ``(1−t)·sinc((1−t)Ω)/sinc Ω`` and
``t·sinc(tΩ)/sinc Ω``. For derivatives the weights are written as functions of ``Ω²`` (even
functions of Ω), and ``Ω²`` below ``Ω ≈ 2e-5`` comes from its series in ``‖a−b‖²/‖a+b‖²``:
value, gradient and second derivatives are finite and exact at equal inputs (Ω = 0), where
``√`` of the squared distance would have none. Endpoints: ``t = 0`` gives ``q0`` and ``t = 1``
the path end as given (to rounding), with the derivative in ``t`` the slerp's own.
"""

from __future__ import annotations

import sys
from typing import Any

from slerp._xp._base import (
    Args,
    batch,
    broadcast,
    check_core,
    not_unit,
    sinc_sq,
    sumsq,
)

_Q = "quaternions in (x, y, z, w) order"


def _np() -> Any:
    """The numpy twins (for their errors): the public module that called here, already
    loaded (looked up, not imported: no import circle)."""
    return sys.modules["slerp.interp"]


def _pair(xp: Any, q0: Any, q1: Any, t: Any) -> tuple[Args, Any, Any, Any]:
    a = Args(xp, q0, q1, t)
    q0_, q1_, t_ = a.values
    check_core(q0_, "q0", (4,), _Q)
    check_core(q1_, "q1", (4,), _Q)
    broadcast({"q0": batch(q0_, 1), "q1": batch(q1_, 1), "t": tuple(t_.shape)})
    return a, q0_, q1_, t_


def _path(xp: Any, path: Any) -> bool:
    from slerp._array import check_choice
    from slerp.options import PATHS

    return check_choice("path", path, PATHS) == "short"


def path_end(xp: Any, q0: Any, q1: Any, short: bool) -> Any:
    """``q1``, or ``-q1`` on the short path when ``q0·q1 < 0`` (no flip at 0)."""
    if not short:
        return q1
    d = xp.sum(q0 * q1, axis=-1)
    return xp.where((d < 0)[..., None], -q1, q1)


def _unit(xp: Any, q: Any) -> Any:
    n2 = sumsq(xp, q)
    return q / xp.sqrt(xp.where(n2 > 0, n2, xp.ones_like(n2)))[..., None]


def omega_sq(xp: Any, a: Any, b: Any) -> tuple[Any, Any]:
    """``Ω²`` (smooth at Ω = 0) and ``‖a+b‖²`` of unit vectors ``a``, ``b``."""
    d2 = sumsq(xp, a - b)
    c2 = sumsq(xp, a + b)
    c2s = xp.where(c2 > 0, c2, xp.ones_like(c2))
    u2 = d2 / c2s  # tan²(Ω/2)
    small = u2 < 1e-10
    # atan(u)² = u² − (2/3)u⁴ + (23/45)u⁶ − …: Ω² = 4·atan(u)²
    series = 4.0 * u2 * (1.0 - u2 * (2.0 / 3.0 - u2 * (23.0 / 45.0)))
    d2s = xp.where(small, xp.ones_like(d2), d2)
    om = 2.0 * xp.atan2(xp.sqrt(d2s), xp.sqrt(c2))
    return xp.where(small, series, om * om), c2


def weights(xp: Any, om2: Any, t: Any) -> tuple[Any, Any]:
    """The slerp weights ``(1−t)·sinc((1−t)Ω)/sinc Ω`` and ``t·sinc(tΩ)/sinc Ω`` from Ω²."""
    s = sinc_sq(xp, om2)
    u = 1.0 - t
    return u * sinc_sq(xp, u * u * om2) / s, t * sinc_sq(xp, t * t * om2) / s


def arc_blend(xp: Any, q0: Any, e1: Any, t: Any) -> tuple[Any, Any]:
    """``slerp`` of ``q0`` to the end ``e1`` (no flip here), endpoints as given; and the
    ``‖a+b‖²`` of the normalised ends (0 for antipodal ends)."""
    a = _unit(xp, q0)
    b = _unit(xp, e1)
    om2, c2 = omega_sq(xp, a, b)
    w0, w1 = weights(xp, om2, t)
    r = w0[..., None] * a + w1[..., None] * b
    # exact ends as given: r is a at t = 0 and b at t = 1; the corrections do not depend on
    # t, so the derivative in t stays the slerp's
    zero = xp.zeros_like(r)
    r = (
        r
        + xp.where((t == 0)[..., None], q0 - a, zero)
        + xp.where((t == 1)[..., None], e1 - b, zero)
    )
    return r, c2


def _checks(xp: Any, a: Args, q0: Any, q1: Any, t: Any) -> Any:
    tol = a.unit_tol
    return not_unit(xp, q0, tol) | not_unit(xp, q1, tol) | ~xp.isfinite(t)


def slerp(xp: Any, q0: Any, q1: Any, t: Any, path: Any = "short", out: Any = None) -> Any:
    short = _path(xp, path)
    _no_out(out)
    a, q0_, q1_, t_ = _pair(xp, q0, q1, t)
    e1 = path_end(xp, q0_, q1_, short)
    r, c2 = arc_blend(xp, q0_, e1, t_)
    bad = _checks(xp, a, q0_, q1_, t_) | (c2 == 0)
    return a.finish(r, bad, _np().slerp, q0, q1, t, path)


def nlerp(xp: Any, q0: Any, q1: Any, t: Any, path: Any = "short", out: Any = None) -> Any:
    short = _path(xp, path)
    _no_out(out)
    a, q0_, q1_, t_ = _pair(xp, q0, q1, t)
    e1 = path_end(xp, q0_, q1_, short)
    tt = t_[..., None]
    line = (1.0 - tt) * q0_ + tt * e1
    n2 = sumsq(xp, line)
    r = _unit(xp, line)
    zero = xp.zeros_like(r)
    # exact ends as given, by t-independent corrections (the derivative in t stays nlerp's)
    r = r + xp.where(tt == 0, q0_ - _unit(xp, q0_), zero)
    r = r + xp.where(tt == 1, e1 - _unit(xp, e1), zero)
    bad = _checks(xp, a, q0_, q1_, t_) | (n2 == 0)
    return a.finish(r, bad, _np().nlerp, q0, q1, t, path)


def lerp(xp: Any, q0: Any, q1: Any, t: Any, out: Any = None) -> Any:
    _no_out(out)
    a, q0_, q1_, t_ = _pair(xp, q0, q1, t)
    tt = t_[..., None]
    r = (1.0 - tt) * q0_ + tt * q1_
    bad = _checks(xp, a, q0_, q1_, t_)
    return a.finish(r, bad, _np().lerp, q0, q1, t)


def slerp_nd(xp: Any, p0: Any, p1: Any, t: Any) -> Any:
    from slerp.errors import InvalidArgumentError

    a = Args(xp, p0, p1, t)
    p0_, p1_, t_ = a.values
    s0, s1 = tuple(p0_.shape), tuple(p1_.shape)
    if len(s0) < 1 or len(s1) < 1 or s0[-1] != s1[-1] or s0[-1] < 2:
        raise InvalidArgumentError(
            f"p0 and p1 must have shape (..., n) with the same n >= 2, got shapes {s0} and {s1}"
        )
    broadcast({"p0": s0[:-1], "p1": s1[:-1], "t": tuple(t_.shape)})
    r, c2 = arc_blend(xp, p0_, p1_, t_)
    bad = _checks(xp, a, p0_, p1_, t_) | (c2 == 0)
    return a.finish(r, bad, _np().slerp_nd, p0, p1, t)


def _no_out(out: Any) -> None:
    if out is not None:
        raise TypeError(
            "out= is for numpy arrays only (the array-API path returns new arrays: JAX arrays "
            "are immutable and autograd needs the result as a new tensor)"
        )
