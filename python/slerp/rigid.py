"""Rigid motions as unit dual quaternions: screw-linear interpolation (ScLERP) and
dual-quaternion linear blending (DLB), the rigid-motion analogues of slerp and nlerp.

**Layout.** A dual quaternion ``σ = r + ε d`` is an array of shape ``(..., 8)``: the **real
part then the dual part, each (x, y, z, w)**. The rigid motion ``x ↦ R x + t`` (rotate by the
unit quaternion ``r``, then translate by ``t``) is ``σ = r + ε ½ (t, 0) r``, so ``|r| = 1``,
``r·d = 0`` and ``t = 2 vec(d r*)``; ``σ`` and ``-σ`` are the same motion, and
:func:`dq_multiply` composes as quaternions do (``dq_multiply(a, b)`` applies ``b`` first).
scipy's ``RigidTransform.as_dual_quat`` uses the same layout.

**Screws.** Every rigid motion is a rotation by θ about a line and a slide along it. Its
logarithm is ``½ (ω + ε v)`` with the twist ``(ω, v)`` (``ω`` the rotation vector, ``v`` the
velocity of the body point at the origin): :func:`dq_as_exp_coords` / :func:`dq_from_exp_coords`,
scipy's exponential coordinates. The logarithm is taken on the branch ``r_w ≥ 0`` (the
shortest screw, half-angle ≤ π/2) and written with ``sinc`` forms: exact for a pure
translation (θ = 0: ``ω = 0``, ``v = t``), no division by anything smaller than ``2/π`` up to
the half turn.

=============================== ======================================================
function                        what it is
=============================== ======================================================
:func:`dq_from_rt`              ``(q, t)`` → σ; :func:`dq_as_rt` back
:func:`dq_from_matrix`          4×4 homogeneous matrices → σ; :func:`dq_as_matrix` back
:func:`dq_multiply`             composition; :func:`dq_inverse` the inverse motion
:func:`dq_normalize`            nearest unit dual quaternion (as a dual number)
:func:`dq_transform`            ``R x + t`` of points
:func:`dq_power`                ``σ^u``: the screw scaled to a fraction of its angle and slide
:func:`sclerp`                  screw-linear interpolation of two motions
:func:`dlb`                     dual-quaternion linear blending of two motions
:func:`dlb_blend`               DLB of several weighted motions (Kavan et al. 2007)
:class:`RigidTrack`             keyed rigid motions: piecewise ScLERP or a C1 Bézier
=============================== ======================================================

Every function broadcasts under numpy rules, keeps float32 as float32 (computing in float64),
validates in the core (a unit dual quaternion within ``|‖r‖ − 1| ≤ 1e-6`` (float64) / ``1e-5``
(float32) and ``|r·d| ≤ tol · max(1, ‖d‖)``; else :class:`~slerp.errors.NotUnitError` or
:class:`~slerp.errors.DegenerateError` naming the item) and returns new arrays.

Examples
--------
>>> import numpy as np, slerp
>>> a = slerp.dq_from_rt([0, 0, 0, 1.0], [0, 0, 0])
>>> b = slerp.dq_from_rt(slerp.from_axis_angle([0, 0, 1], np.pi / 2), [0, 0, 2.0])
>>> q, t = slerp.dq_as_rt(slerp.sclerp(a, b, 0.5))     # a screw about z: 45°, slid 1
>>> np.degrees(slerp.magnitude(q)).round(9), t.round(12) + 0.0
(np.float64(45.0), array([0., 0., 1.]))
"""

from __future__ import annotations

from typing import Any, Literal, overload

import numpy as np

from slerp import _core
from slerp._array import (
    F64,
    Batch,
    as_real_array,
    check_bool,
    check_choice,
    check_core,
    core_call,
    kernels,
    map_one,
    relocate,
    result_dtype,
    small_error,
)
from slerp._core import small as _small
from slerp._typing import Array32, Array64, ArrayLike, Real32
from slerp.errors import InvalidArgumentError, SlerpError
from slerp.options import PATHS, Extrapolate, Path

