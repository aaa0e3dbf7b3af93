"""Bounded work on hostile text (issue 23): every reader linear in its input.

The BVH hierarchy is tokenised once (it kept the rest of the line per token: a 40 KB line
took 1.57 GB), one-line hierarchies read, UTF-16 / UTF-32 / BOM text decoded; a CSV header's
duplicate found in one pass; an .npz whose members overlap or unpack beyond the ratio, and a
glTF whose channels reuse one accessor thousands of times, refused before unpacking.

The size tests run in a subprocess under an address-space limit (``RLIMIT_AS``) of 256 MB:
the interpreter with numpy and the extension starts in about 155 MB of it here. Its timeout
is a hang guard only (no timing is asserted); the times are printed (``pytest -s``)."""

from __future__ import annotations

import codecs
import io
import json
import struct
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

import slerp.io as sio

DATA = Path(__file__).resolve().parent / "data"
FREE = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"

#: the address space a hostile read gets, interpreter, numpy and extension included
LIMIT = 256 << 20
#: a hang guard, far above the ~0.2 s these reads take
HANG = 120


def one_line_hierarchy(joints: int, frames: int = 2, motion_inline: bool = False) -> str:
    """A legal BVH whose whole hierarchy is one line (``joints`` joints under the root)."""
    body = " ".join(
        f"JOINT j{k} {{ OFFSET 1 0 0 CHANNELS 3 Zrotation Xrotation Yrotation "
        f"End Site {{ OFFSET 0 1 0 }} }}"
        for k in range(joints)
    )
    head = (
        "HIERARCHY ROOT root { OFFSET 0 0 0 CHANNELS 6 Xposition Yposition Zposition "
        f"Zrotation Xrotation Yrotation {body} }}"
    )
    rows = [" ".join([f"{0.5 * (f + 1):g}"] * (6 + 3 * joints)) for f in range(frames)]
    sep = " " if motion_inline else "\n"
    return sep.join([head, "MOTION", f"Frames: {frames}", "Frame Time: 0.0333333", *rows]) + "\n"


LIMITED = textwrap.dedent(
    """
    import resource, sys, time
    resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
    import slerp.io as sio
    t = time.perf_counter()
    try:
        doc = sio.read(sys.argv[1])
        out = f"read {{len(doc.tracks)}} tracks {{len(doc.skeleton)}} joints"
    except sio.FormatError as e:
        out = f"FormatError {{e}}"
    print(f"{{time.perf_counter() - t:.3f}} s: {{out}}")
    """
)


def read_limited(path: Path) -> str:
    """``slerp.io.read(path)`` in a subprocess under :data:`LIMIT`; its one-line outcome."""
    code = LIMITED.format(limit=LIMIT)
    r = subprocess.run(
        [sys.executable, "-c", code, str(path)], capture_output=True, text=True, timeout=HANG
    )
    assert r.returncode == 0, r.stderr[-2000:]
    line = r.stdout.strip()
    print(f"{path.name} ({path.stat().st_size / 1e3:.0f} KB): {line}")
    return line


def test_the_interpreter_starts_under_the_limit():
    r = subprocess.run(
        [sys.executable, "-c", LIMITED.format(limit=LIMIT).split("t = time")[0]], timeout=HANG
    )
    assert r.returncode == 0


@pytest.mark.parametrize(("joints", "kb"), [(360, 40), (1700, 200)])
def test_one_line_hierarchies_read_in_bounded_memory(tmp_path, joints, kb):
    p = tmp_path / f"h{kb}.bvh"
    p.write_text(one_line_hierarchy(joints))
    assert abs(p.stat().st_size / 1e3 - kb) < 0.1 * kb
    out = read_limited(p)
    assert out.endswith(f"read {joints + 1} tracks {2 * joints + 1} joints"), out
    # and in-process: the same skeleton and values as the multi-line file
    doc = sio.read(p)
    assert list(doc.skeleton.names[:3]) == ["root", "j0", "j0_end"]
    assert doc.tracks[0].rotations.shape == (2, 4)
    assert doc.positions[0].values[1].tolist() == [1.0, 1.0, 1.0]


def test_a_bvh_all_on_one_line_is_refused_clearly(tmp_path):
    p = tmp_path / "one.bvh"
    p.write_text(one_line_hierarchy(330, motion_inline=True))
    assert 35e3 < p.stat().st_size < 45e3
    out = read_limited(p)
    assert "FormatError" in out and "one.bvh:1: MOTION must begin a line of its own" in out


