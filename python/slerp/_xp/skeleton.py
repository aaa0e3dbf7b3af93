"""``Pose`` arrays and ``forward_kinematics`` in any array-API namespace.

FK as the core's (``anim/fk.rs``): each joint's local transform is ``T · R · S``, its world
transform ``W_parent · L_j``; the world linear part ``A_j = A_p · R_j · diag(s_j)`` and
translation ``t_j = A_p · t_local + t_p``, exact in every case. The loop runs over the
skeleton's levels (joints of equal depth, a static structure), each step one gather of the
parents and one elementwise composition of every joint of the level and every frame, on
component arrays of shape (J, frames) (structure of arrays: no batched 3×3 matmul, which XLA
runs item by item on CPU), so ``jax.jit`` unrolls it once per depth, not once per joint.

World rotations are ``q_parent ⊗ q_local``: the numpy path's answer while every scale on a
joint's chain is uniform and positive (CMU / BVH rigs, most glTF rigs). Where a chain has a
non-uniform or negative scale the numpy path takes the polar rotation of ``A``; here an eager
call raises ``NotImplementedError`` for such a pose and under ``jit`` its world rotations are
NaN (positions and matrices stay exact).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from slerp._array import weight_axis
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


def _levels(parents: list[int]) -> tuple[list[list[int]], list[list[int]], list[int]]:
    """The skeleton by depth: the joints of each level, each joint's parent as an index into
    the level above, and the permutation from the levels' concatenation back to joint order."""
    depth: list[int] = []
    for p in parents:  # parents come before children (Skeleton's invariant)
        depth.append(0 if p < 0 else depth[p] + 1)
    levels = [[j for j, d in enumerate(depth) if d == k] for k in range(max(depth, default=-1) + 1)]
    where = {j: i for lv in levels for i, j in enumerate(lv)}
    up = [[where[parents[j]] for j in lv] for lv in levels[1:]]
    order = [j for lv in levels for j in lv]
    back = [0] * len(order)
    for i, j in enumerate(order):
        back[j] = i
    return levels, up, back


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
    levels, up, back = _levels([int(p) for p in skeleton.parents])
    dev = a.device

    def idx(ix: list[int]) -> Any:
        return xp.asarray(np.asarray(ix, dtype=np.int64), device=dev)

    # the joints in level order (one gather per input), so that each level is a slice
    order = idx([j for lv in levels for j in lv])
    q = xp.take(_alg.unit(xp, r), order, axis=-2)
    tl = xp.take(t, order, axis=-2)
    sl = xp.take(s, order, axis=-2)
    rot = matrix_of(xp, q)  # (..., J, 3, 3), level order
    lin = rot * sl[..., None, :]  # R_j · diag(s_j): columns scaled
    uni = (sl[..., 0] == sl[..., 1]) & (sl[..., 1] == sl[..., 2]) & (sl[..., 0] > 0)
    wq: list[Any] = []  # per level: world rotations (..., width, 4)
    wa: list[Any] = []  # world linear parts (..., width, 3, 3)
    wt: list[Any] = []  # world translations (..., width, 3)
    flags: list[Any] = []  # (..., width): the chain's scales uniform and positive
    start = 0
    for k, lv in enumerate(levels):
        end = start + len(lv)
        lq, la, lt, lu = (
            q[..., start:end, :],
            lin[..., start:end, :, :],
            tl[..., start:end, :],
            uni[..., start:end],
        )
        start = end
        if k == 0:
            wq.append(lq)
            wa.append(la)
            wt.append(lt)
            flags.append(lu)
            continue
        pix = idx(up[k - 1])
        pq, pa = xp.take(wq[-1], pix, axis=-2), xp.take(wa[-1], pix, axis=-3)
        pt, pu = xp.take(wt[-1], pix, axis=-2), xp.take(flags[-1], pix, axis=-1)
        wq.append(_alg.mul(xp, pq, lq))
        # A_p · L by broadcasting (three products of columns and rows), A_p · t + t_p
        wa.append(sum(pa[..., :, m : m + 1] * la[..., m : m + 1, :] for m in range(3)))
        wt.append(xp.sum(pa * lt[..., None, :], axis=-1) + pt)
        flags.append(pu & lu)
    bix = idx(back)
    world_q = xp.take(xp.concat(wq, axis=-2), bix, axis=-2)  # joint order
    world_t = xp.take(xp.concat(wt, axis=-2), bix, axis=-2)
    world_a = xp.take(xp.concat(wa, axis=-3), bix, axis=-3)
    chain_ok = xp.take(xp.concat(flags, axis=-1), bix, axis=-1)
    bad = not_unit(xp, r, a.unit_tol) | not_finite(xp, t, 1) | not_finite(xp, s, 1)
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
        top = xp.concat([world_a, world_t[..., None]], axis=-1)
        bottom = xp.concat(
            [xp.zeros_like(top[..., :1, :3]), xp.ones_like(top[..., :1, :1])], axis=-1
        )
        return nan_where(xp, bad, xp.concat([top, bottom], axis=-2))
    world_q = nan_where(xp, bad | ~chain_ok, world_q)
    return world_q, nan_where(xp, bad, world_t)


