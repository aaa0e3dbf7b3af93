"""Rotations acting on vectors and made from vectors, and statistics of rotations.

=================================== ====================================================
function                            what it is (scipy's twin)
=================================== ====================================================
:func:`rotate`                      ``q v q*``: rotate vectors (``Rotation.apply``)
:func:`from_two_vectors`            the shortest rotation taking one direction to another
:func:`align_vectors`               the least-squares rotation between two sets of vectors
                                    (``Rotation.align_vectors``)
:func:`look_rotation`               turn a body axis to a forward direction, +y towards up
:func:`two_bone_ik`                 a two-bone chain's rotations that put its end on a target
:func:`mean`                        the chordal mean (``Rotation.mean``)
:func:`random`                      uniform random rotations (``Rotation.random``)
:func:`magnitude`                   the rotation angle (``Rotation.magnitude``)
=================================== ====================================================

Same conventions as the rest of slerp: quaternions ``(..., 4)`` in (x, y, z, w) order,
Hamilton product, active rotations, numpy broadcasting, float32 kept as float32.
"""

from __future__ import annotations

import math
import operator
from typing import Any, overload

import numpy as np

from slerp import _xp, limits
from slerp._array import (
    F64,
    Batch,
    as_real_array,
    check_bool,
    check_choice,
    check_core,
    kernels,
    relocate,
    result_dtype,
    small_error,
)
from slerp._core import small as _small
from slerp._typing import Array32, Array64, ArrayLike, Scalar32, Scalar64
from slerp._xp import vectors as _xpv
from slerp.errors import DegenerateError, InvalidArgumentError, SlerpError
from slerp.options import FORWARD_AXES, ForwardAxis

__all__ = [
    "align_vectors",
    "from_two_vectors",
    "look_rotation",
    "magnitude",
    "mean",
    "random",
    "rotate",
    "two_bone_ik",
]

_Q = "quaternions in (x, y, z, w) order"
_IDENTITY = np.array([[0.0, 0.0, 0.0, 1.0]])


def _vectors(x: Any, name: str) -> np.ndarray:
    a = as_real_array(x, name)
    check_core(a, name, (3,), "3-vectors")
    return a


@overload
def rotate(q: Array32, v: Array32, inverse: bool = False) -> Array32: ...
@overload
def rotate(q: ArrayLike, v: ArrayLike, inverse: bool = False) -> Array64: ...
def rotate(q: ArrayLike, v: ArrayLike, inverse: bool = False) -> Any:
    """Rotate vectors: ``v' = q v q*`` (scipy's ``Rotation.apply``).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (x, y, z, w).
    v : array_like, shape (..., 3)
        Vectors; the batch shapes of ``q`` and ``v`` broadcast against each other.
    inverse : bool
        Apply the inverse rotations, ``q* v q`` (the transposed matrices).

    Returns
    -------
    ndarray, shape (broadcast batch shape) + (3,)
        The rotated vectors (float32 when ``q`` and ``v`` are both float32).

    Raises
    ------
    NotUnitError, NonFiniteError
        For a quaternion that is not unit (``q[i]``) or a vector with NaN or infinity
        (``v[i]``), naming the first one.

    Notes
    -----
    Computed as ``M v`` with ``M`` the rotation matrix of ``q`` scaled by ``2/|q|²``, so a
    quaternion within the unit tolerance acts exactly as the rotation it represents.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 0, 1], np.pi / 2)   # 90 degrees about z
    >>> slerp.rotate(q, [1.0, 0, 0]).round(12) + 0.0
    array([0., 1., 0.])
    >>> slerp.rotate(q, [[1.0, 0, 0], [0, 1, 0]], inverse=True).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.]])
    """
    try:
        r = _small.rotate(q, v, inverse)
    except SlerpError as e:
        raise small_error(e, {"q": (q, 1), "v": (v, 1)}) from None
    if r is not None:
        return r
    if (xp := _xp.other(q, v)) is not None:
        return _xpv.rotate(xp, q, v, inverse)
    inv = check_bool("inverse", inverse)
    a = as_real_array(q, "q")
    check_core(a, "q", (4,), _Q)
    x = _vectors(v, "v")
    dt = result_dtype(q, v)
    b = Batch(dt, {"q": (a, (4,)), "v": (x, (3,))})
    out = b.empty((3,))
    b.call(kernels(dt).rotate, out, b["q"], b["v"], inv)
    res: np.ndarray = b.shaped(out, (3,))
    return res