def test_a_long_line_of_tokens_is_linear(tmp_path):
    # 200 KB of tokens on one line, no structure at all
    p = tmp_path / "junk.bvh"
    p.write_text("HIERARCHY ROOT a { " + "{ " * 100_000 + "\nMOTION\nFrames: 1\nFrame Time: 1\n0\n")
    out = read_limited(p)
    assert "FormatError" in out and "OFFSET" in out


def test_a_one_line_hierarchy_reads_as_its_multi_line_form(tmp_path):
    one = tmp_path / "one.bvh"
    one.write_text(one_line_hierarchy(3))
    multi = tmp_path / "multi.bvh"
    multi.write_text(
        one_line_hierarchy(3).replace(" JOINT", "\nJOINT").replace(" End", "\nEnd"), "ascii"
    )
    a, b = sio.read(one), sio.read(multi)
    assert a.skeleton.names == b.skeleton.names
    np.testing.assert_array_equal(a.skeleton.translations, b.skeleton.translations)
    for s, t in zip(a.tracks, b.tracks):
        np.testing.assert_array_equal(s.rotations, t.rotations)


def test_names_with_spaces_end_at_their_brace(tmp_path):
    src = FREE.read_text().replace("ROOT mixamorig:Hips", "ROOT my hips {", 1)
    src = src.replace("ROOT my hips {\n{", "ROOT my hips {", 1)
    p = tmp_path / "n.bvh"
    p.write_text(src)
    assert sio.read(p).skeleton.names[0] == "my hips"


# --- encodings ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("bom", "codec"),
    [
        (codecs.BOM_UTF16_LE, "utf-16-le"),
        (codecs.BOM_UTF16_BE, "utf-16-be"),
        (b"", "utf-16-le"),
        (b"", "utf-16-be"),
        (codecs.BOM_UTF32_LE, "utf-32-le"),
        (codecs.BOM_UTF8, "utf-8"),
    ],
)
def test_unicode_bvh_reads_and_writes_back_in_its_encoding(tmp_path, bom, codec):
    text = FREE.read_text("utf-8").replace("mixamorig:Hips", "Hüfte")
    p = tmp_path / "u.bvh"
    p.write_bytes(bom + text.encode(codec))
    ref = tmp_path / "ref.bvh"
    ref.write_text(text, "utf-8")
    doc, want = sio.read(p), sio.read(ref)
    assert doc.skeleton.names == want.skeleton.names and doc.skeleton.names[0] == "Hüfte"
    for s, t in zip(doc.tracks, want.tracks):
        np.testing.assert_array_equal(s.rotations, t.rotations)
    out = tmp_path / "same.bvh"
    sio.write(out, doc)
    assert out.read_bytes() == p.read_bytes()  # unchanged: byte for byte
    t = doc.tracks[1]
    doc.replace(t, t.with_keys(t.times, t.rotations[::-1].copy()))
    sio.write(out, doc)
    raw = out.read_bytes()
    assert raw.startswith(bom) and raw[len(bom) :].decode(codec).startswith("HIERARCHY")
    again = sio.read(out)
    assert again.skeleton.names == want.skeleton.names
    np.testing.assert_allclose(again.tracks[1].rotations, t.rotations[::-1], atol=1e-6)


def test_latin1_bvh_keeps_its_bytes(tmp_path):
    raw = FREE.read_bytes().replace(b"mixamorig:Hips", b"H\xfcfte")
    p = tmp_path / "l.bvh"
    p.write_bytes(raw)
    doc = sio.read(p)
    assert doc.skeleton.names[0] == "H\u00fcfte"
    t = doc.tracks[1]
    doc.replace(t, t.with_keys(t.times, t.rotations[::-1].copy()))
    out = tmp_path / "o.bvh"
    sio.write(out, doc)
    assert b"H\xfcfte" in out.read_bytes()  # written back as Latin-1, not re-encoded


@pytest.mark.parametrize(
    ("data", "words"),
    [
        (b"HIERARCHY\n\0ROOT", ["byte 10 is NUL"]),
        (codecs.BOM_UTF16_LE + b"H\0I\0\0\xd8", ["not UTF-16-LE text"]),
        (codecs.BOM_UTF8 + b"HIER\0ARCHY", ["byte 7 is NUL"]),
    ],
)
def test_binary_or_broken_text_is_refused(tmp_path, data, words):
    p = tmp_path / "b.bvh"
    p.write_bytes(data)
    with pytest.raises(sio.FormatError) as ei:
        sio.read(p)
    for w in words:
        assert w in str(ei.value)


# --- the other readers --------------------------------------------------------------------------


