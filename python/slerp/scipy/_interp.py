"""``Slerp`` and ``RotationSpline``: scipy's interpolators on :class:`slerp.Track`.

``Slerp`` is a ``"slerp"`` track (piecewise, shortest arc: scipy's
``r_i * from_rotvec(u * rotvec_i)``), ``RotationSpline`` a ``"rotation_spline"`` track
(scipy's C2 construction, solved to convergence by Newton in the core) extended beyond the
ends as scipy's polynomials are; its angular rates and accelerations are the track's exact
derivatives, expressed in the body frame as scipy's are.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp.errors import InvalidArgumentError, TimesError
from slerp.scipy._base import _asfloat
from slerp.scipy._rotation import Rotation, _new
from slerp.track import Track
from slerp.vectors import rotate

__all__ = ["RotationSpline", "Slerp"]


class Slerp:
    """Spherical linear interpolation of rotations (scipy's ``Slerp``).

    Parameters
    ----------
    times : array_like, shape (N,)
        Times of the key rotations, strictly increasing.
    rotations : Rotation
        N ≥ 2 key rotations (one batch axis).

    Attributes
    ----------
    times, timedelta : ndarray
        The key times and their differences.
    rotations : Rotation
        The first N − 1 keys (each segment's start, as scipy's attribute).
    rotvecs : ndarray, shape (N − 1, 3)
        Each segment's rotation vector ``(r_i⁻¹ r_{i+1}).as_rotvec()``.

    Examples
    --------
    >>> from slerp.scipy import Rotation, Slerp
    >>> s = Slerp([0, 1], Rotation.from_euler("z", [[0], [90]], degrees=True))
    >>> s(0.5).as_euler("xyz", degrees=True).round(9) + 0.0
    array([ 0.,  0., 45.])
    """

    def __init__(self, times: Any, rotations: Rotation) -> None:
        if not isinstance(rotations, Rotation):
            raise TypeError("`rotations` must be a `Rotation` instance.")
        q = rotations._quat
        if q.ndim == 1 or q.shape[0] <= 1:
            raise InvalidArgumentError("`rotations` must be a sequence of at least 2 rotations.")
        if q.ndim > 2:
            raise InvalidArgumentError(
                "Rotations with more than 1 leading dimension are not supported."
            )
        t = _asfloat(times, "times")
        if t.ndim != 1:
            raise InvalidArgumentError(
                f"Expected times to be specified in a 1 dimensional array, got {t.ndim} dimensions."
            )
        if t.shape[0] != q.shape[0]:
            raise InvalidArgumentError(
                "Expected number of rotations to be equal to number of timestamps given, got "
                f"{q.shape[0]} rotations and {t.shape[0]} timestamps."
            )
        self.times = np.array(t, copy=True)
        self.timedelta = np.diff(self.times)
        if np.any(~(self.timedelta > 0)):
            raise TimesError("Times must be in strictly increasing order.")
        self._track = Track(self.times, q, "slerp")
        self._q = q

    @property
    def rotations(self) -> Rotation:
        """The first N − 1 keys, as scipy's attribute."""
        return _new(np.array(self._q[:-1], copy=True))

    @property
    def rotvecs(self) -> np.ndarray:
        """The rotation vector of each segment."""
        return (Rotation(self._q[:-1], normalize=False).inv() * _new(self._q[1:])).as_rotvec()

    def __call__(self, times: Any) -> Rotation:
        """The interpolated rotations at ``times`` (a number or 1-D), inside the key range."""
        t = _asfloat(times, "times")
        if t.ndim > 1:
            raise InvalidArgumentError("`times` must be at most 1-dimensional.")
        try:
            return _new(self._track(t))
        except TimesError:
            raise TimesError(
                f"Interpolation times must be within the range [{self.times[0]}, "
                f"{self.times[-1]}], both inclusive."
            ) from None


class RotationSpline:
    """Interpolate rotations with continuous angular rate and acceleration (scipy's
    ``RotationSpline``): rotation vectors cubic in time per segment, C2 at the keys.

    The construction is scipy's; the C2 conditions are solved by Newton's method to
    convergence (scipy stops after 10 fixed-point iterations at 1e-9, so its rates differ by
    up to ~1e-4 on large steps). Beyond the ends the end segments' cubics continue.

    Examples
    --------
    >>> import numpy as np
    >>> from slerp.scipy import Rotation, RotationSpline
    >>> s = RotationSpline([0, 1, 2], Rotation.from_euler("z", [[0], [90], [180]], degrees=True))
    >>> np.degrees(s(0.5, 1)).round(6) + 0.0      # angular rate (body frame), deg/s
    array([ 0.,  0., 90.])
    """

    def __init__(self, times: Any, rotations: Rotation) -> None:
        if not isinstance(rotations, Rotation):
            raise TypeError("`rotations` must be a `Rotation` instance.")
        q = rotations._quat
        if q.ndim == 1:
            raise InvalidArgumentError("`rotations` must be a sequence of rotations.")
        if q.ndim > 2:
            raise InvalidArgumentError(
                "Rotations with more than 1 leading dimension are not supported."
            )
        if q.shape[0] == 1:
            raise InvalidArgumentError("`rotations` must contain at least 2 rotations.")
        t = _asfloat(times, "times")
        if t.ndim != 1:
            raise InvalidArgumentError("`times` must be 1-dimensional.")
        if t.shape[0] != q.shape[0]:
            raise InvalidArgumentError(
                "Expected number of rotations to be equal to number of timestamps given, got "
                f"{q.shape[0]} rotations and {t.shape[0]} timestamps."
            )
        if np.any(~(np.diff(t) > 0)):
            raise TimesError("Values in `times` must be in a strictly increasing order.")
        self.times = np.array(t, copy=True)
        self.rotations = _new(np.array(q, copy=True))
        self._track = Track(self.times, q, "rotation_spline", extrapolate="extend")

    def __call__(self, times: Any, order: int = 0) -> Any:
        """Rotations (``order`` 0), angular rates (1, rad per time unit) or angular
        accelerations (2) at ``times`` (a number or 1-D); rates in the body frame."""
        if order not in (0, 1, 2) or isinstance(order, bool):
            raise InvalidArgumentError("`order` must be 0, 1 or 2.")
        t = _asfloat(times, "times")
        if t.ndim > 1:
            raise InvalidArgumentError("`times` must be at most 1-dimensional.")
        q = self._track(t)
        if order == 0:
            return _new(q)
        w = self._track.angular_velocity(t) if order == 1 else self._track.angular_acceleration(t)
        return rotate(q, w, inverse=True)
