"""glTF 2.0 in and out: every sample file read as expected (checked against a small
independent decoder written here), the validator's negative files rejected with the problem
named, normalised integers per the specification's table, cubic splines per Appendix C, and
round trips that keep every byte they do not have to change."""

from __future__ import annotations

import base64
import copy
import json
import struct
from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io as sio
from slerp.io._gltf_source import decode_normalized
from slerp.io._gltf_write import encode_normalized

DATA = Path(__file__).resolve().parent / "data" / "gltf"

# --- an independent reader, for the oracle -----------------------------------------------------

CT = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
NC = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


def raw_gltf(path: Path):
    """(json, [buffer bytes]) by the book: GLB chunks or data URIs or files."""
    data = path.read_bytes()
    if data[:4] == b"glTF":
        jlen = struct.unpack_from("<I", data, 12)[0]
        j = json.loads(data[20 : 20 + jlen])
        rest = data[20 + jlen :]
        glb = rest[8 : 8 + struct.unpack_from("<I", rest, 0)[0]] if rest else b""
    else:
        j, glb = json.loads(data), b""
    bufs = []
    for b in j.get("buffers", []):
        uri = b.get("uri")
        if uri is None:
            bufs.append(glb[: b["byteLength"]])
        elif uri.startswith("data:"):
            bufs.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            bufs.append((path.parent / uri).read_bytes())
    return j, bufs


def raw_accessor(j, bufs, i) -> np.ndarray:
    """Stored values of a dense accessor (no sparse), shape (count, n)."""
    a = j["accessors"][i]
    n, dt = NC[a["type"]], np.dtype(CT[a["componentType"]])
    if "bufferView" not in a:
        return np.zeros((a["count"], n), dt)
    v = j["bufferViews"][a["bufferView"]]
    stride = v.get("byteStride", n * dt.itemsize)
    start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    buf = bufs[v["buffer"]]
    rows = [
        np.frombuffer(buf, dt, n, start + k * stride) for k in range(a["count"])
    ]  # one element at a time: slow, simple
    return np.array(rows)


def accessor_bytes(j, bufs, i) -> bytes:
    return raw_accessor(j, bufs, i).tobytes()


def spec_decode(c: np.ndarray, ct: int) -> np.ndarray:
    c = c.astype(np.float64)
    return {
        5120: lambda: np.maximum(c / 127.0, -1.0),
        5121: lambda: c / 255.0,
        5122: lambda: np.maximum(c / 32767.0, -1.0),
        5123: lambda: c / 65535.0,
        5126: lambda: c,
    }[ct]()


def rotation_channels(j):
    out = []
    for ai, a in enumerate(j.get("animations", [])):
        for ch in a["channels"]:
            if ch["target"].get("path") == "rotation":
                out.append((ai, a, a["samplers"][ch["sampler"]], ch["target"]["node"]))
    return out


# --- reading the sample files ----------

EXPECTED = {  # file: (rotation channels, {key counts}, {interpolations}) from the data README
    "khronos/BoxAnimated.glb": (1, {2}, {"slerp"}),
    "khronos/RiggedFigure.glb": (19, {2}, {"slerp"}),
    "khronos/AnimatedTriangle.gltf": (1, {5}, {"slerp"}),
    "khronos/SimpleSkin.gltf": (1, {12}, {"slerp"}),
    "khronos/Fox.glb": (60, {18, 25, 83}, {"slerp"}),
    "blender_io_roundtrip/01_cs_rotate.gltf": (1, {3}, {"cubicspline"}),
    "blender_io_roundtrip/03_animated_cube.gltf": (1, {3}, {"slerp"}),
    "blender_io_roundtrip/03_skinned_cylinder.gltf": (4, {49}, {"slerp"}),
}
MAP = {"LINEAR": "slerp", "STEP": "step", "CUBICSPLINE": "cubicspline"}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_sample_files_read_as_expected(name):
    n, counts, methods = EXPECTED[name]
    doc = sio.read(DATA / name)
    assert doc.format == Path(name).suffix[1:]
    assert len(doc.tracks) == n
    assert {len(t) for t in doc.tracks} == counts
    assert {t.method for t in doc.tracks} == methods
    assert len({t.name for t in doc.tracks}) == n
    # against the independent decoder, channel by channel
    j, bufs = raw_gltf(DATA / name)
    chans = rotation_channels(j)
    assert len(chans) == n
    for tr, (_, _, s, node) in zip(doc.tracks, chans):
        t = raw_accessor(j, bufs, s["input"])[:, 0].astype(np.float64)
        np.testing.assert_array_equal(tr.times, t)
        out = j["accessors"][s["output"]]
        v = spec_decode(raw_accessor(j, bufs, s["output"]), out["componentType"])
        if s.get("interpolation") == "CUBICSPLINE":
            np.testing.assert_array_equal(tr.in_tangents, v[0::3])
            np.testing.assert_array_equal(tr.out_tangents, v[2::3])
            v = v[1::3]
        norm = np.linalg.norm(v, axis=1)
        np.testing.assert_allclose(tr.rotations, v / norm[:, None], rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.linalg.norm(tr.rotations, axis=1), 1, atol=1e-15)
        assert tr.non_unit_keys == int(np.count_nonzero(np.abs(norm - 1) > 1e-6))
        assert tr.max_norm_error == pytest.approx(np.abs(norm - 1).max(), abs=1e-15)
        assert tr.method == MAP[s.get("interpolation", "LINEAR")]
        assert tr.target == j["nodes"][node].get("name", f"node {node}")


