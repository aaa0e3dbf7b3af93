"""The channels of a file, as every format's reader makes them: :class:`RotationTrack`,
:class:`VectorTrack` (glTF translations and scales, the clip tables' too), :class:`PositionTrack`
(BVH position channels), and the exceptions. (glTF's cubic spline is evaluated by
:class:`slerp.Track`, method ``"cubicspline"``.)

A track's ``rotations`` are unit quaternions (x, y, z, w) in float64, *normalised on read*:
glTF sample files carry keys up to ~2e-4 off unit length, and slerp's interpolators accept
only keys within 1e-6. How many keys were off (by more than 1e-6) is kept in
``non_unit_keys`` and the largest ``|‖q‖ − 1|`` in ``max_norm_error``; keys off by more than
:data:`UNIT_ERROR` (the glTF validator's threshold for quaternions, "slightly greater than the
maximum error from signed 8-bit quantization") are an error, not a rounding.

What a reader records beside the keys, as named, typed fields (the contract between a format's
reader and its writer, and with :mod:`slerp.io._clips` / :func:`slerp.io.with_clips`):

* ``joint`` — the skeleton joint the channel animates (``None``: unknown; CSV / JSON tracks,
  tracks made by hand);
* ``origin`` — where the channel lives in the file it was read from: an :class:`Origin`
  subclass of its format family (:class:`slerp.io._gltf_read.GltfChannel`,
  :class:`HierarchyJoint` for a BVH joint, :class:`slerp.io._table.TableRows`), whose ``file``
  is the parsed file (the document's ``source``); a writer reuses the place only for a track
  of the very file it writes from (:func:`origin_in`);
* ``as_read`` — the keys as read (:class:`Keys`), so that :attr:`RotationTrack.changed` tells
  a writer whether to write a track back as it was;
* ``storage`` (rotations) — how glTF stores the keys (:class:`Storage`: FLOAT or a normalised
  integer type), as read or as :func:`slerp.io.with_clips`'s ``quantize`` asks.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar, cast

import numpy as np

from slerp.errors import InvalidArgumentError, SlerpError
from slerp.options import METHODS, EulerSeq, Extrapolate, Method
from slerp.track import Track

__all__ = [
    "UNIT_ERROR",
    "FormatError",
    "FormatWarning",
    "HierarchyJoint",
    "Keys",
    "Origin",
    "PositionTrack",
    "RotationTrack",
    "Storage",
    "VectorTrack",
    "as_path",
    "normalise_keys",
    "origin_in",
    "unique_names",
]

#: Keys whose norm is further than this from 1 are rejected (glTF-Validator's quaternion
#: threshold); nearer ones are normalised and counted.
UNIT_ERROR = 0.00769
#: Keys further than this from unit length are counted in ``non_unit_keys``.
UNIT_COUNT = 1e-6

#: The methods a track may declare: the :class:`slerp.Track` methods (glTF's cubic spline
#: among them).
TRACK_METHODS = METHODS

#: glTF's FLOAT componentType (the storage of a track that asks for nothing else).
FLOAT = 5126


class FormatError(SlerpError):
    """A file that cannot be read (or a document that cannot be written) as its format says.

    The message says what and where in one line: ``"walk.bvh:190: frame 3 has 95 values, the
    hierarchy declares 96 channels"``, ``"Fox.glb: animations[0].samplers[3]: ..."``.
    ``path`` is the file, ``where`` the place in it (a line number, a JSON path) or ``None``,
    ``detail`` the message without its location.
    """

    def __init__(self, detail: str, path: Any = None, where: Any = None) -> None:
        loc = ""
        if path is not None:
            loc = str(path)
            if isinstance(where, int):
                loc += f":{where}"
            elif where:
                loc += f": {where}"
        elif where is not None:
            loc = f"line {where}" if isinstance(where, int) else str(where)
        super().__init__(f"{loc}: {detail}" if loc else detail)
        self.path = path
        self.where = where
        self.detail = detail
        self.arg = None
        self.index = None


class FormatWarning(UserWarning):
    """Something odd but readable in a file (e.g. a BVH frame count that disagrees with the
    rows present)."""


def normalise_keys(
    q: np.ndarray, describe: Callable[[int, float | None], Exception]
) -> tuple[np.ndarray, int, float]:
    """Unit copies of quaternion keys ``q`` (K, 4), with the count of keys off by more than
    :data:`UNIT_COUNT` and the largest norm error. ``describe(i, norm)`` gives the error
    message for key ``i`` when a key is off by more than :data:`UNIT_ERROR` or not finite."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape[0] == 0:
        return q.reshape(0, 4), 0, 0.0
    bad = ~np.isfinite(q).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise describe(i, None)
    n = np.sqrt(np.einsum("ij,ij->i", q, q))
    err = np.abs(n - 1.0)
    far = err > UNIT_ERROR
    if far.any():
        i = int(np.argmax(far))
        scale = float(np.max(np.abs(q[i]))) or 1.0  # |q| without overflow (1e300 is 1e300)
        raise describe(i, float(np.linalg.norm(q[i] / scale)) * scale)
    count = int(np.count_nonzero(err > UNIT_COUNT))
    # normalise, except keys already unit to float64 rounding (so float64 files round-trip)
    out = np.where((err > 4e-16)[:, None], q / n[:, None], q)
    return out, count, float(err.max())


