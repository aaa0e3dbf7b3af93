"""Hostile files (issue 10, items 2, 3, 5 and 12): nothing read outside the input's folder,
memory bounded by the file, every reader error a FormatError with a location, ASCII numbers
only. Each test here failed before the fix it names."""

from __future__ import annotations

import json
import os
import struct
import threading
from pathlib import Path

import numpy as np
import pytest

import slerp.io as sio
from slerp.io._files import MAX_JSON_DEPTH, parse_float, parse_int, uri_problem
from slerp.io._gltf_files import safe_relative as _safe_relative

DATA = Path(__file__).resolve().parent / "data"
BASE = {"asset": {"version": "2.0"}}


def gltf_with_buffer(tmp_path: Path, uri, byte_length=4, sub="model") -> Path:
    """A glTF in tmp_path/sub whose one rotation channel reads buffer 0 from ``uri``."""
    d = tmp_path / sub
    d.mkdir(exist_ok=True)
    j = {
        **BASE,
        "buffers": [{"uri": uri, "byteLength": byte_length}],
        "bufferViews": [{"buffer": 0, "byteLength": 4}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "SCALAR"}],
        "nodes": [{}],
        "animations": [
            {
                "samplers": [{"input": 0, "output": 0}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}],
            }
        ],
    }
    p = d / "x.gltf"
    p.write_text(json.dumps(j))
    return p


def read_error(path: Path, *words: str) -> str:
    with pytest.raises(sio.FormatError) as ei:
        sio.read(path)
    msg = str(ei.value)
    assert "\n" not in msg and str(path) in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


# --- item 2: URIs and non-regular files ------------------------------------------------------


@pytest.fixture
def secret(tmp_path):
    s = tmp_path / "secret.bin"
    s.write_bytes(b"S" * 1234)
    return s


@pytest.mark.parametrize(
    ("uri", "why"),
    [
        ("ABS", "absolute"),
        ("../secret.bin", "'..'"),
        ("%2e%2e/secret.bin", "'..' segment (percent-encoded)"),
        ("sub/%2E%2E/%2e%2e/secret.bin", "'..'"),
        ("..\\secret.bin", "'..'"),
        ("a\0b.bin", "NUL"),
        ("a%00b.bin", "NUL"),
        ("file:///etc/passwd", "scheme"),
        ("//host/share/x.bin", "scheme"),
        ("C:/x.bin", "absolute"),
        ("", "empty"),
    ],
)
def test_unsafe_uris_are_refused_without_opening(tmp_path, secret, monkeypatch, uri, why):
    uri = str(secret) if uri == "ABS" else uri
    p = gltf_with_buffer(tmp_path, uri)
    opened = []
    real_open = os.open
    monkeypatch.setattr(
        os, "open", lambda f, *a, **k: (opened.append(str(f)), real_open(f, *a, **k))[1]
    )
    msg = read_error(p, "buffers[0]", why, "refused")
    assert repr(uri)[1:-1][:40] in msg or uri[:40] in msg
    assert "1234" not in msg  # the target's size is not revealed
    assert not [f for f in opened if "secret" in f]


def test_symlink_out_of_the_folder_is_refused(tmp_path, secret):
    p = gltf_with_buffer(tmp_path, "link.bin")
    os.symlink(secret, p.parent / "link.bin")
    msg = read_error(p, "'link.bin'", "outside", "symbolic link")
    assert "1234" not in msg
    (p.parent / "inner").mkdir()
    (p.parent / "inner" / "real.bin").write_bytes(struct.pack("<f", 0.0))
    os.symlink(p.parent / "inner", p.parent / "dirlink")
    p2 = gltf_with_buffer(tmp_path, "dirlink/real.bin")  # a link that stays inside is fine
    with pytest.raises(sio.FormatError, match="VEC4"):
        sio.read(p2)


def test_one_rule_for_the_reader_and_the_writer(tmp_path):
    for uri in ["../x.bin", "%2e%2e/x.bin", "/x.bin", "a\0", "http://h/x", "x.bin", "d/x.bin", 7]:
        assert _safe_relative(uri) == (uri_problem(uri) is None)
    assert _safe_relative("x.bin") and _safe_relative("d/x%20y.bin")


