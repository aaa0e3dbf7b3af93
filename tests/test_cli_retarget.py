"""``slerp retarget`` (issue 26): the character's file with the new animation (everything else
byte for byte), the summary's mapping and quality, refusals naming the option, folders with
--jobs; the written glb validates and plays in three.js as slerp's FK."""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp
import slerp.io as sio
from slerp.cli import main

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
FREE = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
BANK = DATA / "bvh" / "bvh_python_tests" / "test_mocapbank.bvh"
ROBOT = DATA / "gltf" / "cc0_characters" / "robot.glb"


def run(*args: object, code: int = 0):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == code, (res.stdout, res.stderr)
    return res


def _chunks(b: bytes) -> tuple[dict, bytes]:
    n = struct.unpack_from("<I", b, 12)[0]
    return json.loads(b[20 : 20 + n]), b[20 + n + 8 :]


@pytest.fixture(scope="module")
def walk(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("cli_retarget") / "robot_walk.glb"
    res = run("retarget", FREE, "-o", out, "--onto", ROBOT, "--name", "Mocap", "--json")
    return out, json.loads(res.stdout)


def test_retarget_adds_the_clip_and_keeps_the_character(walk):
    out, info = walk
    (c,) = info["clips"]
    assert c["added_as"] == "Mocap" and c["frames"] == 69
    assert c["mapping"]["roles"]["left_upper_arm"] == {
        "source": ["mixamorig:LeftArm"],
        "target": ["UpperArm.L"],
    }
    assert c["mapping"]["unmapped"]["left_hand"] == "target"
    assert c["quality"]["limb_max_deg"] <= 0.1 and c["quality"]["max_deg"] <= 5.0
    before, after = sio.read(ROBOT), sio.read(out)
    assert [k.name for k in after.clips] == [k.name for k in before.clips] + ["Mocap"]
    (js0, bin0), (js1, bin1) = _chunks(ROBOT.read_bytes()), _chunks(out.read_bytes())
    assert bin1[: len(bin0.rstrip(b"\0"))] == bin0.rstrip(b"\0")
    for key in ("meshes", "skins", "materials", "images", "textures", "nodes", "accessors"):
        if key == "accessors":
            assert js1[key][: len(js0[key])] == js0[key]
        else:
            assert js1.get(key) == js0.get(key), key
    assert js1["animations"][: len(js0["animations"])] == js0["animations"]
    # the new animation is the library's retarget, within float32
    new = after.clips[-1]
    want = slerp.retarget.retarget(sio.read(FREE).clips[0], before.skeleton)
    t = np.asarray(new.channel("UpperArm.L", "rotation").times)
    a, b = new.sample(t).rotations, want.sample(t).rotations
    assert np.max(np.abs(np.abs(np.sum(a * b, axis=-1)) - 1)) <= 1e-6


def test_text_summary_lists_mapping_unmapped_and_quality(tmp_path):
    res = run("retarget", BANK, "-o", tmp_path / "r.glb", "--onto", ROBOT)
    text = res.stdout
    assert "left_upper_arm: LeftShoulder -> UpperArm.L" in text
    assert "left_clavicle: LeftCollar -> Shoulder.L" in text
    assert "unmapped roles: left_hand (no target)" in text
    assert "kept at rest:" in text and "direction error: max" in text


def test_refusals_name_the_option(tmp_path):
    copy = tmp_path / "robot.glb"
    shutil.copy(ROBOT, copy)
    res = run("retarget", FREE, "-o", copy, "--onto", copy, code=1)
    assert "--onto" in res.stderr and "new file" in res.stderr
    res = run("retarget", FREE, "-o", tmp_path / "a.glb", "--onto", ROBOT, "--name",
              "Robot_Walking", code=1)  # fmt: skip
    assert "'Robot_Walking'" in res.stderr and "--name" in res.stderr
    res = run("retarget", FREE, "-o", tmp_path / "a.glb", code=1)
    assert "--onto" in res.stderr
    bad = tmp_path / "map.json"
    bad.write_text(json.dumps({"roles": {"left_foot": {"target": ["Foot.X"]}}}))
    res = run("retarget", FREE, "-o", tmp_path / "a.glb", "--onto", ROBOT, "--map", bad, code=1)
    assert "'Foot.X'" in res.stderr and "target skeleton" in res.stderr
    res = run("retarget", FREE, "-o", tmp_path / "a.glb", "--onto", ROBOT, "--source-up", "x",
              code=1)  # fmt: skip
    assert "--source-up" in res.stderr
    assert not (tmp_path / "a.glb").exists()


def test_a_map_file_overrides_a_role(tmp_path):
    m = tmp_path / "map.json"
    m.write_text(json.dumps({"roles": {"head": {"source": ["mixamorig:Neck"]},
                                       "neck": {"source": []}}}))  # fmt: skip
    res = run("retarget", FREE, "-o", tmp_path / "a.glb", "--onto", ROBOT, "--map", m, "--json")
    (c,) = json.loads(res.stdout)["clips"]
    assert c["mapping"]["roles"]["head"]["source"] == ["mixamorig:Neck"]


def test_folders_of_motions_onto_one_character_with_jobs(tmp_path):
    src = tmp_path / "mocap"
    src.mkdir()
    shutil.copy(FREE, src / "free.bvh")
    shutil.copy(BANK, src / "bank.bvh")
    run("retarget", src, "-o", tmp_path / "out", "--onto", ROBOT, "--jobs", "2",
        "--out-format", "glb", "-q")  # fmt: skip
    got = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert got == ["bank.glb", "free.glb"]
    for p in got:
        names = [c.name for c in sio.read(tmp_path / "out" / p).clips]
        assert names[-1] == p[: -len(".glb")] and len(names) == 15  # the motion file's clip


def test_written_glb_validates(walk):
    import gltf_validator

    gltf_validator.assert_valid([walk[0]])


@pytest.fixture(scope="module", params=["cmu_01_01", "test_freebvh"])
def played(request, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("played") / f"{request.param}.glb"
    run("retarget", {"cmu_01_01": CMU, "test_freebvh": FREE}[request.param], "-o", out,
        "--onto", ROBOT, "--name", "Mocap", "-q")  # fmt: skip
    return out


def test_threejs_plays_the_new_animation_on_the_skinned_mesh_as_slerp_fk(played, probe):  # noqa: F811
    """three.js's GLTFLoader + AnimationMixer play the added animation on the robot's skinned
    mesh: every node's world position equals slerp's FK of the clip (float32 tolerance)."""
    from test_threejs_playback import _compare, _three_positions

    out = played
    doc = sio.read(out)
    a = len(doc.clips) - 1
    clip = doc.clips[a]
    keys = np.asarray(clip.channel("UpperArm.L", "rotation").times)
    mid = len(keys) // 2
    times = np.concatenate(
        [keys[[0, mid, -1]], (keys[mid : mid + 3] + keys[mid + 1 : mid + 4]) / 2]
    )
    _, pos = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
    info, three = _three_positions(probe, out.read_bytes(), a, times)
    assert info["animations"][a]["name"] == "Mocap"
    node_of_joint = {doc.skeleton.index(n): i for n, i in doc.source.joint_nodes.items()}
    size = 3.0  # the robot's height
    assert _compare(three, np.asarray(pos), node_of_joint, size) < 1e-5
    # the motion moves the bones
    assert np.abs(np.asarray(pos)[1] - np.asarray(pos)[0]).max() > 1e-2


from test_threejs_playback import probe  # noqa: E402,F401  (the page fixture)


def test_plant_feet_option(tmp_path):
    res = run("retarget", BANK, "-o", tmp_path / "p.glb", "--onto", ROBOT, "--plant-feet",
              "--json")  # fmt: skip
    (c,) = json.loads(res.stdout)["clips"]
    assert set(c["plant_feet"]["legs"]) == {"LowerLeg.L", "LowerLeg.R"}
    assert c["quality"]["feet"]["Foot.L"]["contact_frames"] > 0
    text = run("retarget", BANK, "-o", tmp_path / "q.glb", "--onto", ROBOT, "--plant-feet").stdout
    assert "planted LowerLeg.L: legs turned up to" in text and "contact frames" in text


def test_the_character_is_read_as_a_rig_with_the_same_skeleton():
    """read_rig: the skeleton and animation names read() finds, no track decoded."""
    from slerp.io._dispatch import read_rig

    whole, rig = sio.read(ROBOT), read_rig(ROBOT)
    assert rig.tracks == [] and rig.vectors == []
    assert rig.animations == whole.animations and len(rig.animations) == 14
    a, b = whole.skeleton, rig.skeleton
    assert a is not None and b is not None and a.names == b.names
    np.testing.assert_array_equal(a.parents, b.parents)
    np.testing.assert_array_equal(a.translations, b.translations)
    np.testing.assert_array_equal(a.rotations, b.rotations)
    # another format is read whole
    assert read_rig(BANK).tracks


def test_the_command_imports_only_what_it_needs(tmp_path):
    """``slerp retarget`` imports neither the other commands' modules nor the keyframe
    operations, the report or the optional extras (their import time is a fixed cost of
    every run)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from slerp.cli import main\n"
        f"main(['retarget', {str(BANK)!r}, '-o', {str(tmp_path / 'o.glb')!r}, '--onto', "
        f"{str(ROBOT)!r}, '-q'], standalone_mode=False)\n"
        "print(' '.join(sorted(sys.modules)))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert "slerp.retarget" in out and (tmp_path / "o.glb").exists()
    for heavy in ("matplotlib", "dask", "scipy", "slerp.report", "slerp.keyframes",
                  "slerp.cli.simplify", "slerp.cli.report", "slerp.cli.edit"):  # fmt: skip
        assert heavy not in out, heavy


_GLTFS = sorted(
    p
    for p in (DATA / "gltf").rglob("*")
    if p.suffix in (".gltf", ".glb") and "validator_negative" not in p.parts
)


@pytest.mark.parametrize("path", _GLTFS, ids=lambda p: p.name)
def test_a_clip_added_to_a_rig_writes_the_bytes_of_the_whole_document(path, tmp_path):
    """A clip added to a file read as a rig (its animations not decoded) writes the same
    bytes as added to the file read whole (its animations decoded and carried back)."""
    import warnings

    from slerp.io._dispatch import read_rig

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            whole = sio.read(path)
        except slerp.SlerpError:
            pytest.skip("not readable whole")
        sk = whole.skeleton
        if sk is None:
            pytest.skip("no skeleton")
        q = slerp.multiply(sk.rotations[0], slerp.from_axis_angle([0, 1, 0], [0.0, 0.5]))
        clip = slerp.Clip(sk, rotations={sk.names[0]: ([0.0, 1.0], q)}, name="Added")
        got = []
        for i, doc in enumerate((whole, read_rig(path))):
            out = tmp_path / str(i) / f"out{path.suffix}"
            out.parent.mkdir()
            try:  # (a refusal, such as a node with a matrix, must be the same too)
                files = sio.write(out, sio.with_clips(doc, [clip], add=True))
            except slerp.SlerpError as e:
                got.append(str(e))
                continue
            got.append([(Path(f).name, Path(f).read_bytes()) for f in sorted(map(str, files))])
    assert got[0] == got[1]