@overload
def from_two_vectors(a: Array32, b: Array32) -> Array32: ...
@overload
def from_two_vectors(a: ArrayLike, b: ArrayLike) -> Array64: ...
def from_two_vectors(a: ArrayLike, b: ArrayLike) -> Any:
    """The shortest rotation taking the direction of ``a`` to the direction of ``b``.

    The rotation about ``a × b`` by the angle between them, equal (as a rotation, to 1e-12)
    to scipy's ``Rotation.align_vectors([b], [a])[0]``, including its choice of half-turn for
    exactly antiparallel vectors: about the unit axis perpendicular to ``b`` that is zero in
    ``b``'s smallest component. (Within ~1e-6 rad of antiparallel the axis of the shortest
    rotation is ill-conditioned and scipy's result maps ``a`` onto ``b`` only to ~1e-6; this
    one does so to rounding.)

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Non-zero vectors of any length; the batch shapes broadcast.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions with ``w ≥ 0``.

    Raises
    ------
    DegenerateError
        For a zero vector, naming it (``a[i]`` or ``b[i]``).
    NonFiniteError
        For a vector with NaN or infinity.

    Notes
    -----
    The axis is computed as ``â × (b̂ ∓ â)`` and the half-angle's sine and cosine as
    ``|b̂ − â|/2`` and ``|b̂ + â|/2``, the small one of ``b̂ ∓ â`` without cancellation, so
    that parallel, antiparallel and nearly antiparallel inputs (1e-10 apart) all give a unit
    quaternion that maps ``â`` onto ``b̂`` to rounding.

    Examples
    --------
    >>> import slerp
    >>> q = slerp.from_two_vectors([1.0, 0, 0], [0, 2.0, 0])
    >>> q.round(6) + 0.0
    array([0.      , 0.      , 0.707107, 0.707107])
    >>> slerp.rotate(q, [1.0, 0, 0]).round(12) + 0.0
    array([0., 1., 0.])
    >>> slerp.from_two_vectors([1.0, 0, 0], [-1.0, 0, 0]) + 0.0   # a half-turn about z
    array([0., 0., 1., 0.])
    """
    _xp.refuse("from_two_vectors", a, b)
    x = _vectors(a, "a")
    y = _vectors(b, "b")
    dt = result_dtype(a, b)
    bt = Batch(dt, {"a": (x, (3,)), "b": (y, (3,))})
    out = bt.empty((4,))
    bt.call(kernels(dt).from_two_vectors, out, bt["a"], bt["b"])
    res: np.ndarray = bt.shaped(out, (4,))
    return res