__all__ = [
    "RIGID_METHODS",
    "RigidTrack",
    "dlb",
    "dlb_blend",
    "dq_as_exp_coords",
    "dq_as_matrix",
    "dq_as_rt",
    "dq_from_exp_coords",
    "dq_from_matrix",
    "dq_from_rt",
    "dq_inverse",
    "dq_multiply",
    "dq_normalize",
    "dq_power",
    "dq_transform",
    "sclerp",
]

RigidMethod = Literal["sclerp", "bezier"]
#: The methods of :class:`RigidTrack`.
RIGID_METHODS: tuple[RigidMethod, ...] = ("sclerp", "bezier")
_RIGID_EXTRAPOLATE = ("error", "clamp", "extend")

_DQ = "dual quaternions: real part then dual part, each (x, y, z, w)"


def _dq(x: Any, name: str) -> np.ndarray:
    a = as_real_array(x, name)
    check_core(a, name, (8,), _DQ)
    return a


@overload
def dq_from_rt(q: Array32, t: Array32) -> Array32: ...
@overload
def dq_from_rt(q: ArrayLike, t: ArrayLike) -> Array64: ...
def dq_from_rt(q: ArrayLike, t: ArrayLike) -> Any:
    """The unit dual quaternions of ``x ↦ R(q) x + t``: ``q + ε ½ (t, 0) q``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (x, y, z, w): the rotations.
    t : array_like, shape (..., 3)
        Translations, applied after the rotation; the batch shapes broadcast.

    Returns
    -------
    ndarray, shape (..., 8)
        Real part (``q``, normalised to rounding) then dual part.

    Examples
    --------
    >>> import slerp
    >>> slerp.dq_from_rt([0, 0, 0, 1.0], [2.0, 0, 0])
    array([0., 0., 0., 1., 1., 0., 0., 0.])
    """
    try:  # the small-call path (ARCHITECTURE.md); None: the general path below
        r = _small.dq_from_rt(q, t)
    except SlerpError as e:
        raise small_error(e, {"q": (q, 1), "t": (t, 1)}) from None
    if r is not None:
        return r
    a = as_real_array(q, "q")
    check_core(a, "q", (4,), "quaternions in (x, y, z, w) order")
    v = as_real_array(t, "t")
    check_core(v, "t", (3,), "translations")
    dt = result_dtype(q, t)
    b = Batch(dt, {"q": (a, (4,)), "t": (v, (3,))})
    out = b.empty((8,))
    b.call(kernels(dt).dq_from_rt, out, b["q"], b["t"])
    return b.shaped(out, (8,))


@overload
def dq_as_rt(s: Array32) -> tuple[Array32, Array32]: ...
@overload
def dq_as_rt(s: ArrayLike) -> tuple[Array64, Array64]: ...
def dq_as_rt(s: ArrayLike) -> Any:
    """Rotations (the real parts, as stored) and translations ``t = 2 vec(d r*)`` of unit dual
    quaternions.

    Examples
    --------
    >>> import slerp
    >>> q, t = slerp.dq_as_rt([0, 0, 0, 1.0, 1.0, 0, 0, 0])
    >>> q, t
    (array([0., 0., 0., 1.]), array([2., 0., 0.]))
    """
    try:
        rt = _small.dq1(4, s)
    except SlerpError as e:
        raise small_error(e, {"s": (s, 1)}) from None
    if rt is not None:
        return rt
    a = _dq(s, "s")
    dt = result_dtype(s)
    b = Batch(dt, {"s": (a, (8,))})
    r = b.empty((4,))
    t = b.empty((3,))
    b.call(kernels(dt).dq_to_rt, r, t, b["s"])
    return b.shaped(r, (4,)), b.shaped(t, (3,))


