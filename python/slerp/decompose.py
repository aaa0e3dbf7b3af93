"""Rotations taken apart about an axis: swing–twist, heading and heading removal.

=================================== ====================================================
:func:`swing_twist`                 ``q = swing ⊗ twist`` with the twist about an axis
:func:`heading`                     the angle about up that a body's forward shows
:func:`remove_heading`              ``h⁻¹ ⊗ q``: the rotation facing the reference forward
=================================== ====================================================

Same conventions as the rest of slerp: quaternions ``(..., 4)`` in (x, y, z, w) order,
Hamilton product, active rotations, numpy broadcasting, float32 kept as float32 (computed in
float64, rounded once). The maths is ``slerp_core::decompose``.
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np

from slerp._array import Batch, as_real_array, check_choice, check_core, kernels, result_dtype
from slerp._typing import Array32, Array64, ArrayLike
from slerp.options import TWIST_ORDERS, TwistOrder

__all__ = ["heading", "remove_heading", "swing_twist"]

#: glTF's up (+y) and a glTF model's forward (+z).
_UP = (0.0, 1.0, 0.0)
_FORWARD = (0.0, 0.0, 1.0)


def _arg(x: Any, name: str, k: int, what: str) -> np.ndarray:
    a = as_real_array(x, name)
    check_core(a, name, (k,), what)
    return a


@overload
def swing_twist(
    q: Array32, axis: Array32, order: TwistOrder = "swing_twist"
) -> tuple[Array32, Array32]: ...
@overload
def swing_twist(
    q: ArrayLike, axis: ArrayLike, order: TwistOrder = "swing_twist"
) -> tuple[Array64, Array64]: ...
def swing_twist(q: ArrayLike, axis: ArrayLike, order: TwistOrder = "swing_twist") -> Any:
    """Swing–twist decomposition: ``q = swing ⊗ twist`` (or ``twist ⊗ swing``), the twist a
    rotation about ``axis``, the swing a rotation about an axis perpendicular to it.

    With ``v`` the vector part of ``q``, ``â`` the unit axis and ``p = â·v``: the twist is
    ``(p â, w) / |(p, w)|``, with ``w ≥ 0`` (at ``w = 0``, ``p > 0``), the same for both
    orders; the swing is ``q ⊗ twist*`` (``"swing_twist"``) or ``twist* ⊗ q``
    (``"twist_swing"``), so the product gives ``q`` back, sign included. The twist of ``−q``
    is the twist of ``q``, its swing ``−swing``.

    Near the degenerate case the formula stays exact: where ``(p, w) = (0, 0)`` — ``q`` a half
    turn (Ω = π) about an axis perpendicular to ``axis``, a swing of 180° — every twist is as
    good as another and the twist is the identity (the swing is ``q``). The identity gives
    ``(identity, identity)``; a rotation about ``axis`` is all twist.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (x, y, z, w).
    axis : array_like, shape (..., 3)
        Twist axes (any non-zero length); broadcast against ``q``.
    order : {"swing_twist", "twist_swing"}
        ``q = swing ⊗ twist`` (the twist acts first, about the body's axis: a forearm's roll)
        or ``q = twist ⊗ swing`` (the twist about the fixed axis, after the swing).

    Returns
    -------
    swing, twist : ndarray, shape (broadcast batch shape) + (4,)

    Raises
    ------
    NotUnitError, NonFiniteError
        A bad quaternion, naming its index.
    DegenerateError
        A zero axis, naming its index.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.multiply(slerp.from_axis_angle([1, 0, 0], 0.5),
    ...                    slerp.from_axis_angle([0, 0, 1], 0.3))
    >>> swing, twist = slerp.swing_twist(q, [0, 0, 1])
    >>> slerp.as_axis_angle(twist)[1].round(12)   # the 0.3 rad about z
    np.float64(0.3)
    >>> slerp.as_axis_angle(swing)[0].round(12) + 0.0  # the swing about x
    array([1., 0., 0.])
    """
    o = check_choice("order", order, TWIST_ORDERS)
    qa = _arg(q, "q", 4, "quaternions in (x, y, z, w) order")
    xa = _arg(axis, "axis", 3, "3-vectors")
    dt = result_dtype(q, axis)
    b = Batch(dt, {"q": (qa, (4,)), "axis": (xa, (3,))})
    s, t = b.empty((4,)), b.empty((4,))
    b.call(kernels(dt).swing_twist, s, t, b["q"], b["axis"], o)
    return b.shaped(s, (4,)), b.shaped(t, (4,))


def _heading_batch(q: ArrayLike, up: ArrayLike, forward: ArrayLike) -> Batch:
    qa = _arg(q, "q", 4, "quaternions in (x, y, z, w) order")
    ua = _arg(up, "up", 3, "3-vectors")
    fa = _arg(forward, "forward", 3, "3-vectors")
    dt = result_dtype(q, *(x for x in (up, forward) if x is not _UP and x is not _FORWARD))
    return Batch(dt, {"q": (qa, (4,)), "up": (ua, (3,)), "forward": (fa, (3,))})


@overload
def heading(q: Array32, up: ArrayLike = _UP, forward: ArrayLike = _FORWARD) -> Array32: ...
@overload
def heading(q: ArrayLike, up: ArrayLike = _UP, forward: ArrayLike = _FORWARD) -> Array64: ...
def heading(q: ArrayLike, up: ArrayLike = _UP, forward: ArrayLike = _FORWARD) -> Any:
    """The heading of rotations: the angle about ``up`` from the reference forward to where
    ``q`` turns the body's forward, seen on the ground.

    With ``û`` the unit up, ``f̂`` the unit forward, the ground frame ``f₀ = (f̂ − (f̂·û)û) /
    |…|`` (heading 0) and ``l₀ = û × f₀`` (heading +90°), and ``g = R(q) f̂``:
    ``θ = atan2(g·l₀, g·f₀)`` in (−π, π] (a half turn about up is π). A tilt or roll that
    keeps the forward's ground direction leaves the heading unchanged; ``q`` and ``−q`` have
    the same heading.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (x, y, z, w).
    up : array_like, shape (..., 3)
        The up axis (any non-zero length), default +y (glTF).
    forward : array_like, shape (..., 3)
        The body's forward axis (any non-zero length, not parallel to up), default +z (a glTF
        model's front).

    Returns
    -------
    ndarray, shape (broadcast batch shape)
        Radians in (−π, π].

    Raises
    ------
    DegenerateError
        A zero ``up`` or ``forward``; ``forward`` parallel to ``up``; a rotation that turns
        forward parallel to up (looking straight up or down: no heading), naming its index.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.multiply(slerp.from_axis_angle([0, 1, 0], 0.4),
    ...                    slerp.from_axis_angle([1, 0, 0], 0.2))  # turn after a tilt
    >>> slerp.heading(q).round(12)
    np.float64(0.4)
    """
    b = _heading_batch(q, up, forward)
    out = b.empty(())
    b.call(kernels(b.dtype).heading, out, b["q"], b["up"], b["forward"])
    return b.shaped(out, ())


@overload
def remove_heading(q: Array32, up: ArrayLike = _UP, forward: ArrayLike = _FORWARD) -> Array32: ...
@overload
def remove_heading(q: ArrayLike, up: ArrayLike = _UP, forward: ArrayLike = _FORWARD) -> Array64: ...
def remove_heading(q: ArrayLike, up: ArrayLike = _UP, forward: ArrayLike = _FORWARD) -> Any:
    """The rotations with their heading removed: ``h⁻¹ ⊗ q``, ``h`` the rotation about ``up``
    by :func:`heading` ``(q, up, forward)``.

    The result turns the body's forward onto the ground direction of heading 0 and keeps
    ``q``'s tilt and roll; ``q = h ⊗ remove_heading(q)``. Arguments and errors as
    :func:`heading`.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.from_axis_angle([0, 1, 0], 2.0)
    >>> slerp.remove_heading(q).round(12) + 0.0
    array([0., 0., 0., 1.])
    """
    b = _heading_batch(q, up, forward)
    out = b.empty((4,))
    b.call(kernels(b.dtype).remove_heading, out, b["q"], b["up"], b["forward"])
    return b.shaped(out, (4,))
