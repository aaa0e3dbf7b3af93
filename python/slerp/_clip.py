"""Clips' data: rotation, translation and scale channels per joint of a skeleton, sampled in
one core call into poses (:class:`ClipBase`; :class:`slerp.Clip` adds the edits).

A :class:`Channel` is key times and values with an interpolation; a :class:`Clip` gives each
joint of a :class:`slerp.Skeleton` an optional rotation, translation and scale channel (a
missing channel means the joint's rest value). Rotation channels are core tracks
(:class:`slerp.Track`, any of its methods; glTF's LINEAR rotation is ``"slerp"``);
translation and scale channels interpolate as glTF defines them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar

import numpy as np

from slerp import _core, _xp, limits
from slerp._array import as_real_array, check_choice
from slerp.errors import InvalidArgumentError, NonFiniteError, SlerpError, TimesError
from slerp.options import CHANNEL_PATHS, EXTRAPOLATE, METHODS, VECTOR_INTERPOLATIONS
from slerp.skeleton import Pose, Skeleton, _core_name, _name_joint
from slerp.track import Track

__all__ = ["Channel", "ClipBase"]

#: Time types of :meth:`Clip.sample`'s playback path (one pose, each channel's own method,
#: clamped): a Python float or a numpy float64 scalar.
_FLOATS: tuple[type, ...] = (float, np.float64)


_C = TypeVar("_C", bound="ClipBase")


def _ro(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class Channel:
    """Key times and values of one animated path of one joint, and how to interpolate them.

    Parameters
    ----------
    times : array_like, shape (K,)
        Key times, finite and strictly increasing, K ≥ 1 (one key: a constant).
    values : array_like, shape (K, 4) or (K, 3)
        Rotations (unit quaternions, x y z w) or translations / scales.
    interpolation : str, optional
        For a rotation, a :class:`slerp.Track` method (default ``"slerp"``, glTF's LINEAR;
        ``"step"`` is glTF's STEP). For a translation or scale, ``"step"``, ``"linear"``
        (the default) or ``"cubicspline"``.
    in_tangents, out_tangents : array_like, shape (K, 3), optional
        For ``"cubicspline"`` only, both: glTF's in-tangent ``a_k`` and out-tangent ``b_k``
        of each key, per unit time.

    Notes
    -----
    A vector channel's value between keys ``k`` and ``k+1`` at ``u = (t − t_k)/(t_{k+1} −
    t_k)``, with ``Δ = t_{k+1} − t_k``: STEP ``v_k``; LINEAR ``(1 − u) v_k + u v_{k+1}``;
    CUBICSPLINE (glTF's Hermite form, not normalised) ``(2u³ − 3u² + 1) v_k + Δ(u³ − 2u² + u)
    b_k + (−2u³ + 3u²) v_{k+1} + Δ(u³ − u²) a_{k+1}``. At a key time every interpolation
    returns that key exactly.

    Examples
    --------
    >>> import slerp
    >>> ch = slerp.Channel([0.0, 1.0], [[0, 0, 0], [2, 0, 0]])
    >>> ch.interpolation is None, ch.values.shape
    (True, (2, 3))
    """

    __slots__ = ("in_tangents", "interpolation", "out_tangents", "times", "values")

    def __init__(
        self,
        times: Any,
        values: Any,
        interpolation: str | None = None,
        *,
        in_tangents: Any = None,
        out_tangents: Any = None,
    ) -> None:
        t = as_real_array(times, "times")
        if t.ndim != 1:
            raise InvalidArgumentError(f"times must be 1-D (one per key), got shape {t.shape}")
        v = as_real_array(values, "values")
        if v.ndim != 2 or v.shape[1] not in (3, 4) or v.shape[0] != t.shape[0]:
            raise InvalidArgumentError(
                f"values must have shape ({t.shape[0]}, 4) for rotations or ({t.shape[0]}, 3) "
                f"for translations and scales (one per key time), got shape {v.shape}"
            )
        if interpolation is not None and not isinstance(interpolation, str):
            raise TypeError(f"interpolation must be a string or None, got {interpolation!r}")
        # C order: the core reads the memory row by row (a Fortran-ordered slice such as
        # ``table[:, [3, 4, 5]]`` was read transposed)
        self.times = _ro(np.array(t, dtype=np.float64, order="C"))
        self.values = _ro(np.array(v, dtype=np.float64, order="C"))
        self.interpolation = interpolation
        tan: list[np.ndarray | None] = []
        for name, x in (("in_tangents", in_tangents), ("out_tangents", out_tangents)):
            if x is None:
                tan.append(None)
                continue
            a = as_real_array(x, name)
            if a.shape != v.shape:
                raise InvalidArgumentError(
                    f"{name} must have the shape of values {v.shape}, got {a.shape}"
                )
            tan.append(_ro(np.array(a, dtype=np.float64, order="C")))
        self.in_tangents, self.out_tangents = tan

    def __repr__(self) -> str:
        return (
            f"Channel({self.times.shape[0]} keys, t in [{self.times[0]:g}, {self.times[-1]:g}]"
            f", interpolation={self.interpolation!r})"
        )


def _as_channel(x: Any) -> Channel | Track:
    if isinstance(x, (Channel, Track)):
        return x
    if isinstance(x, tuple) and len(x) == 2:
        return Channel(*x)
    raise TypeError(
        f"a channel is a slerp.Channel, a slerp.Track (rotations) or a (times, values) pair, "
        f"got {type(x).__name__}"
    )


class ClipBase:
    """A named animation of a skeleton: per joint, optional rotation, translation and scale
    channels.

    Parameters
    ----------
    skeleton : Skeleton
    rotations, translations, scales : mapping, optional
        Joint (name or index) → channel: a :class:`Channel`, a ``(times, values)`` pair, or
        for rotations a :class:`slerp.Track` (its method, placement and sequence are kept; its
        own extrapolation is not: :meth:`sample` says how to extrapolate). Joints without a
        channel keep their rest value on that path.
    name : str
        The clip's name (glTF's animation name).

    Raises
    ------
    InvalidArgumentError
        A channel naming a joint the skeleton does not have, a bad interpolation.
    TimesError, NotUnitError, NonFiniteError
        Bad keys; every message names the joint and path.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["root", "arm"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    >>> turn = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90]))
    >>> clip = slerp.Clip(sk, rotations={"root": ([0.0, 2.0], turn)},
    ...                   translations={"root": ([0.0, 2.0], [[0, 0, 0], [0, 0, 4]])},
    ...                   name="wave")
    >>> clip.duration, clip.name
    (2.0, 'wave')
    >>> pose = clip.sample([0.0, 1.0])
    >>> pose.translations[1, 0], pose.rotations.shape
    (array([0., 0., 2.]), (2, 2, 4))
    """

    def __init__(
        self,
        skeleton: Skeleton,
        rotations: Mapping[str, Any] | Mapping[int, Any] | Mapping[str | int, Any] | None = None,
        translations: Mapping[str, Any] | Mapping[int, Any] | Mapping[str | int, Any] | None = None,
        scales: Mapping[str, Any] | Mapping[int, Any] | Mapping[str | int, Any] | None = None,
        *,
        name: str = "",
    ) -> None:
        if not isinstance(skeleton, Skeleton):
            raise TypeError(f"skeleton must be a slerp.Skeleton, got {type(skeleton).__name__}")
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, got {name!r}")
        nj = len(skeleton)
        self._skeleton = skeleton
        self._name = name
        self._edits: tuple[Any, ...] = ()
        self._channels: dict[tuple[int, str], Channel | Track] = {}
        slots: dict[str, list[Any]] = {p: [None] * nj for p in CHANNEL_PATHS}
        for path, given in zip(CHANNEL_PATHS, (rotations, translations, scales)):
            if given is None:
                continue
            if not isinstance(given, Mapping):
                raise TypeError(f"{path} channels must be a mapping joint -> channel")
            for joint, ch in given.items():
                j = skeleton.index(joint)
                if (j, path) in self._channels:
                    raise InvalidArgumentError(
                        f"joint {j} ({skeleton.names[j]!r}) has two {path} channels "
                        f"(given by name and by index)"
                    )
                c = _as_channel(ch)
                slots[path][j] = self._core_channel(j, path, c)
                self._channels[(j, path)] = c
        self._core = _core.Clip(
            skeleton._core,
            _core_name(name),
            slots["rotation"],
            slots["translation"],
            slots["scale"],
        )

    def _core_channel(self, j: int, path: str, c: Channel | Track) -> Any:
        names = self._skeleton.names
        where = f"{path} channel"
        try:
            if path == "rotation":
                if isinstance(c, Track):
                    return _core.rotation_channel(
                        c.times, np.asarray(c._core.keys), c.method, c.placement, c._seq
                    )
                if c.values.shape[1] != 4:
                    raise InvalidArgumentError(
                        f"values must be quaternions (K, 4) for a rotation, got {c.values.shape}"
                    )
                m = "slerp" if c.interpolation is None else c.interpolation
                if m == "linear":
                    raise InvalidArgumentError(
                        "interpolation 'linear' is for translations and scales; glTF's LINEAR "
                        "rotation is method 'slerp'"
                    )
                check_choice("interpolation", m, METHODS)
                if m != "cubicspline" and (c.in_tangents is not None or c.out_tangents is not None):
                    raise InvalidArgumentError(
                        "in_tangents and out_tangents are only used by 'cubicspline'"
                    )
                return _core.rotation_channel(
                    c.times, c.values, m, None, None, c.in_tangents, c.out_tangents
                )
            if isinstance(c, Track):
                raise TypeError(f"a {path} channel is a slerp.Channel, not a Track")
            if c.values.shape[1] != 3:
                raise InvalidArgumentError(
                    f"values must be 3-vectors (K, 3) for a {path}, got {c.values.shape}"
                )
            m = "linear" if c.interpolation is None else c.interpolation
            check_choice("interpolation", m, VECTOR_INTERPOLATIONS)
            return _core.vector_channel(c.times, c.values, m, c.in_tangents, c.out_tangents)
        except SlerpError as e:
            idx = getattr(e, "index", None)
            arg = getattr(e, "arg", None) or ""
            loc = f"{where} {arg}[{idx}]" if idx is not None else f"{where} {arg}".rstrip()
            raise _name_joint(e, loc, names, j) from None

    # --- views ----------------------------------------------------------------------------

    @property
    def skeleton(self) -> Skeleton:
        """The skeleton the clip animates."""
        return self._skeleton

    @property
    def name(self) -> str:
        """The clip's name."""
        return self._name

    @property
    def edits(self) -> tuple[Any, ...]:
        """The :class:`slerp.edit.EditReport` of each edit that made this clip, oldest first
        (empty for a clip made or read directly): what changed, and by how much where an
        edit is not exact."""
        return self._edits

    @property
    def start(self) -> float:
        """The earliest key time of any channel (0.0 without channels)."""
        return float(self._core.start)

    @property
    def end(self) -> float:
        """The latest key time of any channel (0.0 without channels)."""
        return float(self._core.end)

    @property
    def duration(self) -> float:
        """``end − start``."""
        return self.end - self.start

    def channel(self, joint: str | int, path: str) -> Channel | Track | None:
        """The channel of ``joint`` on ``path`` (``"rotation"``, ``"translation"``,
        ``"scale"``) as given, or None."""
        check_choice("path", path, CHANNEL_PATHS)
        return self._channels.get((self._skeleton.index(joint), path))

    @property
    def channels(self) -> dict[tuple[str, str], Channel | Track]:
        """Every channel, keyed by (joint name, path)."""
        names = self._skeleton.names
        return {(names[j], p): c for (j, p), c in sorted(self._channels.items())}

    def __repr__(self) -> str:
        return (
            f"Clip({self._name!r}, {len(self._skeleton)} joints, {len(self._channels)} "
            f"channels, t in [{self.start:g}, {self.end:g}])"
        )

    # --- sampling -------------------------------------------------------------------------

    def sample(
        self,
        times: Any,
        method: str | None = None,
        extrapolate: str = "clamp",
        *,
        out: Pose | None = None,
    ) -> Pose:
        """Every joint's local transform at ``times``, in one core call.

        Parameters
        ----------
        times : float or array_like
            Query times; a scalar gives a pose of shape ``(J, ·)``, an array of shape ``S``
            one of shape ``S + (J, ·)``.
        method : str, optional
            Interpolate every rotation channel with this :class:`slerp.Track` method instead
            of its own (translations and scales keep theirs).
        extrapolate : {"clamp", "error", "extend", "cycle"}
            Outside a channel's key times, as :class:`slerp.Track`: hold its end keys (glTF's
            rule, the default), raise (naming the joint and channel), continue its end
            segments, or loop it over its own key range.
        out : Pose, optional
            Write the result into this pose's arrays and return it: float64, C-contiguous,
            writeable, not overlapping one another, of the result's shapes (``(J, 4)``,
            ``(J, 3)``, ``(J, 3)`` for one time). With one float time and the default
            ``method`` and ``extrapolate`` (the playback path) nothing is allocated: a
            ``Pose`` reused frame after frame plays a clip without a new array per frame.
            Any other call computes the pose, then copies it in.

        Returns
        -------
        Pose
            ``rotations (…, J, 4)``, ``translations (…, J, 3)``, ``scales (…, J, 3)``, float64
            (channels are stored in float64 whatever the input dtype). Each
            rotation is bit for bit what the channel's own :class:`slerp.Track` returns at
            that time; at a key time every channel returns its key exactly.

        Notes
        -----
        One time given as a float (or numpy float64), with the default ``method`` and
        ``extrapolate``, is the playback path: the core keeps each channel's cursor between
        calls (playing forwards locates every channel in O(1)) and writes one pose; its values
        are the batch call's, bit for bit.

        Examples
        --------
        >>> import numpy as np, slerp
        >>> sk = slerp.Skeleton(["a"], [-1])
        >>> clip = slerp.Clip(sk, scales={"a": ([0.0, 1.0], [[1, 1, 1], [3, 3, 3]])})
        >>> clip.sample(0.25).scales
        array([[1.5, 1.5, 1.5]])
        >>> clip.sample(5.0).scales  # clamped
        array([[3., 3., 3.]])
        """
        if method is None and extrapolate == "clamp" and type(times) in _FLOATS:
            # the playback path: one pose, channel cursors kept in the core between calls
            try:
                if out is not None:
                    # the core checks the arrays as _out_arrays does, without allocating
                    if type(out) is not Pose:
                        raise TypeError(f"out must be a slerp.Pose, got {type(out).__name__}")
                    self._core.sample_one_into(times, out.rotations, out.translations, out.scales)
                    return out
                r, t, s = self._core.sample_one(times)
            except SlerpError as e:
                raise self._relocate(e, ()) from None
            return Pose._of(r, t, s)
        _xp.refuse("Clip.sample", times)  # after the playback path: it pays nothing
        if out is not None:
            # check before the work; then the general call, copied in
            arrays = _out_arrays(out, tuple(np.shape(times)), len(self._skeleton))
            res = self.sample(times, method, extrapolate)
            for a, b in zip(arrays, (res.rotations, res.translations, res.scales)):
                np.copyto(a, b)
            return out
        if method is not None:
            check_choice("method", method, METHODS)
        if extrapolate not in EXTRAPOLATE:
            check_choice("extrapolate", extrapolate, EXTRAPOLATE)
        nj = len(self._skeleton)
        if type(times) is float:
            flat: Any = times
            shape: tuple[int, ...] = ()
        else:
            a = as_real_array(times, "times")
            shape = a.shape
            # before any copy: a broadcast view of a billion times holds 8 bytes
            limits.check_samples(a.size * nj, "Clip.sample", f"{a.size} times × {nj} joints")
            flat = np.ascontiguousarray(a, dtype=np.float64).reshape(-1)
        try:
            r, t, s = self._core.sample(flat, method, extrapolate)
        except SlerpError as e:
            raise self._relocate(e, shape) from None
        if shape and len(shape) != 1:
            r = r.reshape(shape + (nj, 4))
            t = t.reshape(shape + (nj, 3))
            s = s.reshape(shape + (nj, 3))
        elif not shape and type(times) is not float:
            r, t, s = r[0], t[0], s[0]
        return Pose._of(r, t, s)

    def _relocate(self, e: SlerpError, shape: tuple[int, ...]) -> SlerpError:
        joint = getattr(e, "joint", None)
        if isinstance(joint, int):
            return _name_joint(e, "rotation channel", self._skeleton.names, joint)
        idx = getattr(e, "index", None)
        if getattr(e, "arg", None) == "t" and idx is not None:
            multi = np.unravel_index(int(idx), shape) if shape else ()
            detail = getattr(e, "detail", str(e))
            where = f"times[{', '.join(str(int(i)) for i in multi)}]" if shape else "times"
            new = type(e)(f"{where} {detail}")
            new.arg, new.index, new.detail = "times", tuple(int(i) for i in multi), detail  # type: ignore[attr-defined]
            return new
        return e

    def resample(
        self: _C, fps: float | None = None, times: Any = None, method: str = "slerp"
    ) -> _C:
        """A new clip whose every channel has keys at the same times.

        Give ``fps`` (times ``start + k / fps`` from :attr:`start` through :attr:`end`, the
        end added when the grid misses it by more than a thousandth of a frame, the last
        grid time moved onto it when nearer: a float32 end such as ``3.4166667`` for ``82 /
        24`` is the grid's last time, not one more) or ``times`` (strictly increasing). Rotation
        channels are sampled with their own interpolation and become ``method`` channels;
        translations and scales keep STEP / LINEAR, and CUBICSPLINE ones become LINEAR (the
        samples are exact, the tangents are not carried over). A channel shorter than the
        clip is held (clamped) over the new times. Where a new time equals an input key time,
        the new key is that key exactly.

        Examples
        --------
        >>> import numpy as np, slerp
        >>> sk = slerp.Skeleton(["a"], [-1])
        >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 1.0], [[0, 0, 0], [1, 0, 0]])})
        >>> clip.resample(fps=4).channel("a", "translation").times
        array([0.  , 0.25, 0.5 , 0.75, 1.  ])
        """
        check_choice("method", method, METHODS)
        if (fps is None) == (times is None):
            raise InvalidArgumentError("give exactly one of fps and times")
        if fps is not None:
            if isinstance(fps, bool) or not isinstance(fps, (int, float, np.integer, np.floating)):
                raise TypeError(f"fps must be a number, got {fps!r}")
            if not (np.isfinite(fps) and fps > 0):
                raise InvalidArgumentError(f"fps must be finite and > 0, got {fps!r}")
            n = limits.frame_count(
                self.duration, float(fps), f"Clip.resample(fps={fps:g})", len(self._skeleton)
            )
            ts = self.start + np.arange(n) / float(fps)
            if self.end - ts[-1] <= 1e-3 / float(fps):  # the end, up to rounding
                ts[-1] = self.end
            else:
                ts = np.append(ts, self.end)
        else:
            ts = as_real_array(times, "times")
            limits.check_samples(
                ts.size * len(self._skeleton),
                "Clip.resample",
                f"{ts.size} times × {len(self._skeleton)} joints",
            )
            ts = ts.astype(np.float64)
            if ts.ndim != 1 or ts.shape[0] < 1:
                raise InvalidArgumentError(f"times must be 1-D and not empty, got {ts.shape}")
            bad = np.flatnonzero(~(ts[1:] > ts[:-1]))
            if not np.all(np.isfinite(ts)):
                raise NonFiniteError(
                    f"times[{int(np.flatnonzero(~np.isfinite(ts))[0])}] contains NaN or infinity"
                )
            if bad.size:
                raise TimesError(
                    f"times[{int(bad[0]) + 1}] is not after times[{int(bad[0])}]: the new key "
                    f"times must be strictly increasing"
                )
        pose = self.sample(ts)
        names = self._skeleton.names
        out: dict[str, dict[str | int, Any]] = {p: {} for p in CHANNEL_PATHS}
        for (j, path), c in self._channels.items():
            if path == "rotation":
                out[path][names[j]] = Channel(ts, pose.rotations[:, j], method)
            else:
                v = pose.translations if path == "translation" else pose.scales
                old = getattr(c, "interpolation", None) or "linear"
                interp = "step" if old == "step" else "linear"
                out[path][names[j]] = Channel(ts, v[:, j], interp)
        return type(self)(
            self._skeleton,
            out["rotation"],
            out["translation"],
            out["scale"],
            name=self._name,
        )