@overload
def dq_from_matrix(m: Array32) -> Array32: ...
@overload
def dq_from_matrix(m: ArrayLike) -> Array64: ...
def dq_from_matrix(m: ArrayLike) -> Any:
    """Unit dual quaternions of 4×4 homogeneous matrices (row-major, acting on columns): the
    translation column, and the rotation nearest to the 3×3 block (as
    :func:`slerp.from_matrix`, canonical sign ``w ≥ 0``).

    Raises
    ------
    DegenerateError
        For a last row other than ``[0, 0, 0, 1]`` (to 1e-6), a reflection, or a block with no
        unique nearest rotation, naming the matrix.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> m = np.eye(4); m[:3, 3] = [1, 2, 3]
    >>> slerp.dq_from_matrix(m)
    array([0. , 0. , 0. , 1. , 0.5, 1. , 1.5, 0. ])
    """
    try:  # the small-call path (ARCHITECTURE.md); None: the general path below
        r = _small.frames1(0, m)
    except SlerpError as e:
        raise small_error(e, {"m": (m, 2)}) from None
    if r is not None:
        return r
    a = as_real_array(m, "m")
    check_core(a, "m", (4, 4), "homogeneous 4x4 matrices")
    return map_one("dq_from_matrix", m, "m", (4, 4), "homogeneous 4x4 matrices", (8,))


@overload
def dq_as_matrix(s: Array32) -> Array32: ...
@overload
def dq_as_matrix(s: ArrayLike) -> Array64: ...
def dq_as_matrix(s: ArrayLike) -> Any:
    """4×4 homogeneous matrices ``[[R, t], [0, 1]]`` of unit dual quaternions.

    Examples
    --------
    >>> import slerp
    >>> slerp.dq_as_matrix([0, 0, 0, 1.0, 0.5, 0, 0, 0])[:3, 3]
    array([1., 0., 0.])
    """
    return _small1(2, "dq_as_matrix", s, (4, 4))


@overload
def dq_multiply(a: Array32, b: Array32) -> Array32: ...
@overload
def dq_multiply(a: ArrayLike, b: ArrayLike) -> Array64: ...
def dq_multiply(a: ArrayLike, b: ArrayLike) -> Any:
    """Dual-quaternion product ``a b = a_r b_r + ε (a_r b_d + a_d b_r)``: the motion ``b``
    followed by ``a``.

    Examples
    --------
    >>> import slerp
    >>> a = slerp.dq_from_rt([0, 0, 0, 1.0], [1.0, 0, 0])
    >>> slerp.dq_as_rt(slerp.dq_multiply(a, a))[1]
    array([2., 0., 0.])
    """
    try:
        r = _small.dq2(0, a, b)
    except SlerpError as e:
        raise small_error(e, {"a": (a, 1), "b": (b, 1)}) from None
    if r is not None:
        return r
    x = _dq(a, "a")
    y = _dq(b, "b")
    dt = result_dtype(a, b)
    bt = Batch(dt, {"a": (x, (8,)), "b": (y, (8,))})
    out = bt.empty((8,))
    bt.call(kernels(dt).dq_multiply, out, bt["a"], bt["b"])
    return bt.shaped(out, (8,))


def _small1(op: Literal[2, 3], name: str, s: Any, core_out: tuple[int, ...]) -> Any:
    """``_small.dq1(op, s)`` (the small-call path), else the general path's kernel ``name``."""
    try:
        r = _small.dq1(op, s)
    except SlerpError as e:
        raise small_error(e, {"s": (s, 1)}) from None
    if r is not None:
        return r
    return map_one(name, s, "s", (8,), _DQ, core_out)


def _unary(op: str, s: Any) -> Any:
    try:
        r = _small.dq1(0 if op == "conjugate" else 1, s)
    except SlerpError as e:
        raise small_error(e, {"s": (s, 1)}) from None
    if r is not None:
        return r
    a = _dq(s, "s")
    dt = result_dtype(s)
    b = Batch(dt, {"s": (a, (8,))})
    out = b.empty((8,))
    b.call(kernels(dt).dq_unary, op, out, b["s"])
    return b.shaped(out, (8,))


@overload
def dq_inverse(s: Array32) -> Array32: ...
@overload
def dq_inverse(s: ArrayLike) -> Array64: ...
def dq_inverse(s: ArrayLike) -> Any:
    """The inverse motion of unit dual quaternions: ``r* + ε d*`` (the conjugate of each part).

    Examples
    --------
    >>> import slerp
    >>> s = slerp.dq_from_rt(slerp.from_axis_angle([0, 0, 1], 1.0), [1.0, 2, 3])
    >>> slerp.dq_multiply(s, slerp.dq_inverse(s)).round(12) + 0.0
    array([0., 0., 0., 1., 0., 0., 0., 0.])
    """
    return _unary("conjugate", s)


