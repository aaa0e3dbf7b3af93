"""Conversion: a document written in another format or Euler order (``slerp convert``).

In its own format (and with no ``euler``) a document keeps every track and everything the
format holds that slerp does not model: an unchanged file comes out byte for byte. In another
format the selected tracks (all by default) are written: whole clips where the format holds
them (glTF ↔ BVH carry translations and the skeleton; a glTF holds scales), ``clip`` picks
one; what the output cannot hold (translations and scales in CSV / JSON) is named in a
:class:`~slerp.io.FormatWarning`, never dropped silently.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io import Document, formats, paths, same_family, write
from slerp.io.formats import Format
from slerp.keyframes.selection import by_clips, clip_name, select_channels, warn_not_carried

__all__ = ["ConvertResult", "convert_to"]


@dataclasses.dataclass
class ConvertResult:
    """What :func:`convert_to` did: the files written, the formats, the tracks carried."""

    files: list[Path]
    source_format: str
    format: str
    tracks: int
    keys: int
    #: per clip written: its name and how many channels of each path the output holds
    clips: list[dict[str, Any]] = dataclasses.field(default_factory=list)


def convert_to(
    path: Any,
    doc: Document,
    *,
    format: str | None = None,
    euler: str | None = None,
    degrees: bool = True,
    names: Sequence[str] | None = None,
    in_place: bool = False,
    bvh_unit: Any = "cm",
    clip: str | None = None,
    compress: str | None = None,
    compress_bits: int = 16,
    fps: float | None = None,
) -> ConvertResult:
    """Write ``doc`` to ``path`` in the format of its extension (or ``format``), atomically.

    Parameters
    ----------
    euler : str, optional
        BVH: every joint's channel order; CSV/JSON: Euler angles in this sequence.
    degrees : bool
        CSV/JSON Euler angles in degrees (default) or radians.
    names : sequence of str, optional
        The tracks another format gets (names or globs, :func:`select`).
    bvh_unit : str or float, optional
        BVH in or out: metres per BVH length unit (``"cm"``, the default, ``"m"``, ``"in"``
        or a number), see :func:`slerp.io.write`.
    clip : str, optional
        The clip to write (a BVH holds one clip; CSV / JSON get that clip's tracks); in the
        document's own glTF format every clip is kept, so it is refused there.
    compress, compress_bits : optional
        glTF: ``"meshopt"`` stores every channel in ``EXT_meshopt_compression`` streams,
        rotations through the quaternion filter at ``compress_bits`` (see
        :func:`slerp.io.write`).
    fps : float, optional
        BVH output by clips: the frame rate of a clip whose keys lie on no frame grid
        (default: its own rate), see :func:`slerp.io.write`.

    Raises
    ------
    InvalidArgumentError
        ``names`` or ``clip`` in the document's own binary format (its other channels are
        kept, so nothing would be dropped), a ``clip`` the document has not, or ``path`` is
        one of ``doc``'s files and not ``in_place``.

    Examples
    --------
    >>> import os, tempfile, numpy as np, slerp.io
    >>> from slerp.keyframes import convert_to
    >>> t = slerp.io.RotationTrack("hip", [0.0, 1.0], np.array([[0, 0, 0, 1.0]] * 2))
    >>> d = tempfile.mkdtemp()
    >>> r = convert_to(os.path.join(d, "hip.json"), slerp.io.Document([t], format="csv"))
    >>> (r.source_format, r.format, r.tracks, [p.name for p in r.files])
    ('csv', 'json', 1, ['hip.json'])
    >>> import shutil; shutil.rmtree(d)
    """
    dst = paths.check_output(path, doc, in_place=in_place)
    out = formats.for_path(dst, format)
    ofmt = out.name
    chosen = select_channels(doc, names, clip)
    own = same_family(doc.format, ofmt)
    # in its own family, a format of several clips that keeps the document's other channels
    # (glTF) would write every clip anyway
    if clip is not None and own and out.clips == "many" and not out.selects_tracks:
        raise InvalidArgumentError(
            f"--clip with {ofmt.upper()} in and out would drop nothing (a glTF keeps every "
            f"animation); convert to BVH, CSV or JSON to write one clip"
        )
    # in its own format a document keeps every track (the others as they were); names pick
    # what another format gets
    subset = None if len(chosen) == len(doc.tracks) and own else chosen
    if subset is not None and own and not out.selects_tracks:
        raise InvalidArgumentError(
            "--track with the same format in and out would drop nothing from a "
            f"{ofmt.upper()} (its other channels are kept); convert to CSV or JSON"
        )
    if subset is not None and {id(t) for t in subset} == {id(t) for t in doc.tracks}:
        subset = None  # the whole document: a glTF skeleton goes to BVH by clips
    if by_clips(doc, ofmt, names):
        subset = None  # whole clips on the skeleton (``clip`` picks one)
    warn_not_carried(doc, ofmt, subset, clip)
    written = write(
        dst,
        doc,
        format=ofmt,
        tracks=subset,
        euler=euler,
        degrees=degrees,
        bvh_unit=bvh_unit,
        clip=clip,
        compress=compress,
        compress_bits=compress_bits,
        fps=fps,
    )
    keys = sum(len(t) for t in chosen)
    return ConvertResult(
        written,
        doc.format,
        ofmt,
        len(chosen),
        keys,
        _clips_written(doc, out, chosen, subset, clip),
    )


def _clips_written(
    doc: Document, dst: Format, chosen: list[Any], subset: list[Any] | None, clip: str | None
) -> list[dict[str, Any]]:
    """Per clip: the rotation, translation and scale channels the output holds (a write of
    chosen tracks carries the document's other channels only into a format of several clips
    that keeps them, glTF)."""
    whole = dst.holds("translation") and (subset is None or dst.clips == "many")
    out: dict[str, dict[str, Any]] = {}

    def row(name: str) -> dict[str, Any]:
        return out.setdefault(name, {"name": name, "rotation": 0, "translation": 0, "scale": 0})

    for t in chosen:
        row(clip_name(doc, t))["rotation"] += 1
    if whole:
        for v in doc.vectors:
            if clip is None or clip_name(doc, v) == clip:
                if dst.holds(v.path):
                    row(clip_name(doc, v))[v.path] += 1
        for p in doc.positions:
            row(clip_name(doc, p))["translation"] += 1
    return list(out.values())
