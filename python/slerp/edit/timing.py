"""Edits of a clip's time line: :func:`trim`, :func:`shift`, :func:`retime`, :func:`reverse`.

Each returns a new :class:`slerp.Clip` with an :class:`~slerp.edit.EditReport` appended to
its :attr:`~slerp.Clip.edits`. Translations, scales and rotations are treated alike; a
channel's interpolation is kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp._clip import ClipBase
from slerp.edit._base import (
    C,
    EditReport,
    Keys,
    bad,
    change,
    check_clip,
    check_grid,
    key_times,
    keys_of,
    number,
    positions,
    rebuild,
    sample_keys,
)

__all__ = ["retime", "reverse", "shift", "trim"]


def _hermite(k: Keys, t: float) -> tuple[np.ndarray, np.ndarray]:
    """A cubic-spline channel's (unnormalised) value and derivative at ``t`` inside its
    keys: glTF's Hermite segment and its time derivative."""
    assert k.in_tangents is not None and k.out_tangents is not None
    i = int(np.clip(np.searchsorted(k.times, t, side="right") - 1, 0, k.times.shape[0] - 2))
    d = k.times[i + 1] - k.times[i]
    u = (t - k.times[i]) / d
    v0, v1, b0, a1 = k.values[i], k.values[i + 1], k.out_tangents[i], k.in_tangents[i + 1]
    u2, u3 = u * u, u * u * u
    p = (2 * u3 - 3 * u2 + 1) * v0 + d * (u3 - 2 * u2 + u) * b0 + (-2 * u3 + 3 * u2) * v1
    p = p + d * (u3 - u2) * a1
    dp = ((6 * u2 - 6 * u) * v0 + (-6 * u2 + 6 * u) * v1) / d
    dp = dp + (3 * u2 - 4 * u + 1) * b0 + (3 * u2 - 2 * u) * a1
    return p, dp


def _put(xs: list[np.ndarray], x: np.ndarray, first: bool) -> None:
    if first:
        xs.insert(0, x)
    else:
        xs.append(x)


def _cut(k: Keys, a: float, b: float, path: str) -> tuple[Keys, bool]:
    """The channel restricted to ``[a, b]``, a key sampled at a boundary that falls between
    keys; whether that is exactly the same curve there."""
    t = k.times
    inside = (t >= a) & (t <= b)
    n = t.shape[0]
    if n == 1 or not inside.any() and (b < t[0] or a > t[-1]):
        # a constant, or a channel wholly outside: its clamped value, held
        v = sample_keys(k, np.array([min(max(a, t[0]), t[-1])]), path)
        return Keys(np.array([max(a, t[0]) if b >= t[0] else a]), v, k.method, track=None), True
    times = [t[inside]]
    values = [k.values[inside]]
    tin = None if k.in_tangents is None else [k.in_tangents[inside]]
    tout = None if k.out_tangents is None else [k.out_tangents[inside]]
    exact = k.local or k.method == "cubicspline" and path != "rotation"
    for edge, first in ((a, True), (b, False)):
        if not (t[0] < edge < t[-1]) or np.any(t == edge):
            continue
        if k.method == "cubicspline":
            p, dp = _hermite(k, edge)
            if path == "rotation":
                n_ = float(np.linalg.norm(p))
                p, dp = p / n_, dp / n_
            v = p[None]
            assert tin is not None and tout is not None
            _put(tin, dp[None], first)
            _put(tout, dp[None], first)
        else:
            v = sample_keys(k, np.array([edge]), path)
        _put(times, np.array([edge]), first)
        _put(values, v, first)
    out = Keys(
        np.concatenate(times),
        np.concatenate(values),
        k.method,
        None if tin is None else np.concatenate(tin),
        None if tout is None else np.concatenate(tout),
        k.track,
    )
    return out, exact


def _measured(
    op: str,
    exact: bool,
    old: ClipBase,
    new: ClipBase,
    t_old: np.ndarray,
    t_new: np.ndarray,
    what: str,
) -> EditReport:
    if exact:
        return EditReport(op, True, 0.0, what)
    return EditReport(op, False, change(positions(new, t_new), positions(old, t_old)), what)


