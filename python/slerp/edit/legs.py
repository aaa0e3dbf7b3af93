"""Planted feet: :func:`plant_feet` holds each leg's end where it landed during its contacts
(:func:`slerp.edit.find_contacts`), by an analytic two-bone IK on the thigh and shin
(:func:`slerp.two_bone_ik`), blended in and out; a :class:`Leg` names the joints, including
IK-controller feet that are not children of the shin (Blender rigs exported to glTF)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from slerp._array import as_real_array
from slerp.algebra import inverse, multiply, unflip
from slerp.edit._base import C, EditReport, Keys, bad, check_clip, keys_of, number, rebuild
from slerp.edit.contacts import check_times, runs
from slerp.edit.placement import vec3
from slerp.errors import DegenerateError, SlerpError
from slerp.skeleton import Pose, Skeleton, forward_kinematics
from slerp.vectors import rotate, two_bone_ik

__all__ = ["Leg", "plant_feet"]

#: A knee whose side (the thigh's part perpendicular to the hip–ankle line) is shorter than
#: this fraction of the thigh is straight: its side comes from the clip's hinge axis.
STRAIGHT_SIDE = 1e-3
#: The soft-reach zone at the start of a blend window, as a fraction of the leg's length
#: (narrowing to none as the window reaches its contact): see ``_soften``.
SOFT = 0.05


@dataclass(frozen=True)
class Leg:
    """The joints of one leg for :func:`plant_feet` (or an arm: any two-bone chain).

    Attributes
    ----------
    upper : str
        The thigh's joint, rotated by the IK.
    lower : str
        The shin's joint (a descendant of ``upper``), rotated by the IK.
    end : str, optional
        The ankle: a descendant of ``lower``, whose world position is held. Or, when None,
    end_offset : (float, float, float), optional
        the tip of ``lower`` at this offset in its own frame (a leaf shin, as Blender's glTF
        exports: ``(0, length, 0)``).
    foot : str, optional
        The joint whose world orientation is kept (default ``end``). It may be an
        IK-controller joint that is *not* a descendant of ``lower`` (``robot.glb``'s
        ``Foot.L``, a child of the root): its translation is then set at every frame so that
        it sits at the leg's end.
    """

    upper: str
    lower: str
    end: str | None = None
    end_offset: tuple[float, float, float] | None = None
    foot: str | None = None


@dataclass
class _Chain:
    name: str
    upper: int
    lower: int
    end: int | None
    offset: np.ndarray | None
    foot: int | None
    controller: bool  # the foot is not below the shin: placed at the leg's end


def _descends(parents: np.ndarray, j: int, a: int) -> bool:
    """Whether ``j`` is ``a`` or below it."""
    while j >= 0:
        if j == a:
            return True
        j = int(parents[j])
    return False


def _joint(sk: Skeleton, arg: str, name: Any) -> int:
    try:
        return sk.index(name)
    except (TypeError, ValueError) as e:
        raise bad(arg, f"({name!r}): {e}") from None


def _chains(sk: Skeleton, legs: Any) -> list[_Chain]:
    if isinstance(legs, Leg):
        raise TypeError("legs must be a sequence of slerp.edit.Leg (one per mask row)")
    if not isinstance(legs, Sequence) or not legs:
        raise TypeError(f"legs must be a non-empty sequence of slerp.edit.Leg, got {legs!r}")
    par = sk.parents
    out: list[_Chain] = []
    for i, leg in enumerate(legs):
        w = f"legs[{i}]"
        if not isinstance(leg, Leg):
            raise TypeError(f"{w} must be a slerp.edit.Leg, got {type(leg).__name__}")
        up = _joint(sk, f"{w}.upper", leg.upper)
        lo = _joint(sk, f"{w}.lower", leg.lower)
        if lo == up or not _descends(par, lo, up):
            raise bad(f"{w}.lower", f"({leg.lower!r}) is not below {w}.upper ({leg.upper!r})")
        if (leg.end is None) == (leg.end_offset is None):
            raise bad(w, "needs exactly one of end (a joint) and end_offset (a leaf shin's tip)")
        end: int | None = None
        off: np.ndarray | None = None
        if leg.end is not None:
            end = _joint(sk, f"{w}.end", leg.end)
            if end == lo or not _descends(par, end, lo):
                raise bad(f"{w}.end", f"({leg.end!r}) is not below {w}.lower ({leg.lower!r})")
        else:
            off = vec3(f"{w}.end_offset", leg.end_offset, nonzero=True)
        fname = leg.foot if leg.foot is not None else leg.end
        foot = None if fname is None else _joint(sk, f"{w}.foot", fname)
        ctrl = foot is not None and not _descends(par, foot, lo)
        if ctrl and foot is not None and (_descends(par, up, foot) or _descends(par, foot, up)):
            raise bad(
                f"{w}.foot",
                f"({fname!r}) is neither below {w}.lower nor outside the leg: an IK-controller "
                f"foot must not be an ancestor of the thigh or inside the leg",
            )
        out.append(_Chain(sk.names[lo], up, lo, end, off, foot, ctrl))
    for i, a in enumerate(out):
        for k, b in enumerate(out):
            if i != k and _descends(par, b.upper, a.upper):
                raise bad(
                    f"legs[{k}]",
                    f"({sk.names[b.upper]!r}) is inside legs[{i}] ({sk.names[a.upper]!r}): "
                    f"the legs must be separate chains",
                )
    return out


def _fk(
    sk: Skeleton, pose: Pose, matrices: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """World rotations, positions and (when asked) matrices of every joint at every frame."""
    wr, wp = forward_kinematics(sk, pose)
    wm = forward_kinematics(sk, pose, matrices=True) if matrices else None
    assert wm is None or isinstance(wm, np.ndarray)
    return np.asarray(wr), np.asarray(wp), wm


def _smooth(u: np.ndarray) -> np.ndarray:
    u = np.clip(u, 0.0, 1.0)
    return np.asarray(u * u * (3.0 - 2.0 * u))


def _goals(
    ends: np.ndarray, times: np.ndarray, row: np.ndarray, tgt: np.ndarray, blend: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the weight ``w`` (1 in contacts, a smoothstep over ``blend`` seconds before
    and after each, else 0) and the goal ``end + w (g − end)``, ``g`` the nearby contacts'
    targets weighted by their ramps."""
    n = times.shape[0]
    w = np.zeros(n)
    acc = np.zeros((n, 3))
    wsum = np.zeros(n)
    goal = ends.copy()
    for a, b in runs(row):
        goal[a : b + 1] = tgt[a : b + 1]
        w[a : b + 1] = 1.0
        if blend > 0:
            before = (times < times[a]) & (times >= times[a] - blend)
            after = (times > times[b]) & (times <= times[b] + blend)
            for sel, k, ref in ((before, a, times[a]), (after, b, times[b])):
                wr = _smooth(1.0 - np.abs(times[sel] - ref) / blend)
                acc[sel] += wr[:, None] * tgt[k]
                wsum[sel] += wr
    out = (~row) & (wsum > 0)
    if np.any(out):
        # the ramp's weight: the largest of the overlapping ramps (continuous, ≤ 1)
        wmax = np.zeros(n)
        for a, b in runs(row):
            for ref in (times[a], times[b]):
                d = np.abs(times - ref)
                wmax = np.maximum(wmax, np.where(d <= blend, _smooth(1.0 - d / blend), 0.0))
        g = acc[out] / wsum[out][:, None]
        w[out] = wmax[out]
        goal[out] = ends[out] + w[out][:, None] * (g - ends[out])
    return w, goal


