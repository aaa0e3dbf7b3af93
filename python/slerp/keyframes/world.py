"""Simplification of whole clips under an object-space bound: what the viewer sees.

:func:`simplify_clip` reduces every rotation, translation and scale channel of a
:class:`slerp.Clip` under **one** bound, the Animation Compression Library's metric: at every
frame of the check grid and for every joint, the object-space positions (the space of the
skeleton root's parent) of the joint and of its three *shell vertices* — the points at the
shell distance along the joint's local +x, +y and +z axes, carried by the joint's whole world
transform, scale included — differ from the original's by at most the tolerance (per joint:
``joint_tolerances`` overrides it). The error is measured by forward kinematics of the whole
skeleton, so errors that compound down a chain (a hip's rotation moves the toes) are counted
where they land.

**Check grid.** The union of every channel's key times (a BVH's frames). Where a channel is
continuous between its keys in a way the output does not reproduce (a CUBICSPLINE channel, a
squad or Bézier rotation track), :data:`DENSE_SAMPLES` − 1 evenly spaced times are added in
every interval (the keys are chosen among those), and the result is measured on a grid
:data:`DENSE_CHECK` times finer still.

**Where the bound holds.** A viewer samples at its own rate, so the result is measured not
only at the check grid's times but also at the fractions :data:`BETWEEN` of every interval
of it (its midpoints) and just before every key of a STEP channel, where that channel still
holds its previous key while the continuous channels are already at the key's time: a pose
no grid frame holds, in which the step's descendants see their simplified ancestors from
another side. The core holds the bound there itself (each such left side is a frame of its
FK checks, its budgets and its pruning: ``reduce/shell.rs``); the final measurement covers
all of these times, and ``errors`` reports, per check time, the largest error from it up to
the next one.

**Algorithm** (the core's ``slerp_core::reduce``; details there):

1. per-joint, per-frame *budgets* from the hierarchy (ozz-animation's bound: a rotation error
   of angle ``a`` at a joint moves a point at distance ``r`` by at most ``2 sin(a/2)·r``; ``r``
   runs over the vertices of the joint's subtree, each with its own joint's tolerance; a
   translation error moves the subtree by its length times the parent's scale, a scale error
   by its relative size times ``r``);
2. *greedy* key selection per channel under its budgets (from each kept key, the farthest
   next key whose segment holds), keys on the samples; with ``refit`` and ``prune=False``,
   the key values are instead fitted by least squares against the original samples (exact
   for linear translations and scales; Gauss–Newton in the tangent space for slerp
   rotations; key times fixed). With ``prune`` the pruning pass (4.) does the refitting,
   and the rounds converge sooner;
3. *verification* by FK of the whole candidate against the original: where a joint is over
   its tolerance, the budgets of every channel on its chain are tightened around that frame
   and step 2 runs again, until no frame is over (chains still over after the last round
   keep every frame there). ``quantize`` rounds rotation keys as the file will store them
   inside this loop, so the bound includes the quantisation;
4. with ``prune`` (the default), once no joint is over: every key whose removal (with
   ``refit``, its two neighbours refitted) keeps the FK of its channel's subtree within
   every tolerance over the merged segment is removed (disjoint subtrees at once, with the
   same result on any number of threads).

Finally the simplified clip is sampled through :meth:`slerp.Clip.sample` (the public path)
at every check time, the midpoints and both sides of every step key, and measured against
the original again; the reported error is that measurement, never the loop's own. A clip
over the bound there (a time between grid frames) is simplified again with the tolerance
tightened by the excess and, for a continuous input, a grid twice as fine (up to
:data:`ATTEMPTS` times), else :class:`~slerp.errors.InvalidArgumentError`.

Output channels: rotations ``"slerp"`` (glTF LINEAR), translations and scales ``"linear"``;
constant (one-key) and STEP channels are kept as they are. With ``cubic=True`` a reduced
channel is written as ``"cubicspline"`` (glTF CUBICSPLINE: in-tangent, value, out-tangent per
key) where a Hermite curve fitted to the samples keeps fewer keys and the FK of its subtree
stays within the bound at every grid frame (the core's ``reduce/cubic.rs``); the final
measurement above plays it as the file does. It is opt-in because a cubic key stores three
values: fewer keys can still be more bytes (a float rotation key is 20 bytes linear, 52
cubic). With ``quantize``, a cubic rotation's tangents are clamped to the normalised range
[-1, 1] inside the fit and rounded as the file rounds them, so the file keeps the integer
storage (no FLOAT fallback).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from slerp import _core
from slerp.clip import Channel, Clip
from slerp.errors import InvalidArgumentError
from slerp.io import (
    Document,
    FormatError,
    encode,
    formats,
    metres_per_bvh_unit,
    paths,
    transaction,
    with_clips,
)
from slerp.io._rig import drop_bvh_extras
from slerp.io._tracks import Storage
from slerp.io._with_clips import QUANTIZE_TYPES
from slerp.keyframes import storage
from slerp.keyframes.held import drop_held, fold_constants, unfold
from slerp.keyframes.simplification import _scratch_read
from slerp.keyframes.storage import StorageChoice
from slerp.options import CHANNEL_PATHS, QUANTIZE
from slerp.skeleton import Skeleton
from slerp.tolerance import Tolerance, parse_tolerance
from slerp.track import Track

__all__ = [
    "ATTEMPTS",
    "BETWEEN",
    "DEFAULT_SHELL",
    "DENSE_CHECK",
    "DENSE_SAMPLES",
    "START",
    "ChannelReduction",
    "ClipSimplification",
    "WorldSimplifyResult",
    "clips_output_refusal",
    "length_tolerance",
    "measure_clip",
    "scale_clip",
    "simplify_clip",
    "simplify_clips_to",
]

#: The shell distance when none is given: ACL's default, 3 cm.
DEFAULT_SHELL = "3cm"
#: Grid frames per key interval of a continuous channel (see the module docs).
DENSE_SAMPLES = 8
#: How much finer than the grid a clip with continuous channels is measured.
DENSE_CHECK = 4
#: Times a clip is simplified again with a tightened tolerance when the final measurement
#: finds it over.
ATTEMPTS = 4
#: Fractions of every interval of the check grid where the result is measured too.
BETWEEN = (0.5,)
#: Between check times, an error up to this (metres) is the rounding of two interpolations
#: of the same curve (a tolerance of 0 keeps the samples, not the last bits in between).
ROUNDING = 1e-12
#: The budget multiplier the core starts from (1: each channel may use the whole tolerance
#: of the vertices below it; the FK verification tightens where the chain adds up).
START = 1.0


def length_tolerance(value: Any, name: str = "tolerance") -> Tolerance:
    """A length :class:`~slerp.tolerance.Tolerance`: a string with a length unit (``"1cm"``,
    ``"5mm"``, ``"0.01m"``), a :class:`~slerp.tolerance.Tolerance` of kind length, or a number
    of **metres**.

    >>> length_tolerance("1cm").metres, length_tolerance(0.002).metres
    (0.01, 0.002)
    """
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        v = float(value)
        if not (math.isfinite(v) and v >= 0):
            raise InvalidArgumentError(f"{name} must be finite and >= 0 metres, got {value!r}")
        return Tolerance(v, "length", f"{value!r} m")
    return parse_tolerance(value, kind="length", name=name)


@dataclass(frozen=True)
class ChannelReduction:
    """One channel of :func:`simplify_clip`'s result: keys before and after (a key is one time
    sample of one channel)."""

    joint: str
    path: str
    keys_before: int
    keys_after: int
    #: Written as glTF CUBICSPLINE (a cubic key counts once).
    cubic: bool = False


@dataclass
class ClipSimplification:
    """What :func:`simplify_clip` did to one clip.

    ``errors`` is the measured error (metres) of the simplified clip against the original per
    check time (``times``) and joint: the largest from that check time up to the next (at
    it, halfway to the next, and just before any step key between them; see the module
    docs); ``max_error`` its largest value, at joint ``joint`` and check frame ``frame``
    (time ``time``: the start of that interval). ``tolerances`` per joint (metres).
    """

    clip: str
    tolerance: float
    shell: float
    tolerances: dict[str, float]
    channels: list[ChannelReduction]
    times: np.ndarray
    errors: np.ndarray
    rounds: int
    attempts: int
    quantize: str | None
    key_times: dict[tuple[str, str], np.ndarray] = field(default_factory=dict, repr=False)
    #: how :func:`simplify_clips_to` stored the rotation channels (dense or sparse, and why:
    #: :class:`slerp.keyframes.storage.StorageChoice`); None where it was not considered
    storage: StorageChoice | None = None
    #: each LINEAR / STEP rotation channel's storage (joint → ``"meshopt:BITS"``, ``"int8"``,
    #: ``"int16"``) where :func:`simplify_clips_to` chose it per channel; else empty
    channel_storage: dict[str, str] = field(default_factory=dict)

    @property
    def max_error(self) -> float:
        """The largest error, metres."""
        return float(self.errors.max()) if self.errors.size else 0.0

    @property
    def worst(self) -> tuple[int, int]:
        """(check frame, joint index) of the largest error."""
        if not self.errors.size:
            return (0, 0)
        f, j = np.unravel_index(int(np.argmax(self.errors)), self.errors.shape)
        return int(f), int(j)

    @property
    def frame(self) -> int:
        """The check frame of the largest error."""
        return self.worst[0]

    @property
    def time(self) -> float:
        """The time of the largest error."""
        return float(self.times[self.frame]) if self.times.size else 0.0

    @property
    def joint(self) -> str:
        """The joint of the largest error."""
        names = list(self.tolerances)
        return names[self.worst[1]] if names else ""

    @property
    def keys_before(self) -> int:
        return sum(c.keys_before for c in self.channels)

    @property
    def keys_after(self) -> int:
        return sum(c.keys_after for c in self.channels)

    @property
    def cubic_channels(self) -> int:
        """How many channels went CUBICSPLINE (``cubic=True``)."""
        return sum(c.cubic for c in self.channels)

    def keys(self, path: str) -> tuple[int, int]:
        """(before, after) keys of the channels on ``path``."""
        rows = [c for c in self.channels if c.path == path]
        return sum(c.keys_before for c in rows), sum(c.keys_after for c in rows)


def _continuous(c: Channel | Track, path: str) -> bool:
    if len(c.times) < 2:
        return False
    if isinstance(c, Track):
        return c.method not in ("slerp", "step")
    m = c.interpolation
    if path == "rotation":
        return (m or "slerp") not in ("slerp", "step")
    return m == "cubicspline"


def _is_step(c: Channel | Track) -> bool:
    return (c.method if isinstance(c, Track) else c.interpolation) == "step"


def _subdivide(times: np.ndarray, parts: int) -> np.ndarray:
    if len(times) < 2 or parts <= 1:
        return times
    u = np.arange(parts) / parts
    inner = times[:-1, None] + u[None, :] * np.diff(times)[:, None]
    return np.append(inner.reshape(-1), times[-1])


def _grids(clip: Clip, dense: int = DENSE_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """The grid the keys are chosen on and the (finer, for continuous inputs) check grid."""
    chans = clip.channels
    if not chans:
        return np.zeros(0), np.zeros(0)
    times = np.unique(np.concatenate([np.asarray(c.times) for c in chans.values()]))
    if any(_continuous(c, p) for (_, p), c in chans.items()):
        grid = _subdivide(times, dense)
        return grid, _subdivide(grid, DENSE_CHECK)
    return times, times


def _checks(clip: Clip, check: np.ndarray) -> np.ndarray:
    """Where a clip is measured: the check grid ``check``, the fractions :data:`BETWEEN` of
    each of its intervals (a viewer at another rate samples there), and just before every key
    of a step channel but the first (``np.nextafter`` below it: the channel still holds the
    previous key there while the others are at the key's time)."""
    if not len(check):
        return check
    parts = [check]
    if len(check) > 1:
        gaps = np.diff(check)
        parts += [check[:-1] + f * gaps for f in BETWEEN]
    for c in clip.channels.values():
        if _is_step(c) and len(c.times) > 1:
            parts.append(np.nextafter(np.asarray(c.times[1:], dtype=np.float64), -np.inf))
    return np.unique(np.concatenate(parts))


def _measure_between(
    original: Clip, candidate: Clip, check: np.ndarray, shell: Any, unit: float = 1.0
) -> np.ndarray:
    """Per check time and joint (``(len(check), J)``, metres), the largest error of
    ``candidate`` measured from that check time up to the next: at it and at the times
    :func:`_checks` adds in that interval."""
    times = _checks(original, check)
    err = measure_clip(original, candidate, times, shell=shell, metres_per_unit=unit)
    if len(times) == len(check) or not err.size:
        return err
    # every check time is one of ``times`` (sorted), the others lie between check times
    starts = np.searchsorted(times, check)
    between = np.ones(len(times), dtype=bool)
    between[starts] = False
    # between check times both clips interpolate: what is left of equal curves is rounding
    err[between] = np.where(err[between] <= ROUNDING, 0.0, err[between])
    out: np.ndarray = np.maximum.reduceat(err, starts, axis=0)
    return out


def _pose_arrays(clip: Clip, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p = clip.sample(times)
    return (
        np.ascontiguousarray(p.rotations.reshape(-1, 4)),
        np.ascontiguousarray(p.translations.reshape(-1, 3)),
        np.ascontiguousarray(p.scales.reshape(-1, 3)),
    )


def measure_clip(
    original: Clip,
    candidate: Clip,
    times: Any,
    *,
    shell: Any = DEFAULT_SHELL,
    metres_per_unit: float = 1.0,
) -> np.ndarray:
    """The object-space error (metres) of ``candidate`` against ``original`` at ``times``, per
    time and joint: the largest distance between the two clips' positions of the joint and of
    its three shell vertices (``shell`` along its local axes), both posed by
    :func:`slerp.forward_kinematics` of the whole skeleton. ``metres_per_unit``: the clips'
    length unit (a BVH's, :func:`slerp.io.describe_bvh_unit`; glTF: 1).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> from slerp.keyframes.world import measure_clip
    >>> sk = slerp.Skeleton(["a", "b"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    >>> turn = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90]))
    >>> a = slerp.Clip(sk, rotations={"a": ([0.0, 1.0], turn)})
    >>> b = slerp.Clip(sk, rotations={"a": ([0.0, 1.0], turn[[0, 0]])})
    >>> err = measure_clip(a, b, [1.0], shell="0m")
    >>> np.round(err, 6).tolist()   # b's joint is sqrt(2) m away; a's own vertex does not move
    [[0.0, 1.414214]]
    """
    if candidate.skeleton is not original.skeleton and (
        list(candidate.skeleton.names) != list(original.skeleton.names)
        or not np.array_equal(candidate.skeleton.parents, original.skeleton.parents)
    ):
        raise InvalidArgumentError("candidate and original must animate the same skeleton")
    unit = _unit(metres_per_unit)
    d = length_tolerance(shell, "shell").metres / unit
    t = np.ascontiguousarray(np.asarray(times, dtype=np.float64).reshape(-1))
    sk = original.skeleton
    nj = len(sk)
    if not len(t) or not nj:
        return np.zeros((len(t), nj))
    err = _core.shell_errors(
        list(sk.names),
        np.ascontiguousarray(sk.parents, dtype=np.int64),
        _pose_arrays(original, t),
        _pose_arrays(candidate, t),
        d,
    )
    return np.asarray(err).reshape(len(t), nj) * unit


def _unit(metres_per_unit: Any) -> float:
    if isinstance(metres_per_unit, bool) or not isinstance(metres_per_unit, (int, float)):
        raise TypeError(f"metres_per_unit must be a number, got {metres_per_unit!r}")
    u = float(metres_per_unit)
    if not (math.isfinite(u) and u > 0):
        raise InvalidArgumentError(f"metres_per_unit must be finite and > 0, got {u!r}")
    return u


def _joint_tolerances(
    clip: Clip, tol: float, joint_tolerances: Mapping[Any, Any] | None
) -> np.ndarray:
    out = np.full(len(clip.skeleton), tol)
    for joint, value in (joint_tolerances or {}).items():
        j = clip.skeleton.index(joint)
        out[j] = length_tolerance(value, f"joint_tolerances[{joint!r}]").metres
    return out


def _roles(clip: Clip) -> np.ndarray:
    nj = len(clip.skeleton)
    roles = np.zeros((nj, 3), dtype=np.int64)
    for j in range(nj):
        for k, path in enumerate(CHANNEL_PATHS):
            c = clip.channel(j, path)
            if c is None:
                continue
            roles[j, k] = 1 if len(c.times) < 2 or _is_step(c) else 2
    return roles


def _kept(c: Channel | Track, path: str, quantize: str | None) -> Channel | Track:
    if path != "rotation" or quantize is None:
        return c
    interp: str | None
    if isinstance(c, Track):
        vals, interp = np.asarray(c.rotations), c.method
    else:
        vals, interp = np.asarray(c.values), c.interpolation
    q = _core.quantize_rotations(np.ascontiguousarray(vals, dtype=np.float64), quantize)
    return Channel(c.times, q, interp)


def _check_quantize(quantize: Any) -> None:
    if isinstance(quantize, str) and quantize.startswith("meshopt:"):
        return  # meshopt's quaternion filter at BITS (the core checks BITS in 4..16)
    if quantize is not None and quantize not in QUANTIZE:
        raise InvalidArgumentError(
            f"quantize must be None or one of {list(QUANTIZE)}, got {quantize!r}"
        )


def simplify_clip(
    clip: Clip,
    tolerance: Any,
    *,
    shell: Any = DEFAULT_SHELL,
    joint_tolerances: Mapping[Any, Any] | None = None,
    metres_per_unit: float = 1.0,
    refit: bool = True,
    quantize: str | None = None,
    cubic: bool = False,
    prune: bool = True,
    dense_channels: Mapping[str, str] | None = None,
    channel_storage: Mapping[str, str] | None = None,
) -> tuple[Clip, ClipSimplification]:
    """A copy of ``clip`` with fewer keys, within an object-space bound (see the module docs).

    Parameters
    ----------
    clip : Clip
    tolerance : str, float or Tolerance
        The largest object-space distance allowed between the result's and the original's
        joint and shell vertices, at every check time: a length (``"1cm"``, ``"2mm"``, a
        length :class:`~slerp.tolerance.Tolerance`) or a number of **metres**.
    shell : str, float or Tolerance
        The shell distance (default 3 cm, as ACL), same units.
    joint_tolerances : mapping, optional
        Joint (name or index) → its own tolerance (same units), on that joint's vertices.
    metres_per_unit : float
        The clip's length unit in metres: 1 for glTF; a BVH clip's lengths are in the file's
        unit (``slerp.io.metres_per_bvh_unit``-style: 0.01 for cm, 0.05644 for CMU's).
    refit : bool
        Refit key values by least squares (fewer keys): the neighbours of each key the
        pruning pass removes, or, with ``prune=False``, the keys the rounds choose. False:
        every key holds a sample (rounded as the file stores it).
    quantize : {None, "int16", "int8"} or "meshopt:BITS"
        Round rotation keys as a glTF file stores them as normalised integers, inside the
        bound; ``"meshopt:BITS"``: as meshopt's quaternion filter at BITS (4..16) stores them
        (``compress="meshopt"`` of :func:`simplify_clips_to`).
    cubic : bool
        Write a channel as ``"cubicspline"`` (glTF CUBICSPLINE) where that keeps fewer keys
        within the bound (see the module docs: fewer keys, not always fewer bytes).
    prune : bool
        After the FK rounds, remove every key whose removal (with its two neighbours
        refitted) keeps the channel's subtree within its tolerances (fewer keys).
    dense_channels : mapping, optional
        Joint → storage (``"int16"``, ``"int8"``, ``"meshopt:BITS"``): that joint's rotation
        channel keeps every key, each rounded as that storage holds it, measured so, the
        others' keys chosen around it (:mod:`slerp.keyframes.storage`).
    channel_storage : mapping, optional
        Joint → storage of that joint's rotation keys (as ``dense_channels``' values), in
        place of ``quantize`` for it: its keys chosen and measured as so stored
        (:func:`slerp.keyframes.storage.choose_bits`).

    Returns
    -------
    (Clip, ClipSimplification)
        The simplified clip (same skeleton, same name) and what was done, the error measured
        on the result.

    Raises
    ------
    InvalidArgumentError
        A tolerance that is not a length, an unknown joint, a bad ``quantize``; or a bound
        that cannot be held (a tolerance below what ``quantize`` can store).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["hip", "knee", "foot"], [-1, 0, 1],
    ...                     translations=[[0, 1, 0], [0, -0.5, 0], [0, -0.5, 0]])
    >>> t = np.linspace(0, 2, 121)
    >>> swing = slerp.from_axis_angle([1, 0, 0], 0.6 * np.sin(2 * t))
    >>> clip = slerp.Clip(sk, rotations={"hip": (t, swing), "knee": (t, swing)})
    >>> small, res = slerp.simplify_clip(clip, "1cm")
    >>> res.keys_before, res.keys_after < 40, res.max_error <= 0.01
    (242, True, True)
    >>> res.joint in sk.names
    True
    >>> smooth, cres = slerp.simplify_clip(clip, "1cm", cubic=True)
    >>> cres.keys_after < res.keys_after, cres.cubic_channels, cres.max_error <= 0.01
    (True, 2, True)
    >>> smooth.channel("hip", "rotation").interpolation
    'cubicspline'
    """
    if not isinstance(clip, Clip):
        raise TypeError(f"clip must be a slerp.Clip, got {type(clip).__name__}")
    if not isinstance(cubic, bool):
        raise TypeError(f"cubic must be a bool, got {cubic!r}")
    _check_quantize(quantize)
    unit = _unit(metres_per_unit)
    tol = length_tolerance(tolerance).metres
    d = length_tolerance(shell, "shell").metres
    tols = _joint_tolerances(clip, tol, joint_tolerances)
    dense = DENSE_SAMPLES
    grid, check = _grids(clip, dense)
    continuous = len(check) > len(grid)
    sk = clip.skeleton
    names = list(sk.names)
    roles = _roles(clip)
    own = dict(dense_channels or {})
    for jn, q in own.items():
        _check_quantize(q)
        roles[sk.index(jn), 0] = 1
    per = {**dict(channel_storage or {}), **own}
    for jn, q in per.items():
        _check_quantize(q)
        sk.index(jn)
    target = tols.copy()
    for attempt in range(1, ATTEMPTS + 1):
        if attempt > 1 and continuous:
            # between grid frames a continuous input is followed by chords: a finer grid
            dense *= 2
            grid, check = _grids(clip, dense)
        new, rounds = _reduce(
            clip,
            grid,
            roles,
            target / unit,
            d / unit,
            refit,
            quantize,
            cubic=cubic,
            prune=prune,
            dense_channels=per,
        )
        errors = _measure_between(clip, new, check, d, unit)
        excess = errors.max(axis=0) - tols if errors.size else np.zeros(len(names))
        if not (excess > 0).any():
            break
        if attempt == ATTEMPTS:
            j = int(np.argmax(excess))
            raise InvalidArgumentError(
                f"clip {clip.name!r}: joint {names[j]!r} stays {errors[:, j].max():.6g} m off, "
                f"above its tolerance {tols[j]:.6g} m, after {ATTEMPTS} attempts"
                + (f" (the {quantize} rotations cannot hold it)" if quantize else "")
            )
        # tighten the joints over by their excess (and a little more)
        target = np.where(excess > 0, np.maximum(target - 1.5 * excess, 0.0), target)
    rows = []
    key_times: dict[tuple[str, str], np.ndarray] = {}
    for (jn, path), c in clip.channels.items():
        nc = new.channel(jn, path)
        assert nc is not None
        is_cubic = bool(
            roles[sk.index(jn), CHANNEL_PATHS.index(path)] == 2
            and isinstance(nc, Channel)
            and nc.interpolation == "cubicspline"
        )
        rows.append(ChannelReduction(jn, path, len(c.times), len(nc.times), is_cubic))
        key_times[(jn, path)] = np.asarray(nc.times)
    return new, ClipSimplification(
        clip=clip.name,
        tolerance=tol,
        shell=d,
        tolerances=dict(zip(names, map(float, tols))),
        channels=rows,
        times=check,
        errors=errors,
        rounds=rounds,
        attempts=attempt,
        quantize=quantize,
        key_times=key_times,
    )


def _reduce(
    clip: Clip,
    grid: np.ndarray,
    roles: np.ndarray,
    tols: np.ndarray,
    shell: float,
    refit: bool,
    quantize: str | None,
    *,
    cubic: bool = False,
    prune: bool = True,
    dense_channels: Mapping[str, str] | None = None,
) -> tuple[Clip, int]:
    """One core reduction on ``grid`` (lengths in the clip's unit): the new clip, FK rounds.
    ``dense_channels``: joint → its rotation channel's storage (kept or reduced as
    ``roles`` says)."""
    sk = clip.skeleton
    names = list(sk.names)
    out: dict[str, dict[str | int, Any]] = {p: {} for p in CHANNEL_PATHS}
    rounds = 0
    if len(grid) and (roles == 2).any():
        chans, _, rounds = _core.reduce_clip(
            names,
            np.ascontiguousarray(sk.parents, dtype=np.int64),
            np.ascontiguousarray(grid),
            _pose_arrays(clip, grid),
            np.ascontiguousarray(roles),
            np.ascontiguousarray(tols, dtype=np.float64),
            float(shell),
            bool(refit),
            quantize,
            START,
            cubic=cubic,
            prune=bool(prune),
            kept=[(dense_channels or {}).get(n) for n in names],
        )
        for j, k, keys, values, tangents in chans:
            path = CHANNEL_PATHS[k]
            v = np.asarray(values)
            if tangents is not None:
                n = 4 if path == "rotation" else 3
                a, b = (np.asarray(x)[:, :n] for x in tangents)
                out[path][names[j]] = Channel(
                    grid[keys], v[:, :n], "cubicspline", in_tangents=a, out_tangents=b
                )
            elif path == "rotation":
                out[path][names[j]] = Channel(grid[keys], v, "slerp")
            else:
                out[path][names[j]] = Channel(grid[keys], v[:, :3], "linear")
    for (jn, kept_path), c in clip.channels.items():
        if jn not in out[kept_path]:
            own = (dense_channels or {}).get(jn) if kept_path == "rotation" else None
            out[kept_path][jn] = _kept(c, kept_path, own or quantize)
    new = Clip(sk, out["rotation"], out["translation"], out["scale"], name=clip.name)
    return new, int(rounds)


# --- clips in files ---------------------------------------------------------------------------


def scale_clip(clip: Clip, factor: float) -> Clip:
    """``clip`` with every length multiplied by ``factor`` (rest translations, translation
    keys and tangents): a BVH clip in metres is ``scale_clip(clip, metres_per_unit)``.

    >>> import slerp
    >>> sk = slerp.Skeleton(["a"], [-1], translations=[[0, 2, 0]])
    >>> c = slerp.Clip(sk, translations={"a": ([0.0, 1.0], [[0, 2, 0], [0, 4, 0]])})
    >>> scale_clip(c, 0.5).sample(1.0).translations.tolist()
    [[0.0, 2.0, 0.0]]
    """
    f = float(factor)
    sk = clip.skeleton
    new_sk = Skeleton(list(sk.names), sk.parents, sk.translations * f, sk.rotations, sk.scales)
    out: dict[str, dict[str | int, Any]] = {p: {} for p in CHANNEL_PATHS}
    for (jn, path), c in clip.channels.items():
        if path == "translation" and isinstance(c, Channel):
            tan = {}
            if c.in_tangents is not None and c.out_tangents is not None:
                tan = {"in_tangents": c.in_tangents * f, "out_tangents": c.out_tangents * f}
            c = Channel(c.times, c.values * f, c.interpolation, **tan)
        out[path][jn] = c
    return Clip(new_sk, out["rotation"], out["translation"], out["scale"], name=clip.name)


@dataclass
class WorldSimplifyResult:
    """What :func:`simplify_clips_to` wrote: the files, one :class:`ClipSimplification` per
    clip (its ``errors`` measured on the written file, read back, against the original in
    metres), the bytes of the input and of the output, the output format."""

    files: list[Path]
    clips: list[ClipSimplification]
    bytes_before: int
    bytes_after: int
    format: str

    @property
    def max_error(self) -> float:
        """The largest error of all clips, metres."""
        return max((c.max_error for c in self.clips), default=0.0)


def _bytes_of(doc: Document) -> int:
    return sum(p.stat().st_size for p in paths.input_files(doc) if p.exists())


def _write_encoded(files: list[tuple[Path, bytes]]) -> list[Path]:
    """Write what :func:`slerp.io.encode` made (the bytes just measured), atomically, as
    :func:`slerp.io.write` would (which would encode them again)."""
    with transaction() as tx:
        for k, (p, data) in enumerate(files):
            if k:  # a companion (a .bin) may live in a sub-folder of the output's
                p.parent.mkdir(parents=True, exist_ok=True)
            tx.add(p, data)
    return tx.written


def clips_output_refusal(dst: formats.Format) -> str | None:
    """Why clips simplified under a length bound cannot be written as the format ``dst``
    (whatever the document), or None: :func:`simplify_clips_to` refuses such an output before
    it reads a clip, and a folder run refuses it once, before any file is read.

    >>> from slerp.io import formats
    >>> clips_output_refusal(formats.get("glb")) is None
    True
    >>> clips_output_refusal(formats.get("bvh"))[:3]
    'BVH'
    """
    if dst.uniform_frames:
        return (
            f"{dst.title} stores one frame every frame time, so it cannot hold simplified "
            "keys; write glTF (-o out.glb), which holds every channel"
        )
    return None


def _denser(
    c: Clip,
    new: Clip,
    res: ClipSimplification,
    share: float,
    first: float,
    simplify: dict[str, Any],
    store: dict[str, Any],
) -> tuple[Clip, ClipSimplification, dict[str, str]]:
    """``new`` again with the rotation channels that :func:`storage.choose` finds cheaper as
    dense samples kept at every frame (the other keys chosen around them), where the file's
    channels then cost fewer bytes (:func:`storage.densify`, which tightens and retries
    where the bound cannot hold around them); else ``new`` as it is. The choice, and why
    dense storage was abandoned where it was, goes into the result's ``storage``."""
    tols = np.array([simplify["joint_tolerances"][n] for n in c.skeleton.names])
    new2, res2, choice = storage.densify(
        c,
        new,
        _grids(c)[0],
        tols,
        lambda x: _measure_between(c, x, res.times, simplify["shell"]),
        lambda want: simplify_clip(c, first, dense_channels=want, **simplify),
        share=share,
        **store,
    )
    if new2 is None:
        res.storage = choice
        return new, res, {}
    res2.storage = choice
    return new2, res2, choice.dense


def _store(
    doc: Document, chosen: dict[str, dict[str, str]], sparse: dict[str, dict[str, str]]
) -> None:
    """Give the rotation tracks that :func:`storage.choose` stored densely their own storage
    (``chosen``: clip → joint → ``"meshopt:BITS"`` / ``"int16"`` / ``"int8"``), and the
    other LINEAR / STEP rotation tracks theirs (``sparse``: clip → joint → storage,
    :func:`storage.choose_bits`)."""
    for i, t in enumerate(doc.tracks):
        q = chosen.get(t.animation or "", {}).get(t.joint or "")
        if q is None and t.method in ("slerp", "step"):
            q = sparse.get(t.animation or "", {}).get(t.joint or "")
        if q is None:
            continue
        if q.startswith("meshopt:"):
            st = Storage(5122, True, q)
        else:
            st = Storage(QUANTIZE_TYPES[q], True, q)
        doc.tracks[i] = replace(t, storage=st)


def simplify_clips_to(
    path: Any,
    doc: Document,
    tolerance: Any,
    *,
    shell: Any = DEFAULT_SHELL,
    joint_tolerances: Mapping[Any, Any] | None = None,
    bvh_unit: Any = "cm",
    quantize: str | None = None,
    refit: bool = True,
    cubic: bool = False,
    prune: bool = True,
    format: str | None = None,
    in_place: bool = False,
    progress: Callable[[], None] | None = None,
    compress: str | None = None,
    compress_bits: int | None = None,
    bvh_extras: bool = False,
    fold: bool = True,
    dense: bool = True,
) -> WorldSimplifyResult:
    """Simplify every clip of ``doc`` (:func:`simplify_clip`) and write the result to
    ``path``, atomically, with the bound measured on the written file itself.

    Lengths are metres: a BVH's clips are taken in ``bvh_unit`` (``"cm"``, ``"m"``, ``"in"``
    or metres per unit, as :func:`slerp.io.write`), and a BVH written as glTF first becomes
    the glTF document :func:`slerp.io.write` makes of it (node hierarchy, metres), into which
    the simplified clips go. The output is encoded, read back from a scratch folder and
    measured at every check time against the original (in metres); a clip that the file's
    storage (float32 times and translations, ``quantize``'s integers) pushed over is
    simplified again with its tolerances tightened by the excess (up to :data:`ATTEMPTS`
    times). ``cubic``: as :func:`simplify_clip`'s; the CUBICSPLINE channels are written as
    such and measured as the file plays them. A channel that holds its joint's rest value
    throughout is left out of a glTF output (:func:`drop_held`: its node holds the value).
    ``dense`` (glTF with ``quantize`` or ``compress``): each LINEAR rotation channel is
    stored as its sparse keys or as dense low-bit samples of the original at every grid
    frame on one shared time accessor, whichever costs fewer bytes within the channel's own
    error (:mod:`slerp.keyframes.storage`); the bound is measured on the file as always.
    A BVH written as glTF leaves out its nodes' ``extras.bvh`` (each joint's channel order,
    End Sites: what a later glTF → BVH conversion reads) unless ``bvh_extras``, and (``fold``,
    one clip) a channel that holds one value throughout goes into its node instead
    (:func:`slerp.keyframes.held.fold_constants`: the node's rest becomes that value; the
    BVH's own nodes hold only its offsets), counted as a channel of no keys.
    ``compress="meshopt"`` (glTF): the output's channels in ``EXT_meshopt_compression``
    streams, LINEAR / STEP rotations quantised by the quaternion filter at ``compress_bits``
    bits (:func:`slerp.io.write`; None: per channel, the fewest whose rounding alone, with
    the others', spends at most a third of each joint's tolerance — with ``quantize="int16"``
    int8 or int16 per channel — :func:`slerp.keyframes.storage.choose_bits`, reported in each
    clip's ``channel_storage``); the keys are chosen for exactly what the filter stores
    (``quantize="meshopt:BITS"`` in :func:`simplify_clip`) unless ``quantize`` says
    otherwise, and the bound is measured on what the file decodes to, as always.

    Raises
    ------
    FormatError
        The output is a BVH (one frame every frame time: no room for fewer keys), or a CSV /
        JSON file for clips that move translations or scales (those formats hold rotations
        only), or the storage keeps a clip over the bound.
    InvalidArgumentError
        A bad tolerance, joint, unit or ``quantize``; ``path`` is an input and not
        ``in_place``.
    """
    _check_quantize(quantize)
    tol = length_tolerance(tolerance)
    d = length_tolerance(shell, "shell")
    out = paths.check_output(path, doc, in_place=in_place)
    dst, src = formats.for_path(out, format), formats.find(doc.format)
    fmt = dst.name
    why = clips_output_refusal(dst)
    if why is not None:
        raise FormatError(why)
    if compress is not None and compress not in dst.compressions:
        raise FormatError(f"compress={compress!r}: {fmt} files have no such compression")
    if compress is None and compress_bits not in (None, 16):
        raise FormatError("compress_bits applies with compress='meshopt' (the quaternion filter)")
    metric = src is None or src.metres  # else lengths in the file's unit (BVH)
    unit = 1.0 if metric else metres_per_bvh_unit(bvh_unit)
    originals = doc.clips
    refs = [scale_clip(c, unit) if unit != 1.0 else c for c in originals]
    if any(
        not dst.holds(p) and len(ch.times) > 1
        for c in originals
        for (_, p), ch in c.channels.items()
    ):
        raise FormatError(
            f"{fmt.upper()} holds rotation tracks only, and these clips move translations or "
            f"scales too: the bound could not hold in the file; write glTF (-o out.glb)"
        )
    base = doc
    if not metric and dst.with_clips:  # BVH -> glTF: the clips go into the glTF document
        base = _scratch_read(encode(out, doc, format=fmt, bvh_unit=bvh_unit), out, fmt)
        if not bvh_extras:
            drop_bvh_extras(base)
    start = base.clips
    jt = dict(joint_tolerances or {})
    budget: list[dict[str, float]] = []
    for c in start:
        names = c.skeleton.names
        per = np.full(len(names), tol.metres)
        for joint, value in jt.items():
            per[c.skeleton.index(joint)] = length_tolerance(value, f"--joint {joint}").metres
        budget.append({n: float(v) for n, v in zip(names, per)})
    goal = [dict(b) for b in budget]
    undo: list[tuple[dict[str, Any], str, Any]] = []
    for attempt in range(1, ATTEMPTS + 1):
        unfold(undo)
        undo = []
        news: list[Clip] = []
        results: list[ClipSimplification] = []
        chosen: dict[str, dict[str, str]] = {}
        chosen_bits: dict[str, dict[str, str]] = {}
        for c, ref, g in zip(start, refs, goal):
            # the base clip differs from the original by the conversion's rounding: spend
            # that from the budget first
            t_ref = _checks(ref, _grids(ref)[1])
            lag = measure_clip(ref, c, t_ref, shell=d) if unit != 1.0 or base is not doc else None
            g2 = dict(g)
            if lag is not None and lag.size:
                for j, n in enumerate(c.skeleton.names):
                    g2[n] = max(0.0, g[n] - float(lag[:, j].max()))
            e, allow = None, np.zeros(len(c.skeleton))
            if compress is not None and dst.with_clips:  # translations on the filter's grid
                names = c.skeleton.names
                e, allow = storage.translation_grid(c, np.array([g2[n] for n in names]))
                g2 = {n: max(0.0, g2[n] - float(a)) for n, a in zip(names, allow)}
            first = min(g2.values()) if g2 else tol.metres
            bits = compress_bits or 16
            own_bits: dict[str, str] = {}
            if compress_bits is None and dst.with_clips and (compress or quantize == "int16"):
                own_bits = storage.choose_bits(
                    c,
                    np.array([g2[n] for n in c.skeleton.names]),
                    _grids(c)[0],
                    shell=d.metres,
                    compress=compress,
                    quantize=quantize,
                )
            chosen_bits[c.name] = own_bits
            new, res = simplify_clip(
                c,
                first,
                shell=d,
                joint_tolerances=g2,
                refit=refit,
                quantize=quantize or (f"meshopt:{bits}" if compress else None),
                cubic=cubic,
                prune=prune,
                channel_storage=own_bits,
            )
            if dst.with_clips and dense:
                new, res, chosen[c.name] = _denser(
                    c,
                    new,
                    res,
                    storage.DENSE_SHARE / 2 ** (attempt - 1),
                    first,
                    dict(
                        shell=d,
                        joint_tolerances=g2,
                        refit=refit,
                        quantize=quantize or (f"meshopt:{bits}" if compress else None),
                        cubic=cubic,
                        prune=prune,
                        channel_storage=own_bits,
                    ),
                    dict(compress=compress, bits=bits, quantize=quantize, sparse=own_bits),
                )
            if dst.with_clips:
                new, gone = drop_held(new)
                if fold and base is not doc and len(start) == 1:  # a BVH's nodes: constants in
                    new, folded, undo = fold_constants(base, new)
                    gone |= folded
                new = storage.round_translations(new, e)
                res.channels = [  # a channel left out holds no key in the file
                    replace(c, keys_after=0) if (c.joint, c.path) in gone else c
                    for c in res.channels
                ]
            res.channel_storage = dict(own_bits)
            news.append(new)
            results.append(res)
            if progress is not None and attempt == 1:
                progress()
        new_doc = with_clips(base, news, quantize=quantize)
        _store(new_doc, chosen, chosen_bits)
        kw: dict[str, Any] = {"bvh_unit": bvh_unit} if base is doc and not metric else {}
        encoded = encode(
            out, new_doc, format=fmt, compress=compress, compress_bits=compress_bits or 16, **kw
        )
        back = {c.name: c for c in _scratch_read(encoded, out, fmt).clips}
        over = False
        for k, (ref, res) in enumerate(zip(refs, results)):
            b = back[res.clip]
            err = _measure_between(ref, b, res.times, d)
            res.errors = err
            res.tolerances = dict(budget[k])
            worst = err.max(axis=0) if err.size else np.zeros(0)
            for j, n in enumerate(ref.skeleton.names):
                excess = float(worst[j]) - budget[k][n]
                if excess > 0:
                    over = True
                    goal[k][n] = max(0.0, goal[k][n] - 1.5 * excess)
        if not over:
            files = _write_encoded(encoded)
            return WorldSimplifyResult(
                files=files,
                clips=results,
                bytes_before=_bytes_of(doc),
                bytes_after=sum(len(b) for _, b in encoded),
                format=fmt,
            )
    worst_clip = max(results, key=lambda r: r.max_error)
    raise FormatError(
        f"clip {worst_clip.clip!r}: the written file stays {worst_clip.max_error:.6g} m off at "
        f"joint {worst_clip.joint!r}, above the tolerance, after {ATTEMPTS} attempts (the "
        f"file's storage{', ' + quantize if quantize else ''} cannot hold this bound)"
    )
