"""Clips end to end and cycles: :func:`join` (with a crossfade), :func:`close_loop` (the last
pose meets the first) and :func:`phase_crossfade` (two cycles blended by normalised phase).

Blends use the smoothstep weight ``w(x) = 3x² − 2x³`` over the blend (0 → 1, flat at both
ends, so the motion's velocity does not jump where a blend starts or ends) and
:func:`slerp.blend` per joint (rotations by slerp on the shorter arc, translations and scales
linearly).
"""

from __future__ import annotations

import numpy as np

from slerp._clip import ClipBase
from slerp.algebra import canonical as canonical_q
from slerp.algebra import inverse, multiply, power
from slerp.edit._base import (
    C,
    EditReport,
    Keys,
    bad,
    change,
    check_clip,
    check_grid,
    height,
    key_times,
    keys_of,
    number,
    positions,
    rebuild,
)
from slerp.edit.timing import _cut, shift
from slerp.skeleton import Pose, blend

__all__ = ["close_loop", "join", "phase_crossfade"]

_PATHS = ("rotation", "translation", "scale")


def smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    out: np.ndarray = x * x * (3.0 - 2.0 * x)
    return out


def _same_skeleton(a: ClipBase, b: ClipBase, arg: str) -> None:
    sa, sb = a.skeleton, b.skeleton
    if sa is sb:
        return
    diff = []
    for j in range(max(len(sa), len(sb))):
        na = sa.names[j] if j < len(sa) else None
        nb = sb.names[j] if j < len(sb) else None
        if (
            na != nb
            or sa.parents[j] != sb.parents[j]
            or not np.allclose(
                sa.translations[j], sb.translations[j], rtol=0, atol=1e-9 * height(a)
            )
        ):
            diff.append(f"{j}: {na!r} / {nb!r}")
    if diff:
        raise bad(
            arg,
            f"animates another skeleton: {len(diff)} joint(s) differ (index: name here / "
            f"there, or their parent or rest offset): {', '.join(diff[:12])}"
            f"{', ...' if len(diff) > 12 else ''}",
        )


def _frame_step(times: np.ndarray) -> float | None:
    d = np.diff(times)
    return float(np.median(d)) if d.size else None


def _channels_from_poses(
    clip: C,
    times: np.ndarray,
    pose: Pose,
    used: set[tuple[int, str]],
    steps: set[tuple[int, str]],
) -> dict[tuple[int, str], Keys]:
    out = {}
    for j, path in used:
        v = getattr(pose, path + "s")[:, j]
        m = "step" if (j, path) in steps else ("slerp" if path == "rotation" else "linear")
        out[(j, path)] = Keys(times.copy(), np.ascontiguousarray(v), m)
    return out


