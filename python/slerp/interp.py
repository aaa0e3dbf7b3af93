"""Interpolation between two rotations: every method of the lecture, sections 2–4.

========== ================================ ===============================================
method     function                         what it is
========== ================================ ===============================================
LinEuler   :func:`lin_euler`                component-wise line between Euler triples
LinMat     :func:`lin_mat`                  element-wise line between matrices (+ projection)
Lerp       :func:`lerp`                     straight line in H (leaves the unit sphere)
nlerp      :func:`nlerp`                    Lerp pushed back onto the sphere
Slerp      :func:`slerp`                    great arc on S³ at constant angular speed
Slerp R^n  :func:`slerp_nd`                 great arc between unit vectors of any R^n
GLM        :mod:`slerp.compat.glm`          GLM's ``mix`` / ``slerp`` / ``lerp``, bit for bit
========== ================================ ===============================================

Throughout, ``Ω`` is the angle between the two unit quaternions seen as vectors of R^4
(``cos Ω = q0·q1``); the rotation between them turns by ``2Ω``.
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np

from slerp import _xp
from slerp._array import (
    Batch,
    as_real_array,
    check_bool,
    check_choice,
    check_core,
    kernels,
    result_dtype,
    small_error,
)
from slerp._core import small as _small
from slerp._typing import Array32, Array64, ArrayLike, Real32
from slerp._xp import interp as _xpi
from slerp.convert import _seq
from slerp.errors import InvalidArgumentError, SlerpError
from slerp.options import ARITHMETICS, PATHS, Arithmetic, EulerSeq, Path

__all__ = ["lerp", "lin_euler", "lin_mat", "nlerp", "slerp", "slerp_nd"]

_Q = "quaternions in (x, y, z, w) order"


def _pair_error(e: SlerpError, q0: Any, q1: Any, t: Any) -> SlerpError:
    """A core error of the small-call fast path, relocated as the general path does."""
    return small_error(e, {"q0": (q0, 1), "q1": (q1, 1), "t": (t, 0)})


def _out(out: Any, b: Batch, inputs: tuple[Any, ...]) -> Any:
    """Check a caller's ``out=`` array and return its flat (n, 4) view."""
    want = b.shape + (4,)
    if type(out) is not np.ndarray:
        raise TypeError(f"out must be a numpy array, got {type(out).__name__}")
    if out.shape != want or out.dtype != b.dtype:
        raise InvalidArgumentError(
            f"out must have shape {want} and dtype {b.dtype} (the result's), got shape "
            f"{out.shape} and dtype {out.dtype}"
        )
    if not (out.flags.c_contiguous and out.flags.writeable):
        raise InvalidArgumentError("out must be C-contiguous and writeable")
    if any(isinstance(x, np.ndarray) and np.may_share_memory(out, x) for x in inputs):
        raise InvalidArgumentError("out must not share memory with the inputs")
    return out.reshape(-1, 4)


def _run_pair(op: str, q0: Any, q1: Any, t: Any, path: str | None, out: Any) -> Any:
    """slerp / nlerp / lerp (the general path): check, broadcast and run the core kernel."""
    extra = () if path is None else (check_choice("path", path, PATHS),)
    dt, b = _pair(q0, q1, t)
    fn = getattr(kernels(dt), op)
    if out is not None:
        b.call(fn, _out(out, b, (q0, q1, t)), b["q0"], b["q1"], b["t"], *extra)
        return out
    res = b.empty((4,))
    b.call(fn, res, b["q0"], b["q1"], b["t"], *extra)
    return b.shaped(res, (4,))


def _pair(q0: Any, q1: Any, t: Any) -> tuple[np.dtype, Batch]:
    a0 = as_real_array(q0, "q0")
    a1 = as_real_array(q1, "q1")
    check_core(a0, "q0", (4,), _Q)
    check_core(a1, "q1", (4,), _Q)
    tt = as_real_array(t, "t")
    dt = result_dtype(q0, q1, t)
    return dt, Batch(dt, {"q0": (a0, (4,)), "q1": (a1, (4,)), "t": (tt, ())})


