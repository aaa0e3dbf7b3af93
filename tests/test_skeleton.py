"""Skeletons, poses, forward kinematics and blending, against independent references:
4×4 matrices in numpy and scipy's Rotation, and CMU 01_01 read by the test's own BVH parser."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import slerp
from bvh_skeleton import euler_seq, parse
from conftest import random_unit

CMU = Path(__file__).parent / "data" / "bvh" / "cmu" / "01_01.bvh"


def random_skeleton(rng, n=12):
    parents = [-1] + [int(rng.integers(0, j)) for j in range(1, n)]
    names = [f"j{j}" for j in range(n)]
    return slerp.Skeleton(
        names,
        parents,
        translations=rng.normal(size=(n, 3)),
        rotations=random_unit(rng, n),
        scales=rng.uniform(0.5, 2.0, size=(n, 3)),
    )


def random_pose(rng, sk, m, uniform=False):
    n = len(sk)
    if uniform:
        s = np.repeat(rng.uniform(0.5, 2.0, size=(m, n, 1)), 3, axis=-1)
    else:
        s = rng.uniform(0.5, 2.0, size=(m, n, 3))
    return slerp.Pose(random_unit(rng, (m, n)), rng.normal(size=(m, n, 3)), s)


def matrices_fk(parents, rot, trans, scale):
    """Independent FK with 4×4 homogeneous matrices (scipy for R): W_j = W_p · T · R · S."""
    m, n = rot.shape[:2]
    w = np.zeros((m, n, 4, 4))
    for j in range(n):
        loc = np.zeros((m, 4, 4))
        loc[:, :3, :3] = Rotation.from_quat(rot[:, j]).as_matrix() * scale[:, j, None, :]
        loc[:, :3, 3] = trans[:, j]
        loc[:, 3, 3] = 1.0
        w[:, j] = loc if parents[j] < 0 else w[:, parents[j]] @ loc
    return w


def rel_err(a, b, scale):
    return np.max(np.abs(a - b)) / scale


def same_rotation(p, q, tol):
    d = np.abs(np.sum(p * q, axis=-1))
    assert np.all(d > 1 - tol), np.min(d)


# --- forward kinematics ---------------------------------------------------------------------


def test_fk_positions_and_matrices_match_4x4_reference_with_nonuniform_scale():
    rng = np.random.default_rng(1)
    sk = random_skeleton(rng)
    pose = random_pose(rng, sk, 50)
    wr, wp = slerp.forward_kinematics(sk, pose)
    ref = matrices_fk(sk.parents, pose.rotations, pose.translations, pose.scales)
    scale = np.max(np.abs(ref[..., :3, 3]))
    assert rel_err(wp, ref[..., :3, 3], scale) < 1e-9
    wm = slerp.forward_kinematics(sk, pose, matrices=True)
    assert wm.shape == (50, len(sk), 4, 4)
    assert rel_err(wm, ref, np.max(np.abs(ref))) < 1e-9
    # world rotation = the polar rotation of the world linear part (SVD in numpy)
    u, _, vt = np.linalg.svd(ref[..., :3, :3])
    r = u @ vt
    det = np.linalg.det(r)
    assert np.all(det > 0)
    same_rotation(wr, Rotation.from_matrix(r.reshape(-1, 3, 3)).as_quat().reshape(wr.shape), 1e-12)


def test_fk_uniform_scales_compose_quaternions():
    rng = np.random.default_rng(2)
    sk = random_skeleton(rng)
    pose = random_pose(rng, sk, 20, uniform=True)
    wr, wp = slerp.forward_kinematics(sk, pose)
    ref_r = []
    for j, p in enumerate(sk.parents):
        r = Rotation.from_quat(pose.rotations[:, j])
        ref_r.append(r if p < 0 else ref_r[p] * r)
    q = np.stack([r.as_quat() for r in ref_r], axis=1)
    same_rotation(wr, q, 1e-13)
    ref = matrices_fk(sk.parents, pose.rotations, pose.translations, pose.scales)
    assert rel_err(wp, ref[..., :3, 3], np.max(np.abs(ref[..., :3, 3]))) < 1e-9


def test_fk_negative_scale_takes_rotation_of_minus_a():
    sk = slerp.Skeleton(["a", "b"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    q = slerp.from_axis_angle([0, 0, 1], [0.3, 0.2])
    pose = slerp.Pose(q, sk.translations, [[-1.0, 1.0, 1.0], [1.0, 1.0, 1.0]])
    wr, wp = slerp.forward_kinematics(sk, pose)
    a = Rotation.from_quat(q[0]).as_matrix() @ np.diag([-1.0, 1, 1])
    u, _, vt = np.linalg.svd(-a)
    same_rotation(wr[0], Rotation.from_matrix(u @ vt).as_quat(), 1e-12)
    np.testing.assert_allclose(wp[1], a @ [1.0, 0, 0], rtol=1e-13)


def test_fk_single_pose_and_rest_pose():
    sk = slerp.Skeleton(["r", "c"], [-1, 0], translations=[[1, 2, 3], [0, 1, 0]])
    wr, wp = slerp.forward_kinematics(sk, sk.rest_pose())
    assert wr.shape == (2, 4) and wp.shape == (2, 3)
    np.testing.assert_array_equal(wp, [[1, 2, 3], [1, 3, 3]])
    np.testing.assert_array_equal(wr, [[0, 0, 0, 1]] * 2)


def test_fk_zero_scale_is_a_typed_error_naming_the_joint():
    sk = slerp.Skeleton(["a", "b"], [-1, 0])
    pose = slerp.Pose([[0, 0, 0, 1.0]] * 2, np.zeros((2, 3)), [[1.0, 1, 1], [0.0, 0, 1]])
    with pytest.raises(slerp.DegenerateError, match=r"pose.scales\[1\] \(joint 1, 'b'\)"):
        slerp.forward_kinematics(sk, pose)


def test_fk_bad_pose_errors_name_frame_and_joint():
    sk = slerp.Skeleton(["a", "b"], [-1, 0])
    r = np.tile([0, 0, 0, 1.0], (3, 2, 1))
    r[2, 1] = [0, 0, 0, 2.0]
    pose = slerp.Pose(r, np.zeros((3, 2, 3)), np.ones((3, 2, 3)))
    with pytest.raises(slerp.NotUnitError, match=r"pose.rotations\[2, 1\] \(joint 1, 'b'\)"):
        slerp.forward_kinematics(sk, pose)
    with pytest.raises(slerp.InvalidArgumentError, match="has 2 joints but the skeleton has 3"):
        slerp.forward_kinematics(slerp.Skeleton(["a", "b", "c"], [-1, 0, 0]), pose)


def cmu_reference(b):
    """CMU 01_01 FK with scipy Rotation straight from the Euler angles of the file."""
    m = b.motion.shape[0]
    world_r, world_p = [], []
    for j, ch in enumerate(b.channels):
        cols = b.columns(j)
        rc = [c for c, n in zip(cols, ch) if n.endswith("rotation")]
        r = (
            Rotation.from_euler(euler_seq(ch), b.motion[:, rc], degrees=True)
            if rc
            else Rotation.identity(m)
        )
        t = np.tile(b.offsets[j], (m, 1))
        for c, n in zip(cols, ch):
            if n.endswith("position"):
                t[:, "XYZ".index(n[0])] = b.motion[:, c]
        p = b.parents[j]
        if p < 0:
            world_r.append(r)
            world_p.append(t)
        else:
            world_r.append(world_r[p] * r)
            world_p.append(world_p[p] + world_r[p].apply(t))
    return world_r, np.stack(world_p, axis=1)


def test_fk_cmu_01_01_every_joint_every_frame():
    import bvh_skeleton

    b = parse(CMU)
    assert len(b.names) == 38 and sum(1 for n in b.names if n.endswith("_end")) == 7
    clip = bvh_skeleton.clip(b)
    times = np.arange(b.motion.shape[0]) * b.frame_time
    pose = clip.sample(times)
    wr, wp = slerp.forward_kinematics(clip.skeleton, pose)
    ref_r, ref_p = cmu_reference(b)
    size = np.ptp(ref_p.reshape(-1, 3), axis=0).max()
    assert np.max(np.linalg.norm(wp - ref_p, axis=-1)) / size < 1e-9
    for j in range(len(b.names)):
        same_rotation(wr[:, j], ref_r[j].as_quat(), 1e-12)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(1, 5))
def test_fk_property_matches_matrices(seed, m):
    rng = np.random.default_rng(seed)
    sk = random_skeleton(rng, int(rng.integers(1, 9)))
    pose = random_pose(rng, sk, m)
    _, wp = slerp.forward_kinematics(sk, pose)
    ref = matrices_fk(sk.parents, pose.rotations, pose.translations, pose.scales)
    assert rel_err(wp, ref[..., :3, 3], max(1.0, np.max(np.abs(ref[..., :3, 3])))) < 1e-9


# --- blend ----------------------------------------------------------------------------------


def two_poses(rng, m=6, n=5):
    sk = random_skeleton(rng, n)
    return sk, random_pose(rng, sk, m), random_pose(rng, sk, m)


def test_blend_weight_0_and_1_return_inputs_exactly():
    rng = np.random.default_rng(3)
    _, a, b = two_poses(rng)
    for w, want in ((0.0, a), (1.0, b)):
        c = slerp.blend(a, b, w)
        for f in ("rotations", "translations", "scales"):
            np.testing.assert_array_equal(getattr(c, f), getattr(want, f))


def test_blend_formula_and_shortest_path():
    rng = np.random.default_rng(4)
    _, a, b = two_poses(rng)
    w = 0.3
    c = slerp.blend(a, b, w)
    np.testing.assert_allclose(c.translations, 0.7 * a.translations + 0.3 * b.translations)
    np.testing.assert_allclose(c.scales, 0.7 * a.scales + 0.3 * b.scales)
    # slerp on the shorter arc: angle(a, c) = w * angle(a, b), via scipy
    ra = Rotation.from_quat(a.rotations.reshape(-1, 4))
    rb = Rotation.from_quat(b.rotations.reshape(-1, 4))
    rc = Rotation.from_quat(c.rotations.reshape(-1, 4))
    np.testing.assert_allclose(
        (ra.inv() * rc).magnitude(), w * (ra.inv() * rb).magnitude(), rtol=1e-9, atol=1e-12
    )
    # q vs -q: the same blend
    neg = slerp.Pose(-b.rotations, b.translations, b.scales)
    c2 = slerp.blend(a, neg, w)
    same_rotation(c2.rotations, c.rotations, 1e-14)


def test_blend_mask_and_weight_shapes():
    rng = np.random.default_rng(5)
    _, a, b = two_poses(rng, m=6, n=5)
    mask = np.array([True, False, True, False, False])
    c = slerp.blend(a, b, 0.5, mask=mask)
    for f in ("rotations", "translations", "scales"):
        np.testing.assert_array_equal(getattr(c, f)[:, ~mask], getattr(a, f)[:, ~mask])
        assert not np.array_equal(getattr(c, f)[:, mask], getattr(a, f)[:, mask])
    per_frame = np.linspace(0, 1, 6)
    c = slerp.blend(a, b, per_frame)
    np.testing.assert_array_equal(c.translations[0], a.translations[0])
    np.testing.assert_array_equal(c.translations[-1], b.translations[-1])
    per_joint = np.array([0.0, 1.0, 0.5, 0.5, 0.5])
    c = slerp.blend(a, b, per_joint)
    np.testing.assert_array_equal(c.rotations[:, 0], a.rotations[:, 0])
    np.testing.assert_array_equal(c.rotations[:, 1], b.rotations[:, 1])
    one = slerp.Pose(b.rotations[2], b.translations[2], b.scales[2])
    c = slerp.blend(a, one, 1.0)
    np.testing.assert_array_equal(c.rotations, np.broadcast_to(one.rotations, (6, 5, 4)))
    c = slerp.blend(one, a, 0.0)
    np.testing.assert_array_equal(c.translations, np.broadcast_to(one.translations, (6, 5, 3)))
    c = slerp.blend(a, b, np.full((6, 5), 0.25))
    np.testing.assert_allclose(c.translations, 0.75 * a.translations + 0.25 * b.translations)


def test_blend_errors():
    rng = np.random.default_rng(6)
    _, a, b = two_poses(rng, m=5, n=5)
    with pytest.raises(slerp.InvalidArgumentError, match="ambiguous"):
        slerp.blend(a, b, np.zeros(5))
    with pytest.raises(slerp.InvalidArgumentError, match="mask"):
        slerp.blend(a, b, 0.5, mask=[1, 0, 1, 0, 1])
    with pytest.raises(slerp.NonFiniteError):
        slerp.blend(a, b, np.nan)
    bad = slerp.Pose(b.rotations * 2, b.translations, b.scales)
    with pytest.raises(slerp.NotUnitError, match=r"pose_b.rotations\[0, 0\]"):
        slerp.blend(a, bad, 0.5)
    other = slerp.Pose(b.rotations[:2], b.translations[:2], b.scales[:2])
    with pytest.raises(slerp.InvalidArgumentError, match="same shape \\(or one"):
        slerp.blend(a, other, 0.5)


# --- skeleton validation --------------------------------------------------------------------


@pytest.mark.parametrize(
    "names, parents, match",
    [
        (["a", "b", "c"], [-1, 2, 0], r'parents of joint 1 \("b"\) is 2, after the joint itself'),
        (["a", "b", "c"], [-1, 2, 1], r'cycle through joint [12] \("[bc]"\)'),
        (["a", "b"], [-1, 5], r'parents of joint 1 \("b"\) is 5: a parent index must be'),
        (["a", "b"], [-1, -2], r'parents of joint 1 \("b"\) is -2'),
        (["a", "b"], [-1, 1], r'parents of joint 1 \("b"\) is the joint itself'),
        (["a", "a"], [-1, 0], r'joint 1 is named "a", as joint 0 is already'),
    ],
)
def test_skeleton_bad_hierarchy_names_the_joint(names, parents, match):
    with pytest.raises(slerp.InvalidArgumentError, match=match):
        slerp.Skeleton(names, parents)


def test_skeleton_bad_lengths_and_values():
    with pytest.raises(slerp.InvalidArgumentError, match="parents has 1 entries but names has 2"):
        slerp.Skeleton(["a", "b"], [-1])
    with pytest.raises(slerp.InvalidArgumentError, match=r"translations must have shape \(2, 3\)"):
        slerp.Skeleton(["a", "b"], [-1, 0], translations=np.zeros((3, 3)))
    with pytest.raises(slerp.NotUnitError, match=r"rotations\[1\] \(joint 1, 'b'\)"):
        slerp.Skeleton(["a", "b"], [-1, 0], rotations=[[0, 0, 0, 1], [0, 0, 0, 3]])
    with pytest.raises(slerp.NonFiniteError, match=r"scales\[0\] \(joint 0, 'a'\)"):
        slerp.Skeleton(["a", "b"], [-1, 0], scales=[[np.inf, 1, 1], [1, 1, 1]])
    with pytest.raises(TypeError):
        slerp.Skeleton(["a"], [-1.0])
    with pytest.raises(slerp.InvalidArgumentError, match="'zz' is not in the skeleton"):
        slerp.Skeleton(["a"], [-1]).index("zz")


def test_skeleton_ordered_any_order():
    names = ["hand", "root", "arm", "leg", "foot"]
    parents = [2, -1, 1, 1, 3]
    t = np.arange(15.0).reshape(5, 3)
    sk, perm = slerp.Skeleton.ordered(names, parents, translations=t)
    assert sk.names == ("root", "arm", "hand", "leg", "foot")
    assert perm.tolist() == [1, 2, 0, 3, 4]
    np.testing.assert_array_equal(sk.translations, t[perm])
    for j, p in enumerate(sk.parents):
        if p >= 0:
            assert names.index(sk.names[p]) == parents[perm[j]]
    with pytest.raises(slerp.InvalidArgumentError, match="cycle"):
        slerp.Skeleton.ordered(["a", "b", "c"], [-1, 2, 1])


def test_skeleton_pickles_to_an_equal_skeleton():
    # documents (which hold a skeleton) travel to worker processes by pickle
    import pickle

    sk = slerp.Skeleton(
        ["hip", "knee", "toe"],
        [-1, 0, 1],
        translations=[[0, 1, 0], [0, -0.5, 0], [0, -0.4, 0.1]],
        rotations=slerp.from_axis_angle([0, 0, 1], [0.0, 0.3, -0.2]),
        scales=[[1, 1, 1], [1, 2, 1], [1, 1, 1]],
    )
    back = pickle.loads(pickle.dumps(sk))
    assert back.names == sk.names
    for a in ("parents", "translations", "rotations", "scales"):
        np.testing.assert_array_equal(getattr(back, a), getattr(sk, a))
