"""Real clients: Blender's own glTF importer (Debian's blender 3.4.1, its bundled
``io_scene_gltf2``) imports what slerp writes, with the animations slerp added, and poses it as
slerp computes it.

Each test runs one background Blender through tests/blender_harness.py (skipped loudly where
Blender is missing, failing under ``CI``) and compares, at a few key times of the animation,
Blender's world positions of every bone head (skinned characters) or object (bare node
hierarchies), converted back to glTF's Y-up, with slerp's forward kinematics of the clip as
slerp reads the written file. Heads, not bone orientations: Blender's importer re-orients every
edit bone (see tests/blender_probe.py), the joints' world positions are what it keeps. Key
times only: between keys Blender interpolates each quaternion component linearly (its fcurves),
not by slerp. Tolerance: 1e-5 of the character's size (float32 storage, Blender's float32
matrices).

* ``slerp retarget`` of 2 s of CMU 01_01 onto Quaternius' robot.glb: Blender finds the new
  action beside the robot's 14, with the fcurves of every channel of the clip;
* a BVH converted to .glb (bare nodes: Blender makes empties, one action per animated node);
* ``slerp edit --into Fox.glb`` (an animation added to a skinned Khronos sample);
* ``--compress meshopt``: Blender 3.4's importer has no meshopt decoder and refuses the file by
  the extension's name (README's known limitation) -- shown, not passed silently.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import blender_harness as bh
import slerp
import slerp.io as sio
from slerp.cli import main

# one worker under pytest-xdist (`make test`): one Blender at a time
pytestmark = pytest.mark.xdist_group("blender")

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
ROBOT = DATA / "gltf" / "cc0_characters" / "robot.glb"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"
TOL = 1e-5  # of the character's size


def run(*args: object) -> None:
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == 0, (res.stdout, res.stderr)


@pytest.fixture(scope="module")
def cmu_short(tmp_path_factory) -> Path:
    """The first 2 s of CMU 01_01 (240 frames at 120 fps), cut by ``slerp edit --trim``."""
    out = tmp_path_factory.mktemp("blender") / "01_01_2s.bvh"
    run("edit", CMU, "-o", out, "--trim", "0:2", "-q")
    return out


def _key_times(clip: slerp.Clip, joint: str, path: str = "rotation") -> np.ndarray:
    keys = np.asarray(clip.channel(joint, path).times)
    return keys[[0, 1, len(keys) // 3, len(keys) // 2, len(keys) - 1]]


def _fk(doc: sio.Document, clip: slerp.Clip, times: np.ndarray) -> dict[str, np.ndarray]:
    """slerp's world position of every joint (by name) at ``times``: (times, 3)."""
    _, pos = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
    pos = np.asarray(pos)
    return {n: pos[:, clip.skeleton.index(n)] for n in clip.skeleton.names}


def _size(fk: dict[str, np.ndarray]) -> float:
    p = np.stack([v[0] for v in fk.values()])
    return float(np.max(p.max(axis=0) - p.min(axis=0)))


def _worst(blender: dict[str, np.ndarray], fk: dict[str, np.ndarray], size: float) -> float:
    return max(float(np.max(np.linalg.norm(blender[n] - fk[n], axis=-1))) / size for n in blender)


def _check_action(res: dict, anim: str, obj: str, clip: slerp.Clip, fps: float) -> None:
    """The importer's action for ``anim`` on ``obj``: its frame range is the clip's, and it
    holds an fcurve for every component of every channel of the clip."""
    act = bh.action(res, f"{anim}_{obj}")
    assert act["frame_range"] == pytest.approx([0.0, clip.duration * fps], abs=1e-3)
    assert act["channels"] == bh.channels_of(clip)


def test_retargeted_clip_imports_in_blender_with_its_action_and_slerp_fk(tmp_path, cmu_short):
    out = tmp_path / "robot_walk.glb"
    run("retarget", cmu_short, "-o", out, "--onto", ROBOT, "--name", "Walk01", "-q")
    doc = sio.read(out)
    clip = doc.clips[-1]
    assert clip.name == "Walk01"
    times = _key_times(clip, "UpperArm.L")
    res = bh.probe(out, "Walk01", times)
    assert res["imported"] and res["blender"].startswith("3.4")
    robot = [c.name for c in sio.read(ROBOT).clips]
    assert len(robot) == 14
    # the new animation is one more NLA track (and action) of the armature, beside the 14
    assert sorted(res["tracks"]["RobotArmature"]) == sorted([*robot, "Walk01"])
    assert {a["name"] for a in res["actions"]} == {f"{n}_RobotArmature" for n in robot + ["Walk01"]}
    _check_action(res, "Walk01", "RobotArmature", clip, res["fps"])
    # every joint of the skin is a bone; their heads are slerp's FK of the new clip
    heads = bh.bone_heads(res, "RobotArmature")
    assert len(heads) == 43 and set(heads) <= set(clip.skeleton.names)
    fk = _fk(doc, clip, times)
    size = _size(fk)
    assert 2.0 < size < 10.0  # the robot (with its pole targets), in metres
    err = _worst(heads, fk, size)
    assert err < TOL, f"Blender vs slerp FK of the retargeted clip: {err:.3g} of the size"
    # the armature object itself (the root node) sits where slerp puts it
    obj = bh.object_positions(res)
    assert _worst({"RobotArmature": obj["RobotArmature"]}, fk, size) < TOL
    # and the clip moves the bones (the comparison is not of rest poses)
    moved = max(float(np.max(np.abs(h - h[0]))) for h in heads.values())
    assert moved > 0.05