def trim(
    clip: C,
    start: float | None = None,
    end: float | None = None,
    *,
    frames: tuple[int, int] | None = None,
    rebase: bool = False,
) -> C:
    """The part of ``clip`` from ``start`` to ``end`` (both included).

    Every channel keeps its keys inside the range; where a boundary falls between two keys it
    gets a key there, equal to the channel sampled there, so the trimmed clip plays what the
    clip played over the range. That is exact for ``step`` and ``slerp`` rotations and every
    translation and scale (a cubic-spline vector is split into two Hermite segments with the
    derivative at the cut as tangents); for the other rotation methods (``squad``,
    ``bezier``, ``rotation_spline`` and glTF cubic splines depend on neighbouring keys;
    ``nlerp``, ``lin_mat`` and ``lin_euler`` segments do not split into two of their kind)
    the segments at the ends change, and the report says by how much (object space,
    measured at the keys and midpoints inside the range).

    Parameters
    ----------
    clip : Clip
    start, end : float, optional
        Times (default the clip's own start and end), ``start < end``, inside the clip.
    frames : (int, int), optional
        Instead of times: the first and last frame (inclusive, 0-based; negative counts from
        the end) of the clip's frame grid, the sorted union of its channels' key times.
    rebase : bool
        Shift the result to start at 0 (three.js's ``subclip`` does).

    Raises
    ------
    InvalidArgumentError
        A range outside the clip, empty (``start >= end``), or both times and frames given;
        the message names the argument.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 2.0], [[0, 0, 0], [2, 0, 0]])})
    >>> part = slerp.edit.trim(clip, 0.5, 1.0)
    >>> part.channel("a", "translation").values
    array([[0.5, 0. , 0. ],
           [1. , 0. , 0. ]])
    >>> print(part.edits[-1])
    trim: exact
    """
    check_clip("clip", clip)
    grid = key_times(clip)
    if frames is not None:
        if start is not None or end is not None:
            raise bad("frames", "cannot be given with start or end: give times or frames")
        if not (isinstance(frames, tuple) and len(frames) == 2):
            raise TypeError(f"frames must be a pair (first, last) of ints, got {frames!r}")
        f0, f1 = (int(number("frames", f)) for f in frames)
        n = grid.shape[0]
        f0, f1 = (f + n if f < 0 else f for f in (f0, f1))
        for f in (f0, f1):
            if not 0 <= f < n:
                raise bad("frames", f"{frames!r} is outside the clip's {n} frames (0..{n - 1})")
        if f0 >= f1:
            raise bad("frames", f"{frames!r} is empty: the first frame must be before the last")
        a, b = float(grid[f0]), float(grid[f1])
    else:
        a = clip.start if start is None else number("start", start)
        b = clip.end if end is None else number("end", end)
        for arg, x in (("start", a), ("end", b)):
            if not clip.start <= x <= clip.end:
                raise bad(arg, f"{x:g} is outside the clip [{clip.start:g}, {clip.end:g}] s")
        if not a < b:
            raise bad("end", f"{b:g} is not after start {a:g}: the range is empty")
    exact = True
    chans = {}
    for key, k in keys_of(clip).items():
        chans[key], ok = _cut(k, a, b, key[1])
        exact &= ok
    res = rebuild(clip, chans, None)
    t = check_grid(grid, a, b)
    rep = _measured("trim", exact, clip, res, t, t, f"the keys and midpoints in [{a:g}, {b:g}]")
    res._edits = clip.edits + (
        EditReport(rep.operation, rep.exact, rep.max_change, rep.measured_on, {"range": (a, b)}),
    )
    if rebase:
        res = shift(res, -a)
        res._edits = res._edits[:-1]
    return res


def _map_times(clip: ClipBase, f: Any, scale: float) -> dict[tuple[int, str], Keys]:
    """Every channel with times ``f(times)`` (increasing) and tangents times ``scale`` (the
    derivative of the old time with respect to the new)."""
    out = {}
    for key, k in keys_of(clip).items():
        k.times = f(k.times)
        if k.in_tangents is not None and k.out_tangents is not None:
            k.in_tangents = k.in_tangents * scale
            k.out_tangents = k.out_tangents * scale
        out[key] = k
    return out


def shift(clip: C, offset: float) -> C:
    """``clip`` played ``offset`` seconds later: every key time plus ``offset`` (exact).

    Examples
    --------
    >>> import slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 1.0], [[0, 0, 0], [1, 0, 0]])})
    >>> slerp.edit.shift(clip, 2.5).start
    2.5
    """
    check_clip("clip", clip)
    d = number("offset", offset)
    chans = _map_times(clip, lambda t: t + d, 1.0)
    return rebuild(clip, chans, EditReport("shift", True, 0.0, "", {"offset": d}))