@overload
def slerp(
    q0: Array32,
    q1: Array32,
    t: Real32,
    path: Path = "short",
    *,
    out: Array32 | None = None,
    arithmetic: Arithmetic = "float64",
) -> Array32: ...
@overload
def slerp(
    q0: ArrayLike,
    q1: ArrayLike,
    t: ArrayLike,
    path: Path = "short",
    *,
    out: Array64 | None = None,
    arithmetic: Arithmetic = "float64",
) -> Array64: ...
def slerp(
    q0: ArrayLike,
    q1: ArrayLike,
    t: ArrayLike,
    path: Path = "short",
    *,
    out: Array32 | Array64 | None = None,
    arithmetic: Arithmetic = "float64",
) -> Any:
    """Spherical linear interpolation of unit quaternions (Shoemake 1985).

    ``slerp(q0, q1; t) = sin((1−t)Ω)/sin Ω · q0 + sin(tΩ)/sin Ω · q1 = q0 (q0⁻¹ q1)^t``:
    the great arc from ``q0`` to ``q1``, a rotation about one fixed axis at constant angular
    speed, the shortest path between the two orientations.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Unit quaternions (x, y, z, w); norms within 1e-6 of 1 (1e-5 for float32).
    t : array_like, shape (...)
        Interpolation parameters; values outside [0, 1] extrapolate along the same great circle.
        Broadcast with the batch shapes of ``q0`` and ``q1``.
    path : {"short", "oriented"}
        ``"short"``: the shortest rotation. When ``q0·q1 < 0``, ``q1`` is replaced by ``-q1``
        (the same rotation), so the result at ``t = 1`` is ``-q1``: the same orientation as
        ``q1`` with the opposite sign. At ``q0·q1 = 0`` exactly (rotations 180° apart; both
        ways are equally short) no flip is made. ``"oriented"``: the quaternions as given, like
        GLM's ``mix``; with ``q0·q1 < 0`` this turns the long way, by more than 180°.
    out : ndarray, optional
        Write the result here (shape ``broadcast(...) + (4,)``, the result's dtype,
        C-contiguous, not overlapping the inputs) and return it; avoids an allocation in
        loops. Also on :func:`nlerp` and :func:`lerp`.
    arithmetic : {"float64", "storage"}
        ``"float64"`` (the default): every dtype is computed in float64 and rounded once, so a
        float32 result is within 0.77 float32 ulps (``np.finfo(np.float32).eps`` = 1.19e-7
        rad of rotation angle) of the exact slerp of the same inputs: its own rounding.
        ``"storage"``: computed in the inputs' dtype; for float32, float32 arithmetic in 16
        SIMD lanes, 2–3.7× the rate, at most 2.6 ulps (3.1e-7 rad) for t in [0, 1] (1.25 ulps
        for Ω ≤ 5e-4) and 5.6 ulps of ``1 + |t|`` at |t| ≤ 5, measured against exact
        references; pairs it cannot decide in float32 (``|q0·q1| < 1e-6``, where the short
        path's flip is uncertain; Ω > π/2 on the oriented path, towards Ω = π) are computed
        in float64. Not the default: it does not hold float64 arithmetic's float32 accuracy.
        Endpoints, validation and errors are the same. For float64 inputs both are the same.

    Returns
    -------
    ndarray, shape (..., 4)

    Notes
    -----
    *Endpoints.* ``t = 0`` returns ``q0`` and ``t = 1`` the path end, bit for bit, as given.
    Elsewhere results are unit to 1–2 ulps.

    *Near Ω = 0.* The angle is computed as ``2·atan2(‖q0−q1‖, ‖q0+q1‖)``, accurate at every
    angle, and the weights as ``(1−t)·sinc((1−t)Ω)/sinc Ω`` and ``t·sinc(tΩ)/sinc Ω``: they tend
    to ``(1−t, t)`` with no switch to linear interpolation and no loss of accuracy (measured
    error below 1e-15 rad down to Ω = 1e-12). Equal inputs return ``q0`` for every ``t``.

    *Near Ω = π.* Only reachable with ``path="oriented"`` (the short path keeps Ω ≤ π/2): the
    great circle through two nearly opposite points is ill-determined by them, and the result
    inherits that sensitivity. Exactly opposite ends (``q1 = -q0``) have no unique arc and raise
    DegenerateError. (Rotations 180° apart are Ω = π/2, which is perfectly conditioned.)

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q0 = [0, 0, 0, 1.0]
    >>> q1 = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> q = slerp.slerp(q0, q1, [0, 0.5, 1])
    >>> np.degrees(slerp.angle_between(q0, q)).round(9)
    array([ 0., 45., 90.])
    """
    if out is None and (path == "short" or path == "oriented") and arithmetic == "float64":
        # the small-call fast path (ARCHITECTURE.md): float64 arrays of one shape or lists
        try:
            r = _small.pair(0, q0, q1, t, path == "short")
        except SlerpError as e:
            raise _pair_error(e, q0, q1, t) from None
        if r is not None:
            return r
    op = (
        "slerp"
        if check_choice("arithmetic", arithmetic, ARITHMETICS) == "float64"
        else "slerp_native"
    )
    if (xp := _xp.other(q0, q1, t)) is not None:
        if op != "slerp":
            raise InvalidArgumentError(
                "arithmetic='storage' selects the Rust core's float32 kernel, for numpy "
                f"arrays; {getattr(xp, '__name__', xp)} arrays are computed by the array-API "
                "path in their own dtype"
            )
        return _xpi.slerp(xp, q0, q1, t, path, out)
    return _run_pair(op, q0, q1, t, path, out)


