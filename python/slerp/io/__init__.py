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
— re-encoding only their channels.

:func:`write` writes a document (or a list of tracks) in any of the formats; written back to
its own format, a document keeps everything it does not model (see each format's module) and
re-encodes only the tracks that changed — with no change at all the output is the input,
byte for byte. Formats come from the extension (``.gltf``, ``.glb``, ``.bvh``, ``.csv``,
``.json``) unless ``format=`` says. Writes are atomic, all files or none
(:mod:`slerp.io._atomic`): temporary files next to their targets, renamed into place once
all are complete; a write killed midway is completed or undone by the next write into that
folder (a read only refuses a file it left part old, part new). Readers read regular files
only and never outside a glTF's folder (:mod:`slerp.io._files`); every problem of a file is a
:class:`FormatError` naming where it is.

This package only reads and writes. What is done to the tracks in between — resample,
simplify, the summary ``slerp inspect`` prints — is :mod:`slerp.keyframes`.

Modules: :mod:`slerp.io._gltf_read` / :mod:`slerp.io._gltf_write` (glTF), :mod:`slerp.io._bvh`
(BVH, including the channel-order convention), :mod:`slerp.io._table` (the CSV and JSON
layouts), :mod:`slerp.io._model` (the document model shared by all), :mod:`slerp.io._clips`
(a document's :attr:`Document.clips`, built from its tracks), :mod:`slerp.io._rig` (skeletons
into files: BVH → glTF node hierarchy, glTF → BVH by clips), :mod:`slerp.io._units` (the
BVH length unit), :mod:`slerp.io._clip_tables` / :mod:`slerp.io._clip_readers` (the clip
tables for data work: wide CSV, JSON clip, npz, and world positions), :mod:`slerp.io._atomic`
(all-or-nothing writes), :mod:`slerp.io._with_clips` (:func:`with_clips`: changed clips back
into a document, to be written), :mod:`slerp.io.paths` (public: the files a document came from, and
the check that an output does not overwrite them).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from slerp.io import _bvh, _clip_readers, _clip_tables, _gltf_read, _gltf_write, _rig, _table, paths
from slerp.io._atomic import refuse_unfinished, transaction
from slerp.io._clip_tables import CLIP_FORMATS, PositionTable, metric_clips
from slerp.io._files import read_regular
from slerp.io._model import (
    UNIT_ERROR,
    Document,
    FormatError,
    FormatWarning,
    PositionTrack,
    RotationTrack,
    VectorTrack,
    as_path,
)
from slerp.io._units import DEFAULT_BVH_UNIT, describe, metres_per_unit
from slerp.io._with_clips import with_clips
from slerp.io.many import expand, read_many
from slerp.options import FORMATS, POSITIONS_FORMATS, TEXT_FORMATS

__all__ = [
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
    "metres_per_bvh_unit",
    "metric_clips",
    "write_positions",
    "dumps",
    "encode",
    "expand",
    "format_of",
    "paths",
    "read",
    "read_many",
    "same_family",
    "transaction",
    "with_clips",
    "write",
]

#: ``describe_bvh_unit("cm")`` → ``"cm (0.01 m per BVH unit)"``: a BVH unit as outputs state it.
describe_bvh_unit = describe
#: ``metres_per_bvh_unit("in")`` → ``0.0254``; a bad unit is an :class:`InvalidArgumentError`.
metres_per_bvh_unit = metres_per_unit
#: The methods a glTF sampler can declare (LINEAR, STEP, CUBICSPLINE), in slerp's names.
GLTF_METHODS: tuple[str, ...] = tuple(_gltf_write.METHOD_TO_GLTF)
#: The extension of each format. The formats' names are :data:`slerp.options.FORMATS`
#: (re-exported here as ``FORMATS``); the extension decides unless ``format=`` is given.
#: :data:`TEXT_FORMATS` are those :func:`dumps` writes.
EXTENSIONS = {
    ".gltf": "gltf",
    ".glb": "glb",
    ".bvh": "bvh",
    ".csv": "csv",
    ".json": "json",
    ".npz": "npz",
}
#: The clip tables' formats that share an extension with another format (read back by
#: their content: a wide CSV's header, a JSON clip's ``"layout"``).
_SHARED_EXTENSION = {"csv-wide": ".csv", "json-clip": ".json"}


def extension_of(format: str) -> str:
    """The extension a file of ``format`` gets (``"csv-wide"`` → ``".csv"``).

    >>> extension_of("npz"), extension_of("json-clip"), extension_of("glb")
    ('.npz', '.json', '.glb')
    """
    f = format_of("x", format)
    return _SHARED_EXTENSION.get(f) or next(e for e, g in EXTENSIONS.items() if g == f)


def format_of(path: Any, format: str | None = None) -> str:
    """The format name for ``path``: ``format`` if given, else from the extension."""
    p = as_path(path)
    if format is not None:
        f = str(format).lower().lstrip(".")
        if f not in FORMATS:
            raise FormatError(f"unknown format {format!r}; the formats are {', '.join(FORMATS)}")
        return f
    by_ext = EXTENSIONS.get(p.suffix.lower())
    if by_ext is None:
        raise FormatError(
            f"cannot tell the format from the extension {p.suffix!r}; use one of "
            f"{', '.join(EXTENSIONS)} or name the format ({', '.join(FORMATS)})",
            p,
        )
    return by_ext


def read(path: Any, *, format: str | None = None) -> Document:
    """Read the rotation tracks of a file.

    Parameters
    ----------
    path : str or os.PathLike
    format : {"gltf", "glb", "bvh", "csv", "json", "csv-wide", "json-clip", "npz"}, optional
        Overrides the extension. Without it a ``.csv`` whose header is a wide table's is
        read as ``"csv-wide"``, a ``.json`` whose ``"layout"`` is ``"slerp-clip"`` as
        ``"json-clip"`` (:mod:`slerp.io._clip_tables`).

    Raises
    ------
    FormatError
        The file is not what its format says: the message names what and where.
    OSError
        The file cannot be read.
    """
    p = as_path(path)
    fmt = format_of(p, format)
    refuse_unfinished(p)  # left part old, part new by a killed write? (never repaired by a read)
    data = read_regular(p)
    if fmt == "csv" and format is None and _clip_readers.is_wide_csv(data):
        fmt = "csv-wide"
    if fmt == "json" and format is None and _clip_readers.is_clip_json(data):
        fmt = "json-clip"
    if fmt == "csv-wide":
        return _clip_readers.read_wide_csv(p, data)
    if fmt == "json-clip":
        return _clip_readers.read_json_clip(p, data)
    if fmt == "npz":
        return _clip_readers.read_npz(p, data)
    if fmt in ("gltf", "glb"):
        if fmt == "gltf" and data[:4] == b"glTF":
            fmt = "glb"
        elif fmt == "glb" and data[:4] != b"glTF" and data.lstrip()[:1] == b"{":
            fmt = "gltf"
        src = _gltf_read.load(p, data, fmt)
        return _gltf_read.read(src, fmt)
    if fmt == "bvh":
        return _bvh.parse(p, data)[0]
    if fmt == "csv":
        return _table.read_csv(p, data)
    return _table.read_json(p, data)


def _names(names: list[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:8])
    return f"{len(names)} joint(s) ({shown}{', ...' if len(names) > 8 else ''})"


#: The channel paths slerp models (others are carried untouched within glTF).
_MODELLED = ("rotation", "translation", "scale")


def _dropped(doc: Document, fmt: str, tracks: list[RotationTrack] | None) -> list[str]:
    """What a write of ``doc`` as ``fmt`` leaves out that the document holds, by joint and
    path (each becomes a :class:`FormatWarning`): in another format, the glTF channels slerp
    carries untouched (``weights``, ``KHR_animation_pointer``); in the per-track CSV / JSON
    of a whole document (no ``tracks=`` chosen), translation, scale and BVH position
    channels."""
    if same_family(doc.format, fmt):
        return []
    notes = []
    gl = getattr(doc.source, "json", None) if doc.format in ("gltf", "glb") else None
    if isinstance(gl, dict) and isinstance(gl.get("animations"), list):
        carried: list[str] = []
        for ai, anim in enumerate(gl["animations"]):
            chans = anim.get("channels") if isinstance(anim, dict) else None
            for ci, ch in enumerate(chans if isinstance(chans, list) else []):
                tgt = ch.get("target") if isinstance(ch, dict) else None
                if not isinstance(tgt, dict):
                    continue
                if tgt.get("node") is not None and tgt.get("path") in _MODELLED:
                    continue
                ext = tgt.get("extensions")
                ptr = ext.get("KHR_animation_pointer") if isinstance(ext, dict) else None
                ptr = ptr.get("pointer") if isinstance(ptr, dict) else None
                what = f"pointer {ptr}" if isinstance(ptr, str) else repr(tgt.get("path"))
                carried.append(f"animations[{ai}].channels[{ci}] ({what}, node {tgt.get('node')})")
        if carried:
            shown = "; ".join(carried[:6]) + ("; ..." if len(carried) > 6 else "")
            notes.append(
                f"{fmt} cannot hold {len(carried)} glTF channel(s) slerp carries untouched only "
                f"within glTF: dropped {shown}"
            )
    if fmt in ("gltf", "glb") and doc.format in CLIP_FORMATS:
        empty = [c.name for c in doc.clips if not c.channels]
        if empty:  # a glTF animation needs a channel
            notes.append(f"glTF has no animation without channels: dropped the clip(s) {empty}")
    if fmt in ("csv", "json") and tracks is None:  # tracks=: the caller chose what to write
        keep = f"; {fmt} holds rotation tracks only (csv-wide, json-clip or npz keep them)"
        for path in ("translation", "scale"):
            js = sorted({v.target or v.name for v in doc.vectors if v.path == path})
            if js:
                notes.append(f"dropped the {path} channels of {_names(js)}{keep}")
        if doc.positions:
            js = [p.name for p in doc.positions]
            notes.append(f"dropped the BVH position channels of {_names(js)}{keep}")
    return notes


def same_family(a: str, b: str) -> bool:
    """Whether a document read as format ``a``, written as format ``b``, is written in its own
    format (glTF and GLB are one family): then it keeps what it does not model, and its
    untouched tracks are written back as they were; between families only the tracks are
    carried over.

    >>> same_family("gltf", "glb"), same_family("bvh", "bvh"), same_family("bvh", "json")
    (True, True, False)
    """
    return a == b or {a, b} == {"gltf", "glb"}


def encode(
    path: Any,
    doc: Document | list[RotationTrack],
    *,
    format: str | None = None,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
    bvh_unit: Any = DEFAULT_BVH_UNIT,
    clip: str | None = None,
    world: bool = False,
) -> list[tuple[Path, bytes]]:
    """The files (path, bytes) that :func:`write` would write, without writing them."""
    out = as_path(path)
    fmt = format_of(out, format)
    if not isinstance(doc, Document):
        doc = Document(tracks=list(doc), format="tracks")
    if format is None and _SHARED_EXTENSION.get(doc.format) == out.suffix.lower():
        fmt = doc.format  # a wide CSV or JSON clip written to its extension stays one
    same = doc.path is not None and paths.same_file(out, doc.path)
    protect = set() if same else paths.input_files(doc)
    if world and fmt != "csv-wide":
        raise FormatError(f"world= adds position columns to a csv-wide table, not to {fmt}")
    for note in _dropped(doc, fmt, tracks):
        warnings.warn(FormatWarning(note), stacklevel=3)
    if fmt in CLIP_FORMATS:
        if euler is not None:
            raise FormatError(f"{fmt} stores quaternions; euler= applies to BVH, CSV and JSON")
        if tracks is not None and {id(t) for t in tracks} != {id(t) for t in doc.tracks}:
            raise FormatError(
                f"{fmt} holds whole clips, not a subset of the rotation tracks (--track, "
                f"tracks=); pick a clip with clip="
            )
        return _clip_tables.encode(doc, out, fmt, bvh_unit=bvh_unit, clip=clip, world=world)
    if fmt in ("gltf", "glb"):
        if euler is not None:
            raise FormatError(
                "glTF stores quaternions; euler= applies to BVH, CSV and JSON outputs"
            )
        return _gltf_write.write(doc, out, fmt, tracks=tracks, protect=protect, bvh_unit=bvh_unit)
    if fmt == "bvh":
        if _rig.writes_skeleton(doc, tracks):
            return _rig.write_bvh(
                doc, out, euler, metres_per_unit(bvh_unit), describe(bvh_unit), clip
            )
        if clip is not None:
            raise FormatError("clip= applies to a glTF document with a skeleton written as BVH")
        return [(out, _bvh.write(doc, out, tracks=tracks, euler=euler))]
    if fmt == "csv":
        return [(out, _table.write_csv(doc, tracks, euler, degrees))]
    return [(out, _table.write_json(doc, tracks, euler, degrees))]


def dumps(
    doc: Document | list[RotationTrack],
    format: str = "csv",
    *,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
) -> bytes:
    """The bytes of ``doc`` in a self-contained text format (``"csv"`` or ``"json"``, see
    :data:`TEXT_FORMATS`), for a stream rather than a file.

    >>> import numpy as np, slerp.io
    >>> t = slerp.io.RotationTrack("hip", [0.0, 1.0], np.array([[0, 0, 0, 1.0]] * 2))
    >>> print(slerp.io.dumps([t], "csv").decode(), end="")
    time,x,y,z,w
    0.0,0.0,0.0,0.0,1.0
    1.0,0.0,0.0,0.0,1.0
    """
    fmt = str(format).lower()
    if fmt not in TEXT_FORMATS:
        raise FormatError(
            f"dumps writes {' or '.join(TEXT_FORMATS)}, not {format!r}; use write() for files"
        )
    if not isinstance(doc, Document):
        doc = Document(tracks=list(doc), format="tracks")
    if fmt == "csv":
        return _table.write_csv(doc, tracks, euler, degrees)
    return _table.write_json(doc, tracks, euler, degrees)


def write(
    path: Any,
    doc: Document | list[RotationTrack],
    *,
    format: str | None = None,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
    bvh_unit: Any = DEFAULT_BVH_UNIT,
    clip: str | None = None,
    world: bool = False,
) -> list[Path]:
    """Write a document (or a list of tracks) to ``path``, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The output; its extension picks the format unless ``format`` is given (a document
        read from a wide CSV or a JSON clip stays one in a ``.csv`` / ``.json``).
    doc : Document or list of RotationTrack
        What to write. A document written to its own format keeps what it does not model;
        in another format a new file is made from the tracks.
    tracks : list of RotationTrack, optional
        Write only these tracks (default: all of ``doc.tracks``). In its own format a document
        keeps its other tracks' data unchanged anyway.
    euler : str, optional
        BVH: the channel order of every joint (an intrinsic sequence such as ``"ZXY"``);
        CSV / JSON: write Euler angles in this sequence instead of quaternions.
    degrees : bool
        Euler angles in degrees (default) or radians (CSV / JSON).
    bvh_unit : {"cm", "m", "in"} or float
        The length unit of a BVH, for conversions between BVH and glTF (metres): default
        ``"cm"``; a number is metres per BVH unit (:mod:`slerp.io._units`). A glTF written from
        a BVH states it in ``asset.extras.slerp.bvh_unit``.
    clip : str, optional
        glTF → BVH: write only the clip (animation) of this name. A BVH holds one clip: a
        glTF document with a joint hierarchy and several animations is otherwise written as
        one BVH per clip, ``<stem>_<clip name>.bvh``, with a :class:`FormatWarning` saying
        so (see :mod:`slerp.io._rig` for what the BVH holds: offsets from rest translations,
        varying translations as position channels, rest rotations folded in, each joint's
        channel order from its node's ``extras.bvh`` or ``euler`` or ZXY, scale dropped with
        a warning naming the joints). ``"csv-wide"`` / ``"npz"``: the clip to write (they
        hold one clip; otherwise one file per clip, ``<stem>_<clip name>``, warned);
        ``"json-clip"``: the one clip to write (default all).
    world : bool
        ``"csv-wide"``: add each joint's world position columns (``<joint>.position.x[m]``,
        by :func:`slerp.forward_kinematics`).

    Returns
    -------
    list of Path
        The files written (a .gltf may come with its .bin).
    """
    files = encode(
        path,
        doc,
        format=format,
        tracks=tracks,
        euler=euler,
        degrees=degrees,
        bvh_unit=bvh_unit,
        clip=clip,
        world=world,
    )
    with transaction() as tx:
        for k, (p, data) in enumerate(files):
            if k:  # a companion (a .bin, an image) may live in a sub-folder of the output's
                p.parent.mkdir(parents=True, exist_ok=True)
            tx.add(p, data)
    return tx.written


def encode_positions(
    path: Any, table: PositionTable | list[PositionTable], *, format: str | None = None
) -> list[tuple[Path, bytes]]:
    """The files (path, bytes) :func:`write_positions` would write."""
    out = as_path(path)
    fmt = format_of(out, format)
    if fmt not in POSITIONS_FORMATS:
        raise FormatError(
            f"world positions are written as {', '.join(POSITIONS_FORMATS)}, not as {fmt}", out
        )
    tables = [table] if isinstance(table, PositionTable) else list(table)
    if not tables:
        raise FormatError("no positions to write (no clip)", out)
    outs = _clip_tables.per_clip(out, [t.clip for t in tables], "a positions file")
    return [(p, _clip_tables.encode_positions(p, t, fmt)) for p, t in zip(outs, tables)]


def write_positions(
    path: Any, table: PositionTable | list[PositionTable], *, format: str | None = None
) -> list[Path]:
    """Write world joint positions (a :class:`PositionTable`, what
    :func:`slerp.keyframes.positions` computes) to ``path``, atomically: ``.csv`` a wide
    table (``time``, ``<joint>.position.x[m]`` ...), ``.json`` ``{"layout":
    "slerp-positions", "unit": "m", "clip", "names", "parents", "times", "positions"}``,
    ``.npz`` the arrays ``names``, ``parents``, ``times``, ``positions``, ``unit``, ``clip``
    (:mod:`slerp.io._clip_tables`). Several tables (clips) go to one file each,
    ``<stem>_<clip name>``, with a :class:`FormatWarning` saying so.

    >>> import os, tempfile, numpy as np, slerp.io
    >>> t = slerp.io.PositionTable(["hip"], np.array([-1]), np.array([0.0, 1.0]),
    ...                            np.array([[[0, 1.0, 0]], [[0, 1.5, 0]]]), clip="jump")
    >>> d = tempfile.mkdtemp()
    >>> p = slerp.io.write_positions(os.path.join(d, "jump.npz"), t)[0]
    >>> z = np.load(p)   # allow_pickle=False, numpy's default
    >>> str(z["unit"]), z["names"].tolist(), z["positions"][1, 0].tolist()
    ('m', ['hip'], [0.0, 1.5, 0.0])
    >>> import shutil; shutil.rmtree(d)
    """
    files = encode_positions(path, table, format=format)
    with transaction() as tx:
        for p, data in files:
            tx.add(p, data)
    return tx.written
