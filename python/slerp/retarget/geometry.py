"""World matrices of one joint's chain, and the local translation putting a joint at a world
point: what placing root motion and IK controllers needs, without a whole skeleton's FK."""

from __future__ import annotations

import numpy as np

from slerp.convert import as_matrix
from slerp.skeleton import Pose, Skeleton

__all__ = ["local_point", "world_matrices", "world_matrix", "world_rotations"]


def world_matrix(sk: Skeleton, pose: Pose, j: int) -> np.ndarray:
    """Joint ``j``'s world matrices (F, 4, 4) in ``pose`` (F frames): the product of its
    chain's local ``T · R · S``, only that chain (the FK of a whole skeleton with scales
    off 1 by float32 rounding takes its slow path: a polar decomposition per joint)."""
    chain = []
    while j >= 0:
        chain.append(j)
        j = int(sk.parents[j])
    F = pose.rotations.shape[0]
    M = np.broadcast_to(np.eye(4), (F, 4, 4)).copy()
    for i in reversed(chain):
        loc = np.asarray(as_matrix(pose.rotations[:, i], homogeneous=True))
        loc[:, :3, :3] *= pose.scales[:, i, None, :]
        loc[:, :3, 3] = pose.translations[:, i]
        M = M @ loc
    return np.asarray(M)


def local_point(sk: Skeleton, pose: Pose, j: int, world: np.ndarray) -> np.ndarray:
    """The local translation putting joint ``j`` at ``world`` (F, 3), its parent's world
    transform from ``pose``."""
    p = int(sk.parents[j])
    if p < 0:
        return world
    M = world_matrix(sk, pose, p)
    h = np.concatenate([world, np.ones(world.shape[:-1] + (1,))], axis=-1)
    return np.linalg.solve(M, h[..., None])[..., :3, 0]


def world_matrices(sk: Skeleton, pose: Pose, joints: list[int]) -> dict[int, np.ndarray]:
    """The world matrices (F, 4, 4) of ``joints`` and their ancestors, each chain product
    computed once, parents first."""
    need: set[int] = set()
    for j in joints:
        while j >= 0 and j not in need:
            need.add(j)
            j = int(sk.parents[j])
    order = sorted(need)  # parents come before their children
    locs = np.asarray(as_matrix(pose.rotations[:, order], homogeneous=True))  # one batch
    locs[..., :3, :3] *= pose.scales[:, order, None, :]
    locs[..., :3, 3] = pose.translations[:, order]
    out: dict[int, np.ndarray] = {}
    for k, i in enumerate(order):
        p = int(sk.parents[i])
        out[i] = locs[:, k] if p < 0 else np.matmul(out[p], locs[:, k])
    return out


def world_rotations(sk: Skeleton, pose: Pose) -> np.ndarray:
    """World rotations (F, J, 4) by quaternion composition ``W_p ⊗ L_j`` (the rotation part
    of the world transform while every scale is uniform)."""
    from slerp.algebra import multiply

    W = np.empty_like(pose.rotations)
    for j in range(len(sk)):
        p = int(sk.parents[j])
        W[:, j] = pose.rotations[:, j] if p < 0 else multiply(W[:, p], pose.rotations[:, j])
    return W
