"""Simplification: fewer keys within a tolerance, with a true bound.

**Simplify.** Keyframe reduction with a true bound: the fewest keys the search finds such that
the chosen method, re-interpolating the kept keys, stays within ``tolerance`` (rotation angle,
:func:`slerp.angle_between`; :func:`slerp.parse_tolerance`: a bare number is degrees) of the
track *at every reference frame*. First and last keys are always kept. The reference frames
are the track's keys when its own curve between keys is the chosen method's between the same
keys (slerp, nlerp or step declared and chosen), or when the keys are samples (BVH frames).
Otherwise — a glTF cubic spline, a squad track, a slerp track simplified to squad — the curve
between keys matters too: the keys and :data:`DENSE_SAMPLES` evenly spaced samples of the
track's own curve in every key interval are the reference, the kept keys are chosen among
them (so the result can have more keys than the input), and the error is measured again on a
grid :data:`DENSE_CHECK` times finer; where that grid finds the bound broken, its frames (and
the midpoints beside them) join the reference and the search runs again, up to
:data:`DENSE_LIMIT` reference frames per key interval; then the error's peaks are sampled
:data:`PROBES` times more finely still, and a probe over the bound goes the same way. A step,
which jumps at each key, is measured just before each jump instead
(``simplify_keys(..., held=True)``).

The search is the core's (``slerp_core::reduce::reduce_angles``: the one reduction engine
of the object-space mode too, with a per-track angle metric), on the reference frames:

* slerp, nlerp, step — whose segments depend on their two end keys only — start from the
  greedy choice: from each kept key, the farthest key whose segment stays within the bound at
  every frame it spans (exponential then binary search, each candidate segment checked on all
  its frames).
* squad and Bézier — whose controls use the neighbouring keys — start from the end keys.

Then, until no reference frame is over the bound, in every key interval still violating it
its worst frame becomes a key (Douglas–Peucker, all intervals at once), the whole track
evaluated again after each round; then a removal pass drops every kept key whose removal keeps
the bound (checked on the frames that the removal can affect, with the method's own
neighbourhood: one key each side for slerp, nlerp and step, two for squad and Bézier); then
the whole track is evaluated again at every reference frame, and if any frame exceeds the
bound the insertion resumes. Every evaluation is :class:`slerp.Track`'s own code over the kept
keys (squad's and Bézier's controls from the kept neighbours), so the core measures what the
track written plays. Finally the result is measured at every check frame; where rounding
(:func:`simplify_to`: the output format's storage, float32 or normalised integers, measured
on the encoded file read back) pushed a track over, that track is simplified again with the
tolerance tightened by the excess (at most :data:`ATTEMPTS` times). The reported error is
that final measurement.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from slerp import _core
from slerp.algebra import angle_between
from slerp.errors import InvalidArgumentError
from slerp.io import (
    Document,
    FormatError,
    RotationTrack,
    encode,
    formats,
    paths,
    read,
    transaction,
)
from slerp.keyframes.selection import Progress, _subset, select
from slerp.options import SIMPLIFY_METHODS
from slerp.tolerance import Tolerance, ToleranceLike, parse_tolerance
from slerp.track import Track

__all__ = [
    "ATTEMPTS",
    "DENSE_CHECK",
    "DENSE_LIMIT",
    "DENSE_SAMPLES",
    "PROBES",
    "SimplifiedTrack",
    "SimplifyResult",
    "simplify",
    "simplify_keys",
    "simplify_to",
    "output_refusal",
]

#: Samples of the track's own curve inside each key interval, when the curve between keys is
#: part of what simplify must keep (see the module docs).
DENSE_SAMPLES = 15
#: How much finer than the reference the grid on which such a track's error is measured is.
DENSE_CHECK = 8
#: How much more finely than the check frames the error's peaks are probed (see
#: :data:`DENSE_CHECK`), for a track measured between its keys.
PROBES = 8
#: The most reference frames such a track gets per key interval, as simplify refines them.
DENSE_LIMIT = 1024
#: How many times simplify tightens a track's tolerance by the excess that rounding added.
ATTEMPTS = 4

#: The methods whose segments depend on their two end keys only (a track declaring one of them
#: is its keys: nothing between them to sample).
_LOCAL = ("slerp", "nlerp", "step")


class SimplifiedTrack(NamedTuple):
    """One row of :func:`simplify`'s report: ``max_error`` in radians, measured at every
    check frame (see the module docs)."""

    name: str
    keys_before: int
    keys_after: int
    max_error: float


def _angle_tolerance(tolerance: Any) -> float:
    tol = parse_tolerance(tolerance)
    if tol.kind != "angle":
        raise InvalidArgumentError(
            f"tolerance {tol.text or tol.value!r} is a length; simplify bounds the rotation "
            f"angle of each track: give an angle such as 0.1deg or 0.002rad (a bare number is "
            f"degrees)"
        )
    return tol.radians


def _check_method(method: str) -> None:
    if method not in SIMPLIFY_METHODS:
        raise InvalidArgumentError(
            f"method must be one of {list(SIMPLIFY_METHODS)}, got {method!r}"
        )


def simplify_keys(
    times: Any,
    rotations: Any,
    tolerance: ToleranceLike,
    method: str = "slerp",
    *,
    held: bool = False,
    max_rounds: int = 64,
) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the keys to keep, and the error at every original key (radians).

    ``rotations`` are the track's values at ``times`` (its keys); the bound
    ``angle(interpolated, original) <= tolerance`` is enforced at every one of them, the kept
    keys played by :class:`slerp.Track` with ``method`` (the search is the core's: see the
    module docs). First and last keys are always kept; a track of at most two keys keeps them.
    Where two neighbouring frames are already further apart than the bound, no choice of
    keys can hold it there: the error returned says so (it exceeds ``tolerance``).

    Parameters
    ----------
    times : array_like, shape (N,)
        Strictly increasing.
    rotations : array_like, shape (N, 4)
        Unit quaternions (x, y, z, w).
    tolerance : str, float or Tolerance
        An angle for :func:`slerp.parse_tolerance`: ``"0.1deg"``, ``"0.002rad"``, or a number
        of **degrees**.
    method : str
        One of :data:`slerp.options.SIMPLIFY_METHODS`.
    held : bool
        Step only: the frames are samples of a continuous curve, so a step, which holds each
        key up to the next, must also be within the bound of the frame at the next kept key's
        time, just before it jumps; the error returned then includes that.
    max_rounds : int
        Removal passes at most: after each, the whole track is measured again and, where it
        is over, keys are inserted again; after the last, the keys of the insertion are kept.

    Returns
    -------
    (ndarray of int, ndarray of float)
        The indices kept, increasing, and the error at every key of the input (radians).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> from slerp.keyframes import simplify_keys
    >>> t = np.linspace(0, 1, 11)
    >>> q = slerp.from_axis_angle([0, 0, 1], np.radians(90 * t))   # one turn at even speed
    >>> keep, err = simplify_keys(t, q, "0.01deg")
    >>> keep.tolist(), bool(err.max() < 1e-9)
    ([0, 10], True)
    >>> bent = slerp.multiply(q, slerp.from_axis_angle([1, 0, 0], np.radians(5 * t**2)))
    >>> keep, err = simplify_keys(t, bent, "0.1deg", "squad")
    >>> len(keep) < 11, bool(err.max() <= np.radians(0.1))
    (True, True)
    """
    tol = _angle_tolerance(tolerance)
    _check_method(method)
    if held and method != "step":
        raise InvalidArgumentError(f"held applies to method 'step' only, not {method!r}")
    if isinstance(max_rounds, bool) or not isinstance(max_rounds, int) or max_rounds < 1:
        raise InvalidArgumentError(f"max_rounds must be an int >= 1, got {max_rounds!r}")
    t = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
    q = np.ascontiguousarray(rotations, dtype=np.float64)
    if q.size == 0:
        q = q.reshape(0, 4)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) != len(t):
        raise InvalidArgumentError(
            f"rotations must have shape ({len(t)}, 4), one per time, got {q.shape}"
        )
    keep, err, _ = _core.reduce_angles(t, q, tol, method, held, max_rounds)
    return np.asarray(keep, dtype=np.intp), np.asarray(err)