def test_names_carry_the_animation_when_there_are_several():
    doc = sio.read(DATA / "khronos/Fox.glb")
    anims = {t.name.split("/")[0] for t in doc.tracks}
    assert anims == {"Survey", "Walk", "Run"}
    assert all(t.name.endswith("/" + t.target) for t in doc.tracks)


def test_non_unit_keys_are_counted_and_normalised():
    # AnimatedTriangle's keys are up to 2.3e-4 off unit length (data README)
    (tr,) = sio.read(DATA / "khronos/AnimatedTriangle.gltf").tracks
    assert tr.non_unit_keys >= 1
    assert 1e-4 < tr.max_norm_error < 3e-4
    (tr,) = sio.read(DATA / "khronos/SimpleSkin.gltf").tracks
    assert tr.non_unit_keys >= 1


def test_to_track_clamps_like_gltf():
    (tr,) = sio.read(DATA / "khronos/BoxAnimated.glb").tracks
    track = tr.to_track()
    assert isinstance(track, slerp.Track)
    assert tr.times[0] == 1.25  # the animation starts late: held before
    q = track([0.0, 1.25, 2.5, 10.0])
    assert slerp.angle_between(q[0], tr.rotations[0]) == 0
    assert slerp.angle_between(q[3], tr.rotations[-1]) == 0


# --- the validator's negative files --------------------------------------------------------------


def validator_pointer_and_elements(name):
    rep = json.loads((DATA / "validator_negative" / (name + ".report.json")).read_text())
    return rep["issues"]["messages"]


@pytest.mark.parametrize(
    "name, words",
    [
        ("invalid_input_values.gltf", ["negative", "strictly increase", "time 3"]),
        ("quaternion_non_unit_values.gltf", ["not a unit quaternion", "key 1", "0.547723"]),
        ("quaternion_cubic_non_unit_values.gltf", ["not a unit quaternion", "key 1", "0.547723"]),
        ("sampler_too_few_cubic_frames.gltf", ["CUBICSPLINE needs at least 2 keys", "has 1"]),
    ],
)
def test_validator_negative_files_name_the_problem(name, words):
    with pytest.raises(sio.FormatError) as ei:
        sio.read(DATA / "validator_negative" / name)
    msg = str(ei.value)
    assert "\n" not in msg
    assert name in msg and "animations[0].samplers[0]" in msg
    for w in words:
        assert w in msg
    # the element range the validator names is the one we name
    for m in validator_pointer_and_elements(name):
        if "indices" in m["message"]:
            rng = m["message"].split("indices ")[1].split(" ")[0]
            assert f"elements {rng}" in msg


# --- normalised integers ----------


@pytest.mark.parametrize("ct", [5120, 5121, 5122, 5123])
def test_normalized_decode_follows_the_spec_table(ct):
    info = np.iinfo(CT[ct])
    c = np.arange(info.min, info.max + 1)
    got = decode_normalized(c, ct)
    want = spec_decode(c, ct)
    np.testing.assert_array_equal(got, want)
    assert got.min() == (-1.0 if info.min < 0 else 0.0) and got.max() == 1.0


