"""Quaternion algebra on arrays of shape (..., 4) in (x, y, z, w) order (Hamilton product).

Every function broadcasts its arguments under numpy rules, keeps float32 as float32 (anything
else becomes float64), never modifies its inputs and returns new arrays.
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np

from slerp import _xp
from slerp._array import (
    Batch,
    as_real_array,
    check_core,
    kernels,
    relocate,
    result_dtype,
    small_error,
)
from slerp._core import small as _small
from slerp._typing import Array32, Array64, ArrayLike, Real32, Scalar32, Scalar64
from slerp._xp import algebra as _xpa
from slerp.errors import InvalidArgumentError, SlerpError

_ND = np.ndarray  # the array-API hook's exact type test

__all__ = [
    "angle_between",
    "canonical",
    "conjugate",
    "dot",
    "exp",
    "inverse",
    "log",
    "multiply",
    "normalize",
    "power",
    "unflip",
]

_Q = "quaternions in (x, y, z, w) order"


def _relocated(e: SlerpError, x: Any, core: int, *names: str) -> SlerpError:
    """A fast-path core error relocated as the general path does: every argument named has
    the batch shape of ``x`` less its ``core`` trailing dimensions."""
    shape = tuple(np.shape(x))
    batch = shape[: len(shape) - core]
    return relocate(e, batch, dict.fromkeys(names, batch))


def _quat(x: Any, name: str) -> np.ndarray:
    a = as_real_array(x, name)
    check_core(a, name, (4,), _Q)
    return a


def _binary(op: str, p: Any, q: Any, core_out: tuple[int, ...]) -> Any:
    dt = result_dtype(p, q)
    b = Batch(dt, {"p": (_quat(p, "p"), (4,)), "q": (_quat(q, "q"), (4,))})
    out = b.empty(core_out)
    b.call(getattr(kernels(dt), op), out, b["p"], b["q"])
    return b.shaped(out, core_out)


def _unary(op: str, q: Any) -> Any:
    a = _quat(q, "q")  # (checked first: a ragged list is a TypeError naming q)
    dt = result_dtype(q)
    b = Batch(dt, {"q": (a, (4,))})
    out = b.empty((4,))
    b.call(kernels(dt).unary, op, out, b["q"])
    return b.shaped(out, (4,))


@overload
def multiply(p: Array32, q: Array32) -> Array32: ...
@overload
def multiply(p: ArrayLike, q: ArrayLike) -> Array64: ...
def multiply(p: ArrayLike, q: ArrayLike) -> Any:
    """Hamilton product ``p q``: the rotation ``q`` followed by ``p``.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions (x, y, z, w); any finite values.

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np, slerp
    >>> i = np.array([1.0, 0, 0, 0]); j = np.array([0, 1.0, 0, 0])
    >>> slerp.multiply(i, j)  # i j = k
    array([0., 0., 1., 0.])
    """
    try:
        r = _small.quat2(0, p, q)
    except SlerpError as e:
        raise small_error(e, {"p": (p, 1), "q": (q, 1)}) from None
    if r is not None:
        return r
    if (xp := _xp.other(p, q)) is not None:
        return _xpa.multiply(xp, p, q)
    return _binary("multiply", p, q, (4,))


@overload
def dot(p: Array32, q: Array32) -> Scalar32: ...
@overload
def dot(p: ArrayLike, q: ArrayLike) -> Scalar64: ...
def dot(p: ArrayLike, q: ArrayLike) -> Any:
    """Euclidean dot product in R^4, ``cos Ω`` for unit quaternions.

    Examples
    --------
    >>> import slerp
    >>> float(slerp.dot([0, 0, 0, 1.0], [0, 0, 1.0, 0]))
    0.0
    """
    try:
        r = _small.quat2(1, p, q)
    except SlerpError as e:
        raise small_error(e, {"p": (p, 1), "q": (q, 1)}) from None
    if r is not None:
        return r
    if (xp := _xp.other(p, q)) is not None:
        return _xpa.dot(xp, p, q)
    return _binary("dot", p, q, ())


@overload
def angle_between(p: Array32, q: Array32) -> Scalar32: ...
@overload
def angle_between(p: ArrayLike, q: ArrayLike) -> Scalar64: ...
def angle_between(p: ArrayLike, q: ArrayLike) -> Any:
    """Rotation angle (radians, in [0, π]) taking ``p`` to ``q``; the same for ``q`` and ``-q``.

    Computed as ``4·atan2(min(‖p−q‖, ‖p+q‖), max(‖p−q‖, ‖p+q‖))``, accurate to a few ulps at
    every angle, including near 0 and near π where ``2·acos(|p·q|)`` loses half its digits.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Unit quaternions.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> round(float(slerp.angle_between([0, 0, 0, 1], q)), 12)
    1.570796326795
    >>> round(float(slerp.angle_between([0, 0, 0, 1], -q)), 12)  # -q: same rotation
    1.570796326795
    """
    try:
        r = _small.quat2(2, p, q)
    except SlerpError as e:
        raise small_error(e, {"p": (p, 1), "q": (q, 1)}) from None
    if r is not None:
        return r
    if (xp := _xp.other(p, q)) is not None:
        return _xpa.angle_between(xp, p, q)
    return _binary("angle_between", p, q, ())


@overload
def conjugate(q: Array32) -> Array32: ...
@overload
def conjugate(q: ArrayLike) -> Array64: ...
def conjugate(q: ArrayLike) -> Any:
    """Conjugate ``(-x, -y, -z, w)``: the inverse rotation of a unit quaternion.

    Examples
    --------
    >>> import slerp
    >>> slerp.conjugate([1.0, 2, 3, 4])
    array([-1., -2., -3.,  4.])
    """
    try:
        r = _small.quat1(0, q, False)
    except SlerpError as e:
        raise _relocated(e, q, 1, "q") from None
    if r is not None:
        return r
    if (xp := _xp.other(q)) is not None:
        return _xpa.conjugate(xp, q)
    return _unary("conjugate", q)


@overload
def inverse(q: Array32) -> Array32: ...
@overload
def inverse(q: ArrayLike) -> Array64: ...
def inverse(q: ArrayLike) -> Any:
    """Multiplicative inverse ``conj(q) / ‖q‖²``. The zero quaternion raises DegenerateError.

    Examples
    --------
    >>> import slerp
    >>> slerp.inverse([0, 0, 0, 2.0])
    array([-0. , -0. , -0. ,  0.5])
    """
    try:
        r = _small.quat1(1, q, False)
    except SlerpError as e:
        raise _relocated(e, q, 1, "q") from None
    if r is not None:
        return r
    if (xp := _xp.other(q)) is not None:
        return _xpa.inverse(xp, q)
    return _unary("inverse", q)


@overload
def normalize(q: Array32) -> Array32: ...
@overload
def normalize(q: ArrayLike) -> Array64: ...
def normalize(q: ArrayLike) -> Any:
    """``q / ‖q‖`` (no overflow for any finite input). The zero quaternion raises
    DegenerateError.

    Examples
    --------
    >>> import slerp
    >>> slerp.normalize([0, 0, 3.0, 4.0])
    array([0. , 0. , 0.6, 0.8])
    """
    try:
        r = _small.quat1(2, q, False)
    except SlerpError as e:
        raise _relocated(e, q, 1, "q") from None
    if r is not None:
        return r
    if (xp := _xp.other(q)) is not None:
        return _xpa.normalize(xp, q)
    return _unary("normalize", q)


@overload
def exp(q: Array32) -> Array32: ...
@overload
def exp(q: ArrayLike) -> Array64: ...
def exp(q: ArrayLike) -> Any:
    """Quaternion exponential ``e^w (cos‖v‖ + v̂ sin‖v‖)`` of ``q = (v, w)``.

    For a pure quaternion ``(Ω n̂, 0)`` this is the unit quaternion ``cos Ω + n̂ sin Ω``, the
    rotation by ``2Ω`` about ``n̂``. Accurate for ``‖v‖ → 0`` (no division by ‖v‖).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> slerp.exp([0, 0, np.pi / 4, 0]).round(6)
    array([0.      , 0.      , 0.707107, 0.707107])
    """
    if type(q) is not _ND and (xp := _xp.other(q)) is not None:
        return _xpa.exp(xp, q)
    return _unary("exp", q)


@overload
def log(q: Array32) -> Array32: ...
@overload
def log(q: ArrayLike) -> Array64: ...
def log(q: ArrayLike) -> Any:
    """Quaternion logarithm ``ln‖q‖ + v̂ atan2(‖v‖, w)`` (principal branch, ‖vector‖ ≤ π).

    For a negative real quaternion every axis is a logarithm; the x axis is returned:
    ``log((0, 0, 0, -1)) = (π, 0, 0, 0)``. The zero quaternion raises DegenerateError.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> slerp.log(slerp.exp([0, 0, 0.3, 0]))
    array([0. , 0. , 0.3, 0. ])
    """
    if type(q) is not _ND and (xp := _xp.other(q)) is not None:
        return _xpa.log(xp, q)
    return _unary("log", q)


@overload
def power(q: Array32, t: Real32) -> Array32: ...
@overload
def power(q: ArrayLike, t: ArrayLike) -> Array64: ...
def power(q: ArrayLike, t: ArrayLike) -> Any:
    """``q^t = exp(t log q)``; for unit ``q = cos Ω + v̂ sin Ω`` it is ``cos tΩ + v̂ sin tΩ``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Non-zero quaternions.
    t : array_like, shape (...)
        Exponents, broadcast against the batch shape of ``q``.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> np.allclose(slerp.power(q, 0.5), slerp.from_axis_angle([0, 0, 1], np.pi / 4))
    True
    """
    if (xp := _xp.other(q, t)) is not None:
        return _xpa.power(xp, q, t)
    dt = result_dtype(q, t)
    b = Batch(dt, {"q": (_quat(q, "q"), (4,)), "t": (as_real_array(t, "t"), ())})
    out = b.empty((4,))
    b.call(kernels(dt).power, out, b["q"], b["t"])
    return b.shaped(out, (4,))


@overload
def canonical(q: Array32) -> Array32: ...
@overload
def canonical(q: ArrayLike) -> Array64: ...
def canonical(q: ArrayLike) -> Any:
    """The sign of each quaternion with ``w > 0``; when ``w == 0``, the first non-zero of
    x, y, z is made positive (scipy's rule; ``-0.0`` counts as zero). ``q`` and the result are
    the same rotation.

    Examples
    --------
    >>> import slerp
    >>> slerp.canonical([0.0, -1.0, 0.0, 0.0])
    array([-0.,  1., -0., -0.])
    """
    if type(q) is not _ND and (xp := _xp.other(q)) is not None:
        return _xpa.canonical(xp, q)
    return _unary("canonical", q)


@overload
def unflip(q: Array32, axis: int = 0) -> Array32: ...
@overload
def unflip(q: ArrayLike, axis: int = 0) -> Array64: ...
def unflip(q: ArrayLike, axis: int = 0) -> Any:
    """Make a series of quaternions sign-continuous along ``axis``.

    The first quaternion along the axis is kept; each next one is negated when its dot product
    with the previous (already fixed) one is negative. The rotations are unchanged; the
    quaternion path no longer jumps between ``q`` and ``-q``, which every interpolator between
    neighbours needs.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    axis : int
        The axis of ``q`` along which the series runs; negative values count from the end as
        in numpy (``-2`` is the last batch axis). The last axis (x, y, z, w) is not allowed.

    Examples
    --------
    >>> import slerp
    >>> slerp.unflip([[0, 0, 0, 1.0], [0, 0, 0, -1.0], [0, 0, 0.6, -0.8]])
    array([[ 0. ,  0. ,  0. ,  1. ],
           [-0. , -0. , -0. ,  1. ],
           [-0. , -0. , -0.6,  0.8]])
    """
    if (xp := _xp.other(q, axis)) is not None:
        return _xpa.unflip(xp, q, axis)
    a = _quat(q, "q")
    dt = result_dtype(q)
    if not isinstance(axis, (int, np.integer)) or isinstance(axis, bool):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    nd = a.ndim - 1
    if nd == 0:
        raise InvalidArgumentError("q must have at least one axis besides the last, got shape (4,)")
    ax = int(axis)
    if ax < 0:
        ax += a.ndim
    if not 0 <= ax < nd:
        raise InvalidArgumentError(
            f"axis {axis} is out of range for q of shape {a.shape} (an axis of q other than the "
            "last, which holds x, y, z, w)"
        )
    moved = np.ascontiguousarray(np.moveaxis(a, ax, -2), dtype=dt)
    length = moved.shape[-2]
    flat = moved.reshape(-1, 4)
    out = np.empty_like(flat)
    if flat.shape[0]:
        try:
            kernels(dt).unflip(out, flat, length)
        except SlerpError as e:
            idx = [int(i) for i in np.unravel_index(e.index, moved.shape[:-1])]  # type: ignore[attr-defined]
            idx.insert(ax, idx.pop(-1))
            raise relocate(e, tuple(a.shape[:-1]), {"q": tuple(a.shape[:-1])}, tuple(idx)) from None
    return np.moveaxis(out.reshape(moved.shape), -2, ax)
