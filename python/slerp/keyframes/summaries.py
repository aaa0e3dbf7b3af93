"""Summaries of tracks and documents: what ``slerp inspect`` prints."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from slerp.algebra import angle_between
from slerp.io import Document, RotationTrack
from slerp.keyframes.selection import select

__all__ = ["DocumentSummary", "TrackSummary", "summarize", "summarize_document"]


@dataclasses.dataclass
class TrackSummary:
    """What :func:`summarize` tells about one track (angles in degrees, times in seconds)."""

    name: str
    target: str
    keys: int
    start: float
    end: float
    duration: float
    method: str
    seq: str | None
    largest_step_deg: float
    largest_step_at: float | None
    sign_flips: int
    non_unit_keys: int
    max_norm_error: float

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def summarize(t: RotationTrack) -> TrackSummary:
    """Key count, time range, declared method, the largest angle between consecutive keys
    (and when it starts), the sign flips between consecutive keys as stored (``q·q' < 0``),
    and the keys that were off unit length."""
    q = t.rotations
    if len(t) > 1:
        steps = np.asarray(angle_between(q[:-1], q[1:]))
        k = int(np.argmax(steps))
        big, at = math.degrees(float(steps[k])), float(t.times[k])
        flips = int(np.count_nonzero(np.einsum("ij,ij->i", q[:-1], q[1:]) < 0))
    else:
        big, at, flips = 0.0, None, 0
    return TrackSummary(
        t.name,
        t.target,
        len(t),
        float(t.times[0]),
        float(t.times[-1]),
        t.duration,
        t.method,
        t.seq,
        big,
        at,
        flips,
        t.non_unit_keys,
        t.max_norm_error,
    )


@dataclasses.dataclass
class DocumentSummary:
    """What :func:`summarize_document` tells about a document: its format, the summary of
    each selected track, and for BVH the frame count, frame time and position channels."""

    format: str
    track_count: int
    tracks: list[TrackSummary]
    frame_time: float | None = None
    frames: int = 0
    positions: list[tuple[str, tuple[str, ...]]] = dataclasses.field(default_factory=list)
    warnings: list[str] = dataclasses.field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        """The summary as JSON-ready values (``slerp inspect --json``)."""
        d: dict[str, Any] = {"format": self.format, "tracks": [r.as_dict() for r in self.tracks]}
        if self.frame_time:
            d["frame_time"] = self.frame_time
            d["positions"] = [{"name": n, "channels": list(c)} for n, c in self.positions]
        return d


def summarize_document(doc: Document, names: Sequence[str] | None = None) -> DocumentSummary:
    """A :class:`DocumentSummary` of ``doc``, with :func:`summarize` of the tracks ``names``
    selects (all by default, see :func:`select`)."""
    rows = [summarize(t) for t in select(doc, names)]
    frames = max((len(t) for t in doc.tracks), default=0) if doc.frame_time else 0
    return DocumentSummary(
        doc.format,
        len(doc.tracks),
        rows,
        doc.frame_time,
        frames,
        [(p.name, tuple(p.channels)) for p in doc.positions],
        list(doc.warnings),
    )