def _soften(
    a: np.ndarray, end: np.ndarray, goal: np.ndarray, reach: np.ndarray, w: np.ndarray
) -> np.ndarray:
    """Goals in a blend window (``0 < w < 1``) pulled within reach smoothly, so that a goal
    passing out of reach and back does not snap the knee straight and bent again: with ``R``
    the leg's length, ``k = SOFT (1 − w)``, the zone's start ``S = max(R (1 − k), |end −
    hip|)`` and width ``z = min(k R, R − S)``, a goal's distance ``D > S`` from the hip
    becomes ``S + z (1 − exp(−(D − S) / z))`` (below ``R``). At ``w = 0`` the goal is the
    end itself (unchanged), in the contacts (``w = 1``) the target exactly."""
    k = SOFT * (1.0 - w)
    d = goal - a
    dist = np.linalg.norm(d, axis=1)
    start = np.maximum(reach * (1.0 - k), np.linalg.norm(end - a, axis=1))
    z = np.minimum(k * reach, reach - start)
    soft = (w > 0) & (z > 0) & (dist > start)
    if not np.any(soft):
        return goal
    zs, ss = z[soft], start[soft]
    new = ss + zs * (1.0 - np.exp(-(dist[soft] - ss) / zs))
    out = np.array(goal)
    out[soft] = a[soft] + d[soft] * (new / dist[soft])[:, None]
    return out


