"""Meshopt-compressed glTF (``EXT_meshopt_compression``, ``KHR_meshopt_compression``): the
codec (meshoptimizer's own, in the core), files of gltfpack and gltf-transform read and kept,
files slerp writes valid for the Khronos glTF-Validator, vertex codec version 0, the
quaternion filter only on LINEAR / STEP rotations, and a required extension slerp cannot
decode refused by name. (three.js playing slerp's meshopt files: tests/test_threejs_playback.py.)
"""

from __future__ import annotations

import json
import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
import slerp.io as sio
from gltf_validator import assert_valid
from slerp import _core
from slerp.cli import main
from slerp.clip import Channel
from slerp.io._model import FormatError
from slerp.keyframes.world import measure_clip, scale_clip

DATA = Path(__file__).resolve().parent / "data"
MESHOPT = DATA / "gltf" / "meshopt"
RIGGED = DATA / "gltf" / "khronos" / "RiggedFigure.glb"
FREEBVH = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
CUBIC = DATA / "gltf" / "blender_io_roundtrip" / "01_cs_rotate.gltf"
FIXTURES = [
    "RiggedFigure.gltfpack.glb",  # gltfpack -c: EXT required, fallback without data
    "RiggedFigure.gltfpack-fallback.glb",  # gltfpack -cf: EXT used, fallback with the data
    "RiggedFigure.gltfpack-khr.glb",  # gltfpack -c -ce khr: KHR_meshopt_compression
    "RiggedFigure.gltf-transform.glb",  # gltf-transform meshopt (filters: QUATERNION, ...)
]


def _glb(data: bytes) -> tuple[dict, bytes]:
    """(JSON, BIN chunk) of a GLB, read by the book."""
    n = struct.unpack_from("<I", data, 12)[0]
    j = json.loads(data[20 : 20 + n])
    rest = data[20 + n :]
    return j, rest[8 : 8 + struct.unpack_from("<I", rest, 0)[0]] if rest else b""


def _streams(j: dict, bin_: bytes) -> list[tuple[str, dict, bytes]]:
    """(extension, its object, the compressed bytes) of every meshopt view of a GLB whose
    streams lie in the BIN chunk."""
    out = []
    for v in j.get("bufferViews", []):
        for name in ("EXT_meshopt_compression", "KHR_meshopt_compression"):
            e = v.get("extensions", {}).get(name)
            if e is not None:
                assert e["buffer"] == 0
                off = e.get("byteOffset", 0)
                out.append((name, e, bin_[off : off + e["byteLength"]]))
    return out


def _positions(clip, times) -> np.ndarray:
    _, p = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
    return np.asarray(p)


# --- the codec -----------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 64).flatmap(
        lambda stride4: st.tuples(
            st.just(4 * stride4), st.binary(min_size=0, max_size=600).map(bytearray)
        )
    )
)
def test_vertex_codec_version_0_round_trips_bit_for_bit(case):
    stride, data = case
    data = bytes(data[: len(data) // stride * stride]) or bytes(stride)
    enc = _core.meshopt_encode(data, stride, 0)
    assert enc[0] == 0xA0 and _core.meshopt_vertex_version(enc) == 0
    assert _core.meshopt_decode(enc, len(data) // stride, stride, "ATTRIBUTES", "NONE") == data


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4).filter(
            lambda q: sum(x * x for x in q) > 1e-3
        ),
        min_size=1,
        max_size=40,
    ),
    st.sampled_from([16, 14, 12, 8]),
)
def test_quaternion_filter_error_within_its_bits(qs, bits):
    """Decoded (SHORT normalised) = the rotation within 1/(2^(bits-1)-1) per stored
    component plus the int16 rounding, either sign (the filter keeps the largest component
    positive: q and -q are one rotation)."""
    q = np.array(qs, dtype=np.float64)
    q /= np.linalg.norm(q, axis=1)[:, None]
    raw = _core.meshopt_encode_quaternions(q, bits)
    dec = _core.meshopt_decode(
        _core.meshopt_encode(raw, 8, 0), len(q), 8, "ATTRIBUTES", "QUATERNION"
    )
    c = np.frombuffer(dec, dtype="<i2").reshape(-1, 4) / 32767.0
    s = np.sign(np.einsum("ij,ij->i", c, q))[:, None]
    tol = 1.5 / (2 ** (bits - 1) - 1) + 2 / 32767
    assert np.abs(c - s * q).max() <= tol


