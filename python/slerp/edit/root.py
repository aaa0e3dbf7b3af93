"""Root motion: :func:`split_root_motion` takes the ground-plane travel and heading out of a
clip (an in-place clip and a :class:`RootMotion`), :func:`put_root_motion` puts it back."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from slerp._clip import Channel, ClipBase
from slerp.algebra import multiply
from slerp.decompose import heading, remove_heading
from slerp.edit._base import (
    C,
    EditReport,
    Keys,
    bad,
    change,
    check_clip,
    check_grid,
    key_times,
    keys_of,
    positions,
    rebuild,
)
from slerp.edit.placement import _root_joint, vec3
from slerp.errors import SlerpError
from slerp.skeleton import Skeleton
from slerp.vectors import rotate

__all__ = ["RootMotion", "put_root_motion", "split_root_motion"]


@dataclass(frozen=True)
class RootMotion:
    """A root joint's motion over the ground: at each key time, the ground-plane translation
    and the heading (a rotation about up), in the joint's parent's coordinates.

    Attributes
    ----------
    joint : str
        The joint it was taken from.
    times : ndarray, shape (K,)
    translations : ndarray, shape (K, 3)
        The ground-plane part of the joint's translation, ``p − (p·û)û``.
    rotations : ndarray, shape (K, 4)
        The heading, ``about(û, heading(q))``.
    up, forward : ndarray, shape (3,)
        The axes it was measured with.
    """

    joint: str
    times: np.ndarray
    translations: np.ndarray
    rotations: np.ndarray
    up: np.ndarray
    forward: np.ndarray

    def channels(self) -> tuple[Channel, Channel]:
        """The motion as a (rotation, translation) pair of channels: slerp and linear."""
        return Channel(self.times, self.rotations), Channel(self.times, self.translations)

    def as_joint(self, clip: C, name: str = "root_motion") -> C:
        """``clip`` with a new root joint ``name`` that carries this motion, parent of the
        joint it was taken from (the other joints' indices move up by one)."""
        check_clip("clip", clip)
        sk = clip.skeleton
        if name in sk.names:
            raise bad("name", f"{name!r} is already a joint of the skeleton")
        j = sk.index(self.joint)
        par = [p + 1 if p >= 0 else -1 for p in sk.parents.tolist()]
        par[j] = 0
        new = Skeleton(
            [name, *sk.names],
            [-1, *par],
            translations=np.vstack([[0.0, 0.0, 0.0], sk.translations]),
            rotations=np.vstack([[0.0, 0.0, 0.0, 1.0], sk.rotations]),
            scales=np.vstack([[1.0, 1.0, 1.0], sk.scales]),
        )
        chans = {(i + 1, p): k for (i, p), k in keys_of(clip).items()}
        chans[(0, "rotation")] = Keys(self.times, self.rotations, "slerp")
        chans[(0, "translation")] = Keys(self.times, self.translations, "linear")
        return rebuild(clip, chans, None, skeleton=new)


def split_root_motion(
    clip: C,
    joint: str | int | None = None,
    *,
    up: Any = (0.0, 1.0, 0.0),
    forward: Any = (0.0, 0.0, 1.0),
) -> tuple[C, RootMotion]:
    """Split ``clip`` into an in-place clip and the root's motion over the ground.

    With the root joint's local rotation ``q(t)`` and translation ``p(t)`` (in its parent's
    coordinates: the world for a root), ``û`` the unit up and ``H(t)`` the rotation about
    ``û`` by the :func:`slerp.heading` of ``q`` (body axis ``forward``), the motion is
    ``M(t) = (H, g)`` with ``g = p − (p·û)û`` and the in-place joint is ``M⁻¹`` of it:
    rotation ``H⁻¹ ⊗ q`` (:func:`slerp.remove_heading`), translation ``(p·û)û`` — over the
    origin at every frame, its height kept. Both are keyed at the union of the joint's
    rotation and translation key times, so ``M ∘ in-place`` equals the clip there exactly;
    between keys the product of the two interpolations is measured against the clip (the
    report's change, 0 for a clip whose root channels share keys, up to rounding).

    Returns
    -------
    in_place : Clip
    motion : RootMotion
        :meth:`RootMotion.channels` gives it as channels, :meth:`RootMotion.as_joint` as a
        new root joint; :func:`put_root_motion` puts it back.

    Raises
    ------
    DegenerateError
        A frame where the root's forward points along up (no heading), naming its time.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["hips"], [-1])
    >>> clip = slerp.Clip(sk, translations={"hips": ([0.0, 1.0], [[0, 1, 0], [3, 1, 4]])})
    >>> still, motion = slerp.edit.split_root_motion(clip)
    >>> still.channel("hips", "translation").values
    array([[0., 1., 0.],
           [0., 1., 0.]])
    >>> motion.translations
    array([[0., 0., 0.],
           [3., 0., 4.]])
    """
    check_clip("clip", clip)
    u = vec3("up", up, nonzero=True)
    u = u / np.linalg.norm(u)
    fw = vec3("forward", forward, nonzero=True)
    j = _root_joint(clip, joint)
    sk = clip.skeleton
    own = [clip.channel(j, p) for p in ("rotation", "translation")]
    ts = [np.asarray(c.times) for c in own if c is not None]
    times = np.unique(np.concatenate(ts)) if ts else np.array([clip.start])
    pose = clip.sample(times)
    q = pose.rotations[:, j]
    p = pose.translations[:, j]
    try:
        h = heading(q, u, fw)
        q_in = remove_heading(q, u, fw)
    except SlerpError as e:
        i = getattr(e, "index", None)
        at = f" at t = {times[i[0]]:g} s" if isinstance(i, tuple) and i else ""
        raise type(e)(f"the root joint {sk.names[j]!r}{at}: {getattr(e, 'detail', e)}") from None
    hq = np.concatenate([np.sin(h / 2)[:, None] * u, np.cos(h / 2)[:, None]], axis=1)
    vert = (p @ u)[:, None] * u
    ground = p - vert
    chans = keys_of(clip)
    chans[(j, "rotation")] = Keys(times, np.asarray(q_in), "slerp")
    chans[(j, "translation")] = Keys(times, vert, "linear")
    motion = RootMotion(sk.names[j], times, ground, hq, u, fw)
    res = rebuild(clip, chans, None)
    back = put_root_motion(res, motion)
    grid = check_grid(key_times(clip), clip.start, clip.end)
    err = change(positions(back, grid), positions(clip, grid))
    res._edits = clip.edits + (
        EditReport(
            "split_root_motion",
            False,
            err,
            "the keys and midpoints (the in-place clip with its motion put back)",
            {"joint": sk.names[j]},
        ),
    )
    return res, motion


def put_root_motion(clip: C, motion: RootMotion) -> C:
    """The in-place ``clip`` with ``motion`` put back on its joint: rotation ``H ⊗ q``,
    translation ``H p + g``, keyed at the union of the motion's and the joint's key times
    (exact there).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["hips"], [-1])
    >>> clip = slerp.Clip(sk, translations={"hips": ([0.0, 1.0], [[0, 1, 0], [3, 1, 4]])})
    >>> back = slerp.edit.put_root_motion(*slerp.edit.split_root_motion(clip))
    >>> back.channel("hips", "translation").values
    array([[0., 1., 0.],
           [3., 1., 4.]])
    """
    check_clip("clip", clip)
    if not isinstance(motion, RootMotion):
        raise TypeError(f"motion must be a slerp.edit.RootMotion, got {type(motion).__name__}")
    j = clip.skeleton.index(motion.joint)
    own = [clip.channel(j, p) for p in ("rotation", "translation")]
    times = np.unique(
        np.concatenate([motion.times] + [np.asarray(c.times) for c in own if c is not None])
    )
    pose = clip.sample(times)
    hq, g = motion.channels()
    one = ClipBase(Skeleton(["m"], [-1]), rotations={"m": hq}, translations={"m": g})
    mp = one.sample(times)
    H, G = mp.rotations[:, 0], mp.translations[:, 0]
    chans = keys_of(clip)
    chans[(j, "rotation")] = Keys(times, np.asarray(multiply(H, pose.rotations[:, j])), "slerp")
    chans[(j, "translation")] = Keys(
        times, np.asarray(rotate(H, pose.translations[:, j])) + G, "linear"
    )
    rep = EditReport("put_root_motion", True, 0.0, "", {"joint": motion.joint})
    return rebuild(clip, chans, rep)