def round_half_away(x):
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


@pytest.mark.parametrize("ct, k", [(5120, 127.0), (5121, 255.0), (5122, 32767.0), (5123, 65535.0)])
def test_normalized_encode_follows_the_spec_table(ct, k):
    lo = -1.0 if ct in (5120, 5122) else 0.0
    f = np.concatenate([np.linspace(lo, 1, 2001), (np.arange(-7, 8) + 0.5) / k, [0.5, -0.5]])
    f = f[(f >= lo) & (f <= 1)]
    c = encode_normalized(f, ct)
    assert c.dtype == np.dtype(CT[ct])
    np.testing.assert_array_equal(c.astype(np.int64), round_half_away(f * k).astype(np.int64))
    # every stored value decodes and re-encodes to itself
    info = np.iinfo(CT[ct])
    allc = np.arange(info.min, info.max + 1)
    back = encode_normalized(decode_normalized(allc, ct), ct).astype(np.int64)
    if ct in (5120, 5122):  # -128 and -127 both decode to -1.0 (the max(., -1) clamp)
        np.testing.assert_array_equal(back[1:], allc[1:])
        assert back[0] == info.min + 1
    else:
        np.testing.assert_array_equal(back, allc)


def make_gltf(tmp: Path, name: str, times, raw_out, ct: int, interp="LINEAR", extra=None):
    """A one-channel glTF with an external .bin, output accessor of componentType ct."""
    t = np.asarray(times, "<f4").tobytes()
    o = np.asarray(raw_out, CT[ct]).tobytes()
    pad = (-len(t)) % 4
    blob = t + b"\0" * pad + o
    j = {
        "asset": {"version": "2.0", "extras": {"keep": [1, 2, 3]}},
        "nodes": [
            {"name": "joint", "extras": {"x": 1}},
            {"name": "other", "translation": [1, 2, 3]},
        ],
        "animations": [
            {
                "name": "take",
                "samplers": [{"input": 0, "output": 1, "interpolation": interp}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}],
                "extras": {"unknown": True},
            }
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": len(times),
                "type": "SCALAR",
                "min": [float(np.nanmin(np.float32(times)))],
                "max": [float(np.nanmax(np.float32(times)))],
            },
            {
                "bufferView": 1,
                "componentType": ct,
                "normalized": ct != 5126,
                "count": len(raw_out),
                "type": "VEC4",
            },
        ],
        "bufferViews": [
            {"buffer": 0, "byteLength": len(t)},
            {"buffer": 0, "byteOffset": len(t) + pad, "byteLength": len(o)},
        ],
        "buffers": [{"byteLength": len(blob), "uri": name + ".bin"}],
        "unknownTopLevel": {"kept": "yes"},
    }
    if ct == 5126:
        del j["accessors"][1]["normalized"]
    if extra:
        extra(j)
    (tmp / (name + ".bin")).write_bytes(blob)
    p = tmp / (name + ".gltf")
    p.write_text(json.dumps(j, indent=1))
    return p


NORM_KEYS = {
    5120: [[0, 0, 0, 127], [-128, 0, 0, 0], [90, 0, 0, 90], [0, -90, 0, 90]],
    5121: [[0, 0, 0, 255], [180, 0, 0, 180], [0, 255, 0, 0], [0, 0, 180, 180]],
    5122: [[0, 0, 0, 32767], [-32768, 0, 0, 0], [23170, 0, 0, 23170], [0, -23170, 0, 23170]],
    5123: [[0, 0, 0, 65535], [46341, 0, 0, 46341], [0, 65535, 0, 0], [0, 0, 46341, 46341]],
}


