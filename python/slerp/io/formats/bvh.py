"""The BVH family: Biovision hierarchical motion capture, read and written by
:mod:`slerp.io._bvh` (a document read from a BVH keeps its text); a glTF or clip-table
document with a skeleton is written by clips through :mod:`slerp.io._rig`, its lengths in
``bvh_unit`` (:mod:`slerp.io._units`).
"""

from __future__ import annotations

from pathlib import Path

from slerp.io import _bvh, _rig
from slerp.io._model import Document, FormatError
from slerp.io._units import describe, metres_per_unit
from slerp.io.formats import Format, WriteOptions

__all__ = ["BVH", "ROWS"]


def read_bvh(path: Path, data: bytes) -> Document:
    """A BVH file: its hierarchy, and one rotation track per joint with rotation channels."""
    return _bvh.parse(path, data)[0]


def write_bvh(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """``doc`` as BVH: by clips on its skeleton (one file per clip unless ``clip`` picks
    one), or its rotation tracks."""
    if _rig.writes_skeleton(doc, o.tracks):
        return _rig.write_bvh(
            doc, out, o.euler, metres_per_unit(o.bvh_unit), describe(o.bvh_unit), o.clip, o.fps
        )
    if o.fps is not None:
        raise FormatError(
            "fps= is the rate of a clip on no frame grid written as BVH by clips (a glTF or "
            "clip-table document with a skeleton); resample rotation tracks first"
        )
    if o.clip is not None:
        raise FormatError("clip= applies to a glTF document with a skeleton written as BVH")
    return [(out, _bvh.write(doc, out, tracks=o.tracks, euler=o.euler))]


BVH = Format(
    name="bvh",
    family="bvh",
    title="BVH",
    extensions=(".bvh",),
    read=read_bvh,
    write=write_bvh,
    description="Biovision hierarchy: a skeleton and one clip sampled on a frame grid",
    channels=frozenset({"rotation", "translation"}),
    skeleton=True,
    clips="one",
    interpolations=("slerp",),
    method_recorded=False,
    uniform_frames=True,
    shared_times=True,
    fixed_channels=True,
    codecs=("decimal",),
    keeps=(
        "its text: the hierarchy, each joint's channel order, the position channels, and "
        "the value tokens of every joint that did not change"
    ),
    metres=False,
    empty_clips=True,
    skeleton_only=True,
)
ROWS = (BVH,)