@dataclasses.dataclass
class _Reference:
    """Where one track is simplified from (``times``, ``rotations``: the frames the kept keys
    are chosen among) and measured at (``check_times``, ``check_rotations``). With a
    ``curve`` (the track's own, when it matters between keys), the check frames are the
    reference subdivided :data:`DENSE_CHECK` times plus the ``probes`` that :meth:`probe`
    placed around the error's peaks, and :meth:`refine` adds reference frames."""

    times: np.ndarray
    rotations: np.ndarray
    check_times: np.ndarray
    check_rotations: np.ndarray
    curve: Track | None = None
    limit: int = 0
    probes: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))

    def _checks(self) -> None:
        assert self.curve is not None
        self.check_times = np.union1d(_subdivide(self.times, DENSE_CHECK), self.probes)
        self.check_rotations = self.curve(self.check_times)

    def refine(self, bad: np.ndarray) -> bool:
        """Add the check frames ``bad`` (a mask) to the reference, and the midpoints of the
        check intervals on both sides of each (so that a frame is added even where ``bad``
        ones are reference frames already: a step held up to the next key). False when
        nothing is added, or when that would pass ``limit``."""
        assert self.curve is not None
        c = self.check_times
        i = np.nonzero(bad)[0]
        mids = [
            (c[i[i > 0]] + c[i[i > 0] - 1]) / 2,
            (c[i[i < len(c) - 1]] + c[i[i < len(c) - 1] + 1]) / 2,
        ]
        times = np.union1d(self.times, np.concatenate([c[i], *mids]))
        if len(times) > self.limit or len(times) == len(self.times):
            return False
        self.times, self.rotations = times, self.curve(times)
        self._checks()
        return True

    def probe(self, err: np.ndarray, target: float) -> bool:
        """Sample the curve :data:`PROBES` times more finely around every local maximum of
        ``err`` (the error at the check frames) above half of ``target``, and add those
        samples to the check frames: the sampled maximum then differs from the curve's own
        by a few parts in 10⁵ rather than 10². False when there is nothing to probe."""
        c = self.check_times
        if len(c) < 3:
            return False
        mid = err[1:-1]
        peak = np.nonzero((mid >= err[:-2]) & (mid >= err[2:]) & (mid > target / 2))[0] + 1
        if not len(peak):
            return False
        u = np.arange(1, 2 * PROBES) / (2 * PROBES)
        at = c[peak - 1, None] + u[None, :] * (c[peak + 1] - c[peak - 1])[:, None]
        probes = np.union1d(self.probes, at.reshape(-1))
        if len(probes) == len(self.probes):
            return False
        self.probes = probes
        self._checks()
        return True