def join(a: C, b: ClipBase, crossfade: float = 0.0, *, gap: float | None = None) -> C:
    """``b`` played after ``a``, with a crossfade of ``crossfade`` seconds.

    With a crossfade ``c > 0``, ``b`` starts at ``a.end − c`` and over ``[a.end − c, a.end]``
    the pose is ``blend(a(t), b(t), w)`` with the smoothstep weight; with ``c = 0``, ``b``
    starts ``gap`` seconds after ``a`` ends (default ``a``'s frame step, the median step of
    its key times, so two takes of one rate join on one frame grid). Every channel is keyed
    at the union of both clips' key times (``b``'s shifted) and the blend's ends, with the
    clips' values there (``slerp`` rotations, ``linear`` vectors; ``step`` where both are),
    so outside the blend the result plays each clip exactly for those methods; the report
    measures the change against ``a`` before the blend and ``b`` after it, and records the
    largest change inside the blend (against ``a``).

    Raises
    ------
    InvalidArgumentError
        ``crossfade`` < 0, not finite, or longer than either clip; clips of different
        skeletons (the differing joints listed); ``gap`` ≤ 0.

    Examples
    --------
    >>> import slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> walk = slerp.Clip(sk, translations={"a": ([0.0, 1.0], [[0, 0, 0], [1, 0, 0]])})
    >>> both = slerp.edit.join(walk, walk, 0.5)
    >>> both.start, both.end
    (0.0, 1.5)
    """
    check_clip("a", a)
    check_clip("b", b)
    _same_skeleton(a, b, "b")
    c = number("crossfade", crossfade, nonneg=True)
    for arg, x in (("a", a), ("b", b)):
        if c > x.duration:
            raise bad("crossfade", f"of {c:g} s is longer than clip {arg} ({x.duration:g} s)")
    ta = key_times(a)
    if c == 0:
        if gap is None:
            g = _frame_step(ta) or _frame_step(key_times(b))
            if g is None:
                raise bad("gap", "is needed: neither clip has two key times to take a step from")
        else:
            g = number("gap", gap, positive=True)
        b2 = shift(b, a.end + g - b.start)
    else:
        if gap is not None:
            raise bad("gap", "is only for a join without a crossfade")
        b2 = shift(b, a.end - c - b.start)
    tb = key_times(b2)
    s0, e0 = a.end - c, a.end
    before = ta[ta < s0] if c > 0 else ta
    after = tb[tb > e0] if c > 0 else tb
    inside = (
        np.unique(np.concatenate([[s0, e0], ta[(ta >= s0)], tb[tb <= e0]]))
        if c > 0
        else np.array([])
    )
    times = np.concatenate([before, inside, after])
    ka, kb = keys_of(a), keys_of(b2)
    used = set(ka) | set(kb)
    steps = {
        key
        for key in used
        if all(k.method == "step" for k in (ka.get(key), kb.get(key)) if k is not None)
    }
    pa = a.sample(np.concatenate([before, inside]))
    pb = b2.sample(np.concatenate([inside, after]))
    nb, ni = before.shape[0], inside.shape[0]
    if ni:
        w = smoothstep((inside - s0) / c)
        mid = blend(_rows(pa, nb, nb + ni), _rows(pb, 0, ni), w)
    parts = [_rows(pa, 0, nb)] + ([mid] if ni else []) + [_rows(pb, ni, ni + after.shape[0])]
    pose = Pose._of(*(np.concatenate([getattr(p, x + "s") for p in parts]) for x in _PATHS))
    res = rebuild(a, _channels_from_poses(a, times, pose, used, steps), None, name=a.name)
    exact = all(
        k.method in ("step", "slerp", "linear") and not k.track
        for k in [*ka.values(), *kb.values()]
    )
    ga = check_grid(ta, a.start, s0)
    gb = check_grid(tb, e0 if c > 0 else b2.start, b2.end)
    err = 0.0
    if not exact:
        err = max(
            change(positions(res, ga), positions(a, ga)),
            change(positions(res, gb), positions(b2, gb)),
        )
    blend_change = change(positions(res, inside), positions(a, inside)) if ni else 0.0
    res._edits = a.edits + (
        EditReport(
            "join",
            exact,
            err,
            "the keys and midpoints of a before the blend and of b after it",
            {"blend": (s0, e0), "b_offset": b2.start - b.start, "blend_change": blend_change},
        ),
    )
    return res


def _rows(p: Pose, i: int, j: int) -> Pose:
    return Pose._of(p.rotations[i:j], p.translations[i:j], p.scales[i:j])


