"""slerp.two_bone_ik and slerp.edit.plant_feet: known IK answers, the end on reachable
targets (hypothesis, the tests' own vector maths), CMU 01_01's two legs held during their
contacts and untouched outside them, an IK-controller rig shaped like robot.glb (the foot
under the root, a leaf shin with a +Y tip), bad input named."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import slerp
from edit_clips import CMU, bvh_clip, fk_positions
from slerp import edit

LEGS = [
    edit.Leg("LeftUpLeg", "LeftLeg", end="LeftFoot"),
    edit.Leg("RightUpLeg", "RightLeg", end="RightFoot"),
]
FEET = ["LeftFoot", "RightFoot"]


def _rot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.asarray(Rotation.from_quat(q).apply(v))


def _chain_after(a, b, c, qu, ql):
    """The new knee and end by scipy's rotations: b' = a + qu (b − a), c' = b' + ql (c − b)."""
    b2 = a + _rot(qu, np.subtract(b, a))
    return b2, b2 + _rot(ql, np.subtract(c, b))


# --- the IK itself --------------------------------------------------------------------------


def test_a_straight_leg_bends_thirty_degrees_towards_the_pole() -> None:
    a, b, c = np.array([0, 2.0, 0]), np.array([0, 1.0, 0]), np.array([0, 0.0, 0])
    tgt = np.array([0, 2 - np.sqrt(3), 0])
    qu, ql = slerp.two_bone_ik(a, b, c, tgt, [0, 0, 1.0])
    s = np.radians(30)
    want_u = Rotation.from_rotvec([-s, 0, 0]).as_quat()
    want_l = Rotation.from_rotvec([s, 0, 0]).as_quat()
    assert slerp.angle_between(qu, want_u) <= 1e-15
    assert slerp.angle_between(ql, want_l) <= 1e-15
    b2, c2 = _chain_after(a, b, c, qu, ql)
    np.testing.assert_allclose(b2, [0, 2 - np.cos(s), np.sin(s)], atol=1e-15)
    np.testing.assert_allclose(c2, tgt, atol=1e-15)
    # the pole the other way bends it backwards, the mirror answer
    qu2, _ = slerp.two_bone_ik(a, b, c, tgt, [0, 0, -1.0])
    assert slerp.angle_between(qu2, Rotation.from_rotvec([s, 0, 0]).as_quat()) <= 1e-15


def test_batches_broadcast_and_float32_stays_float32() -> None:
    a = np.array([0, 2.0, 0])
    b = np.array([[0, 1.0, 0.1]] * 3)
    c = np.array([0, 0.0, 0])
    tg = np.array([[0, 0.5, 0], [0, 1.0, 0.5], [0.3, 0.2, 0]])
    qu, ql = slerp.two_bone_ik(a, b, c, tg, [0, 0, 1.0])
    assert qu.shape == ql.shape == (3, 4) and qu.dtype == np.float64
    for i in range(3):
        _, c2 = _chain_after(a, b[i], c, qu[i], ql[i])
        np.testing.assert_allclose(c2, tg[i], atol=1e-12)
    f = [np.asarray(x, np.float32) for x in (a, b, c, tg, [0, 0, 1.0])]
    qu32, ql32 = slerp.two_bone_ik(*f)
    assert qu32.dtype == np.float32 and ql32.dtype == np.float32
    q64 = slerp.two_bone_ik(*(x.astype(np.float64) for x in f))
    assert np.array_equal(qu32, q64[0].astype(np.float32))
    assert np.array_equal(ql32, q64[1].astype(np.float32))


def test_ik_bad_input_is_named() -> None:
    a, c, p = [0, 2.0, 0], [0, 0.0, 0], [0, 0, 1.0]
    with pytest.raises(slerp.DegenerateError, match=r"mid\[1\] is on the root"):
        slerp.two_bone_ik(a, [[0, 1.0, 0], [0, 2.0, 0]], c, c, p)
    with pytest.raises(slerp.DegenerateError, match=r"end is on the middle joint"):
        slerp.two_bone_ik(a, [0, 1.0, 0], [0, 1.0, 0], c, p)
    with pytest.raises(slerp.NonFiniteError, match=r"target\[0, 1\]"):
        slerp.two_bone_ik(a, [0, 1.0, 0], c, [[c, [np.nan, 0, 0]]], p)
    with pytest.raises(slerp.InvalidArgumentError, match="pole"):
        slerp.two_bone_ik(a, [0, 1.0, 0], c, c, [0, 1.0])


coords = st.floats(-2.0, 2.0, allow_nan=False)
vec = st.tuples(coords, coords, coords).map(np.array)


@settings(max_examples=200, deadline=None)
@given(a=vec, u=vec, v=vec, d=vec, pole=vec, f=st.floats(0.001, 0.999))
def test_reachable_targets_are_reached_and_lengths_kept(a, u, v, d, pole, f) -> None:
    if min(np.linalg.norm(u), np.linalg.norm(v), np.linalg.norm(d)) < 0.05:
        return
    b, c = a + u, a + u + v
    l1, l2 = np.linalg.norm(u), np.linalg.norm(v)
    r = abs(l1 - l2) + (l1 + l2 - abs(l1 - l2)) * f
    tgt = a + d / np.linalg.norm(d) * r
    qu, ql = slerp.two_bone_ik(a, b, c, tgt, pole)
    b2, c2 = _chain_after(a, b, c, qu, ql)
    assert np.linalg.norm(c2 - tgt) <= 1e-9
    assert abs(np.linalg.norm(b2 - a) - l1) <= 1e-12 * (1 + l1)
    assert abs(np.linalg.norm(c2 - b2) - l2) <= 1e-12 * (1 + l2)
    # the knee in the plane of the target line and the pole, on the pole's side
    dh = (tgt - a) / np.linalg.norm(tgt - a)
    pp = pole - (pole @ dh) * dh
    if np.linalg.norm(pp) > 1e-6 * max(1.0, np.linalg.norm(pole)):
        n = np.cross(dh, pp) / np.linalg.norm(np.cross(dh, pp))
        assert abs((b2 - a) @ n) <= 1e-9
        assert (b2 - a) @ pp >= -1e-9


# --- planting on CMU 01_01 -------------------------------------------------------------------


@pytest.fixture(scope="module")
def cmu() -> slerp.Clip:
    return bvh_clip(CMU)


@pytest.fixture(scope="module")
def planted(cmu: slerp.Clip) -> tuple[edit.Contacts, slerp.Clip]:
    c = edit.find_contacts(cmu, FEET)
    return c, edit.plant_feet(cmu, LEGS, c.mask, c.times)


def _windows(mask: np.ndarray, t: np.ndarray, blend: float) -> np.ndarray:
    """Frames inside a contact or within ``blend`` seconds of one."""
    near = np.zeros(t.shape[0], bool)
    for a, b in edit.contacts.runs(mask):
        near |= (t >= t[a] - blend) & (t <= t[b] + blend)
    return near


def test_cmu_feet_are_held_during_contacts(cmu, planted) -> None:
    c, out = planted
    t = c.times
    p0 = fk_positions(cmu, t)
    p1 = fk_positions(out, t)  # the tests' own FK on the edited clip
    sk = cmu.skeleton
    rep = out.edits[-1]
    assert rep.operation == "plant_feet" and not rep.exact
    for f, leg in enumerate(LEGS):
        hip, foot = sk.index(leg.upper), sk.index(FEET[f])
        knee = sk.index(leg.lower)
        reach = np.median(np.linalg.norm(p0[:, knee] - p0[:, hip], axis=1)) + np.median(
            np.linalg.norm(p0[:, foot] - p0[:, knee], axis=1)
        )
        held = 0
        for a, b in c.intervals(f):
            tgt = p0[a, foot]
            for k in range(a, b + 1):
                d = np.linalg.norm(tgt - p1[k, hip])
                if d < reach - 1e-6:
                    assert np.linalg.norm(p1[k, foot] - tgt) <= 1e-6, (leg.lower, k)
                    held += 1
                else:  # out of reach: the leg stretched straight towards the target
                    got = np.linalg.norm(p1[k, foot] - p1[k, hip])
                    assert got == pytest.approx(reach, abs=1e-6)
                    assert np.linalg.norm(p1[k, foot] - tgt) == pytest.approx(d - reach, abs=1e-6)
        assert held >= 0.95 * c.mask[f].sum()
        info = rep.details["legs"][leg.lower]
        assert 0 <= info["max_slide"] <= info["max_miss"]
        assert 0 < info["max_direction_change_deg"] < 60
        # bone lengths unchanged
        for j, pj in ((knee, hip), (foot, knee)):
            np.testing.assert_allclose(
                np.linalg.norm(p1[:, j] - p1[:, pj], axis=1),
                np.linalg.norm(p0[:, j] - p0[:, pj], axis=1),
                rtol=1e-12,
            )
    # the feet's world orientations are the input's
    r0, _ = slerp.forward_kinematics(sk, cmu.sample(t))
    r1, _ = slerp.forward_kinematics(sk, out.sample(t))
    for name in FEET:
        j = sk.index(name)
        assert slerp.angle_between(r0[:, j], r1[:, j]).max() <= 1e-9


def test_cmu_nothing_changes_outside_the_blend_windows(cmu, planted) -> None:
    c, out = planted
    t = c.times
    near = _windows(c.mask[0], t, 0.1) | _windows(c.mask[1], t, 0.1)
    assert (~near).sum() > 50  # frames that must not change exist
    p0 = fk_positions(cmu, t[~near])
    p1 = fk_positions(out, t[~near])
    assert np.abs(p1 - p0).max() == 0.0
    assert out.edits[-1].max_change == 0.0
    # and in the windows the legs move smoothly: no frame-to-frame jump beyond the input's
    sk = cmu.skeleton
    for name in ("LeftLeg", "RightLeg"):
        j = sk.index(name)
        q = fk_positions(out, t)[:, j]
        q0 = fk_positions(cmu, t)[:, j]
        step = np.linalg.norm(np.diff(q, axis=0), axis=1).max()
        step0 = np.linalg.norm(np.diff(q0, axis=0), axis=1).max()
        assert step <= 2.0 * step0, (name, step, step0)


def test_cmu_as_a_clip_method_and_in_metres(cmu, planted) -> None:
    c, out = planted
    again = cmu.plant_feet(LEGS, c.mask, c.times)
    a = fk_positions(out, c.times[::50])
    assert np.array_equal(a, fk_positions(again, c.times[::50]))
    m = edit.transform(cmu, scale=0.01)
    cm = edit.find_contacts(m, FEET)
    assert np.array_equal(cm.mask, c.mask)
    outm = edit.plant_feet(m, LEGS, cm.mask, cm.times)
    np.testing.assert_allclose(fk_positions(outm, c.times[::50]), a * 0.01, atol=1e-9)


def test_cmu_targets_where_the_feet_are_change_nothing(cmu) -> None:
    # every frame a contact, each target the foot's own position: the IK's identity on real
    # legs (a knee within 1e-3 thigh lengths of straight takes its hinge's side: the knee may
    # move by up to twice that; on 01_01 it moves 3e-6 of a 14.8-unit leg)
    t = np.asarray(cmu.channel("Hips", "rotation").times)[::4]
    p0 = fk_positions(cmu, t)
    sk = cmu.skeleton
    tg = np.stack([p0[:, sk.index(f)] for f in FEET])
    out = edit.plant_feet(cmu, LEGS, np.ones((2, t.shape[0]), bool), t, targets=tg)
    p1 = fk_positions(out, t)
    assert np.abs(p1 - p0).max() <= 1e-4
    for leg in LEGS:
        assert out.edits[-1].details["legs"][leg.lower]["max_direction_change_deg"] <= 1e-3


# --- synthetic legs: given targets, blends -----------------------------------------------------


def _leg_clip(n: int = 61) -> tuple[slerp.Clip, np.ndarray]:
    sk = slerp.Skeleton(
        ["hip", "thigh", "shin", "ankle", "toe"],
        [-1, 0, 1, 2, 3],
        translations=[
            [0, 1.0, 0],
            [0.1, 0, 0],
            [0, -0.45, 0.08],
            [0, -0.45, -0.08],
            [0, -0.05, 0.12],
        ],
    )
    t = np.linspace(0, 2, n)
    hip = np.stack([0.1 * np.sin(t), 1.0 + 0.03 * np.cos(3 * t), 0.15 * t], axis=1)
    swing = Rotation.from_rotvec(np.stack([0.3 * np.sin(2 * t), 0 * t, 0 * t], axis=1)).as_quat()
    return slerp.Clip(sk, rotations={"thigh": (t, swing)}, translations={"hip": (t, hip)}), t


def test_given_targets_are_reached_and_blends_are_windows() -> None:
    clip, t = _leg_clip()
    leg = edit.Leg("thigh", "shin", end="ankle")
    mask = np.zeros((1, t.shape[0]), bool)
    mask[0, 20:35] = True
    p0 = fk_positions(clip, t)
    tg = np.full((1, t.shape[0], 3), np.nan)
    tg[0, 20:35] = p0[20:35, 3] + np.array([0.02, 0.03, 0.01])  # near where the foot is
    out = edit.plant_feet(clip, [leg], mask, t, targets=tg, blend=0.2)
    p1 = fk_positions(out, t)
    np.testing.assert_allclose(p1[20:35, 3], tg[0, 20:35], atol=1e-9)
    # the windows: 0.2 s = 6 frames either side; beyond them, untouched
    dt = t[1] - t[0]
    near = (t >= t[20] - 0.2 - 1e-9) & (t <= t[34] + 0.2 + 1e-9)
    assert np.array_equal(p1[~near], p0[~near])
    inside = near & ~mask[0]
    assert np.linalg.norm(p1[inside, 3] - p0[inside, 3], axis=1).min() > 0  # blended
    # the blend moves the end monotonically towards the target over the window before
    before = np.flatnonzero(inside & (t < t[20]))
    gap = np.linalg.norm(p1[before, 3] - tg[0, 20], axis=1)
    assert np.all(np.diff(gap) < 0) and gap[-1] < 0.5 * gap[0], gap
    assert out.edits[-1].details["legs"]["shin"]["max_miss"] <= 1e-9
    assert out.edits[-1].details["legs"]["shin"]["max_slide"] <= 1e-9
    assert out.edits[-1].details["legs"]["shin"]["frames"] == 15 + 2 * round(0.2 / dt)
    # blend 0: only the contact frames change
    out0 = edit.plant_feet(clip, [leg], mask, t, targets=tg, blend=0.0)
    p2 = fk_positions(out0, t)
    assert np.array_equal(p2[~mask[0]], p0[~mask[0]])


def test_a_straight_knee_bends_forwards_by_its_hinge() -> None:
    # the knee straight at the contact's first frame (bent elsewhere): planting bends it
    # the way the clip bends it, not sideways
    sk = slerp.Skeleton(
        ["hip", "thigh", "shin", "ankle"],
        [-1, 0, 1, 2],
        translations=[[0, 1.0, 0], [0, 0, 0], [0, -0.5, 0], [0, -0.5, 0]],
    )
    t = np.linspace(0, 1, 31)
    bend = np.where(t < 0.3, 0.6 * (0.3 - t), 0.0)  # bent (knee forward, +z) early, then straight
    th = Rotation.from_rotvec(np.stack([-bend, 0 * t, 0 * t], axis=1)).as_quat()
    sh = Rotation.from_rotvec(np.stack([2 * bend, 0 * t, 0 * t], axis=1)).as_quat()
    hip = np.stack([0 * t, 1.0 - 0.1 * (t > 0.5) * (t - 0.5), 0 * t], axis=1)  # the hip sinks
    clip = slerp.Clip(
        sk, rotations={"thigh": (t, th), "shin": (t, sh)}, translations={"hip": (t, hip)}
    )
    mask = np.zeros((1, 31), bool)
    mask[0, 12:] = True
    out = edit.plant_feet(clip, [edit.Leg("thigh", "shin", end="ankle")], mask, t, blend=0.0)
    p = fk_positions(out, t)
    assert np.all(p[20:, 2, 2] > 1e-3)  # the knee forward (+z), in the sagittal plane
    assert np.abs(p[:, 2, 0]).max() <= 1e-12
    np.testing.assert_allclose(p[12:, 3], np.repeat(p[12:13, 3], 19, axis=0), atol=1e-12)


def test_a_root_thigh_and_a_twist_joint_between_thigh_and_shin() -> None:
    # the thigh a root (no parent to conjugate by), a twist joint between thigh and shin
    sk = slerp.Skeleton(
        ["thigh", "twist", "shin", "ankle"],
        [-1, 0, 1, 2],
        translations=[[0, 1.0, 0], [0, -0.2, 0.02], [0, -0.25, 0.03], [0, -0.45, -0.06]],
    )
    t = np.linspace(0, 1, 21)
    rng = np.random.default_rng(3)
    rot = {
        n: (t[::10], Rotation.from_rotvec(rng.normal(size=(3, 3)) * 0.2).as_quat())
        for n in ("thigh", "twist", "shin")
    }
    clip = slerp.Clip(sk, rotations=rot, translations={"thigh": (t, np.tile([0, 1.0, 0], (21, 1)))})
    p0 = fk_positions(clip, t)
    tg = np.full((1, 21, 3), np.nan)
    tg[0] = p0[:, 3] + np.array([0.05, 0.04, -0.03])
    out = edit.plant_feet(
        clip, [edit.Leg("thigh", "shin", end="ankle")], np.ones((1, 21), bool), t, targets=tg
    )
    p1 = fk_positions(out, t)
    np.testing.assert_allclose(p1[:, 3], tg[0], atol=1e-9)
    # the twist joint turned with the thigh: its offset from the thigh kept
    np.testing.assert_allclose(
        np.linalg.norm(p1[:, 1] - p1[:, 0], axis=1), np.linalg.norm(p0[:, 1] - p0[:, 0], axis=1)
    )


# --- an IK-controller rig shaped like robot.glb --------------------------------------------------


def _robot_like() -> tuple[slerp.Clip, np.ndarray]:
    """Bone (root) → Hips → UpperLeg.L → LowerLeg.L (a leaf, +Y tip of length 0.5); Foot.L a
    child of Bone with a child Toe.L; the leg's bones point down through rest rotations
    (half-turns about z, as Blender's +Y bones), Foot.L keyed somewhere else entirely."""
    half = Rotation.from_rotvec([0, 0, np.pi]).as_quat()
    sk = slerp.Skeleton(
        ["Bone", "Hips", "UpperLeg.L", "LowerLeg.L", "Foot.L", "Toe.L"],
        [-1, 0, 1, 2, 0, 4],
        translations=[
            [0, 0, 0],
            [0, 1.0, 0],
            [0.1, 0, 0],
            [0, 0.5, 0],
            [0.1, 0.1, 0.05],
            [0, 0, 0.1],
        ],
        rotations=[
            [0, 0, 0, 1.0],
            [0, 0, 0, 1.0],
            half,
            [0, 0, 0, 1.0],
            [0, 0, 0, 1.0],
            [0, 0, 0, 1.0],
        ],
    )
    t = np.linspace(0, 1, 31)
    hip = np.stack([0 * t, 1.0 - 0.1 * t, 0.2 * t], axis=1)
    knee = Rotation.from_rotvec(np.stack([0.4 + 0.2 * t, 0 * t, 0 * t], axis=1)).as_quat()
    thigh = Rotation.from_rotvec(np.stack([-0.2 - 0.1 * t, 0 * t, 0 * t], axis=1)).as_quat()
    thigh = (Rotation.from_quat(half) * Rotation.from_quat(thigh)).as_quat()
    foot_rot = Rotation.from_rotvec(np.stack([0.3 * t, 0.2 * t, 0 * t], axis=1)).as_quat()
    clip = slerp.Clip(
        sk,
        rotations={"UpperLeg.L": (t, thigh), "LowerLeg.L": (t, knee), "Foot.L": (t, foot_rot)},
        translations={"Hips": (t, hip), "Foot.L": (t, np.tile([0.3, 0.2, 0.1], (31, 1)))},
    )
    return clip, t


def test_ik_controller_feet_sit_at_the_legs_end_every_frame() -> None:
    clip, t = _robot_like()
    leg = edit.Leg("UpperLeg.L", "LowerLeg.L", end_offset=(0, 0.5, 0), foot="Foot.L")
    mask = np.zeros((1, 31), bool)
    mask[0, 10:25] = True
    out = edit.plant_feet(clip, [leg], mask, t, blend=0.1)
    sk = clip.skeleton
    m0 = slerp.forward_kinematics(sk, clip.sample(t), matrices=True)
    m1 = slerp.forward_kinematics(sk, out.sample(t), matrices=True)
    tip0 = m0[:, 3, :3, :3] @ [0, 0.5, 0] + m0[:, 3, :3, 3]
    tip1 = m1[:, 3, :3, :3] @ [0, 0.5, 0] + m1[:, 3, :3, 3]
    # the tip held at its first contact frame's place
    np.testing.assert_allclose(tip1[10:25], np.repeat(tip0[10:11], 15, axis=0), atol=1e-9)
    # the controller foot sits at the leg's end at every frame, its world orientation kept
    np.testing.assert_allclose(m1[:, 4, :3, 3], tip1, atol=1e-12)
    r0 = Rotation.from_matrix(m0[:, 4, :3, :3])
    r1 = Rotation.from_matrix(m1[:, 4, :3, :3])
    assert (r0.inv() * r1).magnitude().max() <= 1e-9
    # its toe follows it; frames outside the windows keep every other joint
    np.testing.assert_allclose(
        m1[:, 5, :3, 3] - m1[:, 4, :3, 3], m0[:, 5, :3, 3] - m0[:, 4, :3, 3], atol=1e-12
    )
    far = (t < t[10] - 0.1 - 1e-9) | (t > t[24] + 0.1 + 1e-9)
    assert np.array_equal(m1[far][:, :4], m0[far][:, :4])
    assert out.edits[-1].max_change == 0.0


# --- bad input -----------------------------------------------------------------------------------


def test_plant_feet_bad_input_is_named() -> None:
    clip, t = _leg_clip()
    leg = edit.Leg("thigh", "shin", end="ankle")
    mask = np.zeros((1, t.shape[0]), bool)
    mask[0, 5:9] = True
    with pytest.raises(slerp.InvalidArgumentError, match=r"legs\[0\]\.upper \('knee'\)"):
        edit.plant_feet(clip, [edit.Leg("knee", "shin", end="ankle")], mask, t)
    with pytest.raises(slerp.InvalidArgumentError, match=r"legs\[0\]\.lower .* is not below"):
        edit.plant_feet(clip, [edit.Leg("shin", "thigh", end="ankle")], mask, t)
    with pytest.raises(slerp.InvalidArgumentError, match=r"legs\[0\]\.end .* is not below"):
        edit.plant_feet(clip, [edit.Leg("thigh", "shin", end="hip")], mask, t)
    with pytest.raises(slerp.InvalidArgumentError, match="exactly one of end"):
        edit.plant_feet(clip, [edit.Leg("thigh", "shin")], mask, t)
    with pytest.raises(slerp.InvalidArgumentError, match=r"mask must have shape \(1, 61\)"):
        edit.plant_feet(clip, [leg], mask[:, :-1], t)
    with pytest.raises(slerp.InvalidArgumentError, match=r"mask must have shape \(1, 61\)"):
        edit.plant_feet(clip, [leg, leg][:1], np.zeros((2, 61), bool), t)
    with pytest.raises(slerp.InvalidArgumentError, match="mask must be a bool array"):
        edit.plant_feet(clip, [leg], mask.astype(int), t)
    tg = np.full((1, 61, 3), np.nan)
    tg[0, 5:8] = 0.0
    with pytest.raises(
        slerp.InvalidArgumentError,
        match=r"targets\[0, 8\] is not finite inside a contact of legs\[0\] \('shin'\)",
    ):
        edit.plant_feet(clip, [leg], mask, t, targets=tg)
    with pytest.raises(slerp.InvalidArgumentError, match=r"targets must have shape \(1, 61, 3\)"):
        edit.plant_feet(clip, [leg], mask, t, targets=tg[:, :, :2])
    with pytest.raises(slerp.InvalidArgumentError, match="blend must be ≥ 0"):
        edit.plant_feet(clip, [leg], mask, t, blend=-0.1)
    with pytest.raises(slerp.TimesError):
        edit.plant_feet(clip, [leg], mask, t[::-1])
    with pytest.raises(TypeError, match="sequence of slerp.edit.Leg"):
        edit.plant_feet(clip, leg, mask, t)  # type: ignore[arg-type]
    with pytest.raises(slerp.InvalidArgumentError, match=r"legs\[1\] .* inside legs\[0\]"):
        edit.plant_feet(
            clip, [leg, edit.Leg("shin", "ankle", end="toe")], np.zeros((2, 61), bool), t
        )


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    runs_=st.lists(st.tuples(st.integers(0, 40), st.integers(1, 15)), min_size=1, max_size=3),
    blend=st.sampled_from([0.0, 0.05, 0.2]),
)
def test_random_legs_are_held_and_untouched_elsewhere(seed, runs_, blend) -> None:
    rng = np.random.default_rng(seed)
    sk = slerp.Skeleton(
        ["hip", "thigh", "shin", "ankle"],
        [-1, 0, 1, 2],
        translations=[[0, 1.0, 0], [0.1, 0, 0], [0, -0.45, 0.05], [0, -0.45, -0.05]],
    )
    t = np.linspace(0, 2, 49)
    k = np.linspace(0, 2, 5)
    rot = {
        n: (k, Rotation.from_rotvec(rng.normal(size=(5, 3)) * s).as_quat())
        for n, s in (("thigh", 0.3), ("shin", 0.3), ("ankle", 0.5))
    }
    hip = np.array([0, 1.0, 0]) + rng.normal(size=(5, 3)) * 0.05
    clip = slerp.Clip(sk, rotations=rot, translations={"hip": (k, hip)})
    mask = np.zeros((1, 49), bool)
    for a, n in runs_:
        mask[0, a : a + n] = True
    out = edit.plant_feet(clip, [edit.Leg("thigh", "shin", end="ankle")], mask, t, blend=blend)
    p0, p1 = fk_positions(clip, t), fk_positions(out, t)
    reach = np.linalg.norm([0, -0.45, 0.05]) * 2
    for a, b in edit.contacts.runs(mask[0]):
        for i in range(a, b + 1):
            if np.linalg.norm(p0[a, 3] - p1[i, 1]) < reach - 1e-6:
                assert np.linalg.norm(p1[i, 3] - p0[a, 3]) <= 1e-6
    near = _windows(mask[0], t, blend + 1e-9)
    assert np.array_equal(p1[~near], p0[~near])
    # the ankle's world orientation is the input's wherever the leg moved
    r0, _ = slerp.forward_kinematics(sk, clip.sample(t))
    r1, _ = slerp.forward_kinematics(sk, out.sample(t))
    assert slerp.angle_between(r0[:, 3], r1[:, 3]).max() <= 1e-9