def _subdivide(times: np.ndarray, parts: int) -> np.ndarray:
    """``times`` with ``parts - 1`` evenly spaced times inserted in each interval."""
    u = np.arange(parts) / parts
    inner = times[:-1, None] + u[None, :] * np.diff(times)[:, None]
    return np.append(inner.reshape(-1), times[-1])


def _reference(t: RotationTrack, method: str, samples: bool) -> _Reference:
    """The keys alone when they say everything (``samples``: the keys are samples, BVH frames;
    or the track declares the chosen local method); otherwise the keys and dense samples of
    the track's own curve, checked on a finer grid (see the module docs)."""
    if samples or len(t) < 2 or (t.method == method and method in _LOCAL):
        return _Reference(t.times, t.rotations, t.times, t.rotations)
    curve = t.to_track(extrapolate="clamp")
    ref_t = _subdivide(t.times, DENSE_SAMPLES + 1)
    chk_t = _subdivide(ref_t, DENSE_CHECK)
    limit = (len(t) - 1) * DENSE_LIMIT + 1
    return _Reference(ref_t, curve(ref_t), chk_t, curve(chk_t), curve, limit)


def _errors_of(track: RotationTrack, method: str, ref: _Reference) -> np.ndarray:
    """The angle between ``track`` played with ``method`` and each check frame. Against a
    continuous curve, a step track is also measured just before each frame (where it still
    holds the previous key)."""
    tr = track.to_track(method=method if len(track) > 1 else None)
    err = np.asarray(angle_between(tr(ref.check_times), ref.check_rotations))
    if method == "step" and ref.curve is not None:
        before = tr(np.nextafter(ref.check_times, -np.inf))
        err = np.maximum(err, np.asarray(angle_between(before, ref.check_rotations)))
    return err


def _measured(track: RotationTrack, method: str, ref: _Reference) -> float:
    """The largest angle between ``track`` played with ``method`` and the check frames."""
    return float(np.max(_errors_of(track, method, ref)))


def _simplify_one(t: RotationTrack, ref: _Reference, target: float, method: str) -> RotationTrack:
    """``t`` reduced to the reference frames :func:`simplify_keys` keeps within ``target``;
    for a track measured between its keys, the check frames over ``target`` are added to the
    reference and the search runs again, until none is (or the reference is full); once none
    is, the error's peaks are probed more finely, and any probe over ``target`` goes on the
    same way."""
    goal = Tolerance(target, "angle")
    held = method == "step" and ref.curve is not None
    while True:
        keep, _ = simplify_keys(ref.times, ref.rotations, goal, method, held=held)
        nt = t.with_keys(ref.times[keep], ref.rotations[keep], method)
        if ref.curve is None:
            return nt
        err = _errors_of(nt, method, ref)
        # a step's error peaks at its jumps, which the held measure finds: no probing
        if not (err > target).any() and not held and ref.probe(err, target):
            err = _errors_of(nt, method, ref)
        bad = err > target
        if not bad.any() or not ref.refine(bad):
            return nt