def test_the_writer_does_not_keep_an_unsafe_uri(tmp_path):
    # a glTF whose external buffer sits next to it, written to a folder where that name is a
    # symlink leading out: the output gets its own .bin name instead
    src = DATA / "gltf" / "blender_io_roundtrip" / "01_cs_rotate.gltf"
    doc = sio.read(src)
    out = tmp_path / "o"
    out.mkdir()
    outside = tmp_path / "outside.bin"
    outside.write_bytes(b"keep")
    os.symlink(outside, out / "01_cs_rotate.bin")
    t = doc.tracks[0]
    doc.replace(
        t,
        t.with_keys(
            t.times, -t.rotations, in_tangents=-t.in_tangents, out_tangents=-t.out_tangents
        ),
    )
    written = sio.write(out / "x.gltf", doc)
    assert outside.read_bytes() == b"keep"
    assert [p.name for p in written] == ["x.gltf", "x.bin"]


@pytest.mark.parametrize("kind", ["fifo", "dev_zero", "dir"])
def test_non_regular_inputs_are_refused(tmp_path, kind):
    if kind == "fifo":
        p = tmp_path / "x.csv"
        os.mkfifo(p)
        what = "FIFO"
    elif kind == "dev_zero":
        p = Path("/dev/zero")
        if not p.exists():
            pytest.skip("no /dev/zero")
        what = "device"
    else:
        p = tmp_path / "d.json"
        p.mkdir()
        what = "directory"
    done = []

    def go():
        with pytest.raises(sio.FormatError, match=what):
            sio.read(p, format="csv" if kind == "dev_zero" else None)
        done.append(1)

    th = threading.Thread(target=go, daemon=True)
    th.start()
    th.join(60)  # a FIFO blocked forever before the fix
    assert done


def test_a_fifo_buffer_is_refused(tmp_path):
    p = gltf_with_buffer(tmp_path, "pipe.bin")
    os.mkfifo(p.parent / "pipe.bin")
    done = []

    def go():
        read_error(p, "buffers[0]", "FIFO")
        done.append(1)

    th = threading.Thread(target=go, daemon=True)
    th.start()
    th.join(60)
    assert done


def test_at_most_byte_length_bytes_are_read(tmp_path, monkeypatch):
    p = gltf_with_buffer(tmp_path, "big.bin", byte_length=4)
    (p.parent / "big.bin").write_bytes(b"\0" * (1 << 20))
    sizes = []
    real = os.read
    monkeypatch.setattr(os, "read", lambda fd, n: (sizes.append(n), real(fd, n))[1])
    read_error(p, "VEC4")  # the input accessor is read, then the output type is refused
    assert sizes and max(sizes) <= max(4, p.stat().st_size)


# --- item 3: memory bounded by the file --------------------------------------------------------


def zero_accessor_gltf(tmp_path, count) -> Path:
    j = {
        **BASE,
        "accessors": [
            {"componentType": 5126, "type": "SCALAR", "count": 2},
            {"componentType": 5126, "type": "VEC4", "count": count},
        ],
        "nodes": [{}],
        "animations": [
            {
                "samplers": [{"input": 0, "output": 1}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}],
            }
        ],
    }
    p = tmp_path / "z.gltf"
    p.write_text(json.dumps(j))
    return p


@pytest.mark.parametrize("count", [10**9, 2**53, 10**400], ids=["1e9", "2**53", "401 digits"])
def test_counts_are_checked_before_allocating(tmp_path, count):
    p = zero_accessor_gltf(tmp_path, count)
    msg = read_error(p, "accessors[1].count")
    assert "limit" in msg or "more than slerp reads" in msg
    assert len(msg) < 400


def test_byte_length_and_view_lengths_name_the_field(tmp_path):
    p = gltf_with_buffer(tmp_path, "b.bin", byte_length=2**62)
    (p.parent / "b.bin").write_bytes(b"\0" * 16)
    read_error(p, "buffers[0]", "byteLength says")
    j = json.loads(p.read_text())
    j["buffers"][0]["byteLength"] = 16
    j["bufferViews"][0]["byteLength"] = 2**60
    p.write_text(json.dumps(j))
    read_error(p, "bufferViews[0]", "outside buffer 0")
    j["bufferViews"][0]["byteLength"] = 4
    j["accessors"][0]["count"] = 2**20
    p.write_text(json.dumps(j))
    read_error(p, "accessors[0]", "accessor out of range")