@pytest.mark.parametrize("ct", sorted(NORM_KEYS))
def test_normalized_rotation_files_decode_and_encode_per_the_table(tmp_path, ct):
    raw = np.array(NORM_KEYS[ct])
    p = make_gltf(tmp_path, f"n{ct}", [0, 1, 2, 3], raw, ct)
    doc = sio.read(p)
    (tr,) = doc.tracks
    f = spec_decode(raw, ct)
    np.testing.assert_allclose(tr.rotations, f / np.linalg.norm(f, axis=1)[:, None], atol=1e-15)
    # change the keys: the output keeps its componentType and follows the float-to-int table
    q = slerp.from_axis_angle([0, 0, 1], np.radians([0, 30, 60, 90]))
    if ct in (5121, 5123):
        q = np.abs(q)  # unsigned: representable
    doc.tracks[0] = tr.with_keys(tr.times, q)
    out = tmp_path / "out.gltf"
    sio.write(out, doc)
    j, bufs = raw_gltf(out)
    acc = j["accessors"][j["animations"][0]["samplers"][0]["output"]]
    assert acc["componentType"] == ct and acc["normalized"] is True
    stored = raw_accessor(j, bufs, j["animations"][0]["samplers"][0]["output"])
    k = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}[ct]
    np.testing.assert_array_equal(stored.astype(np.int64), round_half_away(q * k).astype(np.int64))
    back = sio.read(out).tracks[0]
    assert np.max(slerp.angle_between(back.rotations, q)) < 4.0 / k


def test_unsigned_normalized_falls_back_to_float_for_negative_components(tmp_path):
    p = make_gltf(tmp_path, "u", [0, 1, 2, 3], np.array(NORM_KEYS[5121]), 5121)
    doc = sio.read(p)
    q = slerp.from_axis_angle([0, 0, 1], np.radians([0, -30, -60, -90]))  # z < 0
    doc.tracks[0] = doc.tracks[0].with_keys(doc.tracks[0].times, q)
    sio.write(tmp_path / "o.gltf", doc)
    back = sio.read(tmp_path / "o.gltf").tracks[0]
    assert np.max(slerp.angle_between(back.rotations, q)) < 1e-6


# --- cubic splines ----------


def hermite_by_hand(t, times, a, v, b):
    """glTF Appendix C, one query at a time, written out independently."""
    out = []
    for x in np.atleast_1d(t):
        k = min(max(np.searchsorted(times, x, side="right") - 1, 0), len(times) - 2)
        x = min(max(x, times[0]), times[-1])
        td = times[k + 1] - times[k]
        s = (x - times[k]) / td
        p = (
            (2 * s**3 - 3 * s**2 + 1) * v[k]
            + td * (s**3 - 2 * s**2 + s) * b[k]
            + (-2 * s**3 + 3 * s**2) * v[k + 1]
            + td * (s**3 - s**2) * a[k + 1]
        )
        out.append(p / np.linalg.norm(p))
    return np.array(out)


def test_cubicspline_file_evaluates_the_spec_formula():
    (tr,) = sio.read(DATA / "blender_io_roundtrip/01_cs_rotate.gltf").tracks
    assert tr.method == "cubicspline" and tr.in_tangents.shape == (3, 4)
    track = tr.to_track()
    assert isinstance(track, slerp.Track) and track.method == "cubicspline"
    t = np.linspace(-0.5, 2.5, 301)
    want = hermite_by_hand(t, tr.times, tr.in_tangents, tr.rotations, tr.out_tangents)
    np.testing.assert_allclose(track(t), want, atol=1e-14)
    np.testing.assert_array_equal(track(tr.times), tr.rotations)  # keys exactly


def test_cubicspline_angular_velocity_matches_finite_differences():
    rng = np.random.default_rng(5)
    v = slerp.normalize(rng.normal(size=(5, 4)))
    v = slerp.unflip(v)
    a, b = 0.3 * rng.normal(size=(5, 4)), 0.3 * rng.normal(size=(5, 4))
    tr = slerp.Track(
        [0, 0.5, 1.5, 2, 3], v, "cubicspline", extrapolate="clamp", in_tangents=a, out_tangents=b
    )
    t = np.linspace(0.05, 2.95, 37)
    t = t[np.min(np.abs(t[:, None] - np.array([0, 0.5, 1.5, 2, 3])), axis=1) > 1e-3]
    h = 1e-6
    dq = (tr(t + h) - tr(t - h)) / (2 * h)
    q = tr(t)
    # ω = 2 q̇ q*, Hamilton product written out (dq is not unit, so no library product)
    x1, y1, z1, w1 = dq.T
    x2, y2, z2, w2 = (q * [-1, -1, -1, 1]).T
    w_fd = 2 * np.stack(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=1,
    )
    np.testing.assert_allclose(tr.angular_velocity(t), w_fd, atol=1e-6)
    al_fd = (tr.angular_velocity(t + h) - tr.angular_velocity(t - h)) / (2 * h)
    np.testing.assert_allclose(tr.angular_acceleration(t), al_fd, atol=1e-4)


