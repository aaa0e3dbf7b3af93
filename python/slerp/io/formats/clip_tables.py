"""The clip-table family, for data work: whole clips of a skeleton, lengths in metres, as a
wide CSV (one row per frame), a JSON clip (keys as they are) or numpy arrays (``.npz``);
written by :mod:`slerp.io._clip_tables`, read by :mod:`slerp.io._clip_readers`.
"""

from __future__ import annotations

from pathlib import Path

from slerp.io import _clip_readers, _clip_tables
from slerp.io._model import Document, FormatError
from slerp.io.formats import Format, WriteOptions
from slerp.options import METHODS, VECTOR_INTERPOLATIONS

__all__ = ["CSV_WIDE", "JSON_CLIP", "NPZ", "ROWS"]


def _write(doc: Document, out: Path, o: WriteOptions, name: str) -> list[tuple[Path, bytes]]:
    if o.euler is not None:
        raise FormatError(f"{name} stores quaternions; euler= applies to BVH, CSV and JSON")
    if o.tracks is not None and {id(t) for t in o.tracks} != {id(t) for t in doc.tracks}:
        raise FormatError(
            f"{name} holds whole clips, not a subset of the rotation tracks (--track, "
            f"tracks=); pick a clip with clip="
        )
    return _clip_tables.encode(doc, out, name, bvh_unit=o.bvh_unit, clip=o.clip, world=o.world)


def write_wide_csv(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """One wide CSV per clip (``<stem>_<clip>.csv`` for several)."""
    return _write(doc, out, o, "csv-wide")


def write_json_clip(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """The clips (or the one ``clip`` names) with their skeleton, as one JSON."""
    return _write(doc, out, o, "json-clip")


def write_npz(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """One ``.npz`` per clip (``<stem>_<clip>.npz`` for several)."""
    return _write(doc, out, o, "npz")


_ALL = frozenset({"rotation", "translation", "scale"})

CSV_WIDE = Format(
    name="csv-wide",
    family="clip-tables",
    title="csv-wide",
    extensions=(".csv",),
    read=_clip_readers.read_wide_csv,
    write=write_wide_csv,
    description="one clip, one row per frame, one column per joint and component",
    sniff=_clip_readers.is_wide_csv,
    channels=_ALL,
    clips="one",
    method_recorded=False,
    shared_times=True,
    world_columns=True,
    skeleton_only=True,
)
JSON_CLIP = Format(
    name="json-clip",
    family="clip-tables",
    title="json-clip",
    extensions=(".json",),
    read=_clip_readers.read_json_clip,
    write=write_json_clip,
    description="clips with their hierarchy, keys as they are",
    sniff=_clip_readers.is_clip_json,
    channels=_ALL,
    skeleton=True,
    interpolations=METHODS,
    vector_interpolations=VECTOR_INTERPOLATIONS,
    skeleton_only=True,
)
NPZ = Format(
    name="npz",
    family="clip-tables",
    title="npz",
    extensions=(".npz",),
    read=_clip_readers.read_npz,
    write=write_npz,
    description="one clip as numpy arrays (local and world), no pickle",
    channels=_ALL,
    skeleton=True,
    clips="one",
    method_recorded=False,
    shared_times=True,
    skeleton_only=True,
)
ROWS = (CSV_WIDE, JSON_CLIP, NPZ)
