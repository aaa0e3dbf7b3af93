"""``Pose`` arrays and ``forward_kinematics`` in any array-API namespace.

FK as the core's (``anim/fk.rs``): each joint's local transform is ``T · R · S``, its world
transform ``W_parent · L_j``; the world linear part ``A_j = A_p · R_j · diag(s_j)`` and
translation ``t_j = A_p · t_local + t_p``, exact in every case. The loop runs over the
skeleton's joints (its structure is static: parents come before children), each step batched
over the frames, so ``jax.jit`` unrolls it once per skeleton.

World rotations are ``q_parent ⊗ q_local``: the numpy path's answer while every scale on a
joint's chain is uniform and positive (CMU / BVH rigs, most glTF rigs). Where a chain has a
non-uniform or negative scale the numpy path takes the polar rotation of ``A``; here an eager
call raises ``NotImplementedError`` for such a pose and under ``jit`` its world rotations are
NaN (positions and matrices stay exact).
"""

from __future__ import annotations

import sys
from typing import Any

from slerp._xp import algebra as _alg
from slerp._xp._base import Args, nan_where, not_finite, not_unit
from slerp._xp.convert import matrix_of


def pose_arrays(xp: Any, rotations: Any, translations: Any, scales: Any) -> tuple[Any, Any, Any]:
    """A ``Pose``'s three arrays in one namespace, float64 (the numpy ``Pose``'s dtype) unless
    all three are float32; the numpy path's shape checks and messages."""
    from slerp.errors import InvalidArgumentError

    a = Args(xp, rotations, translations, scales)
    r, t, s = a.values
    if r.ndim < 2 or r.shape[-1] != 4:
        raise InvalidArgumentError(f"rotations must have shape (..., J, 4), got {tuple(r.shape)}")
    lead = tuple(r.shape[:-1])
    for name, v in (("translations", t), ("scales", s)):
        if tuple(v.shape) != lead + (3,):
            raise InvalidArgumentError(
                f"{name} must have shape {lead + (3,)} to match rotations {tuple(r.shape)}, "
                f"got {tuple(v.shape)}"
            )
    return r, t, s


def forward_kinematics(xp: Any, skeleton: Any, pose: Any, matrices: bool = False) -> Any:
    from slerp._array import check_bool
    from slerp.errors import InvalidArgumentError

    mat = check_bool("matrices", matrices)
    nj = len(skeleton)
    if pose.joints != nj:
        raise InvalidArgumentError(
            f"pose has {pose.joints} joints but the skeleton has {nj}: one per joint"
        )
    a = Args(xp, pose.rotations, pose.translations, pose.scales)
    r, t, s = a.values
    parents = [int(p) for p in skeleton.parents]
    rot_m = matrix_of(xp, r)  # (..., J, 3, 3)
    lin = rot_m * s[..., None, :]  # R_j · diag(s_j): columns scaled
    wq: list[Any] = []
    wa: list[Any] = []
    wt: list[Any] = []
    for j, p in enumerate(parents):
        qj, aj, tj = r[..., j, :], lin[..., j, :, :], t[..., j, :]
        if p < 0:
            wq.append(_alg.unit(xp, qj))
            wa.append(aj)
            wt.append(tj)
        else:
            wq.append(_alg.mul(xp, wq[p], _alg.unit(xp, qj)))
            wa.append(wa[p] @ aj)
            wt.append(xp.sum(wa[p] * tj[..., None, :], axis=-1) + wt[p])
    world_q = xp.stack(wq, axis=-2)
    world_t = xp.stack(wt, axis=-2)
    bad = not_unit(xp, r, a.unit_tol) | not_finite(xp, t, 1) | not_finite(xp, s, 1)
    # the chains whose scales are all uniform and positive (the quaternion product's domain)
    uni = (s[..., 0] == s[..., 1]) & (s[..., 1] == s[..., 2]) & (s[..., 0] > 0)
    chain: list[Any] = []
    for j, p in enumerate(parents):
        chain.append(uni[..., j] if p < 0 else chain[p] & uni[..., j])
    chain_ok = xp.stack(chain, axis=-1)
    if not a.lazy:
        if bool(xp.any(bad)):
            from slerp._xp._base import host

            sk_mod = sys.modules["slerp.skeleton"]  # the caller, loaded: no import circle
            pose_np = sk_mod.Pose(host(r), host(t), host(s))
            sk_mod.forward_kinematics(skeleton, pose_np, matrices)  # numpy's error
        if not mat and not bool(xp.all(chain_ok)):
            raise NotImplementedError(
                "forward_kinematics of non-numpy arrays: a joint chain has a non-uniform or "
                "negative scale, whose world rotation (the polar rotation of the world linear "
                "part) is numpy-only for now; pass matrices=True (exact) or numpy arrays"
            )
    if mat:
        m = xp.stack(wa, axis=-3)
        top = xp.concat([m, world_t[..., None]], axis=-1)
        bottom = xp.concat(
            [xp.zeros_like(top[..., :1, :3]), xp.ones_like(top[..., :1, :1])], axis=-1
        )
        return nan_where(xp, bad, xp.concat([top, bottom], axis=-2))
    world_q = nan_where(xp, bad | ~chain_ok, world_q)
    return world_q, nan_where(xp, bad, world_t)