@overload
def look_rotation(forward: Array32, up: Array32, forward_axis: ForwardAxis = "-z") -> Array32: ...
@overload
def look_rotation(
    forward: ArrayLike, up: ArrayLike = (0.0, 1.0, 0.0), forward_axis: ForwardAxis = "-z"
) -> Array64: ...
def look_rotation(
    forward: ArrayLike, up: ArrayLike = (0.0, 1.0, 0.0), forward_axis: ForwardAxis = "-z"
) -> Any:
    """The rotation that turns a body axis to ``forward``, with body +y as near ``up`` as it
    can be.

    The columns of its matrix are ``x̂ = up × ẑ / |up × ẑ|``, ``ŷ = ẑ × x̂`` and ``ẑ = −f̂``
    (``forward_axis="-z"``: the camera convention of glTF, three.js and OpenGL, GLM's
    ``quatLookAtRH``) or ``ẑ = f̂`` (``"+z"``: glTF models, Unity's ``LookRotation``, GLM's
    ``quatLookAtLH``), with ``f̂`` the direction of ``forward``.

    Parameters
    ----------
    forward : array_like, shape (..., 3)
        Directions to look along (any non-zero length).
    up : array_like, shape (..., 3)
        Up hints (any non-zero length, not parallel to ``forward``); broadcast.
    forward_axis : {"-z", "+z"}
        The body axis that ends up along ``forward``.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions with ``w ≥ 0``.

    Raises
    ------
    DegenerateError
        For a zero ``forward`` or ``up``, or ``forward`` parallel to ``up`` (the sine of the
        angle between them below 1e-12), naming the first such item.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.look_rotation([1.0, 0, 0])        # a camera looking along +x
    >>> slerp.rotate(q, [0, 0, -1.0]).round(12) + 0.0   # its -z axis
    array([1., 0., 0.])
    >>> slerp.rotate(q, [0, 1.0, 0]).round(12) + 0.0    # its +y axis stays up
    array([0., 1., 0.])
    >>> q = slerp.look_rotation([0, 0, 1.0], forward_axis="+z")   # a model facing +z
    >>> q + 0.0
    array([0., 0., 0., 1.])
    """
    _xp.refuse("look_rotation", forward, up)
    ax = check_choice("forward_axis", forward_axis, FORWARD_AXES)
    f = _vectors(forward, "forward")
    u = _vectors(up, "up")
    dt = result_dtype(forward, up)
    b = Batch(dt, {"forward": (f, (3,)), "up": (u, (3,))})
    out = b.empty((4,))
    b.call(kernels(dt).look_rotation, out, b["forward"], b["up"], ax)
    res: np.ndarray = b.shaped(out, (4,))
    return res