def _ends(ch: _Chain, wp: np.ndarray, wm: np.ndarray | None) -> np.ndarray:
    """The leg's end at every frame (T, 3): the end joint, or the shin's tip."""
    if ch.end is not None:
        return wp[:, ch.end]
    assert wm is not None and ch.offset is not None  # a leg without an end joint has both
    m = wm[:, ch.lower]
    return np.asarray(np.einsum("tij,j->ti", m[:, :3, :3], ch.offset) + m[:, :3, 3])


def _hinge(ch: _Chain, wr: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The knee's hinge axis in the thigh's frame, from the clip's bent frames: the mean of
    ``W_u⁻¹ ((b − a) × (c − b))`` (bent frames weigh most), unit; zeros when never bent."""
    n = np.cross(b - a, c - b)
    local = np.asarray(rotate(wr[:, ch.upper], n, inverse=True)).sum(axis=0)
    m = float(np.linalg.norm(local))
    return np.asarray(local / m if m > 0 else local)


def _poles(
    ch: _Chain, wr: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, hinge: np.ndarray
) -> np.ndarray:
    """The knee's side at each frame: its current one, ``(b − a)`` off the hip–end line,
    where the knee is bent on the side the hinge allows; else (straight, or bent backwards)
    the side the hinge bends it to, ``ĉ × W_u n``."""
    ce = c - a
    cn = np.linalg.norm(ce, axis=1, keepdims=True)
    chat = np.divide(ce, cn, out=np.zeros_like(ce), where=cn > 0)
    ub = b - a
    side = ub - np.sum(ub * chat, axis=1, keepdims=True) * chat
    if not np.any(hinge):
        return np.asarray(side)
    hs = np.cross(chat, np.asarray(rotate(wr[:, ch.upper], hinge)))
    l1 = np.linalg.norm(ub, axis=1)
    good = (np.linalg.norm(side, axis=1) > STRAIGHT_SIDE * l1) & (np.sum(side * hs, axis=1) > 0)
    return np.asarray(np.where(good[:, None], side, hs))


def _local_delta(wpar: np.ndarray | None, q: np.ndarray) -> np.ndarray:
    """A world delta ``q`` as the delta of a local rotation under a parent of world rotation
    ``wpar``: ``wpar⁻¹ ⊗ q ⊗ wpar`` (``q`` for a root)."""
    if wpar is None:
        return q
    return np.asarray(multiply(multiply(inverse(wpar), q), wpar))


def _angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angles between row vectors, radians (by atan2, accurate at every angle)."""
    return np.asarray(np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.sum(u * v, axis=-1)))


