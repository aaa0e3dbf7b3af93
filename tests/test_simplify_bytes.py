"""Bytes where they are (issue 27, round 2): the dense storage choice explicit and reported
(never a silent fallback), the quaternion filter's bits per clip, translations on the
exponential filter's grid, constant channels folded into a BVH-made glTF's nodes, shortest
float32 accessor bounds; each with its bound held on the file read back (re-measured here
at every frame), the files valid."""

from __future__ import annotations

import json
import struct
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
from slerp.clip import Channel, Clip
from slerp.errors import InvalidArgumentError
from slerp.io import _gltf_meshopt
from slerp.io._gltf_write import short32
from slerp.keyframes import storage
from slerp.keyframes.world import measure_clip, scale_clip

DATA = Path(__file__).resolve().parent / "data"
FREEBVH = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"


def _json(p: Path) -> dict:
    data = p.read_bytes()
    n = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20 : 20 + n])


def _error(doc: sio.Document, out: Path) -> np.ndarray:
    """Per frame and joint, metres: the file read back against the BVH (cm units)."""
    ref = scale_clip(doc.clips[0], 0.01)
    back = sio.read(out).clips[0]
    frames = np.arange(len(doc.tracks[0].times)) * float(doc.frame_time)
    return measure_clip(ref, back, frames)


@pytest.fixture(scope="module")
def doc() -> sio.Document:
    return sio.read(FREEBVH)


# -- the dense choice, explicit ----------------------------------------------------------


def _clip() -> tuple[Clip, np.ndarray]:
    sk = slerp.Skeleton(
        ["a", "b", "c"], [-1, 0, 1], translations=[[0, 0, 0], [0.3, 0, 0], [0.3, 0, 0]]
    )
    t = np.arange(600) / 120.0
    rng = np.random.default_rng(5)
    q = slerp.from_axis_angle([0, 0, 1], 0.8 * np.sin(3 * t) + 0.002 * rng.standard_normal(len(t)))
    return Clip(sk, rotations={n: Channel(t, q) for n in "abc"}), t


def _densify(rerun):
    clip, t = _clip()
    new, _ = slerp.simplify_clip(clip, "0.5mm", quantize="meshopt:16")
    return storage.densify(
        clip,
        new,
        t,
        np.full(3, 0.0005),
        lambda x: measure_clip(clip, x, t),
        rerun,
        compress="meshopt",
        bits=16,
        quantize=None,
    )


def test_densify_retries_with_more_bits_and_says_so_when_it_gives_up():
    """A rerun that cannot hold the bound around the dense channels halves the share (more
    bits) and tries again; after DENSE_TRIES the choice says it abandoned dense storage and
    why, with the simplifier's own message: never a silent fallback."""
    seen = []

    def never(want):
        seen.append(dict(want))
        raise InvalidArgumentError("joint 'c' stays 0.001 m off")

    new, res, choice = _densify(never)
    assert new is None and res is None and choice.dense == {}
    assert choice.abandoned is not None
    assert "could not hold the bound" in choice.abandoned and "joint 'c'" in choice.abandoned
    assert choice.describe().startswith("dense storage abandoned: ")
    # each retry asked for at least as many bits per channel, at half the share
    assert 1 <= len(seen) <= storage.DENSE_TRIES
    bits = [{n: int(q.split(":")[1]) for n, q in w.items()} for w in seen]
    for a, b in zip(bits, bits[1:]):
        assert all(b[n] >= a[n] for n in b if n in a)
    assert choice.share <= storage.DENSE_SHARE / 2 ** (len(seen) - 1)


def test_densify_takes_the_rerun_that_holds_and_reports_the_channels_and_bits():
    clip, t = _clip()
    calls = []

    def second(want):
        calls.append(want)
        if len(calls) == 1:
            raise InvalidArgumentError("too little left")
        return slerp.simplify_clip(clip, "0.5mm", quantize="meshopt:16", dense_channels=want)

    new, res, choice = _densify(second)
    assert len(calls) == 2 and choice.tries == 2
    assert new is not None and res.max_error <= 0.0005
    assert choice.dense == calls[1] and choice.abandoned is None
    assert choice.dense_bytes < choice.sparse_bytes
    assert sum(choice.bits().values()) == len(choice.dense)
    assert "rotation channels dense" in choice.describe()
    assert choice.as_dict()["dense_channels"] == choice.dense


