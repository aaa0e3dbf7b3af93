"""``slerp edit`` (issue 25): what it writes is the library's edit, read back; its summary
names each edit; what a file cannot hold is refused naming the option."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner

import slerp.io as sio
from slerp.cli import main

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"


def run(*args: object, code: int = 0):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == code, (res.stdout, res.stderr)
    return res


def test_edit_writes_the_library_edit(tmp_path):
    out = tmp_path / "part.bvh"
    res = run("edit", CMU, "-o", out, "--trim", "1:3", "--speed", "2", "--json")
    info = json.loads(res.stdout)
    (c,) = info["clips"]
    assert c["edits"] == ["trim: exact", "retime: exact"] and c["max_change"] == 0.0
    back = sio.read(out).clips[0]
    clip = sio.read(CMU).clips[0]
    grid = clip.channel("Hips", "rotation").times
    a = grid[np.argmin(np.abs(grid - 1))]
    want = clip.trim(a, grid[np.argmin(np.abs(grid - 3))], rebase=True).retime(2.0)
    t = back.channel("Hips", "rotation").times
    assert t.shape == want.channel("Hips", "rotation").times.shape
    q = back.sample(t).rotations
    w = want.sample(t).rotations
    assert np.max(np.abs(np.abs(np.sum(q * w, axis=-1)) - 1)) <= 1e-9  # BVH's decimals


def test_edit_text_summary_and_refusals(tmp_path):
    res = run("edit", FOX, "-o", tmp_path / "f.glb", "--clip", "Walk", "--loop", "0.2")
    assert "clip Walk" in res.stdout and "close_loop" in res.stdout
    res = run("edit", FOX, "-o", tmp_path / "m.glb", "--mirror", code=1)
    assert "--mirror" in res.stderr and "rest offsets" in res.stderr and "skins" in res.stderr
    res = run("edit", CMU, "-o", tmp_path / "m.bvh", "--speed", "-1", code=1)
    assert "--speed" in res.stderr
    res = run("edit", CMU, "-o", tmp_path / "m.bvh", "--trim", "5:1", code=1)
    assert "end" in res.stderr
    res = run("edit", FOX, "-o", tmp_path / "x.glb", "--clip", "Swim", code=1)
    assert "'Swim'" in res.stderr
    assert not (tmp_path / "m.bvh").exists()


def test_edit_into_adds_the_edited_clip_as_a_new_animation(tmp_path):
    """``--into``: the edited clip joins the character's file as a new animation; everything
    the file held before is kept (its animations, and the bytes of its buffer as a prefix)."""
    import gltf_validator

    out = tmp_path / "fox2.glb"
    res = run(
        "edit", FOX, "-o", out, "--clip", "Walk", "--reverse", "--into", FOX,
        "--name", "WalkBack", "--json",
    )  # fmt: skip
    (c,) = json.loads(res.stdout)["clips"]
    assert c["added_as"] == "WalkBack" and c["edits"] == ["reverse: exact"]
    before, after = sio.read(FOX), sio.read(out)
    assert [k.name for k in after.clips] == [k.name for k in before.clips] + ["WalkBack"]
    walk = before.clips[[k.name for k in before.clips].index("Walk")]
    new = after.clips[-1]
    t = np.linspace(0, walk.duration, 41)
    q = new.sample(t).rotations
    w = walk.reverse().sample(t).rotations
    assert np.max(np.abs(np.abs(np.sum(q * w, axis=-1)) - 1)) <= 1e-6  # float32 storage
    for old, kept in zip(before.clips, after.clips):
        assert old.name == kept.name
        p, r = old.sample(t % old.duration), kept.sample(t % old.duration)
        np.testing.assert_array_equal(p.rotations, r.rotations)
    src, dst = FOX.read_bytes(), out.read_bytes()
    import struct

    def chunks(b: bytes) -> tuple[dict, bytes]:
        n = struct.unpack_from("<I", b, 12)[0]
        js = json.loads(b[20 : 20 + n])
        return js, b[20 + n + 8 :]

    (js0, bin0), (js1, bin1) = chunks(src), chunks(dst)
    assert bin1[: len(bin0.rstrip(b"\0"))] == bin0.rstrip(b"\0")
    for key in ("meshes", "skins", "materials", "images", "textures", "nodes"):
        assert js1.get(key) == js0.get(key), key
    assert js1["animations"][: len(js0["animations"])] == js0["animations"]
    gltf_validator.assert_valid([out])
    assert (
        "added as W2"
        in run(
            "edit", FOX, "-o", tmp_path / "f3.glb", "--clip", "Walk", "--into", FOX, "--name", "W2"
        ).stdout
    )


def test_edit_into_refusals(tmp_path):
    res = run("edit", FOX, "-o", tmp_path / "a.glb", "--name", "X", code=1)
    assert "--name" in res.stderr and "--into" in res.stderr
    res = run("edit", FOX, "-o", tmp_path / "a.glb", "--clip", "Walk", "--into", FOX, code=1)
    assert "'Walk'" in res.stderr and "never replaced" in res.stderr
    res = run("edit", FOX, "-o", tmp_path / "a.glb", "--into", FOX, "--name", "X", code=1)
    assert "--name" in res.stderr and "clips" in res.stderr
    res = run("edit", CMU, "-o", tmp_path / "a.glb", "--into", FOX, "--name", "Mocap", code=1)
    assert "skeleton" in res.stderr
    copy = tmp_path / "fox.glb"
    copy.write_bytes(FOX.read_bytes())
    res = run("edit", copy, "-o", copy, "--clip", "Walk", "--into", copy, "--name", "X", code=1)
    assert copy.read_bytes() == FOX.read_bytes()
    assert not (tmp_path / "a.glb").exists()


def test_edit_mirror_of_an_asymmetric_rig_writes_its_mirrored_skeleton(tmp_path):
    """CMU's rest is not symmetric: the mirrored clip has rest offsets of its own, and a BVH
    holds nothing else, so the file is written anew from the mirrored clip (skeleton included);
    its forward kinematics is the in-memory mirror's, in the file's own unit."""
    import slerp
    from slerp.edit import mirror

    for out in (tmp_path / "m.bvh", tmp_path / "m.glb"):
        run("edit", CMU, "-o", out, "--mirror", "--trim", "0:1")
        back = sio.read(out).clips[0]
        src = sio.read(CMU).clips[0]
        grid = src.channel("Hips", "rotation").times
        want = mirror(src.trim(0.0, float(grid[np.argmin(np.abs(grid - 1))]), rebase=True))
        t = back.channel("Hips", "rotation").times[::7]
        scale = 1.0 if out.suffix == ".bvh" else 0.01  # glTF in metres, CMU read in cm
        got = slerp.forward_kinematics(back.skeleton, back.sample(t))[1]
        ref = slerp.forward_kinematics(want.skeleton, want.sample(t))[1] * scale
        names = list(back.skeleton.names)
        idx = [names.index(n) for n in want.skeleton.names]
        size = float(np.ptp(ref.reshape(-1, 3), axis=0).max())
        assert np.max(np.abs(got[:, idx] - ref)) <= 1e-5 * size
