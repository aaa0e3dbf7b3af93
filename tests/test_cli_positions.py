"""``slerp positions`` (world joint positions per frame) and ``slerp inspect``'s skeleton
tree, through the command line: outputs read back with numpy / csv / json alone and compared
with the library's forward kinematics and with an FK written in numpy on the BVH's own text
(tests/test_io_clip_tables.py)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp
import slerp.io as sio
from slerp import keyframes
from slerp.cli import main
from test_io_clip_tables import bvh_world_positions, numpy_fk, scale_of

DATA = Path(__file__).resolve().parent / "data"
FOX = DATA / "gltf/khronos/Fox.glb"
FIGURE = DATA / "gltf/khronos/RiggedFigure.glb"
CMU = DATA / "bvh/cmu/01_01.bvh"


def run(*args, code=0):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == code, (res.output, res.stderr)
    return res


def test_positions_of_cmu_npz_equal_fk_and_an_independent_fk(tmp_path):
    out = tmp_path / "01_01.npz"
    res = run("positions", CMU, "-o", out, "--bvh-unit", "0.05644")
    assert "unit: m (metres), from BVH unit 0.05644 m" in res.output
    z = np.load(out, allow_pickle=False)
    assert str(z["unit"]) == "m" and str(z["clip"]) == "01_01"
    names, ref = bvh_world_positions(CMU, 0.05644)
    assert z["names"].tolist() == names
    np.testing.assert_allclose(z["positions"], ref, rtol=0, atol=1e-9 * scale_of(ref))
    (clip,) = sio.metric_clips(sio.read(CMU), 0.05644)[0]
    _, wp = slerp.forward_kinematics(clip.skeleton, clip.sample(z["times"]))
    np.testing.assert_array_equal(z["positions"], wp)
    assert z["parents"].tolist() == clip.skeleton.parents.tolist()


def test_positions_of_a_gltf_csv_equal_fk(tmp_path):
    out = tmp_path / "fig.csv"
    res = run("positions", FIGURE, "-o", out, "--fps", "24", "--json")
    summary = json.loads(res.output)
    assert summary["unit"] == "m" and summary["output"] == [str(out)]
    with out.open(newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array(rows[1:], dtype=np.float64)
    (clip,) = sio.read(FIGURE).clips
    sk = clip.skeleton
    assert head == ["time"] + [f"{n}.position.{c}[m]" for n in sk.names for c in "xyz"]
    np.testing.assert_allclose(np.diff(body[:, 0]), 1 / 24, rtol=0, atol=1e-12)
    pose = clip.sample(body[:, 0])
    _, wp = slerp.forward_kinematics(sk, pose)
    got = body[:, 1:].reshape(len(body), len(sk), 3)
    np.testing.assert_array_equal(got, wp)
    ref = numpy_fk(sk.parents, pose.rotations, pose.translations, pose.scales)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * scale_of(ref))


def test_positions_json_of_one_clip_and_joints(tmp_path):
    out = tmp_path / "walk.json"
    res = run("positions", FOX, "-o", out, "--clip", "Walk", "--joints", "b_Hip_01,b_Head_05")
    assert "clip Walk: 18 frame(s), 2 joint(s)" in res.output
    j = json.loads(out.read_text())
    assert j["layout"] == "slerp-positions" and j["unit"] == "m" and j["clip"] == "Walk"
    assert j["names"] == ["b_Hip_01", "b_Head_05"] and j["parents"] == [-1, 0]
    (t,) = keyframes.positions(sio.read(FOX), clip="Walk", joints=["b_Hip_01", "b_Head_05"])
    np.testing.assert_array_equal(np.array(j["positions"]), t.positions)
    np.testing.assert_array_equal(np.array(j["times"]), t.times)


def test_positions_several_clips_one_file_each(tmp_path):
    res = run("positions", FOX, "-o", tmp_path / "fox.npz", "--joints", "b_Head_05")
    assert "one per clip" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "fox_Run.npz",
        "fox_Survey.npz",
        "fox_Walk.npz",
    ]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--joints", "Hips,Tail"], "slerp: error: no joint named 'Tail'; the joints are 'Hips'"),
        (["--clip", "Jog"], "slerp: error: no clip named 'Jog'; the clips are ['01_01']"),
        (["--fps", "0"], "slerp: error: --fps must be a positive number, got 0.0"),
        (["--bvh-unit", "furlong"], "slerp: error: --bvh-unit must be one of cm, m, in"),
    ],
)
def test_positions_errors_are_one_line_and_exit_1(tmp_path, args, message):
    res = run("positions", CMU, "-o", tmp_path / "p.csv", *args, code=1)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message)
    assert list(tmp_path.iterdir()) == []


def test_positions_needs_an_output_and_a_positions_format(tmp_path):
    res = run("positions", CMU, code=1)
    assert res.stderr.strip() == "slerp: error: positions needs -o OUT (.csv, .json or .npz)"
    res = run("positions", CMU, "-o", tmp_path / "p.glb", code=1)
    assert "world positions are written as csv, json, npz, not as glb" in res.stderr


def test_positions_over_a_folder_is_the_one_file_output(tmp_path):
    src = tmp_path / "in"
    (src / "a").mkdir(parents=True)
    (src / "a" / "01_01.bvh").write_bytes(CMU.read_bytes())
    (src / "fig.glb").write_bytes(FIGURE.read_bytes())
    run("positions", src, "-o", tmp_path / "out", "--out-format", "npz", "-j", "1", "--fps", "10")
    got = sorted(p.relative_to(tmp_path / "out").as_posix() for p in (tmp_path / "out").rglob("*"))
    assert got == ["a", "a/01_01.npz", "fig.npz"]
    one = tmp_path / "one.npz"
    run("positions", src / "a" / "01_01.bvh", "-o", one, "--fps", "10")
    assert (tmp_path / "out" / "a" / "01_01.npz").read_bytes() == one.read_bytes()


# --- inspect: the skeleton tree -------------------------------------------------------------


def test_inspect_prints_the_bvh_skeleton_tree():
    lines = run("inspect", CMU).output.splitlines()
    k = lines.index("  skeleton: 38 joint(s), 1 clip(s)")
    assert lines[k + 1].startswith("  clip '01_01': 0 to 22.9249 s (duration 22.9249 s)")
    tree = lines[k + 2 :]
    assert len(tree) == 38
    assert tree[0].split() == ["Hips", "R", "slerp", "2752", "T", "linear", "2752"]
    assert tree[1].startswith("      LHipJoint ") and tree[2].startswith("        LeftUpLeg ")
    leaf = next(ln for ln in tree if "LeftToeBase_end" in ln)
    assert leaf.split() == ["LeftToeBase_end", "-"]  # an End Site: no channels


def test_inspect_prints_one_tree_per_gltf_animation():
    lines = run("inspect", FOX).output.splitlines()
    assert "  skeleton: 25 joint(s), 3 clip(s)" in lines
    clips = [ln for ln in lines if ln.startswith("  clip ")]
    assert [c.split("'")[1] for c in clips] == ["Survey", "Walk", "Run"]
    k = lines.index(clips[1])
    hip = next(ln for ln in lines[k:] if "b_Hip_01" in ln)
    assert hip.split() == ["b_Hip_01", "R", "slerp", "18", "T", "linear", "18"]
    assert hip.startswith("          b_Hip_01")  # depth 3


def test_inspect_json_has_the_skeleton():
    j = json.loads(run("inspect", FOX, "--json").output)
    sk = j["skeleton"]
    assert [x["depth"] for x in sk["joints"][:4]] == [0, 1, 2, 3]
    assert sk["joints"][3] == {"name": "b_Hip_01", "depth": 3, "parent": 2}
    walk = sk["clips"][1]
    assert walk["name"] == "Walk" and walk["duration"] == pytest.approx(0.7083333, abs=1e-6)
    assert {"joint": "b_Hip_01", "path": "translation", "interpolation": "linear", "keys": 18} in (
        walk["channels"]
    )


def test_inspect_of_tracks_without_skeleton_has_no_tree(tmp_path):
    p = tmp_path / "hip.csv"
    p.write_text("time,x,y,z,w\n0,0,0,0,1\n1,0,0,0,1\n")
    out = run("inspect", p).output
    assert "skeleton" not in out
    assert "skeleton" not in json.loads(run("inspect", p, "--json").output)


def test_positions_of_tracks_without_a_skeleton_is_an_error(tmp_path):
    p = tmp_path / "hip.csv"
    p.write_text("time,x,y,z,w\n0,0,0,0,1\n1,0,0,0,1\n")
    res = run("positions", p, "-o", tmp_path / "p.npz", code=1)
    assert "has no skeleton, so its joints have no positions" in res.stderr


def test_convert_a_folder_to_clip_tables_gets_their_extensions(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    (src / "fig.glb").write_bytes(FIGURE.read_bytes())
    for fmt, ext in (("csv-wide", ".csv"), ("json-clip", ".json"), ("npz", ".npz")):
        out = tmp_path / fmt
        run("convert", src, "-o", out, "--out-format", fmt, "-j", "1")
        (p,) = out.iterdir()
        assert p.name == "fig" + ext and sio.read(p).format == fmt