def test_codec_refuses_bad_input_with_an_error():
    with pytest.raises(ValueError, match="byteStride"):
        _core.meshopt_decode(b"\xa0" + bytes(40), 4, 6, "ATTRIBUTES", "NONE")
    with pytest.raises(ValueError, match="QUATERNION|Quaternion"):
        _core.meshopt_decode(b"\xa0" + bytes(40), 4, 16, "ATTRIBUTES", "QUATERNION")
    with pytest.raises(ValueError, match="not a valid meshopt"):
        _core.meshopt_decode(b"\xa0\x01\x02", 4, 4, "ATTRIBUTES", "NONE")
    with pytest.raises(ValueError, match="cannot come from"):
        _core.meshopt_decode(b"\xa0" + bytes(40), 1 << 30, 4, "ATTRIBUTES", "NONE")
    with pytest.raises(ValueError, match="mode"):
        _core.meshopt_decode(b"", 1, 4, "BOGUS", "NONE")
    with pytest.raises(ValueError, match="bits"):
        _core.meshopt_encode_quaternions(np.array([[0, 0, 0, 1.0]]), 17)


# --- reading ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", FIXTURES)
def test_gltfpack_and_gltf_transform_files_read_with_the_original_animation(name):
    """gltfpack resamples at 30 Hz with 12-bit rotations (its defaults), gltf-transform
    keeps the keys and quantises to 16 bits: both within 2 mm of the original's joint
    positions on a 1.2 m figure, at 101 times; every joint there."""
    orig = sio.read(RIGGED)
    doc = sio.read(MESHOPT / name)
    assert doc.tracks  # (gltfpack folds constant channels into the nodes: fewer of them)
    co, cd = orig.clips[0], doc.clips[0]
    assert sorted(cd.skeleton.names) == sorted(co.skeleton.names)
    t = np.linspace(co.start, co.end, 101)
    po = _positions(co, t)
    pd = _positions(cd, t)[:, [cd.skeleton.index(n) for n in co.skeleton.names]]
    assert np.abs(po - pd).max() < 2e-3
    assert doc.source.json["bufferViews"] and all(
        "extensions" in v for v in doc.source.json["bufferViews"]
    )


def test_unchanged_meshopt_file_written_back_byte_for_byte(tmp_path):
    for name in FIXTURES:  # (gltfpack -cf's fallback .bin would be renamed after the output)
        if "fallback" in name:
            continue
        doc = sio.read(MESHOPT / name)
        (out, *_) = sio.write(tmp_path / name, doc)
        assert out.read_bytes() == (MESHOPT / name).read_bytes()


@pytest.mark.parametrize("compress", [None, "meshopt"])
@pytest.mark.parametrize("name", ["RiggedFigure.gltfpack.glb", "RiggedFigure.gltf-transform.glb"])
def test_changed_animation_keeps_the_meshes_compressed_streams(tmp_path, name, compress):
    """Simplified (its channels rewritten, plain or compressed): every mesh accessor decodes
    to the same bytes and its compressed stream is the same bytes; valid."""
    src = MESHOPT / name
    out = tmp_path / "out.glb"
    sio_doc = sio.read(src)
    slerp.keyframes.simplify_clips_to(out, sio_doc, "0.5cm", compress=compress)
    assert_valid([out])
    a, b = sio.read(src).source, sio.read(out).source
    ja, jb = a.json, b.json
    for ma, mb in zip(ja["meshes"], jb["meshes"]):
        for pa, pb in zip(ma["primitives"], mb["primitives"]):
            refs = [(pa["attributes"][k], pb["attributes"][k]) for k in pa["attributes"]]
            refs.append((pa["indices"], pb["indices"]))
            for ia, ib in refs:
                ra, _ = a.accessor_raw(ia, "test")
                rb, _ = b.accessor_raw(ib, "test")
                assert ra.tobytes() == rb.tobytes()
                va = ja["bufferViews"][ja["accessors"][ia]["bufferView"]]
                vb = jb["bufferViews"][jb["accessors"][ib]["bufferView"]]
                ea, eb = (
                    va["extensions"]["EXT_meshopt_compression"],
                    vb["extensions"]["EXT_meshopt_compression"],
                )
                sa = a.buffer(ea["buffer"])[ea.get("byteOffset", 0) :][: ea["byteLength"]]
                sb = b.buffer(eb["buffer"])[eb.get("byteOffset", 0) :][: eb["byteLength"]]
                assert sa == sb and {k: v for k, v in ea.items() if k != "byteOffset"} == {
                    k: v for k, v in eb.items() if k != "byteOffset"
                }
    assert len(jb["accessors"]) <= len(ja["accessors"]) + 2  # old animation data dropped


