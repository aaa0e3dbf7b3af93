"""A document's clips: :class:`slerp.Clip` objects built from its per-channel tracks.

One model: a :class:`~slerp.io.Document` holds its channels once, as tracks
(:attr:`~slerp.io.Document.tracks` for rotations, :attr:`~slerp.io.Document.vectors` for
translations and scales, :attr:`~slerp.io.Document.positions` for BVH position channels), and
its :attr:`~slerp.io.Document.skeleton`; :func:`clips_of` makes the clips from those arrays
when they are asked for, so a track replaced in the document is what its clip then holds.
(This module knows the tracks, not the document: the document calls it.)

* Each track names its joint in ``joint`` (set by the readers). Tracks without one (CSV,
  JSON, tracks made by hand) go on a flat skeleton per clip: one root joint per track, named
  after the track's ``target`` (or its name), rest transforms identity.
* Clips: glTF one per animation, in file order, named as the file names them (``"animation
  2"`` for an unnamed one), also for an animation whose channels are all carried untouched
  (``weights``, ``KHR_animation_pointer``: then the clip has no channels); BVH one, named after
  the file's stem; otherwise one per ``animation`` value of the tracks.
* BVH position channels become the joint's translation channel: each ``Xposition`` /
  ``Yposition`` / ``Zposition`` column replaces that axis of the joint's ``OFFSET`` (the
  convention of Blender's and most BVH importers: the channel is the joint's local position);
  axes without a channel keep the ``OFFSET``. Lengths stay in the file's unit.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import cast

import numpy as np

from slerp.clip import Channel, Clip
from slerp.errors import SlerpError
from slerp.io._tracks import FormatError, PositionTrack, RotationTrack, VectorTrack
from slerp.options import EulerSeq
from slerp.skeleton import Skeleton
from slerp.track import Track

__all__ = ["clip_sizes", "clips_of"]

#: one channel of a clip in the making: a rotation track, a translation / scale, a BVH position
Item = RotationTrack | VectorTrack | PositionTrack


def _rotation_channel(tr: RotationTrack) -> Channel | Track:
    if tr.method == "lin_euler":
        return Track(tr.times, tr.rotations, "lin_euler", seq=cast("EulerSeq | None", tr.seq))
    if tr.method == "cubicspline":
        return Channel(
            tr.times,
            tr.rotations,
            "cubicspline",
            in_tangents=tr.in_tangents,
            out_tangents=tr.out_tangents,
        )
    return Channel(tr.times, tr.rotations, tr.method)


def _bvh_translation(pt: PositionTrack, offset: np.ndarray) -> Channel:
    v = np.tile(np.asarray(offset, dtype=np.float64), (len(pt.times), 1))
    vals = np.asarray(pt.values, dtype=np.float64).reshape(len(pt.times), -1)
    for k, c in enumerate(pt.channels):
        v[:, "xyz".index(c[0].lower())] = vals[:, k]
    return Channel(pt.times, v, "linear")


def _groups(
    tracks: Sequence[RotationTrack],
    vectors: Sequence[VectorTrack],
    positions: Sequence[PositionTrack],
    skeleton: Skeleton | None,
    animations: Sequence[str],
    path: Path | None,
) -> dict[str, list[Item]]:
    default = path.stem if path is not None else ""
    groups: dict[str, list[Item]] = {n: [] for n in animations}
    items: list[Item] = [*tracks, *vectors, *positions]
    for tr in items:
        name = None if isinstance(tr, PositionTrack) else tr.animation
        groups.setdefault(default if name is None else name, []).append(tr)
    if not groups and skeleton is not None:
        groups[default] = []
    return groups


def clip_sizes(
    tracks: Sequence[RotationTrack],
    vectors: Sequence[VectorTrack],
    positions: Sequence[PositionTrack],
    skeleton: Skeleton | None,
    animations: Sequence[str],
    path: Path | None,
) -> dict[str, int]:
    """The clips :func:`clips_of` makes, in order, and how many channels each holds (no clip
    is built)."""
    groups = _groups(tracks, vectors, positions, skeleton, animations, path)
    return {name: len(items) for name, items in groups.items()}


def clips_of(
    tracks: Sequence[RotationTrack],
    vectors: Sequence[VectorTrack],
    positions: Sequence[PositionTrack],
    skeleton: Skeleton | None,
    animations: Sequence[str],
    path: Path | None,
) -> list[Clip]:
    """The clips of a document's channels (see the module's description); ``path`` is the
    file (its stem names a clip without an animation name, and errors name it)."""
    groups = _groups(tracks, vectors, positions, skeleton, animations, path)
    return [_clip(skeleton, path, name, items) for name, items in groups.items()]


def _label(tr: Item, flat: bool) -> str:
    if not flat:
        assert tr.joint is not None  # not flat: every track names its joint
        return tr.joint
    return tr.joint or getattr(tr, "target", "") or tr.name


def _clip(sk: Skeleton | None, where: Path | None, name: str, items: list[Item]) -> Clip:
    flat = sk is None or any(tr.joint is None for tr in items)
    if flat:  # tracks without a skeleton: one root joint per track
        labels = list(dict.fromkeys(_label(tr, True) for tr in items))
        sk = Skeleton(labels, np.full(len(labels), -1, dtype=np.int64))
    assert sk is not None
    paths: dict[str, dict[str, tuple[str, Channel | Track]]] = {
        "rotation": {},
        "translation": {},
        "scale": {},
    }
    for tr in items:
        joint = _label(tr, flat)
        ch: Channel | Track
        if isinstance(tr, RotationTrack):
            path, ch = "rotation", _rotation_channel(tr)
        elif isinstance(tr, VectorTrack):
            path = tr.path
            ch = Channel(
                tr.times,
                tr.values,
                tr.interpolation,
                in_tangents=tr.in_tangents,
                out_tangents=tr.out_tangents,
            )
        else:
            path, ch = "translation", _bvh_translation(tr, sk.translations[sk.index(joint)])
        if joint in paths[path]:
            raise FormatError(
                f"clip {name!r}: joint {joint!r} has two {path} channels (tracks "
                f"{paths[path][joint][0]!r} and {tr.name!r}); a clip holds one per joint and path",
                where,
            )
        paths[path][joint] = (tr.name, ch)
    try:
        return Clip(
            sk,
            {j: c for j, (_, c) in paths["rotation"].items()},
            {j: c for j, (_, c) in paths["translation"].items()},
            {j: c for j, (_, c) in paths["scale"].items()},
            name=name,
        )
    except SlerpError as e:
        raise FormatError(f"clip {name!r}: {e}", where) from None
