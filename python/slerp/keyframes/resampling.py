"""Resampling: tracks evaluated at a frame rate.

**Resample.** A track is evaluated with the chosen method (default: the one it declares) at
``t₀ + k / fps`` for ``k = 0, 1, ...`` up to its last key, whose time is added when the grid
misses it. ``by="angle"`` spreads the same number of samples uniformly in swept angle instead
(:meth:`slerp.Track.sample`). With ``keep_keys`` (the default for keyframed inputs — glTF,
CSV, JSON — but not for BVH, whose frames are samples) the original key times are samples too
— so the result passes through every original key exactly — and grid times nearer than a
thousandth of a frame to a key are dropped in its favour. The result declares ``"slerp"``
(glTF LINEAR), or ``"step"`` when resampled with step. A BVH has one frame grid for all
joints: every joint is resampled (joints not asked for with their declared method), the
position channels linearly, and when ``fps`` is a simple ratio p/q (q ≤ 12) of the file's own
rate to 0.01%, the ratio is taken as exact — the new frame time is the file's × q/p — so that
the file's rounding of its frame time (CMU's ``.0083333``) does not shift the new frames off
the old ones. At most :data:`slerp.limits.MAX_SAMPLES` samples are made in one call; more is an
:class:`~slerp.errors.InvalidArgumentError` naming the limit.

**Whole clips.** Every channel path is resampled, not only rotations: a glTF's translation
and scale channels (:attr:`slerp.io.Document.vectors`) get the same time grid as a rotation
track would (from their first key to their last, their keys kept with ``keep_keys``; ``by
="angle"`` spaces rotations only, the others are sampled uniformly in time), are sampled with
their own interpolation (:class:`slerp.Clip`) and become LINEAR (STEP stays STEP; CUBICSPLINE
becomes LINEAR samples, exact at the samples, as :meth:`slerp.Clip.resample` does). A BVH's
position channels share its frame grid. ``clip`` picks one clip (a glTF animation; the BVH's
one clip, named after its file): the others are left as they are. ``names`` picks tracks by
name as before; a translation or scale channel is picked when its name (its node's, like the
rotation track's) matches too. The channels so resampled go back into the document, each in
its place (as :func:`slerp.io.with_clips` does), so that a glTF written from it re-encodes
only them.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from slerp import limits
from slerp.clip import Channel, Clip
from slerp.errors import InvalidArgumentError
from slerp.io import Document, FormatError, RotationTrack, VectorTrack, formats, paths, write
from slerp.keyframes.selection import (
    Progress,
    _subset,
    _vectors_of,
    by_clips,
    clip_name,
    select_channels,
    warn_not_carried,
)
from slerp.limits import DEFAULT_MAX_SAMPLES
from slerp.options import SAMPLE_BY
from slerp.skeleton import Skeleton
from slerp.track import Track

__all__ = [
    "MAX_SAMPLES",
    "ResampleResult",
    "ResampledTrack",
    "resample",
    "resample_times",
    "resample_to",
]

#: The default of the most samples one :func:`resample` call makes (over all its tracks):
#: :data:`slerp.limits.MAX_SAMPLES`, the one limit of the package, read at each call (assign
#: to ``slerp.limits.MAX_SAMPLES`` to raise it; this name is its default, kept for the CLI).
MAX_SAMPLES = DEFAULT_MAX_SAMPLES


class ResampledTrack(NamedTuple):
    """One row of :func:`resample`'s report: a channel, its keys before and after, its path
    (``"rotation"``, ``"translation"``, ``"scale"``) and its clip's name."""

    name: str
    keys_before: int
    keys_after: int
    path: str = "rotation"
    clip: str | None = None


def _check_fps(fps: Any) -> float:
    ok = isinstance(fps, (int, float, np.floating, np.integer)) and not isinstance(fps, bool)
    if not (ok and math.isfinite(fps) and fps > 0):
        raise InvalidArgumentError(f"fps must be a positive number, got {fps!r}")
    return float(fps)


def _too_many(count: float, what: str) -> None:
    limits.check_samples(count, what)


def _grid_count(t: RotationTrack | VectorTrack, fps: float) -> float:
    """How many samples the frame grid of ``t`` at ``fps`` has (before adding its keys)."""
    return (float(t.times[-1]) - float(t.times[0])) * fps + 2


