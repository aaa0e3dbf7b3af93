"""slerp.retarget (issue 26): roles, mapping tables, rest alignment with a known answer, and the
direction-error targets measured on the written file by the tests' own FK (tests/gltf_fk.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
import slerp.io as sio
from gltf_fk import Animated, angle, qmul, qrot
from slerp.retarget import find_mapping, read_map, recognise, retarget, stem
from slerp.retarget.roles import FINGERS

DATA = Path(__file__).resolve().parent / "data"
ROBOT = DATA / "gltf" / "cc0_characters" / "robot.glb"
MOTIONS = {
    "cmu_01_01": DATA / "bvh" / "cmu" / "01_01.bvh",
    "test_freebvh": DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh",
    "test_mocapbank": DATA / "bvh" / "bvh_python_tests" / "test_mocapbank.bvh",
}
TABLES = DATA / "retarget"

# --- a synthetic humanoid: T-pose source; A-pose target, scaled 2x, renamed, other frames ---

# (source name, target name, parent source name, rest offset in the T-pose, Y up, facing +z)
BODY = [
    ("Hips", "pelvis", None, (0.0, 1.0, 0.0)),
    ("Spine", "spine_01", "Hips", (0.0, 0.1, 0.0)),
    ("Chest", "chest", "Spine", (0.0, 0.2, 0.0)),
    ("Neck", "neck", "Chest", (0.0, 0.2, 0.0)),
    ("Head", "head", "Neck", (0.0, 0.1, 0.02)),
    ("HeadEnd", "head_end", "Head", (0.0, 0.15, 0.0)),
]
for side, s, x in (("Left", "L", 1.0), ("Right", "R", -1.0)):
    BODY += [
        (f"{side}Shoulder", f"shoulder.{s}", "Chest", (0.05 * x, 0.15, 0.0)),
        (f"{side}Arm", f"upper_arm.{s}", f"{side}Shoulder", (0.1 * x, 0.0, 0.0)),
        (f"{side}ForeArm", f"forearm.{s}", f"{side}Arm", (0.25 * x, 0.0, 0.0)),
        (f"{side}Hand", f"hand.{s}", f"{side}ForeArm", (0.25 * x, 0.0, 0.0)),
        (f"{side}HandEnd", f"hand_end.{s}", f"{side}Hand", (0.1 * x, 0.0, 0.0)),
        (f"{side}UpLeg", f"thigh.{s}", "Hips", (0.1 * x, -0.05, 0.0)),
        (f"{side}Leg", f"shin.{s}", f"{side}UpLeg", (0.0, -0.45, 0.01)),
        (f"{side}Foot", f"foot.{s}", f"{side}Leg", (0.0, -0.45, -0.01)),
        (f"{side}FootEnd", f"foot_end.{s}", f"{side}Foot", (0.0, -0.03, 0.12)),
    ]
SRC = [b[0] for b in BODY]
TGT = [b[1] for b in BODY]
PARENTS = [-1 if b[2] is None else SRC.index(b[2]) for b in BODY]
# the bones whose directions must agree: (source from, to), (target from, to)
PAIRS = [
    ((a, b), (TGT[SRC.index(a)], TGT[SRC.index(b)]))
    for a, b in [
        ("Spine", "Chest"),
        ("Chest", "Neck"),
        ("Neck", "Head"),
        ("Head", "HeadEnd"),
        *(
            (f"{s}{a}", f"{s}{b}")
            for s in ("Left", "Right")
            for a, b in [
                ("Shoulder", "Arm"),
                ("Arm", "ForeArm"),
                ("ForeArm", "Hand"),
                ("Hand", "HandEnd"),
                ("UpLeg", "Leg"),
                ("Leg", "Foot"),
                ("Foot", "FootEnd"),
            ]
        ),
    ]
]


def _source() -> slerp.Skeleton:
    return slerp.Skeleton(SRC, PARENTS, translations=[b[3] for b in BODY])


def _random_unit(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _target(seed: int) -> slerp.Skeleton:
    """The same body, A-pose (arms 45° down), 2x, renamed, every joint's frame turned by a
    random rotation G_j (r'_j = G_p⁻¹ r_j G_j, t'_j = G_p⁻¹ t_j: the same rest positions)."""
    rng = np.random.default_rng(seed)
    G = _random_unit(rng, len(BODY))
    t = np.array([b[3] for b in BODY]) * 2.0
    r = np.tile([0.0, 0.0, 0.0, 1.0], (len(BODY), 1))
    # A-pose: the upper arms turned 45° down about the forward axis, in the world
    world = np.tile([0.0, 0.0, 0.0, 1.0], (len(BODY), 1))
    for side, sgn in (("Left", -1.0), ("Right", 1.0)):
        j = SRC.index(f"{side}Arm")
        r[j] = slerp.from_axis_angle([0.0, 0.0, 1.0], sgn * np.pi / 4)
    for j, p in enumerate(PARENTS):
        world[j] = r[j] if p < 0 else qmul(world[p], r[j])
    r2 = np.empty_like(r)
    t2 = np.empty_like(t)
    for j, p in enumerate(PARENTS):
        gp = np.array([0.0, 0.0, 0.0, 1.0]) if p < 0 else G[p]
        gpi = gp * [-1, -1, -1, 1]
        r2[j] = qmul(qmul(gpi, r[j]), G[j])
        t2[j] = qrot(gpi, t[j])
    return slerp.Skeleton(TGT, PARENTS, translations=t2, rotations=r2)


def _motion(sk: slerp.Skeleton, seed: int, frames: int = 12) -> slerp.Clip:
    """Random rotations on every joint but the feet and the ends (the hips: yaw only, so
    the ankles never go below their rest height), the hips moving, frame 0 the rest pose."""
    rng = np.random.default_rng(seed)
    times = np.arange(frames) / 30.0
    rots = {}
    for j, n in enumerate(sk.names):
        if n.endswith("End") or n.endswith("Foot"):
            continue
        if n == "Hips":
            ang = rng.uniform(-np.pi, np.pi, frames)
            q = slerp.from_axis_angle([0.0, 1.0, 0.0], ang)
        else:
            axis = rng.normal(size=(frames, 3))
            q = slerp.from_axis_angle(axis, rng.uniform(0, 1.2, frames))
        q[0] = sk.rotations[j]
        rots[n] = (times, slerp.multiply(sk.rotations[j], q) if n != "Hips" else q)
    root = (
        np.array(sk.translations[0])
        + np.c_[rng.uniform(-1, 1, frames), rng.uniform(0, 0.3, frames), rng.uniform(-1, 1, frames)]
    )
    root[0] = sk.translations[0]
    return slerp.Clip(sk, rotations=rots, translations={"Hips": (times, root)}, name="synthetic")


def _world(clip: slerp.Clip) -> tuple[np.ndarray, np.ndarray]:
    """The tests' own FK (quaternions, unit scales) of a clip's key poses."""
    times = np.unique(np.concatenate([c.times for c in clip.channels.values()]))
    pose = clip.sample(times)
    sk = clip.skeleton
    F, J = times.shape[0], len(sk)
    W = np.zeros((F, J, 4))
    P = np.zeros((F, J, 3))
    for j, p in enumerate(sk.parents):
        if p < 0:
            W[:, j], P[:, j] = pose.rotations[:, j], pose.translations[:, j]
        else:
            W[:, j] = qmul(W[:, p], pose.rotations[:, j])
            P[:, j] = P[:, p] + qrot(W[:, p], pose.translations[:, j])
    return W, P


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1))
def test_known_answer_t_pose_onto_a_pose_scaled_renamed_in_f64(seed_t, seed_m):
    src, tgt = _source(), _target(seed_t)
    clip = _motion(src, seed_m)
    out = retarget(clip, tgt)
    Ws, Ps = _world(clip)
    Wt, Pt = _world(out)
    for (a, b), (ta, tb) in PAIRS:
        ds = Ps[:, src.index(b)] - Ps[:, src.index(a)]
        dt = Pt[:, tgt.index(tb)] - Pt[:, tgt.index(ta)]
        assert angle(ds, dt).max() <= 1e-9, (a, b)
    # the twist too: every mapped joint turns in the world as its source does
    for n in ("Hips", "Spine", "LeftArm", "RightForeArm", "LeftUpLeg", "Head"):
        s, t = src.index(n), tgt.index(TGT[SRC.index(n)])
        ds = qmul(Ws[:, s], Ws[0, s] * [-1, -1, -1, 1])
        dt = qmul(Wt[:, t], Wt[0, t] * [-1, -1, -1, 1])
        assert np.abs(np.abs(np.sum(ds * dt, axis=1)) - 1).max() <= 1e-12, n
    # the root path, scaled by 2 (the hip heights' ratio)
    np.testing.assert_allclose(Pt[:, 0], 2 * Ps[:, 0], rtol=0, atol=1e-12)
    rep = out.edits[-1]
    assert rep.operation == "retarget" and abs(rep.scale - 2.0) < 1e-12
    assert rep.quality.max_error <= 1e-9


def test_known_answer_within_float32_on_the_written_file(tmp_path):
    src, tgt = _source(), _target(7)
    clip = _motion(src, 8)
    out = retarget(clip, tgt)
    (path,) = sio.write(tmp_path / "a_pose.glb", sio.from_clips([out]))
    g = Animated(path, "synthetic")
    Ws, Ps = _world(clip)
    np.testing.assert_array_equal(g.times, np.float32(np.arange(12) / 30.0))
    for (a, b), (ta, tb) in PAIRS:
        ds = Ps[:, src.index(b)] - Ps[:, src.index(a)]
        assert angle(ds, g.pos(tb) - g.pos(ta)).max() <= 2e-6, (a, b)
    np.testing.assert_allclose(g.pos("pelvis"), 2 * Ps[:, 0], rtol=0, atol=2e-6)


def test_stems_and_roles_of_the_conventions():
    assert [stem(n) for n in ("mixamorig:LeftForeArm", "upper_arm.L", "LHipJoint", "thigh_r")] == [
        "forearm",
        "upperarm",
        "hipjoint",
        "thigh",
    ]
    t = recognise(_source())
    assert t.joints["left_upper_arm"] == ("LeftArm",) and t.joints["left_clavicle"] == (
        "LeftShoulder",
    )
    assert t.joints["spine"] == ("Spine",) and t.joints["neck"] == ("Neck",)
    # Unity's humanoid names
    names = ["Hips", "Spine", "Chest", "UpperChest", "Neck", "Head"]
    parents = [-1, 0, 1, 2, 3, 4]
    for side in ("Left", "Right"):
        base = len(names)
        names += [f"{side}Shoulder", f"{side}UpperArm", f"{side}LowerArm", f"{side}Hand"]
        parents += [3, base, base + 1, base + 2]
        base = len(names)
        names += [f"{side}UpperLeg", f"{side}LowerLeg", f"{side}Foot", f"{side}Toes"]
        parents += [0, base, base + 1, base + 2]
    u = recognise(slerp.Skeleton(names, parents))
    assert u.joints["chest"] == ("UpperChest",) and u.joints["spine"] == ("Spine", "Chest")
    assert u.joints["right_toes"] == ("RightToes",) and u.joints["left_hand"] == ("LeftHand",)


def _skeleton(path: Path) -> slerp.Skeleton:
    sk = sio.read(path).clips[0].skeleton
    assert sk is not None
    return sk


@pytest.mark.parametrize("motion", sorted(MOTIONS))
def test_mapping_onto_robot_equals_the_committed_table(motion):
    m = find_mapping(_skeleton(MOTIONS[motion]), sio.read(ROBOT).skeleton)
    want = json.loads((TABLES / f"{motion}-robot.json").read_text(encoding="utf-8"))
    assert m.as_dict() == want


def test_mocapbank_shoulder_is_the_upper_arm_by_topology():
    m = find_mapping(_skeleton(MOTIONS["test_mocapbank"]), sio.read(ROBOT).skeleton)
    assert m.roles["left_upper_arm"] == (("LeftShoulder",), ("UpperArm.L",))
    assert m.roles["left_clavicle"] == (("LeftCollar",), ("Shoulder.L",))
    # robot.glb's "Hips" is its first spine bone: the legs hang off "Body"
    assert m.roles["hips"][1] == ("Body",) and m.roles["spine"][1] == ("Hips", "Abdomen")
    assert m.detached == {"left_foot", "right_foot"}
    assert m.poles == {"left_knee_pole": "PoleTarget.L", "right_knee_pole": "PoleTarget.R"}


def test_unmapped_and_ambiguous_roles_are_reported_by_name():
    names = [
        "Hips",
        "Chest",
        "LeftArm",
        "LeftForeArm",
        "LeftElbow",
        "LeftHand",
        "RightArm",
        "RightForeArm",
        "RightHand",
        "LeftUpLeg",
        "LeftLeg",
        "RightUpLeg",
        "RightLeg",
    ]
    parents = [-1, 0, 1, 2, 3, 4, 1, 6, 7, 0, 9, 0, 11]
    t = recognise(slerp.Skeleton(names, parents))
    assert t.ambiguous == {"left_lower_arm": ("LeftForeArm", "LeftElbow")}
    assert "lower arm" in t.notes["left_lower_arm"]
    m = find_mapping(slerp.Skeleton(names, parents), sio.read(ROBOT).skeleton)
    assert m.ambiguous["source"] == {"left_lower_arm": ("LeftForeArm", "LeftElbow")}
    assert m.unmapped["left_lower_arm"] == "source" and m.unmapped["left_foot"] == "source"
    assert "left_lower_arm" not in m.roles and "Palm1.L" in m.unmapped_target


def test_map_file_overrides_and_refuses_unknown_joints(tmp_path):
    src, robot = _skeleton(MOTIONS["cmu_01_01"]), sio.read(ROBOT).skeleton
    good = tmp_path / "map.json"
    roles = {"head": {"source": ["Neck1"], "target": ["Head"]}, "neck": {"source": ["Neck"]}}
    good.write_text(json.dumps({"roles": roles}))
    m = find_mapping(src, robot, good)
    assert m.roles["head"] == (("Neck1",), ("Head",)) and m.roles["neck"] == (("Neck",), ("Neck",))
    assert m.from_file and m.roles["hips"] == (("Hips",), ("Body",))  # the others recognised
    roles["neck"] = {"source": []}  # one joint, two roles: refused
    good.write_text(json.dumps({"roles": {"head": roles["head"]}}))
    with pytest.raises(slerp.InvalidArgumentError, match="'Neck1' two roles"):
        find_mapping(src, robot, good)
    for data, words in [
        ({"roles": {"head": {"target": ["Skull"]}}}, "target joint 'Skull'"),
        ({"roles": {"tail": {"source": ["Hips"]}}}, "role 'tail'"),
        ({"roles": {"head": {"source": ["Head", "Neck"]}}}, "is one joint"),
        ({"roles": {"head": {"source": "Head"}}}, "must be"),
        ([1, 2], "'roles' object"),
    ]:
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps(data))
        with pytest.raises(slerp.InvalidArgumentError, match=words):
            find_mapping(src, robot, read_map(bad))
    bad.write_text("{not json")
    with pytest.raises(slerp.InvalidArgumentError, match="cannot be read as JSON"):
        read_map(bad)


def _reference_directions(g: Animated, src_clip: slerp.Clip, table: dict, times: np.ndarray):
    """Per mapped target bone: (role, target direction from the file by the tests' own FK,
    source direction by slerp's FK of the motion), by the issue's definitions."""
    W, P = (
        np.asarray(a) for a in slerp.forward_kinematics(src_clip.skeleton, src_clip.sample(times))
    )
    sk = src_clip.skeleton
    roles = {r: (v["source"], v["target"]) for r, v in table["roles"].items()}
    src_roles = recognise(sk).joints
    sp = lambda n: P[:, sk.index(n)]  # noqa: E731
    nxt = {
        "clavicle": "upper_arm",
        "upper_arm": "lower_arm",
        "lower_arm": "hand",
        "upper_leg": "lower_leg",
        "lower_leg": "foot",
        "foot": "toes",
    }
    out = []
    for role, (s, t) in roles.items():
        if role in ("hips", "spine", "chest", "neck") or role in FINGERS:
            continue
        kind = role.split("_", 1)[-1]
        side = role.split("_", 1)[0] + "_" if "_" in role else ""
        n = nxt.get(kind)
        if n is not None and src_roles.get(side + n):  # the source's own next joint
            ds = sp(src_roles[side + n][0]) - sp(s[0])
        else:  # the source's one centre child (CMU's end site, Mixamo's HeadTop_End)
            kids = [c for c in range(len(sk)) if sk.parents[c] == sk.index(s[0])]
            (kid,) = [c for c in kids if slerp.edit.side_of(sk.names[c]) is None]
            ds = P[:, kid] - sp(s[0])
        tn = roles.get(side + n, ((), ()))[1] if n else ()
        if tn and g.parent[g.node(tn[0])] == g.node(t[0]):
            dt = g.pos(tn[0]) - g.pos(t[0])
        else:  # a Blender bone without a mapped child: its own +Y
            dt = g.axis(t[0])
        out.append((role, t[0], dt, ds))
    # the spine with the chest, and the neck: by fraction of rest length
    _, P0 = (np.asarray(a) for a in slerp.forward_kinematics(sk, sk.rest_pose()))
    for chain, joints_s, joints_t, end_s, end_t in [
        (
            "spine",
            roles["spine"][0] + roles["chest"][0],
            roles["spine"][1] + roles["chest"][1],
            "Neck1" if "Neck1" in sk.names else roles["neck"][0][0],
            roles["neck"][1][0],
        ),
        ("neck", roles["neck"][0], roles["neck"][1], roles["head"][0][0], roles["head"][1][0]),
    ]:
        ps = [sk.index(j) for j in [*joints_s, end_s]]
        seg = np.linalg.norm(np.diff(P0[ps], axis=0), axis=1)
        fs = np.concatenate([[0], np.cumsum(seg)]) / seg.sum()
        pt = [g.node(j) for j in [*joints_t, end_t]]
        seg_t = np.linalg.norm(np.diff(g.WP[0][pt], axis=0), axis=1)  # fixed bone lengths
        ft = np.concatenate([[0], np.cumsum(seg_t)]) / seg_t.sum()

        def at(x, fs=fs, ps=ps):
            k = min(max(int(np.searchsorted(fs, x, side="right")) - 1, 0), len(ps) - 2)
            while k > 0 and fs[k + 1] == fs[k]:
                k -= 1
            lam = (x - fs[k]) / (fs[k + 1] - fs[k])
            return (1 - lam) * P[:, ps[k]] + lam * P[:, ps[k + 1]]

        for i, j in enumerate(joints_t):
            dt = g.WP[:, pt[i + 1]] - g.WP[:, pt[i]]
            out.append((chain, j, dt, at(ft[i + 1]) - at(ft[i])))
    # the fingers: chains by fraction of rest length, from the source's first joint (its
    # hand where only the target has a palm) to its end site; the target's last bone along
    # its own +Y, as long as the bone before it
    for role in sorted(FINGERS & set(roles)):
        js, jt = [sk.index(n) for n in roles[role][0]], list(roles[role][1])
        if jt[0].startswith("Palm") and "Base" not in sk.names[js[0]]:
            js = [int(sk.parents[js[0]]), *js]
        (end,) = [c for c in range(len(sk)) if sk.parents[c] == js[-1]]
        ps = [*js, end]
        seg = np.linalg.norm(np.diff(P0[ps], axis=0), axis=1)
        fs = np.concatenate([[0], np.cumsum(seg)]) / seg.sum()
        pts = [g.pos(n) for n in jt]
        last = g.pos(jt[-1]) - g.pos(g.names[g.parent[g.node(jt[-1])]])
        pts.append(pts[-1] + g.axis(jt[-1]) * np.linalg.norm(last, axis=1, keepdims=True))
        seg_t = np.linalg.norm(np.diff(np.array([p[0] for p in pts]), axis=0), axis=1)
        ft = np.concatenate([[0], np.cumsum(seg_t)]) / seg_t.sum()

        def at_f(x, fs=fs, ps=ps):
            k = min(max(int(np.searchsorted(fs, x, side="right")) - 1, 0), len(ps) - 2)
            lam = (x - fs[k]) / (fs[k + 1] - fs[k])
            return (1 - lam) * P[:, ps[k]] + lam * P[:, ps[k + 1]]

        for i, j in enumerate(jt):
            out.append((role, j, pts[i + 1] - pts[i], at_f(ft[i + 1]) - at_f(ft[i])))
    return out


@pytest.fixture(scope="module", params=["cmu_01_01", "test_freebvh"])
def onto_robot(request, tmp_path_factory):
    motion = MOTIONS[request.param]
    out = tmp_path_factory.mktemp("retarget") / f"{request.param}.glb"
    from slerp.retarget.files import retarget_to

    res = retarget_to(out, sio.read(motion), onto=ROBOT, name="Retargeted")
    return request.param, motion, res, out


def test_direction_error_targets_on_the_written_file(onto_robot):
    name, motion, res, out = onto_robot
    g = Animated(out, "Retargeted")
    src = sio.read(motion).clips[0]
    table = json.loads((TABLES / f"{name}-robot.json").read_text(encoding="utf-8"))
    times = np.asarray(g.times, dtype=np.float64)
    keys = np.unique(np.concatenate([c.times for c in src.channels.values()]))
    times = keys[np.abs(keys[:, None] - times[None, :]).argmin(axis=0)]  # the f64 key times
    limbs = {
        f"{s}_{p}_{x}"
        for s in ("left", "right")
        for p in ("upper", "lower")
        for x in ("arm", "leg")
    }
    worst = {}
    for role, joint, dt, ds in _reference_directions(g, src, table, times):
        e = float(np.degrees(angle(dt, ds).max()))
        worst[joint] = e
        assert e <= (0.1 if role in limbs else 5.0), (name, role, joint, e)
    assert {"UpperArm.L", "LowerArm.R", "UpperLeg.R", "LowerLeg.L", "Torso", "Neck"} <= set(worst)
    fingers = {"Thumb.L", "Thumb2.R", "Palm2.L", "Middle1.R", "Middle2.L"}
    if name == "test_freebvh":
        fingers |= {"Palm1.L", "Index2.R", "Ring1.L", "Palm3.R"}
    assert fingers <= set(worst), sorted(worst)
    # the library's own report says the same
    q = res.clips[0]["quality"]
    assert q["limb_max_deg"] <= 0.1 and q["max_deg"] <= 5.0


def test_ik_feet_sit_at_the_lower_legs_ends_and_the_character_is_kept(onto_robot):
    name, motion, res, out = onto_robot
    g = Animated(out, "Retargeted")
    doc = g.doc
    # Foot.L (a child of the root Bone) is at LowerLeg.L's tail: its +Y times its rest length
    robot = sio.read(ROBOT)
    sk = robot.skeleton
    W0, P0 = (np.asarray(a) for a in slerp.forward_kinematics(sk, sk.rest_pose()))
    for s in ("L", "R"):
        j = sk.index(f"LowerLeg.{s}")
        axis0 = qrot(W0[j], np.array([0.0, 1.0, 0.0]))
        length = float(np.dot(P0[sk.index(f"Foot.{s}")] - P0[j], axis0))
        tip = (
            g.pos(f"LowerLeg.{s}")
            + length * g.axis(f"LowerLeg.{s}") * g.WS[:, g.node(f"LowerLeg.{s}")]
        )
        assert np.abs(g.pos(f"Foot.{s}") - tip).max() <= 1e-5 * 3.0
    # the character's own animations, meshes and skins are all there, the new one last
    assert [a["name"] for a in doc["animations"]][-1] == "Retargeted"
    assert len(doc["animations"]) == 15 and len(doc["skins"]) == 1 and doc["meshes"]


def test_retarget_refuses_what_it_cannot_scale():
    sk = slerp.Skeleton(["a", "b"], [-1, 0], translations=[[0, 0, 0], [0, 1, 0]])
    with pytest.raises(slerp.InvalidArgumentError, match="'hips'"):
        retarget(slerp.Clip(sk), sio.read(ROBOT).skeleton)
    with pytest.raises(slerp.InvalidArgumentError, match="source_up"):
        retarget(_motion(_source(), 1), _target(1), source_up="x")  # type: ignore[arg-type]
    m = find_mapping(_source(), _target(1))
    with pytest.raises(slerp.InvalidArgumentError, match="map"):
        retarget(_motion(_source(), 1), _target(1), mapping=m, map={"roles": {}})
    with pytest.raises(slerp.InvalidArgumentError, match="leaf_axis"):
        retarget(_motion(_source(), 1), _target(1), leaf_axis=(0, 0, 0))


def test_a_z_up_source_is_turned_y_up():
    src, tgt = _source(), _target(3)
    clip = _motion(src, 4)
    turn = slerp.from_axis_angle([1.0, 0.0, 0.0], np.pi / 2)  # y up -> z up
    zsk = slerp.Skeleton(SRC, PARENTS, translations=slerp.rotate(turn, src.translations))
    chans = {}
    for (j, p), c in clip.channels.items():
        if p == "rotation":
            inv = turn * [-1, -1, -1, 1]
            # conjugated by the turn (the same motion in the z-up frame)
            chans.setdefault("r", {})[j] = (
                c.times,
                slerp.multiply(slerp.multiply(turn, c.values), inv),
            )
        else:
            chans.setdefault("t", {})[j] = (c.times, slerp.rotate(turn, c.values))
    zclip = slerp.Clip(zsk, rotations=chans["r"], translations=chans["t"], name="z")
    a, b = retarget(clip, tgt), retarget(zclip, tgt, source_up="z")
    pa, pb = (a.sample(0.2), b.sample(0.2))
    _, xa = slerp.forward_kinematics(tgt, pa)
    _, xb = slerp.forward_kinematics(tgt, pb)
    np.testing.assert_allclose(xa, xb, atol=1e-9)


def test_planted_feet_hold_the_contacts_and_report_what_the_legs_paid():
    """With plant_feet, each foot is held where it landed during the source's contacts (a
    two-bone IK per leg, the hips moved to keep the held points within reach): the slide
    drops and the issue's targets hold: height off the floor within the source's own ×
    scale + 2 cm, slide within the source's own × scale + 1 cm. The leg direction error
    this costs is reported."""
    robot = sio.read(ROBOT).skeleton
    clip = sio.read(MOTIONS["test_mocapbank"]).clips[0]
    free, planted = (retarget(clip, robot, plant_feet=p) for p in (False, True))
    f0, f1 = (c.edits[-1].quality.extra["feet"] for c in (free, planted))
    for foot in ("Foot.L", "Foot.R"):
        assert f1[foot]["contact_frames"] == f0[foot]["contact_frames"] > 0
        assert f1[foot]["slide_max"] < 0.5 * f0[foot]["slide_max"], foot
    for foot in ("Foot.L", "Foot.R"):
        assert f1[foot]["height_max"] <= f1[foot]["source_height_max_scaled"] + 0.02
        assert f1[foot]["slide_max"] <= f1[foot]["source_slide_max_scaled"] + 0.01
    legs = planted.edits[-1].details["plant_feet"]["legs"]
    assert set(legs) == {"LowerLeg.L", "LowerLeg.R"}
    assert planted.edits[-1].quality.limb_max > free.edits[-1].quality.limb_max
    # the arms are not touched by the planting
    arms = planted.edits[-1].quality.bones
    assert max(arms[j]["max"] for j in ("UpperArm.L", "LowerArm.R")) <= np.radians(0.1)


def test_written_character_validates(onto_robot):
    import gltf_validator

    gltf_validator.assert_valid([onto_robot[3]])


def test_spine_chains_of_different_lengths_are_distributed_by_fraction():
    """A source spine of three bones onto a target of one (and a neck of two onto one): each
    target bone points where the source chain's points at its end fractions of the rest
    length do, exactly (f64); the limbs are unaffected."""
    body = [list(b) for b in BODY]
    i = SRC.index("Spine")
    # the source's Spine (0.1) then Chest (0.2) become Spine, Spine1, Spine2, Chest
    src_body = body[: i + 1] + [
        ["Spine1", "-", "Spine", (0.01, 0.08, 0.0)],
        ["Spine2", "-", "Spine1", (-0.01, 0.07, 0.01)],
    ]
    rest = [b[:] for b in body[i + 1 :]]
    for b in rest:
        if b[0] == "Chest":
            b[2], b[3] = "Spine2", (0.0, 0.05, 0.0)
        if b[0] == "Neck":
            b[3] = (0.0, 0.2, 0.0)
    src_body += rest
    names = [b[0] for b in src_body]
    parents = [-1 if b[2] is None else names.index(b[2]) for b in src_body]
    src = slerp.Skeleton(names, parents, translations=[b[3] for b in src_body])
    tgt = _target(11)
    clip = _motion(src, 12)
    out = retarget(clip, tgt)
    assert out.edits[-1].mapping.roles["spine"] == (("Spine", "Spine1", "Spine2"), ("spine_01",))
    _, Ps = _world(clip)
    _, Pt = _world(out)
    _, P0 = (np.asarray(a) for a in slerp.forward_kinematics(src, src.rest_pose()))
    chain = [src.index(n) for n in ("Spine", "Spine1", "Spine2", "Chest", "Neck")]
    seg = np.linalg.norm(np.diff(P0[chain], axis=0), axis=1)
    fs = np.concatenate([[0], np.cumsum(seg)]) / seg.sum()
    _, T0 = (np.asarray(a) for a in slerp.forward_kinematics(tgt, tgt.rest_pose()))
    tchain = [tgt.index(n) for n in ("spine_01", "chest", "neck")]
    tseg = np.linalg.norm(np.diff(T0[tchain], axis=0), axis=1)
    ft = np.concatenate([[0], np.cumsum(tseg)]) / tseg.sum()

    def at(x):
        k = min(int(np.searchsorted(fs, x, side="right")) - 1, len(chain) - 2)
        lam = (x - fs[k]) / (fs[k + 1] - fs[k])
        return (1 - lam) * Ps[:, chain[k]] + lam * Ps[:, chain[k + 1]]

    for b in range(2):  # spine_01 -> chest, chest -> neck
        dt = Pt[:, tchain[b + 1]] - Pt[:, tchain[b]]
        assert angle(dt, at(ft[b + 1]) - at(ft[b])).max() <= 1e-9, b
    for (a, b), (ta, tb) in PAIRS[4:]:  # the limbs
        ds = Ps[:, src.index(b)] - Ps[:, src.index(a)]
        dt = Pt[:, tgt.index(tb)] - Pt[:, tgt.index(ta)]
        assert angle(ds, dt).max() <= 1e-9, (a, b)


def _hand(names: list[str], parents: list[int], offs: list, hand: str, chain: list[str],
          step: tuple[float, float, float]) -> None:  # fmt: skip
    """Append a finger chain under ``hand``, each joint ``step`` further."""
    parent = names.index(hand)
    for n in chain:
        names.append(n)
        parents.append(parent)
        offs.append(step)
        parent = len(names) - 1


def test_finger_chains_are_recognised_by_name_and_topology():
    """Unity humanoid names, a palm per finger (robot.glb), one unnamed chain (CMU's
    LFingers: the middle finger), and two chains of one finger (ambiguous, by name)."""

    def skel(fingers: dict[str, list[str]]) -> slerp.Skeleton:
        names = list(SRC)
        parents = list(PARENTS)
        offs = [b[3] for b in BODY]
        for chain in fingers.values():
            _hand(names, parents, offs, "LeftHand", chain, (0.03, 0.0, 0.0))
        return slerp.Skeleton(names, parents, translations=offs)

    unity = recognise(
        skel(
            {
                "thumb": ["Left Thumb Proximal", "Left Thumb Intermediate", "Left Thumb Distal"],
                "index": ["Left Index Proximal", "Left Index Intermediate"],
                "pinky": ["Left Little Proximal", "Left Little Distal"],
            }
        )
    )
    assert unity.joints["left_thumb"] == (
        "Left Thumb Proximal",
        "Left Thumb Intermediate",
        "Left Thumb Distal",
    )
    assert unity.joints["left_index"] == ("Left Index Proximal", "Left Index Intermediate")
    assert unity.joints["left_pinky"] == ("Left Little Proximal", "Left Little Distal")
    assert unity.joints["left_middle"] == () and unity.joints["right_thumb"] == ()
    palms = recognise(skel({"i": ["Palm1.L", "Index.L", "Index2.L"], "t": ["Thumb.L"]}))
    assert palms.joints["left_index"] == ("Palm1.L", "Index.L", "Index2.L")
    cmu = recognise(skel({"f": ["LeftFingerBase", "LFingers"], "t": ["LThumb"]}))
    assert cmu.joints["left_middle"] == ("LeftFingerBase", "LFingers")
    assert cmu.joints["left_thumb"] == ("LThumb",)
    two = recognise(skel({"a": ["LeftIndexA1", "LeftIndexA2"], "b": ["LeftIndexB1"]}))
    assert two.joints["left_index"] == ()
    assert two.ambiguous["left_index"] == ("LeftIndexA1", "LeftIndexA2", "LeftIndexB1")
    assert "left_index" in two.notes
    both = recognise(skel({"x": ["LeftIndexRing1", "LeftIndexRing2"], "t": ["LeftThumb1"]}))
    assert both.joints["left_index"] == both.joints["left_ring"] == ()
    assert both.ambiguous["left_ring"] == ("LeftIndexRing1", "LeftIndexRing2")
    assert both.joints["left_thumb"] == ("LeftThumb1",) and "left_index" in both.notes


def test_fingers_of_different_lengths_point_where_the_source_fingers_do():
    """A Mixamo-like hand (three phalanges per finger off the hand) onto a Blender-like one
    (a palm bone, then two phalanges, and a two-bone thumb), 2x: every target finger bone
    points where the source's finger chain (from the hand's joint, since only the target has
    a palm) does at the same fractions of its rest length, exactly (f64)."""
    names, parents, offs = list(SRC), list(PARENTS), [b[3] for b in BODY]
    _hand(names, parents, offs, "LeftHand", ["LeftHandIndex1", "LeftHandIndex2",
          "LeftHandIndex3", "LeftHandIndex3_end"], (0.03, 0.0, 0.01))  # fmt: skip
    _hand(names, parents, offs, "LeftHand", ["LeftHandThumb1", "LeftHandThumb2",
          "LeftHandThumb3", "LeftHandThumb3_end"], (0.02, -0.01, 0.02))  # fmt: skip
    src = slerp.Skeleton(names, parents, translations=offs)
    tn, tp, to = list(TGT), list(PARENTS), [tuple(2 * x for x in b[3]) for b in BODY]
    _hand(tn, tp, to, "hand.L", ["Palm1.L", "Index.L", "Index2.L", "Index2_end.L"],
          (0.05, 0.0, 0.0))  # fmt: skip
    to[tn.index("Palm1.L")] = (0.0, 0.0, 0.0)  # the palm starts at the hand's joint
    _hand(tn, tp, to, "hand.L", ["Thumb.L", "Thumb2.L", "Thumb2_end.L"], (0.04, 0.0, 0.03))
    tgt = slerp.Skeleton(tn, tp, translations=to)
    clip = _motion(src, 21)
    out = retarget(clip, tgt)
    m = out.edits[-1].mapping
    assert m.target("left_index") == ("Palm1.L", "Index.L", "Index2.L")
    assert m.source("left_thumb") == ("LeftHandThumb1", "LeftHandThumb2", "LeftHandThumb3")
    _, Ps = _world(clip)
    _, Pt = _world(out)
    _, P0 = (np.asarray(a) for a in slerp.forward_kinematics(src, src.rest_pose()))
    _, T0 = (np.asarray(a) for a in slerp.forward_kinematics(tgt, tgt.rest_pose()))
    for s_chain, t_chain in [
        (["LeftHand", "LeftHandIndex1", "LeftHandIndex2", "LeftHandIndex3", "LeftHandIndex3_end"],
         ["Palm1.L", "Index.L", "Index2.L", "Index2_end.L"]),
        (["LeftHandThumb1", "LeftHandThumb2", "LeftHandThumb3", "LeftHandThumb3_end"],
         ["Thumb.L", "Thumb2.L", "Thumb2_end.L"]),
    ]:  # fmt: skip
        cs = [src.index(n) for n in s_chain]
        seg = np.linalg.norm(np.diff(P0[cs], axis=0), axis=1)
        fs = np.concatenate([[0], np.cumsum(seg)]) / seg.sum()
        ct = [tgt.index(n) for n in t_chain]
        tseg = np.linalg.norm(np.diff(T0[ct], axis=0), axis=1)
        ft = np.concatenate([[0], np.cumsum(tseg)]) / tseg.sum()

        def at(x, fs=fs, cs=cs):
            k = min(int(np.searchsorted(fs, x, side="right")) - 1, len(cs) - 2)
            lam = (x - fs[k]) / (fs[k + 1] - fs[k])
            return (1 - lam) * Ps[:, cs[k]] + lam * Ps[:, cs[k + 1]]

        for b in range(len(ct) - 1):
            dt = Pt[:, ct[b + 1]] - Pt[:, ct[b]]
            assert angle(dt, at(ft[b + 1]) - at(ft[b])).max() <= 1e-9, t_chain[b]


@pytest.mark.parametrize("name", ["cmu_01_01", "test_freebvh"])
def test_planted_feet_targets_on_the_written_file(name, tmp_path):
    """The issue's planted-feet targets on the benchmark rows, by the tests' own FK of the
    written glb: during the source's contacts, each foot within the source's own contact
    height deviation × scale + 2 cm of the floor, sliding no more than the source's own
    slide × scale + 1 cm (the hips moved so that the held feet stay within reach)."""
    from slerp.edit import find_contacts
    from slerp.edit.contacts import runs
    from slerp.retarget.files import retarget_to

    motion = MOTIONS[name]
    out = tmp_path / "planted.glb"
    res = retarget_to(out, sio.read(motion), onto=ROBOT, name="Planted", plant_feet=True)
    g = Animated(out, "Planted")
    src = sio.read(motion).clips[0]
    sk = src.skeleton
    table = json.loads((TABLES / f"{name}-robot.json").read_text(encoding="utf-8"))["roles"]
    feet_s = [table[f"{s}_foot"]["source"][0] for s in ("left", "right")]
    low_s = [table[r]["source"][0] for r in table if r.endswith(("_foot", "_toes"))]
    times = np.asarray(g.times, dtype=np.float64)
    keys = np.unique(np.concatenate([c.times for c in src.channels.values()]))
    times = keys[np.abs(keys[:, None] - times[None, :]).argmin(axis=0)]
    c = find_contacts(src, feet_s, times=times)
    _, P = (np.asarray(a) for a in slerp.forward_kinematics(sk, src.sample(times)))
    _, P0 = (np.asarray(a) for a in slerp.forward_kinematics(sk, sk.rest_pose()))
    hips = sk.index(table["hips"]["source"][0])
    low = [sk.index(n) for n in low_s]
    floor_s = P[:, low, 1].min()
    # the scale: hip heights above the lowest foot joint at rest (robot: Body over its feet)
    robot = sio.read(ROBOT).skeleton
    _, R0 = (np.asarray(a) for a in slerp.forward_kinematics(robot, robot.rest_pose()))
    floor_t = min(R0[robot.index(f), 1] for f in ("Foot.L", "Foot.R"))
    k = (R0[robot.index("Body"), 1] - floor_t) / (P0[hips, 1] - P0[low, 1].min())
    for f, (s, foot) in enumerate(zip(feet_s, ("Foot.L", "Foot.R"))):
        row = c.mask[f]
        assert row.sum() > 5, (name, foot)
        x, xs = g.pos(foot), P[:, sk.index(s)]
        height = np.abs(x[row, 1] - floor_t).max()
        assert height <= k * np.abs(xs[row, 1] - floor_s).max() + 0.02, (name, foot, height)

        def slide(p, row=row):
            return max(
                np.linalg.norm(p[a : b + 1][:, [0, 2]] - p[a][[0, 2]], axis=1).max()
                for a, b in runs(row)
            )

        assert slide(x) <= k * slide(xs) + 0.01, (name, foot, slide(x), k * slide(xs))
    # the knees' poles follow the planted legs: in the plane of hip, knee and ankle
    for s in ("L", "R"):
        hip, knee, ankle = (g.pos(f"{n}.{s}") for n in ("UpperLeg", "LowerLeg", "Foot"))
        n = np.cross(knee - hip, ankle - knee)
        bent = np.linalg.norm(n, axis=1) > 1e-3 * np.linalg.norm(knee - hip, axis=1) ** 2
        n = n[bent] / np.linalg.norm(n[bent], axis=1, keepdims=True)
        pole = g.pos(f"PoleTarget.{s}")[bent] - knee[bent]
        assert bent.sum() > 10 and np.abs(np.sum(pole * n, axis=1)).max() < 1e-4, s
    # the hips ease into and out of their offsets: no pop (measured: under 0.9 m/s; a jump
    # from one frame to the next at 30-120 fps is several m/s)
    free = retarget(src, robot)
    _, Pf = (np.asarray(a) for a in slerp.forward_kinematics(robot, free.sample(times)))
    off = g.pos("Body") - Pf[:, robot.index("Body")]
    speed = np.linalg.norm(np.diff(off, axis=0), axis=1) / np.diff(times)
    assert 0.05 < np.linalg.norm(off, axis=1).max() and speed.max() < 1.5, speed.max()
    # what it costs in leg directions is reported
    q = res.clips[0]["quality"]
    assert q["limb_max_deg"] > 1.0 and res.clips[0]["plant_feet"]["hip_offset_max"] > 0


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3))
def test_nearest_in_balls_is_inside_and_no_farther_than_needed(seed, n):
    """Dykstra's projections: where the balls meet, the point is in every one and as near to
    the start as the nearest point of their intersection (checked against a dense sample of
    the intersection's boundary and interior, to the sample's resolution)."""
    from slerp.retarget.pelvis import nearest_in_balls

    rng = np.random.default_rng(seed)
    c = rng.normal(size=(n, 1, 3))
    r = rng.uniform(0.5, 2.0, size=(n, 1))
    x = nearest_in_balls(np.zeros((1, 3)), c, r, np.ones((n, 1), bool), rounds=200)
    pts = rng.normal(size=(40000, 3)) * 3
    inside = np.all(np.linalg.norm(pts[None] - c, axis=2) <= r, axis=0)
    if not inside.any():
        return
    assert np.all(np.linalg.norm(x[0] - c[:, 0], axis=1) <= r[:, 0] + 1e-6)
    best = np.linalg.norm(pts[inside], axis=1).min()
    assert np.linalg.norm(x[0]) <= best + 1e-9


def test_a_hand_whose_children_are_driven_fingers_keeps_its_direction():
    """Mixamo onto CMU's skeleton: CMU's hand points at its children's mean (LFingers, the
    thumb's end), which the mapped fingers now move; the hand's direction is its rest one in
    its own frame, so the hand still points where the source hand does (and the fingers
    where the source's do)."""
    free = sio.read(MOTIONS["test_freebvh"]).clips[0]
    cmu = _skeleton(MOTIONS["cmu_01_01"])
    out = retarget(free, cmu)
    m = out.edits[-1].mapping
    assert m.target("left_middle") == ("LeftFingerBase", "LFingers")
    assert m.source("left_middle")[0] == "mixamorig:LeftHandMiddle1"
    bones = out.edits[-1].quality.bones
    for j in ("LeftHand", "RightHand", "LeftFingerBase", "LFingers", "RThumb"):
        assert bones[j]["max"] <= np.radians(1e-4), (j, np.degrees(bones[j]["max"]))
    # again by the tests' own FK: the hand's rest direction (to its children's mean) carried
    # by its world rotation, against the source hand's to its children's mean, in one world
    times = np.unique(np.concatenate([c.times for c in free.channels.values()]))
    Ws, Ps = _world(free)
    Wt, _ = _world(out)
    W0, P0 = (np.asarray(a) for a in slerp.forward_kinematics(cmu, cmu.rest_pose()))
    A = np.asarray(out.edits[-1].world)
    fsk = free.skeleton
    for side in ("Left", "Right"):
        h = cmu.index(f"{side}Hand")
        kids = [c for c in range(len(cmu)) if cmu.parents[c] == h]
        ends = [k for k in kids if np.linalg.norm(P0[k] - P0[h]) > 1e-9]
        ends += [g for k in kids if k not in ends for g in range(len(cmu)) if cmu.parents[g] == k]
        rest = qrot(W0[h] * [-1, -1, -1, 1], P0[ends].mean(axis=0) - P0[h])
        dt = qrot(Wt[:, h], np.broadcast_to(rest, (len(times), 3)))
        hs = fsk.index(f"mixamorig:{side}Hand")
        ks = [c for c in range(len(fsk)) if fsk.parents[c] == hs]
        ds = qrot(np.broadcast_to(A, (len(times), 4)), Ps[:, ks].mean(axis=1) - Ps[:, hs])
        assert angle(dt, ds).max() <= 1e-9, side