def blend(xp: Any, pose_a: Any, pose_b: Any, weight: Any, mask: Any = None) -> Any:
    """``slerp.blend`` of two poses of one namespace (the numpy function's checks, messages
    and formulas): rotations by slerp on the shorter arc, ``q_b`` taken as given at
    ``q_a·q_b = 0``; translations and scales ``(1 − w) a + w b``; weight 0 gives pose a's
    values and weight 1 pose b's exactly. Under ``jit`` a bad rotation gives NaN there."""
    from slerp._xp import interp as _ip
    from slerp.errors import InvalidArgumentError

    sk_mod = sys.modules["slerp.skeleton"]
    nj = pose_a.joints
    la, lb = tuple(pose_a.rotations.shape[:-2]), tuple(pose_b.rotations.shape[:-2])
    if pose_b.joints != nj or (la != lb and la and lb):
        raise InvalidArgumentError(
            f"pose_b has shape {tuple(pose_b.rotations.shape[:-1])} but pose_a has "
            f"{tuple(pose_a.rotations.shape[:-1])}: blend needs poses of the same shape (or one "
            f"single pose, used at every frame)"
        )
    lead = la or lb
    arrays: tuple[Any, ...] = (pose_a.rotations, pose_a.translations, pose_a.scales)
    arrays += (pose_b.rotations, pose_b.translations, pose_b.scales)
    a = Args(xp, *arrays, weight)
    ra, ta, sa, rb, tb, sb, w = a.values
    full = lead + (nj,)
    ra, rb = (xp.broadcast_to(x, full + (4,)) for x in (ra, rb))
    ta, sa, tb, sb = (xp.broadcast_to(x, full + (3,)) for x in (ta, sa, tb, sb))
    axis = weight_axis(tuple(w.shape), lead, nj)
    w = w[:, None] if axis == "frame" else w[None, :] if axis == "joint" else w
    try:
        w = xp.broadcast_to(w, full)
    except (ValueError, RuntimeError):
        raise InvalidArgumentError(
            f"weight must be a scalar, one per frame {lead}, one per joint ({nj},), or "
            f"broadcast to {full}; got shape {tuple(w.shape)}"
        ) from None
    e1 = _ip.path_end(xp, ra, rb, True)
    r, c2 = _ip.arc_blend(xp, ra, e1, w)
    ww = w[..., None]
    r = xp.where(ww == 1, rb, r)  # weight 1: pose b's rotation as given
    t = xp.where(ww == 0, ta, xp.where(ww == 1, tb, (1.0 - ww) * ta + ww * tb))
    s = xp.where(ww == 0, sa, xp.where(ww == 1, sb, (1.0 - ww) * sa + ww * sb))
    if mask is not None:
        mk = np.asarray(mask)
        if mk.dtype != np.bool_ or mk.shape != (nj,):
            raise InvalidArgumentError(
                f"mask must be booleans of shape ({nj},) (one per joint), got {mk.dtype} {mk.shape}"
            )
        keep = ~xp.asarray(mk, device=a.device)
        r = xp.where(keep[..., None], ra, r)
        t = xp.where(keep[..., None], ta, t)
        s = xp.where(keep[..., None], sa, s)
    tol = a.unit_tol
    bad = not_unit(xp, ra, tol) | not_unit(xp, rb, tol) | ~xp.isfinite(w)
    bad = bad | not_finite(xp, ta, 1) | not_finite(xp, tb, 1)
    bad = bad | not_finite(xp, sa, 1) | not_finite(xp, sb, 1)
    if not a.lazy and bool(xp.any(bad)):
        from slerp._xp._base import host

        pa = sk_mod.Pose(*(host(x) for x in arrays[:3]))
        pb = sk_mod.Pose(*(host(x) for x in arrays[3:]))
        sk_mod.blend(pa, pb, host(weight), mask)  # numpy's error
    r = nan_where(xp, bad | (c2 == 0), r)
    return sk_mod.Pose(r, nan_where(xp, bad, t), nan_where(xp, bad, s))
