"""What the command line does, as functions: inspect, resample, simplify.

All interpolation, glTF's cubic splines included (method ``"cubicspline"``), goes through
:class:`slerp.Track` (one core call per array of query times).

**Resample.** A track is evaluated with the chosen method (default: the one it declares) at
``t₀ + k / fps`` for ``k = 0, 1, ...`` up to its last key, whose time is added when the grid
misses it. ``by="angle"`` spreads the same number of samples uniformly in swept angle instead
(:meth:`slerp.Track.sample`). With ``keep_keys`` (the default here, and the command line's
default for keyframed inputs — glTF, CSV, JSON — but not for BVH, whose frames are samples) the
original key times are samples too — so the result passes through every original key exactly
— and grid times nearer than a thousandth of a frame to a key are dropped in its favour. The
result declares ``"slerp"`` (glTF LINEAR), or ``"step"`` when resampled with step. A BVH has
one frame grid for all joints: every joint is resampled (joints not asked for with their
declared method), the position channels linearly, and when ``fps`` is a simple ratio p/q
(q ≤ 12) of the file's own rate to 0.01%, the ratio is taken as exact — the new frame time is
the file's × q/p — so that the file's rounding of its frame time (CMU's ``.0083333``) does not
shift the new frames off the old ones.

**Simplify.** Keyframe reduction with a true bound: the fewest keys the search finds such that
the chosen method, re-interpolating the kept keys, stays within ``tolerance`` (rotation angle,
:func:`slerp.angle_between`) of the track *at every original key time*. First and last keys
are always kept.

* slerp, nlerp, step — whose segments depend on their two end keys only — are reduced
  greedily: from each kept key, the farthest key whose segment stays within the bound at
  every frame it spans (exponential then binary search, each candidate segment checked on all
  its frames).
* squad and Bézier — whose controls use the neighbouring keys — by insertion: in every key
  interval still violating the bound, its worst frame becomes a key (Douglas–Peucker, all
  intervals at once), re-evaluating the whole track after each round.

Then a removal pass drops every kept key whose removal keeps the bound (checked on the frames
that the removal can affect, with the method's own neighbourhood: one key each side for
slerp, two for squad and Bézier); then the whole track is evaluated again at every original
frame through :class:`slerp.Track`, and if rounding made any frame exceed the bound the
insertion resumes. The reported error is that final global measurement.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
import re
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import numpy as np

from slerp.algebra import angle_between
from slerp.errors import InvalidArgumentError
from slerp.interp import nlerp as interp_nlerp
from slerp.interp import slerp as interp_slerp
from slerp.io._model import Document, FormatError, RotationTrack
from slerp.track import Track

__all__ = [
    "SIMPLIFY_METHODS",
    "TrackSummary",
    "parse_tolerance",
    "resample",
    "resample_times",
    "select",
    "simplify",
    "simplify_keys",
    "summarize",
]

SIMPLIFY_METHODS = ("slerp", "squad", "bezier", "nlerp", "step")
_NEIGHBOURS = {"slerp": 1, "nlerp": 1, "step": 1, "squad": 2, "bezier": 2}


def parse_tolerance(text: Any) -> float:
    """An angle in radians from ``"0.1deg"``, ``"0.1°"``, ``"0.002rad"`` or a plain number
    (degrees).

    >>> round(parse_tolerance("0.1deg"), 12), parse_tolerance("0.002rad"), parse_tolerance(1)
    (0.001745329252, 0.002, 0.017453292519943295)
    """
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        val, unit = float(text), "deg"
    else:
        m = re.fullmatch(r"\s*([-+]?[0-9.]+(?:[eE][-+]?\d+)?)\s*(deg|°|rad|)\s*", str(text))
        if not m:
            raise InvalidArgumentError(
                f"tolerance {text!r} is not an angle such as 0.1deg, 0.002rad or 0.1 (degrees)"
            )
        val, unit = float(m.group(1)), m.group(2) or "deg"
    if not math.isfinite(val) or val < 0:
        raise InvalidArgumentError(f"tolerance must be a finite angle >= 0, got {text!r}")
    return val if unit == "rad" else math.radians(val)


def select(doc: Document, patterns: list[str] | tuple[str, ...] | None) -> list[RotationTrack]:
    """The tracks whose name matches one of ``patterns`` (exact names or shell globs such as
    ``"Survey/*"``); all tracks when ``patterns`` is empty."""
    if not patterns:
        return list(doc.tracks)
    out = []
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


# --- inspect ------------------------------------------------------------------------------------


@dataclasses.dataclass
class TrackSummary:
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


# --- resample -----------------------------------------------------------------------------------


def _evaluator(t: RotationTrack, method: str | None) -> Track:
    return t.to_track(method=method, extrapolate="clamp")


def resample_times(
    t: RotationTrack,
    fps: float,
    *,
    by: str = "time",
    keep_keys: bool = True,
    method: str | None = None,
) -> np.ndarray:
    """The sample times :func:`resample` uses for one track (see the module docs)."""
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise InvalidArgumentError(f"fps must be a positive number, got {fps!r}")
    if by not in ("time", "angle"):
        raise InvalidArgumentError(f"by must be 'time' or 'angle', got {by!r}")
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


def _near(grid: np.ndarray, keys: np.ndarray, snap: float) -> np.ndarray:
    i = np.clip(np.searchsorted(keys, grid), 1, len(keys) - 1)
    return np.minimum(np.abs(grid - keys[i - 1]), np.abs(grid - keys[i])) <= snap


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
    fr = Fraction(r).limit_denominator(12)
    dur = (nframes - 1) * ft
    if fr > 0 and abs(float(fr) - r) <= 1e-4 * r:
        p, q = fr.numerator, fr.denominator
        new_ft = ft * q / p
        n = int(math.floor((nframes - 1) * p / q + 1e-9)) + 1
        times = (np.arange(n) * q / p) * ft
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
    names: list[str] | None = None,
    keep_keys: bool = True,
    uniform: bool | None = None,
    progress: Callable[[], None] | None = None,
) -> tuple[Document, list[tuple[str, int, int]]]:
    """A copy of ``doc`` with the selected tracks (all by default) resampled at ``fps``.

    ``uniform`` (default: when ``doc`` is a BVH) puts every track and the position channels on
    one evenly spaced frame grid, as BVH needs; then ``by`` must be ``"time"``. Returns the new
    document and, per resampled track, ``(name, keys before, keys after)``.
    """
    chosen = select(doc, names)
    if uniform is None:
        uniform = doc.format == "bvh"
    report = []
    if uniform:
        if by != "time":
            raise FormatError(
                "a frame-rate grid (BVH) is uniform in time; --by angle needs a format with key "
                "times (glTF, CSV, JSON)"
            )
        if doc.frame_time is None:
            raise FormatError("a uniform resample needs a document with a frame time (BVH)")
        times, new_ft = _bvh_grid(doc, float(fps))
        new_tracks = []
        for t in doc.tracks:
            m = method if t in chosen else None
            nt = _resample_track(t, times, m)
            new_tracks.append(nt)
            if t in chosen:
                report.append((t.name, len(t), len(nt)))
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
    new_tracks = []
    for t in doc.tracks:
        if t in chosen and len(t) > 1:
            ts = resample_times(t, float(fps), by=by, keep_keys=keep_keys, method=method)
            nt = _resample_track(t, ts, method)
            report.append((t.name, len(t), len(nt)))
            new_tracks.append(nt)
        else:
            if t in chosen:
                report.append((t.name, len(t), len(t)))
            new_tracks.append(t)
        if progress:
            progress()
    return dataclasses.replace(doc, tracks=new_tracks), report


# --- simplify -----------------------------------------------------------------------------------


def _errors(times, rotations, keep, method, at, ref) -> np.ndarray:
    tr = Track(times[keep], rotations[keep], method, extrapolate="clamp")
    return np.asarray(angle_between(tr(at), ref))


def simplify_keys(
    times: Any, rotations: Any, tolerance: float, method: str = "slerp", *, max_rounds: int = 64
) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the keys to keep, and the error at every original key (radians).

    ``rotations`` are the track's values at ``times`` (its keys); the bound
    ``angle(interpolated, original) <= tolerance`` is enforced at every one of them.
    """
    if method not in SIMPLIFY_METHODS:
        raise InvalidArgumentError(
            f"method must be one of {list(SIMPLIFY_METHODS)}, got {method!r}"
        )
    t = np.ascontiguousarray(times, dtype=np.float64)
    q = np.ascontiguousarray(rotations, dtype=np.float64)
    n = len(t)
    if n <= 2:
        return np.arange(n), np.zeros(n)
    keep = _greedy(t, q, tolerance, method) if method in _LOCAL else np.array([0, n - 1])
    for _ in range(max_rounds):
        keep = _insert(t, q, keep, tolerance, method)
        keep = _remove(t, q, keep, tolerance, method)
        err = _errors(t, q, keep, method, t, q)
        if err.max() <= tolerance:
            return keep, err
    raise AssertionError("simplify did not converge")  # pragma: no cover