def test_cubicspline_round_trip_keeps_tangents(tmp_path):
    src = DATA / "blender_io_roundtrip/01_cs_rotate.gltf"
    doc = sio.read(src)
    tr = doc.tracks[0]
    doc.tracks[0] = tr.with_keys(
        tr.times + 0.5, tr.rotations, in_tangents=tr.in_tangents * 0.5, out_tangents=tr.out_tangents
    )
    sio.write(tmp_path / "cs.gltf", doc)
    back = sio.read(tmp_path / "cs.gltf").tracks[0]
    assert back.method == "cubicspline"
    np.testing.assert_allclose(back.times, tr.times + 0.5, rtol=1e-7)
    np.testing.assert_allclose(back.in_tangents, tr.in_tangents * 0.5, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(back.out_tangents, tr.out_tangents, rtol=1e-7, atol=1e-7)


# --- round trips ----------


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_unchanged_round_trip_is_byte_identical(tmp_path, name):
    src = DATA / name
    doc = sio.read(src)
    out = tmp_path / src.name
    written = sio.write(out, doc)
    assert out.read_bytes() == src.read_bytes()
    j0, b0 = raw_gltf(src)
    j1, b1 = raw_gltf(out)
    assert j1 == j0 and b1 == b0
    assert len(written) == 1 + sum(
        1 for b in j0.get("buffers", []) if "uri" in b and not b["uri"].startswith("data:")
    )


def test_unchanged_round_trip_in_the_same_folder_renames_only_the_buffer(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    for f in ("03_animated_cube.gltf", "03_animated_cube.bin"):
        (d / f).write_bytes((DATA / "blender_io_roundtrip" / f).read_bytes())
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    doc = sio.read(d / "03_animated_cube.gltf")
    sio.write(d / "copy.gltf", doc)
    for name, data in before.items():  # the input and its .bin are untouched
        assert (d / name).read_bytes() == data
    j0, b0 = raw_gltf(d / "03_animated_cube.gltf")
    j1, b1 = raw_gltf(d / "copy.gltf")
    assert j1["buffers"][0]["uri"] == "copy.bin"
    j1["buffers"][0]["uri"] = j0["buffers"][0]["uri"]
    assert j1 == j0 and b1 == b0


@pytest.mark.parametrize("name", ["khronos/Fox.glb", "khronos/RiggedFigure.glb"])
def test_glb_to_gltf_to_glb_keeps_json_and_bytes(tmp_path, name):
    src = DATA / name
    sio.write(tmp_path / "a.gltf", sio.read(src))
    sio.write(tmp_path / "b.glb", sio.read(tmp_path / "a.gltf"))
    j0, b0 = raw_gltf(src)
    ja, ba = raw_gltf(tmp_path / "a.gltf")
    assert ja["buffers"][0]["uri"] == "a.bin" and ba == b0
    jb, bb = raw_gltf(tmp_path / "b.glb")
    assert jb == j0 and bb == b0


def accessor_sites(j):
    """Every accessor reference outside the animations, by JSON path."""
    out = {}
    for mi, m in enumerate(j.get("meshes", [])):
        for pi, p in enumerate(m["primitives"]):
            for k, v in p["attributes"].items():
                out[f"meshes[{mi}].primitives[{pi}].attributes.{k}"] = v
            if "indices" in p:
                out[f"meshes[{mi}].primitives[{pi}].indices"] = p["indices"]
            for ti, tg in enumerate(p.get("targets", [])):
                for k, v in tg.items():
                    out[f"meshes[{mi}].primitives[{pi}].targets[{ti}].{k}"] = v
    for si, s in enumerate(j.get("skins", [])):
        if "inverseBindMatrices" in s:
            out[f"skins[{si}]"] = s["inverseBindMatrices"]
    return out


def strip(acc):
    a = dict(acc)
    a.pop("bufferView", None)
    a.pop("byteOffset", None)
    return a


@pytest.mark.parametrize(
    "name, pick",
    [
        ("khronos/Fox.glb", "Walk/b_Spine01_02"),
        ("khronos/RiggedFigure.glb", "arm_joint_L_1"),
        ("blender_io_roundtrip/03_skinned_cylinder.gltf", "Joint_Two"),
        ("khronos/SimpleSkin.gltf", None),
    ],
)
def test_changing_one_track_keeps_everything_else(tmp_path, name, pick):
    src = DATA / name
    doc = sio.read(src)
    tr = doc.track(pick) if pick else doc.tracks[0]
    # a new key sequence: other times and other rotations
    t = np.linspace(tr.times[0], tr.times[-1], 7)
    q = slerp.from_axis_angle([0.0, 1.0, 0.0], np.linspace(0, 1.5, 7))
    doc.replace(tr, tr.with_keys(t, q))
    out = tmp_path / ("out" + src.suffix)
    sio.write(out, doc)
    j0, b0 = raw_gltf(src)
    j1, b1 = raw_gltf(out)
    # the JSON outside the animation data is equal
    for k in set(j0) | set(j1):
        if k not in ("accessors", "bufferViews", "buffers", "animations", "meshes", "skins"):
            assert j1.get(k) == j0.get(k), k
    # meshes and skins: equal once the accessor indices are mapped; accessor bytes equal
    s0, s1 = accessor_sites(j0), accessor_sites(j1)
    assert s0.keys() == s1.keys()
    for site in s0:
        a0, a1 = j0["accessors"][s0[site]], j1["accessors"][s1[site]]
        assert strip(a0) == strip(a1), site
        assert accessor_bytes(j0, b0, s0[site]) == accessor_bytes(j1, b1, s1[site]), site
    m0 = copy.deepcopy(j0.get("meshes"))
    m1 = copy.deepcopy(j1.get("meshes"))
    for mm in (m0, m1):
        for m in mm or []:
            for p in m["primitives"]:
                p["attributes"] = sorted(p["attributes"])
                p.pop("indices", None)
                p.pop("targets", None)
    assert m0 == m1
    # images embedded in buffer views keep their bytes
    for i0, i1 in zip(j0.get("images", []), j1.get("images", [])):
        assert i0.keys() == i1.keys()
        if "bufferView" in i0:
            v0, v1 = j0["bufferViews"][i0["bufferView"]], j1["bufferViews"][i1["bufferView"]]
            d0 = b0[v0["buffer"]][v0.get("byteOffset", 0) :][: v0["byteLength"]]
            d1 = b1[v1["buffer"]][v1.get("byteOffset", 0) :][: v1["byteLength"]]
            assert d0 == d1
    # every other channel: same target, same sampler settings, same data bytes
    ai_c, ci_c = tr.origin.animation, tr.origin.channel
    assert len(j0["animations"]) == len(j1["animations"])
    for ai, (a0, a1) in enumerate(zip(j0["animations"], j1["animations"])):
        assert [c["target"] for c in a0["channels"]] == [c["target"] for c in a1["channels"]]
        for ci, (ch0, ch1) in enumerate(zip(a0["channels"], a1["channels"])):
            if (ai, ci) == (ai_c, ci_c):
                continue
            s0_, s1_ = a0["samplers"][ch0["sampler"]], a1["samplers"][ch1["sampler"]]
            assert s0_.get("interpolation") == s1_.get("interpolation")
            for k in ("input", "output"):
                assert strip(j0["accessors"][s0_[k]]) == strip(j1["accessors"][s1_[k]])
                assert accessor_bytes(j0, b0, s0_[k]) == accessor_bytes(j1, b1, s1_[k])
    # the changed track reads back as written (float32 storage)
    back = sio.read(out).track(tr.name)
    np.testing.assert_allclose(back.times, t, rtol=1e-7)
    assert np.max(slerp.angle_between(back.rotations, q)) < 1e-6
    # the buffers change by the new keys less the old ones: nothing stale is left, not even
    # inside a buffer view shared with other accessors (Fox packs all its outputs in one)
    old_bytes = sum(len(b) for b in b0)
    new_bytes = sum(len(b) for b in b1)
    delta = 16 * 7 - 16 * len(tr) + (4 * 7 if len(tr) != 7 else 0)
    assert old_bytes + delta - 64 <= new_bytes <= old_bytes + delta + 64


def test_unknown_extensions_keep_all_old_data(tmp_path):
    def ext(j):
        j["extensionsUsed"] = ["VENDOR_mystery"]
        j["nodes"][1]["extensions"] = {"VENDOR_mystery": {"accessor": 1}}

    p = make_gltf(tmp_path, "x", [0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]], 5126, extra=ext)
    doc = sio.read(p)
    doc.tracks[0] = doc.tracks[0].with_keys([0, 2], [[0, 0, 0, 1.0], [1, 0, 0, 0]])
    sio.write(tmp_path / "o.gltf", doc)
    j, bufs = raw_gltf(tmp_path / "o.gltf")
    j0, b0 = raw_gltf(p)
    # the old accessors survive at their indices (an unknown extension might refer to them)
    for i in range(2):
        assert j["accessors"][i] == j0["accessors"][i]
        assert accessor_bytes(j, bufs, i) == accessor_bytes(j0, b0, i)
    assert j["nodes"] == j0["nodes"] and j["unknownTopLevel"] == {"kept": "yes"}
    assert j["animations"][0]["extras"] == {"unknown": True}
    assert sio.read(tmp_path / "o.gltf").tracks[0].times.tolist() == [0, 2]


def test_step_track_writes_step(tmp_path):
    p = make_gltf(tmp_path, "s", [0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]], 5126, interp="STEP")
    doc = sio.read(p)
    assert doc.tracks[0].method == "step"
    doc.tracks[0] = doc.tracks[0].with_keys([0, 1, 2], [[0, 0, 0, 1.0], [0, 0, 1, 0], [1, 0, 0, 0]])
    sio.write(tmp_path / "o.glb", doc)
    back = sio.read(tmp_path / "o.glb")
    assert back.tracks[0].method == "step" and len(back.tracks[0]) == 3
    j, _ = raw_gltf(tmp_path / "o.glb")
    assert j["animations"][0]["samplers"][0]["interpolation"] == "STEP"


