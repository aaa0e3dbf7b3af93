"""The file commands of the command line: inspect, resample, simplify, convert, interpolate —
their outputs checked by reading the files back, their exit codes (0 / 1 bad input / 2
internal error), one-line error messages, atomic writes and untouched inputs."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp
import slerp.io as sio
from conftest import rot_angle
from slerp.cli import main

DATA = Path(__file__).resolve().parent / "data"
FOX = DATA / "gltf/khronos/Fox.glb"
CMU = DATA / "bvh/cmu/01_01.bvh"
BANK = DATA / "bvh/bvh_python_tests/test_mocapbank.bvh"
CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"


def run(*args, ok=True):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    if ok:
        assert res.exit_code == 0, (res.output, res.stderr)
    return res


def digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def copy(src: Path, dst_dir: Path) -> Path:
    dst_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy(src, dst_dir / src.name)
    if src.suffix == ".gltf":
        for b in json.loads(src.read_text()).get("buffers", []):
            if "uri" in b and not b["uri"].startswith("data:"):
                shutil.copy(src.parent / b["uri"], dst_dir / b["uri"])
    return dst_dir / src.name


# --- help ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("cmd", ["inspect", "resample", "simplify", "convert", "interpolate"])
def test_every_command_has_help_with_examples(cmd):
    res = run(cmd, "--help")
    assert "Examples:" in res.output and f"slerp {cmd}" in res.output


@pytest.mark.parametrize("cmd", sorted(c for c in main.commands if c != "demo"))
def test_help_examples_are_one_per_line(cmd):
    # click rewraps a paragraph unless it follows a line holding only "\\b" (the backspace
    # character): a docstring's "\\\\b" prints as a literal and runs the examples together
    out = run(cmd, "--help").output
    assert "\\b" not in out and "\x08" not in out
    if "Examples:" in out:
        tail = out.split("Examples:", 1)[1].split("Options:", 1)[0]
        ex = [x.strip() for x in tail.replace("\\\n", " ").splitlines() if x.strip()]
        assert ex and all(x.count("slerp ") == 1 for x in ex), ex  # one command a line


def test_group_help_lists_the_commands_and_demo_still_works():
    res = run("--help")
    for cmd in ["demo", "inspect", "resample", "simplify", "convert", "interpolate"]:
        assert cmd in res.output
    assert "Slerp" in run("demo").output


# --- inspect ------------------------------------------------------------------------------------


SAMPLES = [
    p
    for p in sorted(DATA.rglob("*"))
    if p.suffix in (".glb", ".gltf", ".bvh") and "validator_negative" not in str(p)
]


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_inspect_every_sample_file(path):
    res = run("inspect", path, "--json")
    s = json.loads(res.output)
    doc = sio.read(path)
    assert s["format"] == doc.format and len(s["tracks"]) == len(doc.tracks)
    for row, t in zip(s["tracks"], doc.tracks):
        assert row["name"] == t.name and row["keys"] == len(t) and row["method"] == t.method
        q = t.rotations
        if len(t) > 1:
            steps = rot_angle(q[:-1], q[1:])
            assert row["largest_step_deg"] == pytest.approx(np.degrees(steps.max()), abs=1e-9)
            assert row["sign_flips"] == int(np.sum(np.sum(q[:-1] * q[1:], axis=1) < 0))
        assert row["non_unit_keys"] == t.non_unit_keys
        assert row["duration"] == pytest.approx(t.times[-1] - t.times[0])
    text = run("inspect", path).output
    assert doc.tracks[0].name in text and "largest step" in text


def test_inspect_reports_sign_flips_and_non_unit_keys():
    s = json.loads(run("inspect", DATA / "gltf/khronos/AnimatedTriangle.gltf", "--json").output)
    (row,) = s["tracks"]
    # keys (0,0,0,1) (0,0,.7,.7) (0,0,1,0) (0,0,.7,-.7) (0,0,0,1): the w sign flips once,
    # twice more from (0,0,.7,-.7) back to (0,0,0,1) - counted as stored
    assert row["sign_flips"] >= 1 and row["non_unit_keys"] >= 1
    assert row["largest_step_deg"] == pytest.approx(90, abs=0.05)


@pytest.mark.parametrize(
    "name, words",
    [
        ("invalid_input_values.gltf", ["negative", "strictly increase"]),
        ("quaternion_non_unit_values.gltf", ["not a unit quaternion"]),
        ("quaternion_cubic_non_unit_values.gltf", ["not a unit quaternion"]),
        ("sampler_too_few_cubic_frames.gltf", ["at least 2 keys"]),
    ],
)
def test_inspect_negative_files_exit_1_with_one_line(name, words):
    res = run("inspect", DATA / "gltf/validator_negative" / name, ok=False)
    assert res.exit_code == 1
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("slerp: error: ")
    assert name in lines[0] and "animations[0].samplers[0]" in lines[0]
    for w in words:
        assert w in lines[0]


# --- resample -----------------------------------------------------------------------------------


def test_resample_gltf_squad(tmp_path):
    out = tmp_path / "fox60.glb"
    res = run("resample", FOX, "-o", out, "--fps", 60, "--method", "squad", "--json")
    s = json.loads(res.output)
    assert s["output"] == [str(out)] and len(s["tracks"]) == 60
    assert res.stderr == ""  # no progress bar: stdout is not a terminal
    a, b = sio.read(FOX), sio.read(out)
    for ta, tb in zip(a.tracks, b.tracks):
        assert tb.method == "slerp"
        lin = slerp.Track(tb.times, tb.rotations, "slerp", extrapolate="clamp")
        assert np.max(rot_angle(lin(ta.times), ta.rotations)) < 1e-6  # the keys, at their times
        sq = slerp.Track(ta.times, ta.rotations, "squad", extrapolate="clamp")
        assert np.max(rot_angle(sq(tb.times), tb.rotations)) < 1e-6  # squad in between
        row = next(r for r in s["tracks"] if r["name"] == ta.name)
        assert (row["keys_before"], row["keys_after"]) == (len(ta), len(tb))


def test_resample_one_track_leaves_the_others_alone(tmp_path):
    out = tmp_path / "o.glb"
    run("resample", FOX, "-o", out, "--fps", 30, "--track", "Run/b_Neck_04", "-q")
    a, b = sio.read(FOX), sio.read(out)
    for ta, tb in zip(a.tracks, b.tracks):
        if ta.name == "Run/b_Neck_04":
            assert len(tb) > len(ta)
        else:
            np.testing.assert_array_equal(ta.rotations, tb.rotations)
            np.testing.assert_array_equal(ta.times, tb.times)


def test_resample_bvh_to_bvh_and_to_csv(tmp_path):
    run("resample", BANK, "-o", tmp_path / "b15.bvh", "--fps", 15, "-q")
    b = sio.read(tmp_path / "b15.bvh")
    a = sio.read(BANK)
    assert len(b.tracks[0]) == 228 and b.frame_time == pytest.approx(2 * a.frame_time)
    text = (tmp_path / "b15.bvh").read_bytes()
    assert text.count(b"\r\n") > 200  # CRLF kept
    for ta, tb in zip(a.tracks, b.tracks):
        assert tb.seq == ta.seq
        assert np.max(rot_angle(tb.rotations, ta.rotations[::2])) < 1e-6  # 2 decimals, degrees
    run("resample", BANK, "-o", tmp_path / "b.csv", "--fps", 60, "--grid-only", "-q")
    c = sio.read(tmp_path / "b.csv")
    assert len(c.tracks) == 19 and len(c.tracks[0]) == 909


def test_resample_bvh_to_json_is_grid_only_by_default(tmp_path):
    run("resample", CMU, "-o", tmp_path / "c.json", "--fps", 60, "--track", "Hips", "-q")
    (t,) = sio.read(tmp_path / "c.json").tracks
    # the frames are samples, not keys to keep: 1/60 s apart, and the last frame's time
    assert len(t) == 1377 and t.times[-1] == sio.read(CMU).tracks[0].times[-1]
    np.testing.assert_allclose(np.diff(t.times[:-1]), 1 / 60, rtol=1e-9)
    run("resample", CMU, "-o", tmp_path / "k.json", "--fps", 60, "--track", "Hips", "--keep-keys")
    k = sio.read(tmp_path / "k.json").tracks[0]
    assert np.isin(sio.read(CMU).tracks[0].times, k.times).all()  # every key, and the grid


def test_resample_bvh_lin_euler_in_each_joints_order(tmp_path):
    run("resample", BANK, "-o", tmp_path / "e.bvh", "--fps", 60, "--method", "lin_euler", "-q")
    a, b = sio.read(BANK), sio.read(tmp_path / "e.bvh")
    rows = a.source.values
    for ta, tb in zip(a.tracks, b.tracks):
        cols = next(j for j in a.source.joints if j.name == ta.name).rotation_cols()
        # halfway between frames 0 and 1: the mean of their angles, in the joint's own order
        mid = slerp.from_euler(ta.seq, 0.5 * (rows[0, cols] + rows[1, cols]), degrees=True)
        assert rot_angle(tb.rotations[1], mid) < 1e-5


def test_resample_by_angle_to_bvh_is_bad_input(tmp_path):
    res = run("resample", BANK, "-o", tmp_path / "x.bvh", "--fps", 30, "--by", "angle", ok=False)
    assert res.exit_code == 1 and "--by angle" in res.stderr
    assert not (tmp_path / "x.bvh").exists()


# --- simplify -----------------------------------------------------------------------------------


def test_simplify_bvh_to_json_bound_measured_here(tmp_path):
    out = tmp_path / "s.json"
    res = run(
        "simplify",
        CMU,
        "-o",
        out,
        "--tolerance",
        "0.5deg",
        "--method",
        "squad",
        "--track",
        "Left*",
        "--json",
    )
    s = json.loads(res.output)
    a, b = sio.read(CMU), sio.read(out)
    assert {t.name for t in b.tracks} == {t.name for t in a.tracks if t.name.startswith("Left")}
    worst = 0.0
    for tb in b.tracks:
        ta = a.track(tb.name)
        assert tb.method == "squad"
        e = rot_angle(slerp.Track(tb.times, tb.rotations, "squad")(ta.times), ta.rotations)
        worst = max(worst, e.max())
    assert worst <= math.radians(0.5) * (1 + 1e-9)
    assert s["max_error_rad"] == pytest.approx(worst, rel=1e-6)
    assert s["keys_after"] < 0.5 * s["keys_before"] and s["keys_before"] == 2752 * len(b.tracks)


def test_simplify_glb_text_summary(tmp_path):
    out = tmp_path / "small.glb"
    res = run("simplify", FOX, "-o", out, "--tolerance", "0.1")
    assert "total: 2520 ->" in res.output and "largest error" in res.output
    b = sio.read(out)
    worst = max(
        rot_angle(
            slerp.Track(tb.times, tb.rotations, extrapolate="clamp")(ta.times), ta.rotations
        ).max()
        for ta, tb in zip(sio.read(FOX).tracks, b.tracks)
    )
    assert worst <= math.radians(0.1)
    assert out.stat().st_size < FOX.stat().st_size


@pytest.mark.parametrize(
    "args, words",
    [
        (["-o", "x.bvh", "--tolerance", "0.1deg"], ["BVH stores one frame"]),
        (["-o", "x.glb", "--tolerance", "0.1deg", "--method", "squad"], ["glTF has no squad"]),
        (["-o", "x.json", "--tolerance", "fast"], ["--tolerance", "not a number with a unit"]),
    ],
)
def test_simplify_bad_requests(tmp_path, args, words):
    args = [str(tmp_path / a) if a.startswith("x.") else a for a in args]
    res = run("simplify", BANK, *args, ok=False)
    assert res.exit_code == 1
    for w in words:
        assert w in res.stderr
    assert list(tmp_path.iterdir()) == []


# --- convert ------------------------------------------------------------------------------------


@pytest.mark.parametrize("src", [FOX, CMU, CUBE, DATA / "gltf/khronos/SimpleSkin.gltf"])
def test_convert_same_format_is_lossless(tmp_path, src):
    out = tmp_path / ("copy" + src.suffix)
    run("convert", src, "-o", out, "-q")
    assert out.read_bytes() == src.read_bytes() or src.suffix == ".gltf"
    if src.suffix == ".gltf":
        j0 = json.loads(src.read_text())
        j1 = json.loads(out.read_text())
        for b in j1.get("buffers", []):
            if not b.get("uri", "data:").startswith("data:"):
                b["uri"] = j0["buffers"][0]["uri"]
        assert j1 == j0


def test_convert_between_formats_and_euler_orders(tmp_path):
    run("convert", BANK, "-o", tmp_path / "b.csv", "--euler", "ZXY", "-q")
    rows = list(csv.reader(io.StringIO((tmp_path / "b.csv").read_text())))
    assert rows[0] == ["track", "time", "euler_ZXY_deg_1", "euler_ZXY_deg_2", "euler_ZXY_deg_3"]
    c = sio.read(tmp_path / "b.csv")
    a = sio.read(BANK)
    for ta, tc in zip(a.tracks, c.tracks):
        assert np.max(rot_angle(ta.rotations, tc.rotations)) < 1e-12
    run("convert", tmp_path / "b.csv", "-o", tmp_path / "b.glb", "-q")
    g = sio.read(tmp_path / "b.glb")
    assert [t.name for t in g.tracks] == [t.name for t in a.tracks]
    run("convert", tmp_path / "b.glb", "-o", tmp_path / "b.bvh", "--euler", "YXZ", "-q")
    v = sio.read(tmp_path / "b.bvh")
    assert {t.seq for t in v.tracks} == {"YXZ"}
    for ta, tv in zip(a.tracks, v.tracks):
        assert np.max(rot_angle(ta.rotations, tv.rotations)) < 1e-5
    run("convert", BANK, "-o", tmp_path / "x.bvh", "--euler", "XYZ", "-q")
    assert "Xrotation Yrotation Zrotation" in (tmp_path / "x.bvh").read_text()


def test_convert_gltf_animations_to_bvh_samples_a_clip_on_no_grid(tmp_path):
    res = run("convert", FOX, "-o", tmp_path / "f.bvh")
    # the whole document goes by clips (one BVH each); Run's keys are off the 1/24 s grid:
    # sampled at its own 24 fps, the change it made said (issue 25)
    assert res.exit_code == 0
    assert "'Run': its key times lie on no evenly spaced frame grid" in res.stderr
    assert "largest change of a joint's world position" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_Run.bvh", "f_Survey.bvh", "f_Walk.bvh"]
    run("convert", FOX, "-o", tmp_path / "f.bvh", "--track", "Survey/*", "-q")
    b = sio.read(tmp_path / "f.bvh")
    assert len(b.tracks) == 20 and len(b.tracks[0]) == 83
    assert b.frame_time == pytest.approx(1 / 24, rel=1e-6)


# --- interpolate --------------------------------------------------------------------------------


def test_interpolate_csv_and_json():
    res = run("interpolate", "--from", "0,0,0,1", "--to", "0,0,1,0", "--steps", 4)
    rows = list(csv.reader(io.StringIO(res.output)))
    assert rows[0] == ["time", "x", "y", "z", "w"] and len(rows) == 6
    got = np.array([[float(x) for x in r[1:]] for r in rows[1:]])
    want = slerp.slerp([0, 0, 0, 1.0], [0, 0, 1.0, 0], np.linspace(0, 1, 5))
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-16)
    res = run(
        "interpolate",
        "--from",
        "0 0 0",
        "--to",
        "90,0,0",
        "--euler",
        "ZYX",
        "--degrees",
        "--steps",
        3,
        "--json",
    )
    (tr,) = json.loads(res.output)["tracks"]
    assert tr["euler"]["seq"] == "ZYX" and tr["euler"]["unit"] == "deg"
    np.testing.assert_allclose(np.array(tr["euler"]["angles"])[:, 0], [0, 30, 60, 90], atol=1e-12)
    res = run(
        "interpolate",
        "--from",
        "0,0,0",
        "--to",
        "120,40,-30",
        "--euler",
        "ZYX",
        "--degrees",
        "--steps",
        2,
        "--method",
        "lin_euler",
    )
    mid = [float(x) for x in list(csv.reader(io.StringIO(res.output)))[2][1:]]
    np.testing.assert_allclose(mid, [60, 20, -15], atol=1e-12)


@pytest.mark.parametrize(
    "args, words",
    [
        (["--from", "0,0,0,2", "--to", "0,0,0,1", "--steps", "2"], ["not a unit quaternion"]),
        (["--from", "0,0,1", "--to", "0,0,0,1", "--steps", "2"], ["expected 4"]),
        (["--from", "0,0,0,1", "--to", "0,0,0,1", "--steps", "0"], ["steps"]),
        (["--from", "a", "--to", "0,0,0,1", "--steps", "2"], ["--from"]),
    ],
)
def test_interpolate_bad_input(args, words):
    res = run("interpolate", *args, ok=False)
    assert res.exit_code == 1
    for w in words:
        assert w in res.stderr


# --- bad files, exit codes, atomic writes -------------------------------------------------------


def bad_gltf(tmp: Path, kind: str) -> Path:
    j = json.loads(CUBE.read_text())
    binp = CUBE.parent / "03_animated_cube.bin"
    blob = binp.read_bytes()
    s = j["animations"][0]["samplers"][0]
    acc_in, acc_out = j["accessors"][s["input"]], j["accessors"][s["output"]]
    v_in, v_out = j["bufferViews"][acc_in["bufferView"]], j["bufferViews"][acc_out["bufferView"]]
    if kind == "truncated":
        blob = blob[: v_out["byteOffset"] + 10]
    elif kind == "counts":
        acc_out["count"] = 2
    elif kind == "range":
        acc_out["byteOffset"] = 40
    elif kind == "nan":
        b = bytearray(blob)
        b[v_out["byteOffset"] + 16 : v_out["byteOffset"] + 20] = np.float32(np.nan).tobytes()
        blob = bytes(b)
    elif kind == "times":
        b = bytearray(blob)
        b[v_in["byteOffset"] + 4 : v_in["byteOffset"] + 8] = np.float32(0).tobytes()
        blob = bytes(b)
    tmp.mkdir(parents=True, exist_ok=True)
    (tmp / "03_animated_cube.bin").write_bytes(blob)
    p = tmp / "bad.gltf"
    p.write_text(json.dumps(j))
    return p


@pytest.mark.parametrize(
    "kind, words",
    [
        ("truncated", ["buffers[0]", "truncated"]),
        ("counts", ["output accessor", "has 2 elements", "need 3"]),
        ("range", ["accessors[", "out of range"]),
        ("nan", ["key 1", "not finite"]),
        ("times", ["strictly increase", "time 1"]),
    ],
)
@pytest.mark.parametrize("cmd", ["inspect", "convert", "resample", "simplify"])
def test_bad_gltf_files_exit_1_touch_nothing(tmp_path, kind, words, cmd):
    src_dir = tmp_path / "in"
    p = bad_gltf(src_dir, kind)
    before = digest(src_dir)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    extra = {
        "inspect": [],
        "convert": ["-o", out_dir / "o.glb"],
        "resample": ["-o", out_dir / "o.gltf", "--fps", 30],
        "simplify": ["-o", out_dir / "o.glb", "--tolerance", "1deg"],
    }[cmd]
    res = run(cmd, p, *extra, ok=False)
    assert res.exit_code == 1
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith("slerp: error: ") and "bad.gltf" in line
    for w in words:
        assert w in line, line
    assert digest(src_dir) == before
    assert list(out_dir.iterdir()) == []


@pytest.mark.parametrize(
    "name, text, words",
    [
        ("t.bvh", BANK.read_bytes()[:-30], ["t.bvh:", "values", "truncated"]),
        ("n.csv", b"time,x,y,z,w\n0,0,0,0,1\n1,0,0,nan,1\n", ["n.csv:3:", "not finite"]),
        ("d.csv", b"time,x,y,z,w\n1,0,0,0,1\n0.5,0,0,0,1\n", ["d.csv:3:", "strictly increase"]),
        ("u.fbx", b"whatever", ["u.fbx", "extension '.fbx'"]),
        ("e.json", b'{"tracks": [}', ["e.json:1:", "invalid JSON"]),
    ],
)
def test_other_bad_files(tmp_path, name, text, words):
    p = tmp_path / name
    p.write_bytes(text)
    res = run("convert", p, "-o", tmp_path / "out.json", ok=False)
    assert res.exit_code == 1
    (line,) = res.stderr.strip().splitlines()
    for w in words:
        assert w in line, line
    assert not (tmp_path / "out.json").exists()
    assert p.read_bytes() == text


def test_missing_input_and_unwritable_output(tmp_path):
    res = run("inspect", tmp_path / "missing.glb", ok=False)
    assert res.exit_code == 1 and "missing.glb" in res.stderr and "No such file" in res.stderr
    res = run("convert", BANK, "-o", tmp_path / "no/such/dir/o.bvh", ok=False)
    assert res.exit_code == 1 and "slerp: error:" in res.stderr
    assert "no/such/dir/o.bvh: No such file" in res.stderr and ".tmp" not in res.stderr


def test_never_overwrites_the_input_without_in_place(tmp_path):
    p = copy(CUBE, tmp_path)
    before = digest(tmp_path)
    res = run("resample", p, "-o", p, "--fps", 10, ok=False)
    assert res.exit_code == 1 and "--in-place" in res.stderr
    res = run("resample", p, "-o", tmp_path / "03_animated_cube.bin", "--fps", 10, ok=False)
    assert res.exit_code == 1  # nor its buffer
    res = run("resample", p, "--fps", 10, ok=False)
    assert res.exit_code == 1 and "-o OUT" in res.stderr
    assert digest(tmp_path) == before
    run("resample", p, "--fps", 10, "--in-place", "-q")
    assert digest(tmp_path) != before
    assert len(sio.read(p).tracks[0]) == 21
    assert sorted(x.name for x in tmp_path.iterdir()) == [
        "03_animated_cube.bin",
        "03_animated_cube.gltf",
    ]


def test_a_failing_write_leaves_nothing(tmp_path, monkeypatch):
    import slerp.io._atomic as atomic

    calls = {"n": 0}
    real = atomic._write_file

    def flaky(path, data, mode):
        if str(path).endswith(".tmp"):  # a file of the write, not the journal
            calls["n"] += 1
            if calls["n"] == 2:  # the second file of the write (.bin, then .gltf)
                raise OSError(28, "No space left on device")
        real(path, data, mode)

    monkeypatch.setattr(atomic, "_write_file", flaky)
    res = run("convert", FOX, "-o", tmp_path / "fox.gltf", ok=False)
    assert res.exit_code == 1 and "No space left" in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_internal_errors_exit_2(monkeypatch):
    from slerp import keyframes

    def boom(*a, **k):
        raise RuntimeError("a bug")

    monkeypatch.setattr(keyframes, "summarize_document", boom)
    res = run("inspect", BANK, ok=False)
    assert res.exit_code == 2 and "slerp: error: internal error: RuntimeError: a bug" in res.stderr


def test_usage_errors_exit_1():
    res = run("resample", BANK, "-o", "x.bvh", ok=False)  # no --fps
    assert res.exit_code == 1 and "--fps" in res.stderr
    res = run("frobnicate", ok=False)
    assert res.exit_code == 1


def test_warnings_go_to_stderr(tmp_path):
    p = tmp_path / "w.bvh"
    p.write_bytes(BANK.read_bytes().replace(b"Frames:\t455", b"Frames:\t456"))
    res = run("inspect", p)
    assert "slerp: warning:" in res.stderr and "'Frames: 456' but 455" in res.stderr


def test_real_process_exit_codes(tmp_path):
    def code(*args):
        return subprocess.run(
            [sys.executable, "-m", "slerp.cli", *map(str, args)], capture_output=True, text=True
        )

    r = code("inspect", BANK)
    assert r.returncode == 0 and "Hips" in r.stdout
    r = code("inspect", DATA / "gltf/validator_negative/quaternion_non_unit_values.gltf")
    assert r.returncode == 1 and r.stderr.count("\n") == 1
    r = code("resample", BANK)
    assert r.returncode == 1


def test_progress_bar_only_on_a_terminal(monkeypatch):
    from slerp.cli.common import Activity

    assert not Activity("x", quiet=False).enabled  # pytest's stdout is not a tty
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert Activity("x", quiet=False).enabled
    assert not Activity("x", quiet=True).enabled
    with Activity("x", quiet=False) as a:
        a(3, 10)
        assert a.bar is None  # not before about a second
        a.start()  # as the timer does
        assert a.bar is not None and a.bar.tasks[0].completed == 3
        a(4, 10)
        assert a.bar.tasks[0].completed == 4 and a.bar.tasks[0].total == 10
    assert not a.enabled


# --- issue 10: simplify a curve, limits, no command, odd names, clear messages ------------------


def test_simplify_a_cubic_spline_measures_between_its_keys(tmp_path):
    from test_keyframes import CS, hermite

    out = tmp_path / "cs.gltf"
    s = json.loads(run("simplify", CS, "-o", out, "--tolerance", "0.5deg", "--json").output)
    (a,), (b,) = sio.read(CS).tracks, sio.read(out).tracks
    assert b.method == "slerp" and s["keys_after"] > s["keys_before"] == 3
    t = np.linspace(0, 2, 20001)
    e = rot_angle(slerp.Track(b.times, b.rotations, extrapolate="clamp")(t), hermite(a, t))
    # within the tolerance on the curve itself, not only at its three keys (float32 file)
    assert np.degrees(e.max()) <= 0.5 * (1 + 1e-3) and s["max_error_deg"] <= 0.5
    assert s["max_error_deg"] >= 0.97 * np.degrees(e.max())


@pytest.mark.parametrize(
    "args, words",
    [
        (["resample", CMU, "--fps", "1e9"], ["fps 1e+09", "7.11e+11 samples", "is 10,000,000"]),
        (["resample", CMU, "--fps", "1e300"], ["limit is 10,000,000"]),
        (["resample", FOX, "--fps", "1e9"], ["limit is 10,000,000"]),
        (["resample", FOX, "--fps", "1e300", "--track", "Walk/*"], ["limit is 10,000,000"]),
        (["resample", FOX, "--fps", "inf"], ["fps must be a positive number"]),
        (["resample", FOX, "--fps", "0"], ["fps must be a positive number"]),
        (
            ["interpolate", "--from", "0,0,0,1", "--to", "0,0,1,0", "--steps", "1e12"],
            ["--steps", "above the limit of 10,000,000 steps"],
        ),
        (
            ["interpolate", "--from", "0,0,0,1", "--to", "0,0,1,0", "--steps", "1000000000000"],
            ["--steps", "above the limit of 10,000,000 steps"],
        ),
        (
            ["interpolate", "--from", "0,0,0,1", "--to", "0,0,1,0", "--steps", "2.5"],
            ["--steps", "not a whole number"],
        ),
    ],
)
def test_limits_are_bad_input_naming_the_limit(tmp_path, args, words):
    if args[0] == "resample":
        args = [*args, "-o", tmp_path / ("o" + Path(args[1]).suffix)]
    res = run(*args, ok=False)
    assert res.exit_code == 1, res.output
    # a library refusal is one line; an option click refuses comes with the usage
    line = res.stderr.strip().splitlines()[-1]
    for w in words:
        assert w in line, line
    assert "MemoryError" not in res.stderr and "internal" not in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_interpolate_steps_at_the_limit_notation():
    res = run("interpolate", "--from", "0,0,0,1", "--to", "0,0,1,0", "--steps", "1e1")
    assert len(res.output.splitlines()) == 12  # a header and 11 frames


def test_plain_slerp_prints_the_help_and_exits_0():
    res = run()
    assert res.exit_code == 0 and "Usage:" in res.output and "simplify" in res.output
    r = subprocess.run([sys.executable, "-m", "slerp.cli"], capture_output=True, text=True)
    assert r.returncode == 0 and "Commands:" in r.stdout and r.stderr == ""


def test_a_name_with_a_newline_does_not_break_the_inspect_table(tmp_path):
    j = json.loads(CUBE.read_text())
    node = j["animations"][0]["channels"][0]["target"]["node"]
    j["nodes"][node]["name"] = "Cu\nbe\x1b[31m"
    (tmp_path / "03_animated_cube.bin").write_bytes(
        (CUBE.parent / "03_animated_cube.bin").read_bytes()
    )
    p = tmp_path / "odd.gltf"
    p.write_text(json.dumps(j))
    lines = run("inspect", p).output.splitlines()
    # the file line, the header, one row: the name escaped, on the row's own line; then the
    # skeleton tree (a header, the clip, one joint), the name escaped there too
    assert len(lines) == 6 and lines[1].split()[0] == "track"
    assert lines[2].split()[0] == "Cu\\nbe\\x1b[31m" and "\x1b" not in "".join(lines)
    assert lines[5].split()[0] == "Cu\\nbe\\x1b[31m"
    assert json.loads(run("inspect", p, "--json").output)["tracks"][0]["name"] == "Cu\nbe\x1b[31m"


@pytest.mark.parametrize(
    "value, words",
    [
        ("0,0,nan,1", ["--from '0,0,nan,1'", "value 3 (nan) is not finite"]),
        ("0,0,inf,1", ["value 3 (inf) is not finite"]),
        ("0,0,0", ["expected 4 numbers, got 3"]),
        ("0,0,0,1,0", ["expected 4 numbers, got 5"]),
        ("0,0,x,1", ["value 3 ('x') is not a number"]),
        ("0,0,1_0,1", ["value 3 ('1_0') is not a number"]),
        ("0,0,\u0661,1", ["is not a number"]),
    ],
)
def test_interpolate_says_what_is_wrong_with_a_quaternion(value, words):
    res = run("interpolate", "--from", value, "--to", "0,0,0,1", "--steps", "2", ok=False)
    assert res.exit_code == 1
    (line,) = res.stderr.strip().splitlines()
    for w in words:
        assert w in line, line
    assert "expected 4 finite numbers, got 4" not in line