def _ro(a: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return None
    a = np.array(a, dtype=np.float64, copy=True)
    a.flags.writeable = False
    return a


def _ro_required(a: np.ndarray) -> np.ndarray:
    out = _ro(a)
    assert out is not None
    return out


@dataclass(frozen=True)
class Storage:
    """How glTF stores a rotation track's keys: its output accessor's ``component_type``
    (5126 FLOAT, or a normalised integer type: 5120 BYTE, 5121 UNSIGNED_BYTE, 5122 SHORT,
    5123 UNSIGNED_SHORT) and ``normalized`` flag, as the file had them or as
    :func:`slerp.io.with_clips`'s ``quantize`` (kept in ``quantize``, which is not compared)
    asks. A track not read from glTF is stored as FLOAT."""

    component_type: int = FLOAT
    normalized: bool = False
    quantize: str | None = field(default=None, compare=False)


@dataclass(frozen=True, eq=False)
class Keys:
    """A channel's keys as read (read-only float64 copies): what :attr:`RotationTrack.changed`
    compares with (the interpolation is a rotation method or a vector interpolation, None for
    a BVH position channel; ``storage`` for rotations only)."""

    times: np.ndarray
    values: np.ndarray
    interpolation: str | None = None
    in_tangents: np.ndarray | None = None
    out_tangents: np.ndarray | None = None
    storage: Storage | None = None

    @classmethod
    def of(
        cls,
        times: np.ndarray,
        values: np.ndarray,
        interpolation: str | None = None,
        in_tangents: np.ndarray | None = None,
        out_tangents: np.ndarray | None = None,
        storage: Storage | None = None,
    ) -> Keys:
        return cls(
            _ro_required(times),
            _ro_required(values),
            interpolation,
            _ro(in_tangents),
            _ro(out_tangents),
            storage,
        )

    def same(
        self,
        times: np.ndarray,
        values: np.ndarray,
        interpolation: str | None = None,
        in_tangents: np.ndarray | None = None,
        out_tangents: np.ndarray | None = None,
    ) -> bool:
        """Whether these keys are the ones given (arrays compared exactly)."""
        return (
            self.interpolation == interpolation
            and _same(self.times, times)
            and _same(self.values, values)
            and _same(self.in_tangents, in_tangents)
            and _same(self.out_tangents, out_tangents)
        )


@dataclass(frozen=True, eq=False)
class Origin:
    """Where a channel lives in the file it was read from: the base of each format family's
    record (:class:`slerp.io._gltf_read.GltfChannel`, :class:`HierarchyJoint`,
    :class:`slerp.io._table.TableRows`). ``file`` is the parsed file the channel came from
    (the document's ``source``): a writer reuses the place only in that very file."""

    file: object


@dataclass(frozen=True, eq=False)
class HierarchyJoint(Origin):
    """A joint of the file's own hierarchy (BVH): its ``index`` in the file's joint list."""

    index: int


_O = TypeVar("_O", bound=Origin)


def origin_in(item: Any, kind: type[_O], file: object) -> _O | None:
    """``item.origin`` when it is a ``kind`` in ``file`` (the parsed file a writer writes
    from, compared by identity), else None."""
    o = getattr(item, "origin", None)
    return o if isinstance(o, kind) and file is not None and o.file is file else None


@dataclass(eq=False)
class RotationTrack:
    """One rotation track of a file.

    Attributes
    ----------
    name : str
        Unique within the document and human-readable: the glTF node name (prefixed with the
        animation's name when the file has several animations), the BVH joint name, the CSV
        ``track`` value.
    times : ndarray, shape (K,)
        Key times in seconds, float64, strictly increasing.
    rotations : ndarray, shape (K, 4)
        Unit quaternions (x, y, z, w), float64, normalised on read, signs as stored.
    method : str
        The interpolation the file declares, in slerp's names: glTF ``LINEAR`` → ``"slerp"``,
        ``STEP`` → ``"step"``, ``CUBICSPLINE`` → ``"cubicspline"`` (tangents in
        ``in_tangents`` / ``out_tangents``); BVH and CSV → ``"slerp"``; JSON says it.
    target : str
        Where the rotation belongs: the glTF node (its name, or ``"node 3"``), the BVH joint.
    in_tangents, out_tangents : ndarray (K, 4) or None
        glTF cubic-spline tangents ``a_k`` and ``b_k`` (per second, as stored), only for
        ``"cubicspline"``.
    seq : str or None
        The Euler sequence the file stores this track in (a BVH joint's channel order, e.g.
        ``"ZXY"``; a CSV's Euler columns), ``None`` for quaternions.
    non_unit_keys : int
        Keys that were further than 1e-6 from unit length in the file (now normalised).
    max_norm_error : float
        The largest ``|‖q‖ − 1|`` read.
    animation : str or None
        The animation (clip) the track belongs to: the glTF animation's name (``"animation 2"``
        for an unnamed one), the JSON ``animation`` field, the CSV ``animation`` column;
        ``None`` where the file has none (BVH). A glTF written from tracks of other formats
        gets one animation per name.
    joint : str or None
        The skeleton joint the track rotates (a joint of the document's ``skeleton``), as the
        reader recorded it; ``None`` for tracks without one (CSV, JSON, made by hand), which
        :attr:`slerp.io.Document.clips` puts on a flat skeleton of their targets.
    storage : Storage
        How glTF stores the keys (FLOAT, or a normalised integer type), as read or as asked.
    origin : Origin or None
        Where the track lives in the file it was read from (its format family's record).
    as_read : Keys or None
        The keys as read (None: the track was not read from a file).
    """

    name: str
    times: np.ndarray
    rotations: np.ndarray
    method: str = "slerp"
    target: str = ""
    in_tangents: np.ndarray | None = None
    out_tangents: np.ndarray | None = None
    seq: str | None = None
    non_unit_keys: int = 0
    max_norm_error: float = 0.0
    animation: str | None = None
    joint: str | None = None
    storage: Storage = Storage()
    origin: Origin | None = field(default=None, repr=False)
    as_read: Keys | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.animation is not None and not isinstance(self.animation, str):
            raise InvalidArgumentError(
                f"track {self.name!r}: animation must be a string or None, got "
                f"{type(self.animation).__name__}"
            )
        self.times = np.ascontiguousarray(self.times, dtype=np.float64).reshape(-1)
        self.rotations = np.ascontiguousarray(self.rotations, dtype=np.float64).reshape(-1, 4)
        if self.rotations.shape[0] != self.times.shape[0]:
            raise InvalidArgumentError(
                f"track {self.name!r}: {self.rotations.shape[0]} rotations for "
                f"{self.times.shape[0]} times"
            )
        if self.method not in TRACK_METHODS:
            raise InvalidArgumentError(
                f"track {self.name!r}: method must be one of {list(TRACK_METHODS)}, got "
                f"{self.method!r}"
            )
        for k in ("in_tangents", "out_tangents"):
            v = getattr(self, k)
            if v is not None:
                v = np.ascontiguousarray(v, dtype=np.float64).reshape(-1, 4)
                if v.shape[0] != self.times.shape[0]:
                    raise InvalidArgumentError(f"track {self.name!r}: {k} needs one per key")
                setattr(self, k, v)
        if self.method == "cubicspline" and (self.in_tangents is None or self.out_tangents is None):
            raise InvalidArgumentError(
                f"track {self.name!r}: a cubicspline track needs in_tangents and out_tangents"
            )

    # --- bookkeeping for writers ---------------------------------------------------------

    def _remember(self) -> None:
        """Record the current keys and storage as "what was read" (called by the readers)."""
        self.as_read = Keys.of(
            self.times,
            self.rotations,
            self.method,
            self.in_tangents,
            self.out_tangents,
            self.storage,
        )

    @property
    def changed(self) -> bool:
        """Whether the keys, tangents or method differ from what was read, or the glTF storage
        asked for (:attr:`storage`, set by :func:`slerp.io.with_clips`'s ``quantize``) differs
        from the file's (True for a track that was not read from a file)."""
        r = self.as_read
        if r is None:
            return True
        if r.storage != self.storage:
            return True
        return not r.same(
            self.times, self.rotations, self.method, self.in_tangents, self.out_tangents
        )

    def __len__(self) -> int:
        return int(self.times.shape[0])

    @property
    def duration(self) -> float:
        """Last key time minus first (0 for fewer than two keys)."""
        return float(self.times[-1] - self.times[0]) if len(self) > 1 else 0.0

    def with_keys(
        self, times: Any, rotations: Any, method: str | None = None, **changes: Any
    ) -> RotationTrack:
        """A copy with new keys (and method), keeping name, target and place in the file.
        Tangents are dropped unless the new method is ``"cubicspline"`` and they are given."""
        m = self.method if method is None else method
        if m != "cubicspline":
            changes.setdefault("in_tangents", None)
            changes.setdefault("out_tangents", None)
        return dataclasses.replace(self, times=times, rotations=rotations, method=m, **changes)

    # --- interpolation -------------------------------------------------------------------

    def to_track(self, method: str | None = None, extrapolate: str = "clamp") -> Track:
        """A :class:`slerp.Track` that interpolates this track's keys.

        ``method`` defaults to the declared one. ``"cubicspline"`` gives the core's cubic
        spline track on the stored keys and tangents (glTF's Hermite formula, then
        normalised, as the glTF specification says; keys and tangents as stored).
        ``extrapolate`` defaults to ``"clamp"`` (glTF's rule: hold the end keys). A single-key
        track is constant: it becomes a two-key track of that key. ``"lin_euler"`` interpolates
        Euler angles in the track's own sequence (``seq``, e.g. a BVH joint's channel order).
        """
        # The names stay ``str`` here (they come from files and callers); Track checks each
        # against its option list at run time (InvalidArgumentError), so the casts only
        # hand that check over to it.
        m = cast(Method, self.method if method is None else method)
        ext = cast(Extrapolate, extrapolate)
        t, q = self.times, self.rotations
        a, b = self.in_tangents, self.out_tangents
        if len(self) == 1:
            t = np.array([t[0], t[0] + 1.0])
            q = np.concatenate([q, q])
            if a is not None and b is not None:
                a = np.zeros((2, 4))
                b = np.zeros((2, 4))
        if m == "cubicspline":
            if a is None or b is None:
                raise InvalidArgumentError(
                    f"track {self.name!r} has no tangents: method 'cubicspline' needs them"
                )
            return Track(t, q, m, extrapolate=ext, in_tangents=a, out_tangents=b)
        if m == "lin_euler":
            if not self.seq:
                raise InvalidArgumentError(
                    f"track {self.name!r} has no Euler sequence: method 'lin_euler' needs one"
                )
            return Track(t, q, m, extrapolate=ext, seq=cast(EulerSeq, self.seq))
        return Track(t, q, m, extrapolate=ext)


def _same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return a.shape == b.shape and bool(np.array_equal(a, b))


@dataclass(eq=False)
class PositionTrack:
    """Non-rotation channels of a BVH joint (positions), kept so that they survive a write and
    can be resampled with the rotations: ``values`` (K, n) in the file's units and channel
    order ``channels`` (e.g. ``("Xposition", "Yposition", "Zposition")``); ``joint``,
    ``origin`` and ``as_read`` as for :class:`RotationTrack`."""

    name: str
    times: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    joint: str | None = None
    origin: Origin | None = field(default=None, repr=False)
    as_read: Keys | None = field(default=None, repr=False)

    def _remember(self) -> None:
        self.as_read = Keys.of(self.times, self.values)

    @property
    def changed(self) -> bool:
        r = self.as_read
        return r is None or not r.same(self.times, self.values)


@dataclass(eq=False)
class VectorTrack:
    """A glTF ``translation`` or ``scale`` channel of a file (the BVH position channels are
    :class:`PositionTrack`).

    ``values`` (K, 3) float64 as stored (metres for translations); ``interpolation`` is
    ``"step"``, ``"linear"`` or ``"cubicspline"`` (then with ``in_tangents`` /
    ``out_tangents``, per second, as stored); ``path`` is ``"translation"`` or ``"scale"``;
    ``name``, ``target``, ``animation``, ``joint``, ``origin`` and ``as_read`` as for
    :class:`RotationTrack`;
    :attr:`changed` tells a writer whether to re-encode it (glTF: FLOAT VEC3 accessors).
    """

    name: str
    times: np.ndarray
    values: np.ndarray
    path: str
    interpolation: str = "linear"
    target: str = ""
    in_tangents: np.ndarray | None = None
    out_tangents: np.ndarray | None = None
    animation: str | None = None
    joint: str | None = None
    origin: Origin | None = field(default=None, repr=False)
    as_read: Keys | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return int(self.times.shape[0])

    def _remember(self) -> None:
        """Record the current keys as "what was read" (called by the readers)."""
        self.as_read = Keys.of(
            self.times, self.values, self.interpolation, self.in_tangents, self.out_tangents
        )

    @property
    def changed(self) -> bool:
        """Whether the keys, tangents or interpolation differ from what was read (True for a
        channel that was not read from a file)."""
        r = self.as_read
        return r is None or not r.same(
            self.times, self.values, self.interpolation, self.in_tangents, self.out_tangents
        )


def unique_names(names: list[str]) -> list[str]:
    """Make names unique by appending ``#2``, ``#3``... to repeats."""
    seen: dict[str, int] = {}
    out = []
    taken = set(names)
    for n in names:
        if n not in seen:
            seen[n] = 1
            out.append(n)
            continue
        i = seen[n]
        while True:
            i += 1
            cand = f"{n}#{i}"
            if cand not in taken:
                break
        seen[n] = i
        taken.add(cand)
        out.append(cand)
    return out


def as_path(path: Any) -> Path:
    if isinstance(path, (str, Path)) or hasattr(path, "__fspath__"):
        return Path(path)
    raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