_LOCAL = ("slerp", "nlerp", "step")


def _segment_ok(t, q, a: int, j: int, tol: float, method: str) -> bool:
    """Whether the keys a and j alone (a segment of a local method) are within ``tol`` of every
    frame strictly between them."""
    if j <= a + 1:
        return True
    mid = slice(a + 1, j)
    if method == "step":
        got = q[a]
    else:
        u = (t[mid] - t[a]) / (t[j] - t[a])
        f = interp_slerp if method == "slerp" else interp_nlerp
        got = f(q[a], q[j], u)
    return bool(np.max(angle_between(got, q[mid])) <= tol)


def _greedy(t, q, tol, method) -> np.ndarray:
    """For methods whose segments depend on their two keys only: from each kept key, the
    farthest next key (exponential, then binary search) whose segment is within the bound.
    Every accepted segment is checked; the search only picks which to check."""
    n = len(t)
    keep = [0]
    a = 0
    while a < n - 1:
        ok, s, bad = a + 1, 2, None
        while True:
            j = min(a + s, n - 1)
            if _segment_ok(t, q, a, j, tol, method):
                ok = j
                if j == n - 1:
                    break
                s *= 2
            else:
                bad = j
                break
        if bad is not None:
            lo, hi = ok, bad
            while hi - lo > 1:
                m = (lo + hi) // 2
                if _segment_ok(t, q, a, m, tol, method):
                    lo = m
                else:
                    hi = m
            ok = lo
        keep.append(ok)
        a = ok
    return np.array(keep)