def close_loop(clip: C, blend_time: float) -> C:
    """``clip`` with its end blended over ``blend_time`` seconds into its first pose, so that
    ``extrapolate="cycle"`` plays without a jump.

    Over ``[end − L, end]``, with the smoothstep weight ``w`` (0 at ``end − L``, 1 at the
    end), every joint's rotation becomes ``q(t) ⊗ Δ^w`` with ``Δ = q(end)⁻¹ ⊗ q(start)``
    (canonical: the shorter way), translations and scales ``v(t) + w·(v(start) − v(end))``;
    the last key is the first key's value exactly. Keys before ``end − L`` are untouched (a
    channel whose method depends on neighbouring keys is keyed at its keys and the blend's
    with slerp / linear, and the report measures the change there). The report records the
    largest change inside the blend and the jump at the seam before and after.

    Raises
    ------
    InvalidArgumentError
        ``blend_time`` ≤ 0, not finite, or longer than the clip.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> xs = [[0, 0, 0], [1, 0, 0], [0.5, 0, 0]]
    >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 1.0, 2.0], xs)})
    >>> loop = slerp.edit.close_loop(clip, 1.0)
    >>> loop.channel("a", "translation").values
    array([[0., 0., 0.],
           [1., 0., 0.],
           [0., 0., 0.]])
    """
    check_clip("clip", clip)
    L = number("blend_time", blend_time, positive=True)
    if L > clip.duration:
        raise bad("blend_time", f"of {L:g} s is longer than the clip ({clip.duration:g} s)")
    t0, t1 = clip.start, clip.end
    s0 = t1 - L
    grid = key_times(clip)
    region = np.unique(np.concatenate([[s0, t1], grid[grid > s0]]))
    ends = clip.sample(np.array([t0, t1]))
    reg = clip.sample(region)
    w = smoothstep((region - s0) / L)
    out = {}
    exact = True
    for (j, path), k in keys_of(clip).items():
        cur = getattr(reg, path + "s")[:, j]
        first, last = getattr(ends, path + "s")[:, j]
        if path == "rotation":
            d = canonical_q(multiply(inverse(last), first))
            v = np.asarray(multiply(cur, power(d, w)))
            v[-1] = first
        else:
            v = cur + w[:, None] * (first - last)
            v[-1] = first
        if k.local and k.in_tangents is None:
            head, _ = _cut(k, t0, s0, path)
            keep = head.times < s0
            out[(j, path)] = Keys(
                np.concatenate([head.times[keep], region]),
                np.concatenate([head.values[keep], v]),
                k.method,
                track=k.track,
            )
        else:
            exact = False
            tk = np.unique(np.concatenate([k.times[k.times < s0], region]))
            vals = getattr(clip.sample(tk[tk < s0]), path + "s")[:, j]
            out[(j, path)] = Keys(
                tk, np.concatenate([vals, v]), "slerp" if path == "rotation" else "linear"
            )
    res = rebuild(clip, out, None)
    gb = check_grid(grid, t0, s0)
    err = 0.0 if exact else change(positions(res, gb), positions(clip, gb))
    pe = positions(clip, np.array([t0, t1]))
    pr = positions(res, np.array([t0, t1]))
    rep = EditReport(
        "close_loop",
        exact,
        err,
        f"the keys and midpoints before the blend [{s0:g}, {t1:g}]",
        {
            "blend": (s0, t1),
            "blend_change": change(positions(res, region), positions(clip, region)),
            "seam_before": change(pe[:1], pe[1:]),
            "seam_after": change(pr[:1], pr[1:]),
        },
    )
    res._edits = clip.edits + (rep,)
    return res


def _check_cycle(x: ClipBase, arg: str, tol: float) -> float:
    p = positions(x, np.array([x.start, x.end]))
    gap = change(p[:1], p[1:])
    if not x.duration > 0 or gap > tol:
        raise bad(
            arg,
            f"has no cycle: its last pose is {gap:.3g} from its first (tolerance {tol:.3g}); "
            f"close it first (slerp.edit.close_loop, and split_root_motion for travel)",
        )
    return gap


