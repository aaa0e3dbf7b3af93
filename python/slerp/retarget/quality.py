"""The quality of a retarget, measured on the clip it made: per mapped bone, the angle
between the target bone's world direction and the source bone's at every frame."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from slerp._clip import ClipBase
from slerp.retarget.align import Bone
from slerp.retarget.geometry import world_matrices, world_rotations

__all__ = ["Quality", "direction_errors", "measure"]

#: The roles the ≤ 0.1° target is about: the arms' and legs' upper and lower bones.
LIMB_ROLES = frozenset(
    f"{s}_{p}_{x}" for s in ("left", "right") for p in ("upper", "lower") for x in ("arm", "leg")
)


@dataclass(frozen=True)
class Quality:
    """Direction errors of a retargeted clip (radians).

    Attributes
    ----------
    bones : dict
        Target joint → ``{"role", "max", "median", "time"}`` (the largest error's time).
    max_error : float
        The largest over every bone and frame.
    where : tuple
        ``(joint, time)`` of ``max_error``.
    limb_max : float
        The largest over the arms' and legs' upper and lower bones.
    extra : dict
        Other figures (feet during contacts, when measured).
    """

    bones: dict[str, dict[str, Any]]
    max_error: float
    where: tuple[str, float]
    limb_max: float
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """Degrees, JSON-ready."""
        return {
            "max_deg": float(np.degrees(self.max_error)),
            "where": {"joint": self.where[0], "time": self.where[1]},
            "limb_max_deg": float(np.degrees(self.limb_max)),
            "bones": {
                j: {
                    "role": b["role"],
                    "max_deg": float(np.degrees(b["max"])),
                    "median_deg": float(np.degrees(b["median"])),
                    "time": b["time"],
                }
                for j, b in self.bones.items()
            },
            **self.extra,
        }


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.asarray(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1)))


def direction_errors(
    bl: list[Bone], Pt: np.ndarray, Wt: np.ndarray, Ps: np.ndarray, Ws: np.ndarray
) -> dict[int, np.ndarray]:
    """Target joint → the direction error (F,) of its bone, from both skeletons' world
    transforms (positions (F, J, 3), rotations (F, J, 4))."""
    out = {}
    for b in bl:
        if b.frame:
            continue
        dt = b.target_to.at(Pt, Wt) - b.target_from.at(Pt, Wt)
        ds = b.source_to.at(Ps, Ws) - b.source_from.at(Ps, Ws)
        out[b.target] = _angle(dt, ds)
    return out


def measure(
    clip: ClipBase,
    bl: list[Bone],
    times: np.ndarray,
    Ps: np.ndarray,
    Ws: np.ndarray,
    extra: dict[str, Any] | None = None,
) -> Quality:
    """The direction errors of ``clip`` (the retargeted one, sampled at ``times``: its own
    channels, composed again) against the source's world transforms ``Ps``, ``Ws`` at the
    same times."""
    sk = clip.skeleton
    pose = clip.sample(times)
    W = world_rotations(sk, pose)
    P = np.zeros(W.shape[:-1] + (3,))
    need = {
        j
        for b in bl
        for pt in (b.target_from, b.target_to)
        for j in [*(t for t, _ in pt.terms), *(o for o, _ in pt.offsets)]
    }
    for j, M in world_matrices(sk, pose, sorted(need)).items():
        P[:, j] = M[:, :3, 3]
    err = direction_errors(bl, P, W, Ps, Ws)
    names = clip.skeleton.names
    roles = {b.target: b.role for b in bl}
    per: dict[str, dict[str, Any]] = {}
    worst, where, limb = 0.0, (names[bl[0].target] if bl else "", 0.0), 0.0
    for j, e in err.items():
        i = int(np.argmax(e))
        per[names[j]] = {
            "role": roles[j],
            "max": float(e[i]),
            "median": float(np.median(e)),
            "time": float(times[i]),
        }
        if e[i] > worst:
            worst, where = float(e[i]), (names[j], float(times[i]))
        if roles[j] in LIMB_ROLES:
            limb = max(limb, float(e[i]))
    return Quality(per, worst, where, limb, dict(extra or {}))