def _insert(t, q, keep, tol, method) -> np.ndarray:
    n = len(t)
    while True:
        err = _errors(t, q, keep, method, t, q)
        bad = err > tol
        if not bad.any():
            return keep
        seg = np.clip(np.searchsorted(t[keep], t, side="right") - 1, 0, len(keep) - 2)
        idx = np.nonzero(bad)[0]
        order = np.lexsort((-err[idx], seg[idx]))
        s_sorted = seg[idx][order]
        first = np.concatenate([[True], s_sorted[1:] != s_sorted[:-1]])
        add = idx[order][first]
        new = np.union1d(keep, add)
        if len(new) == len(keep):  # pragma: no cover - a bad frame is never a kept key
            return keep
        keep = new
        if len(keep) == n:
            return keep


def _remove(t, q, keep, tol, method) -> np.ndarray:
    w = _NEIGHBOURS[method]
    keep = list(keep)
    i = 1
    while i < len(keep) - 1:
        lo = max(0, i - w - 1)
        hi = min(len(keep) - 1, i + w + 1)
        cand = keep[lo:i] + keep[i + 1 : hi + 1]
        a = keep[max(0, i - w)]
        b = keep[min(len(keep) - 1, i + w)]
        frames = np.arange(a, b + 1)
        err = _errors(t, q, np.array(cand), method, t[frames], q[frames])
        if err.max() <= tol:
            del keep[i]
        else:
            i += 1
    return np.array(keep)


def simplify(
    doc: Document,
    tolerance: float,
    *,
    method: str = "slerp",
    names: list[str] | None = None,
    progress: Callable[[], None] | None = None,
) -> tuple[Document, list[tuple[str, int, int, float]]]:
    """A copy of ``doc`` with the selected tracks (all by default) reduced to the keys
    :func:`simplify_keys` keeps, declaring ``method``. Returns the new document and, per
    track, ``(name, keys before, keys after, largest error in radians)``."""
    chosen = select(doc, names)
    out, report = [], []
    for t in doc.tracks:
        if t not in chosen:
            out.append(t)
            continue
        keep, err = simplify_keys(t.times, t.rotations, tolerance, method)
        nt = t.with_keys(t.times[keep], t.rotations[keep], method)
        out.append(nt)
        report.append((t.name, len(t), len(keep), float(err.max()) if len(err) else 0.0))
        if progress:
            progress()
    return dataclasses.replace(doc, tracks=out), report