def _time_grid(times: np.ndarray, fps: float, keep_keys: bool) -> np.ndarray:
    """``times[0] + k / fps`` through ``times[-1]`` (added when missed by more than 1e-3 of a
    frame, else the last grid time becomes it), with the keys when ``keep_keys``."""
    t0, t1 = float(times[0]), float(times[-1])
    n = int(math.floor((t1 - t0) * fps + 1e-9))
    grid = t0 + np.arange(n + 1) / fps
    snap = 1e-3 / fps
    if grid[-1] < t1 - snap:
        grid = np.append(grid, t1)
    else:
        grid[-1] = t1 if abs(grid[-1] - t1) <= snap else grid[-1]
    return _with_keys(grid, times, fps) if keep_keys else grid


def _with_keys(grid: np.ndarray, keys: np.ndarray, fps: float) -> np.ndarray:
    """The grid with the key times, grid times within 1e-3 of a frame of a key dropped."""
    snap = 1e-3 / fps
    near = (
        np.abs(grid[:, None] - keys[None, :]).min(axis=1) <= snap
        if len(grid) * len(keys) < 4e6
        else _near(grid, keys, snap)
    )
    out: np.ndarray = np.union1d(grid[~near], keys)
    return out


def resample_times(
    t: RotationTrack,
    fps: float,
    *,
    by: str = "time",
    keep_keys: bool = True,
    method: str | None = None,
) -> np.ndarray:
    """The sample times :func:`resample` uses for one track (see the module docs).

    Raises
    ------
    InvalidArgumentError
        ``fps`` is not a positive number, ``by`` is not one of :data:`slerp.options.SAMPLE_BY`,
        or the track would get more than :data:`MAX_SAMPLES` samples.
    """
    fps = _check_fps(fps)
    if by not in SAMPLE_BY:
        raise InvalidArgumentError(f"by must be one of {list(SAMPLE_BY)}, got {by!r}")
    _too_many(_grid_count(t, fps), f"fps {fps:g} over track {t.name!r} ({t.duration:g} s)")
    grid = _time_grid(t.times, fps, False)
    if by == "angle" and len(t) > 1:
        grid = _evaluator(t, method).sample(len(grid), by="angle")[0]
    return _with_keys(grid, t.times, fps) if keep_keys else grid


def _evaluator(t: RotationTrack, method: str | None) -> Track:
    return t.to_track(method=method, extrapolate="clamp")


def _near(grid: np.ndarray, keys: np.ndarray, snap: float) -> np.ndarray:
    i = np.clip(np.searchsorted(keys, grid), 1, len(keys) - 1)
    near: np.ndarray = np.minimum(np.abs(grid - keys[i - 1]), np.abs(grid - keys[i])) <= snap
    return near


def _resample_track(t: RotationTrack, times: np.ndarray, method: str | None) -> RotationTrack:
    m = method or t.method
    q = _evaluator(t, m)(times)
    return t.with_keys(
        times, q, "step" if m == "step" else "slerp", non_unit_keys=0, max_norm_error=0.0
    )


def _sample_vector(v: VectorTrack, times: np.ndarray) -> np.ndarray:
    """A translation / scale channel at ``times``, with its own interpolation (clamped)."""
    sk = Skeleton(["v"], [-1])
    ch = Channel(
        v.times, v.values, v.interpolation, in_tangents=v.in_tangents, out_tangents=v.out_tangents
    )
    if v.path == "translation":
        return Clip(sk, translations={"v": ch}).sample(times).translations[:, 0]
    return Clip(sk, scales={"v": ch}).sample(times).scales[:, 0]


def _resample_vector(v: VectorTrack, times: np.ndarray) -> VectorTrack:
    interp = "step" if v.interpolation == "step" else "linear"
    return dataclasses.replace(
        v,
        times=times,
        values=_sample_vector(v, times),
        interpolation=interp,
        in_tangents=None,
        out_tangents=None,
    )


def _bvh_grid(doc: Document, fps: float) -> tuple[np.ndarray, float]:
    ft = doc.frame_time
    assert ft is not None
    nframes = max(len(t) for t in doc.tracks)
    r = fps * ft  # new frames per old frame
    dur = (nframes - 1) * ft
    _too_many(
        (dur * fps + 2) * max(1, len(doc.tracks)),
        f"fps {fps:g} over {len(doc.tracks)} joints of {dur:g} s",
    )
    fr = Fraction(r).limit_denominator(12)
    if fr > 0 and abs(float(fr) - r) <= 1e-4 * r:
        p, q = fr.numerator, fr.denominator
        new_ft = ft * q / p
        n = int(math.floor((nframes - 1) * p / q + 1e-9)) + 1
        times: np.ndarray = (np.arange(n) * q / p) * ft
    else:
        new_ft = 1.0 / fps
        n = int(math.floor(dur / new_ft + 1e-9)) + 1
        times = np.arange(n) * new_ft
    return times, new_ft