@overload
def nlerp(
    q0: Array32, q1: Array32, t: Real32, path: Path = "short", *, out: Array32 | None = None
) -> Array32: ...
@overload
def nlerp(
    q0: ArrayLike, q1: ArrayLike, t: ArrayLike, path: Path = "short", *, out: Array64 | None = None
) -> Array64: ...
def nlerp(
    q0: ArrayLike,
    q1: ArrayLike,
    t: ArrayLike,
    path: Path = "short",
    *,
    out: Array32 | Array64 | None = None,
) -> Any:
    """Normalised linear interpolation: ``((1−t) q0 + t q1) / ‖(1−t) q0 + t q1‖``.

    The same great arc as :func:`slerp`, not at constant speed: the chord is cut into equal
    parts, so the angle grows fastest at ``t = 1/2``, where the angular speed is
    ``2·tan(Ω/2)/Ω`` times its mean. Cheap, and monotone in ``t`` within [0, 1].

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Unit quaternions.
    t : array_like, shape (...)
        Outside [0, 1] the result still lies on the great circle but approaches the
        direction ``±(q1 − q0)`` instead of continuing to turn.
    path : {"short", "oriented"}
        As in :func:`slerp` (``-q1`` at ``t = 1`` when the short path flips).

    Notes
    -----
    Endpoints exact as given. Near Ω = 0 nlerp and slerp agree to O(Ω³). With
    ``path="oriented"`` and ``q1 = -q0`` the line passes through 0 at ``t = 1/2``: raises
    DegenerateError.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q1 = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> q = slerp.nlerp([0, 0, 0, 1.0], q1, 0.25)  # a quarter of the chord, not of the angle
    >>> np.degrees(slerp.angle_between([0, 0, 0, 1.0], q)).round(6)
    np.float64(21.598161)
    """
    if out is None and (path == "short" or path == "oriented"):
        # the small-call fast path (ARCHITECTURE.md): float64 arrays of one shape or lists
        try:
            r = _small.pair(1, q0, q1, t, path == "short")
        except SlerpError as e:
            raise _pair_error(e, q0, q1, t) from None
        if r is not None:
            return r
    if (xp := _xp.other(q0, q1, t)) is not None:
        return _xpi.nlerp(xp, q0, q1, t, path, out)
    return _run_pair("nlerp", q0, q1, t, path, out)


@overload
def lerp(q0: Array32, q1: Array32, t: Real32, *, out: Array32 | None = None) -> Array32: ...
@overload
def lerp(q0: ArrayLike, q1: ArrayLike, t: ArrayLike, *, out: Array64 | None = None) -> Array64: ...
def lerp(
    q0: ArrayLike, q1: ArrayLike, t: ArrayLike, *, out: Array32 | Array64 | None = None
) -> Any:
    """The lecture's Lerp: the straight line ``(1−t) q0 + t q1`` in H, **not** normalised.

    Inside (0, 1) the result leaves the unit sphere (its norm drops to ``cos(Ω/2)`` at
    ``t = 1/2``): this is the lecture's point, and why nlerp and slerp exist. No sign flip is
    made. To use the result as a rotation, normalise it (that is :func:`nlerp`).

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Unit quaternions.
    t : array_like, shape (...)

    Notes
    -----
    ``t = 0`` and ``t = 1`` give ``q0`` and ``q1`` exactly. Near Ω = 0 the line and the arc
    coincide; at Ω = π (``q1 = -q0``) the line passes through 0.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q1 = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> float(np.linalg.norm(slerp.lerp([0, 0, 0, 1.0], q1, 0.5))).__round__(6)  # cos(22.5°)
    0.92388
    """
    if (xp := _xp.other(q0, q1, t)) is not None:
        return _xpi.lerp(xp, q0, q1, t, out)
    return _run_pair("lerp", q0, q1, t, None, out)