def test_methods_without_a_gltf_form_are_refused(tmp_path):
    doc = sio.read(DATA / "khronos/BoxAnimated.glb")
    tr = doc.tracks[0]
    doc.tracks[0] = tr.with_keys(tr.times, tr.rotations, "squad")
    with pytest.raises(sio.FormatError, match="squad"):
        sio.write(tmp_path / "o.glb", doc)
    assert not list(tmp_path.iterdir())


def test_tracks_from_another_format_make_a_new_gltf(tmp_path):
    q = slerp.from_axis_angle([0, 0, 1], np.radians([0, 45, 90]))
    tracks = [
        sio.RotationTrack("a", [0, 1, 2], q),
        sio.RotationTrack("b", [0, 0.5, 1], q[::-1], method="step"),
    ]
    for ext in ("gltf", "glb"):
        sio.write(tmp_path / f"new.{ext}", tracks)
        back = sio.read(tmp_path / f"new.{ext}")
        assert [t.name for t in back.tracks] == ["a", "b"]
        assert [t.method for t in back.tracks] == ["slerp", "step"]
        np.testing.assert_allclose(back.tracks[1].rotations, q[::-1], atol=1e-7)
    j, _ = raw_gltf(tmp_path / "new.gltf")
    assert j["buffers"][0]["uri"] == "new.bin"
    assert [n["name"] for n in j["nodes"]] == ["a", "b"]


