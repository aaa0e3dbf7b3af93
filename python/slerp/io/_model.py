"""The document model shared by every format: :class:`Document`, one file's channels (as the
tracks of :mod:`slerp.io._tracks`) with its skeleton; :attr:`Document.clips` makes
:class:`slerp.Clip` objects of them (:mod:`slerp.io._clips`).

The track classes and the exceptions live in :mod:`slerp.io._tracks` and are re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from slerp.clip import Clip
from slerp.errors import InvalidArgumentError
from slerp.io._clips import clip_sizes, clips_of
from slerp.io._tracks import (
    TRACK_METHODS,
    UNIT_COUNT,
    UNIT_ERROR,
    FormatError,
    FormatWarning,
    HierarchyJoint,
    Keys,
    Origin,
    PositionTrack,
    RotationTrack,
    Storage,
    VectorTrack,
    as_path,
    normalise_keys,
    origin_in,
    unique_names,
)

__all__ = [
    "TRACK_METHODS",
    "UNIT_COUNT",
    "UNIT_ERROR",
    "Document",
    "FormatError",
    "FormatWarning",
    "HierarchyJoint",
    "Keys",
    "Origin",
    "PositionTrack",
    "RotationTrack",
    "Storage",
    "VectorTrack",
    "as_path",
    "normalise_keys",
    "origin_in",
    "require_document",
    "unique_names",
]


def require_document(doc: Any, call: str, what: str = "a slerp.io.Document") -> None:
    """A :class:`TypeError` naming ``call`` unless ``doc`` is a :class:`Document`; a
    :class:`slerp.Clip` is told the calls that make a document of clips."""
    if isinstance(doc, Document):
        return
    if isinstance(doc, Clip) or (
        isinstance(doc, (list, tuple)) and any(isinstance(x, Clip) for x in doc)
    ):
        raise TypeError(
            f"{call}: expected {what}, got a slerp.Clip: make a document of clips with "
            f"slerp.io.from_clips(clips) (or put them into a file's document with "
            f"slerp.io.with_clips(doc, clips))"
        )
    raise TypeError(f"{call}: expected {what}, got {type(doc).__name__}")


@dataclass(eq=False)
class Document:
    """What :func:`slerp.io.read` returns: the rotation tracks of one file.

    Attributes
    ----------
    tracks : list of RotationTrack
    format : str
        The name of the format it was read as (a row of :mod:`slerp.io.formats`: ``"gltf"``,
        ``"glb"``, ``"bvh"``, ``"csv"``, ``"json"``, ``"csv-wide"``, ``"json-clip"``,
        ``"npz"``, or one registered), ``"tracks"`` for tracks made in memory.
    path : Path or None
        The file read.
    frame_time : float or None
        BVH only: seconds per frame.
    positions : list of PositionTrack
        BVH only: the position channels (the root translation).
    warnings : list of str
        What the reader found odd (also issued as :class:`FormatWarning`).
    skeleton : slerp.Skeleton or None
        The joints the file animates (glTF: skins' joints, animated nodes and their
        ancestors; BVH: the hierarchy with End Sites), None for CSV / JSON.
    vectors : list of VectorTrack
        glTF only: the translation and scale channels.
    animations : list of str
        glTF only: every animation's name, in file order (one clip each).
    bvh_unit : str, float or None
        The BVH length unit this document's conversions use when a write does not say
        (:func:`slerp.io.read`'s ``bvh_unit``: a BVH's own unit, or the unit of a BVH written
        from it); None: ``"cm"``. Its lengths stay in the file's unit.
    dropped_channels : list of (int, int)
        glTF only: the channels ``(animation index, channel index)`` of the file that a write
        removes (set by :func:`slerp.io.with_clips` for a clip that no longer has them; a track
        merely taken out of :attr:`tracks` keeps its channel as it was).

    :attr:`clips` is the document's animations as :class:`slerp.Clip` objects, built from
    :attr:`tracks`, :attr:`vectors` and :attr:`positions` when asked (one model: a track
    replaced in :attr:`tracks` is what the clips then hold).
    """

    tracks: list[RotationTrack]
    format: str
    path: Path | None = None
    frame_time: float | None = None
    positions: list[PositionTrack] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    source: Any = field(default=None, repr=False)
    skeleton: Any = None
    vectors: list[VectorTrack] = field(default_factory=list)
    animations: list[str] = field(default_factory=list)
    dropped_channels: list[tuple[int, int]] = field(default_factory=list)
    bvh_unit: Any = None

    @property
    def clips(self) -> list[Clip]:
        """The document's clips (:class:`slerp.Clip`), one per animation (glTF: names kept;
        BVH: one, named after the file), built from the tracks (see
        :func:`slerp.io._clips.clips_of`)."""
        return clips_of(
            self.tracks, self.vectors, self.positions, self.skeleton, self.animations, self.path
        )

    def clip_sizes(self) -> dict[str, int]:
        """The names of :attr:`clips`, in order, and how many channels each holds (without
        building them)."""
        return clip_sizes(
            self.tracks, self.vectors, self.positions, self.skeleton, self.animations, self.path
        )

    def track(self, name: str) -> RotationTrack:
        """The track called ``name``."""
        for t in self.tracks:
            if t.name == name:
                return t
        raise InvalidArgumentError(
            f"no track named {name!r}; the tracks are {[t.name for t in self.tracks][:20]}"
        )

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.tracks]

    def replace(self, old: RotationTrack, new: RotationTrack) -> None:
        """Put ``new`` where ``old`` is in :attr:`tracks`."""
        for i, t in enumerate(self.tracks):
            if t is old:
                self.tracks[i] = new
                return
        raise InvalidArgumentError(f"track {old.name!r} is not in this document")