@overload
def slerp_nd(p0: Array32, p1: Array32, t: Real32) -> Array32: ...
@overload
def slerp_nd(p0: ArrayLike, p1: ArrayLike, t: ArrayLike) -> Array64: ...
def slerp_nd(p0: ArrayLike, p1: ArrayLike, t: ArrayLike) -> Any:
    """Slerp between unit vectors of R^n (n ≥ 2), the lecture's general formula.

    ``sin((1−t)Ω)/sin Ω · p0 + sin(tΩ)/sin Ω · p1`` with ``cos Ω = p0·p1``: the great arc of
    the unit sphere of R^n through ``p0`` and ``p1``. No sign flip: in R^n, ``-p`` is another
    point.

    Parameters
    ----------
    p0, p1 : array_like, shape (..., n)
        Unit vectors (norm within 1e-6 of 1).
    t : array_like, shape (...)

    Notes
    -----
    Endpoints exact at t = 0, 1. Near Ω = 0 it tends to the linear blend, computed as in
    :func:`slerp` without loss of accuracy. Near Ω = π the arc is ill-determined; antipodal
    ends (``p1 = -p0``) raise DegenerateError.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> slerp.slerp_nd([1.0, 0.0], [0.0, 1.0], 1 / 3).round(6)  # cos 30°, sin 30°
    array([0.866025, 0.5     ])
    """
    if (xp := _xp.other(p0, p1, t)) is not None:
        return _xpi.slerp_nd(xp, p0, p1, t)
    a0 = as_real_array(p0, "p0")
    a1 = as_real_array(p1, "p1")
    if a0.ndim < 1 or a1.ndim < 1 or a0.shape[-1] != a1.shape[-1] or a0.shape[-1] < 2:
        raise InvalidArgumentError(
            f"p0 and p1 must have shape (..., n) with the same n >= 2, got shapes "
            f"{a0.shape} and {a1.shape}"
        )
    n = a0.shape[-1]
    tt = as_real_array(t, "t")
    dt = result_dtype(p0, p1, t)
    b = Batch(dt, {"p0": (a0, (n,)), "p1": (a1, (n,)), "t": (tt, ())})
    out = b.empty((n,))
    b.call(kernels(dt).slerp_nd, out, b["p0"], b["p1"], b["t"])
    return b.shaped(out, (n,))


@overload
def lin_euler(
    e0: Array32, e1: Array32, t: Real32, seq: EulerSeq, degrees: bool = False
) -> Array32: ...
@overload
def lin_euler(
    e0: ArrayLike, e1: ArrayLike, t: ArrayLike, seq: EulerSeq, degrees: bool = False
) -> Array64: ...
def lin_euler(
    e0: ArrayLike, e1: ArrayLike, t: ArrayLike, seq: EulerSeq, degrees: bool = False
) -> Any:
    """The lecture's LinEuler: the component-wise line ``(1−t) e0 + t e1`` of Euler triples.

    The simplest scheme, and its speed is not uniform: equal steps of the angles are not equal
    steps of rotation, and the path is not a geodesic. Convert the result with
    ``from_euler(seq, ..., degrees=degrees)`` to get rotations.

    Parameters
    ----------
    e0, e1 : array_like, shape (..., 3)
        Euler angles in the order of ``seq``.
    t : array_like, shape (...)
    seq : str
        The Euler sequence the triples are written in (checked, see :func:`from_euler`). The
        line itself is the same for every sequence; the sequence decides which rotations it
        passes through.
    degrees : bool
        The unit of ``e0``, ``e1`` and of the result. The line is the same in both units;
        what changes is the meaning you give it with :func:`from_euler`.

    Notes
    -----
    ``t = 0`` and ``t = 1`` give ``e0`` and ``e1`` exactly; there is no Ω here, and nothing
    special happens near gimbal lock except that the rotation's speed becomes very uneven.

    Examples
    --------
    >>> import slerp
    >>> slerp.lin_euler([0, 0, 0], [90, 30, 0], 0.5, "ZYX", degrees=True)
    array([45., 15.,  0.])
    """
    _xp.refuse("lin_euler", e0, e1, t)
    _seq(seq)
    check_bool("degrees", degrees)
    a0 = as_real_array(e0, "e0")
    a1 = as_real_array(e1, "e1")
    check_core(a0, "e0", (3,), f"Euler angles in the order of {seq!r}")
    check_core(a1, "e1", (3,), f"Euler angles in the order of {seq!r}")
    tt = as_real_array(t, "t")
    dt = result_dtype(e0, e1, t)
    b = Batch(dt, {"e0": (a0, (3,)), "e1": (a1, (3,)), "t": (tt, ())})
    out = b.empty((3,))
    b.call(kernels(dt).lin_euler, out, b["e0"], b["e1"], b["t"])
    return b.shaped(out, (3,))