def _out_arrays(out: Any, lead: tuple[int, ...], nj: int) -> tuple[np.ndarray, ...]:
    """The arrays of an ``out=`` pose, checked: a :class:`Pose` whose rotations,
    translations and scales are float64 arrays of shapes ``lead + (J, 4 / 3 / 3)``,
    C-contiguous, writeable and not overlapping one another."""
    if type(out) is not Pose:
        raise TypeError(f"out must be a slerp.Pose, got {type(out).__name__}")
    arrays = (out.rotations, out.translations, out.scales)
    for name, a, k in zip(("rotations", "translations", "scales"), arrays, (4, 3, 3)):
        want = lead + (nj, k)
        if type(a) is not np.ndarray:
            raise TypeError(f"out.{name} must be a numpy array, got {type(a).__name__}")
        if a.shape != want or a.dtype != np.float64:
            raise InvalidArgumentError(
                f"out.{name} must have shape {want} and dtype float64 (the result's), got "
                f"shape {a.shape} and dtype {a.dtype}"
            )
        if not a.flags.writeable:
            raise InvalidArgumentError(f"out.{name} is not writeable")
        if not a.flags.c_contiguous:
            raise InvalidArgumentError(f"out.{name} must be C-contiguous")
    r, t, s = arrays
    if np.may_share_memory(r, t) or np.may_share_memory(r, s) or np.may_share_memory(t, s):
        raise InvalidArgumentError("out's rotations, translations and scales must not overlap")
    return arrays