def test_converted_bvh_imports_as_a_node_hierarchy_with_slerp_fk(tmp_path, cmu_short):
    """A BVH as .glb: bare nodes, no skin; Blender makes one empty per node and one action per
    animated node (``ANIM_NODE``); their world positions are the BVH's FK (metres)."""
    out = tmp_path / "01_01.glb"
    run("convert", cmu_short, "-o", out, "--bvh-unit", "0.05644", "-q")
    doc = sio.read(out)
    (clip,) = doc.clips
    times = _key_times(clip, "Hips")
    res = bh.probe(out, clip.name, times)
    assert res["imported"] and res["armatures"] == {}
    names = set(clip.skeleton.names)
    empties = {n for n, o in res["objects"].items() if o["type"] == "EMPTY"}
    assert empties == names  # every joint and End Site, nothing else
    # one action per animated joint, holding that joint's channels
    want = bh.channels_of(clip)
    assert {a["name"] for a in res["actions"]} == {f"{clip.name}_{j}" for j in want}
    for j in ("Hips", "LeftUpLeg", "RightForeArm"):
        act = bh.action(res, f"{clip.name}_{j}")
        assert act["channels"] == {"": want[j]}  # the object's own location / rotation
        assert act["frame_range"][1] == pytest.approx(clip.duration * res["fps"], abs=1e-3)
    fk = _fk(doc, clip, times)
    pos = {n: v for n, v in bh.object_positions(res).items() if n in names}
    size = _size(fk)
    assert size > 1.0  # a person in metres
    err = _worst(pos, fk, size)
    assert err < TOL, f"Blender vs slerp FK of the converted BVH: {err:.3g} of the size"
    # root motion came through: the hips travel
    assert np.linalg.norm(pos["Hips"][-1] - pos["Hips"][0]) > 0.3


def test_animation_added_into_fox_imports_in_blender_with_slerp_fk(tmp_path):
    out = tmp_path / "fox_back.glb"
    run("edit", FOX, "-o", out, "--clip", "Walk", "--reverse", "--into", FOX,
        "--name", "WalkBack", "-q")  # fmt: skip
    doc = sio.read(out)
    clip = doc.clips[-1]
    assert clip.name == "WalkBack"
    joint, path = next(iter(clip.channels))
    times = _key_times(clip, joint, path)
    res = bh.probe(out, "WalkBack", times)
    assert res["imported"]
    (arma,) = res["armatures"]
    fox = [c.name for c in sio.read(FOX).clips]
    assert sorted(res["tracks"][arma]) == sorted([*fox, "WalkBack"])
    _check_action(res, "WalkBack", arma, clip, res["fps"])
    heads = bh.bone_heads(res, arma)
    assert len(heads) >= 20 and set(heads) <= set(clip.skeleton.names)
    fk = _fk(doc, clip, times)
    size = _size(fk)
    err = _worst(heads, fk, size)
    assert err < TOL, f"Blender vs slerp FK of the added animation: {err:.3g} of the size"
    moved = max(float(np.max(np.abs(h - h[0]))) / size for h in heads.values())
    assert moved > 0.01


def _required_extensions(path: Path) -> list[str]:
    data = path.read_bytes()
    n = struct.unpack_from("<I", data, 12)[0]
    return list(json.loads(data[20 : 20 + n]).get("extensionsRequired", []))


def test_meshopt_glb_is_refused_by_blender_34_by_the_extension_name(tmp_path, cmu_short):
    """Known limitation (README): Blender 3.4's importer has no EXT_meshopt_compression
    decoder. The file is valid and slerp reads it back; Blender refuses it, naming the
    extension, instead of importing something else."""
    out = tmp_path / "01_01_meshopt.glb"
    run("convert", cmu_short, "-o", out, "--compress", "meshopt", "-q")
    assert _required_extensions(out) == ["EXT_meshopt_compression"]
    assert len(sio.read(out).clips) == 1
    res = bh.probe(out)
    assert res["imported"] is False
    assert "EXT_meshopt_compression" in res["error"] and "not available" in res["error"]