def _required(tmp_path: Path, name: str, used_only: bool = False) -> Path:
    src = (DATA / "gltf" / "khronos" / "AnimatedTriangle.gltf").read_text()
    j = json.loads(src)
    j["extensionsUsed"] = [name]
    if not used_only:
        j["extensionsRequired"] = [name]
    p = tmp_path / "t.gltf"
    p.write_text(json.dumps(j))
    return p


def test_required_extension_slerp_cannot_decode_is_refused_by_name(tmp_path):
    with pytest.raises(FormatError, match="requires the extension 'EXT_example_codec'"):
        sio.read(_required(tmp_path, "EXT_example_codec"))
    # used only (a loader may ignore it): read
    assert sio.read(_required(tmp_path, "EXT_example_codec", used_only=True)).tracks
    # required, but one that only changes what slerp carries untouched: read
    assert sio.read(_required(tmp_path, "KHR_mesh_quantization")).tracks


def test_fallback_data_used_only_read_the_same_as_required(tmp_path):
    """gltfpack -cf (used, plain data in a fallback .bin) and -c (required, no fallback
    data) decode to the same animation; a fallback buffer is never read for data."""
    a = sio.read(MESHOPT / "RiggedFigure.gltfpack-fallback.glb")
    b = sio.read(MESHOPT / "RiggedFigure.gltfpack.glb")
    assert "EXT_meshopt_compression" not in a.source.json.get("extensionsRequired", [])
    for ta, tb in zip(a.tracks, b.tracks):
        np.testing.assert_array_equal(ta.rotations, tb.rotations)
        np.testing.assert_array_equal(ta.times, tb.times)
    with pytest.raises(FormatError, match="fallback buffer, which holds no data"):
        b.source.buffer(1)


def test_corrupt_stream_is_a_format_error_naming_the_view(tmp_path):
    data = bytearray((MESHOPT / "RiggedFigure.gltfpack.glb").read_bytes())
    j, _ = _glb(bytes(data))
    v = next(i for i, x in enumerate(j["bufferViews"]) if "extensions" in x)
    j["bufferViews"][v]["extensions"]["EXT_meshopt_compression"]["byteLength"] = 3
    text = json.dumps(j).encode()
    text += b" " * (-len(text) % 4)
    n = struct.unpack_from("<I", data, 12)[0]
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + bytes(data[20 + n :])
    p = tmp_path / "bad.glb"
    p.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
    with pytest.raises(FormatError, match=rf"bufferViews\[{v}\]\.extensions\.EXT_meshopt"):
        d = sio.read(p)
        for i in range(len(d.source.json["accessors"])):
            d.source.accessor_raw(i, "test")


# --- writing ------------------------------------------------------------------------------------


def test_written_meshopt_glb_is_valid_version_0_and_filters_rotations(tmp_path):
    doc = sio.read(FREEBVH)
    (plain,) = sio.write(tmp_path / "plain.glb", doc)
    (mo,) = sio.write(tmp_path / "mo.glb", doc, compress="meshopt")
    assert_valid([mo])
    assert mo.stat().st_size < plain.stat().st_size / 2
    j, bin_ = _glb(mo.read_bytes())
    assert j["extensionsRequired"] == ["EXT_meshopt_compression"]
    fb = [b for b in j["buffers"] if b.get("extensions")]
    assert fb == [j["buffers"][-1]] and "uri" not in fb[0] and len(j["buffers"]) >= 2
    streams = _streams(j, bin_)
    assert streams and all(s[2][0] == 0xA0 for s in streams)
    # the quaternion filter on rotation outputs (SHORT normalised VEC4), none on the rest
    rot_out = {
        j["accessors"][a["samplers"][c["sampler"]]["output"]]["bufferView"]
        for a in j["animations"]
        for c in a["channels"]
        if c["target"]["path"] == "rotation"
    }
    for vi, v in enumerate(j["bufferViews"]):
        e = v["extensions"]["EXT_meshopt_compression"]
        assert e.get("filter", "NONE") == ("QUATERNION" if vi in rot_out else "NONE")
    # the same motion as the plain file within the 16-bit filter: joint positions
    a, b = sio.read(plain).clips[0], sio.read(mo).clips[0]
    t = np.linspace(a.start, a.end, 137)
    pa, pb = _positions(a, t), _positions(b, t)
    size = np.ptp(pa[0], axis=0).max()
    assert np.abs(pa - pb).max() < 1e-4 * size


