"""Vectors (``slerp.vectors``: ``rotate``, ``magnitude``) in any array-API namespace."""

from __future__ import annotations

import sys
from typing import Any

from slerp._xp import algebra as _alg
from slerp._xp._base import Args, batch, broadcast, check_core, not_finite, not_unit
from slerp._xp.convert import matrix_of

_Q = "quaternions in (x, y, z, w) order"


def _np() -> Any:
    """The numpy twins (for their errors): the public module that called here, already
    loaded (looked up, not imported: no import circle)."""
    return sys.modules["slerp.vectors"]


def rotate(xp: Any, q: Any, v: Any, inverse: bool = False) -> Any:
    """``M v`` with ``M`` the matrix of ``q/‖q‖`` (transposed for ``inverse``)."""
    from slerp._array import check_bool

    inv = check_bool("inverse", inverse)
    a = Args(xp, q, v)
    q_, v_ = a.values
    check_core(q_, "q", (4,), _Q)
    check_core(v_, "v", (3,), "3-vectors")
    broadcast({"q": batch(q_, 1), "v": batch(v_, 1)})
    m = matrix_of(xp, q_)
    if inv:
        m = xp.matrix_transpose(m)
    r = xp.sum(m * v_[..., None, :], axis=-1)
    bad = not_unit(xp, q_, a.unit_tol) | not_finite(xp, v_, 1)
    return a.finish(r, bad, _np().rotate, q, v, inverse)


def magnitude(xp: Any, q: Any) -> Any:
    a = Args(xp, q)
    (q_,) = a.values
    check_core(q_, "q", (4,), _Q)
    ident = xp.asarray([0.0, 0.0, 0.0, 1.0], dtype=a.dtype, device=a.device)
    r = _alg.angle(xp, ident, q_)
    return a.finish(r, not_unit(xp, q_, a.unit_tol), _np().magnitude, q)
