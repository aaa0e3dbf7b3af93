"""Reading and writing through the format table (:mod:`slerp.io.formats`): :func:`read`,
:func:`encode`, :func:`write`, :func:`dumps`, and what a write between families leaves out
(:func:`_dropped`). Public as :mod:`slerp.io`'s functions.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from slerp.clip import Clip
from slerp.errors import InvalidArgumentError
from slerp.io import _clip_tables, formats, paths
from slerp.io._atomic import refuse_unfinished, transaction
from slerp.io._clip_tables import PositionTable
from slerp.io._files import read_regular
from slerp.io._from_clips import check_holds, drop_paths
from slerp.io._model import (
    Document,
    FormatError,
    FormatWarning,
    RotationTrack,
    as_path,
    require_document,
)
from slerp.io._units import DEFAULT_BVH_UNIT, metres_per_unit
from slerp.io.formats import Format, WriteOptions
from slerp.options import POSITIONS_FORMATS

__all__ = [
    "dumps",
    "encode",
    "encode_positions",
    "extension_of",
    "format_of",
    "read",
    "same_family",
    "write",
    "write_positions",
]


def extension_of(format: str) -> str:
    """The extension a file of ``format`` gets (``"csv-wide"`` → ``".csv"``).

    >>> from slerp.io import extension_of
    >>> extension_of("npz"), extension_of("json-clip"), extension_of("glb")
    ('.npz', '.json', '.glb')
    """
    return formats.extension_of(format)


def format_of(path: Any, format: str | None = None) -> str:
    """The format name for ``path``: ``format`` if given, else from the extension (the
    extension's owner in :mod:`slerp.io.formats`; a shared extension's content is not
    looked at here, :func:`read` does)."""
    return formats.for_path(path, format).name


def read(path: Any, *, format: str | None = None, bvh_unit: Any = None) -> Document:
    """Read the rotation tracks of a file.

    Parameters
    ----------
    path : str or os.PathLike
    format : {"gltf", "glb", "bvh", "csv", "json", "csv-wide", "json-clip", "npz"}, optional
        Overrides the extension. Without it a ``.csv`` whose header is a wide table's is
        read as ``"csv-wide"``, a ``.json`` whose ``"layout"`` is ``"slerp-clip"`` as
        ``"json-clip"`` (:mod:`slerp.io._clip_tables`).
    bvh_unit : {"cm", "m", "in"} or float, optional
        The BVH length unit of the document's conversions (a number: metres per BVH unit):
        of a BVH file, its own unit; of another, the unit of a BVH written from it. Kept as
        :attr:`Document.bvh_unit`, it is what :func:`write` / :func:`encode` and
        :func:`slerp.io.metric_clips` use when they are not told; the document's lengths
        stay in the file's unit. None: ``"cm"`` there.

    Raises
    ------
    FormatError
        The file is not what its format says: the message names what and where.
    OSError
        The file cannot be read.
    """
    p = as_path(path)
    fmt = formats.for_path(p, format)
    refuse_unfinished(p)  # left part old, part new by a killed write? (never repaired by a read)
    data = read_regular(p)
    if format is None:
        fmt = formats.sniffed(p, data)  # a wide CSV, a JSON clip: by their content
    if bvh_unit is not None:
        metres_per_unit(bvh_unit)  # a bad unit is an error before the file is parsed
    doc = fmt.read(p, data)
    doc.bvh_unit = bvh_unit
    return doc


def read_rig(path: Any, *, format: str | None = None) -> Document:
    """A character: a glTF's skeleton and animation names without decoding its animations
    (a document with no tracks; writing it, with clips added by
    :func:`slerp.io.with_clips`, carries the file's own animations untouched). What
    :func:`slerp.retarget.retarget_to` reads its ``onto`` file with: a character's hundreds
    of channels are neither needed nor changed. A format without a ``read_rig`` (its row
    of :mod:`slerp.io.formats`) is read whole (:func:`read`).

    Raises
    ------
    FormatError, OSError
        As :func:`read`.
    """
    p = as_path(path)
    fmt = formats.for_path(p, format)
    if fmt.read_rig is None:
        return read(p, format=format)
    refuse_unfinished(p)
    return fmt.read_rig(p, read_regular(p))


def _names(names: list[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:8])
    return f"{len(names)} joint(s) ({shown}{', ...' if len(names) > 8 else ''})"


def _or(names: list[str]) -> str:
    """``"a, b or c"``."""
    return " or ".join([", ".join(names[:-1]), names[-1]]) if len(names) > 1 else "".join(names)


def _dropped(doc: Document, fmt: Format, tracks: list[RotationTrack] | None) -> list[str]:
    """What a write of ``doc`` as ``fmt`` leaves out that the document holds, by joint and
    path (each becomes a :class:`FormatWarning`): in another family, what the document's own
    format carries only within its family (``Format.dropped``: glTF's ``weights`` and
    ``KHR_animation_pointer`` channels); clips without channels, where ``fmt`` cannot hold
    them (glTF); in a format of rotation tracks only (CSV / JSON) of a whole document (no
    ``tracks=`` chosen), translation, scale and BVH position channels."""
    if formats.same_family(doc.format, fmt.name):
        return []
    notes: list[str] = []
    own = formats.find(doc.format)
    if own is not None and own.dropped is not None:
        notes += own.dropped(doc, fmt)
    if not fmt.empty_clips:
        empty = [name for name, n in doc.clip_sizes().items() if n == 0]
        if empty:  # a glTF animation needs a channel
            notes.append(
                f"{fmt.title} has no animation without channels: dropped the clip(s) {empty}"
            )
    if fmt.channels == {"rotation"} and tracks is None:  # tracks=: the caller chose
        keepers = [r.name for r in formats.holding(("translation", "scale"))]
        alt = (
            ", ".join(keepers[:-1]) + f" or {keepers[-1]}" if len(keepers) > 1 else "".join(keepers)
        )
        keep = f"; {fmt.name} holds rotation tracks only ({alt} keep them)"
        for path in ("translation", "scale"):
            js = sorted({v.target or v.name for v in doc.vectors if v.path == path})
            if js:
                notes.append(f"dropped the {path} channels of {_names(js)}{keep}")
        if doc.positions:
            js = [p.name for p in doc.positions]
            notes.append(f"dropped the BVH position channels of {_names(js)}{keep}")
    return notes


def _document(doc: Any, call: str) -> Document:
    """``doc`` as a document: a :class:`Document`, or a list of rotation tracks (a document of
    format ``"tracks"``); a :class:`slerp.Clip` is a :class:`TypeError` naming the call that
    makes a document of clips."""
    if isinstance(doc, Document):
        return doc
    if isinstance(doc, Clip) or (
        isinstance(doc, (list, tuple)) and any(isinstance(x, Clip) for x in doc)
    ):
        require_document(doc, call, "a slerp.io.Document or a list of slerp.io.RotationTrack")
    try:
        tracks = list(doc)
    except TypeError:
        raise TypeError(
            f"{call} takes a slerp.io.Document or a list of slerp.io.RotationTrack, got "
            f"{type(doc).__name__}"
        ) from None
    for k, t in enumerate(tracks):
        if not isinstance(t, RotationTrack):
            raise TypeError(
                f"{call}: doc[{k}] must be a slerp.io.RotationTrack, got {type(t).__name__}"
            )
    return Document(tracks=tracks, format="tracks")


def same_family(a: str, b: str) -> bool:
    """Whether a document read as format ``a``, written as format ``b``, is written in its own
    format (glTF and GLB are one family): then it keeps what it does not model, and its
    untouched tracks are written back as they were; between families only the tracks are
    carried over.

    >>> same_family("gltf", "glb"), same_family("bvh", "bvh"), same_family("bvh", "json")
    (True, True, False)
    """
    return formats.same_family(a, b)


def encode(
    path: Any,
    doc: Document | list[RotationTrack],
    *,
    format: str | None = None,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
    bvh_unit: Any = None,
    clip: str | None = None,
    world: bool = False,
    compress: str | None = None,
    compress_bits: int = 16,
    drop: Any = False,
    fps: float | None = None,
) -> list[tuple[Path, bytes]]:
    """The files (path, bytes) that :func:`write` would write, without writing them: every
    file of the write (a ``.gltf``'s buffers and copied images, one file per clip), so that a
    caller can plan all of its outputs before writing any."""
    out = as_path(path)
    fmt = formats.for_path(out, format)
    doc = _document(doc, "encode")
    dropping = drop_paths(drop)
    if dropping and doc.format != formats.CLIPS.name:
        raise FormatError(
            "drop= applies to a document of clips (slerp.io.from_clips); a file's document "
            "written to another format leaves out what that format cannot hold, with a warning"
        )
    own = formats.find(doc.format)
    if format is None and own is not None and out.suffix.lower() in own.extensions:
        fmt = own  # a wide CSV or JSON clip written to its extension stays one
    same = doc.path is not None and paths.same_file(out, doc.path)
    protect = frozenset() if same else frozenset(paths.input_files(doc))
    if world and not fmt.world_columns:
        able = _or([r.name for r in formats.rows() if r.world_columns])
        raise FormatError(f"world= adds position columns to a {able} table, not to {fmt.name}")
    if fmt.write is None:
        raise FormatError(f"slerp reads {fmt.name} files but does not write them", out)
    if doc.format == formats.CLIPS.name:  # made in code: what fmt cannot hold is refused
        keepers = [r.name for r in formats.holding(formats.CLIPS.channels)]
        check_holds(doc, fmt, dropping, keepers)
    for note in _dropped(doc, fmt, tracks):
        warnings.warn(FormatWarning(note), stacklevel=3)
    if bvh_unit is None:  # the document's (read(..., bvh_unit=)), else centimetres
        bvh_unit = doc.bvh_unit if doc.bvh_unit is not None else DEFAULT_BVH_UNIT
    if fps is not None:
        if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not fps > 0:
            raise InvalidArgumentError(f"fps must be a number > 0, got {fps!r}")
        if not fmt.uniform_frames:
            able = _or([r.name for r in formats.rows() if r.uniform_frames])
            raise FormatError(f"fps= is the frame rate of a {able} output, not of {fmt.name}")
    if compress is not None and compress not in fmt.compressions:
        able = _or([r.name for r in formats.rows() if compress in r.compressions])
        raise FormatError(
            f"compress={compress!r} is not a compression of {fmt.name} files"
            + (f" (it is {able}'s)" if able else "")
        )
    if (
        isinstance(compress_bits, bool)
        or not isinstance(compress_bits, int)
        or not 4 <= compress_bits <= 16
    ):
        raise FormatError(f"compress_bits must be an integer in 4..16, got {compress_bits!r}")
    if compress is None and compress_bits != 16:
        raise FormatError("compress_bits applies with compress='meshopt' (the quaternion filter)")
    options = WriteOptions(
        tracks, euler, degrees, bvh_unit, clip, world, protect, compress, compress_bits, fps
    )
    return fmt.write(doc, out, options)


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
    row = formats.find(str(format).lower())
    if row is None or not row.text or row.write is None:
        text = _or([r.name for r in formats.rows() if r.text])
        raise FormatError(f"dumps writes {text}, not {format!r}; use write() for files")
    doc = _document(doc, "dumps")
    if doc.format == formats.CLIPS.name:
        keepers = [r.name for r in formats.holding(formats.CLIPS.channels)]
        check_holds(doc, row, frozenset(), keepers)
    files = row.write(doc, Path("-" + row.extensions[0]), WriteOptions(tracks, euler, degrees))
    if len(files) != 1:  # pragma: no cover - a text row writes one file
        raise FormatError(f"{row.name} makes {len(files)} files; dumps returns one")
    return files[0][1]


def write(
    path: Any,
    doc: Document | list[RotationTrack],
    *,
    format: str | None = None,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
    bvh_unit: Any = None,
    clip: str | None = None,
    world: bool = False,
    compress: str | None = None,
    compress_bits: int = 16,
    drop: Any = False,
    fps: float | None = None,
) -> list[Path]:
    """Write a document (or a list of tracks) to ``path``, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The output; its extension picks the format unless ``format`` is given (a document
        read from a wide CSV or a JSON clip stays one in a ``.csv`` / ``.json``).
    doc : Document or list of RotationTrack
        What to write. A document written to its own format keeps what it does not model;
        in another format a new file is made from the tracks. Clips made in code: a document
        of them, :func:`slerp.io.from_clips` (a :class:`slerp.Clip` here is a
        :class:`TypeError` saying so).
    tracks : list of RotationTrack, optional
        Write only these tracks (default: all of ``doc.tracks``). In its own format a document
        keeps its other tracks' data unchanged anyway.
    euler : str, optional
        BVH: the channel order of every joint (an intrinsic sequence such as ``"ZXY"``);
        CSV / JSON: write Euler angles in this sequence instead of quaternions.
    degrees : bool
        Euler angles in degrees (default) or radians (CSV / JSON).
    bvh_unit : {"cm", "m", "in"} or float, optional
        The length unit of a BVH, for conversions between BVH and glTF (metres): default
        the document's (:func:`read`'s ``bvh_unit``), else ``"cm"``; a number is metres per
        BVH unit (:mod:`slerp.io._units`). A glTF written from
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
    compress : {"meshopt"}, optional
        glTF: store every animation channel in ``EXT_meshopt_compression`` buffer views
        (meshoptimizer's vertex codec, version 0); LINEAR / STEP rotations through its
        quaternion filter at ``compress_bits`` bits per component (lossy: within about
        ``1 / 2**(bits - 1)`` per component), CUBICSPLINE rotations (tangents), key times,
        translations and scales lossless. The file then requires the extension (three.js,
        Babylon.js and gltf-transform read it). See :mod:`slerp.io._gltf_meshopt`.
    compress_bits : int
        The quaternion filter's bits per component, 4..16 (default 16).
    drop : bool or iterable of {"rotation", "translation", "scale"}
        A document of clips (:func:`slerp.io.from_clips`): the channel paths the write may
        leave out where the format cannot hold them (``True``: any), each named by a
        :class:`FormatWarning`; without it such a channel is a :class:`FormatError` naming
        the clip, joint and channel (:mod:`slerp.io._from_clips`).
    fps : float, optional
        BVH of a document by clips: the frame rate a clip whose keys lie on no evenly spaced
        frame grid is sampled at (default: its own, from its most common key step); the
        largest change of a joint's world position that sampling makes is a
        :class:`FormatWarning`. A clip on a grid is written on it.

    Returns
    -------
    list of Path
        The files written: those :func:`encode` returns, in its order (a ``.gltf`` with its
        buffers, named after it — ``<stem>.bin`` —, and, in another folder than its input's,
        the input's images; one file per clip where the format holds one clip).

    Raises
    ------
    FormatError
        Besides what the format cannot hold: a ``.gltf``'s buffer or image would replace an
        existing file that the ``.gltf`` being replaced does not refer to (and that holds
        other bytes). Nothing is written then.
    """
    files = encode(
        path,
        _document(doc, "write"),
        format=format,
        tracks=tracks,
        euler=euler,
        degrees=degrees,
        bvh_unit=bvh_unit,
        clip=clip,
        world=world,
        compress=compress,
        compress_bits=compress_bits,
        drop=drop,
        fps=fps,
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
    fmt = formats.for_path(out, format).name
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
