"""The retarget operation: a source clip's motion on a target skeleton, vectorised over frames
(one FK of the source, batch quaternion products per mapped bone, three FKs of the target)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from slerp._clip import ClipBase
from slerp.algebra import conjugate, multiply
from slerp.edit._base import EditReport, bad, check_clip, key_times
from slerp.retarget import feet
from slerp.retarget.align import bones
from slerp.retarget.geometry import local_point
from slerp.retarget.ikrig import place_helpers
from slerp.retarget.mapping import Mapping, find_mapping
from slerp.retarget.quality import Quality, measure
from slerp.skeleton import Pose, Skeleton, forward_kinematics
from slerp.vectors import from_two_vectors, rotate

__all__ = ["RetargetReport", "retarget"]

_UP = {"y": np.array([0.0, 0.0, 0.0, 1.0]), "z": np.array([-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])}


@dataclass(frozen=True)
class RetargetReport(EditReport):
    """The :class:`~slerp.edit.EditReport` of a retarget (``clip.edits[-1]``): the mapping
    used, the world transform and scale, and the quality figures."""

    mapping: Mapping | None = None
    quality: Quality | None = None
    scale: float = 1.0
    world: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def __str__(self) -> str:
        q = self.quality
        n = len(self.mapping.roles) if self.mapping else 0
        s = f"retarget: {n} roles mapped, scale {self.scale:.4g}"
        if q is not None:
            s += (
                f"; direction error max {np.degrees(q.max_error):.3g}° ({q.where[0]} at "
                f"{q.where[1]:.4g} s)"
            )
        return s


def _world(sk: Skeleton, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
    w, p = forward_kinematics(sk, pose)
    return np.asarray(w), np.asarray(p)


def _floor(P: np.ndarray, joints: Sequence[int]) -> float:
    return float(np.min(P[..., list(joints), 1])) if joints else float(np.min(P[..., 1]))


def retarget(
    clip: ClipBase,
    target: Skeleton,
    *,
    mapping: Mapping | None = None,
    map: Any = None,
    source_up: Literal["y", "z"] = "y",
    leaf_axis: Sequence[float] = (0.0, 1.0, 0.0),
    name: str | None = None,
    plant_feet: bool = False,
) -> Any:
    """``clip``'s motion on ``target``: a clip of the target skeleton.

    Joints are paired by humanoid roles (:func:`slerp.retarget.find_mapping`, or ``mapping``,
    or a ``map`` file overriding it). Each mapped target bone gets the world rotation
    ``W_t(f) = R(f) · W_s(f) · C`` (:mod:`slerp.retarget.align`): it points where the source
    bone points at every frame, whatever the two rest poses, and carries its twist. Target
    joints with no role keep their rest pose; IK controllers (a foot that is not a child of
    its lower leg, poles) are placed (:mod:`slerp.retarget.ikrig`). The hips travel the
    source's path scaled by the hip heights' ratio ``k = h_t / h_s`` (each above its lowest
    foot joint at rest); the source's lowest foot height over the clip lands on the target's
    lowest foot joint's rest height. The quality (``edits[-1].quality``) holds the direction
    errors and, where both feet are mapped, the feet's height and slide during the source's
    contacts against the source's own (scaled).

    Parameters
    ----------
    clip : Clip
        The source motion (any length unit: the scale absorbs it).
    target : Skeleton
        The character's skeleton (Y up, as glTF).
    mapping : Mapping, optional
        The pairing to use (default: found from names and topology).
    map : path or dict, optional
        A map file overriding roles (see :func:`~slerp.retarget.find_mapping`).
    source_up : {"y", "z"}
        The source's up axis (a Z-up source is turned Y-up); its facing is turned to the
        target's (from the upper legs' left-right line).
    leaf_axis : 3 floats
        A target leaf bone's own direction in its frame (Blender's glTF: +Y).
    name : str, optional
        The new clip's name (default: the source clip's).
    plant_feet : bool
        Hold the target's feet where they landed during the source's contacts
        (:func:`slerp.edit.find_contacts` on the source; :func:`slerp.edit.plant_feet`: a
        two-bone IK on each leg), at the source foot's height scaled onto the target's floor.
        Off by default: it trades leg directions for contacts (the quality reports the cost).

    Returns
    -------
    Clip
        Of ``target``, on the source's key times; ``edits[-1]`` a :class:`RetargetReport`.

    Raises
    ------
    InvalidArgumentError
        No hips or no upper legs mapped (the scale needs them), a degenerate rest (zero hip
        height), a bad map file.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> from slerp.retarget import retarget
    >>> names = ["Hips", "Spine", "Chest", "Neck", "Head", "LeftUpLeg", "LeftLeg",
    ...          "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot"]
    >>> parents = [-1, 0, 1, 2, 3, 0, 5, 6, 0, 8, 9]
    >>> off = [[0, 1, 0], [0, .1, 0], [0, .2, 0], [0, .2, 0], [0, .1, 0],
    ...        [.1, 0, 0], [0, -.5, 0], [0, -.5, 0], [-.1, 0, 0], [0, -.5, 0], [0, -.5, 0]]
    >>> src = slerp.Skeleton(names, parents, translations=off)
    >>> tgt = slerp.Skeleton([n.lower() for n in names], parents, translations=np.multiply(off, 2))
    >>> kick = slerp.from_axis_angle([1, 0, 0], [0.0, -1.0])
    >>> clip = slerp.Clip(src, rotations={"LeftUpLeg": ([0.0, 1.0], kick)})
    >>> out = retarget(clip, tgt)
    >>> out.skeleton is tgt, round(out.edits[-1].scale, 6)
    (True, 2.0)
    """
    check_clip("clip", clip)
    if not isinstance(target, Skeleton):
        raise TypeError(f"target must be a slerp.Skeleton, got {type(target).__name__}")
    if source_up not in _UP:
        raise bad("source_up", f"must be 'y' or 'z', got {source_up!r}")
    ax = np.asarray(leaf_axis, dtype=np.float64)
    if ax.shape != (3,) or not np.all(np.isfinite(ax)) or not np.linalg.norm(ax) > 0:
        raise bad("leaf_axis", f"must be a non-zero finite 3-vector, got {leaf_axis!r}")
    ax = ax / np.linalg.norm(ax)
    src = clip.skeleton
    if mapping is not None and map is not None:
        raise bad("map", "and mapping= both say the pairing: give one (a Mapping made with it)")
    m = mapping if mapping is not None else find_mapping(src, target, map)
    for need in ("hips", "left_upper_leg", "right_upper_leg"):
        if need not in m.roles:
            raise bad(
                "mapping",
                f"has no {need!r} (unmapped on the {m.unmapped.get(need, 'both')} side): the "
                f"hips and both upper legs are needed for the scale and the facing; give them "
                f"in a map file",
            )
    times = key_times(clip)
    Ws, Ps = _world(src, clip.sample(times))
    Ws0, Ps0 = _world(src, src.rest_pose())
    Wt0, Pt0 = _world(target, target.rest_pose())
    # one world transform: up axis, then facing (the upper legs' left-right line)
    up = _UP[source_up]
    ix = {
        r: (src.index(v[0][0]), target.index(v[1][0]))
        for r, v in m.roles.items()
        if r not in ("spine", "neck") and v[0] and v[1]
    }
    ls = rotate(up, Ps0[ix["left_upper_leg"][0]] - Ps0[ix["right_upper_leg"][0]])
    lt = Pt0[ix["left_upper_leg"][1]] - Pt0[ix["right_upper_leg"][1]]
    ls[1] = lt[1] = 0.0
    A = up
    if np.linalg.norm(ls) > 0 and np.linalg.norm(lt) > 0:  # a yaw about +y after the up turn
        ang = float(np.arctan2(np.cross(ls, lt)[1], np.dot(ls, lt)))
        A = np.asarray(multiply([0.0, np.sin(ang / 2), 0.0, np.cos(ang / 2)], up))
    Ws, Ps = np.asarray(multiply(A, Ws)), np.asarray(rotate(A, Ps))
    Ws0, Ps0 = np.asarray(multiply(A, Ws0)), np.asarray(rotate(A, Ps0))
    # scale: hip heights above the lowest foot joint at rest
    feet_s = [ix[r][0] for r in ("left_foot", "right_foot", "left_toes", "right_toes") if r in ix]
    feet_t = [ix[r][1] for r in ("left_foot", "right_foot", "left_toes", "right_toes") if r in ix]
    if not feet_s:
        feet_s = [ix[r][0] for r in ("left_upper_leg", "right_upper_leg")]
        feet_t = [ix[r][1] for r in ("left_upper_leg", "right_upper_leg")]
    hs, ht = ix["hips"]
    h_s = Ps0[hs, 1] - _floor(Ps0, feet_s)
    h_t = Pt0[ht, 1] - _floor(Pt0, feet_t)
    if not (h_s > 0 and h_t > 0):
        raise bad(
            "clip",
            f"gives a hip height of {h_s:.3g} (source) and {h_t:.3g} (target) above the lowest "
            f"foot joint at rest: both must be above the feet",
        )
    k = float(h_t / h_s)
    floor_s = _floor(Ps, feet_s)
    floor_t = _floor(Pt0, feet_t)
    bl = bones(src, target, m.roles, m.detached, (Ws0, Ps0), (Wt0, Pt0), ax)
    # world rotations of the mapped bones, then every joint's in order
    F, J = times.shape[0], len(target)
    mapped: dict[int, np.ndarray] = {}
    for b in bl:
        Q = np.asarray(multiply(Ws[:, b.twist], b.carry))
        if not b.frame:
            cur = np.asarray(rotate(Q, b.axis))
            des = b.source_to.at(Ps, Ws) - b.source_from.at(Ps, Ws)
            n = np.linalg.norm(des, axis=1)
            ok = n > 1e-12 * max(h_s, 1e-300)
            des[~ok] = cur[~ok]
            Q = np.asarray(multiply(from_two_vectors(cur, des), Q))
        mapped[b.target] = Q
    Wt = np.empty((F, J, 4))
    L = np.empty((F, J, 4))
    par = target.parents
    for j in range(J):
        p = int(par[j])
        if j in mapped:
            Wt[:, j] = mapped[j]
            L[:, j] = Wt[:, j] if p < 0 else np.asarray(multiply(conjugate(Wt[:, p]), Wt[:, j]))
        else:
            L[:, j] = target.rotations[j]
            Wt[:, j] = L[:, j] if p < 0 else np.asarray(multiply(Wt[:, p], L[:, j]))
    T = np.ascontiguousarray(np.broadcast_to(target.translations, (F, J, 3)))
    S = np.ascontiguousarray(np.broadcast_to(target.scales, (F, J, 3)))
    # the hips' path, scaled, on the target's floor
    hip = Ps[:, hs] * k
    hip[:, 1] = floor_t + k * (Ps[:, hs, 1] - floor_s)
    moved = [ht]
    T[:, ht] = local_point(target, Pose._of(L, T, S), ht, hip)
    moved += place_helpers(target, m, bl, L, T, S, Wt)
    out_name = clip.name if name is None else name
    rot = {target.names[j]: (times, L[:, j]) for j in sorted(mapped)}
    tr = {target.names[j]: (times, T[:, j]) for j in sorted(set(moved))}
    res = type(clip)(target, rotations=rot, translations=tr, name=out_name)
    details: dict[str, Any] = {"source_joints": len(src), "target_joints": J, "frames": F}
    extra: dict[str, Any] = {}
    c = feet.contacts(clip, m, times, rotate(conjugate(up), [0.0, 1.0, 0.0]))
    if c is not None:
        Pf = np.stack([Ps[:, src.index(m.source(f"{s}_foot")[0])] for s in ("left", "right")])
        if plant_feet:
            res, details["plant_feet"] = feet.plant(res, m, bl, c, Pf, k, floor_s, floor_t)
        extra["feet"] = feet.figures(res, m, c, Pf, k, floor_s, floor_t)
    elif plant_feet:
        raise bad("plant_feet", "needs both feet mapped (the source's contacts are theirs)")
    q = measure(res, bl, times, Ps, Ws, extra)
    rep = RetargetReport(
        "retarget",
        False,
        0.0,
        "",
        details,
        m,
        q,
        k,
        tuple(float(x) for x in A),  # type: ignore[arg-type]
    )
    res._edits = (*clip.edits, rep)  # (a planting's own report is in details)
    return res
