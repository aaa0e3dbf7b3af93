"""Foot contacts: :func:`find_contacts` says when each foot is on the floor (low and still),
from its world height and speed, with thresholds relative to the skeleton's own leg length
(so that a clip in centimetres and the same clip in metres give the same mask)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from slerp._array import as_real_array
from slerp._clip import ClipBase
from slerp.edit._base import bad, check_clip, height, key_times, number, positions
from slerp.edit.placement import vec3
from slerp.errors import NonFiniteError, TimesError

__all__ = [
    "CONTACT_HEIGHT",
    "CONTACT_SPEED",
    "MIN_CONTACT",
    "Contacts",
    "find_contacts",
    "leg_length",
]

#: The default height threshold: a foot is low while within this fraction of the leg length
#: (:func:`leg_length`) above the floor.
CONTACT_HEIGHT = 0.12
#: The default speed threshold: a foot is still while slower than this many leg lengths per
#: second.
CONTACT_SPEED = 0.6
#: The default shortest contact and shortest gap between two contacts, seconds.
MIN_CONTACT = 0.1


@dataclass(frozen=True)
class Contacts:
    """When each foot touches the floor, at given times (what :func:`find_contacts` returns).

    Attributes
    ----------
    times : ndarray, shape (T,)
        Sample times, seconds, increasing (float64).
    feet : tuple of str
        The feet's joint names, F of them.
    mask : ndarray, shape (F, T), bool
        Whether the foot is in contact at that time.
    positions : ndarray, shape (F, T, 3)
        The feet's world positions at ``times`` (float64).
    floor : float
        The floor's height along ``up``: the lowest foot height in the clip unless given.
    up : ndarray, shape (3,)
        The unit up axis.
    """

    times: np.ndarray
    feet: tuple[str, ...]
    mask: np.ndarray
    positions: np.ndarray
    floor: float
    up: np.ndarray

    def intervals(self, foot: str | int) -> list[tuple[int, int]]:
        """The contact intervals of one foot (by name or row) as ``(first, last)`` frame
        indices, inclusive, in time order."""
        f = self.feet.index(foot) if isinstance(foot, str) else int(foot)
        return runs(self.mask[f])


def runs(row: np.ndarray) -> list[tuple[int, int]]:
    """The runs of True in a 1-D bool array as ``(first, last)`` indices, inclusive."""
    r = np.asarray(row, dtype=bool)
    if r.size == 0:
        return []
    d = np.diff(np.concatenate([[False], r, [False]]).astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return [(int(a), int(b)) for a, b in zip(starts, ends)]


def _span(times: np.ndarray, a: int, b: int) -> float:
    """How long the frames ``a..b`` last: from ``times[a]`` to the frame after ``b`` (to
    ``times[b]`` for the last frame)."""
    return float(times[min(b + 1, times.shape[0] - 1)] - times[a])


def clean(row: np.ndarray, times: np.ndarray, min_duration: float) -> np.ndarray:
    """Gaps between two contacts shorter than ``min_duration`` filled, then contacts
    shorter than it removed (spans as :func:`_span`)."""
    r = np.array(row, dtype=bool)
    rs = runs(r)
    for (_, b0), (a1, _) in zip(rs, rs[1:]):
        if _span(times, b0 + 1, a1 - 1) < min_duration:
            r[b0 + 1 : a1] = True
    for a, b in runs(r):
        if _span(times, a, b) < min_duration:
            r[a : b + 1] = False
    return r


def leg_length(clip: ClipBase, feet: Sequence[str], times: Any = None) -> float:
    """The skeleton's leg length as the clip plays it: over the feet, the median over
    ``times`` (default the clip's frames) of the two world bone lengths above each foot
    (foot to parent to grandparent: shin and thigh for an ankle), averaged over the feet; the
    skeleton's rest size (:func:`slerp.edit._base.height`) halved for feet without two
    ancestors or when those bones have no length. Measured in the world, so a clip scaled at
    its root (:func:`slerp.edit.transform`) has its legs scaled too. An IK-controller foot
    (a child of the root, not of its shin) has no leg above it: give ``find_contacts`` its
    ``height`` and ``speed`` for such a rig."""
    t = key_times(clip) if times is None else np.asarray(times, dtype=np.float64)
    return _leg_length(clip, feet, positions(clip, t))


def _leg_length(clip: ClipBase, feet: Sequence[str], p: np.ndarray) -> float:
    """:func:`leg_length` from the world joint positions ``p`` (T, J, 3)."""
    sk = clip.skeleton
    par = sk.parents
    lengths = []
    for name in feet:
        j = sk.index(name)
        total, ok = np.zeros(p.shape[0]), True
        for _ in range(2):
            q = int(par[j])
            if q < 0:
                ok = False
                break
            total += np.linalg.norm(p[:, j] - p[:, q], axis=-1)
            j = q
        med = float(np.median(total)) if ok else 0.0
        if med > 0:
            lengths.append(med)
    if lengths:
        return float(np.mean(lengths))
    return height(clip) / 2


def check_feet(clip: ClipBase, feet: Any, arg: str = "feet") -> tuple[str, ...]:
    """Joint names (or indices), one foot each, as names; unknown ones named."""
    if isinstance(feet, (str, bytes)) or not isinstance(feet, Sequence):
        raise TypeError(f"{arg} must be a sequence of joint names, got {feet!r}")
    if len(feet) == 0:
        raise bad(arg, "is empty: give at least one foot joint")
    sk = clip.skeleton
    out = []
    for i, f in enumerate(feet):
        try:
            out.append(sk.names[sk.index(f)])
        except (TypeError, ValueError) as e:
            raise bad(f"{arg}[{i}]", f"({f!r}): {e}") from None
    if len(set(out)) != len(out):
        raise bad(arg, f"names a joint twice: {out}")
    return tuple(out)


def check_times(times: Any, arg: str = "times") -> np.ndarray:
    """1-D, finite, strictly increasing, not empty; float64."""
    t = np.array(as_real_array(times, arg), dtype=np.float64)
    if t.ndim != 1 or t.shape[0] < 1:
        raise bad(arg, f"must be 1-D and not empty, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        i = int(np.flatnonzero(~np.isfinite(t))[0])
        raise NonFiniteError(f"{arg}[{i}] contains NaN or infinity")
    step = np.flatnonzero(~(t[1:] > t[:-1]))
    if step.size:
        i = int(step[0])
        raise TimesError(f"{arg}[{i + 1}] is not after {arg}[{i}]: times must increase")
    return t


def find_contacts(
    clip: ClipBase,
    feet: Sequence[str],
    *,
    times: Any = None,
    up: Any = (0.0, 1.0, 0.0),
    floor: float | None = None,
    height: float | None = None,
    speed: float | None = None,
    min_duration: float = MIN_CONTACT,
) -> Contacts:
    """When each foot is on the floor: low and still.

    A foot is in contact at a time when its world height above the floor is at most
    ``height`` and its speed at most ``speed``; then gaps between two contacts shorter than
    ``min_duration`` are filled (a one-frame jitter in a stance) and contacts shorter than
    it removed (a swing foot passing low). A run of frames ``i..j`` lasts
    ``times[j + 1] − times[i]`` (``times[j] − times[i]`` when ``j`` is the last frame).

    Parameters
    ----------
    clip : Clip
    feet : sequence of str
        The foot joints (ankles, toes), one row of the mask each.
    times : array_like, shape (T,), optional
        Strictly increasing sample times; default the clip's frames (every key time of any
        channel).
    up : array_like, shape (3,)
        The up axis (any non-zero length).
    floor : float, optional
        The floor's height along ``up``; default the lowest height of any of the feet at
        ``times``.
    height : float, optional
        The largest height above the floor of a foot in contact, in the clip's length unit;
        default ``CONTACT_HEIGHT`` (0.12) × the leg length (:func:`leg_length`).
    speed : float, optional
        The largest speed (length unit per second) of a foot in contact, from central
        differences of its positions over ``times`` (one-sided at the ends); default
        ``CONTACT_SPEED`` (0.6) leg lengths per second.
    min_duration : float
        Seconds (default 0.1): the shortest contact kept and the shortest gap kept.

    Returns
    -------
    Contacts

    Raises
    ------
    InvalidArgumentError
        An unknown foot joint (named, with its place in ``feet``), a bad threshold, a zero
        ``up``.
    TimesError, NonFiniteError
        ``times`` not strictly increasing or not finite, naming the index.

    Examples
    --------
    A foot that stands for a second, lifts for half a second and stands again:

    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["hip", "knee", "ankle"], [-1, 0, 1],
    ...                     translations=[[0, 1, 0], [0, -0.5, 0], [0, -0.45, 0]])
    >>> t = np.arange(0, 2.5, 1 / 30)
    >>> lift = np.clip(np.sin(np.pi * (t - 1.0) / 0.5), 0, None) * (t > 1.0) * (t < 1.5)
    >>> hip = np.stack([0 * t, 1 + 0.3 * lift, 0 * t], axis=1)
    >>> clip = slerp.Clip(sk, translations={"hip": (t, hip)})
    >>> c = slerp.edit.find_contacts(clip, ["ankle"])
    >>> c.mask.shape, c.intervals("ankle")
    ((1, 75), [(0, 29), (46, 74)])
    """
    check_clip("clip", clip)
    names = check_feet(clip, feet)
    u = vec3("up", up, nonzero=True)
    u = u / np.linalg.norm(u)
    t = key_times(clip) if times is None else check_times(times)
    md = number("min_duration", min_duration, nonneg=True)
    sk = clip.skeleton
    idx = [sk.index(n) for n in names]
    every = positions(clip, t)
    p = every[:, idx].transpose(1, 0, 2)  # (F, T, 3)
    h = p @ u
    fl = float(np.min(h)) if floor is None else number("floor", floor)
    size = _leg_length(clip, names, every)
    hmax = CONTACT_HEIGHT * size if height is None else number("height", height, nonneg=True)
    vmax = CONTACT_SPEED * size if speed is None else number("speed", speed, nonneg=True)
    if t.shape[0] >= 2:
        v = np.linalg.norm(np.gradient(p, t, axis=1), axis=-1)
    else:
        v = np.zeros(h.shape)
    raw = (h - fl <= hmax) & (v <= vmax)
    mask = np.stack([clean(r, t, md) for r in raw]) if raw.size else raw
    ro = [t.copy(), mask, p]
    for a in ro:
        a.flags.writeable = False
    u.flags.writeable = False
    return Contacts(ro[0], names, ro[1], ro[2], fl, u)