@overload
def dq_normalize(s: Array32) -> Array32: ...
@overload
def dq_normalize(s: ArrayLike) -> Array64: ...
def dq_normalize(s: ArrayLike) -> Any:
    """Normalise dual quaternions as dual numbers: ``r' = r/‖r‖`` and
    ``d' = d/‖r‖ − (r'·d/‖r‖) r'`` (unit real part, dual part orthogonal to it). The
    translation ``2 vec(d r*)/‖r‖²`` is kept. A zero real part raises
    :class:`~slerp.errors.DegenerateError` (it is no rotation).

    Examples
    --------
    >>> import slerp
    >>> slerp.dq_normalize([0, 0, 0, 2.0, 1.0, 0, 0, 1.0])
    array([0. , 0. , 0. , 1. , 0.5, 0. , 0. , 0. ])
    """
    return _unary("normalize", s)


@overload
def dq_transform(s: Array32, x: Array32, inverse: bool = False) -> Array32: ...
@overload
def dq_transform(s: ArrayLike, x: ArrayLike, inverse: bool = False) -> Array64: ...
def dq_transform(s: ArrayLike, x: ArrayLike, inverse: bool = False) -> Any:
    """Apply rigid motions to points: ``R x + t`` (``inverse``: ``R*(x − t)``).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> s = slerp.dq_from_rt(slerp.from_axis_angle([0, 0, 1], np.pi / 2), [0, 0, 1.0])
    >>> slerp.dq_transform(s, [1.0, 0, 0]).round(12) + 0.0
    array([0., 1., 1.])
    """
    try:
        r = _small.dq_transform(s, x, inverse)
    except SlerpError as e:
        raise small_error(e, {"s": (s, 1), "x": (x, 1)}) from None
    if r is not None:
        return r
    inv = check_bool("inverse", inverse)
    a = _dq(s, "s")
    v = as_real_array(x, "x")
    check_core(v, "x", (3,), "points")
    dt = result_dtype(s, x)
    b = Batch(dt, {"s": (a, (8,)), "x": (v, (3,))})
    out = b.empty((3,))
    b.call(kernels(dt).dq_transform, out, b["s"], b["x"], inv)
    return b.shaped(out, (3,))


@overload
def dq_as_exp_coords(s: Array32) -> Array32: ...
@overload
def dq_as_exp_coords(s: ArrayLike) -> Array64: ...
def dq_as_exp_coords(s: ArrayLike) -> Any:
    """Twists ``(ω, v)`` (..., 6) of unit dual quaternions, ``σ = exp(½ (ω + ε v))``: scipy's
    exponential coordinates (the matrix logarithm in SE(3)); ``|ω|`` in [0, π].

    With ``(a, b) = log σ`` on the branch ``r_w ≥ 0`` and ``φ = |a|``:
    ``a = φ v̂(r)``, ``a·b = −d_w / sinc φ``, ``b = (vec d − (a·b) a (cos φ − sinc φ)/φ²) / sinc φ``,
    and ``(ω, v) = 2 (a, b)``. For a pure translation ``ω = 0`` and ``v = t`` exactly.

    Examples
    --------
    >>> import slerp
    >>> slerp.dq_as_exp_coords(slerp.dq_from_rt([0, 0, 0, 1.0], [1.0, 2, 3]))
    array([0., 0., 0., 1., 2., 3.])
    """
    return _small1(3, "dq_as_exp_coords", s, (6,))