# --- bad files ----------


def one_line_error(path, *words):
    with pytest.raises(sio.FormatError) as ei:
        sio.read(path)
    msg = str(ei.value)
    assert "\n" not in msg and str(path) in msg
    for w in words:
        assert w in msg, msg
    return msg


def test_truncated_glb(tmp_path):
    data = (DATA / "khronos/BoxAnimated.glb").read_bytes()
    p = tmp_path / "t.glb"
    p.write_bytes(data[: len(data) - 100])
    one_line_error(p, f"header says {len(data)} bytes", f"has {len(data) - 100}", "truncated")
    p.write_bytes(data[:7])
    one_line_error(p, "12-byte header")


def test_truncated_buffer_file(tmp_path):
    p = make_gltf(tmp_path, "tb", [0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]], 5126)
    b = tmp_path / "tb.bin"
    b.write_bytes(b.read_bytes()[:20])
    one_line_error(p, "buffers[0]", "holds 20 bytes", "byteLength says 40", "truncated")


def test_truncated_json(tmp_path):
    p = tmp_path / "j.gltf"
    p.write_text((DATA / "khronos/AnimatedTriangle.gltf").read_text()[:300])
    one_line_error(p, "invalid JSON", "line")


def test_accessor_out_of_range(tmp_path):
    def bad(j):
        j["accessors"][1]["count"] = 3  # 3 VEC4 in a 32-byte view

    p = make_gltf(tmp_path, "r", [0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]], 5126, extra=bad)
    one_line_error(p, "accessors[1]", "bufferView 1", "out of range")

    def bad_view(j):
        j["bufferViews"][1]["byteLength"] = 400

    p = make_gltf(tmp_path, "v", [0, 1], [[0, 0, 0, 1], [0, 0, 1, 0]], 5126, extra=bad_view)
    one_line_error(p, "bufferViews[1]", "outside buffer 0")


