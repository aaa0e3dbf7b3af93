"""Helpers of the lecture's section 5: frames allocated by angle, the local speed V(q_i), and
the control points of the smooth curves (``double``, ``bisect``, Squad and Bézier controls)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from slerp import _core
from slerp._array import (
    Batch,
    as_real_array,
    check_choice,
    check_core,
    core_call,
    kernels,
    quat_keys,
    relocate,
    result_dtype,
)
from slerp.errors import InvalidArgumentError, SlerpError
from slerp.options import PLACEMENTS, Method, Placement

if TYPE_CHECKING:
    from slerp.track import Track

__all__ = [
    "allocate_frames",
    "bezier_controls",
    "bisect",
    "double",
    "local_speed",
    "squad_controls",
]

_Q = "quaternions in (x, y, z, w) order"


def allocate_frames(rotations: Any, total_frames: int) -> np.ndarray:
    """Integer frame counts per key interval, proportional to the angle between consecutive
    keys (the lecture's reparametrization), summing exactly to ``total_frames``.

    The angle of interval i is the rotation angle between keys i and i+1 (from
    ``cos = |q_i·q_{i+1}|``, as in the lecture; the sign of a key does not matter). Rounding is
    by largest remainder: ``floor(total·θ_i/Σθ)`` each, then one more frame to each of the
    intervals with the largest fractional parts, ties (equal to 1e-9) to the earlier
    interval. An interval of zero angle gets 0 frames; when every interval has zero angle
    the frames are shared out evenly (earlier intervals first).

    Parameters
    ----------
    rotations : array_like, shape (K, 4)
        Unit quaternions, K ≥ 2.
    total_frames : int
        Frames to share out, ≥ 0.

    Returns
    -------
    ndarray of int64, shape (K - 1,)

    Examples
    --------
    >>> import numpy as np, slerp
    >>> keys = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 120, 180]))
    >>> slerp.allocate_frames(keys, 60)
    array([30, 10, 20])
    """
    if (
        not isinstance(total_frames, (int, np.integer))
        or isinstance(total_frames, bool)
        or not 0 <= total_frames < 2**63
    ):
        raise InvalidArgumentError(
            f"total_frames must be an integer in [0, 2**63), got {total_frames!r}"
        )
    k = quat_keys(rotations)
    n = (k.shape[0],)
    counts = core_call(_core.allocate_frames, k, int(total_frames), shape=n, own={"rotations": n})
    return np.asarray(counts, dtype=np.int64)


def local_speed(samples: Any, axis: int = 0) -> np.ndarray:
    """The lecture's local speed measure ``V(q_i) = ‖q_i − q_{i−1}‖/2 + ‖q_i − q_{i+1}‖/2``.

    Half the chord to each neighbour along ``axis``. Each neighbour is taken on ``q_i``'s
    hemisphere (``±q_{i±1}``, whichever is nearer), so the measure sees rotations and not the
    quaternions' signs. At the two ends the one existing neighbour counts twice
    (``V(q_0) = ‖q_0 − q_1‖``), so a series sampled at constant angular speed has the same V
    everywhere, ends included. For a small step of rotation angle θ, V ≈ θ/2.

    Parameters
    ----------
    samples : array_like, shape (..., 4)
        Unit quaternions; the series runs along ``axis`` (an axis of ``samples`` other than
        the last).

    Returns
    -------
    ndarray, shape ``samples.shape[:-1]``

    Examples
    --------
    >>> import numpy as np, slerp
    >>> q = slerp.slerp([0, 0, 0, 1.0], slerp.from_axis_angle([1, 0, 0], 1.0), np.linspace(0, 1, 5))
    >>> slerp.local_speed(q).round(6)  # constant: chord of a 0.25 rad rotation step
    array([0.124919, 0.124919, 0.124919, 0.124919, 0.124919])
    """
    a = as_real_array(samples, "samples")
    check_core(a, "samples", (4,), _Q)
    dt = result_dtype(samples)
    if not isinstance(axis, (int, np.integer)) or isinstance(axis, bool):
        raise TypeError(f"axis must be an integer, got {axis!r}")
    nd = a.ndim - 1
    ax = int(axis) + (a.ndim if axis < 0 else 0)
    if not 0 <= ax < nd:
        raise InvalidArgumentError(
            f"axis {axis} is out of range for samples of shape {a.shape} "
            "(an axis other than the last)"
        )
    moved = np.ascontiguousarray(np.moveaxis(a, ax, -2), dtype=np.float64)
    flat = moved.reshape(-1, 4)
    out = np.empty(flat.shape[0])
    if flat.shape[0]:
        try:
            _core.local_speed(out, flat, moved.shape[-2])
        except SlerpError as e:
            # the kernel ran over the moved axes: put the series axis back, then relocate
            idx = [int(i) for i in np.unravel_index(e.index, moved.shape[:-1])]  # type: ignore[attr-defined]
            idx.insert(ax, idx.pop(-1))
            raise relocate(e, a.shape[:-1], {"samples": a.shape[:-1]}, tuple(idx)) from None
    return np.moveaxis(out.reshape(moved.shape[:-1]), -1, ax).astype(dt, copy=False)


def _binary(op: str, p: Any, q: Any) -> np.ndarray:
    ap = as_real_array(p, "p")
    aq = as_real_array(q, "q")
    check_core(ap, "p", (4,), _Q)
    check_core(aq, "q", (4,), _Q)
    dt = result_dtype(p, q)
    b = Batch(dt, {"p": (ap, (4,)), "q": (aq, (4,))})
    out = b.empty((4,))
    b.call(getattr(kernels(dt), op), out, b["p"], b["q"])
    r: np.ndarray = b.shaped(out, (4,))
    return r


def double(p: Any, q: Any) -> np.ndarray:
    """The lecture's ``Double(p, q) = 2 (p·q) q − p``: ``p`` reflected through ``q``, the point
    as far beyond ``q`` on their great circle as ``p`` is before it (``slerp(p, q, 2)``).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> p, q = slerp.from_axis_angle([0, 0, 1], [0.0, 0.3])
    >>> np.allclose(slerp.double(p, q), slerp.from_axis_angle([0, 0, 1], 0.6))
    True
    """
    return _binary("double", p, q)


def bisect(p: Any, q: Any) -> np.ndarray:
    """The lecture's ``Bisect(p, q) = (p + q) / ‖p + q‖``: the midpoint of the arc from ``p``
    to ``q`` (``slerp(p, q, 1/2)`` on the oriented path). Antipodal inputs raise
    DegenerateError.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> p, q = slerp.from_axis_angle([0, 0, 1], [0.0, 0.6])
    >>> np.allclose(slerp.bisect(p, q), slerp.from_axis_angle([0, 0, 1], 0.3))
    True
    """
    return _binary("bisect", p, q)


def _control_track(
    rotations: Any,
    times: Any,
    method: Method,
    placement: Placement | None,
    cyclic: bool,
    tcb: tuple[Any, Any, Any],
) -> Track:
    from slerp.track import Track

    k = quat_keys(rotations)
    t = np.arange(k.shape[0], dtype=np.float64) if times is None else times
    tension, continuity, bias = tcb
    return Track(
        t,
        k,
        method,
        extrapolate="cycle" if cyclic else "error",
        placement=placement,
        tension=tension,
        continuity=continuity,
        bias=bias,
    )


def squad_controls(
    rotations: Any,
    times: Any = None,
    *,
    cyclic: bool = False,
    tension: Any = None,
    continuity: Any = None,
    bias: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Squad inner points ``(s_out, s_in)`` of keys, each ``(K, 4)`` (see
    :class:`slerp.Track`, method ``"squad"``): segment i is
    ``slerp(slerp(q_i, q_{i+1}; u), slerp(s_out[i], s_in[i+1]; u); 2u(1−u))``.

    ``s±_i = q_i exp(X±_i/2)`` with ``L± = log(q_i⁻¹ q_{i±1})``, time steps ``h`` and the
    Kochanek–Bartels weights ``α⁺ = (1−t)(1+b)(1+c)``, ``β⁺ = (1−t)(1−b)(1−c)``,
    ``α⁻ = (1−t)(1+b)(1−c)``, ``β⁻ = (1−t)(1−b)(1+c)`` of key i::

        X⁺ = −(h_i α⁺ L⁻ + (h_{i−1} − h_i (β⁺ − 1)) L⁺) / (h_{i−1} + h_i)
        X⁻ = −((h_i − h_{i−1} (α⁻ − 1)) L⁻ + h_{i−1} β⁻ L⁺) / (h_{i−1} + h_i)

    so that the curve leaves ``q_i`` with log-space velocity
    ``V⁺ = (α⁺(−L⁻) + β⁺ L⁺)/(h_{i−1} + h_i)`` and reaches it with
    ``V⁻ = (α⁻(−L⁻) + β⁻ L⁺)/(h_{i−1} + h_i)`` (body-frame angular velocity ``2V``). At the
    default (0, 0, 0) ``s_out == s_in``, ``X = −(h_i L⁻ + h_{i−1} L⁺)/(h_{i−1} + h_i)``: for
    uniform times (``times=None``) Shoemake's ``q_i exp(−(L⁺ + L⁻)/4)``. Open ends
    ``s_0 = q_0``, ``s_{K−1} = q_{K−1}`` at (0, 0, 0); otherwise the missing neighbour is the
    mirror image of the other. ``cyclic=True`` uses wrap-around neighbours (the last key must
    be the first key's rotation). Computed for the sign-aligned keys
    (:attr:`slerp.Track.rotations`). ``tension``, ``continuity``, ``bias``: numbers or
    ``(K,)`` arrays, as for :class:`slerp.Track`.

    Returns
    -------
    s_out, s_in : ndarray, shape (K, 4)
        The outgoing inner point of every key (used by the segment starting there) and the
        incoming one (used by the segment ending there) — the order of
        :func:`bezier_controls`' ``(a, b)``.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> keys = slerp.from_axis_angle([0, 0, 1], np.radians([0, 30, 60, 90]))
    >>> s_out, s_in = slerp.squad_controls(keys)
    >>> np.allclose(s_out, keys), np.array_equal(s_out, s_in)  # coaxial, evenly spaced
    (True, True)
    >>> s_out, s_in = slerp.squad_controls(keys, tension=1.0)  # the curve stops at the keys
    >>> np.degrees(slerp.angle_between(keys[1:3], s_out[1:3])).round(9)  # X⁺ = −L⁺
    array([15., 15.])
    """
    tr = _control_track(rotations, times, "squad", None, cyclic, (tension, continuity, bias))
    return tr._core.controls_a, tr._core.controls_b