@overload
def dq_from_exp_coords(x: Array32) -> Array32: ...
@overload
def dq_from_exp_coords(x: ArrayLike) -> Array64: ...
def dq_from_exp_coords(x: ArrayLike) -> Any:
    """Unit dual quaternions of twists ``(ω, v)`` (..., 6): ``exp(½ (ω + ε v))``, i.e. with
    ``a = ω/2``, ``b = v/2``, ``φ = |a|``: ``(sinc φ a, cos φ) + ε (sinc φ b + (a·b) a
    (cos φ − sinc φ)/φ², −sinc φ (a·b))``.

    Examples
    --------
    >>> import slerp
    >>> slerp.dq_from_exp_coords([0, 0, 0, 2.0, 0, 0]) + 0.0
    array([0., 0., 0., 1., 1., 0., 0., 0.])
    """
    return map_one("dq_from_exp_coords", x, "x", (6,), "twists (omega, v)", (8,))


@overload
def dq_power(s: Array32, u: Real32) -> Array32: ...
@overload
def dq_power(s: ArrayLike, u: ArrayLike) -> Array64: ...
def dq_power(s: ArrayLike, u: ArrayLike) -> Any:
    """``σ^u = exp(u log σ)``: the shortest screw of ``σ`` with its angle and slide scaled by
    ``u`` (``u = 0`` the identity, ``u = 1`` ``σ`` itself up to sign, ``u = −1`` the inverse).

    Examples
    --------
    >>> import slerp
    >>> s = slerp.dq_from_rt([0, 0, 0, 1.0], [2.0, 0, 0])
    >>> slerp.dq_as_rt(slerp.dq_power(s, 0.25))[1]
    array([0.5, 0. , 0. ])
    """
    a = _dq(s, "s")
    e = as_real_array(u, "u")
    dt = result_dtype(s, u)
    b = Batch(dt, {"s": (a, (8,)), "u": (e, ())})
    out = b.empty((8,))
    b.call(kernels(dt).dq_power, out, b["s"], b["u"])
    return b.shaped(out, (8,))


def _pair(op: str, s0: Any, s1: Any, t: Any, path: Any) -> Any:
    if type(path) is str and (path == "short" or path == "oriented"):
        try:  # the small-call path (ARCHITECTURE.md); None: the general path below
            r = _small.dq_pair(0 if op == "sclerp" else 1, s0, s1, t, path == "short")
        except SlerpError as e:
            raise small_error(e, {"s0": (s0, 1), "s1": (s1, 1), "t": (t, 0)}) from None
        if r is not None:
            return r
    p = check_choice("path", path, PATHS)
    a = _dq(s0, "s0")
    c = _dq(s1, "s1")
    tt = as_real_array(t, "t")
    dt = result_dtype(s0, s1, t)
    b = Batch(dt, {"s0": (a, (8,)), "s1": (c, (8,)), "t": (tt, ())})
    out = b.empty((8,))
    b.call(getattr(kernels(dt), op), out, b["s0"], b["s1"], b["t"], p)
    return b.shaped(out, (8,))


@overload
def sclerp(s0: Array32, s1: Array32, t: Real32, path: Path = "short") -> Array32: ...
@overload
def sclerp(s0: ArrayLike, s1: ArrayLike, t: ArrayLike, path: Path = "short") -> Array64: ...
def sclerp(s0: ArrayLike, s1: ArrayLike, t: ArrayLike, path: Path = "short") -> Any:
    """Screw-linear interpolation: ``σ0 (σ0* σ1)^t = σ0 exp(t log(σ0* σ1))``.

    The motion from ``σ0`` to ``σ1`` along their screw at constant angular *and* linear
    velocity (finite differences of the path are equal relative motions).

    Parameters
    ----------
    s0, s1 : array_like, shape (..., 8)
        Unit dual quaternions; the batch shapes broadcast with ``t``'s.
    t : array_like, shape (...)
        Parameters; 0 and 1 are the ends, other values (extrapolation included) follow the
        screw.
    path : {"short", "oriented"}
        ``"short"`` (default) replaces ``σ1`` by ``−σ1`` (the same motion) when
        ``r0·r1 < 0``, so the screw turns by at most a half turn and ``σ1`` and ``−σ1`` give
        the same motion; at ``r0·r1 = 0`` exactly (a half-turn screw) no flip is made. With
        ``"oriented"`` the signs as given choose the screw (up to a full turn; a full turn
        exactly, ``r0* r1 = −1``, raises :class:`~slerp.errors.DegenerateError`).

    Returns
    -------
    ndarray, shape (..., 8)
        Unit dual quaternions. ``t = 0`` returns ``s0`` and ``t = 1`` the path end (``s1``
        or ``−s1``) bit for bit, as given.

    Notes
    -----
    The real part is the slerp of ``r0`` and ``r1`` (to rounding). Limits: when the ends
    differ by a *pure translation* (``r0 = ±r1``) the rotation stays and the translation moves
    linearly; when both are *rotations about axes through the origin* (zero translations) the
    translation stays zero and the rotation is slerped; near the identity (θ → 0) the
    logarithm's ``sinc`` forms keep full accuracy with no switch-over, and at a *half-turn
    screw* (θ = π) the half-angle is π/2, where ``sinc`` is ``2/π``: no ill-conditioned
    division (the two possible screw directions are the tie the path rule settles).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> a = slerp.dq_from_rt([0, 0, 0, 1.0], [0, 0, 0])
    >>> b = slerp.dq_from_rt([0, 0, 0, 1.0], [4.0, 0, 0])   # a pure slide
    >>> slerp.dq_as_rt(slerp.sclerp(a, b, [0.25, 0.5]))[1]
    array([[1., 0., 0.],
           [2., 0., 0.]])
    """
    return _pair("sclerp", s0, s1, t, path)


