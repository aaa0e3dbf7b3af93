"""No internal error on plain inputs (issue 23): deep node chains, names that are not valid
UTF-8 (a lone surrogate in a glTF name, a file name of other bytes), joint names a BVH line
cannot hold, a clip without channels written to BVH. Each is a correct result or one clear
line with exit 1 — never exit 2 — and no writer produces a file its reader refuses."""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import slerp
import slerp.io as sio
from slerp.io import _bvh

DATA = Path(__file__).resolve().parent / "data"
FREE = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"


def chain_gltf(n: int, names: Any = lambda k: f"n{k}", anim: str = "a") -> str:
    """A glTF whose nodes are one chain ``n`` deep, the last one animated."""
    t = np.array([0, 1], np.float32)
    q = np.array([[0, 0, 0, 1], [0, 0, 0.7071068, 0.7071068]], np.float32)
    raw = t.tobytes() + q.tobytes()
    nodes = [
        {"name": names(k), "translation": [0, 1, 0], **({"children": [k + 1]} if k + 1 < n else {})}
        for k in range(n)
    ]
    j = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "buffers": [
            {
                "byteLength": len(raw),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(raw).decode(),
            }
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 8},
            {"buffer": 0, "byteOffset": 8, "byteLength": 32},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 2,
                "type": "SCALAR",
                "min": [0],
                "max": [1],
            },
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC4"},
        ],  # fmt: skip
        "animations": [
            {
                "name": anim,
                "samplers": [{"input": 0, "output": 1}],
                "channels": [{"sampler": 0, "target": {"node": n - 1, "path": "rotation"}}],
            }
        ],
    }
    return json.dumps(j)


def slerp_cli(*args: Any, cwd: Path | None = None) -> subprocess.CompletedProcess[bytes]:
    """The ``slerp`` command in a subprocess (arguments as bytes: any file name)."""
    argv = [os.fsencode(sys.executable), b"-m", b"slerp", *(os.fsencode(a) for a in args)]
    return subprocess.run(argv, capture_output=True, cwd=cwd, timeout=300)


def one_error_line(r: subprocess.CompletedProcess[bytes]) -> str:
    assert r.returncode == 1, (r.returncode, r.stderr)
    lines = r.stderr.decode("utf-8", "replace").strip().splitlines()
    errors = [ln for ln in lines if ln.startswith("slerp: error: ")]
    assert len(errors) == 1 and "internal error" not in errors[0], lines
    return errors[0]


# --- deep chains ------------------------------------------------------------------------------


def test_a_chain_as_deep_as_bvh_holds_writes_and_reads(tmp_path):
    src = tmp_path / "c.gltf"
    src.write_text(chain_gltf(256))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        sio.write(tmp_path / "c.bvh", sio.read(src))
    doc = sio.read(tmp_path / "c.bvh")
    assert doc.skeleton is not None and len(doc.skeleton) >= 256


@pytest.mark.parametrize("depth", [257, 1200])
def test_a_deeper_chain_is_refused_for_bvh_before_writing(tmp_path, depth):
    src = tmp_path / "c.gltf"
    src.write_text(chain_gltf(depth))
    line = one_error_line(slerp_cli("convert", src, "-o", tmp_path / "c.bvh"))
    assert "BVH holds joints nested at most 256 levels deep" in line and "'n256'" in line
    assert "c.bvh" in line
    assert not (tmp_path / "c.bvh").exists() and sorted(os.listdir(tmp_path)) == ["c.gltf"]


@pytest.mark.parametrize("fmt", ["glb", "json-clip", "csv-wide", "npz"])
def test_a_deep_chain_round_trips_in_every_other_format(tmp_path, fmt):
    src = tmp_path / "c.gltf"
    src.write_text(chain_gltf(1200))
    doc = sio.read(src)
    out = tmp_path / f"c.{ {'json-clip': 'json', 'csv-wide': 'csv'}.get(fmt, fmt) }"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        sio.write(out, doc, format=fmt)
    back = sio.read(out, format=fmt)
    assert back.skeleton is not None and doc.skeleton is not None
    if fmt == "csv-wide":  # values by joint, no hierarchy (the layout's design)
        assert len(back.skeleton) == len(doc.skeleton)
    else:
        assert list(back.skeleton.parents) == list(doc.skeleton.parents)