def test_bvh_frames_count_does_not_allocate(tmp_path):
    src = (DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh").read_text()
    head, _, rest = src.partition("Frames:")
    p = tmp_path / "f.bvh"
    p.write_text(head + "Frames: 999999999999" + rest[rest.index("\n") :])
    with pytest.warns(sio.FormatWarning, match="Frames: 999999999999"):
        doc = sio.read(p)
    assert len(doc.tracks[0]) < 1000
    p.write_text(head + "Frames: " + "9" * 5000 + rest[rest.index("\n") :])
    read_error(p, "'Frames:' needs a whole number")


def test_csv_and_json_sizes_are_the_file(tmp_path):
    p = tmp_path / "big.csv"
    p.write_text("time,x,y,z,w\n0,0,0,0," + "1" * 200_000 + "\n")
    read_error(p, ":2:", "field larger than field limit")


# --- item 5: every reader error is a FormatError with a location -----------------------------


def deep_bvh(levels: int) -> str:
    opens = "".join(
        f"{'ROOT' if i == 0 else 'JOINT'} j{i}\n{{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation "
        f"Yrotation\n"
        for i in range(levels)
    )
    closes = "End Site\n{\nOFFSET 0 0 0\n}\n" + "}\n" * levels
    return opens + closes + "MOTION\nFrames: 1\nFrame Time: 0.1\n" + " ".join(["0"] * 3 * levels)


def test_deep_nesting(tmp_path):
    p = tmp_path / "deep.bvh"
    p.write_text("HIERARCHY\n" + deep_bvh(1200))
    read_error(p, "deeper than")
    p.write_text("HIERARCHY\n" + deep_bvh(40))
    assert len(sio.read(p).tracks) == 40
    for name, text in [
        ("deep.json", "[" * 3000 + "]" * 3000),
        (
            "deep2.json",
            '{"tracks": [], "x": ' + "[" * (MAX_JSON_DEPTH + 5) + "]" * (MAX_JSON_DEPTH + 5) + "}",
        ),
        ("deep.gltf", '{"asset": {"version": "2.0"}, "extras": ' + "[" * 3000 + "]" * 3000 + "}"),
    ]:
        q = tmp_path / name
        q.write_text(text)
        read_error(q, "nested deeper than")
    ok = tmp_path / "strings.json"  # brackets inside strings are not nesting
    ok.write_text(json.dumps({"tracks": [], "note": "[" * 5000}))
    assert sio.read(ok).tracks == []


def anim_gltf(tmp_path, **over) -> Path:
    """A valid one-channel glTF (data URI) with fields replaced as ``over`` says: keys are
    'accessor0.count', 'sampler.interpolation', 'node.name', ... ."""
    t = np.array([0, 1], "<f4").tobytes()
    q = np.array([[0, 0, 0, 1], [0, 0, 0, 1]], "<f4").tobytes()
    import base64

    data = t + q
    j = {
        **BASE,
        "buffers": [
            {
                "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode(),
                "byteLength": len(data),
            }
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": 8},
            {"buffer": 0, "byteOffset": 8, "byteLength": 32},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC4"},
        ],
        "nodes": [{"name": "n"}],
        "animations": [
            {
                "name": "a",
                "samplers": [{"input": 0, "output": 1, "interpolation": "LINEAR"}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}],
            }
        ],
    }
    where = {
        "accessor0": j["accessors"][0],
        "accessor1": j["accessors"][1],
        "view1": j["bufferViews"][1],
        "sampler": j["animations"][0]["samplers"][0],
        "node": j["nodes"][0],
        "anim": j["animations"][0],
        "buffer": j["buffers"][0],
    }
    text = json.dumps(j)
    for k, v in over.items():
        obj, _, field = k.partition(".")
        where[obj][field] = v
        text = json.dumps(j)
    p = tmp_path / "a.gltf"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    ("over", "words"),
    [
        ({"accessor1.componentType": [5126]}, ("accessors[1]", "componentType")),
        ({"accessor1.type": ["VEC4"]}, ("accessors[1]", "type")),
        ({"sampler.interpolation": ["LINEAR"]}, ("samplers[0]", "interpolation")),
        ({"node.name": ["n"]}, ("nodes[0].name", "string")),
        ({"anim.name": {"a": 1}}, ("animations[0].name", "string")),
        ({"accessor1.byteOffset": "0"}, ("accessors[1]", "byteOffset")),
        ({"accessor1.count": True}, ("accessors[1]", "count")),
        ({"accessor1.count": 10**400}, ("accessors[1]", "count")),
        ({"view1.byteStride": "16"}, ("bufferViews[1]", "byteStride")),
        ({"buffer.uri": 5}, ("buffers[0]", "uri 5 must be a string")),
        ({"buffer.byteLength": -1}, ("buffers[0]", "byteLength")),
        (
            {
                "accessor1.sparse": {
                    "count": 1,
                    "indices": {"bufferView": 0, "componentType": 5125, "byteOffset": -4},
                    "values": {"bufferView": 1},
                }
            },
            ("accessors[1].sparse.indices", "byteOffset"),
        ),
    ],
)
def test_wrong_json_types_are_format_errors(tmp_path, over, words):
    read_error(anim_gltf(tmp_path, **over), *words)


