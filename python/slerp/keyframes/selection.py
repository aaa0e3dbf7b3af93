"""Which tracks an operation works on (:func:`select`), and which of them a write carries."""

from __future__ import annotations

import fnmatch
import warnings
from collections.abc import Callable, Sequence
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io import (
    Document,
    FormatWarning,
    RotationTrack,
    VectorTrack,
    formats,
    paths,
    same_family,
)

__all__ = [
    "Progress",
    "by_clips",
    "check_clip",
    "clip_name",
    "select",
    "select_channels",
    "warn_not_carried",
]

#: A callback called once per track done (the command line's progress bar).
Progress = Callable[[], None]


def select(doc: Document, patterns: Sequence[str] | None) -> list[RotationTrack]:
    """The tracks whose name matches one of ``patterns`` (exact names or shell globs such as
    ``"Survey/*"``); all tracks when ``patterns`` is empty.

    Raises
    ------
    InvalidArgumentError
        A pattern matches no track (the message lists the first track names).
    """
    paths.require_document(doc, "slerp.keyframes.select")
    if not patterns:
        return list(doc.tracks)
    out: list[RotationTrack] = []
    for p in patterns:
        hit = [t for t in doc.tracks if t.name == p] or [
            t for t in doc.tracks if fnmatch.fnmatchcase(t.name, p)
        ]
        if not hit:
            names = ", ".join(repr(t.name) for t in doc.tracks[:12])
            more = ", ..." if len(doc.tracks) > 12 else ""
            raise InvalidArgumentError(f"no track matches {p!r}; the tracks are {names}{more}")
        out += [t for t in hit if t not in out]
    return out


def _subset(
    doc: Document, new: Document, fmt: str, chosen: list[RotationTrack]
) -> list[RotationTrack] | None:
    """The tracks of ``new`` to write as ``fmt``: all (None) in the document's own format
    family, which keeps the others as they were; only the chosen ones in another format."""
    if same_family(doc.format, fmt):
        return None
    keep = {t.name for t in chosen}
    return [t for t in new.tracks if t.name in keep]


def warn_not_carried(
    doc: Document, fmt: str, tracks: list[RotationTrack] | None, clip: str | None = None
) -> list[str]:
    """Warn (:class:`~slerp.io.FormatWarning`) about the translation and scale channels of
    ``doc`` (of ``clip`` only, if given) that a write as ``fmt`` of ``tracks`` (None: the
    whole document) does not carry, naming joint and path; returns the ``"joint path"``
    items. CSV and JSON hold rotations only; a BVH of chosen tracks (not the whole skeleton)
    holds their rotations only. (A format that holds translations and scales — glTF, the clip
    tables — holds everything; a whole document is warned about by the writer itself — a BVH
    of a whole glTF skeleton names the scales it drops, a CSV / JSON the channels it cannot
    hold, :func:`slerp.io.write`; in its own family a document keeps its channels.)"""
    out = formats.get(fmt)
    if out.holds("translation") and out.holds("scale"):
        return []
    if tracks is None or same_family(doc.format, fmt):
        return []
    default = doc.path.stem if doc.path is not None else ""

    def in_clip(t: object) -> bool:
        a = getattr(t, "animation", None)
        return clip is None or (default if a is None else a) == clip

    items = [f"{v.name} {v.path}" for v in doc.vectors if in_clip(v)]
    items += [f"{p.name} translation" for p in doc.positions if in_clip(p)]
    if items:
        what = "rotation tracks" if out.skeleton else f"{fmt.upper()} rotations"
        more = f" and {len(items) - 12} more" if len(items) > 12 else ""
        warnings.warn(
            FormatWarning(
                f"{what} only: not written: {', '.join(items[:12])}{more} (glTF holds them)"
            ),
            stacklevel=3,
        )
    return items


def by_clips(doc: Document, fmt: str, names: Sequence[str] | None) -> bool:
    """Whether a write of ``doc`` as ``fmt`` takes whole clips on the document's skeleton
    rather than chosen tracks: ``fmt`` holds one clip of a skeleton (a BVH, an ``.npz``) and
    the document, of another family, holds clips on a skeleton in metres (a glTF, a JSON
    clip), and no track was picked by name (``clip`` picks the clip)."""
    out, own = formats.get(fmt), formats.find(doc.format)
    return (
        not names
        and out.clips == "one"
        and out.skeleton
        and own is not None
        and own.skeleton
        and own.metres
        and not same_family(doc.format, fmt)
    )


def clip_name(doc: Document, t: Any) -> str:
    """The name of the clip a track (rotation, vector or BVH position) belongs to (as
    :attr:`slerp.io.Document.clips` names them)."""
    a = getattr(t, "animation", None)
    if a is not None:
        return str(a)
    return doc.path.stem if doc.path is not None else ""


def check_clip(doc: Document, clip: str | None) -> None:
    """Refuse a clip name the document has not (naming its clips)."""
    if clip is None:
        return
    names = list(dict.fromkeys([clip_name(doc, t) for t in [*doc.tracks, *doc.vectors]]))
    names += [n for n in doc.animations if n not in names]
    if clip not in names:
        raise InvalidArgumentError(f"no clip named {clip!r}; the clips are {names}")


def _vectors_of(doc: Document, names: Sequence[str] | None, clip: str | None) -> list[VectorTrack]:
    """The translation / scale channels that ``names`` (as for tracks) and ``clip`` pick."""
    out = []
    for v in doc.vectors:
        if clip is not None and clip_name(doc, v) != clip:
            continue
        if names and not any(_match(v.name, p) for p in names):
            continue
        out.append(v)
    return out


def select_channels(
    doc: Document, names: Sequence[str] | None, clip: str | None
) -> list[RotationTrack]:
    """The rotation tracks ``names`` (:func:`select`) and ``clip`` pick. A pattern may match
    translation / scale channels only (:func:`_vectors_of`); one that matches nothing at all
    is an :class:`~slerp.errors.InvalidArgumentError` listing the tracks."""
    check_clip(doc, clip)
    chosen = select(doc, None)
    if names:
        hits = [p for p in names if any(_match(t.name, p) for t in doc.tracks)]
        for p in names:
            if p not in hits and not any(_match(v.name, p) for v in doc.vectors):
                select(doc, [p])  # raises: no track matches p
        chosen = select(doc, hits) if hits else []
    if clip is not None:
        chosen = [t for t in chosen if clip_name(doc, t) == clip]
    return chosen


def _match(name: str, pattern: str) -> bool:
    return name == pattern or fnmatch.fnmatchcase(name, pattern)
