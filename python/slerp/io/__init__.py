"""Rotation tracks in and out of files: glTF 2.0, BVH, CSV and JSON.

>>> import os, pathlib, tempfile, numpy as np, slerp.io
>>> d = tempfile.mkdtemp()
>>> path = os.path.join(d, "hip.csv")
>>> rows = ["time,x,y,z,w", "0,0,0,0,1", "1,0,0,0.7071067811865476,0.7071067811865476"]
>>> _ = pathlib.Path(path).write_text(chr(10).join(rows))
>>> doc = slerp.io.read(path)
>>> [(t.name, len(t), t.method) for t in doc.tracks]
[('hip', 2, 'slerp')]
>>> tr = doc.tracks[0].to_track()      # a slerp.Track, clamped at both ends like glTF
>>> np.degrees(2 * np.arctan2(tr(0.5)[2], tr(0.5)[3])).round(9)
np.float64(45.0)
>>> [p.name for p in slerp.io.write(os.path.join(d, "hip.json"), doc)]
['hip.json']
>>> import shutil; shutil.rmtree(d)

:func:`read` returns a :class:`Document`: its ``tracks`` (:class:`RotationTrack`: name, times,
unit quaternions x y z w, the method the file declares, the node or joint it belongs to) and,
for BVH, the frame time and position channels; for glTF the translation and scale channels
(``vectors``). ``doc.skeleton`` and ``doc.clips`` (:class:`slerp.Clip`, one per glTF
animation, one for a BVH) are the same data as whole skeletal clips; :func:`with_clips` puts
(changed) clips back into a document — ``write(path, with_clips(doc, [clip.resample(fps=30)]))``
— re-encoding only their channels, or adds clips as new animations (``add=True``).
Clips made in code are written through a document of them, :func:`from_clips`:
``write("walk.glb", from_clips([walk, run]))`` (every channel, STEP and CUBICSPLINE
included; what a format cannot hold is refused naming the clip, joint and channel).

:func:`write` writes a document (or a list of tracks) in any of the formats; written back to
its own format, a document keeps everything it does not model (see each format's module) and
re-encodes only the tracks that changed — with no change at all the output is the input,
byte for byte. Formats come from the extension (``.gltf``, ``.glb``, ``.bvh``, ``.csv``,
``.json``, ``.npz``) unless ``format=`` says: the format table (:mod:`slerp.io.formats`) has
one row per format, with its reader, writer and what it can hold, and :data:`FORMATS` (the
names), :data:`EXTENSIONS` (each extension's format), :data:`TEXT_FORMATS` (what :func:`dumps`
writes) are views of it. Writes are atomic, all files or none
(:mod:`slerp.io._atomic`): temporary files next to their targets, renamed into place once
all are complete; a write killed midway is completed or undone by the next write into that
folder (a read only refuses a file it left part old, part new). Readers read regular files
only and never outside a glTF's folder (:mod:`slerp.io._files`); every problem of a file is a
:class:`FormatError` naming where it is.

This package only reads and writes. What is done to the tracks in between — resample,
simplify, the summary ``slerp inspect`` prints — is :mod:`slerp.keyframes`.

Modules: :mod:`slerp.io.formats` (the format table; one module per family:
:mod:`~slerp.io.formats.gltf`, :mod:`~slerp.io.formats.bvh`, :mod:`~slerp.io.formats.tracks`,
:mod:`~slerp.io.formats.clip_tables`, each the row and the adapters of its readers and writers),
:mod:`slerp.io._dispatch` (:func:`read`, :func:`write`, ... through the table),
:mod:`slerp.io._gltf_source` (glTF containers and accessors), :mod:`slerp.io._gltf_read` /
:mod:`slerp.io._gltf_write` (glTF; its companion files, named after
it and never over a file the write did not plan, :mod:`slerp.io._gltf_files`),
:mod:`slerp.io._bvh` (BVH, including the channel-order convention), :mod:`slerp.io._table` (the
CSV and JSON layouts), :mod:`slerp.io._tracks` (the tracks and what a reader records beside the
keys: ``joint``, ``origin``, ``storage``, ``as_read``), :mod:`slerp.io._model` (the document),
:mod:`slerp.io._clips` (a document's :attr:`Document.clips`, built from its tracks),
:mod:`slerp.io._rig` (skeletons into files: BVH → glTF node hierarchy, glTF → BVH by clips),
:mod:`slerp.io._units` (the BVH length unit), :mod:`slerp.io._clip_tables` /
:mod:`slerp.io._clip_readers` (the clip tables for data work: wide CSV, JSON clip, npz, and
world positions), :mod:`slerp.io._atomic` (all-or-nothing writes), :mod:`slerp.io._with_clips`
(:func:`with_clips`: changed clips back into a document, to be written, or added to it),
:mod:`slerp.io._from_clips` (:func:`from_clips`: clips made in code as a document, and what a
format cannot hold of it refused), :mod:`slerp.io.paths`
(public: the files a document came from, and the check that an output does not overwrite them).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from slerp.io import formats, paths
from slerp.io._atomic import transaction
from slerp.io._clip_tables import CLIP_FORMATS, PositionTable, metric_clips
from slerp.io._dispatch import (
    dumps,
    encode,
    encode_positions,
    extension_of,
    format_of,
    read,
    same_family,
    write,
    write_positions,
)
from slerp.io._from_clips import from_clips
from slerp.io._model import (
    UNIT_ERROR,
    Document,
    FormatError,
    FormatWarning,
    PositionTrack,
    RotationTrack,
    VectorTrack,
)
from slerp.io._units import describe, metres_per_unit
from slerp.io._with_clips import with_clips
from slerp.io.formats import builtin
from slerp.io.many import expand, read_many

__all__ = [
    "EXTENSIONS",
    "FORMATS",
    "GLTF_METHODS",
    "TEXT_FORMATS",
    "UNIT_ERROR",
    "Document",
    "FormatError",
    "FormatWarning",
    "PositionTrack",
    "RotationTrack",
    "VectorTrack",
    "CLIP_FORMATS",
    "PositionTable",
    "describe_bvh_unit",
    "encode_positions",
    "extension_of",
    "formats",
    "metres_per_bvh_unit",
    "metric_clips",
    "write_positions",
    "dumps",
    "encode",
    "expand",
    "format_of",
    "from_clips",
    "paths",
    "read",
    "read_many",
    "same_family",
    "transaction",
    "with_clips",
    "write",
]

for _row in builtin.ROWS:
    formats.register(_row)

#: ``describe_bvh_unit("cm")`` → ``"cm (0.01 m per BVH unit)"``: a BVH unit as outputs state it.
describe_bvh_unit = describe
#: ``metres_per_bvh_unit("in")`` → ``0.0254``; a bad unit is an :class:`InvalidArgumentError`.
metres_per_bvh_unit = metres_per_unit
#: The methods a glTF sampler can declare (LINEAR, STEP, CUBICSPLINE), in slerp's names.
GLTF_METHODS: tuple[str, ...] = formats.get("gltf").interpolations

#: The views of the format table, computed when read (a format registered later is in them):
#: ``FORMATS`` the names (the built-in ones are :data:`slerp.options.FORMATS`), ``EXTENSIONS``
#: each extension and the format that owns it, ``TEXT_FORMATS`` those :func:`dumps` writes.
_VIEWS = ("EXTENSIONS", "FORMATS", "TEXT_FORMATS")

if TYPE_CHECKING:
    FORMATS: tuple[str, ...]
    EXTENSIONS: dict[str, str]
    TEXT_FORMATS: tuple[str, ...]


def __getattr__(name: str) -> Any:
    if name == "FORMATS":
        return formats.names()
    if name == "EXTENSIONS":
        return {e: r.name for e, r in formats.owners().items()}
    if name == "TEXT_FORMATS":
        return tuple(r.name for r in formats.rows() if r.text)
    raise AttributeError(f"module 'slerp.io' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_VIEWS})
