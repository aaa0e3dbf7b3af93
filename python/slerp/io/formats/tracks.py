"""The per-track family: rotation tracks as CSV rows or JSON objects (:mod:`slerp.io._table`),
for robots, trackers and spreadsheets; any number of tracks, no skeleton, rotations only.
"""

from __future__ import annotations

from pathlib import Path

from slerp.io import _table
from slerp.io._model import Document
from slerp.io.formats import Format, WriteOptions
from slerp.options import METHODS

__all__ = ["CSV", "JSON", "ROWS"]


def write_csv(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """The tracks (``o.tracks``, default all) as one CSV."""
    # a stream ("-", slerp.io.dumps, stdout) has no file name for a reader to take the name of
    stem = None if out.stem == "-" else out.stem
    return [(out, _table.write_csv(doc, o.tracks, o.euler, o.degrees, stem=stem))]


def write_json(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """The tracks (``o.tracks``, default all) as one JSON."""
    return [(out, _table.write_json(doc, o.tracks, o.euler, o.degrees))]


CSV = Format(
    name="csv",
    family="tracks",
    title="CSV",
    extensions=(".csv",),
    read=_table.read_csv,
    write=write_csv,
    description="rotation tracks, one row per key (quaternions or Euler angles)",
    interpolations=("slerp",),
    method_recorded=False,
    keeps="the header and the lines of every track that did not change",
    text=True,
    selects_tracks=True,
)
JSON = Format(
    name="json",
    family="tracks",
    title="JSON",
    extensions=(".json",),
    read=_table.read_json,
    write=write_json,
    description="rotation tracks with their methods (quaternions or Euler angles)",
    interpolations=METHODS,
    keeps="unknown keys, at the top and in each track, and every unchanged track's object",
    text=True,
    selects_tracks=True,
)
ROWS = (CSV, JSON)