@overload
def dlb(s0: Array32, s1: Array32, t: Real32, path: Path = "short") -> Array32: ...
@overload
def dlb(s0: ArrayLike, s1: ArrayLike, t: ArrayLike, path: Path = "short") -> Array64: ...
def dlb(s0: ArrayLike, s1: ArrayLike, t: ArrayLike, path: Path = "short") -> Any:
    """Dual-quaternion linear blending of two motions at weights ``(1 − t, t)``: the
    normalised ``(1 − t) σ0 + t σ1'`` (``σ1'`` the path end, as :func:`sclerp`), the rigid
    analogue of nlerp.

    Normalisation as :func:`dq_normalize`: ``r = b_r/‖b_r‖``, ``t = 2 vec(b_d b_r*)/‖b_r‖²``.
    ``t = 0`` and ``t = 1`` return the ends bit for bit; at ``t = ½`` it equals
    :func:`sclerp` (exactly in exact arithmetic: ``σ0 + σ1 = σ0 exp(X/2) · 2 cos(θ̂/4)``, a
    dual-number multiple of the ScLERP midpoint, which normalisation removes). Elsewhere the
    rotation part is :func:`slerp.nlerp` of the rotations (the same arc, not at constant
    speed) and the translation leaves the screw. For screws up to a quarter turn the rotations
    differ by at most 0.92° (nlerp's angle gap; 0.11° up to 45°) and the translations by at
    most 4 % (1 % up to 45°) of the chord of the origin's path (tests/test_rigid.py).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> a = slerp.dq_from_rt([0, 0, 0, 1.0], [0, 0, 0])
    >>> b = slerp.dq_from_rt(slerp.from_axis_angle([0, 0, 1], np.pi / 2), [1.0, 0, 0])
    >>> bool(np.allclose(slerp.dlb(a, b, 0.5), slerp.sclerp(a, b, 0.5)))
    True
    """
    return _pair("dlb", s0, s1, t, path)


