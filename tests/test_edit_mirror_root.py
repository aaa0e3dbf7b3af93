"""slerp.edit mirror, side names, transform / canonical and root motion (issue 25), checked
by the tests' own forward kinematics (scipy rotations, numpy)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from edit_clips import (
    CMU,
    MIXAMO,
    MOCAPBANK,
    bvh_clip,
    chain_clip,
    dense,
    fk_positions,
    symmetric_clip,
)
from slerp.edit import pair_joints, side_of


def _err(a, b):
    return float(np.max(np.linalg.norm(a - b, axis=-1)))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_mirror_on_a_symmetric_rig_reflects_positions_with_sides_swapped(seed):
    clip = symmetric_clip(np.random.default_rng(seed))
    m = clip.mirror()
    assert m.edits[-1].details["normal"] == (1.0, 0.0, 0.0) and m.edits[-1].exact
    sigma = pair_joints(clip.skeleton.names)
    t = dense(clip, 65)
    p = fk_positions(clip, t)
    want = p[:, sigma] * np.array([-1.0, 1.0, 1.0])
    assert _err(fk_positions(m, t), want) <= 1e-9
    # the mirrored skeleton of a symmetric rig is the rig
    np.testing.assert_allclose(m.skeleton.translations, clip.skeleton.translations, atol=1e-15)
    assert np.all(slerp.angle_between(m.skeleton.rotations, clip.skeleton.rotations) <= 1e-7)


@settings(max_examples=30, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
)
def test_mirror_across_any_plane_reflects_and_twice_is_identity(seed, normal):
    clip = symmetric_clip(np.random.default_rng(seed))
    o = np.array([0.3, -0.2, 0.5])
    m = clip.mirror(normal, origin=o)
    n = np.asarray(normal) / np.linalg.norm(normal)
    sigma = pair_joints(clip.skeleton.names)
    t = dense(clip, 33)
    p = fk_positions(clip, t)[:, sigma]
    want = p - 2 * ((p - o) @ n)[..., None] * n
    assert _err(fk_positions(m, t), want) <= 1e-9
    assert _err(fk_positions(m.mirror(normal, origin=o), t), fk_positions(clip, t)) <= 1e-9


@pytest.mark.parametrize("path", [CMU, MIXAMO, MOCAPBANK], ids=lambda p: p.name)
def test_every_side_named_joint_of_the_bvh_rigs_is_paired(path):
    sk = bvh_clip(path).skeleton
    sigma = pair_joints(sk.names, parents=sk.parents)
    for j, name in enumerate(sk.names):
        s = side_of(name)
        if s is not None and s.convention != "weak":
            assert sigma[j] != j and sk.names[sigma[j]] == s.partner, name
    if path == CMU:
        i = sk.names.index("LFingers")
        assert sk.names[sigma[i]] == "RFingers"


def test_mirror_of_cmu_reflects_world_positions():
    clip = bvh_clip().trim(0.0, 1.0)
    m = clip.mirror()
    sigma = pair_joints(clip.skeleton.names)
    t = dense(clip, 41)
    p = fk_positions(clip, t)[:, sigma] * np.array([-1.0, 1.0, 1.0])
    assert _err(fk_positions(m, t), p) <= 1e-9 * np.abs(p).max()


def test_side_names_and_refusals():
    cases = {
        "mixamorig:LeftForeArm": "mixamorig:RightForeArm",
        "LHipJoint": "RHipJoint",
        "RFingers": "LFingers",
        "thigh_l": "thigh_r",
        "Hand.R": "Hand.L",
        "L_Knee": "R_Knee",
        "handLeft": "handRight",
        "LEFT_FOOT": "RIGHT_FOOT",
        "rhumerus": "lhumerus",
    }
    for a, b in cases.items():
        assert side_of(a).partner == b and side_of(b).partner == a
    for centre in ("Hips", "LowerBack", "Leg", "Root", "Cleft", "Spine1", "RootNode"):
        assert side_of(centre) is None, centre
    # the weak lower-case prefix pairs only with an existing partner
    assert pair_joints(["lowerback", "lhumerus", "rhumerus"]).tolist() == [0, 2, 1]
    with pytest.raises(slerp.errors.InvalidArgumentError, match="'LFingers'.*'RThumb'") as e:
        pair_joints(["Hips", "LFingers", "RThumb"])
    assert e.value.arg == "pairs"
    # an explicit map pairs what the parser cannot
    assert pair_joints(["Hips", "LFingers", "RThumb"], {"LFingers": "RThumb"}).tolist() == [0, 2, 1]
    clip = symmetric_clip(np.random.default_rng(0))
    for bad in ([0, 0, 0], [np.nan, 1, 0]):
        with pytest.raises(slerp.errors.InvalidArgumentError, match="normal"):
            clip.mirror(bad)
    sk = slerp.Skeleton(["Hips", "LeftArm"], [-1, 0])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="'LeftArm'"):
        slerp.Clip(sk).mirror()


def test_root_motion_split_stays_in_place_and_puts_back():
    clip = bvh_clip()
    ip, motion = clip.split_root_motion()
    t = clip.channel("Hips", "rotation").times
    p_in = fk_positions(ip, t)
    assert np.abs(p_in[:, 0, [0, 2]]).max() <= 1e-12  # over the origin at every frame
    np.testing.assert_allclose(p_in[:, 0, 1], fk_positions(clip, t)[:, 0, 1], atol=1e-12)
    back = ip.put_root_motion(motion)
    p = fk_positions(clip, t)
    assert _err(fk_positions(back, t), p) <= 1e-9
    assert ip.edits[-1].max_change <= 1e-9
    # the heading is gone from the in-place root: its forward lies along +z on the ground
    h = slerp.heading(ip.channel("Hips", "rotation").values)
    assert np.abs(h).max() <= 1e-9
    # the motion as a joint of its own plays the clip
    j = motion.as_joint(ip)
    assert j.skeleton.names[0] == "root_motion"
    assert _err(fk_positions(j, t)[:, 1:], p) <= 1e-9


def test_root_motion_with_different_key_times_reports_its_change():
    clip = chain_clip(np.random.default_rng(4), shared_keys=False)
    ip, motion = clip.split_root_motion("j0")
    back = ip.put_root_motion(motion)
    keys = motion.times
    assert _err(fk_positions(back, keys), fk_positions(clip, keys)) <= 1e-9
    from slerp.edit._base import check_grid, key_times

    g = check_grid(key_times(clip), clip.start, clip.end)
    assert ip.edits[-1].max_change == pytest.approx(
        _err(fk_positions(back, g), fk_positions(clip, g)), rel=1e-6, abs=1e-12
    )


@pytest.mark.parametrize("facing", [(0, 0, 1), (1, 0, 0), (-1, 0, -1)])
def test_canonical_form(facing):
    clip = bvh_clip().trim(2.0, 4.0).transform(slerp.from_axis_angle([0, 1, 0], 0.7), [5, 3, -2])
    c = clip.canonical(facing)
    t = c.channel("Hips", "rotation").times
    p = fk_positions(c, t)
    assert np.abs(p[0, 0, [0, 2]]).max() <= 1e-9  # the root over the origin at the first frame
    assert abs(p[..., 1].min()) <= 1e-9  # the lowest joint on the floor
    f = np.asarray(facing, float)
    want = np.arctan2(f[0], f[2])
    h = float(slerp.heading(c.sample(c.start).rotations[0]))
    assert abs((h - want + np.pi) % (2 * np.pi) - np.pi) <= 1e-9
    # the motion itself is the same, moved rigidly: distances between joints kept
    q = fk_positions(clip, t)
    np.testing.assert_allclose(
        np.linalg.norm(p - p[:, :1], axis=-1), np.linalg.norm(q - q[:, :1], axis=-1), atol=1e-9
    )


def test_transform_is_a_rigid_motion_with_scale():
    clip = chain_clip(np.random.default_rng(8))
    r = slerp.from_axis_angle([1, 2, 3], 0.9)
    m = clip.transform(r, [1, 2, 3], 2.0)
    t = dense(clip, 31)
    want = 2.0 * slerp.rotate(r, fk_positions(clip, t)) + np.array([1, 2, 3])
    assert _err(fk_positions(m, t), want) <= 1e-9
    with pytest.raises(slerp.errors.InvalidArgumentError, match="scale"):
        clip.transform(scale=0.0)
    with pytest.raises(slerp.errors.NotUnitError):
        clip.transform([0, 0, 0, 2.0])


def test_mirror_of_fox_pairs_its_numbered_joints_and_reflects():
    import slerp.io as sio
    from edit_clips import DATA

    clip = sio.read(DATA.parent / "gltf" / "khronos" / "Fox.glb").clips[1]  # Walk
    sk = clip.skeleton
    sigma = pair_joints(sk.names, parents=sk.parents)
    for j, name in enumerate(sk.names):
        s = side_of(name)
        if s is not None and s.convention != "weak":  # "root" is no left "oot"
            assert sigma[j] != j, name
    m = clip.mirror()
    n = np.array(m.edits[-1].details["normal"])
    t = dense(clip, 17)
    wr, p = slerp.forward_kinematics(sk, clip.sample(t))
    _, q = slerp.forward_kinematics(m.skeleton, m.sample(t))
    want = p[:, sigma] - 2 * (p[:, sigma] @ n)[..., None] * n
    assert _err(q, want) <= 1e-9 * np.ptp(p.reshape(-1, 3), axis=0).max()


def test_lin_euler_channels_are_refused_where_keys_are_rotated():
    t = np.arange(3.0)
    q = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0, 2.0])
    sk = slerp.Skeleton(["Hips"], [-1])
    clip = slerp.Clip(sk, rotations={"Hips": slerp.Track(t, q, "lin_euler", seq="XYZ")})
    for op in (clip.mirror, clip.transform, clip.make_additive):
        with pytest.raises(slerp.errors.InvalidArgumentError, match="lin_euler"):
            op()
