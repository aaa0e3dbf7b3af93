"""Summaries of tracks and documents: what ``slerp inspect`` prints."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from slerp.algebra import angle_between
from slerp.io import Document, FormatError, RotationTrack, paths
from slerp.keyframes.selection import select

__all__ = [
    "ClipSummary",
    "DocumentSummary",
    "JointSummary",
    "SkeletonSummary",
    "TrackSummary",
    "summarize",
    "summarize_document",
    "summarize_skeleton",
]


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
class JointSummary:
    """One joint of a skeleton: its name, depth (roots 0) and parent's index (−1: a root)."""

    name: str
    depth: int
    parent: int


@dataclasses.dataclass
class ClipSummary:
    """One clip: its name, time range, and per joint index its channels as ``(path,
    interpolation, keys)`` (path ``"rotation"``, ``"translation"`` or ``"scale"``)."""

    name: str
    start: float
    end: float
    duration: float
    channels: dict[int, list[tuple[str, str, int]]]

    def as_dict(self, joints: list[JointSummary]) -> dict[str, Any]:
        return {
            "name": self.name,
            "start": self.start,
            "end": self.end,
            "duration": self.duration,
            "channels": [
                {"joint": joints[j].name, "path": p, "interpolation": m, "keys": k}
                for j in sorted(self.channels)
                for p, m, k in self.channels[j]
            ],
        }


@dataclasses.dataclass
class SkeletonSummary:
    """A document's skeleton as a tree (joints in order, parents before children) and its
    clips' channels: what ``slerp inspect`` prints under the tracks."""

    joints: list[JointSummary]
    clips: list[ClipSummary]

    def as_dict(self) -> dict[str, Any]:
        return {
            "joints": [dataclasses.asdict(j) for j in self.joints],
            "clips": [c.as_dict(self.joints) for c in self.clips],
        }


_ORDER = {"rotation": 0, "translation": 1, "scale": 2}


def summarize_skeleton(doc: Document) -> SkeletonSummary | None:
    """The skeleton tree of ``doc`` with each clip's channels per joint (interpolation, key
    count) and time range; ``None`` for a document without a skeleton (CSV, JSON tracks).

    >>> import numpy as np, slerp, slerp.io
    >>> from slerp import keyframes
    >>> sk = slerp.Skeleton(["hips", "head"], [-1, 0])
    >>> keys = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0])
    >>> tr = slerp.io.RotationTrack("head", [0.0, 2.0], keys, joint="head")
    >>> s = keyframes.summarize_skeleton(slerp.io.Document([tr], "json-clip", skeleton=sk))
    >>> [(j.name, j.depth) for j in s.joints], s.clips[0].duration, s.clips[0].channels
    ([('hips', 0), ('head', 1)], 2.0, {1: [('rotation', 'slerp', 2)]})
    """
    sk = doc.skeleton
    if sk is None:
        return None
    depth: list[int] = []
    for p in sk.parents:
        depth.append(0 if p < 0 else depth[int(p)] + 1)
    joints = [JointSummary(n, d, int(p)) for n, d, p in zip(sk.names, depth, sk.parents)]
    clips = []
    for c in doc.clips:
        if c.skeleton is not sk:
            continue  # tracks without a joint sit on a flat skeleton of their own
        chans: dict[int, list[tuple[str, str, int]]] = {}
        for (joint, path), ch in c.channels.items():
            default = "slerp" if path == "rotation" else "linear"
            interp = getattr(ch, "interpolation", None) or getattr(ch, "method", None)
            chans.setdefault(sk.index(joint), []).append(
                (path, str(interp or default), len(ch.times))
            )
        for v in chans.values():
            v.sort(key=lambda x: _ORDER[x[0]])
        clips.append(ClipSummary(c.name, c.start, c.end, c.duration, chans))
    return SkeletonSummary(joints, clips)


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
    skeleton: SkeletonSummary | None = None

    def as_dict(self) -> dict[str, Any]:
        """The summary as JSON-ready values (``slerp inspect --json``)."""
        d: dict[str, Any] = {"format": self.format, "tracks": [r.as_dict() for r in self.tracks]}
        if self.frame_time:
            d["frame_time"] = self.frame_time
            d["positions"] = [{"name": n, "channels": list(c)} for n, c in self.positions]
        if self.skeleton is not None:
            d["skeleton"] = self.skeleton.as_dict()
        return d


def summarize_document(doc: Document, names: Sequence[str] | None = None) -> DocumentSummary:
    """A :class:`DocumentSummary` of ``doc``, with :func:`summarize` of the tracks ``names``
    selects (all by default, see :func:`select`)."""
    paths.require_document(doc, "slerp.keyframes.summarize_document")
    rows = [summarize(t) for t in select(doc, names)]
    frames = max((len(t) for t in doc.tracks), default=0) if doc.frame_time else 0
    notes = list(doc.warnings)
    try:
        skeleton = summarize_skeleton(doc)
    except FormatError as e:  # the tracks are readable, the clips are not: say why
        skeleton = None
        notes.append(f"no skeleton tree: {e.detail}")
    return DocumentSummary(
        doc.format,
        len(doc.tracks),
        rows,
        doc.frame_time,
        frames,
        [(p.name, tuple(p.channels)) for p in doc.positions],
        notes,
        skeleton,
    )
