"""A document's clips: :class:`slerp.Clip` objects built from its per-channel tracks.

One model: a :class:`~slerp.io.Document` holds its channels once, as tracks
(:attr:`~slerp.io.Document.tracks` for rotations, :attr:`~slerp.io.Document.vectors` for glTF
translations and scales, :attr:`~slerp.io.Document.positions` for BVH position channels), and
its :attr:`~slerp.io.Document.skeleton`; :func:`clips_of` makes the clips from those arrays
when they are asked for, so a track replaced in the document is what its clip then holds.

* Each track names its joint in ``source["skeleton_joint"]`` (set by the readers). Tracks
  without one (CSV, JSON, tracks made by hand) go on a flat skeleton per clip: one root joint
  per track, named after the track's ``target`` (or its name), rest transforms identity.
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

from typing import Any

import numpy as np

from slerp.clip import Channel, Clip
from slerp.errors import SlerpError
from slerp.io._model import Document, FormatError
from slerp.skeleton import Skeleton
from slerp.track import Track

__all__ = ["clips_of", "joint_of"]


def joint_of(track: Any) -> str | None:
    """The skeleton joint a track animates, as its reader recorded it (None: unknown)."""
    return track.source.get("skeleton_joint") if isinstance(track.source, dict) else None


def _rotation_channel(tr: Any) -> Channel | Track:
    if tr.method == "lin_euler":
        return Track(tr.times, tr.rotations, "lin_euler", seq=tr.seq)
    if tr.method == "cubicspline":
        return Channel(
            tr.times,
            tr.rotations,
            "cubicspline",
            in_tangents=tr.in_tangents,
            out_tangents=tr.out_tangents,
        )
    return Channel(tr.times, tr.rotations, tr.method)


def _bvh_translation(pt: Any, offset: np.ndarray) -> Channel:
    v = np.tile(np.asarray(offset, dtype=np.float64), (len(pt.times), 1))
    vals = np.asarray(pt.values, dtype=np.float64).reshape(len(pt.times), -1)
    for k, c in enumerate(pt.channels):
        v[:, "xyz".index(c[0].lower())] = vals[:, k]
    return Channel(pt.times, v, "linear")


def clips_of(doc: Document) -> list[Clip]:
    """The clips of ``doc`` (see the module's description)."""
    default = doc.path.stem if doc.path is not None else ""
    order: list[str] = list(getattr(doc, "animations", None) or [])
    groups: dict[str, list[tuple[str, Any]]] = {n: [] for n in order}
    for kind, items in (("rotation", doc.tracks), ("vector", doc.vectors), ("bvh", doc.positions)):
        for tr in items:
            name = getattr(tr, "animation", None)
            name = default if name is None else name
            groups.setdefault(name, []).append((kind, tr))
    if not groups and doc.skeleton is not None:
        groups[default] = []
    return [_clip(doc, name, items) for name, items in groups.items()]


def _clip(doc: Document, name: str, items: list[tuple[str, Any]]) -> Clip:
    sk = doc.skeleton
    flat = sk is None or any(joint_of(tr) is None for _, tr in items)
    if flat:  # tracks without a skeleton: one root joint per track
        labels = []
        for _, tr in items:
            lab = joint_of(tr) or getattr(tr, "target", "") or tr.name
            if lab not in labels:
                labels.append(lab)
        sk = Skeleton(labels, np.full(len(labels), -1, dtype=np.int64))
    paths: dict[str, dict[str, Any]] = {"rotation": {}, "translation": {}, "scale": {}}
    for kind, tr in items:
        joint = (joint_of(tr) or getattr(tr, "target", "") or tr.name) if flat else joint_of(tr)
        assert joint is not None  # not flat: every track names its joint (``flat`` above)
        if kind == "rotation":
            path, ch = "rotation", _rotation_channel(tr)
        elif kind == "vector":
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
                doc.path,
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
        raise FormatError(f"clip {name!r}: {e}", doc.path) from None
