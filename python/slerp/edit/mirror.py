"""Mirroring a clip across a plane, left and right joints swapped: :func:`mirror`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from slerp._array import as_real_array
from slerp.edit._base import (
    C,
    EditReport,
    Keys,
    bad,
    check_clip,
    keys_of,
    rebuild,
    refuse_lin_euler,
)
from slerp.edit.sides import pair_joints
from slerp.skeleton import Skeleton, forward_kinematics

__all__ = ["mirror"]


def _reflect_quats(q: np.ndarray, n: np.ndarray) -> np.ndarray:
    """``M R M`` for the reflection ``M = I − 2nnᵀ``: the rotation about ``M a`` by −θ, as a
    quaternion ``(−(v − 2(v·n)n), w)``; linear in the components (tangents map alike)."""
    v = q[..., :3]
    mv = v - 2.0 * (v @ n)[..., None] * n
    out: np.ndarray = np.concatenate([-mv, q[..., 3:]], axis=-1)
    return out


def _reflect_vecs(x: np.ndarray, n: np.ndarray) -> np.ndarray:
    out: np.ndarray = x - 2.0 * (x @ n)[..., None] * n
    return out


def _map(path: str, x: np.ndarray, n: np.ndarray) -> np.ndarray:
    """A channel's keys (or tangents) mirrored: rotations conjugated, translations
    reflected, scales kept."""
    if path == "rotation":
        return _reflect_quats(x, n)
    if path == "translation":
        return _reflect_vecs(x, n)
    return x


def _lateral_axis(skeleton: Skeleton, sigma: np.ndarray) -> np.ndarray:
    """The coordinate axis nearest to the rest pose's left-minus-right direction (x when no
    joint is paired or the pairs coincide)."""
    _, p = forward_kinematics(skeleton, skeleton.rest_pose())
    p = np.asarray(p)
    j = np.flatnonzero(sigma != np.arange(sigma.shape[0]))
    # each pair appears twice (left − right, right − left): sum the sizes per axis
    d = np.sum(np.abs(p[j] - p[sigma[j]]), axis=0) if j.size else np.zeros(3)
    axis = np.zeros(3)
    axis[int(np.argmax(d)) if np.any(d > 0) else 0] = 1.0
    return axis


def mirror(
    clip: C,
    normal: Any = None,
    *,
    origin: Any = (0.0, 0.0, 0.0),
    pairs: Mapping[str, str] | None = None,
) -> C:
    """``clip`` reflected across a plane, its left and right joints swapped.

    With the reflection ``M = I − 2n̂n̂ᵀ`` across the plane through ``origin`` with normal
    ``n̂``, and ``σ`` the left–right pairing (:func:`slerp.edit.pair_joints`), every joint
    ``j`` takes its partner's motion reflected: world positions ``P'_j(t) = A(P_σj(t))``
    (``A(x) = M x + 2(n̂·o)n̂``), world orientations ``M R_σj(t) M``. Locally that is
    ``R'_j = M R_σj M`` (the quaternion ``(v, w)`` becomes ``(−(v − 2(v·n̂)n̂), w)``: the
    rotation about the reflected axis by the opposite angle), translations ``M t_σj`` (a
    root's: ``A(t_σj)``), scales copied; rest offsets are mirrored the same way, so the result
    has its own skeleton (equal to the input's on a symmetric rig). Every map is linear in
    the keys and commutes with every interpolation, so the mirror is exact: mirroring twice
    gives the clip back.

    Parameters
    ----------
    clip : Clip
    normal : array_like, shape (3,), optional
        The plane's normal (any non-zero length). Default: the character's left–right axis,
        the coordinate axis nearest to the rest pose's left-minus-right joint offsets (x
        when no joint is paired).
    origin : array_like, shape (3,)
        A point of the plane (default the origin).
    pairs : mapping, optional
        Explicit ``{name: partner}`` pairs, before the name parser.

    Raises
    ------
    InvalidArgumentError
        A zero or non-finite ``normal`` (``"normal"``); a joint whose name says a side with no
        partner, listed (``"pairs"``); non-uniform scales with a normal that is not a
        coordinate axis (a reflected non-uniform scale is no scale).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["Hips", "LeftHand", "RightHand"], [-1, 0, 0],
    ...                     translations=[[0, 1, 0], [0.5, 0, 0], [-0.5, 0, 0]])
    >>> up = slerp.from_axis_angle([0, 0, 1], [0.0, 0.5])
    >>> clip = slerp.Clip(sk, rotations={"LeftHand": ([0.0, 1.0], up)})
    >>> m = slerp.edit.mirror(clip)
    >>> m.channel("RightHand", "rotation").values[1].round(6) + 0.0   # the opposite turn
    array([ 0.      ,  0.      , -0.247404,  0.968912])
    """
    check_clip("clip", clip)
    sk = clip.skeleton
    sigma = pair_joints(sk.names, pairs, sk.parents.tolist())
    if normal is None:
        n = _lateral_axis(sk, sigma)
    else:
        a = as_real_array(normal, "normal").astype(np.float64)
        if a.shape != (3,):
            raise bad("normal", f"must be a 3-vector, got shape {a.shape}")
        ln = float(np.linalg.norm(a))
        if not np.all(np.isfinite(a)) or not ln > 0:
            raise bad(
                "normal", f"must be a finite non-zero vector (the plane's normal), got {a.tolist()}"
            )
        n = a / ln
    o = as_real_array(origin, "origin").astype(np.float64)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise bad("origin", f"must be a finite 3-vector, got {o.tolist()}")
    c = 2.0 * float(n @ o) * n
    axis_aligned = int(np.count_nonzero(n)) == 1
    chans = keys_of(clip)
    refuse_lin_euler(clip, chans, "mirror")
    if not axis_aligned:
        scl = [sk.scales] + [k.values for (j, p), k in chans.items() if p == "scale"]
        if any(np.any(np.ptp(s, axis=-1) != 0) for s in scl):
            raise bad(
                "normal",
                f"{n.tolist()} is not a coordinate axis and the clip has non-uniform scales: "
                f"their reflection is not a scale",
            )
    roots = sk.parents < 0
    rt = _reflect_vecs(sk.translations[sigma], n)
    rt[roots] += c
    skel = Skeleton(
        sk.names,
        sk.parents,
        translations=rt,
        rotations=_reflect_quats(sk.rotations[sigma], n),
        scales=sk.scales[sigma],
    )
    out: dict[tuple[int, str], Keys] = {}
    for (j, path), k in chans.items():
        m = int(sigma[j])
        v = _map(path, k.values, n)
        if path == "translation" and roots[m]:
            v = v + c
        out[(m, path)] = Keys(
            k.times,
            v,
            k.method,
            None if k.in_tangents is None else _map(path, k.in_tangents, n),
            None if k.out_tangents is None else _map(path, k.out_tangents, n),
            k.track,
        )
    swapped = int(np.count_nonzero(sigma != np.arange(sigma.shape[0]))) // 2
    rep = EditReport("mirror", True, 0.0, "", {"normal": tuple(n.tolist()), "pairs": swapped})
    return rebuild(clip, out, rep, skeleton=skel)