def two_bone_ik(
    root: ArrayLike, mid: ArrayLike, end: ArrayLike, target: ArrayLike, pole: ArrayLike
) -> tuple[Any, Any]:
    """Analytic two-bone IK: the world-space rotations of a chain's upper and lower bones
    (thigh and shin, upper arm and forearm) that put its end on ``target``, the middle joint
    on the side of ``pole``.

    With the chain ``a → b → c`` (``root``, ``mid``, ``end``), bone lengths ``l1 = |b − a|``,
    ``l2 = |c − b|``, the target ``t`` and the pole direction ``P``:

    1. the reach ``D = clamp(|t − a|, |l1 − l2|, l1 + l2)`` along ``d̂ = (t − a)/|t − a|``
       (a target out of reach is met as near as the lengths allow: fully stretched towards
       it, or folded as far as they go), the new end ``e = a + D d̂``;
    2. the knee's side ``p̂``: the unit part of ``P`` perpendicular to ``d̂``;
    3. the knee by the law of cosines, ``k = a + x d̂ + h p̂`` with
       ``x = (l1² − l2² + D²) / (2D)``, ``h = √(l1² − x²)``;
    4. ``upper``: the shortest rotation taking ``b − a`` to ``k − a``; ``lower = s ⊗ upper``
       with ``s`` the shortest rotation taking ``upper (c − b) upper*`` to ``e − k`` (the
       shin's twist follows the thigh's).

    Parameters
    ----------
    root, mid, end : array_like, shape (..., 3)
        World positions of the chain's joints (hip, knee, ankle); neither bone of zero length.
    target : array_like, shape (..., 3)
        Where the end should go.
    pole : array_like, shape (..., 3)
        A direction (not a point): the middle joint bends towards its part perpendicular to
        the root–target line. The batch shapes of all five broadcast.

    Returns
    -------
    upper, lower : ndarray, shape (..., 4)
        **World-space, total** deltas (unit, ``w ≥ 0``): the new world rotation of the upper
        bone is ``upper ⊗ W_upper``, of the lower bone ``lower ⊗ W_lower``; the new middle
        joint ``a + upper (b − a)``, the new end ``b' + lower (c − b)``. Bone lengths are
        unchanged exactly (rotations); a reachable target is reached to rounding (1e-12 of
        the chain's length in float64). float32 inputs give float32 outputs (computed in
        float64, rounded once).

    Raises
    ------
    DegenerateError
        A bone of zero length (``mid`` on ``root``, or ``end`` on ``mid``), naming the item.
    NonFiniteError
        NaN or infinity in any input, naming it.

    Notes
    -----
    Degenerate chains give finite rotations: a target on the root folds the chain along the
    current end's direction (the upper bone's when the end is on the root too); a pole that
    is zero or along the target line (sine below 1e-9) leaves the knee on its current side,
    ``b − a`` perpendicular to ``d̂``; when that is zero too (a straight chain along ``d̂``),
    a fixed perpendicular of ``d̂`` (zero in its smallest component): deterministic, but
    arbitrary — give a pole. A target at or beyond full reach straightens the chain. Near
    full reach (``D = l1 + l2 − ε``) the knee's offset ``h ≈ √(2 ε l1 l2 / (l1 + l2))`` moves
    fast with the target, exactly computed; near a fully folded chain the shin's shortest arc
    is close to a half-turn, whose axis is ill-conditioned (the end is still on the target).

    Examples
    --------
    A leg hanging straight down, both bones 1 long, the hip 1.732 above the target: the knee
    bends 30° forward, towards the pole ``+z``.

    >>> import numpy as np, slerp
    >>> hip, knee, ankle = [0, 2.0, 0], [0, 1.0, 0], [0, 0.0, 0]
    >>> up, lo = slerp.two_bone_ik(hip, knee, ankle, [0, 2 - np.sqrt(3), 0], [0, 0, 1.0])
    >>> new_knee = hip + slerp.rotate(up, np.subtract(knee, hip))
    >>> new_knee.round(6) + 0.0
    array([0.      , 1.133975, 0.5     ])
    >>> (new_knee + slerp.rotate(lo, np.subtract(ankle, knee))).round(12) + 0.0
    array([0.      , 0.267949, 0.      ])
    """
    names = ("root", "mid", "end", "target", "pole")
    given = (root, mid, end, target, pole)
    vs: dict[str, tuple[np.ndarray, tuple[int, ...]]] = {
        n: (_vectors(x, n), (3,)) for n, x in zip(names, given)
    }
    dt = result_dtype(*given)
    b = Batch(dt, vs)
    upper, lower = b.empty((4,)), b.empty((4,))
    b.call(kernels(dt).two_bone_ik, upper, lower, *(b[n] for n in names))
    return b.shaped(upper, (4,)), b.shaped(lower, (4,))


