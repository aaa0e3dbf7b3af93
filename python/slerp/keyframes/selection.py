"""Which tracks an operation works on (:func:`select`), and which of them a write carries."""

from __future__ import annotations

import fnmatch
from collections.abc import Callable, Sequence

from slerp.errors import InvalidArgumentError
from slerp.io import Document, RotationTrack, same_family

__all__ = ["Progress", "select"]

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