@overload
def lin_mat(m0: Array32, m1: Array32, t: Real32, project: bool = True) -> Array32: ...
@overload
def lin_mat(m0: ArrayLike, m1: ArrayLike, t: ArrayLike, project: bool = True) -> Array64: ...
def lin_mat(m0: ArrayLike, m1: ArrayLike, t: ArrayLike, project: bool = True) -> Any:
    """The lecture's LinMat: the element-wise line ``(1−t) M0 + t M1`` between matrices.

    The blend of two rotation matrices is not a rotation (it shrinks, down to singular for
    rotations 180° apart). With ``project=True`` the 3×3 rotation block of each blend is
    replaced by its nearest rotation (the rotation factor of its polar decomposition, see
    :func:`from_matrix`): the lecture's "interpolation curve projected on the unit
    quaternion sphere". For 4×4 homogeneous matrices the translation column is blended
    linearly and kept; the bottom row is ``[0, 0, 0, 1]``.

    Parameters
    ----------
    m0, m1 : array_like, shape (..., 3, 3) or (..., 4, 4)
    t : array_like, shape (...)
    project : bool
        Project the rotation block back to a rotation (default) or return the raw blend.

    Returns
    -------
    ndarray, same matrix shape as the inputs

    Raises
    ------
    DegenerateError
        With ``project=True``, when a blend has no unique nearest rotation (two rotations
        180° apart at ``t = 1/2``) or is a reflection; never NaN.

    Notes
    -----
    Endpoints: ``m0``, ``m1`` (projected when ``project``). The projected path follows the same
    great arc as Slerp for rotations about one axis, but not at constant speed.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> r1 = slerp.as_matrix(slerp.from_axis_angle([0, 0, 1], np.pi / 2))
    >>> m = slerp.lin_mat(np.eye(3), r1, 0.5)
    >>> np.degrees(slerp.as_rotvec(slerp.from_matrix(m))).round(9)
    array([ 0.,  0., 45.])
    >>> np.linalg.det(slerp.lin_mat(np.eye(3), r1, 0.5, project=False)).round(3)
    np.float64(0.5)
    """
    _xp.refuse("lin_mat", m0, m1, t)
    pr = check_bool("project", project)
    a0 = as_real_array(m0, "m0")
    a1 = as_real_array(m1, "m1")
    shapes = ((3, 3), (4, 4))
    if a0.ndim < 2 or a1.ndim < 2 or a0.shape[-2:] not in shapes or a0.shape[-2:] != a1.shape[-2:]:
        raise InvalidArgumentError(
            f"m0 and m1 must both have shape (..., 3, 3) or both (..., 4, 4), got shapes "
            f"{a0.shape} and {a1.shape}"
        )
    d = a0.shape[-1]
    tt = as_real_array(t, "t")
    dt = result_dtype(m0, m1, t)
    b = Batch(dt, {"m0": (a0, (d, d)), "m1": (a1, (d, d)), "t": (tt, ())})
    out = b.empty((d, d))
    b.call(kernels(dt).lin_mat, out, b["m0"], b["m1"], b["t"], pr)
    return b.shaped(out, (d, d))