def _simplify_tracks(
    doc: Document,
    tol: float,
    method: str,
    chosen: list[RotationTrack],
    measure: Callable[[Document], dict[str, float]],
    progress: Progress | None,
    refs: dict[str, _Reference],
) -> tuple[Document, list[SimplifiedTrack], dict[str, float]]:
    """Simplify the ``chosen`` tracks of ``doc``; measure the result (``measure``: track name
    → error); tighten the tolerance of each track over the bound by its excess and simplify it
    again, up to :data:`ATTEMPTS` times."""
    target = {t.name: tol for t in chosen}
    done: dict[str, RotationTrack] = {}
    todo = list(chosen)
    measured: dict[str, float] = {}
    for attempt in range(ATTEMPTS):
        for t in todo:
            done[t.name] = _simplify_one(t, refs[t.name], target[t.name], method)
            if progress and attempt == 0:
                progress()
        new = dataclasses.replace(doc, tracks=[done.get(t.name, t) for t in doc.tracks])
        measured = measure(new)
        todo = [t for t in chosen if measured[t.name] > tol]
        if not todo:
            rows = [
                SimplifiedTrack(t.name, len(t), len(done[t.name]), measured[t.name]) for t in chosen
            ]
            return new, rows, measured
        for t in todo:
            target[t.name] = max(0.0, target[t.name] - (measured[t.name] - tol) - 1e-9)
    worst = max(todo, key=lambda t: measured[t.name])
    raise FormatError(
        f"track {worst.name!r}: the error stays at {math.degrees(measured[worst.name]):.6g}°, "
        f"above the tolerance {math.degrees(tol):.6g}°, after {ATTEMPTS} attempts (the output's "
        f"rounding, or a curve between keys that {method} cannot follow this closely)"
    )


def simplify(
    doc: Document,
    tolerance: ToleranceLike,
    *,
    method: str = "slerp",
    names: Sequence[str] | None = None,
    progress: Progress | None = None,
) -> tuple[Document, list[SimplifiedTrack]]:
    """A copy of ``doc`` with the selected tracks (all by default) reduced to the keys
    :func:`simplify_keys` keeps, declaring ``method``.

    Parameters
    ----------
    doc : Document
    tolerance : str, float or Tolerance
        The largest rotation angle allowed between the result and the track, for
        :func:`slerp.parse_tolerance`: ``"0.1deg"``, ``"0.002rad"``, or a number of
        **degrees** (``0.1`` is a tenth of a degree).
    method : str
        One of :data:`slerp.options.SIMPLIFY_METHODS`: how the kept keys will be played.
    names : list of str, optional
        The tracks to simplify (names or globs, :func:`select`); the others are kept.
    progress : callable, optional
        Called once per track done.

    Returns
    -------
    (Document, list of SimplifiedTrack)
        The new document and, per track, ``(name, keys before, keys after, largest error in
        radians)``, the error measured at every check frame (the keys, and between them for a
        track whose curve between keys is not the method's: see the module docs).
    """
    paths.require_document(doc, "slerp.keyframes.simplify")
    tol = _angle_tolerance(tolerance)
    _check_method(method)
    chosen = select(doc, names)
    refs = {t.name: _reference(t, method, doc.frame_time is not None) for t in chosen}

    def measure(new: Document) -> dict[str, float]:
        by = {t.name: t for t in new.tracks}
        return {t.name: _measured(by[t.name], method, refs[t.name]) for t in chosen}

    new, rows, _ = _simplify_tracks(doc, tol, method, chosen, measure, progress, refs)
    return new, rows


@dataclasses.dataclass
class SimplifyResult:
    """What :func:`simplify_to` did: the document written, the files, one row per track (the
    errors measured on the written file, read back), the tolerance (radians), the method."""

    document: Document
    files: list[Path]
    tracks: list[SimplifiedTrack]
    tolerance: float
    method: str
    format: str

    @property
    def max_error(self) -> float:
        """The largest error of all tracks (radians)."""
        return max((r.max_error for r in self.tracks), default=0.0)


def _scratch_read(files: list[tuple[Path, bytes]], out: Path, fmt: str) -> Document:
    """Write ``files`` (what :func:`slerp.io.encode` returned for ``out``) to a scratch folder
    and read ``out`` back from there."""
    base = paths.resolve(out).parent
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for p, data in files:
            rel = paths.resolve(p).relative_to(base)
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_bytes(data)
        return read(root / out.name, format=fmt)