@overload
def dlb_blend(s: Array32, weights: Array32 | None = None, axis: int = -2) -> Array32: ...
@overload
def dlb_blend(s: ArrayLike, weights: ArrayLike | None = None, axis: int = -2) -> Array64: ...
def dlb_blend(s: ArrayLike, weights: ArrayLike | None = None, axis: int = -2) -> Any:
    """Dual-quaternion linear blending (Kavan, Collins, Žára & O'Sullivan 2007) of weighted
    rigid motions along one batch axis: ``normalize(Σ wᵢ sᵢ σᵢ)``.

    The signs ``sᵢ = ±1`` align each motion with the *pivot* (the motion of largest
    ``|wᵢ|``, the first among equals): ``−σᵢ`` is used when its real part has a negative dot
    product with the pivot's. The blend is then normalised as :func:`dq_normalize`. The
    result does not depend on the signs of the inputs; it is a unit dual quaternion.

    Parameters
    ----------
    s : array_like, shape (..., K, ..., 8)
        Unit dual quaternions; ``axis`` (a batch axis, default the last one) holds the K
        motions of each blend.
    weights : array_like, optional
        Finite weights broadcastable to the batch shape of ``s`` (default all 1). They need
        not be positive nor sum to 1 (normalisation removes the scale), but a blend whose
        weights sum to exactly zero is refused.

    Returns
    -------
    ndarray, shape (the batch shape without ``axis``) + (8,)

    Raises
    ------
    DegenerateError
        For weights summing to zero, or a blend whose real part is zero (no rotation),
        naming the blend's first weight.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> s = slerp.dq_from_rt([0, 0, 0, 1.0], [[0, 0, 0], [3.0, 0, 0]])
    >>> slerp.dq_as_rt(slerp.dlb_blend(s, [2.0, 1.0]))[1]
    array([1., 0., 0.])
    """
    a = _dq(s, "s")
    nd = a.ndim - 1
    if nd == 0:
        raise InvalidArgumentError(
            "s must have at least one axis besides the last (the motions to blend), got shape (8,)"
        )
    if not isinstance(axis, (int, np.integer)) or isinstance(axis, bool):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    ax = int(axis) + (a.ndim if axis < 0 else 0)
    if not 0 <= ax < nd:
        raise InvalidArgumentError(
            f"axis {axis} is out of range for s of shape {a.shape} (a batch axis, not the last)"
        )
    batch = tuple(a.shape[:-1])
    args: list[Any] = [s]
    if weights is not None:
        wa = as_real_array(weights, "weights")
        try:
            wb = np.broadcast_to(wa, batch)
        except ValueError:
            raise InvalidArgumentError(
                f"weights of shape {wa.shape} do not broadcast to the batch shape {batch} of s"
            ) from None
        args.append(weights)
    else:
        wb = np.ones(batch)
    dt = result_dtype(*args)
    moved = np.ascontiguousarray(np.moveaxis(a, ax, -2), dtype=dt)
    k = moved.shape[-2]
    if k == 0:
        raise InvalidArgumentError(f"the blend of no motions is undefined (s has shape {a.shape})")
    wm = np.ascontiguousarray(np.moveaxis(wb, ax, -1), dtype=dt).reshape(-1)
    keep = moved.shape[:-2]
    out = np.empty((int(np.prod(keep, dtype=np.int64)), 8), dtype=dt)
    try:
        kernels(dt).dq_blend(out, moved.reshape(-1, 8), wm, k)
    except SlerpError as e:
        flat = getattr(e, "index", None)
        if flat is None:
            raise
        idx = [int(i) for i in np.unravel_index(int(flat), keep + (k,))]
        idx.insert(ax, idx.pop(-1))
        name = getattr(e, "arg", "s")
        own = {"s": batch, "weights": batch}
        raise relocate(e, batch, own, tuple(idx)) if name in own else e from None
    return out.reshape(keep + (8,))