def test_the_valid_base_file_reads(tmp_path):
    doc = sio.read(anim_gltf(tmp_path))
    assert len(doc.tracks) == 1 and doc.tracks[0].animation == "a"


def test_non_json_constants_and_huge_numbers(tmp_path):
    p = tmp_path / "inf.gltf"
    p.write_text(anim_gltf(tmp_path).read_text().replace('"count": 2', '"count": Infinity', 1))
    read_error(p, "Infinity is not a JSON number")
    j = tmp_path / "n.json"
    j.write_text('{"tracks": [{"times": [0, NaN], "rotations": [[0,0,0,1],[0,0,0,1]]}]}')
    read_error(j, "NaN is not a JSON number")
    j.write_text(
        '{"tracks": [{"times": [0, 1' + "0" * 400 + '], "rotations": [[0,0,0,1],[0,0,0,1]]}]}'
    )
    read_error(j, "tracks[0].times[1]", "not finite")
    p = anim_gltf(tmp_path)
    jj = json.loads(p.read_text())
    jj["accessors"][0]["min"] = [10**400]
    p.write_text(json.dumps(jj))
    read_error(p, "min", "float32")


@pytest.mark.parametrize(
    "doc",
    [
        {"tracks": [{}]},
        {"tracks": [{"times": [], "rotations": []}]},
        {"tracks": [{"times": [0], "rotations": []}]},
        {"tracks": [{"name": ["a"], "times": [0], "rotations": [[0, 0, 0, 1]]}]},
        {"tracks": [{"method": ["slerp"], "times": [0], "rotations": [[0, 0, 0, 1]]}]},
        {"tracks": [{"target": 5, "times": [0], "rotations": [[0, 0, 0, 1]]}]},
        {"tracks": [{"animation": 5, "times": [0], "rotations": [[0, 0, 0, 1]]}]},
        {"tracks": [{"times": [0], "euler": {"seq": ["ZYX"], "angles": [[0, 0, 0]]}}]},
        {
            "tracks": [
                {"times": [0], "euler": {"seq": "ZYX", "unit": ["deg"], "angles": [[0, 0, 0]]}}
            ]
        },
    ],
)
def test_json_tracks_of_wrong_shapes(tmp_path, doc):
    p = tmp_path / "t.json"
    p.write_text(json.dumps(doc))
    read_error(p, "tracks[0]")


def test_a_file_that_reads_also_writes(tmp_path):
    # a numeric uri on an unused buffer used to read, then crash the writer; now refused on read
    p = anim_gltf(tmp_path)
    j = json.loads(p.read_text())
    j["buffers"].append({"uri": 12, "byteLength": 1})
    p.write_text(json.dumps(j))
    read_error(p, "buffers[1]", "must be a string")
    # what reads writes back, to itself and to every format
    doc = sio.read(anim_gltf(tmp_path))
    for ext in ("gltf", "glb", "csv", "json"):
        sio.encode(tmp_path / f"o.{ext}", doc)


# --- item 12: numbers are ASCII ---------------------------------------------------------------


@pytest.mark.parametrize("bad", ["1_000", "\u0661", "\u0661\u0662", "\uff11", "0x10", "1e"])
def test_only_ascii_numbers(tmp_path, bad):
    with pytest.raises(ValueError):
        parse_float(bad)
    c = tmp_path / "n.csv"
    c.write_text(f"time,x,y,z,w\n{bad},0,0,0,1\n")
    read_error(c, ":2:", "not a number")
    src = (DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh").read_text()
    head, sep, rest = src.partition("Frame Time:")
    lines = rest.split("\n")
    row = lines[1].split()
    row[0] = bad
    b = tmp_path / "n.bvh"
    b.write_text(head + sep + "\n".join([lines[0], " ".join(row), *lines[2:]]))
    read_error(b, "not a number")


def test_ascii_numbers_still_read():
    assert parse_float("1e-3") == 1e-3 and parse_float("-.5") == -0.5 and parse_float("+2.") == 2
    assert parse_int("-12") == -12
    with pytest.raises(ValueError):
        parse_int("1_000")


def test_bvh_counts_are_ascii(tmp_path):
    src = (DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh").read_text()
    p = tmp_path / "c.bvh"
    p.write_text(src.replace("CHANNELS 6", "CHANNELS \u0666", 1))
    read_error(p, "CHANNELS must be followed by a count")


def test_a_huge_norm_is_short_in_messages(tmp_path):
    c = tmp_path / "n.csv"
    c.write_text("time,x,y,z,w\n0,0,0,0,1e300\n")
    msg = read_error(c, ":2:", "norm 1e+300")
    assert len(msg) < 200
