"""IK-controller rigs: target joints that a source does not drive but that must follow the
retargeted limbs — a foot (or hand) that is not a child of its lower leg (arm), placed every
frame at the lower limb's end (its rotation, the source foot's world rotation, comes from
its own bone), and pole targets, placed in the knee's (elbow's) plane."""

from __future__ import annotations

import numpy as np

from slerp.retarget.align import Bone
from slerp.retarget.geometry import local_point, world_matrices
from slerp.retarget.mapping import Mapping
from slerp.skeleton import Pose, Skeleton, forward_kinematics
from slerp.vectors import rotate

__all__ = ["place_helpers"]

_LIMBS = {"knee": ("upper_leg", "lower_leg", "foot"), "elbow": ("upper_arm", "lower_arm", "hand")}


def place_helpers(
    target: Skeleton,
    mapping: Mapping,
    bl: list[Bone],
    L: np.ndarray,
    T: np.ndarray,
    S: np.ndarray,
    Wt: np.ndarray,
) -> list[int]:
    """Set the translations ``T`` (F, J, 3, in place) of the detached feet / hands and the
    poles; return their joints.

    The detached joint ``e`` of lower limb ``l`` goes to ``l``'s end (its bone's target
    point: the joint plus its own axis times its rest length). A pole goes to
    ``knee + r · p̂``: ``r`` its rest distance from the knee, ``p̂`` the unit part of
    ``knee − (hip + ankle)/2`` across the line hip–ankle (where the knee bends to), or, for a
    straight limb (``|p̂|`` below 1e-6 of the limb), its rest offset turned with the upper
    limb.
    """
    by_role = {b.role: b for b in bl}
    moved: list[int] = []
    pose = Pose._of(L, T, S)
    W = Wt
    P = _positions(target, pose, bl)
    for role in sorted(mapping.detached):
        side, kind = role.split("_", 1)
        low = by_role.get(f"{side}_lower_{'leg' if kind == 'foot' else 'arm'}")
        if low is None:
            continue
        j = target.index(mapping.target(role)[0])
        T[:, j] = local_point(target, pose, j, low.target_to.at(P, W))
        moved.append(j)
    if moved:
        P = _positions(target, pose, bl)
    W0, P0 = (np.asarray(a) for a in forward_kinematics(target, target.rest_pose()))
    for role, name in sorted(mapping.poles.items()):
        side, kind = role.split("_")[:2]
        up_r, low_r, _ = _LIMBS[kind]
        up, low = by_role.get(f"{side}_{up_r}"), by_role.get(f"{side}_{low_r}")
        if up is None or low is None:
            continue
        j = target.index(name)
        hip, knee = P[:, up.target], P[:, low.target]
        ankle = low.target_to.at(P, W)
        line = ankle - hip
        n = np.linalg.norm(line, axis=1, keepdims=True)
        line = line / np.where(n > 0, n, 1.0)
        off = knee - 0.5 * (hip + ankle)
        off = off - np.sum(off * line, axis=1, keepdims=True) * line
        on = np.linalg.norm(off, axis=1, keepdims=True)
        r = float(np.linalg.norm(P0[j] - P0[low.target]))
        # a straight limb: the rest offset, turned with the upper limb
        turn = rotate(W[:, up.target], rotate(W0[up.target], P0[j] - P0[low.target], inverse=True))
        straight = (on < 1e-6 * n)[:, 0]
        d = np.where(straight[:, None], turn, r * off / np.where(on > 0, on, 1.0))
        T[:, j] = local_point(target, pose, j, knee + d)
        moved.append(j)
    return moved


def _positions(target: Skeleton, pose: Pose, bl: list[Bone]) -> np.ndarray:
    """World positions (F, J, 3) of the limbs' joints (the others zero: not read)."""
    F, J = pose.rotations.shape[0], len(target)
    P = np.zeros((F, J, 3))
    for j, M in world_matrices(target, pose, [b.target for b in bl if "_" in b.role]).items():
        P[:, j] = M[:, :3, 3]
    return P