def resample(
    doc: Document,
    fps: float,
    *,
    method: str | None = None,
    by: str = "time",
    names: Sequence[str] | None = None,
    keep_keys: bool = True,
    uniform: bool | None = None,
    progress: Progress | None = None,
    clip: str | None = None,
) -> tuple[Document, list[ResampledTrack]]:
    """A copy of ``doc`` with the selected channels (all by default) resampled at ``fps``.

    ``uniform`` (default: when ``doc`` is a BVH) puts every track and the position channels on
    one evenly spaced frame grid, as BVH needs; then ``by`` must be ``"time"``. ``clip``
    resamples only that clip's channels (see the module docs: translations and scales too).
    Returns the new document and, per resampled rotation track, ``(name, keys before, keys
    after, "rotation", clip)``; :func:`resample_to` reports the other paths too.
    ``progress`` is called once per track done.

    Raises
    ------
    InvalidArgumentError
        A bad ``fps``, ``by``, ``names`` or ``clip``, or more than :data:`MAX_SAMPLES` samples.
    FormatError
        A uniform grid asked of a document that has no frame time, or with ``by="angle"``.
    """
    paths.require_document(doc, "slerp.keyframes.resample")
    new, report, _ = _resample(
        doc,
        fps,
        method=method,
        by=by,
        names=names,
        keep_keys=keep_keys,
        uniform=uniform,
        progress=progress,
        clip=clip,
    )
    return new, report


def _frames(fmt: str) -> bool:
    """Whether format ``fmt`` holds samples on one frame grid (BVH; False for a document made
    in memory)."""
    row = formats.find(fmt)
    return row is not None and row.uniform_frames


def _resample(
    doc: Document,
    fps: float,
    *,
    method: str | None = None,
    by: str = "time",
    names: Sequence[str] | None = None,
    keep_keys: bool = True,
    uniform: bool | None = None,
    progress: Progress | None = None,
    clip: str | None = None,
) -> tuple[Document, list[ResampledTrack], list[ResampledTrack]]:
    fps = _check_fps(fps)
    chosen = select_channels(doc, names, clip)
    if uniform is None:
        uniform = _frames(doc.format)
    report: list[ResampledTrack] = []
    if uniform:
        if by != "time":
            raise FormatError(
                "a frame-rate grid (BVH) is uniform in time; --by angle needs a format with key "
                "times (glTF, CSV, JSON)"
            )
        if doc.frame_time is None:
            raise FormatError("a uniform resample needs a document with a frame time (BVH)")
        times, new_ft = _bvh_grid(doc, fps)
        new_tracks = []
        for t in doc.tracks:
            m = method if t in chosen else None
            nt = _resample_track(t, times, m)
            new_tracks.append(nt)
            if t in chosen:
                report.append(
                    ResampledTrack(t.name, len(t), len(nt), "rotation", clip_name(doc, t))
                )
            if progress:
                progress()
        pos = []
        vrep = []
        for p in doc.positions:
            vals = np.stack(
                [np.interp(times, p.times, p.values[:, k]) for k in range(p.values.shape[1])],
                axis=1,
            )
            pos.append(dataclasses.replace(p, times=times, values=vals))
            vrep.append(
                ResampledTrack(p.name, len(p.times), len(times), "translation", clip_name(doc, p))
            )
        new = dataclasses.replace(doc, tracks=new_tracks, positions=pos, frame_time=new_ft)
        return new, report, vrep
    vchosen = _vectors_of(doc, names, clip)
    _too_many(
        sum(_grid_count(t, fps) + (len(t) if keep_keys else 0) for t in chosen if len(t) > 1)
        + sum(_grid_count(v, fps) + (len(v) if keep_keys else 0) for v in vchosen if len(v) > 1),
        f"fps {fps:g} over {len(chosen) + len(vchosen)} channel(s)",
    )
    new_tracks = []
    for t in doc.tracks:
        if t in chosen and len(t) > 1:
            ts = resample_times(t, fps, by=by, keep_keys=keep_keys, method=method)
            nt = _resample_track(t, ts, method)
            report.append(ResampledTrack(t.name, len(t), len(nt), "rotation", clip_name(doc, t)))
            new_tracks.append(nt)
        else:
            if t in chosen:
                report.append(ResampledTrack(t.name, len(t), len(t), "rotation", clip_name(doc, t)))
            new_tracks.append(t)
        if progress:
            progress()
    new_vectors = []
    vrep = []
    for v in doc.vectors:
        if v in vchosen and len(v) > 1:
            nv = _resample_vector(v, _time_grid(v.times, fps, keep_keys))
        else:
            nv = v
        if v in vchosen:
            vrep.append(ResampledTrack(v.name, len(v), len(nv), v.path, clip_name(doc, v)))
        new_vectors.append(nv)
    new_positions = []
    for p in doc.positions:  # a BVH's, written to another format: each on its own grid
        if _picked(doc, p, names, clip) and len(p.times) > 1:
            ts = _time_grid(p.times, fps, keep_keys)
            vals = np.stack([np.interp(ts, p.times, col) for col in p.values.T], axis=1)
            vrep.append(
                ResampledTrack(p.name, len(p.times), len(ts), "translation", clip_name(doc, p))
            )
            p = dataclasses.replace(p, times=ts, values=vals)
        new_positions.append(p)
    new = dataclasses.replace(doc, tracks=new_tracks, vectors=new_vectors, positions=new_positions)
    return new, report, vrep