@overload
def align_vectors(
    a: Array32, b: Array32, weights: Array32 | None = None
) -> tuple[Array32, float]: ...
@overload
def align_vectors(
    a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None
) -> tuple[Array64, float]: ...
def align_vectors(a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None) -> Any:
    """The rotation that best maps the vectors ``b`` onto ``a`` in least squares (Wahba's
    problem), with scipy's ``Rotation.align_vectors`` semantics.

    Minimises ``Σ wᵢ |aᵢ − R bᵢ|²`` over rotations ``R``. One problem per call, as scipy.

    Parameters
    ----------
    a, b : array_like, shape (3,) or (N, 3)
        Corresponding vectors (the same shape).
    weights : array_like, shape (N,), optional
        Non-negative weights (default all 1). One infinite weight makes that pair *primary*:
        it is aligned exactly, and the other pairs then fix the rotation about it.

    Returns
    -------
    q : ndarray, shape (4,)
        The rotation (unit quaternion, w ≥ 0).
    rssd : float
        ``sqrt(Σ wᵢ |aᵢ − R bᵢ|²)`` at the optimum, as scipy defines it: over the pairs with a
        finite weight (an infinitely weighted primary pair is left out).

    Raises
    ------
    DegenerateError
        When the vectors do not determine a unique rotation (the pairs with non-zero weight
        are all parallel to rounding, or all weights are zero; scipy only warns), for a zero
        primary vector, a negative weight, or a second infinite weight.
    InvalidArgumentError
        For shapes that differ or are not (3,) / (N, 3), or ``weights`` not of shape (N,).
    NonFiniteError
        For NaN or infinity in ``a`` or ``b``, or NaN in ``weights``.

    Notes
    -----
    A single pair (or one infinite weight) takes scipy's primary-vector solution: the
    shortest rotation of ``b`` onto ``a`` (:func:`from_two_vectors`), then the rotation about
    ``a`` that best aligns the rest in its normal plane. Otherwise Davenport's q-method: the
    dominant eigenvector of the symmetric 4×4 matrix of ``B = Σ wᵢ aᵢ bᵢᵀ`` (the same optimum
    as the SVD of Kabsch's method, a proper rotation even when det B < 0). ``rssd`` is summed
    directly; scipy's ``sqrt(max(Σ wᵢ(|aᵢ|² + |bᵢ|²) − 2 Σ sᵢ, 0))`` is the same number up to
    its cancellation (about ``1e-16 Σ wᵢ(|aᵢ|² + |bᵢ|²) / rssd``).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 0, 1], 0.5)
    >>> b = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> est, rssd = slerp.align_vectors(slerp.rotate(q, b), b)
    >>> bool(np.allclose(est, q)), rssd < 1e-12
    (True, True)
    >>> est, rssd = slerp.align_vectors([0, 1.0, 0], [1.0, 0, 0])   # one pair: exact
    >>> est.round(6) + 0.0, rssd
    (array([0.      , 0.      , 0.707107, 0.707107]), 0.0)
    """
    _xp.refuse("align_vectors", a, b, weights)
    x = as_real_array(a, "a")
    y = as_real_array(b, "b")
    for arr, name in ((x, "a"), (y, "b")):
        if arr.ndim not in (1, 2) or arr.shape[-1] != 3:
            raise InvalidArgumentError(
                f"{name} must have shape (3,) or (N, 3) (3-vectors), got shape {arr.shape}"
            )
    if x.shape != y.shape:
        raise InvalidArgumentError(f"a and b must have the same shape, got {x.shape} and {y.shape}")
    x2 = np.atleast_2d(x)
    n = x2.shape[0]
    args: list[Any] = [a, b]
    w = None
    if weights is not None:
        wa = as_real_array(weights, "weights")
        if wa.shape != (n,):
            raise InvalidArgumentError(
                f"weights must have shape ({n},) (one per vector pair), got shape {wa.shape}"
            )
        args.append(weights)
        w = wa
    dt = result_dtype(*args)
    xa = np.ascontiguousarray(x2, dtype=dt)
    ya = np.ascontiguousarray(np.atleast_2d(y), dtype=dt)
    wf = None if w is None else np.ascontiguousarray(w, dtype=dt)
    out = np.empty((1, 4), dtype=dt)
    try:
        rssd = kernels(dt).align_vectors(out, xa, ya, wf)
    except SlerpError as e:
        own: dict[str, tuple[int, ...]] = {"a": (n,), "b": (n,), "weights": (n,)}
        if isinstance(e, DegenerateError) and str(getattr(e, "detail", "")).startswith("and b"):
            own["a"] = ()  # about the whole problem, not about a[0]: "a and b do not ..."
        raise relocate(e, (n,), own) from None
    return out[0], float(rssd)


