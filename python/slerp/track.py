"""Keyframe tracks: the lecture's "series of interpolations" (section 5), and glTF's cubic
spline.

A :class:`Track` holds key times and key rotations, validated and (except for glTF's cubic
spline) made sign-continuous once at construction, with the control points of its method built
once; sampling runs in the Rust core in one call per array of query times (sorted times cost
O(K + M) thanks to a cursor).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from slerp import _core, _xp, limits
from slerp._array import as_real_array, check_choice, core_call, quat_keys, result_dtype
from slerp._xp import track as _xpt
from slerp._xp._base import Args as _XArgs
from slerp.errors import InvalidArgumentError, TimesError
from slerp.options import (
    EXTRAPOLATE,
    METHODS,
    PLACEMENTS,
    SAMPLE_BY,
    TRACK_FRAMES,
    AxesSeq,
    EulerSeq,
    Extrapolate,
    Method,
    Placement,
    SampleBy,
    TrackFrame,
)

__all__ = ["METHODS", "Track"]


def _times(times: Any) -> np.ndarray:
    """A private float64 copy of the key times (the caller's array is never kept or changed)."""
    a = as_real_array(times, "times")
    if a.ndim != 1:
        raise InvalidArgumentError(f"times must be 1-D (one time per key), got shape {a.shape}")
    return np.array(a, dtype=np.float64, order="C", copy=True)


_TCB = ("tension", "continuity", "bias")


def _tcb(method: str, k: int, given: tuple[Any, Any, Any]) -> list[np.ndarray | None]:
    """The Kochanek–Bartels parameters as float64 arrays of shape (1,) (a scalar) or (K,), or
    None where not given; refused (never ignored) for methods other than squad and bezier."""
    out: list[np.ndarray | None] = []
    for name, v in zip(_TCB, given):
        if v is None:
            out.append(None)
            continue
        if method not in ("squad", "bezier"):
            raise InvalidArgumentError(
                f"{name} (Kochanek-Bartels) is only used by methods 'squad' and 'bezier', "
                f"not {method!r}"
            )
        a = as_real_array(v, name)
        if a.shape not in ((), (k,)):
            raise InvalidArgumentError(
                f"{name} must be a number or have shape ({k},) (one value per key), got shape "
                f"{a.shape}"
            )
        out.append(np.array(a, dtype=np.float64, order="C", copy=True))
    return out


#: query types that stay on the numpy path (exact types: a cheap test before the array-API hook)
_NUMPY_T = frozenset({np.ndarray, float, int, list, tuple, np.float64, np.float32})


def _xp_options(method: str, placement: Any, seq: Any, tcb: tuple[Any, Any, Any]) -> dict[str, Any]:
    """The numpy track's other options for an array-API track's twin (its checks)."""
    if any(x is not None for x in tcb):
        raise NotImplementedError(
            "Kochanek-Bartels parameters with non-numpy arrays: numpy only for now"
        )
    return {"placement": placement, "seq": seq}


class Track:
    """A keyframe track: rotations at key times, interpolated by one method.

    Parameters
    ----------
    times : array_like, shape (K,)
        Key times, finite and strictly increasing (non-uniform spacing is fine), K ≥ 2. The
        track keeps its own copy.
    rotations : array_like, shape (K, 4)
        Unit quaternions (x, y, z, w). Their signs do not matter (except for
        ``"cubicspline"``, see below): the first key takes the canonical sign (w ≥ 0) and every
        next key the sign nearer to its predecessor, once, here; the same rotations with other
        signs give exactly the same track.
    method : str
        ``"step"`` (hold each key), ``"nlerp"``, ``"slerp"`` (piecewise, C0: the angular
        velocity jumps at keys), ``"squad"`` (Shoemake 1987, C1), ``"bezier"`` (the lecture's
        spherical Bézier by De Casteljau, C1), ``"lin_euler"`` (needs ``seq``),
        ``"lin_mat"`` (piecewise, for comparison), ``"cubicspline"`` (glTF's
        ``CUBICSPLINE``; needs ``in_tangents`` and ``out_tangents``) or ``"rotation_spline"``
        (scipy's ``RotationSpline`` solved to convergence, C2). The names are
        :data:`slerp.options.METHODS`.
    extrapolate : {"error", "clamp", "extend", "cycle"}
        Outside ``[times[0], times[-1]]``: raise (naming the range), hold the end keys (glTF's
        rule), continue the first / last segment's curve, or loop with period
        ``times[-1] - times[0]`` (the last key must then be the first key's rotation; the
        controls use the wrap-around neighbours so the loop is C1 at the seam).
    placement : {"third", "literal"}, optional
        Only for ``"bezier"`` (default ``"third"``): where the control points sit along the
        tangent, see :func:`slerp.bezier_controls`.
    seq : str, optional
        Only for ``"lin_euler"``: the Euler sequence to interpolate in. The keys' angles are
        those of :func:`slerp.as_euler`, unwrapped so that no angle jumps by more than π.
    in_tangents, out_tangents : array_like, shape (K, 4), optional
        Only for ``"cubicspline"``, and then both needed: glTF's in-tangent ``a_k`` and
        out-tangent ``b_k`` of every key, finite 4-vectors per time unit, as a glTF sampler
        stores them. Any other method refuses them.
    tension, continuity, bias : float or array_like, shape (K,), optional
        Only for ``"squad"`` and ``"bezier"`` (any other method refuses them): Kochanek–Bartels
        parameters, one number for every key or one per key, finite; default 0. See *Notes*.
        With ``extrapolate="cycle"`` the last key is the first, so per-key values must agree
        at indices 0 and K−1.

    Notes
    -----
    *At a key time* every method returns that key exactly (the key of :attr:`rotations`).
    *Squad* uses inner points ``s_i = q_i exp(X_i/2)``,
    ``X_i = −(h_i L⁻ + h_{i−1} L⁺)/(h_{i−1} + h_i)`` with ``L± = log(q_i⁻¹ q_{i±1})`` and time
    steps ``h``: Shoemake's points for uniform times, corrected so that the curve is C1 in time
    for non-uniform ones; ``s_0 = q_0`` and ``s_{K−1} = q_{K−1}``. *Bézier* uses the controls
    of :func:`slerp.bezier_controls`; segment i is the cubic ``q_i, a_i, b_{i+1}, q_{i+1}``
    evaluated by De Casteljau with slerp. Both are C1 in time at interior keys (and at a
    cyclic seam), and for keys evenly spaced on one great circle both reduce to slerp at
    constant angular speed.

    *Kochanek–Bartels keys* (``tension`` t, ``continuity`` c, ``bias`` b; Kochanek & Bartels
    1984, as in 3ds Max's TCB controller) shape each key's two tangents — the outgoing one
    (used by the segment that starts at the key) and the incoming one — on the quaternion
    logarithms ``L± = log(q_i⁻¹ q_{i±1})``. With the weights::

        α⁺ = (1−t)(1+b)(1+c)   β⁺ = (1−t)(1−b)(1−c)     (outgoing, KB's "source" tangent)
        α⁻ = (1−t)(1+b)(1−c)   β⁻ = (1−t)(1−b)(1+c)     (incoming, "destination" tangent)

    the log-space velocities leaving and reaching key i (per time unit; the angular velocity
    is ``2V`` in the key's frame, ``q_i (2V) q_i*`` in the world) are, with each method's own
    non-uniform time weighting (the one its controls use at (0, 0, 0))::

        squad:   V± = (α±·(−L⁻) + β±·L⁺) / (h_{i−1} + h_i)          (KB's adjustment)
        bezier:  V± = (α±·(−L⁻)/h_{i−1} + β±·L⁺/h_i) / 2             (mean chord velocity)

    The controls follow (:func:`slerp.squad_controls`, :func:`slerp.bezier_controls`). (0, 0, 0)
    gives the curves above exactly, bit for bit. ``t = 1``: zero tangents, the curve stops at
    the key (zero angular velocity there); ``t < 0`` rounder. ``b = +1``: both tangents follow
    the incoming chord ``−L⁻`` only (follow-through), ``b = −1`` the outgoing chord ``L⁺`` only
    (for Bézier exactly the one-sided velocities ``−L⁻/h_{i−1}``, ``L⁺/h_i`` when c = t = 0;
    for squad those chords over ``(h_{i−1} + h_i)/2``). ``c ≠ 0`` breaks C1: the angular
    velocity jumps at the key by ``2(V⁺ − V⁻)`` (body frame), where
    ``V⁺ − V⁻ = c(1−t)((1+b)(−L⁻)w⁻ − (1−b)L⁺w⁺)``, ``w⁻ = w⁺ = 2/(h_{i−1} + h_i)`` for squad
    and ``w⁻ = 1/h_{i−1}``, ``w⁺ = 1/h_i`` for Bézier; ``c = −1`` makes each side follow its
    own chord (a corner, "box"), ``c = +1`` the other side's. At an open end the missing
    neighbour is the mirror image of the other, so ``V⁺_0 = (1−t)(1+bc)·Δ`` and
    ``V⁻_{K−1} = (1−t)(1−bc)·Δ`` with ``Δ`` the end chord's velocity. Keys stay exact at key
    times; near Ω = 0 and up to Ω = π the logarithms are those of the controls above. A
    setting that would put a control (or inner point) a half turn or more from its key —
    large ``c``/``b`` on long steps, above all with ``placement="literal"`` — has no rotation
    that holds its tangent and raises :class:`~slerp.errors.DegenerateError` naming the key.

    *Cubic spline* (glTF 2.0, Appendix C): for ``t`` in ``[t_k, t_{k+1}]``,
    ``t_d = t_{k+1} − t_k`` and ``u = (t − t_k)/t_d``::

        p(u) = (2u³ − 3u² + 1) v_k + t_d (u³ − 2u² + u) b_k + (−2u³ + 3u²) v_{k+1}
               + t_d (u³ − u²) a_{k+1},        q = p / ‖p‖

    with ``v`` the keys, ``b_k`` the out-tangent of key k and ``a_{k+1}`` the in-tangent of
    key k+1: Hermite on the four components, then normalised. It passes through every key
    (exactly, at key times) and is C1 where ``a_k = b_k``. The signs rule above does **not**
    apply: the tangents belong to the keys' stored signs, so neither keys nor tangents are
    sign-aligned and :attr:`rotations` returns the keys as given (``q`` and ``-q`` keys give
    different curves). Its angular velocity and acceleration are the exact derivatives of
    ``p/‖p‖``. With ``extrapolate="extend"`` the end segments' cubics continue (their
    direction is finite at every finite ``t``); a curve that passes through ``p = 0`` has no
    rotation there, and a query there raises :class:`~slerp.errors.DegenerateError`. The
    formula does not involve the angle Ω between keys: near Ω = 0 it is smooth; when stored
    keys are near antipodal (Ω near π, e.g. ``v`` and ``-v``) with small tangents, ``p`` passes
    near zero and the rotation turns fast there.

    *Rotation spline* (C2; scipy's ``RotationSpline`` construction): in segment k, with
    ``h_k = t_{k+1} − t_k`` and ``u = (t − t_k)/h_k``::

        q(t) = q_k exp(θ_k(u)/2),
        θ_k(u) = (u³ − 2u² + u) h_k ω_k + (−2u³ + 3u²) v_k + (u³ − u²) h_k A(v_k) ω_{k+1}

    with ``v_k = log(q_k⁻¹ q_{k+1})`` the step's rotation vector (angle Ω_k ≤ π), ``ω_k`` the
    body-frame angular rate at key k and ``A(v)`` the matrix taking a body rate to the rotation
    vector's rate. The interior rates solve the C2 conditions (angular acceleration continuous
    at every key), by Newton's method in the core to a step below 1e-14 of the rates' scale
    (scipy stops after 10 fixed-point iterations at 1e-9, and does not converge for large
    steps); a system that does not converge raises :class:`~slerp.errors.DegenerateError`
    (no silent fallback). End conditions are scipy's: the rate at each end is the end step's
    rotation vector over its duration. With ``extrapolate="cycle"`` the rates solve the
    periodic system instead, so the angular acceleration is also continuous at the seam.
    Near Ω = 0 the exponential and logarithm use their series (smooth, exact); steps up to
    Ω = π are fine (``A`` stays bounded below 2π) and the curve stays C2; at exactly Ω = π the
    step's axis is the one the key quaternions' logarithm gives.

    *Far extrapolation*: with ``"extend"`` every query gives a unit quaternion or a typed
    error (:class:`~slerp.errors.TimesError` where the curve's angle overflows, e.g. Squad
    beyond ``|u| ≈ 1e154``), never NaN.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> keys = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 180]))
    >>> tr = slerp.Track([0.0, 1.0, 3.0], keys, method="squad")
    >>> tr(1.0).round(6)
    array([0.      , 0.      , 0.707107, 0.707107])
    >>> tr.angular_velocity([0.5, 2.0]).shape
    (2, 3)
    """

    #: the array-API evaluation (slerp._xp.track) of a track built from non-numpy arrays
    _x: _xpt.XTrack | None = None

    def __init__(
        self,
        times: Any,
        rotations: Any,
        method: Method = "slerp",
        *,
        extrapolate: Extrapolate = "error",
        placement: Placement | None = None,
        seq: EulerSeq | None = None,
        in_tangents: Any = None,
        out_tangents: Any = None,
        tension: Any = None,
        continuity: Any = None,
        bias: Any = None,
    ) -> None:
        if (xp := _xp.other(times, rotations, in_tangents, out_tangents)) is not None:
            self._x = _xpt.XTrack.of_arrays(
                xp, times, rotations, method, extrapolate, in_tangents, out_tangents,
                _xp_options(method, placement, seq, (tension, continuity, bias)),
            )  # fmt: skip
            self._method: str = method
            self._extrapolate: str = extrapolate
            return
        self._init(
            times,
            rotations,
            method,
            extrapolate,
            placement,
            seq,
            None,
            in_tangents,
            out_tangents,
            (tension, continuity, bias),
        )

    def _init(
        self,
        times: Any,
        rotations: Any,
        method: str,
        extrapolate: str,
        placement: str | None,
        seq: str | None,
        angles: np.ndarray | None,
        in_tangents: Any = None,
        out_tangents: Any = None,
        tcb: tuple[Any, Any, Any] = (None, None, None),
    ) -> None:
        """The constructor's body; ``angles`` (K, 3), radians: the key angles of a
        ``"lin_euler"`` track as given (:meth:`from_euler`), not derived from the keys."""
        t = _times(times)
        k = quat_keys(rotations, "rotations", t.shape[0])
        check_choice("method", method, METHODS)
        kb = _tcb(method, t.shape[0], tcb)
        check_choice("extrapolate", extrapolate, EXTRAPOLATE)
        if placement is not None:
            check_choice("placement", placement, PLACEMENTS)
        if seq is not None and not isinstance(seq, str):
            raise TypeError(f"seq must be a string such as 'XYZ', got {seq!r}")
        pairs = (("in_tangents", in_tangents), ("out_tangents", out_tangents))
        given = [n for n, v in pairs if v is not None]
        if method != "cubicspline" and given:
            raise InvalidArgumentError(
                f"{given[0]} is only used by method 'cubicspline', not {method!r}"
            )
        if method == "cubicspline" and len(given) < 2:
            raise InvalidArgumentError(
                "method 'cubicspline' needs in_tangents and out_tangents (glTF's in-tangent "
                "and out-tangent of every key, each (K, 4))"
            )
        tangents: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        arrays = [rotations]
        if method == "cubicspline":
            tangents = (
                quat_keys(in_tangents, "in_tangents", t.shape[0]),
                quat_keys(out_tangents, "out_tangents", t.shape[0]),
            )
            arrays += [in_tangents, out_tangents]
        self._dtype = result_dtype(*arrays)
        own = {n: t.shape for n in ("times", "rotations", "angles", "in_tangents", "out_tangents")}
        own.update({n: a.shape[:1] if a.ndim else () for n, a in zip(_TCB, kb) if a is not None})
        self._core = core_call(
            _core.Track,
            t,
            k,
            method,
            extrapolate,
            placement,
            seq,
            angles,
            *tangents,
            *(None if a is None else a.reshape(-1) for a in kb),  # () → (1,): one for all
            own=own,
        )
        self._times = t
        self._times.flags.writeable = False
        #: the Kochanek–Bartels parameters as given (None, one for all, or one per key)
        self._kb = dict(zip(_TCB, kb))
        self._method = method
        self._extrapolate = extrapolate
        self._placement = (
            ("third" if placement is None else placement) if method == "bezier" else None
        )
        self._seq = seq
        keys = np.asarray(self._core.keys, dtype=self._dtype)
        keys.flags.writeable = False
        self._keys = keys
        self._tangents: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        if method == "cubicspline":
            ta, tb = (np.array(x, dtype=self._dtype) for x in tangents)
            ta.flags.writeable = tb.flags.writeable = False
            self._tangents = (ta, tb)

    @classmethod
    def from_euler(
        cls,
        times: Any,
        seq: AxesSeq,
        angles: Any,
        degrees: bool = False,
        method: Method = "slerp",
        *,
        extrapolate: Extrapolate = "error",
        placement: Placement | None = None,
    ) -> Track:
        """A track from Euler angles ``(K, 3)`` in sequence ``seq`` (see
        :func:`slerp.from_euler`). With ``method="lin_euler"`` the given angles themselves are
        interpolated (as given: unwrap them yourself if they jump), in ``seq``.

        Examples
        --------
        >>> import slerp
        >>> tr = slerp.Track.from_euler([0, 1], "ZYX", [[0, 0, 0], [90, 0, 0]], degrees=True)
        >>> slerp.as_euler(tr(0.5), "ZYX", degrees=True).round(9) + 0.0
        array([45.,  0.,  0.])
        """
        from slerp.convert import from_euler

        q = from_euler(seq, angles, degrees=degrees)
        a = np.asarray(angles, dtype=np.float64)
        ang = np.ascontiguousarray(np.radians(a) if degrees else a).reshape(-1, 3)
        if method == "lin_euler":
            tr = cls.__new__(cls)
            tr._init(times, q, method, extrapolate, placement, seq, ang)
            return tr
        return cls(times, q, method, extrapolate=extrapolate, placement=placement)

    @classmethod
    def from_matrix(
        cls,
        times: Any,
        m: Any,
        method: Method = "slerp",
        *,
        extrapolate: Extrapolate = "error",
        placement: Placement | None = None,
        seq: EulerSeq | None = None,
    ) -> Track:
        """A track from rotation matrices ``(K, 3, 3)`` or ``(K, 4, 4)`` (nearest rotations,
        see :func:`slerp.from_matrix`).

        Examples
        --------
        >>> import numpy as np, slerp
        >>> tr = slerp.Track.from_matrix([0, 1], np.stack([np.eye(3), np.diag([1.0, -1, -1])]))
        >>> np.degrees(slerp.as_rotvec(tr(0.5))).round(9) + 0.0
        array([90.,  0.,  0.])
        """
        from slerp.convert import from_matrix

        return cls(
            times, from_matrix(m), method, extrapolate=extrapolate, placement=placement, seq=seq
        )

    # --- read-only views -----------------------------------------------------------------

    @property
    def times(self) -> np.ndarray:
        """Key times (read-only; a non-numpy track's own array)."""
        return self._times if self._x is None else self._x.times

    @property
    def rotations(self) -> np.ndarray:
        """The keys the track interpolates (read-only): sign-aligned, except for
        ``"cubicspline"`` (as given)."""
        return self._keys if self._x is None else self._x.keys

    @property
    def in_tangents(self) -> np.ndarray | None:
        """``"cubicspline"``: the in-tangents as given (read-only); None for other methods."""
        return self._tangents[0]

    @property
    def out_tangents(self) -> np.ndarray | None:
        """``"cubicspline"``: the out-tangents as given (read-only); None for other methods."""
        return self._tangents[1]

    @property
    def method(self) -> str:
        """The interpolation method."""
        return self._method

    @property
    def extrapolate(self) -> str:
        """The extrapolation rule."""
        return self._extrapolate

    @property
    def placement(self) -> str | None:
        """Bézier control placement (None for other methods)."""
        return self._placement

    def __repr__(self) -> str:
        extra = f", placement={self._placement!r}" if self._placement else ""
        extra += f", seq={self._seq!r}" if self._seq else ""
        return (
            f"Track({len(self._times)} keys, t in [{self._times[0]:g}, {self._times[-1]:g}], "
            f"method={self._method!r}, extrapolate={self._extrapolate!r}{extra})"
        )

    # --- sampling -------------------------------------------------------------------------

    def _query(self, t: Any) -> tuple[np.ndarray, tuple[int, ...]]:
        a = as_real_array(t, "t")
        return np.ascontiguousarray(a, dtype=np.float64).reshape(-1), a.shape

    def __call__(self, t: Any) -> np.ndarray:
        """Rotations at times ``t`` (any shape), shape ``t.shape + (4,)``; in ``t``'s array
        namespace (JAX, PyTorch, ...) when it is not numpy, or the track's (see
        :mod:`slerp._xp.track`)."""
        if (self._x is not None or type(t) not in _NUMPY_T) and (x := self._xp_track(t)):
            return x(t)  # type: ignore[no-any-return]
        flat, shape = self._query(t)
        out = np.empty((flat.shape[0], 4))
        core_call(self._core.eval, out, flat, own={"t": shape})
        return out.reshape(shape + (4,)).astype(self._dtype, copy=False)

    def _xp_track(self, t: Any) -> _xpt.XTrack | None:
        if self._x is not None:
            _xp.other(t, self._x.times)  # two namespaces: the error naming both
            return self._x
        if type(t) is np.ndarray or (xp := _xp.other(t)) is None:
            return None
        return _xpt.XTrack.of_numpy(xp, self, _XArgs(xp, t).values[0])

    def _angular(self, t: Any, accel: bool) -> tuple[np.ndarray, np.ndarray | None]:
        flat, shape = self._query(t)
        w = np.empty((flat.shape[0], 3))
        a = np.empty((flat.shape[0], 3)) if accel else None
        core_call(self._core.angular, w, a, flat, own={"t": shape})
        r = (
            w.reshape(shape + (3,)).astype(self._dtype, copy=False),
            None if a is None else a.reshape(shape + (3,)).astype(self._dtype, copy=False),
        )
        return r

    def _in_frame(self, x: np.ndarray, t: Any, frame: TrackFrame) -> np.ndarray:
        if check_choice("frame", frame, TRACK_FRAMES) == "space":
            return x
        from slerp.vectors import rotate

        q = self(t).astype(np.float64)
        return rotate(q, x.astype(np.float64), inverse=True).astype(self._dtype, copy=False)

    def angular_velocity(self, t: Any, frame: TrackFrame = "space") -> np.ndarray:
        """Angular velocity (rad per time unit) at times ``t``: ``(..., 3)``.

        ``frame="space"`` (the default): the space-frame (fixed, world) rate ``ω = 2 q̇ q*``;
        ``"body"``: the body-frame rate ``R(q)ᵀ ω = 2 q* q̇``, scipy's convention
        (``RotationSpline(t, 1)``, ``Rotation`` derivatives). The two differ by the rotation
        ``q(t)`` itself, so they have the same length. The exact derivative of the curve
        (computed by forward-mode differentiation of the same formulas that :meth:`__call__`
        evaluates), not a finite difference. At an interior key time it is the derivative of
        the segment that starts there; at the last key, of the segment that ends there. Zero
        for ``"step"`` and in clamped regions.

        Examples
        --------
        >>> import numpy as np, slerp
        >>> keys = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0])
        >>> slerp.Track([0.0, 2.0], keys).angular_velocity(1.0).round(12) + 0.0
        array([0. , 0. , 0.5])
        """
        if (x := self._xp_track(t)) is not None:
            body = check_choice("frame", frame, TRACK_FRAMES) == "body"
            return x.angular(t, False, body)  # type: ignore[no-any-return]
        return self._in_frame(self._angular(t, False)[0], t, frame)

    def angular_acceleration(self, t: Any, frame: TrackFrame = "space") -> np.ndarray:
        """Angular acceleration (rad per time unit²) at times ``t``: ``(..., 3)``, exact like
        :meth:`angular_velocity`: ``dω/dt`` (``frame="space"``), or the derivative of the
        body rate, ``d(Rᵀω)/dt = Rᵀ dω/dt`` (``"body"``, scipy's ``RotationSpline(t, 2)``)."""
        if (x := self._xp_track(t)) is not None:
            body = check_choice("frame", frame, TRACK_FRAMES) == "body"
            return x.angular(t, True, body)  # type: ignore[no-any-return]
        a = self._angular(t, True)[1]
        assert a is not None
        return self._in_frame(a, t, frame)

    def sample(self, n: int, by: SampleBy = "time") -> tuple[np.ndarray, np.ndarray]:
        """``n`` frames from the first key time to the last: ``(times, rotations)``.

        ``by="time"``: uniform in time. ``by="angle"``: the lecture's reparametrization —
        frames spread uniformly in the angle swept between keys, i.e. each key interval gets a
        share of the frames proportional to the angle between its two keys (see
        :func:`slerp.allocate_frames` for the integer version), spread uniformly in time inside
        the interval. Intervals of zero angle get no frames; if all have zero angle, frames are
        uniform in time.

        Examples
        --------
        >>> import numpy as np, slerp
        >>> keys = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 120]))
        >>> t, q = slerp.Track([0.0, 1.0, 2.0], keys).sample(5, by="angle")
        >>> t.round(6)
        array([0.      , 0.333333, 0.666667, 1.      , 2.      ])
        """
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 2:
            raise InvalidArgumentError(
                f"n must be an integer >= 2 (frames, both ends included), got {n!r}"
            )
        check_choice("by", by, SAMPLE_BY)
        limits.check_samples(n, f"Track.sample({n})")
        t0, t1 = self._times[0], self._times[-1]
        if not math.isfinite(float(t1) - float(t0)):
            raise TimesError(f"the key times span {t0:g} .. {t1:g} s, more than float64 holds")
        if by == "time":
            ts = np.linspace(t0, t1, int(n))
        else:
            from slerp.algebra import angle_between

            ang = angle_between(
                self._keys[:-1].astype(np.float64), self._keys[1:].astype(np.float64)
            )
            cum = np.concatenate([[0.0], np.cumsum(ang)])
            if cum[-1] == 0:
                ts = np.linspace(t0, t1, int(n))
            else:
                ts = np.interp(np.linspace(0.0, cum[-1], int(n)), cum, self._times)
                ts[-1] = t1
        return ts.astype(np.float64), self(ts)