def test_cli_reports_each_clips_storage(tmp_path):
    out = tmp_path / "o.glb"
    r = CliRunner().invoke(
        main,
        ["simplify", str(FREEBVH), "-o", str(out), "--tolerance", "0.05cm"]
        + ["--compress", "meshopt"],
    )
    assert r.exit_code == 0, r.output
    assert "storage: " in r.output and "rotation channels dense (meshopt:" in r.output
    assert "sparse keys stored as: meshopt:" in r.output
    r = CliRunner().invoke(
        main,
        [
            "simplify",
            str(FREEBVH),
            "-o",
            str(tmp_path / "j.glb"),
            "--tolerance",
            "0.05cm",
            "--compress",
            "meshopt",
            "--json",
        ],
    )
    assert r.exit_code == 0, r.output
    c = json.loads(r.output)["clips"][0]
    assert c["storage"]["dense_channels"] and c["storage"]["abandoned"] is None
    assert c["quantize"].startswith("meshopt:")
    assert set(c["channel_storage"].values()) <= {f"meshopt:{b}" for b in storage.MESHOPT_BITS}


# -- the filter's bits per clip ----------------------------------------------------------


@settings(max_examples=5, deadline=None)
@given(st.floats(0.05, 3.0), st.sampled_from(["meshopt", "int16"]))
def test_choose_bits_rounding_alone_spends_at_most_a_third(doc, tol_cm, kind):
    """Each channel's own depth: the rotations rounded so (every channel at its own),
    nothing else changed, keep every joint within a third of its tolerance; no channel
    above the fewest uniform depth that does; and at a loose tolerance some channels take
    fewer bits than others (mixed depths: the next test)."""
    ref = scale_clip(doc.clips[0], 0.01)
    t = np.arange(len(doc.tracks[0].times)) * float(doc.frame_time)
    tols = np.full(len(ref.skeleton), tol_cm / 100)
    kw = {"compress": "meshopt"} if kind == "meshopt" else {"compress": None, "quantize": "int16"}
    per = storage.choose_bits(ref, tols, t, shell=0.03, **kw)
    moving = [n for (n, p), c in ref.channels.items() if p == "rotation" and len(c.times) > 1]
    assert set(per) == set(moving)

    def rounding(of):
        rot = {
            n: Channel(c.times, _core.quantize_rotations(np.asarray(c.values), of(n)))
            if n in per
            else c
            for (n, p), c in ref.channels.items()
            if p == "rotation"
        }
        tr = {n: c for (n, p), c in ref.channels.items() if p == "translation"}
        return measure_clip(ref, Clip(ref.skeleton, rot, tr), t, shell="3cm").max()

    limit = storage.BITS_SHARE * tol_cm / 100
    assert rounding(per.get) <= limit * (1 + 1e-9)
    options = (
        [f"meshopt:{b}" for b in sorted(storage.MESHOPT_BITS) if b >= storage.SPARSE_MIN_BITS]
        if kind == "meshopt"
        else ["int8", "int16"]
    )
    uniform = next(
        (k for k, o in enumerate(options[:-1]) if rounding(lambda n, o=o: o) <= limit),
        len(options) - 1,
    )
    assert max(options.index(o) for o in per.values()) <= uniform


def test_choose_bits_mixes_depths_at_a_loose_tolerance(doc):
    ref = scale_clip(doc.clips[0], 0.01)
    t = np.arange(len(doc.tracks[0].times)) * float(doc.frame_time)
    per = storage.choose_bits(ref, np.full(len(ref.skeleton), 0.01), t, shell=0.03)
    assert len(set(per.values())) >= 2, per
    plain = storage.choose_bits(
        ref, np.full(len(ref.skeleton), 0.01), t, shell=0.03, compress=None, quantize="int16"
    )
    assert "int8" in plain.values()
    tols = np.full(len(ref.skeleton), 0.01)
    assert storage.choose_bits(ref, tols, t, shell=0.03, compress=None) == {}  # float32


# -- translations through the exponential filter ------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    st.integers(-30, 10),
    st.lists(st.integers(-(2**22), 2**22), min_size=3, max_size=48).map(
        lambda v: v[: len(v) // 3 * 3]
    ),
)
def test_exponential_stream_decodes_to_exactly_the_values(e, ints):
    """meshoptimizer's own decoder (the core's) gives back every float32 bit for bit."""
    v = (np.array(ints, dtype=np.float64) * 2.0**e).astype(np.float32).reshape(-1, 3)
    w = _gltf_meshopt.exponential_stream(v)
    assert w is not None
    enc = _core.meshopt_encode(np.ascontiguousarray(w, dtype="<u4").tobytes(), 12, 0)
    assert enc[0] == 0xA0
    dec = np.frombuffer(_core.meshopt_decode(enc, len(v), 12, "ATTRIBUTES", "EXPONENTIAL"), "<f4")
    np.testing.assert_array_equal(dec.reshape(-1, 3), v)


def test_exponential_stream_refuses_what_it_cannot_hold_exactly():
    full = np.array([[1.0 + 2.0**-23, 0, 0], [3.0, 0, 0]], dtype=np.float32)  # 24-bit mantissa
    assert _gltf_meshopt.exponential_stream(full) is None
    assert _gltf_meshopt.exponential_stream(np.array([[np.nan, 0, 0]], np.float32)) is None


