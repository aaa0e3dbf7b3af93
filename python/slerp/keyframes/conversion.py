"""Conversion: a document written in another format or Euler order (``slerp convert``).

In its own format (and with no ``euler``) a document keeps every track and everything the
format holds that slerp does not model: an unchanged file comes out byte for byte. In another
format the selected tracks (all by default) are written.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io import TEXT_FORMATS, Document, format_of, paths, same_family, write
from slerp.keyframes.selection import select

__all__ = ["ConvertResult", "convert_to"]


@dataclasses.dataclass
class ConvertResult:
    """What :func:`convert_to` did: the files written, the formats, the tracks carried."""

    files: list[Path]
    source_format: str
    format: str
    tracks: int
    keys: int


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
        BVH out: the one clip to write (a BVH holds one clip).

    Raises
    ------
    InvalidArgumentError
        ``names`` in the document's own binary format (its other channels are kept, so
        nothing would be dropped), or ``path`` is one of ``doc``'s files and not ``in_place``.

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
    ofmt = format_of(dst, format)
    chosen = select(doc, names)
    own = same_family(doc.format, ofmt)
    # in its own format a document keeps every track (the others as they were); names pick
    # what another format gets
    subset = None if len(chosen) == len(doc.tracks) and own else chosen
    if subset is not None and own and ofmt not in TEXT_FORMATS:
        raise InvalidArgumentError(
            "--track with the same format in and out would drop nothing from a "
            f"{ofmt.upper()} (its other channels are kept); convert to CSV or JSON"
        )
    if subset is not None and {id(t) for t in subset} == {id(t) for t in doc.tracks}:
        subset = None  # the whole document: a glTF skeleton goes to BVH by clips
    written = write(
        dst,
        doc,
        format=ofmt,
        tracks=subset,
        euler=euler,
        degrees=degrees,
        bvh_unit=bvh_unit,
        clip=clip,
    )
    keys = sum(len(t) for t in chosen)
    return ConvertResult(written, doc.format, ofmt, len(chosen), keys)
