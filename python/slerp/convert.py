"""Conversions between unit quaternions (x, y, z, w) and other descriptions of a rotation.

Euler angles (all 12 sequences, intrinsic and extrinsic, as scipy names them), rotation
matrices (3×3 and homogeneous 4×4), axis–angle, rotation vectors, the (w, x, y, z) order, and
scipy's ``Rotation``. Every function broadcasts, keeps float32 as float32, returns new arrays.
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np

from slerp import _xp
from slerp._array import (
    Batch,
    as_real_array,
    check_bool,
    check_core,
    kernels,
    map_one,
    relocate,
    result_dtype,
)
from slerp._core import small as _small
from slerp._typing import Array32, Array64, ArrayLike, Real32
from slerp._xp import convert as _xpc
from slerp.errors import InvalidArgumentError, SlerpError
from slerp.options import AxesSeq, EulerSeq, SixDLayout

_ND = np.ndarray  # the array-API hook's exact type test

__all__ = [
    "as_6d",
    "as_axis_angle",
    "as_euler",
    "as_matrix",
    "as_rotvec",
    "as_wxyz",
    "from_6d",
    "from_axis_angle",
    "from_euler",
    "from_matrix",
    "from_rotvec",
    "from_scipy",
    "from_wxyz",
    "to_scipy",
]

_Q = "quaternions in (x, y, z, w) order"


def _relocated(e: SlerpError, x: Any, core: int, name: str) -> SlerpError:
    """A fast-path core error relocated as the general path does (``x`` with ``core``
    trailing dimensions, ``atleast_1d`` as the general path reads it)."""
    shape = tuple(np.shape(x)) or (1,)
    batch = shape[: len(shape) - core]
    return relocate(e, batch, {name: batch})


def _seq(seq: Any) -> str:
    if not isinstance(seq, str):
        raise TypeError(f"seq must be a string such as 'XYZ' or 'zyx', got {seq!r}")
    kernels(np.dtype(np.float64)).check_seq(seq)
    return seq


@overload
def from_euler(seq: AxesSeq, angles: Array32, degrees: bool = False) -> Array32: ...
@overload
def from_euler(seq: AxesSeq, angles: ArrayLike, degrees: bool = False) -> Array64: ...
def from_euler(seq: AxesSeq, angles: ArrayLike, degrees: bool = False) -> Any:
    """Unit quaternions from Euler angles about 1, 2 or 3 axes.

    Parameters
    ----------
    seq : str
        One to three axes from x, y, z, no axis next to itself. Upper case ``"XYZ"``:
        intrinsic (about the moving body axes, ``R = R_X(a0) R_Y(a1) R_Z(a2)``); lower case
        ``"xyz"``: extrinsic (about the fixed world axes, ``R = R_z(a2) R_y(a1) R_x(a0)``).
        Proper (``"ZXZ"``) and Tait–Bryan sequences; ``"z"`` or ``"XY"`` for fewer axes.
    angles : array_like, shape (..., len(seq)), or a scalar for one axis
        The angles, in the order of ``seq``. scipy's shape rule: the result has shape
        ``atleast_1d(angles).shape[:-1] + (4,)``, so ``("z", 90)`` and ``("z", [90])`` give
        one rotation, ``("z", [[90], [45]])`` two, ``("xy", [[10, 20]])`` shape (1, 4), and
        ``("z", [90, 45])`` is an error (the last axis must hold one angle per axis of
        ``seq``).
    degrees : bool
        Angles in degrees instead of radians.

    Returns
    -------
    ndarray, shape (...) + (4,)
        Unit quaternions (x, y, z, w).

    Raises
    ------
    InvalidArgumentError
        For a bad ``seq`` or angles whose last axis does not hold ``len(seq)`` angles.
    NonFiniteError
        For NaN or infinite angles, naming the first.

    Examples
    --------
    >>> import slerp
    >>> slerp.from_euler("ZYX", [90, 0, 0], degrees=True).round(6)
    array([0.      , 0.      , 0.707107, 0.707107])
    >>> slerp.from_euler("z", 90, degrees=True).round(6)
    array([0.      , 0.      , 0.707107, 0.707107])
    >>> slerp.from_euler("z", [[90], [45]], degrees=True).shape
    (2, 4)
    >>> slerp.from_euler("xy", [[10, 20]], degrees=True).shape
    (1, 4)
    """
    try:
        r = _small.from_euler(seq, angles, degrees)
    except SlerpError as e:
        raise _relocated(e, angles, 1, "angles") from None
    if r is not None:
        return r
    if (xp := _xp.other(angles)) is not None:
        return _xpc.from_euler(xp, seq, angles, degrees)
    if not isinstance(seq, str):
        raise TypeError(f"seq must be a string such as 'XYZ', 'zx' or 'z', got {seq!r}")
    n = kernels(np.dtype(np.float64)).check_axes(seq)
    deg = check_bool("degrees", degrees)
    a = np.atleast_1d(as_real_array(angles, "angles"))
    if a.shape[-1] != n:
        raise InvalidArgumentError(
            f"angles must have shape (..., {n}) (one angle per axis of {seq!r}), got shape "
            f"{np.shape(angles)}"
        )
    dt = result_dtype(angles)
    b = Batch(dt, {"angles": (a, (n,))})
    out = b.empty((4,))
    b.call(kernels(dt).from_euler_axes, out, b["angles"], seq, deg)
    res: np.ndarray = b.shaped(out, (4,))
    return res


@overload
def as_euler(q: Array32, seq: EulerSeq, degrees: bool = False) -> Array32: ...
@overload
def as_euler(q: ArrayLike, seq: EulerSeq, degrees: bool = False) -> Array64: ...
def as_euler(q: ArrayLike, seq: EulerSeq, degrees: bool = False) -> Any:
    """Euler angles of unit quaternions (the direct method of Bernardes & Zwaan, as scipy).

    Ranges: first and third angles in [−π, π]; the second in [0, π] for proper sequences and in
    [−π/2, π/2] for Tait–Bryan ones. At gimbal lock *exactly* the third angle is set to 0
    (scipy's rule, without scipy's warning); near it the general formula is kept, so
    ``from_euler(seq, as_euler(q, seq))`` reproduces ``q`` (up to sign) to rounding everywhere.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_euler("xyz", [10, 20, 30], degrees=True)
    >>> slerp.as_euler(q, "xyz", degrees=True).round(9)
    array([10., 20., 30.])
    """
    try:
        r = _small.as_euler(q, seq, degrees)
    except SlerpError as e:
        raise _relocated(e, q, 1, "q") from None
    if r is not None:
        return r
    _xp.refuse("as_euler", q)
    s = _seq(seq)
    deg = check_bool("degrees", degrees)
    return map_one("as_euler", q, "q", (4,), _Q, (3,), s, deg)


@overload
def from_matrix(m: Array32) -> Array32: ...
@overload
def from_matrix(m: ArrayLike) -> Array64: ...
def from_matrix(m: ArrayLike) -> Any:
    """Unit quaternions (canonical sign, w ≥ 0) of the rotations nearest to matrices.

    For an exact rotation matrix this is its quaternion; for any other 3×3 matrix with
    positive determinant it is the rotation nearest in the Frobenius norm (the rotation factor
    of the polar decomposition), found as the dominant eigenvector of Bar-Itzhack's symmetric
    4×4 matrix. A 4×4 matrix is read as homogeneous: its translation is ignored and its bottom
    row must be ``[0, 0, 0, 1]``.

    Raises
    ------
    DegenerateError
        For a reflection (determinant < 0) or a matrix with no unique nearest rotation
        (rank < 2), naming the first such matrix. Both tests are relative, at the limit of
        float64: a determinant below ``-1e-12 · (‖M‖²/3)^(3/2)`` is a reflection (a slightly
        negative determinant above that is treated as singular-but-positive), and an
        eigenvalue gap below ``1e-12`` of the largest eigenvalue counts as no unique answer.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> slerp.from_matrix(np.diag([1.0, -1.0, -1.0]))  # half-turn about x
    array([1., 0., 0., 0.])
    >>> slerp.from_matrix(2.0 * np.eye(3))  # nearest rotation of a scaled identity
    array([0., 0., 0., 1.])
    """
    try:
        r = _small.from_matrix(m)
    except SlerpError as e:
        raise _relocated(e, m, 2, "m") from None
    if r is not None:
        return r
    if (xp := _xp.other(m)) is not None:
        return _xpc.from_matrix(xp, m)
    a = as_real_array(m, "m")
    if a.ndim < 2 or a.shape[-2:] not in ((3, 3), (4, 4)):
        raise InvalidArgumentError(
            f"m must have shape (..., 3, 3) or (..., 4, 4) (rotation or homogeneous matrices), "
            f"got shape {a.shape}"
        )
    d = a.shape[-1]
    return map_one("from_matrix", m, "m", (d, d), "matrices", (4,))


@overload
def as_matrix(q: Array32, homogeneous: bool = False) -> Array32: ...
@overload
def as_matrix(q: ArrayLike, homogeneous: bool = False) -> Array64: ...
def as_matrix(q: ArrayLike, homogeneous: bool = False) -> Any:
    """Rotation matrices (acting on column vectors, ``v' = M v``) of unit quaternions.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    homogeneous : bool
        Return 4×4 homogeneous matrices (zero translation) instead of 3×3.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> slerp.as_matrix(slerp.from_axis_angle([0, 0, 1], np.pi / 2)).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    try:
        r = _small.quat1(4, q, homogeneous)
    except SlerpError as e:
        raise _relocated(e, q, 1, "q") from None
    if r is not None:
        return r
    if (xp := _xp.other(q)) is not None:
        return _xpc.as_matrix(xp, q, homogeneous)
    h = check_bool("homogeneous", homogeneous)
    d = 4 if h else 3
    return map_one("as_matrix", q, "q", (4,), _Q, (d, d))


@overload
def from_axis_angle(axis: Array32, angle: Real32, degrees: bool = False) -> Array32: ...
@overload
def from_axis_angle(axis: ArrayLike, angle: ArrayLike, degrees: bool = False) -> Array64: ...
def from_axis_angle(axis: ArrayLike, angle: ArrayLike, degrees: bool = False) -> Any:
    """Rotation by ``angle`` about ``axis``: ``(sin(angle/2) n̂, cos(angle/2))``.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axes, any non-zero length (they are normalised).
    angle : array_like, shape (...)
        Angles (radians unless ``degrees``), broadcast against the axes' batch shape.

    Examples
    --------
    >>> import slerp
    >>> slerp.from_axis_angle([0, 0, 2.0], 180, degrees=True).round(12) + 0.0
    array([0., 0., 1., 0.])
    """
    if (xp := _xp.other(axis, angle)) is not None:
        return _xpc.from_axis_angle(xp, axis, angle, degrees)
    deg = check_bool("degrees", degrees)
    ax = as_real_array(axis, "axis")
    check_core(ax, "axis", (3,), "rotation axes")
    an = as_real_array(angle, "angle")
    dt = result_dtype(axis, angle)
    b = Batch(dt, {"axis": (ax, (3,)), "angle": (an, ())})
    out = b.empty((4,))
    b.call(kernels(dt).from_axis_angle, out, b["axis"], b["angle"], deg)
    return b.shaped(out, (4,))


@overload
def as_axis_angle(q: Array32, degrees: bool = False) -> tuple[Array32, np.float32 | Array32]: ...
@overload
def as_axis_angle(q: ArrayLike, degrees: bool = False) -> tuple[Array64, np.float64 | Array64]: ...
def as_axis_angle(q: ArrayLike, degrees: bool = False) -> Any:
    """Unit axes (..., 3) and angles (...) in [0, π] of unit quaternions.

    The identity gives axis (1, 0, 0) and angle 0; a half-turn gives the axis whose first
    non-zero component is positive.

    Examples
    --------
    >>> import slerp
    >>> axis, angle = slerp.as_axis_angle(slerp.from_axis_angle([0, 1, 0], 1.0))
    >>> axis.round(12) + 0.0, round(float(angle), 12)
    (array([0., 1., 0.]), 1.0)
    """
    if type(q) is not _ND and (xp := _xp.other(q)) is not None:
        return _xpc.as_axis_angle(xp, q, degrees)
    deg = check_bool("degrees", degrees)
    a = as_real_array(q, "q")
    check_core(a, "q", (4,), _Q)
    dt = result_dtype(q)
    b = Batch(dt, {"q": (a, (4,))})
    axis = b.empty((3,))
    angle = b.empty(())
    b.call(kernels(dt).as_axis_angle, axis, angle, b["q"], deg)
    return b.shaped(axis, (3,)), b.shaped(angle, ())


@overload
def from_rotvec(v: Array32, degrees: bool = False) -> Array32: ...
@overload
def from_rotvec(v: ArrayLike, degrees: bool = False) -> Array64: ...
def from_rotvec(v: ArrayLike, degrees: bool = False) -> Any:
    """Unit quaternions of rotation vectors (axis × angle), exact for tiny angles.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> slerp.from_rotvec([0, 0, np.pi]).round(12) + 0.0
    array([0., 0., 1., 0.])
    """
    try:
        r = _small.from_rotvec(v, degrees)
    except SlerpError as e:
        raise _relocated(e, v, 1, "v") from None
    if r is not None:
        return r
    if (xp := _xp.other(v)) is not None:
        return _xpc.from_rotvec(xp, v, degrees)
    deg = check_bool("degrees", degrees)
    return map_one("from_rotvec", v, "v", (3,), "rotation vectors", (4,), deg)


@overload
def as_rotvec(q: Array32, degrees: bool = False) -> Array32: ...
@overload
def as_rotvec(q: ArrayLike, degrees: bool = False) -> Array64: ...
def as_rotvec(q: ArrayLike, degrees: bool = False) -> Any:
    """Rotation vectors (length = angle in [0, π]) of unit quaternions.

    Examples
    --------
    >>> import slerp
    >>> slerp.as_rotvec(slerp.from_rotvec([0.1, -0.2, 0.3])).round(12)
    array([ 0.1, -0.2,  0.3])
    """
    try:
        r = _small.quat1(5, q, degrees)
    except SlerpError as e:
        raise _relocated(e, q, 1, "q") from None
    if r is not None:
        return r
    if (xp := _xp.other(q)) is not None:
        return _xpc.as_rotvec(xp, q, degrees)
    deg = check_bool("degrees", degrees)
    return map_one("as_rotvec", q, "q", (4,), _Q, (3,), deg)


@overload
def from_wxyz(a: Array32) -> Array32: ...
@overload
def from_wxyz(a: ArrayLike) -> Array64: ...
def from_wxyz(a: ArrayLike) -> Any:
    """Reorder quaternions from (w, x, y, z) — Eigen's constructor, numpy-quaternion, GLM's
    ``quat(w, x, y, z)``, BVH-era tools — to this library's (x, y, z, w).

    Examples
    --------
    >>> import slerp
    >>> slerp.from_wxyz([1.0, 0, 0, 0])
    array([0., 0., 0., 1.])
    """
    if type(a) is not _ND and (xp := _xp.other(a)) is not None:
        return _xpc.from_wxyz(xp, a)
    x = as_real_array(a, "a")
    check_core(x, "a", (4,), "quaternions in (w, x, y, z) order")
    return np.array(x[..., [1, 2, 3, 0]], dtype=result_dtype(a))


@overload
def as_wxyz(q: Array32) -> Array32: ...
@overload
def as_wxyz(q: ArrayLike) -> Array64: ...
def as_wxyz(q: ArrayLike) -> Any:
    """Reorder quaternions from (x, y, z, w) to (w, x, y, z).

    Examples
    --------
    >>> import slerp
    >>> slerp.as_wxyz([0, 0, 0, 1.0])
    array([1., 0., 0., 0.])
    """
    if type(q) is not _ND and (xp := _xp.other(q)) is not None:
        return _xpc.as_wxyz(xp, q)
    x = as_real_array(q, "q")
    check_core(x, "q", (4,), _Q)
    return np.array(x[..., [3, 0, 1, 2]], dtype=result_dtype(q))


def from_scipy(r: Any) -> Array64:
    """Quaternions (x, y, z, w) of a ``scipy.spatial.transform.Rotation``.

    Examples
    --------
    >>> import slerp
    >>> from scipy.spatial.transform import Rotation
    >>> slerp.from_scipy(Rotation.identity())
    array([0., 0., 0., 1.])
    """
    try:
        as_quat = r.as_quat
    except AttributeError:
        raise TypeError(
            f"r must be a scipy.spatial.transform.Rotation, got {type(r).__name__}"
        ) from None
    return np.array(as_quat(), dtype=np.float64)


def to_scipy(q: Any) -> Any:
    """A ``scipy.spatial.transform.Rotation`` holding the quaternions ``q`` (x, y, z, w).

    scipy is needed only for this function (``pip install slerp[scipy]``).

    Examples
    --------
    >>> import slerp
    >>> slerp.to_scipy([0, 0, 0, 1.0]).as_rotvec()
    array([0., 0., 0.])
    """
    try:
        from scipy.spatial.transform import Rotation
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("to_scipy needs scipy: pip install scipy") from None
    x = as_real_array(q, "q")
    check_core(x, "q", (4,), _Q)
    dt = result_dtype(q)
    b = Batch(dt, {"q": (x, (4,))})
    b.call(kernels(dt).check_unit, b["q"])
    return Rotation.from_quat(np.asarray(x, dtype=np.float64))


def as_6d(q: ArrayLike, layout: SixDLayout = "columns") -> Any:
    """The 6D representation of rotations (Zhou et al., CVPR 2019): two columns (or rows) of
    the rotation matrix, the continuous representation networks regress.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (x, y, z, w); any array-API namespace (the result is of the same).
    layout : {"columns", "rows", "interleaved"}
        ``"columns"`` (default, Zhou et al.'s code): the first column then the second,
        ``(r00, r10, r20, r01, r11, r21)``. ``"rows"`` (pytorch3d's ``matrix_to_rotation_6d``):
        the first two rows, ``(r00, r01, r02, r10, r11, r12)``. ``"interleaved"``:
        ``M[..., :2]`` read row-major, ``(r00, r01, r10, r11, r20, r21)``.

    Returns
    -------
    array, shape (..., 6)

    Notes
    -----
    ``M`` is :func:`as_matrix` of ``q`` (normalised first); no Ω here. The inverse is
    :func:`from_6d` with the same layout.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> slerp.as_6d(q).round(12) + 0.0  # columns: x -> y, y -> -x
    array([ 0.,  1.,  0., -1.,  0.,  0.])
    >>> slerp.as_6d(q, layout="rows").round(12) + 0.0
    array([ 0., -1.,  0.,  1.,  0.,  0.])
    """
    if type(q) is not _ND and (xp := _xp.other(q)) is not None:
        return _xpc.as_6d(xp, q, layout)
    lay = _xpc._layout(layout)
    return _xpc.sixd_of_matrix(np, as_matrix(q), lay)


def from_6d(d: ArrayLike, layout: SixDLayout = "columns") -> Any:
    """Unit quaternions (canonical sign, w ≥ 0) of 6D representations, by Gram–Schmidt.

    With ``a1``, ``a2`` the two 3-vectors of ``d`` in its ``layout`` (see :func:`as_6d`):
    ``b1 = a1/‖a1‖``, ``b2 = (a2 − (b1·a2) b1)/‖…‖``, ``b3 = b1 × b2``; the matrix
    ``[b1 b2 b3]`` (columns; rows for ``layout="rows"``, as pytorch3d's
    ``rotation_6d_to_matrix``) gives the quaternion (Shepperd's method). Any finite ``d`` has
    a result: it is how a network's raw output becomes a rotation.

    Parameters
    ----------
    d : array_like, shape (..., 6)
        Any finite values (not necessarily orthonormal); any array-API namespace.
    layout : {"columns", "rows", "interleaved"}

    Returns
    -------
    array, shape (..., 4)

    Notes
    -----
    *Rank-deficient input* gets a finite, documented result: ``a1 = 0`` gives ``b1 = (1, 0,
    0)``; ``a2`` zero or parallel to ``b1`` (its part orthogonal to ``b1`` at most
    ``eps·‖a2‖``) gives ``b2 = b1 × e / ‖b1 × e‖``, ``e`` the coordinate axis of ``b1``'s
    smallest component (the first such). So ``d = 0`` gives ``b1 = x``, ``b2 = x × y = z``:
    the quarter turn about x, ``(sin 45°, 0, 0, cos 45°)``. Non-finite values raise
    NonFiniteError (NaN under ``jax.jit``).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([1, 2, 3], 0.7)
    >>> bool(np.allclose(slerp.from_6d(slerp.as_6d(q)), q))
    True
    >>> slerp.from_6d([2.0, 0, 0, 1, 1, 0])  # not orthonormal: Gram-Schmidt
    array([0., 0., 0., 1.])
    """
    if type(d) is not _ND and (xp := _xp.other(d)) is not None:
        return _xpc.from_6d(xp, d, layout)
    return _xpc.from_6d_numpy(d, layout)