@settings(max_examples=4, deadline=None)
@given(st.floats(0.05, 2.0))
def test_meshopt_translations_on_the_grid_hold_the_bound(tmp_path_factory, doc, tol_cm):
    out = tmp_path_factory.mktemp("tr") / "t.glb"
    res = slerp.keyframes.simplify_clips_to(out, doc, f"{tol_cm}cm", compress="meshopt")
    assert _error(doc, out).max() <= tol_cm / 100 * (1 + 1e-9)
    assert res.max_error <= tol_cm / 100 * (1 + 1e-9)
    j = _json(out)
    filters = {
        v["extensions"]["EXT_meshopt_compression"].get("filter", "NONE")
        for v in j["bufferViews"]
        if v["extensions"]["EXT_meshopt_compression"]["byteStride"] == 12
    }
    assert filters == {"EXPONENTIAL"}
    # the values read back are multiples of the grid chosen for this tolerance
    ref = scale_clip(doc.clips[0], 0.01)
    e, allow = storage.translation_grid(ref, np.full(len(ref.skeleton), tol_cm / 100))
    assert e is not None and allow.max() <= storage.TRANSLATION_SHARE * tol_cm / 100
    for (_, p), c in sio.read(out).clips[0].channels.items():
        if p == "translation":
            m = np.asarray(c.values) / 2.0**e
            np.testing.assert_array_equal(m, np.round(m))


# -- constants into the nodes, shortest bounds ----------------------------------------------


def test_constant_channels_fold_into_a_bvh_made_glb(tmp_path, doc):
    """test_freebvh at 1 cm: its constant channels are in no animation, their nodes hold
    the value, fewer bytes than with the channels, the bound held, valid."""
    out = tmp_path / "f.glb"
    res = slerp.keyframes.simplify_clips_to(out, doc, "1cm", quantize="int16")
    j = _json(out)
    animated = {(c["target"]["node"], c["target"]["path"]) for c in j["animations"][0]["channels"]}
    back = sio.read(out)
    nodes = back.source.joint_nodes
    gone = [c for c in res.clips[0].channels if c.keys_after == 0 and c.keys_before > 1]
    assert len(gone) >= 20  # test_freebvh: most of its 56 channels hold still at 1 cm
    for c in gone:
        assert (nodes[c.joint], c.path) not in animated
    assert _error(doc, out).max() <= 0.01 * (1 + 1e-9)
    assert_valid([out])
    # shortest float32 bounds: every time accessor's max reads back as its float32
    for s in j["animations"][0]["samplers"]:
        acc = j["accessors"][s["input"]]
        t = back.source.accessor_raw(s["input"], "test")[0]
        assert np.float32(acc["max"][0]) == np.float32(t.max())
        assert len(repr(acc["max"][0])) <= 12


def test_fold_leaves_a_glb_input_alone(tmp_path, doc):
    """A glTF input (its nodes its own) keeps its constant channels as channels."""
    first = tmp_path / "a.glb"
    sio.write(first, doc)
    again = tmp_path / "b.glb"
    before = len(_json(first)["animations"][0]["channels"])
    glb = sio.read(first)
    res = slerp.keyframes.simplify_clips_to(again, glb, "1cm", quantize="int16")
    held = sum(1 for c in res.clips[0].channels if c.keys_after == 0)
    assert len(_json(again)["animations"][0]["channels"]) == before - held
    j = _json(again)
    assert j["nodes"] == _json(first)["nodes"]


@given(st.floats(-1e6, 1e6, width=32))
def test_short32_reads_back_as_the_same_float32(x):
    assert np.float32(short32(np.float32(x))) == np.float32(x)


def test_no_fold_keeps_the_constant_channels(tmp_path, doc):
    a, b = tmp_path / "a.glb", tmp_path / "b.glb"
    folded = slerp.keyframes.simplify_clips_to(a, doc, "1cm", quantize="int16")
    kept = slerp.keyframes.simplify_clips_to(b, doc, "1cm", quantize="int16", fold=False)
    na = len(_json(a)["animations"][0]["channels"])
    nb = len(_json(b)["animations"][0]["channels"])
    assert nb > na and kept.bytes_after > folded.bytes_after
    assert _error(doc, b).max() <= 0.01 * (1 + 1e-9)
    r = CliRunner().invoke(
        main,
        ["simplify", str(FREEBVH), "-o", str(tmp_path / "c.glb"), "--tolerance", "1cm"]
        + ["--quantize", "int16", "--no-fold"],
    )
    assert r.exit_code == 0, r.output
    assert len(_json(tmp_path / "c.glb")["animations"][0]["channels"]) == nb