def _measure_encoded(
    files: list[tuple[Path, bytes]],
    out: Path,
    fmt: str,
    method: str,
    chosen: list[RotationTrack],
    refs: dict[str, _Reference],
) -> dict[str, float]:
    """Largest error of each simplified track measured on the encoded output itself: the files
    are written to a scratch folder, read back, and interpolated with ``method`` at every check
    frame."""
    res = {}
    by = {t.name: t for t in _scratch_read(files, out, fmt).tracks}
    for t in chosen:
        b = by.get(t.name)
        if b is None:  # pragma: no cover - the writers keep names
            raise AssertionError(f"track {t.name!r} is missing from the written file")
        res[t.name] = _measured(b, method, refs[t.name])
    return res


def output_refusal(dst: formats.Format, method: str = "slerp") -> str | None:
    """Why simplified keys of ``method`` cannot be written as the format ``dst`` (whatever
    the document), or None: :func:`simplify_to` refuses such an output before it reads a
    track, and a folder run refuses it once, before any file is read.

    >>> from slerp.io import formats
    >>> output_refusal(formats.get("glb")) is None, output_refusal(formats.get("bvh"))[:19]
    (True, 'BVH stores one fram')
    """
    if dst.uniform_frames:
        return (
            f"{dst.title} stores one frame every frame time, so it cannot hold simplified keys; "
            "write glTF, CSV or JSON (-o out.glb / out.csv / out.json)"
        )
    if dst.shared_times:
        return (
            f"{dst.name} holds a clip sampled at every key time, so it cannot hold simplified "
            "keys; write json-clip, glTF, CSV or JSON"
        )
    if dst.method_recorded and method not in dst.interpolations:
        return (
            f"{dst.title} has no {method} interpolation (it records "
            f"{', '.join(dst.interpolations)}); use --method slerp, or write JSON, which "
            f"records the method"
        )
    return None


def simplify_to(
    path: Any,
    doc: Document,
    tolerance: ToleranceLike,
    *,
    format: str | None = None,
    method: str = "slerp",
    names: Sequence[str] | None = None,
    in_place: bool = False,
    progress: Progress | None = None,
    bvh_unit: Any = "cm",
) -> SimplifyResult:
    """Simplify ``doc`` (:func:`simplify`) and write it to ``path``, atomically, with the bound
    measured on the written file itself (``bvh_unit``: a BVH input's length unit where the
    output is in metres, :func:`slerp.io.write`'s).

    The output is encoded (in its format, from ``path``'s extension unless ``format`` says),
    read back from a scratch folder and measured at every check frame; where the format's
    storage (float32, normalised integers) pushed a track over the tolerance, that track is
    simplified again with the tolerance tightened by the excess. In the input's own format the
    other tracks are written back as they were; in another format only the selected ones.

    Raises
    ------
    FormatError
        The format cannot hold the result (BVH stores a frame every frame time; glTF has only
        LINEAR = slerp and STEP = step), or its rounding keeps a track above the tolerance.
    InvalidArgumentError
        A bad tolerance, method or name, or ``path`` is one of ``doc``'s files and not
        ``in_place``.
    """
    tol = _angle_tolerance(tolerance)
    _check_method(method)
    out = paths.check_output(path, doc, in_place=in_place)
    dst = formats.for_path(out, format)
    fmt = dst.name
    why = output_refusal(dst, method)
    if why is not None:
        raise FormatError(why)
    chosen = select(doc, names)
    refs = {t.name: _reference(t, method, doc.frame_time is not None) for t in chosen}
    encoded: list[tuple[Path, bytes]] = []

    def measure(new: Document) -> dict[str, float]:
        encoded[:] = encode(
            out, new, format=fmt, tracks=_subset(doc, new, fmt, chosen), bvh_unit=bvh_unit
        )
        return _measure_encoded(encoded, out, fmt, method, chosen, refs)

    new, rows, _ = _simplify_tracks(doc, tol, method, chosen, measure, progress, refs)
    # the bytes measured last are those of ``new``: they are written, not encoded again
    with transaction() as tx:
        for k, (p, data) in enumerate(encoded):
            if k:  # a companion (a .bin) may live in a sub-folder of the output's
                p.parent.mkdir(parents=True, exist_ok=True)
            tx.add(p, data)
    return SimplifyResult(new, tx.written, rows, tol, method, fmt)
