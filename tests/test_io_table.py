"""CSV and JSON: the documented layouts, lossless round trips, Euler columns, and errors that
name the line (CSV) or the JSON path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io as sio

DATA = Path(__file__).resolve().parent / "data"


def write(p: Path, text: str) -> Path:
    p.write_text(text)
    return p


def test_csv_quaternion_layout(tmp_path):
    p = write(
        tmp_path / "walk.csv",
        "time,x,y,z,w\n0,0,0,0,1\n0.5,0,0,0.7071067811865476,0.7071067811865476\n",
    )
    (tr,) = sio.read(p).tracks
    assert tr.name == "walk" and tr.method == "slerp" and tr.seq is None
    np.testing.assert_array_equal(tr.times, [0, 0.5])
    np.testing.assert_allclose(tr.rotations[1], [0, 0, 2**-0.5, 2**-0.5], atol=1e-16)


def test_csv_columns_by_name_and_several_tracks(tmp_path):
    p = write(
        tmp_path / "m.csv",
        "w,track,x,time,y,z\n1,hip,0,0,0,0\n1,knee,0,0,0,0\n0,hip,1,1,0,0\n0,knee,0,2,1,0\n",
    )
    doc = sio.read(p)
    assert [t.name for t in doc.tracks] == ["hip", "knee"]
    np.testing.assert_array_equal(doc.track("knee").times, [0, 2])
    np.testing.assert_array_equal(doc.track("knee").rotations[1], [0, 1, 0, 0])
    assert doc.track("hip").target == "hip"


def test_csv_euler_layout(tmp_path):
    p = write(
        tmp_path / "e.csv",
        "time,euler_ZYX_deg_1,euler_ZYX_deg_2,euler_ZYX_deg_3\n0,0,0,0\n1,90,0,0\n2,90,45,10\n",
    )
    (tr,) = sio.read(p).tracks
    assert tr.seq == "ZYX"
    want = slerp.from_euler("ZYX", [[0, 0, 0], [90, 0, 0], [90, 45, 10]], degrees=True)
    np.testing.assert_allclose(tr.rotations, want, atol=1e-15)
    p = write(
        tmp_path / "r.csv", "time,euler_xyz_rad_1,euler_xyz_rad_2,euler_xyz_rad_3\n0,0.1,0.2,0.3\n"
    )
    (tr,) = sio.read(p).tracks
    np.testing.assert_allclose(tr.rotations[0], slerp.from_euler("xyz", [0.1, 0.2, 0.3]))


@pytest.mark.parametrize(
    "text",
    [
        "time,x,y,z,w\n0,0,0,0,1\n0.25,0.1,0.2,0.3,0.927361849549570\n",
        "track,time,x,y,z,w\r\na,0,0,0,0,1.0\r\nb,0,1,0,0,0\r\na,1,0,0,1,0\r\n",
        "time,euler_ZXY_deg_1,euler_ZXY_deg_2,euler_ZXY_deg_3\n0,190,95,-200\n1,10.5,0,0\n",
    ],
)
def test_csv_round_trip_is_byte_identical(tmp_path, text):
    p = write(tmp_path / "a.csv", text)
    sio.write(tmp_path / "b.csv", sio.read(p))
    assert (tmp_path / "b.csv").read_bytes() == p.read_bytes()


def test_csv_changed_track_keeps_the_others_lines_and_values_exactly(tmp_path):
    rng = np.random.default_rng(1)
    q = slerp.normalize(rng.normal(size=(6, 4)))
    t = np.cumsum(rng.uniform(0.01, 1, 6))
    lines = ["track,time,x,y,z,w"]
    lines += [f"a,{float(t[i])!r}," + ",".join(repr(float(v)) for v in q[i]) for i in range(6)]
    lines += ["b,0,0,0,0,1", "b,1,0.6,0,0,0.8"]
    p = write(tmp_path / "in.csv", "\n".join(lines) + "\n")
    doc = sio.read(p)
    b = doc.track("b")
    doc.replace(b, b.with_keys([0, 0.5, 1], [[0, 0, 0, 1.0], [0.6, 0, 0, 0.8], [1, 0, 0, 0]]))
    sio.write(tmp_path / "out.csv", doc)
    out = (tmp_path / "out.csv").read_text().splitlines()
    assert out[:7] == lines[:7]  # header and track a, as they were
    back = sio.read(tmp_path / "out.csv")
    np.testing.assert_array_equal(back.track("a").rotations, doc.track("a").rotations)
    np.testing.assert_array_equal(back.track("a").times, t)
    np.testing.assert_array_equal(back.track("b").times, [0, 0.5, 1])


def test_csv_from_other_formats_is_exact_in_float64(tmp_path):
    doc = sio.read(DATA / "gltf/khronos/Fox.glb")
    with pytest.warns(
        sio.FormatWarning, match=r"dropped the translation channels of 1 joint\(s\) \('b_Hip_01'\)"
    ):
        sio.write(tmp_path / "fox.csv", doc)
    back = sio.read(tmp_path / "fox.csv")
    assert [t.name for t in back.tracks] == [t.name for t in doc.tracks]
    for a, b in zip(doc.tracks, back.tracks):
        np.testing.assert_array_equal(a.times, b.times)
        np.testing.assert_allclose(a.rotations, b.rotations, rtol=0, atol=2e-16)


def test_csv_euler_output_is_continuous_and_exact(tmp_path):
    doc = sio.read(DATA / "bvh/bvh_python_tests/test_mocapbank.bvh")
    with pytest.warns(sio.FormatWarning, match="dropped the BVH position channels"):
        sio.write(tmp_path / "e.csv", doc, euler="ZXY")
    back = sio.read(tmp_path / "e.csv")
    for a, b in zip(doc.tracks, back.tracks):
        assert b.seq == "ZXY"
        assert np.max(slerp.angle_between(a.rotations, b.rotations)) < 1e-12
    # the angles written are the BVH file's own (same sequence, same branch)
    import csv

    rows = list(csv.reader((tmp_path / "e.csv").read_text().splitlines()))
    hip = np.array([[float(x) for x in r[2:]] for r in rows[1:] if r[0] == "Hips"])
    bvh = sio.read(DATA / "bvh/bvh_python_tests/test_mocapbank.bvh").source.values[:, 3:6]
    np.testing.assert_allclose(hip, bvh, atol=1e-9)


@pytest.mark.parametrize(
    "text, words",
    [
        ("time,x,y,z,w\n0,0,0,0,1\n1,0,0,1\n", ["bad.csv:3:", "4 fields, the header has 5"]),
        ("time,x,y,z,w\n0,0,0,0,1\n1,0,0,a,0\n", ["bad.csv:3:", "z is 'a', not a number"]),
        ("time,x,y,z,w\n0,0,0,0,1\n1,0,0,nan,0\n", ["bad.csv:3:", "not finite"]),
        ("time,x,y,z,w\n0,0,0,0,1\n\n0,0,0,1,0\n", ["bad.csv:4:", "not after", "(line 2)"]),
        ("time,x,y,z,w\n0,0,0,0,1\n1,0,0,0,2\n", ["bad.csv:3:", "not a unit quaternion", "norm 2"]),
        ("time,x,y,z\n0,0,0,0\n", ["bad.csv:1:", "x, y, z, w are all needed"]),
        ("time,x,y,z,w,speed\n", ["bad.csv:1:", "'speed' is not part of the layout"]),
        ("x,y,z,w\n0,0,0,1\n", ["bad.csv:1:", "'time' column"]),
        ("time,euler_ZYX_deg_1,euler_ZYX_deg_2\n", ["bad.csv:1:", "_1, _2 and _3"]),
        ("time,euler_ZZZ_deg_1,euler_ZZZ_deg_2,euler_ZZZ_deg_3\n0,1,2,3\n", ["not an Euler"]),
        ("time,x,y,z,w\n", ["no data rows"]),
        ("", ["empty"]),
    ],
)
def test_csv_errors_name_the_line(tmp_path, text, words):
    p = write(tmp_path / "bad.csv", text)
    with pytest.raises(sio.FormatError) as ei:
        sio.read(p)
    msg = str(ei.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_json_layout_and_round_trip(tmp_path):
    d = {
        "generator": "a robot",
        "tracks": [
            {
                "name": "hip",
                "target": "pelvis",
                "method": "squad",
                "times": [0, 0.5, 1.5],
                "rotations": [[0, 0, 0, 1], [0, 0, 0.6, 0.8], [0, 0, 1, 0]],
                "extras": {"sensor": 7},
            },
            {
                "name": "knee",
                "times": [0, 1],
                "euler": {"seq": "zyx", "unit": "rad", "angles": [[0, 0, 0], [0.5, 0.25, 0.125]]},
            },
        ],
    }
    p = write(tmp_path / "a.json", json.dumps(d, indent=2))
    doc = sio.read(p)
    hip, knee = doc.tracks
    assert (hip.name, hip.target, hip.method) == ("hip", "pelvis", "squad")
    assert knee.seq == "zyx" and knee.method == "slerp"
    np.testing.assert_allclose(knee.rotations[1], slerp.from_euler("zyx", [0.5, 0.25, 0.125]))
    sio.write(tmp_path / "b.json", doc)
    assert (tmp_path / "b.json").read_bytes() == p.read_bytes()
    # change one: the other object and the unknown keys stay
    doc.replace(hip, hip.with_keys([0, 2], [[0, 0, 0, 1.0], [1, 0, 0, 0]]))
    sio.write(tmp_path / "c.json", doc)
    c = json.loads((tmp_path / "c.json").read_text())
    assert c["generator"] == "a robot" and c["tracks"][1] == d["tracks"][1]
    assert c["tracks"][0]["extras"] == {"sensor": 7} and c["tracks"][0]["times"] == [0.0, 2.0]
    assert c["tracks"][0]["method"] == "squad"


def test_json_keeps_cubic_splines(tmp_path):
    doc = sio.read(DATA / "gltf/blender_io_roundtrip/01_cs_rotate.gltf")
    sio.write(tmp_path / "cs.json", doc)
    (tr,) = sio.read(tmp_path / "cs.json").tracks
    src = doc.tracks[0]
    assert tr.method == "cubicspline"
    np.testing.assert_array_equal(tr.in_tangents, src.in_tangents)
    np.testing.assert_array_equal(tr.out_tangents, src.out_tangents)
    np.testing.assert_array_equal(tr.rotations, src.rotations)


def test_csv_warns_that_it_cannot_hold_a_cubic_spline(tmp_path):
    doc = sio.read(DATA / "gltf/blender_io_roundtrip/01_cs_rotate.gltf")
    with pytest.warns(sio.FormatWarning, match="does not record the method"):
        sio.write(tmp_path / "cs.csv", doc)


@pytest.mark.parametrize(
    "obj, words",
    [
        ([], ['"tracks" list']),
        (
            {"tracks": [{"times": [0, 1], "rotations": [[0, 0, 0, 1], [0, 0, 1]]}]},
            ["tracks[0].rotations[1]", "4 numbers"],
        ),
        (
            {"tracks": [{"times": [0, 0], "rotations": [[0, 0, 0, 1]] * 2}]},
            ["tracks[0].times[1]", "strictly increase"],
        ),
        (
            {"tracks": [{"times": [0, 1], "rotations": [[0, 0, 0, 1], [0, 0, 0, 3]]}]},
            ["tracks[0].rotations[1]", "not a unit"],
        ),
        (
            {"tracks": [{"times": [0, "a"], "rotations": [[0, 0, 0, 1]] * 2}]},
            ["tracks[0].times[1]", "not a number"],
        ),
        (
            {"tracks": [{"times": [0], "rotations": [[0, 0, 0, 1]], "method": "magic"}]},
            ["tracks[0].method"],
        ),
        ({"tracks": [{"times": [0]}]}, ['exactly one of "rotations" and "euler"']),
        ({"tracks": [{"times": [0, 1], "rotations": [[0, 0, 0, 1]]}]}, ["has 1 keys, times has 2"]),
    ],
)
def test_json_errors_name_the_path(tmp_path, obj, words):
    p = write(tmp_path / "bad.json", json.dumps(obj))
    with pytest.raises(sio.FormatError) as ei:
        sio.read(p)
    for w in words:
        assert w in str(ei.value), str(ei.value)


def test_json_syntax_error_names_the_line(tmp_path):
    p = write(tmp_path / "bad.json", '{"tracks": [\n  {"times": [0, 1],\n  }\n]}')
    with pytest.raises(sio.FormatError, match=r"bad.json:3: invalid JSON"):
        sio.read(p)


def test_csv_one_track_named_otherwise_than_its_file_keeps_its_name(tmp_path):
    """Without a ``track`` column a CSV's one track is named after the file: a track called
    otherwise gets the column, so that the name survives (a simplify of ``--track Hips`` to
    ``y.csv`` once failed its own read-back with an internal error)."""
    bvh = DATA / "bvh" / "bvh_python_tests" / "test_mocapbank.bvh"
    doc = sio.read(bvh)
    (hips,) = [t for t in doc.tracks if t.name == "Hips"]
    sio.write(tmp_path / "y.csv", doc, tracks=[hips])
    assert (tmp_path / "y.csv").read_text().startswith("track,time,")
    (back,) = sio.read(tmp_path / "y.csv").tracks
    assert back.name == "Hips"
    np.testing.assert_array_equal(back.times, hips.times)
    # a track already named after its file is written without the column
    sio.write(tmp_path / "Hips.csv", doc, tracks=[hips])
    assert (tmp_path / "Hips.csv").read_text().startswith("time,")
    assert [t.name for t in sio.read(tmp_path / "Hips.csv").tracks] == ["Hips"]


def test_simplify_of_one_track_to_csv_reads_back(tmp_path):
    from click.testing import CliRunner

    from slerp.cli import main

    bvh = DATA / "bvh" / "bvh_python_tests" / "test_mocapbank.bvh"
    out = tmp_path / "y.csv"
    r = CliRunner().invoke(
        main, ["simplify", str(bvh), "-o", str(out), "--tolerance", "1deg", "--track", "Hips"]
    )
    assert r.exit_code == 0, r.output
    (t,) = sio.read(out).tracks
    assert t.name == "Hips" and len(t) < 455
