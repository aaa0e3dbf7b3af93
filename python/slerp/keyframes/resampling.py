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
the old ones. At most :data:`MAX_SAMPLES` samples are made in one call; more is an
:class:`~slerp.errors.InvalidArgumentError` naming the limit.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from slerp.errors import InvalidArgumentError
from slerp.io import Document, FormatError, RotationTrack, format_of, paths, write
from slerp.keyframes.selection import Progress, _subset, select
from slerp.options import SAMPLE_BY
from slerp.track import Track

__all__ = [
    "MAX_SAMPLES",
    "ResampleResult",
    "ResampledTrack",
    "resample",
    "resample_times",
    "resample_to",
]

#: The most samples one :func:`resample` call makes (over all its tracks): 10 million samples
#: are 400 MB of float64 keys and times.
MAX_SAMPLES = 10_000_000


class ResampledTrack(NamedTuple):
    """One row of :func:`resample`'s report."""

    name: str
    keys_before: int
    keys_after: int


def _check_fps(fps: Any) -> float:
    ok = isinstance(fps, (int, float, np.floating, np.integer)) and not isinstance(fps, bool)
    if not (ok and math.isfinite(fps) and fps > 0):
        raise InvalidArgumentError(f"fps must be a positive number, got {fps!r}")
    return float(fps)


def _too_many(count: float, what: str) -> None:
    if not (math.isfinite(count) and count <= MAX_SAMPLES):
        raise InvalidArgumentError(
            f"{what} gives {count:.3g} samples; the limit is {MAX_SAMPLES:,} samples "
            f"(slerp.keyframes.MAX_SAMPLES): use a lower fps or fewer tracks"
        )


def _grid_count(t: RotationTrack, fps: float) -> float:
    """How many samples the frame grid of ``t`` at ``fps`` has (before adding its keys)."""
    return (float(t.times[-1]) - float(t.times[0])) * fps + 2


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
    t0, t1 = float(t.times[0]), float(t.times[-1])
    n = int(math.floor((t1 - t0) * fps + 1e-9))
    grid = t0 + np.arange(n + 1) / fps
    snap = 1e-3 / fps
    if grid[-1] < t1 - snap:
        grid = np.append(grid, t1)
    else:
        grid[-1] = t1 if abs(grid[-1] - t1) <= snap else grid[-1]
    if by == "angle" and len(t) > 1:
        grid = _evaluator(t, method).sample(len(grid), by="angle")[0]
    if keep_keys:
        near = (
            np.abs(grid[:, None] - t.times[None, :]).min(axis=1) <= snap
            if len(grid) * len(t) < 4e6
            else _near(grid, t.times, snap)
        )
        grid = np.union1d(grid[~near], t.times)
    return grid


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
) -> tuple[Document, list[ResampledTrack]]:
    """A copy of ``doc`` with the selected tracks (all by default) resampled at ``fps``.

    ``uniform`` (default: when ``doc`` is a BVH) puts every track and the position channels on
    one evenly spaced frame grid, as BVH needs; then ``by`` must be ``"time"``. Returns the new
    document and, per resampled track, ``(name, keys before, keys after)``. ``progress`` is
    called once per track done.

    Raises
    ------
    InvalidArgumentError
        A bad ``fps``, ``by`` or ``names``, or more than :data:`MAX_SAMPLES` samples.
    FormatError
        A uniform grid asked of a document that has no frame time, or with ``by="angle"``.
    """
    fps = _check_fps(fps)
    chosen = select(doc, names)
    if uniform is None:
        uniform = doc.format == "bvh"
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
                report.append(ResampledTrack(t.name, len(t), len(nt)))
            if progress:
                progress()
        pos = []
        for p in doc.positions:
            vals = np.stack(
                [np.interp(times, p.times, p.values[:, k]) for k in range(p.values.shape[1])],
                axis=1,
            )
            pos.append(dataclasses.replace(p, times=times, values=vals, source=p.source))
        return dataclasses.replace(doc, tracks=new_tracks, positions=pos, frame_time=new_ft), report
    _too_many(
        sum(_grid_count(t, fps) + (len(t) if keep_keys else 0) for t in chosen if len(t) > 1),
        f"fps {fps:g} over {len(chosen)} track(s)",
    )
    new_tracks = []
    for t in doc.tracks:
        if t in chosen and len(t) > 1:
            ts = resample_times(t, fps, by=by, keep_keys=keep_keys, method=method)
            nt = _resample_track(t, ts, method)
            report.append(ResampledTrack(t.name, len(t), len(nt)))
            new_tracks.append(nt)
        else:
            if t in chosen:
                report.append(ResampledTrack(t.name, len(t), len(t)))
            new_tracks.append(t)
        if progress:
            progress()
    return dataclasses.replace(doc, tracks=new_tracks), report


@dataclasses.dataclass
class ResampleResult:
    """What :func:`resample_to` did: the files written and one row per resampled track."""

    document: Document
    files: list[Path]
    tracks: list[ResampledTrack]
    format: str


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
) -> ResampleResult:
    """Resample ``doc`` at ``fps`` (:func:`resample`) and write it to ``path``, atomically.

    The output format (from ``path``'s extension unless ``format`` says) decides the grid: a
    BVH output puts every track on one frame grid (from a BVH, the file's own, see the module
    docs; from another format, each track's grid from its first key, without its keys).
    ``keep_keys`` defaults to True for keyframed inputs (glTF, CSV, JSON) and False for BVH
    input, whose frames are samples. In the input's own format the other tracks are written
    back as they were; in another format only the selected tracks are written. ``path`` must
    not be one of ``doc``'s files unless ``in_place`` (:func:`slerp.io.paths.check_output`).
    """
    out = paths.check_output(path, doc, in_place=in_place)
    fmt = format_of(out, format)
    chosen = select(doc, names)
    uniform = fmt == "bvh"
    if keep_keys is None:
        keep_keys = doc.format != "bvh"
    if uniform and doc.format != "bvh":
        keep_keys = False
    new, report = resample(
        doc,
        fps,
        method=method,
        by=by,
        names=names,
        keep_keys=keep_keys,
        uniform=uniform and doc.format == "bvh",
        progress=progress,
    )
    files = write(out, new, format=fmt, tracks=_subset(doc, new, fmt, chosen))
    return ResampleResult(new, files, report, fmt)