def _axes(axis: Any, nd: int) -> tuple[int, ...]:
    if axis is None:
        return tuple(range(nd))
    items = axis if isinstance(axis, tuple) else (axis,)
    out = []
    for ax in items:
        try:
            i = operator.index(ax)
        except TypeError:
            raise TypeError(f"axis must be None, an int or a tuple of ints, got {axis!r}") from None
        if not -nd <= i < nd:
            raise InvalidArgumentError(
                f"axis {i} is out of bounds for the batch shape of q ({nd} dimensions)"
            )
        out.append(i % nd)
    return tuple(sorted(set(out)))


@overload
def mean(
    q: Array32, weights: Array32 | None = None, axis: int | tuple[int, ...] | None = None
) -> Array32: ...
@overload
def mean(
    q: ArrayLike, weights: ArrayLike | None = None, axis: int | tuple[int, ...] | None = None
) -> Array64: ...
def mean(
    q: ArrayLike, weights: ArrayLike | None = None, axis: int | tuple[int, ...] | None = None
) -> Any:
    """The chordal mean of rotations (scipy's ``Rotation.mean``), with the canonical sign.

    The rotation ``R`` that minimises ``Σ wᵢ ‖Rᵢ − R‖²_F`` over the rotation matrices:
    Markley's eigenvector method, the dominant eigenvector of ``M = Σ wᵢ qᵢ qᵢᵀ``. ``M`` is
    the same for ``q`` and ``-q``, so the mean does not depend on the signs of the inputs;
    the result has ``w ≥ 0`` (scipy's sign is arbitrary).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.
    weights : array_like, optional
        Non-negative weights, broadcastable to the batch shape ``q.shape[:-1]`` (default all
        equal).
    axis : None, int or tuple of ints
        The batch axes to average over (default all of them).

    Returns
    -------
    ndarray, shape (the batch shape without ``axis``) + (4,)

    Raises
    ------
    DegenerateError
        When a mean is not unique (e.g. two rotations 180° apart with equal weights, or all
        weights zero: the two largest eigenvalues of ``M`` within 1e-12 relative), naming the
        first quaternion of that set, or for a negative weight.
    InvalidArgumentError
        For an empty set, ``weights`` that do not broadcast, or an axis out of bounds.
    NotUnitError, NonFiniteError
        For bad quaternions or non-finite weights, naming the first.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 0, 1], np.radians([10, 20, 30]))
    >>> np.degrees(slerp.as_rotvec(slerp.mean(q))).round(9) + 0.0
    array([ 0.,  0., 20.])
    >>> bool(np.allclose(slerp.mean(q * [[1], [-1], [1]]), slerp.mean(q)))   # signs do not matter
    True
    >>> slerp.mean(np.stack([q, q]), axis=1).shape
    (2, 4)
    """
    _xp.refuse("mean", q, weights)
    a = as_real_array(q, "q")
    check_core(a, "q", (4,), _Q)
    batch = tuple(a.shape[:-1])
    nd = len(batch)
    red = _axes(axis, nd)
    keep = tuple(i for i in range(nd) if i not in red)
    perm = keep + red
    keep_shape = tuple(batch[i] for i in keep)
    length = math.prod(batch[i] for i in red)
    if length == 0:
        raise InvalidArgumentError(
            f"the mean of an empty set of rotations is undefined (q has shape {a.shape})"
        )
    args: list[Any] = [q]
    w_own: tuple[int, ...] = ()
    wf = None
    if weights is not None:
        wa = as_real_array(weights, "weights")
        w_own = tuple(wa.shape)
        try:
            wb = np.broadcast_to(wa, batch)
        except ValueError:
            raise InvalidArgumentError(
                f"weights of shape {wa.shape} do not broadcast to the batch shape {batch} of q"
            ) from None
        args.append(weights)
    dt = result_dtype(*args)
    qa = np.ascontiguousarray(np.transpose(a, perm + (nd,)), dtype=dt).reshape(-1, 4)
    if weights is not None:
        wf = np.ascontiguousarray(np.transpose(wb, perm), dtype=dt).reshape(-1)
    out = np.empty((math.prod(keep_shape), 4), dtype=dt)
    try:
        kernels(dt).mean(out, qa, length, wf)
    except SlerpError as e:
        flat = getattr(e, "index", None)
        if flat is None:
            raise
        shape_p = tuple(batch[i] for i in perm)
        mp = np.unravel_index(int(flat), shape_p) if shape_p else ()
        multi = [0] * nd
        for k, i in enumerate(perm):
            multi[i] = int(mp[k])
        own = {"q": batch, "weights": w_own}
        raise relocate(e, batch, own, tuple(multi)) from None
    r = out.reshape(keep_shape + (4,))
    return r