# --- names that are not valid UTF-8 ----------------------------------------------------------

SURROGATE = "\ud800"


def surrogate_gltf(tmp_path: Path) -> Path:
    p = tmp_path / "s.gltf"
    names = {0: "root", 1: "arm " + SURROGATE, 2: SURROGATE}
    p.write_text(chain_gltf(3, names=lambda k: names[k], anim="take " + SURROGATE))
    return p


def test_a_lone_surrogate_in_a_gltf_name_is_read_and_kept(tmp_path):
    doc = sio.read(surrogate_gltf(tmp_path))
    assert doc.skeleton is not None and doc.skeleton.names == ("root", "arm \ud800", "\ud800")
    assert doc.clips[0].name == "take \ud800"
    r = slerp_cli("inspect", surrogate_gltf(tmp_path))
    assert r.returncode == 0, r.stderr
    assert b"\\ud800" in r.stdout  # shown escaped


@pytest.mark.parametrize(
    ("ext", "fmt", "kept"),
    [
        ("glb", "glb", True),
        ("gltf", "gltf", True),
        ("json", "json-clip", True),
        ("npz", "npz", True),
        ("bvh", "bvh", False),  # BVH text: escaped as \ud800
        ("json", "json", True),
        ("csv", "csv", False),
    ],
)
def test_a_lone_surrogate_survives_every_writer(tmp_path, ext, fmt, kept):
    doc = sio.read(surrogate_gltf(tmp_path))
    doc.replace(
        doc.tracks[0],
        doc.tracks[0].with_keys(doc.tracks[0].times, doc.tracks[0].rotations[::-1].copy()),
    )
    out = tmp_path / f"o.{ext}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        written = sio.write(out, doc, format=fmt)
    for p in written:
        if p.suffix in (".gltf", ".json", ".bvh", ".csv"):
            p.read_bytes().decode("utf-8")  # valid UTF-8 (a JSON escape or an escaped text)
    back = sio.read(out, format=fmt)
    names = list(back.skeleton.names) if back.skeleton is not None else []
    names += [t.name for t in back.tracks] + [t.target or "" for t in back.tracks]
    if kept:
        assert any(SURROGATE in n for n in names), names
    else:
        assert not any(SURROGATE in n for n in names)