def test_cubicspline_channels_unchanged_in_value_tangents_unfiltered(tmp_path):
    doc = sio.read(CUBIC)
    (mo,) = [p for p in sio.write(tmp_path / "cs.glb", doc, compress="meshopt")]
    assert_valid([mo])
    back = sio.read(mo)
    for t0, t1 in zip(doc.tracks, back.tracks):
        assert t1.method == "cubicspline"
        for k in ("times", "rotations", "in_tangents", "out_tangents"):
            np.testing.assert_array_equal(getattr(t0, k), getattr(t1, k))
    j, _ = _glb(mo.read_bytes())
    outs = [
        j["bufferViews"][j["accessors"][s["output"]]["bufferView"]]
        for a in j["animations"]
        for s in a["samplers"]
    ]
    assert outs and all("filter" not in v["extensions"]["EXT_meshopt_compression"] for v in outs)


def test_compress_bits_trade_precision_for_bytes(tmp_path):
    doc = sio.read(FREEBVH)
    sizes, errs = [], []
    ref = sio.read(sio.write(tmp_path / "p.glb", doc)[0]).clips[0]
    t = np.linspace(ref.start, ref.end, 69)
    for bits in (16, 12, 8):
        (p,) = sio.write(tmp_path / f"b{bits}.glb", doc, compress="meshopt", compress_bits=bits)
        sizes.append(p.stat().st_size)
        errs.append(np.abs(_positions(sio.read(p).clips[0], t) - _positions(ref, t)).max())
    assert sizes[0] > sizes[1] > sizes[2] and errs[0] < errs[1] < errs[2]


def test_compress_refused_where_the_format_has_none(tmp_path):
    doc = sio.read(FREEBVH)
    with pytest.raises(FormatError, match="compress='meshopt' is not a compression of bvh"):
        sio.write(tmp_path / "x.bvh", doc, compress="meshopt")
    with pytest.raises(FormatError, match="compress_bits"):
        sio.write(tmp_path / "x.glb", doc, compress="meshopt", compress_bits=3)
    with pytest.raises(FormatError, match="compress_bits applies with compress='meshopt'"):
        sio.write(tmp_path / "x.glb", doc, compress_bits=12)


def test_simplify_to_meshopt_holds_the_bound_on_the_file_read_back(tmp_path):
    """The bound of slerp simplify is measured on what the compressed file decodes to:
    re-measured here independently, at every frame of the BVH (cm, metres in the glb)."""
    doc = sio.read(FREEBVH)
    out = tmp_path / "s.glb"
    res = slerp.keyframes.simplify_clips_to(out, doc, "1cm", compress="meshopt")
    assert_valid([out])
    ref = scale_clip(sio.read(FREEBVH).clips[0], 0.01)
    back = sio.read(out).clips[0]
    frames = np.arange(len(doc.tracks[0].times)) * float(doc.frame_time)
    err = measure_clip(ref, back, frames)
    assert 0.0 < float(err.max()) <= 0.01 * (1 + 1e-9)
    assert res.bytes_after == out.stat().st_size
    plain = slerp.keyframes.simplify_clips_to(tmp_path / "p.glb", doc, "1cm", quantize="int16")
    assert res.bytes_after < plain.bytes_after


def test_cli_compress_flag(tmp_path):
    out = tmp_path / "o.glb"
    r = CliRunner().invoke(main, ["convert", str(FREEBVH), "-o", str(out), "--compress", "meshopt"])
    assert r.exit_code == 0, r.output
    j, _ = _glb(out.read_bytes())
    assert "EXT_meshopt_compression" in j["extensionsRequired"]
    r = CliRunner().invoke(main, ["convert", str(FREEBVH), "-o", str(out), "--compress", "zip"])
    assert r.exit_code != 0 and "--compress" in r.output
    r = CliRunner().invoke(
        main,
        ["convert", str(FREEBVH), "-o", str(out), "--compress", "meshopt", "--compress-bits", "20"],
    )
    assert r.exit_code != 0 and "--compress-bits must be an integer in 4..16" in r.output


