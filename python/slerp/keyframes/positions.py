"""World joint positions per frame (keypoints): what ``slerp positions`` writes.

:func:`positions` samples each chosen clip of a document (:attr:`slerp.io.Document.clips`)
and composes the poses with :func:`slerp.forward_kinematics`; lengths are metres (a BVH's
through ``bvh_unit``, :func:`slerp.io.metric_clips`). :func:`positions_to` writes the result
with :func:`slerp.io.write_positions`, atomically.

Frames: with ``fps``, ``start + k / fps`` for every k that stays within the clip (an even
grid: the end is a frame only where it falls on the grid); without, the clip's key times (all
channels' together; a BVH's frames).

>>> import numpy as np, slerp, slerp.io
>>> from slerp import keyframes
>>> sk = slerp.Skeleton(["hips", "head"], [-1, 0], translations=[[0, 1, 0], [0, 0.5, 0]])
>>> tilt = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90]))
>>> hips = slerp.io.RotationTrack("hips", [0.0, 1.0], tilt, joint="hips")
>>> doc = slerp.io.Document([hips], format="json-clip", skeleton=sk)
>>> (table,) = keyframes.positions(doc, fps=2, joints=["head"])
>>> table.names, table.times.tolist(), table.unit
(['head'], [0.0, 0.5, 1.0], 'm')
>>> table.positions[-1, 0].round(12) + 0.0   # the head, hips turned 90° about z
array([-0.5,  1. ,  0. ])
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from slerp import limits
from slerp.clip import Clip
from slerp.errors import InvalidArgumentError
from slerp.io import Document, PositionTable, metric_clips, paths, write_positions
from slerp.skeleton import forward_kinematics

__all__ = ["PositionsResult", "frame_times", "positions", "positions_to"]


def frame_times(clip: Clip, fps: float | None = None) -> np.ndarray:
    """The frames :func:`positions` samples ``clip`` at (see the module's description)."""
    if fps is None:
        ts = [np.asarray(c.times, dtype=np.float64) for c in clip.channels.values()]
        return np.unique(np.concatenate(ts)) if ts else np.array([clip.start])
    if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)):
        raise TypeError(f"fps must be a number, got {fps!r}")
    if not (math.isfinite(fps) and fps > 0):
        raise InvalidArgumentError(f"fps must be finite and > 0, got {fps!r}")
    n = limits.frame_count(
        clip.duration, float(fps), f"positions at fps {fps:g}", len(clip.skeleton)
    )
    return clip.start + np.arange(n) / float(fps)


def _joints(names: tuple[str, ...], wanted: Sequence[str] | None) -> list[int]:
    if not wanted:
        return list(range(len(names)))
    out: list[int] = []
    for w in wanted:
        hit = [i for i, n in enumerate(names) if n == w] or [
            i for i, n in enumerate(names) if fnmatch.fnmatchcase(n, w)
        ]
        if not hit:
            shown = ", ".join(repr(n) for n in names[:12]) + (", ..." if len(names) > 12 else "")
            raise InvalidArgumentError(f"no joint named {w!r}; the joints are {shown}")
        out += [i for i in hit if i not in out]
    return sorted(out)


def _parents(parents: np.ndarray, chosen: list[int]) -> np.ndarray:
    """Each chosen joint's nearest chosen ancestor, as an index into ``chosen`` (−1: none)."""
    at = {j: k for k, j in enumerate(chosen)}
    out = np.full(len(chosen), -1, dtype=np.int64)
    for k, j in enumerate(chosen):
        p = int(parents[j])
        while p >= 0 and p not in at:
            p = int(parents[p])
        out[k] = at.get(p, -1)
    return out


def positions(
    doc: Document,
    *,
    fps: float | None = None,
    joints: Sequence[str] | None = None,
    clip: str | None = None,
    bvh_unit: Any = "cm",
) -> list[PositionTable]:
    """World positions of the joints of ``doc``'s clips, per frame, in metres.

    Parameters
    ----------
    doc : slerp.io.Document
    fps : float, optional
        Frames per second (default: the clip's key times).
    joints : sequence of str, optional
        Joint names or shell globs (default: every joint); the positions are computed on the
        whole skeleton, then these columns kept, in skeleton order.
    clip : str, optional
        The clip (glTF animation) to sample; default: every clip.
    bvh_unit : {"cm", "m", "in"} or float
        A BVH's length unit (default ``"cm"``, as :func:`slerp.io.write`).

    Returns
    -------
    list of slerp.io.PositionTable
        One per clip: names, parents (nearest chosen ancestor), times, positions (M, J, 3),
        unit ``"m"``, the BVH unit converted from.

    Raises
    ------
    InvalidArgumentError
        An unknown joint or clip, a bad ``fps`` or ``bvh_unit``, a document without a
        skeleton (per-track CSV / JSON).
    """
    paths.require_document(doc, "slerp.keyframes.positions")
    if doc.skeleton is None:
        raise InvalidArgumentError(
            f"the document ({doc.format}) has no skeleton, so its joints have no positions: "
            f"read a glTF, a BVH or a clip table (json-clip, npz)"
        )
    clips, source_unit = metric_clips(doc, bvh_unit)
    if clip is not None:
        clips = [c for c in clips if c.name == clip][:1] or _no_clip(clip, clips)
    if not clips:
        raise InvalidArgumentError("the document has no clip")
    out = []
    for c in clips:
        sk = c.skeleton
        chosen = _joints(sk.names, joints)
        ts = frame_times(c, fps)
        _, wp = forward_kinematics(sk, c.sample(ts))
        assert isinstance(wp, np.ndarray)
        out.append(
            PositionTable(
                [sk.names[j] for j in chosen],
                _parents(sk.parents, chosen),
                ts,
                np.ascontiguousarray(wp[:, chosen]),
                c.name,
                "m",
                source_unit,
            )
        )
    return out


def _no_clip(clip: str, clips: list[Clip]) -> list[Clip]:
    raise InvalidArgumentError(f"no clip named {clip!r}; the clips are {[c.name for c in clips]}")


@dataclasses.dataclass
class PositionsResult:
    """What :func:`positions_to` wrote: the files, and per clip its name, frames and joints."""

    files: list[Path]
    clips: list[tuple[str, int, int]]
    unit: str
    source_unit: str | None

    def as_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "output": [str(p) for p in self.files],
            "clips": [{"name": n, "frames": f, "joints": j} for n, f, j in self.clips],
            "unit": self.unit,
        }
        if self.source_unit is not None:
            d["bvh_unit"] = self.source_unit
        return d


def positions_to(
    path: Any,
    doc: Document,
    *,
    fps: float | None = None,
    joints: Sequence[str] | None = None,
    clip: str | None = None,
    bvh_unit: Any = "cm",
    format: str | None = None,
    in_place: bool = False,
) -> PositionsResult:
    """:func:`positions` written to ``path`` (``.csv``, ``.json`` or ``.npz``, or ``format``)
    with :func:`slerp.io.write_positions`, atomically; several clips go to one file each
    (``<stem>_<clip name>``). ``path`` may not be one of ``doc``'s files unless
    ``in_place``."""
    dst = paths.check_output(path, doc, in_place=in_place)
    tables = positions(doc, fps=fps, joints=joints, clip=clip, bvh_unit=bvh_unit)
    files = write_positions(dst, tables, format=format)
    return PositionsResult(
        files,
        [(t.clip, len(t.times), len(t.names)) for t in tables],
        "m",
        tables[0].source_unit,
    )
