"""Where the whole motion is: :func:`transform` (rotate, translate, scale the roots) and
:func:`canonical` (facing a direction, the root over the origin at the first frame, the
lowest point on the floor)."""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp._array import as_real_array
from slerp._clip import ClipBase
from slerp.algebra import multiply
from slerp.decompose import heading
from slerp.edit._base import (
    C,
    EditReport,
    Keys,
    bad,
    check_clip,
    key_times,
    keys_of,
    number,
    positions,
    rebuild,
    refuse_lin_euler,
)
from slerp.skeleton import forward_kinematics
from slerp.vectors import rotate

__all__ = ["canonical", "transform"]


def vec3(arg: str, x: Any, *, nonzero: bool = False) -> np.ndarray:
    a = as_real_array(x, arg).astype(np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise bad(arg, f"must be a finite 3-vector, got {np.asarray(x).tolist()}")
    if nonzero and not np.linalg.norm(a) > 0:
        raise bad(arg, "must not be the zero vector (it is a direction)")
    return a


def transform(
    clip: C,
    rotation: Any = (0.0, 0.0, 0.0, 1.0),
    translation: Any = (0.0, 0.0, 0.0),
    scale: float = 1.0,
) -> C:
    """The whole motion moved by ``G(x) = scale · R x + translation``, applied to every root.

    A root's local transform ``T·R·S`` becomes ``G·T·R·S``: its translation
    ``scale·R t + translation``, rotation ``R ⊗ q``, scale ``scale·s`` (children follow). Keys
    and tangents map linearly, so every interpolation gives the same motion moved: exact. A
    root without a channel on a path gets a one-key channel of its moved rest value.

    Parameters
    ----------
    rotation : array_like, shape (4,)
        A unit quaternion (x, y, z, w).
    translation : array_like, shape (3,)
    scale : float
        A uniform factor > 0 (the character's size with its motion).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["root"], [-1])
    >>> clip = slerp.Clip(sk, translations={"root": ([0.0, 1.0], [[1, 0, 0], [2, 0, 0]])})
    >>> turn = slerp.from_axis_angle([0, 1, 0], np.pi / 2)   # +x to -z
    >>> moved = slerp.edit.transform(clip, turn, [0, 0, 5], 2.0)
    >>> moved.channel("root", "translation").values.round(12) + 0.0
    array([[0., 0., 3.],
           [0., 0., 1.]])
    """
    check_clip("clip", clip)
    q = as_real_array(rotation, "rotation").astype(np.float64)
    if q.shape != (4,):
        raise bad("rotation", f"must be one quaternion (4,), got shape {q.shape}")
    slerp_q = multiply(q, [0.0, 0.0, 0.0, 1.0])  # checks it is unit (NotUnitError names q)
    t = vec3("translation", translation)
    s = number("scale", scale, positive=True)
    sk = clip.skeleton
    chans = keys_of(clip)
    refuse_lin_euler(clip, chans, "transform")
    t0 = np.array([clip.start])
    for r in (int(x) for x in np.flatnonzero(sk.parents < 0)):
        rest = {
            "rotation": sk.rotations[r : r + 1],
            "translation": sk.translations[r : r + 1],
            "scale": sk.scales[r : r + 1],
        }
        for path in ("rotation", "translation", "scale"):
            if (r, path) not in chans:
                if path == "scale" and s == 1.0:
                    continue
                chans[(r, path)] = Keys(
                    t0.copy(), rest[path].copy(), "slerp" if path == "rotation" else "linear"
                )
            k = chans[(r, path)]
            tin, tout = k.in_tangents, k.out_tangents
            if path == "rotation":
                k.values = np.asarray(multiply(slerp_q, k.values))
                if tin is not None and tout is not None:  # linear in the components
                    k.in_tangents, k.out_tangents = (
                        _qmul_lin(slerp_q, tin),
                        _qmul_lin(slerp_q, tout),
                    )
            elif path == "translation":
                k.values = s * np.asarray(rotate(slerp_q, k.values)) + t
                if tin is not None and tout is not None:
                    k.in_tangents = s * np.asarray(rotate(slerp_q, tin))
                    k.out_tangents = s * np.asarray(rotate(slerp_q, tout))
            else:
                k.values = s * k.values
                if tin is not None and tout is not None:
                    k.in_tangents, k.out_tangents = s * tin, s * tout
    det = {"rotation": tuple(slerp_q.tolist()), "translation": tuple(t.tolist()), "scale": s}
    return rebuild(clip, chans, EditReport("transform", True, 0.0, "", det))


def _qmul_lin(p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The Hamilton product ``p ⊗ x`` for any 4-vectors ``x`` (tangents, not unit)."""
    px, py, pz, pw = p
    X, Y, Z, W = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    return np.stack(
        [
            pw * X + px * W + py * Z - pz * Y,
            pw * Y - px * Z + py * W + pz * X,
            pw * Z + px * Y - py * X + pz * W,
            pw * W - px * X - py * Y - pz * Z,
        ],
        axis=1,
    )


def _root_joint(clip: ClipBase, joint: str | int | None) -> int:
    if joint is not None:
        return clip.skeleton.index(joint)
    for j in range(len(clip.skeleton)):
        if clip.channel(j, "translation") is not None:
            return j
    return 0


def canonical(
    clip: C,
    facing: Any = (0.0, 0.0, 1.0),
    *,
    up: Any = (0.0, 1.0, 0.0),
    forward: Any = (0.0, 0.0, 1.0),
    joint: str | int | None = None,
) -> C:
    """The clip moved to a canonical place: at its first frame the root ``joint`` faces
    ``facing`` and stands over the origin, and the lowest joint of the whole motion is on the
    floor (height 0 along ``up``).

    One :func:`transform`: a rotation about ``up`` by the heading from the root's
    (:func:`slerp.heading` of its world rotation, body axis ``forward``) to ``facing``'s, then
    the ground translation that puts the root over the origin and the vertical one that puts
    the lowest joint position at height 0. The lowest point is taken over the clip's frame
    grid (the union of its key times), where a BVH or sampled clip is defined. Exact.

    Parameters
    ----------
    facing : array_like, shape (3,)
        The direction to face (its ground projection), default +z (glTF's front).
    up : array_like, shape (3,)
        The world up, default +y.
    forward : array_like, shape (3,)
        The root joint's own forward axis, default +z.
    joint : str or int, optional
        The root joint (default: the first joint with a translation channel, else joint 0).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["hips", "foot"], [-1, 0], translations=[[0, 0, 0], [0, -1, 0]])
    >>> turned = slerp.from_axis_angle([0, 1, 0], [np.pi / 2] * 2)     # facing +x
    >>> clip = slerp.Clip(sk, rotations={"hips": ([0.0, 1.0], turned)},
    ...                   translations={"hips": ([0.0, 1.0], [[3, 2, 1], [4, 2, 1]])})
    >>> c = slerp.edit.canonical(clip)
    >>> c.channel("hips", "translation").values.round(12) + 0.0   # over 0, feet at 0, +x → +z
    array([[0., 1., 0.],
           [0., 1., 1.]])
    """
    check_clip("clip", clip)
    u = vec3("up", up, nonzero=True)
    u = u / np.linalg.norm(u)
    fc = vec3("facing", facing, nonzero=True)
    fw = vec3("forward", forward, nonzero=True)
    j = _root_joint(clip, joint)
    sk = clip.skeleton
    pose0 = clip.sample(np.array([clip.start]))
    wr, wp = forward_kinematics(sk, pose0)
    h0 = float(heading(np.asarray(wr)[0, j], u, fw))
    # the heading of the direction `facing` itself, in the same ground frame (forward → facing)
    f0 = fw - (fw @ u) * u
    g = fc - (fc @ u) * u
    if not np.linalg.norm(g) > 1e-12 * np.linalg.norm(fc):
        raise bad("facing", "is parallel to up: it has no direction on the ground")
    if not np.linalg.norm(f0) > 1e-12 * np.linalg.norm(fw):
        raise bad("forward", "is parallel to up: it has no direction on the ground")
    f0 /= np.linalg.norm(f0)
    l0 = np.cross(u, f0)
    ht = float(np.arctan2(g @ l0, g @ f0))
    d = ht - h0
    q = np.concatenate([np.sin(d / 2) * u, [np.cos(d / 2)]])
    p0 = np.asarray(rotate(q, np.asarray(wp)[0, j]))
    ground = p0 - (p0 @ u) * u
    heights = positions(clip, key_times(clip)) @ u  # a turn about up keeps heights
    low = float(np.min(heights))
    res = transform(clip, q, -ground - low * u)
    rep = EditReport(
        "canonical",
        True,
        0.0,
        "",
        {"turn": d, "ground_shift": tuple((-ground).tolist()), "floor_shift": -low},
    )
    res._edits = clip.edits + (rep,)
    return res