def test_a_csv_header_of_many_columns_is_checked_in_one_pass(tmp_path):
    cols = ["time", "x", "y", "z", "w"] + [f"c{k}" for k in range(80_000)] + ["c79999"]
    p = tmp_path / "h.csv"
    p.write_text(",".join(cols) + "\n")
    out = read_limited(p)  # was 17 s at a quarter of this width, quadratic
    assert "column 'c79999' appears twice in the header" in out


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    b = io.BytesIO()
    np.savez_compressed(b, **arrays)  # type: ignore[arg-type]
    return b.getvalue()


def overlapping_npz(n: int, same_name: bool) -> bytes:
    """One deflated member, its central-directory entry repeated ``n`` times (renamed
    a000.npy, a001.npy ... unless ``same_name``): every entry unpacks the same bytes."""
    data = npz_bytes({"a000": np.zeros(100_000)})
    eocd = data.rindex(b"PK\x05\x06")
    (cd_off,) = struct.unpack("<I", data[eocd + 16 : eocd + 20])
    cd = data[cd_off:eocd]
    copies = [
        cd if same_name else cd.replace(b"a000.npy", f"a{k:03d}.npy".encode()) for k in range(n)
    ]
    newcd = b"".join(copies)
    end = bytearray(data[eocd:])
    struct.pack_into("<HHII", end, 8, n, n, len(newcd), cd_off)
    return data[:cd_off] + newcd + bytes(end)


@pytest.mark.parametrize(
    ("same", "words"), [(True, "member 'a000.npy' appears twice"), (False, "members overlap")]
)
def test_an_overlapping_npz_is_refused_before_unpacking(tmp_path, same, words):
    p = tmp_path / "o.npz"
    p.write_bytes(overlapping_npz(300, same))
    with zipfile.ZipFile(p) as z:  # a zip that reads: each entry unpacks 800 KB
        assert len(z.infolist()) == 300
    out = read_limited(p)
    assert words in out, out


def test_an_npz_unpacking_beyond_its_ratio_in_all_is_refused(tmp_path, monkeypatch):
    from slerp.io import _clip_readers

    # each member alone within the ratio, all together beyond it
    data = npz_bytes({f"m{k}": np.zeros(20_000) for k in range(4)})
    monkeypatch.setattr(_clip_readers, "_NPZ_RATIO", 0)  # the cap: the 1 MiB slack alone
    p = tmp_path / "r.npz"
    p.write_bytes(npz_bytes({f"m{k}": np.zeros(40_000) for k in range(4)}))
    with pytest.raises(sio.FormatError, match="unpack to 1280.* bytes, more than 0 times"):
        sio.read(p)
    p.write_bytes(data)  # 640 KB in all: within the slack; read on to the layout's check
    with pytest.raises(sio.FormatError, match="needs the arrays"):
        sio.read(p)


def gltf_reusing_one_accessor(channels: int, keys: int = 50_000) -> str:
    import base64

    t = np.arange(keys, dtype=np.float32)
    q = np.tile(np.array([0, 0, 0, 1], np.float32), (keys, 1))
    raw = t.tobytes() + q.tobytes()
    uri = "data:application/octet-stream;base64," + base64.b64encode(raw).decode()
    j = {
        "asset": {"version": "2.0"},
        "nodes": [{} for _ in range(channels)],
        "scenes": [{"nodes": list(range(channels))}],
        "buffers": [{"byteLength": len(raw), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 4 * keys},
            {"buffer": 0, "byteOffset": 4 * keys, "byteLength": 16 * keys},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": keys,
                "type": "SCALAR",
                "min": [0],
                "max": [keys - 1],
            },
            {"bufferView": 1, "componentType": 5126, "count": keys, "type": "VEC4"},
        ],  # fmt: skip
        "animations": [
            {
                "samplers": [{"input": 0, "output": 1}],
                "channels": [
                    {"sampler": 0, "target": {"node": i, "path": "rotation"}}
                    for i in range(channels)
                ],
            }
        ],
    }
    return json.dumps(j)


def test_a_gltf_reusing_one_accessor_for_thousands_of_channels_is_refused(tmp_path):
    p = tmp_path / "r.gltf"
    p.write_text(gltf_reusing_one_accessor(2000))  # 1.4 MB: 2000 × 1 MB of keys
    out = read_limited(p)
    assert "reuse accessors for 2000000000 bytes of keys, more than 16 times" in out, out
    p.write_text(gltf_reusing_one_accessor(8, keys=1000))  # a few: read as before
    doc = sio.read(p)
    assert len(doc.tracks) == 8 and len(doc.tracks[0]) == 1000


def test_shared_key_times_as_real_files_have_them_still_read():
    doc = sio.read(DATA / "gltf" / "khronos" / "Fox.glb")
    assert len(doc.tracks) > 10