def phase_crossfade(
    a: C,
    b: ClipBase,
    cycles: float = 1.0,
    *,
    fps: float | None = None,
    tolerance: float | None = None,
) -> C:
    """A crossfade from cycle ``a`` to cycle ``b`` by normalised phase, over ``cycles``
    cycles, so two walk cycles of different lengths stay in step.

    The phase ``φ`` runs from 0 to ``n = cycles``; the weight is ``w = smoothstep(φ/n)``;
    the cycle length ``T(φ) = (1 − w)·T_a + w·T_b`` sets the pace, ``dt/dφ = T(φ)``, so
    ``t(φ) = T_a φ + (T_b − T_a)·n·(x³ − x⁴/2)`` with ``x = φ/n``. At each output time the
    pose is ``blend(a(a.start + frac(φ)·T_a), b(b.start + frac(φ)·T_b), w)``: both clips at
    the same point of their cycle. The output has frames at ``fps`` (default the higher key
    rate of the two), slerp rotations and linear vectors; it starts at ``a``'s first pose
    and ends at ``b``'s.

    Raises
    ------
    InvalidArgumentError
        A clip that is no cycle (its last pose farther than ``tolerance`` from its first;
        default 1e-6 of the skeleton's size), ``cycles`` ≤ 0, clips of different skeletons.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> xa, xb = [[0, 0, 0], [1, 0, 0], [0, 0, 0]], [[0, 0, 0], [3, 0, 0], [0, 0, 0]]
    >>> ka = slerp.Clip(sk, translations={"a": ([0.0, 0.5, 1.0], xa)})
    >>> kb = slerp.Clip(sk, translations={"a": ([0.0, 1.0, 2.0], xb)})
    >>> x = slerp.edit.phase_crossfade(ka, kb, 2, fps=10)
    >>> round(x.duration, 12)   # 2 cycles whose length goes from 1 to 2 s
    3.0
    """
    check_clip("a", a)
    check_clip("b", b)
    _same_skeleton(a, b, "b")
    n = number("cycles", cycles, positive=True)
    tol = 1e-6 * height(a) if tolerance is None else number("tolerance", tolerance, nonneg=True)
    gaps = (_check_cycle(a, "a", tol), _check_cycle(b, "b", tol))
    Ta, Tb = a.duration, b.duration
    if fps is None:
        steps = [s for s in (_frame_step(key_times(a)), _frame_step(key_times(b))) if s]
        rate = 1.0 / min(steps) if steps else 30.0
    else:
        rate = number("fps", fps, positive=True)

    def t_of(phi: np.ndarray) -> np.ndarray:
        x = phi / n
        return Ta * phi + (Tb - Ta) * n * (x**3 - x**4 / 2)

    total = float(t_of(np.array([n]))[0])
    from slerp import limits

    m = limits.frame_count(total, rate, "phase_crossfade", len(a.skeleton))
    ts = np.arange(m) / rate
    ts = ts[ts < total - 1e-9 / rate]
    ts = np.append(ts, total)
    # φ(t): t(φ) is increasing (dt/dφ = T(φ) > 0); a table, then Newton steps to rounding
    table = np.linspace(0.0, n, 64 * int(np.ceil(n)) + 1)
    phi = np.interp(ts, t_of(table), table)
    for _ in range(8):
        w = smoothstep(phi / n)
        phi = np.clip(phi - (t_of(phi) - ts) / ((1 - w) * Ta + w * Tb), 0.0, n)
    phi[0], phi[-1] = 0.0, n
    frac = phi - np.floor(phi)
    frac[-1] = 1.0 if n == np.floor(n) else frac[-1]
    w = smoothstep(phi / n)
    pa = a.sample(a.start + frac * Ta)
    pb = b.sample(b.start + frac * Tb)
    pose = blend(pa, pb, w)
    ka, kb = keys_of(a), keys_of(b)
    used = set(ka) | set(kb)
    res = rebuild(a, _channels_from_poses(a, ts, pose, used, set()), None)
    ends = change(positions(res, ts[:1]), positions(a, np.array([a.start])))
    ends = max(
        ends,
        change(
            positions(res, ts[-1:]),
            positions(b, np.array([b.end if frac[-1] == 1.0 else b.start + frac[-1] * Tb])),
        ),
    )
    res._edits = a.edits + (
        EditReport(
            "phase_crossfade",
            False,
            ends,
            "the first frame (a's start) and the last (b at the same phase)",
            {"cycles": n, "periods": (Ta, Tb), "cycle_gaps": gaps},
        ),
    )
    return res