def plant_feet(
    clip: C,
    legs: Sequence[Leg],
    mask: Any,
    times: Any,
    *,
    targets: Any = None,
    up: Any = (0.0, 1.0, 0.0),
    blend: float = 0.1,
) -> C:
    """Hold each leg's end where it landed during its contacts, by two-bone IK.

    The clip is sampled at ``times``. In each contact interval of leg ``f`` (a run of True in
    ``mask[f]``), the leg's end (``end``, or the shin's tip at ``end_offset``) is held at
    ``targets[f, t]`` — or, when ``targets`` is None, where it is at the interval's first
    frame — by :func:`slerp.two_bone_ik` on the thigh and shin (world deltas turned into
    their local rotations). The knee stays on its own side (its current side off the
    hip–end line; where the knee is straight, the side its hinge bends it to: the clip's
    mean bend axis in the thigh's frame). Over ``blend`` seconds before and after each
    interval the goal moves smoothly (smoothstep weight ``w``) from where the end is to the
    interval's target: ``end + w (target − end)``; frames outside every interval and window
    are the input's samples exactly. The ``foot`` keeps its world orientation of the input
    wherever its leg moved; an IK-controller foot (not below the shin) is moved to the leg's
    end at every frame, its world orientation kept.

    Parameters
    ----------
    clip : Clip
    legs : sequence of Leg
        One per row of ``mask``; separate chains.
    mask : array_like, shape (F, T), bool
        Contacts, one row per leg, at ``times`` (:attr:`Contacts.mask`).
    times : array_like, shape (T,)
        Strictly increasing times (:attr:`Contacts.times`); the result's keys.
    targets : array_like, shape (F, T, 3), optional
        World positions for the leg ends inside the contacts (NaN outside; values outside
        contacts are not read).
    up : array_like, shape (3,)
        The up axis (the report's floor heights are along it).
    blend : float
        Seconds (≥ 0) of the ramps into and out of each contact.

    Returns
    -------
    Clip
        Keyed at ``times`` (rotations ``"slerp"``, translations and scales linear / step),
        with an :class:`EditReport` ``"plant_feet"``: ``max_change``, the largest world
        position change of any joint at the frames outside every contact and blend window
        (0.0: they are the input's samples; an IK-controller foot and what hangs from it are
        left out, being moved at every frame by design); ``details["legs"]``, per leg (by
        its shin's name): ``"max_direction_change_deg"`` (the largest angle a thigh or shin
        turned), ``"max_miss"`` (the largest distance from the end to its target during the
        contacts: 0 to rounding unless a target is out of reach), ``"max_slide"`` (its part
        across ``up``), ``"frames"`` (frames changed); ``details["highest_end_in_contact"]``,
        per leg, the largest height of its end along ``up`` during its contacts.

    Notes
    -----
    The IK deltas are world rotations turned into local ones through the parents' world
    rotations (``W_p⁻¹ ⊗ q ⊗ W_p``), exact on chains of uniform scales (FK's quaternion
    composition); under non-uniform scales the world rotations are polar factors and the
    end is off its target by what the report's ``max_miss`` says. In a blend window the goal
    is also pulled within reach smoothly (a soft reach over 5 % of the leg's length, narrowing
    to none at the contact), so that a goal passing out of reach and back does not snap the
    knee straight and bent again; in the contacts the target is used as it is, and one out of
    reach is met by the leg stretched straight towards it. Near full stretch the knee moves
    fast for small changes of the goal (its offset from the hip–end line is
    ``√(2 ε l1 l2 / (l1 + l2))`` for a goal ``ε`` short of full reach): the price of planting
    a nearly straight leg.

    Raises
    ------
    InvalidArgumentError
        An unknown joint (naming the leg and field), a shin not below its thigh, legs that
        overlap, a mask or targets of the wrong shape or dtype, a NaN target inside a
        contact (naming leg and frame), a negative ``blend``.
    TimesError, NonFiniteError
        Bad ``times``.

    Examples
    --------
    A leg whose hip slides forward while the ankle should stay planted:

    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["hip", "knee", "ankle"], [-1, 0, 1],
    ...                     translations=[[0, 0.9, 0], [0, -0.45, 0.1], [0, -0.45, -0.1]])
    >>> t = np.linspace(0, 1, 31)
    >>> hip = np.stack([0 * t, 0.9 + 0 * t, 0.15 * t], axis=1)
    >>> clip = slerp.Clip(sk, translations={"hip": (t, hip)})
    >>> leg = slerp.edit.Leg("hip", "knee", end="ankle")
    >>> mask = np.ones((1, 31), bool)
    >>> planted = slerp.edit.plant_feet(clip, [leg], mask, t)
    >>> _, p = slerp.forward_kinematics(sk, planted.sample(t))
    >>> float(np.abs(p[:, 2] - p[0, 2]).max()) < 1e-12
    True
    >>> planted.edits[-1].details["legs"]["knee"]["max_miss"] < 1e-12
    True
    """
    check_clip("clip", clip)
    sk = clip.skeleton
    chains = _chains(sk, legs)
    t = check_times(times)
    nf, nt = len(chains), t.shape[0]
    m = np.asarray(mask)
    if m.dtype != np.bool_:
        raise bad("mask", f"must be a bool array (contacts), got dtype {m.dtype}")
    if m.shape != (nf, nt):
        raise bad("mask", f"must have shape ({nf}, {nt}) (legs × times), got {m.shape}")
    if targets is not None:
        tg = np.array(as_real_array(targets, "targets"), dtype=np.float64)
        if tg.shape != (nf, nt, 3):
            raise bad("targets", f"must have shape ({nf}, {nt}, 3), got {tg.shape}")
        inside = m & ~np.all(np.isfinite(tg), axis=-1)
        if np.any(inside):
            f, k = (int(x) for x in np.argwhere(inside)[0])
            raise bad(
                f"targets[{f}, {k}]",
                f"is not finite inside a contact of legs[{f}] ({chains[f].name!r}) at "
                f"t = {t[k]:g}: give a target at every contact frame",
            )
    else:
        tg = None
    tgt = tg
    u = vec3("up", up, nonzero=True)
    u = u / np.linalg.norm(u)
    bl = number("blend", blend, nonneg=True)

    pose = clip.sample(t)
    rot = np.array(pose.rotations)
    tra = np.array(pose.translations)
    need = any(ch.end is None or ch.controller for ch in chains)
    wr, wp, wm = _fk(sk, pose, need)
    par = sk.parents
    changed = np.zeros(nt, dtype=bool)
    per_leg: dict[str, dict[str, Any]] = {}
    moved_rows: list[np.ndarray] = []
    for f, ch in enumerate(chains):
        a, b = wp[:, ch.upper], wp[:, ch.lower]
        c = _ends(ch, wp, wm)
        want = c.copy()
        for s0, s1 in runs(m[f]):
            want[s0 : s1 + 1] = tgt[f, s0 : s1 + 1] if tgt is not None else c[s0]
        w, goal = _goals(c, t, m[f], want, bl)
        reach = np.linalg.norm(b - a, axis=1) + np.linalg.norm(c - b, axis=1)
        goal = _soften(a, c, goal, reach, w)
        sel = w > 0
        moved_rows.append(sel)
        changed |= sel
        info: dict[str, Any] = {"frames": int(sel.sum()), "max_direction_change_deg": 0.0}
        per_leg[ch.name] = info
        if not np.any(sel):
            continue
        poles = _poles(ch, wr, a, b, c, _hinge(ch, wr, a, b, c))
        try:
            qu, ql = two_bone_ik(a[sel], b[sel], c[sel], goal[sel], poles[sel])
        except SlerpError as e:
            i = getattr(e, "index", None)
            at = ""
            if isinstance(i, tuple) and i:
                at = f" at t = {t[int(np.flatnonzero(sel)[i[0]])]:g}"
            raise type(e)(f"legs[{f}] ({ch.name!r}){at}: {getattr(e, 'detail', e)}") from None
        pu = int(par[ch.upper])
        rot[sel, ch.upper] = multiply(
            _local_delta(None if pu < 0 else wr[sel, pu], qu), rot[sel, ch.upper]
        )
        # the shin's parent turned with the thigh: its new world rotation is qu ⊗ W_pl
        pl = int(par[ch.lower])
        rel = multiply(inverse(qu), ql)
        rot[sel, ch.lower] = multiply(_local_delta(wr[sel, pl], rel), rot[sel, ch.lower])
        info["max_direction_change_deg"] = math.degrees(
            max(
                float(np.max(_angle(rotate(qu, b[sel] - a[sel]), b[sel] - a[sel]))),
                float(np.max(_angle(rotate(ql, c[sel] - b[sel]), c[sel] - b[sel]))),
            )
        )

    # the feet: world orientations of the input kept; controllers placed at the leg's end
    new = Pose(rot, tra, pose.scales)
    wr2, wp2, wm2 = _fk(sk, new, need)
    touched: set[tuple[int, str]] = set()
    for f, ch in enumerate(chains):
        touched |= {(ch.upper, "rotation"), (ch.lower, "rotation")}
        if ch.foot is None:
            continue
        fp = int(par[ch.foot])
        # a controller's parent is outside every leg but may hang from another leg's shin
        rows = changed if ch.controller else moved_rows[f]
        if fp >= 0 and np.any(rows):
            # W_foot' = W_foot: the local rotation under the parent's new world rotation
            fix = multiply(inverse(wr2[rows, fp]), wr[rows, fp])
            rot[rows, ch.foot] = multiply(fix, rot[rows, ch.foot])
            touched.add((ch.foot, "rotation"))
        if ch.controller:
            end = _ends(ch, wp2, wm2)
            if fp >= 0:
                assert wm2 is not None  # asked for: a controller foot
                mp = wm2[:, fp]
                try:
                    tra[:, ch.foot] = np.linalg.solve(
                        mp[:, :3, :3], (end - mp[:, :3, 3])[..., None]
                    )[..., 0]
                except np.linalg.LinAlgError:
                    raise DegenerateError(
                        f"legs[{f}].foot ({sk.names[ch.foot]!r}): its parent's world transform "
                        f"is singular, so the foot cannot be placed at the leg's end"
                    ) from None
            else:
                tra[:, ch.foot] = end
            touched.add((ch.foot, "translation"))

    chans = keys_of(clip.resample(times=t)) if clip._channels else {}
    out_pose = Pose(rot, tra, pose.scales)
    for j, path in touched:
        if path == "rotation":
            chans[(j, path)] = Keys(
                t, np.asarray(unflip(out_pose.rotations[:, j], axis=0)), "slerp"
            )
        else:
            chans[(j, path)] = Keys(t, out_pose.translations[:, j].copy(), "linear")
    # measured: ends on their targets in the contacts; nothing moved outside the windows
    _, wp3, wm3 = _fk(sk, out_pose, need)
    skip = np.zeros(len(sk), dtype=bool)
    for f, ch in enumerate(chains):
        c3 = _ends(ch, wp3, wm3)
        want_rows = m[f]
        miss = slide = 0.0
        if np.any(want_rows):
            ref = np.empty_like(c3)
            c0 = _ends(ch, wp, wm)
            for s0, s1 in runs(m[f]):
                ref[s0 : s1 + 1] = tgt[f, s0 : s1 + 1] if tgt is not None else c0[s0]
            off = c3[want_rows] - ref[want_rows]
            miss = float(np.max(np.linalg.norm(off, axis=1)))
            ground = off - (off @ u)[:, None] * u
            slide = float(np.max(np.linalg.norm(ground, axis=1)))
        per_leg[ch.name]["max_miss"] = miss
        per_leg[ch.name]["max_slide"] = slide
        if ch.controller and ch.foot is not None:
            skip |= np.array([_descends(par, j, ch.foot) for j in range(len(sk))])
    quiet = ~changed
    keep = ~skip
    if np.any(quiet):
        diff = np.linalg.norm(wp3[quiet][:, keep] - wp[quiet][:, keep], axis=-1)
        mc = float(np.max(diff)) if diff.size else 0.0
    else:
        mc = 0.0
    heights = {}
    for f, ch in enumerate(chains):
        if np.any(m[f]):
            heights[ch.name] = float(np.max(_ends(ch, wp3, wm3)[m[f]] @ u))
    rep = EditReport(
        "plant_feet",
        False,
        mc,
        "the frames outside every contact and blend window (IK-controller feet left out)",
        {"legs": per_leg, "blend": bl, "highest_end_in_contact": heights},
    )
    return rebuild(clip, chans, rep)
