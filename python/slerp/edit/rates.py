"""Angular velocity and acceleration of every joint of a clip: :func:`angular_velocity`,
:func:`angular_acceleration`, in the parent's, the world's or the joint's own frame."""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp import _core
from slerp._array import as_real_array, check_choice, core_call
from slerp._clip import Channel, ClipBase
from slerp.edit._base import C, check_clip
from slerp.options import CLIP_FRAMES, ClipFrame
from slerp.track import Track

__all__ = ["angular_acceleration", "angular_velocity"]


def _track(c: Channel | Track) -> Track | None:
    if isinstance(c, Track):
        return c
    if c.times.shape[0] < 2:
        return None  # one key: a constant
    m = c.interpolation or "slerp"
    tan: dict[str, Any] = {}
    if m == "cubicspline":
        tan = {"in_tangents": c.in_tangents, "out_tangents": c.out_tangents}
    return Track(c.times, c.values, m, extrapolate="clamp", **tan)  # type: ignore[arg-type]


def _rates(
    clip: ClipBase, times: Any, frame: str, accel: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    check_clip("clip", clip)
    fr = check_choice("frame", frame, CLIP_FRAMES)
    t = as_real_array(times, "times").astype(np.float64)
    shape = t.shape
    flat = np.ascontiguousarray(t.reshape(-1))
    sk = clip.skeleton
    nj = len(sk)
    w: np.ndarray = np.zeros((flat.shape[0], nj, 3))
    a: np.ndarray | None = np.zeros((flat.shape[0], nj, 3)) if accel else None
    for j in range(nj):  # one call per joint over every time
        c = clip.channel(j, "rotation")
        tr = None if c is None else _track(c)
        if tr is None:
            continue
        # clamped outside the keys, as Clip.sample plays: zero rates there
        inside = (flat >= tr.times[0]) & (flat <= tr.times[-1])
        if not inside.any():
            continue
        w[inside, j] = tr.angular_velocity(flat[inside])
        if a is not None:
            a[inside, j] = tr.angular_acceleration(flat[inside])
    if fr != "parent":
        q = np.ascontiguousarray(clip.sample(flat).rotations.reshape(-1, 4))
        ow = np.empty((q.shape[0], 3))
        oa = np.empty((q.shape[0], 3)) if accel else None
        core_call(
            _core.f64.angular_chain,
            ow,
            oa,
            q,
            np.ascontiguousarray(w.reshape(-1, 3)),
            None if a is None else np.ascontiguousarray(a.reshape(-1, 3)),
            np.ascontiguousarray(sk.parents, dtype=np.int64),
            fr,
            own={},
        )
        w = np.asarray(ow).reshape(w.shape)
        a = None if oa is None else np.asarray(oa).reshape(w.shape)
    wo: np.ndarray = w.reshape(shape + (nj, 3))
    return wo, None if a is None else a.reshape(shape + (nj, 3))


def angular_velocity(clip: C, times: Any, frame: ClipFrame = "parent") -> np.ndarray:
    """The angular velocity of every joint at ``times``: shape ``times.shape + (J, 3)``.

    ``frame="parent"``: each joint's local rotation's rate in its parent's coordinates (the
    space-frame rate of the local rotation, ``ω_j = 2 q̇_j q_j*``, what
    :meth:`slerp.Track.angular_velocity` gives); ``"world"``: the rate of the joint's world
    rotation ``Q_j = Q_p ⊗ q_j`` in world coordinates, ``Ω_j = Ω_p + R(Q_p) ω_j``;
    ``"body"``: the same in the joint's own coordinates, ``R(Q_j)ᵀ Ω_j`` (scipy's convention:
    ``RotationSpline(t, 1)`` of the world rotations). Exact derivatives of each channel's
    curve (one core call per joint, then one for the chain); zero for a joint without a
    rotation channel, outside a channel's keys (held) and for ``step``. Rotations only:
    scales do not enter (the world rotation of a joint under non-uniform scales is the
    product of the rotations).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a", "b"], [-1, 0])
    >>> spin = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0])
    >>> clip = slerp.Clip(sk, rotations={"a": ([0.0, 1.0], spin), "b": ([0.0, 1.0], spin)})
    >>> slerp.edit.angular_velocity(clip, 0.5, frame="world").round(12) + 0.0
    array([[0., 0., 1.],
           [0., 0., 2.]])
    """
    return _rates(clip, times, frame, False)[0]


def angular_acceleration(clip: C, times: Any, frame: ClipFrame = "parent") -> np.ndarray:
    """The angular acceleration of every joint at ``times``: shape ``times.shape + (J, 3)``,
    the derivative of :func:`angular_velocity`'s rate in the same frame: ``"parent"``: of the
    local rate; ``"world"``: ``α_j = α_p + R(Q_p) a_j + Ω_p × (R(Q_p) ω_j)``; ``"body"``:
    ``R(Q_j)ᵀ α_j`` (the derivative of the body rate, scipy's ``RotationSpline(t, 2)``)."""
    a = _rates(clip, times, frame, True)[1]
    assert a is not None
    return a