def test_wrong_counts(tmp_path):
    p = make_gltf(tmp_path, "c", [0, 1, 2], [[0, 0, 0, 1], [0, 0, 1, 0]], 5126)
    j = json.loads(p.read_text())
    j["accessors"][1]["count"] = 2
    j["accessors"][0]["max"] = [2.0]
    p.write_text(json.dumps(j))
    # 3 times, 2 keys: the bin has room for 3 times
    one_line_error(p, "output accessor 1 has 2 elements", "need 3")


def test_nan_and_non_increasing_and_min_max(tmp_path):
    p = make_gltf(tmp_path, "n", [0, 1], [[0, 0, 0, 1], [0, np.nan, 1, 0]], 5126)
    one_line_error(p, "key 1", "not finite")
    p = make_gltf(tmp_path, "d", [0, 2, 1], [[0, 0, 0, 1]] * 3, 5126)
    one_line_error(p, "strictly increase", "time 2 (1) <= time 1 (2)")
    p = make_gltf(tmp_path, "nan_t", [0, np.nan], [[0, 0, 0, 1]] * 2, 5126)
    one_line_error(p, "time 1", "not finite")

    def lie(j):
        j["accessors"][0]["max"] = [0.5]

    p = make_gltf(tmp_path, "mm", [0, 1], [[0, 0, 0, 1]] * 2, 5126, extra=lie)
    one_line_error(p, "time 1 (1) is outside its max 0.5")


def test_unknown_format_and_missing_file(tmp_path):
    with pytest.raises(sio.FormatError, match="extension '.fbx'"):
        sio.read(tmp_path / "x.fbx")
    with pytest.raises(OSError):
        sio.read(tmp_path / "missing.glb")
    p = tmp_path / "x.dat"
    p.write_bytes((DATA / "khronos/BoxAnimated.glb").read_bytes())
    assert len(sio.read(p, format="glb").tracks) == 1


def test_sparse_accessors_are_applied(tmp_path):
    p = make_gltf(tmp_path, "sp", [0, 1, 2], [[0, 0, 0, 1]] * 3, 5126)
    # keys 0..2 are the identity in the buffer; a sparse substitution replaces key 1
    blob = (tmp_path / "sp.bin").read_bytes()
    extra = np.array([1], "<u2").tobytes() + b"\0\0" + np.array([0, 0, 1, 0], "<f4").tobytes()
    (tmp_path / "sp.bin").write_bytes(blob + extra)
    j = json.loads(p.read_text())
    j["buffers"][0]["byteLength"] = len(blob) + len(extra)
    j["bufferViews"] += [
        {"buffer": 0, "byteOffset": len(blob), "byteLength": 2},
        {"buffer": 0, "byteOffset": len(blob) + 4, "byteLength": 16},
    ]
    j["accessors"][1]["sparse"] = {
        "count": 1,
        "indices": {"bufferView": 2, "componentType": 5123},
        "values": {"bufferView": 3},
    }
    p.write_text(json.dumps(j))
    (tr,) = sio.read(p).tracks
    np.testing.assert_array_equal(tr.rotations, [[0, 0, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]])
    j["accessors"][1]["sparse"]["indices"]["componentType"] = 5126
    p.write_text(json.dumps(j))
    one_line_error(p, "sparse", "unsigned integer")