def _picked(doc: Document, p: Any, names: Sequence[str] | None, clip: str | None) -> bool:
    """Whether ``names`` and ``clip`` pick a BVH position channel (named as its joint)."""
    if clip is not None and clip_name(doc, p) != clip:
        return False
    return not names or any(p.name == n or fnmatch.fnmatchcase(p.name, n) for n in names)


@dataclasses.dataclass
class ResampleResult:
    """What :func:`resample_to` did: the files written, one row per resampled rotation track
    (``tracks``) and per other channel (``vectors``: translations and scales, BVH position
    channels), and :meth:`clips`, the rows summed per clip."""

    document: Document
    files: list[Path]
    tracks: list[ResampledTrack]
    format: str
    vectors: list[ResampledTrack] = dataclasses.field(default_factory=list)

    def clips(self) -> list[dict[str, Any]]:
        """Per clip (in order): its name, the channels resampled per path, keys before and
        after (all paths)."""
        out: dict[str | None, dict[str, Any]] = {}
        for r in [*self.tracks, *self.vectors]:
            c = out.setdefault(
                r.clip,
                {
                    "name": r.clip,
                    "rotation": 0,
                    "translation": 0,
                    "scale": 0,
                    "keys_before": 0,
                    "keys_after": 0,
                },
            )
            c[r.path] += 1
            c["keys_before"] += r.keys_before
            c["keys_after"] += r.keys_after
        return list(out.values())


def resample_to(
    path: Any,
    doc: Document,
    fps: float,
    *,
    format: str | None = None,
    method: str | None = None,
    by: str = "time",
    keep_keys: bool | None = None,
    names: Sequence[str] | None = None,
    in_place: bool = False,
    progress: Progress | None = None,
    clip: str | None = None,
    bvh_unit: Any = "cm",
) -> ResampleResult:
    """Resample ``doc`` at ``fps`` (:func:`resample`: whole clips, every channel path, or the
    ``clip`` named) and write it to ``path``, atomically.

    ``bvh_unit``: the length unit of a BVH, input or output, where the other side is in
    metres (:func:`slerp.io.write`'s; default ``"cm"``).

    The output format (from ``path``'s extension unless ``format`` says) decides the grid: a
    BVH output puts every track on one frame grid (from a BVH, the file's own, see the module
    docs; from another format, each track's grid from its first key, without its keys).
    ``keep_keys`` defaults to True for keyframed inputs (glTF, CSV, JSON) and False for BVH
    input, whose frames are samples. In the input's own format the other tracks are written
    back as they were; in another format only the selected tracks are written. ``path`` must
    not be one of ``doc``'s files unless ``in_place`` (:func:`slerp.io.paths.check_output`).
    """
    out = paths.check_output(path, doc, in_place=in_place)
    fmt = formats.for_path(out, format).name
    chosen = select_channels(doc, names, clip)
    uniform = _frames(fmt)  # the output holds one frame grid (BVH)
    framed = _frames(doc.format)  # the input's frames are samples on one grid
    if keep_keys is None:
        keep_keys = not framed
    if uniform and not framed:
        keep_keys = False
    new, report, vrep = _resample(
        doc,
        fps,
        method=method,
        by=by,
        names=names,
        keep_keys=keep_keys,
        uniform=uniform and framed,
        progress=progress,
        clip=clip,
    )
    subset = _subset(doc, new, fmt, chosen)
    if by_clips(doc, fmt, names):
        subset = None  # the whole clips (or the one named), on the skeleton
    warn_not_carried(new, fmt, subset, clip)
    one_clip = clip if by_clips(doc, fmt, None) else None  # the clip the output holds
    files = write(out, new, format=fmt, tracks=subset, clip=one_clip, bvh_unit=bvh_unit)
    return ResampleResult(new, files, report, fmt, vrep)