def random(
    n: int | None = None,
    rng: int | np.random.Generator | np.random.SeedSequence | None = None,
) -> Array64:
    """Uniformly distributed random rotations (the Haar measure on SO(3)).

    Four independent standard normal numbers, normalised: the 4-D Gaussian is isotropic, so
    the result is uniform on the unit sphere S³, whose image under ``q ↦ R(q)`` is the uniform
    distribution on SO(3). The rotation angles θ then have the density ``(1 − cos θ)/π`` on
    [0, π] (distribution function ``(θ − sin θ)/π``) and the axes are uniform on the sphere.

    Parameters
    ----------
    n : int or None
        How many (None: one rotation, shape (4,)).
    rng : None, int, numpy.random.Generator or SeedSequence
        Passed to ``numpy.random.default_rng``: a seed makes the result reproducible.

    Returns
    -------
    ndarray, shape (4,) or (n, 4)
        Unit quaternions, float64.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.random(1000, rng=42)
    >>> q.shape, bool(np.allclose(np.linalg.norm(q, axis=-1), 1))
    ((1000, 4), True)
    >>> bool(np.array_equal(slerp.random(3, rng=7), slerp.random(3, rng=7)))
    True
    """
    if n is None:
        size: tuple[int, ...] = (1,)
    else:
        try:
            k = operator.index(n)
        except TypeError:
            raise TypeError(f"n must be an int or None, got {n!r}") from None
        if k < 0:
            raise InvalidArgumentError(f"n must be >= 0, got {k}")
        limits.check_samples(k, f"random({k})")
        size = (k,)
    gen = np.random.default_rng(rng)
    g = gen.standard_normal(size + (4,))
    out = np.empty_like(g)
    kernels(F64).unary("normalize", out, g)
    return out[0] if n is None else out


@overload
def magnitude(q: Array32) -> Scalar32: ...
@overload
def magnitude(q: ArrayLike) -> Scalar64: ...
def magnitude(q: ArrayLike) -> Any:
    """The rotation angle of unit quaternions, in [0, π] (scipy's ``Rotation.magnitude``);
    the same for ``q`` and ``-q``.

    Computed as :func:`slerp.angle_between` from the identity,
    ``4·atan2(min(‖q−1‖, ‖q+1‖), max(‖q−1‖, ‖q+1‖))``: accurate near 0 and near π.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (...) (a numpy scalar for one quaternion)

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 1, 0], np.radians([30, 180, 270]))
    >>> np.degrees(slerp.magnitude(q)).round(9)
    array([ 30., 180.,  90.])
    """
    try:
        r = _small.quat1(3, q, False)
    except SlerpError as e:
        shape = tuple(np.shape(q))[:-1]
        raise relocate(e, shape, {"q": shape}) from None
    if r is not None:
        return r
    if (xp := _xp.other(q)) is not None:
        return _xpv.magnitude(xp, q)
    a = as_real_array(q, "q")
    check_core(a, "q", (4,), _Q)
    dt = result_dtype(q)
    b = Batch(dt, {"q": (a, (4,))})
    out = b.empty(())
    b.call(kernels(dt).angle_between, out, _IDENTITY.astype(dt), b["q"])
    return b.shaped(out, ())