def retime(clip: C, speed: float | None = None, *, duration: float | None = None) -> C:
    """``clip`` played ``speed`` times as fast (or stretched to ``duration``), from its start.

    The new clip at time ``t`` is the old one at ``start + (t − start)·speed``: key times map
    to ``start + (t_k − start)/speed``, cubic-spline tangents (per unit time) are multiplied by
    ``speed``. Exact for every method whose segments depend on keys but not on the time scale
    (all but ``rotation_spline`` and Kochanek–Bartels tracks, which are measured and reported).

    Raises
    ------
    InvalidArgumentError
        ``speed`` or ``duration`` ≤ 0 or not finite, both or neither given, a clip of zero
        duration retimed to a duration.

    Examples
    --------
    >>> import slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 1.0], [[0, 0, 0], [1, 0, 0]])})
    >>> slerp.edit.retime(clip, 2.0).end, slerp.edit.retime(clip, duration=4.0).end
    (0.5, 4.0)
    """
    check_clip("clip", clip)
    if (speed is None) == (duration is None):
        raise bad("speed", "or duration: give exactly one")
    if duration is not None:
        dur = number("duration", duration, positive=True)
        if not clip.duration > 0:
            raise bad("duration", "cannot be reached: the clip lasts 0 s")
        s = clip.duration / dur
    else:
        s = number("speed", speed, positive=True)
    t0 = clip.start
    chans = _map_times(clip, lambda t: t0 + (t - t0) / s, s)
    if duration is not None:  # the end exactly where asked
        for k in chans.values():
            if k.times[-1] == t0 + (clip.end - t0) / s:
                k.times[-1] = t0 + float(duration)
    exact = all(k.method != "rotation_spline" and not k.track for k in chans.values())
    res = rebuild(clip, chans, None)
    t = check_grid(key_times(clip), clip.start, clip.end)
    rep = _measured("retime", exact, clip, res, t, t0 + (t - t0) / s, "the keys and midpoints")
    res._edits = clip.edits + (
        EditReport(rep.operation, rep.exact, rep.max_change, rep.measured_on, {"speed": s}),
    )
    return res


def reverse(clip: C) -> C:
    """``clip`` played backwards: at ``t`` the new clip is the old one at ``start + end − t``.

    Keys are mirrored in time (a key at ``t_k`` moves to ``start + end − t_k``); cubic-spline
    in- and out-tangents swap and change sign; a ``step`` channel holds each key over the
    mirrored interval (its values move one key along). Exact for ``step``, ``slerp``,
    ``nlerp``, glTF cubic splines and every translation and scale; the other methods are
    measured and reported. Reversing twice
    gives the clip back.

    Examples
    --------
    >>> import slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> xs = [[0, 0, 0], [1, 0, 0], [0, 5, 0]]
    >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 1.0, 3.0], xs)})
    >>> slerp.edit.reverse(clip).channel("a", "translation").times
    array([0., 2., 3.])
    """
    check_clip("clip", clip)
    t0, t1 = clip.start, clip.end
    exact = True
    chans = {}
    for key, k in keys_of(clip).items():
        times = (t0 + t1 - k.times)[::-1].copy()
        if k.times.shape[0] == 1:
            times = t0 + t1 - k.times
        v = k.values[::-1].copy()
        if k.method == "step" and v.shape[0] > 1:
            v = np.concatenate([v[1:], v[-1:]])
        tin = tout = None
        if k.in_tangents is not None and k.out_tangents is not None:
            tin, tout = -k.out_tangents[::-1].copy(), -k.in_tangents[::-1].copy()
        chans[key] = Keys(times, v, k.method, tin, tout, k.track)
        exact &= k.local or k.method in ("nlerp", "cubicspline")
    res = rebuild(clip, chans, None)
    t = check_grid(key_times(clip), t0, t1)
    # a step holds the key before: compare just after each key (not at the instant)
    t = t[(t > t0) & (t < t1)] if t.shape[0] > 2 else t
    rep = _measured("reverse", exact, clip, res, t, t0 + t1 - t, "the keys and midpoints")
    res._edits = clip.edits + (rep,)
    return res