def bezier_controls(
    rotations: Any,
    times: Any = None,
    placement: Placement = "third",
    *,
    cyclic: bool = False,
    tension: Any = None,
    continuity: Any = None,
    bias: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The lecture's spherical Bézier controls ``(a, b)``, each ``(K, 4)``: segment i is the
    cubic ``q_i, a_i, b_{i+1}, q_{i+1}`` evaluated by De Casteljau with slerp.

    * ``â_n = Bisect(Double(q_{n−1}, q_n), q_{n+1})`` (the lecture's ``a_n``); for non-uniform
      times ``Double`` becomes ``slerp(q_{n−1}, q_n; 1 + h_n/h_{n−1})``, the point the incoming
      motion would reach after the outgoing interval.
    * ``placement="third"`` (default): ``a_n = slerp(q_n, â_n; 1/3)``; ``"literal"``:
      ``a_n = â_n``. Taken literally, for keys evenly spaced on one great circle ``â_n`` lands
      on ``q_{n+1}`` and ``b_{n+1}`` on ``q_n``: the speed in a segment is ``3(1 − 2u)²``
      times its mean (three times the mean at the keys, zero half-way). A third of the way
      (the Catmull–Rom analogue) gives constant speed there, hence the default.
    * ``b_n = slerp(q_n, â_n; −f·h_{n−1}/h_n)`` with f = 1/3 or 1 — for uniform times the
      lecture's ``b_n = Double(a_n, q_n)`` — so the curve is C1 *in time*.
    * Open ends: the missing neighbour is mirrored, ``â_0 = q_1``, ``b̂_{K−1} = q_{K−2}``.
    * Neighbours are brought to the same hemisphere before any control is built; the arcs
      between controls are never flipped.
    * Kochanek–Bartels keys (``tension``, ``continuity``, ``bias`` not all 0 at key n): the
      tangents are built in log space instead, ``a_n = q_n exp(f h_n V⁺)`` and
      ``b_n = q_n exp(−f h_{n−1} V⁻)`` with ``V± = (α±(−L⁻)/h_{n−1} + β± L⁺/h_n)/2``
      (``L±``, ``α±``, ``β±`` as in :func:`squad_controls`; a missing neighbour mirrored). At
      (0, 0, 0) that ``V`` is the mean of the two chord velocities, which the lecture's
      ``â_n`` gives to third order in the step angles (exactly for keys about one axis).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> keys = slerp.from_axis_angle([0, 0, 1], np.radians([0, 30, 60]))
    >>> a, b = slerp.bezier_controls(keys)
    >>> np.degrees(slerp.angle_between(keys, a)).round(9)  # a third of each 30° step
    array([10., 10., 10.])
    >>> a, b = slerp.bezier_controls(keys, placement="literal")
    >>> np.degrees(slerp.angle_between(keys[:2], a[:2])).round(9)  # a_n lands on q_{n+1}
    array([30., 30.])
    >>> a, b = slerp.bezier_controls(keys, tension=1.0)  # zero tangents: a_n = b_n = q_n
    >>> bool(np.allclose(slerp.angle_between(keys, a), 0))
    True
    >>> bool(np.allclose(slerp.angle_between(keys, b), 0))
    True
    """
    check_choice("placement", placement, PLACEMENTS)
    tr = _control_track(rotations, times, "bezier", placement, cyclic, (tension, continuity, bias))
    return tr._core.controls_a, tr._core.controls_b