def test_a_file_name_of_other_bytes_is_read_converted_and_shown_escaped(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    name = os.fsdecode(b"t\xff.csv")
    (d / name).write_text("time,x,y,z,w\n0,0,0,0,1\n1,0,0,1,0\n")
    shutil.copy(FREE, d / os.fsdecode(b"b\xfe.bvh"))
    r = slerp_cli("inspect", d / name)
    assert r.returncode == 0, r.stderr
    assert b"t\\udcff" in r.stdout or b"t\\xff" in r.stdout
    for out in ("o.json", "o.csv", "o.glb", "o.bvh", os.fsdecode(b"o\xfd.json")):
        r = slerp_cli("convert", d / name, "-o", d / out)
        assert r.returncode == 0, (out, r.stderr)
        assert b"internal error" not in r.stderr
        assert (d / out).exists()
    r = slerp_cli("convert", d / os.fsdecode(b"b\xfe.bvh"), "-o", d / "b.glb")
    assert r.returncode == 0, r.stderr
    r = slerp_cli("inspect", d)
    assert r.returncode == 0, r.stderr
    assert b"internal error" not in r.stderr


# --- joint names a BVH line cannot hold ------------------------------------------------------


def test_an_empty_bvh_name_is_a_placeholder():
    assert _bvh.bvh_name("") == "joint" and _bvh.bvh_name(" \n ", "_") == "joint"


@pytest.mark.parametrize(
    ("name", "written"),
    [
        ("a\nJOINT x", "a JOINT x"),
        ("two  spaces", "two spaces"),
        (" edge ", "edge"),
        ("{", "_"),
        ("a { b", "a _ b"),
        ("Hüfte", "Hüfte"),
        ("x\u2028y", "x y"),
        (SURROGATE, "\\ud800"),
    ],
)
def test_bvh_names_are_written_so_that_they_read_back(tmp_path, name, written):
    assert _bvh.bvh_name(name) == written
    src = tmp_path / "n.gltf"
    names = {0: "root", 1: name, 2: "leaf"}
    src.write_text(chain_gltf(3, names=lambda k: names[k]))
    doc = sio.read(src)
    out = tmp_path / "n.bvh"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sio.write(out, doc)
    back = sio.read(out)
    assert back.skeleton is not None and back.skeleton.names[1] == written
    renamed = [str(w.message) for w in caught if "joint name is one line" in str(w.message)]
    assert bool(renamed) == (name != written), renamed


# --- a clip without channels ------------------------------------------------------------------


def test_a_clip_without_channels_is_written_to_bvh_as_its_rest_pose(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        sio.write(tmp_path / "e.json", sio.read(FOX), format="json-clip")
    j = json.loads((tmp_path / "e.json").read_text())
    for c in j["clips"]:
        c["channels"] = []
    (tmp_path / "e.json").write_text(json.dumps(j))
    doc = sio.read(tmp_path / "e.json")
    with pytest.warns(sio.FormatWarning, match="'Survey' has no channels: written as one frame"):
        sio.write(tmp_path / "e.bvh", doc, clip="Survey")
    back = sio.read(tmp_path / "e.bvh")
    assert all(len(t) == 1 for t in back.tracks)
    rest = doc.skeleton
    assert rest is not None and back.skeleton is not None
    assert len(back.skeleton) >= len(rest)
    r = slerp_cli("convert", tmp_path / "e.json", "-o", tmp_path / "e2.bvh")
    assert r.returncode == 0, r.stderr


def test_a_json_clip_integer_beyond_float64_is_a_format_error(tmp_path):
    """Found by the fuzzer (json-clip, seed 11, case 14573): an OverflowError escaped."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        sio.write(tmp_path / "c.json", sio.read(FREE), format="json-clip")
    j = json.loads((tmp_path / "c.json").read_text())
    j["skeleton"]["translations"][0][0] = 10**400
    (tmp_path / "c.json").write_text(json.dumps(j))
    with pytest.raises(
        sio.FormatError, match=r"skeleton.translations holds an integer beyond float64"
    ):
        sio.read(tmp_path / "c.json")


def test_a_joint_scaled_to_zero_writes_as_a_wide_csv(tmp_path):
    """Found by the fuzzer: the wide CSV computed world transforms it does not write (forward
    kinematics refuses a joint scaled to 0, which glTF allows: a hidden bone)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        sio.write(tmp_path / "c.json", sio.read(FREE), format="json-clip")
    j = json.loads((tmp_path / "c.json").read_text())
    j["skeleton"]["scales"] = [[1.0, 1.0, 1.0]] * len(j["skeleton"]["names"])
    j["skeleton"]["scales"][3] = [0.0, 0.0, 0.0]
    (tmp_path / "c.json").write_text(json.dumps(j))
    doc = sio.read(tmp_path / "c.json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        sio.write(tmp_path / "w.csv", doc, format="csv-wide")
    back = sio.read(tmp_path / "w.csv")
    assert back.skeleton is not None and back.skeleton.names == doc.skeleton.names  # type: ignore[union-attr]
    # an .npz holds world transforms too: refused in one clear line, nothing written
    with pytest.raises(slerp.DegenerateError, match="singular"):
        sio.write(tmp_path / "w.npz", doc)
    assert not (tmp_path / "w.npz").exists()


@pytest.mark.parametrize(("dtype", "bits"), [("<f4", 0x7F800001), ("<f8", 0x7FF0000000000001)])
def test_signalling_nans_from_a_file_are_quiet(dtype, bits):
    from slerp.io._files import quiet_nans

    raw = np.array([bits, 0], dtype="<u4" if dtype == "<f4" else "<u8").view(dtype)
    a = quiet_nans(raw.copy())
    with np.errstate(invalid="raise"):
        b = a.astype(np.float64 if dtype == "<f4" else np.float32)
    assert np.isnan(a[0]) and np.isnan(b[0]) and a[1] == 0
    with np.errstate(invalid="raise"), pytest.raises(FloatingPointError):
        raw.astype(np.float64 if dtype == "<f4" else np.float32)  # what it was