def test_simplify_leaves_out_channels_holding_the_nodes_own_value(tmp_path):
    """A channel that holds its joint's rest value throughout is not written (01_01: the
    4 of 32 whose two keys are the identity the node holds); every other channel is, and
    the bound holds on the file (measured by the simplifier on the read-back)."""
    doc = sio.read(DATA / "bvh" / "cmu" / "01_01.bvh")
    ref = doc.clips[0]
    sk = ref.skeleton
    held = {
        j
        for (j, p), ch in ref.channels.items()
        if p == "rotation"
        and np.abs(
            np.abs(getattr(ch, "values", None) if isinstance(ch, Channel) else ch.rotations)
            - [0, 0, 0, 1]
        ).max()
        < 1e-12
    }
    assert len(held) == 4
    out = tmp_path / "s.glb"
    res = slerp.keyframes.simplify_clips_to(out, doc, "2cm", bvh_unit=0.05644, compress="meshopt")
    back = sio.read(out)
    written = {t.joint for t in back.tracks}
    # and the channels that hold one other value throughout are folded into their nodes
    # (a BVH-made glb: keyframes.held.fold_constants), which then hold it
    folded = {
        c.joint for c in res.clips[0].channels if c.path == "rotation" and c.keys_after == 0
    } - held
    assert written == {j for (j, p) in ref.channels if p == "rotation"} - held - folded
    # (the simplified channel's one value: its fit within the bound, measured on the file)
    assert res.max_error <= 0.02
    bsk = back.clips[0].skeleton
    for j in folded:
        assert np.isclose(np.linalg.norm(bsk.rotations[bsk.index(j)]), 1.0)
    assert all(np.allclose(sk.rotations[sk.index(j)], [0, 0, 0, 1]) for j in held)


def test_gltf_written_compressed_puts_every_channel_in_meshopt_streams(tmp_path):
    """A glTF's own channels (Fox: 3 clips, rotations and translations) re-encoded: every
    sampler input and output in a meshopt view; the mesh and images kept; the motion the
    same within the 16-bit filter; valid."""
    src = DATA / "gltf" / "khronos" / "Fox.glb"
    doc = sio.read(src)
    (out,) = sio.write(tmp_path / "fox.glb", doc, compress="meshopt")
    assert_valid([out])
    j, _ = _glb(out.read_bytes())
    for a in j["animations"]:
        for s in a["samplers"]:
            for k in ("input", "output"):
                v = j["bufferViews"][j["accessors"][s[k]]["bufferView"]]
                assert "EXT_meshopt_compression" in v["extensions"]
    assert out.stat().st_size < src.stat().st_size
    back = sio.read(out)
    for c0, c1 in zip(doc.clips, back.clips):
        t = np.linspace(c0.start, c0.end, 41)
        p0, p1 = _positions(c0, t), _positions(c1, t)
        assert np.abs(p0 - p1).max() < 2e-4 * np.ptp(p0[0], axis=0).max()


@pytest.mark.parametrize("keep", [False, True])
def test_simplify_leaves_out_bvh_node_extras_unless_asked(tmp_path, keep):
    doc = sio.read(FREEBVH)
    out = tmp_path / "s.glb"
    small = slerp.keyframes.simplify_clips_to(out, doc, "1cm", bvh_extras=keep)
    j, _ = _glb(out.read_bytes())
    with_extras = [n for n in j["nodes"] if "bvh" in n.get("extras", {})]
    assert bool(with_extras) == keep and (len(with_extras) == len(j["nodes"])) == keep
    other = slerp.keyframes.simplify_clips_to(tmp_path / "o.glb", doc, "1cm", bvh_extras=not keep)
    assert (small.bytes_after < other.bytes_after) == (not keep)
    # the same motion either way (the extras say how to write a BVH, not how to play)
    a, b = sio.read(out).clips[0], sio.read(tmp_path / "o.glb").clips[0]
    t = np.linspace(a.start, a.end, 23)
    np.testing.assert_array_equal(_positions(a, t), _positions(b, t))


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_hostile_streams_are_format_errors_never_a_crash(data):
    """Random bytes written over a compressed stream of the gltfpack file (the JSON intact):
    reading every accessor either works (the decoders accept garbage as garbage) or raises
    FormatError naming the view; never a crash, a panic or another exception."""
    raw = bytearray((MESHOPT / "RiggedFigure.gltfpack.glb").read_bytes())
    j, bin_ = _glb(bytes(raw))
    n = struct.unpack_from("<I", raw, 12)[0]
    start = 20 + n + 8  # the BIN chunk's data
    views = [v["extensions"]["EXT_meshopt_compression"] for v in j["bufferViews"]]
    e = data.draw(st.sampled_from(views))
    off = start + e.get("byteOffset", 0)
    k = data.draw(st.integers(0, e["byteLength"] - 1))
    junk = data.draw(st.binary(min_size=1, max_size=64))
    end = min(off + k + len(junk), off + e["byteLength"])
    raw[off + k : end] = junk[: end - off - k]
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "x.glb"
        p.write_bytes(bytes(raw))
        try:
            doc = sio.read(p)
            for i in range(len(doc.source.json["accessors"])):
                doc.source.accessor_raw(i, "test")
        except FormatError as err:
            assert "bufferViews[" in str(err) or "animations" in str(err) or "accessors" in str(err)