class RigidTrack:
    """Keyed rigid motions interpolated by screws.

    Parameters
    ----------
    times : array_like, shape (K,)
        Key times, finite and strictly increasing, K ≥ 2.
    motions : array_like, shape (K, 8)
        Unit dual quaternions (real part then dual part, each x y z w). Signs do not matter:
        each key takes the sign whose real part is nearer its predecessor's (so every segment
        is its short screw), and the keys are normalised to rounding, once.
    method : {"sclerp", "bezier"}
        ``"sclerp"``: piecewise ScLERP, ``σ(t) = sclerp(σ_i, σ_{i+1}, (t − t_i)/h_i)``:
        constant screw velocity in each segment, C0 at keys (the velocity jumps).
        ``"bezier"``: C1. Segment i is the cubic Bézier ``σ_i, a_i, b_{i+1}, σ_{i+1}``
        evaluated by De Casteljau with ScLERP (six ScLERPs per query), with controls
        ``a_i = σ_i exp(h_i V_i/3)`` and ``b_i = σ_i exp(−h_{i−1} V_i/3)``: ``V_i`` is the
        key's half-twist velocity (body frame), ``(h_i (−L⁻)/h_{i−1} + h_{i−1} L⁺/h_i) /
        (h_{i−1} + h_i)`` with ``L± = log(σ_i* σ_{i±1})`` (the two chord velocities, each
        weighted by the other step), and the end chord's velocity at the first and last key.
        The velocity leaving a key is the one arriving there, for any spacing of the times.
    extrapolate : {"error", "clamp", "extend"}
        Outside ``[times[0], times[-1]]``: raise :class:`~slerp.errors.TimesError`, hold the
        end keys, or continue the end segments' curves.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> keys = slerp.dq_from_rt(slerp.from_axis_angle([0, 0, 1], [0.0, 1.0, 2.0]),
    ...                         [[0, 0, 0], [1.0, 0, 0], [1.0, 1.0, 0]])
    >>> tr = slerp.RigidTrack([0.0, 1.0, 2.0], keys, "bezier")
    >>> q, t = slerp.dq_as_rt(tr([0.0, 1.0, 1.5]))
    >>> t.round(6) + 0.0
    array([[0.      , 0.      , 0.      ],
           [1.      , 0.      , 0.      ],
           [1.159421, 0.481166, 0.      ]])
    """

    def __init__(
        self,
        times: ArrayLike,
        motions: ArrayLike,
        method: RigidMethod = "sclerp",
        *,
        extrapolate: Extrapolate = "error",
    ) -> None:
        check_choice("method", method, RIGID_METHODS)
        check_choice("extrapolate", extrapolate, _RIGID_EXTRAPOLATE)
        t = as_real_array(times, "times")
        if t.ndim != 1:
            raise InvalidArgumentError(f"times must be 1-D (one time per key), got shape {t.shape}")
        k = _dq(motions, "motions")
        if k.ndim != 2 or k.shape[0] != t.shape[0]:
            raise InvalidArgumentError(
                f"motions must have shape ({t.shape[0]}, 8) (one dual quaternion per key time), "
                f"got shape {k.shape}"
            )
        self._dtype = result_dtype(motions)
        tt = np.array(t, dtype=F64, order="C", copy=True)
        kk = np.ascontiguousarray(k, dtype=F64)
        own = {"times": tt.shape, "keys": tt.shape}
        try:
            self._core = core_call(_core.RigidTrack, tt, kk, method, extrapolate, own=own)
        except SlerpError as e:
            raise type(e)(str(e).replace("keys", "motions", 1)) from None
        tt.flags.writeable = False
        self._times = tt
        keys = np.asarray(self._core.keys, dtype=self._dtype)
        keys.flags.writeable = False
        self._keys = keys
        self._method = method
        self._extrapolate = extrapolate

    @property
    def times(self) -> np.ndarray:
        """Key times (read-only)."""
        return self._times

    @property
    def motions(self) -> np.ndarray:
        """The keys as the track holds them: sign-aligned and normalised (read-only)."""
        return self._keys

    @property
    def method(self) -> str:
        """``"sclerp"`` or ``"bezier"``."""
        return self._method

    @property
    def extrapolate(self) -> str:
        """The extrapolation rule."""
        return self._extrapolate

    def __repr__(self) -> str:
        return (
            f"RigidTrack({len(self._times)} keys, t in [{self._times[0]:g}, "
            f"{self._times[-1]:g}], method={self._method!r}, extrapolate={self._extrapolate!r})"
        )

    def __call__(self, t: ArrayLike) -> np.ndarray:
        """The motions at times ``t`` (any shape): unit dual quaternions ``t.shape + (8,)``;
        at a key time, that key (:attr:`motions`) exactly."""
        a = as_real_array(t, "t")
        flat = np.ascontiguousarray(a, dtype=F64).reshape(-1)
        out = np.empty((flat.shape[0], 8))
        core_call(self._core.eval, out, flat, own={"t": a.shape})
        return out.reshape(a.shape + (8,)).astype(self._dtype, copy=False)
