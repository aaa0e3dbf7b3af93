"""Storage chosen per channel for bytes (issue 27, slerp.keyframes.storage): dense low-bit
samples on one shared time accessor where they cost fewer bytes than sparse keys, the bound
held on the file read back (re-measured here at every frame, at random tolerances), the
files valid, every dense channel's key times the frames themselves (a frame never moves)."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
import slerp.io as sio
from gltf_validator import assert_valid
from slerp.clip import Channel, Clip
from slerp.keyframes import storage
from slerp.keyframes.world import measure_clip, scale_clip, simplify_clip

DATA = Path(__file__).resolve().parent / "data"
FREEBVH = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"


def _json(p: Path) -> dict:
    data = p.read_bytes()
    n = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20 : 20 + n])


def _error_cm(doc: sio.Document, out: Path) -> float:
    ref = scale_clip(doc.clips[0], 0.01)
    back = sio.read(out).clips[0]
    frames = np.arange(len(doc.tracks[0].times)) * float(doc.frame_time)
    return float(measure_clip(ref, back, frames).max()) * 100


def _dense_inputs(j: dict, frames: int) -> list[int]:
    """The sampler inputs that hold every frame."""
    return sorted(
        {
            s["input"]
            for a in j["animations"]
            for s in a["samplers"]
            if j["accessors"][s["input"]]["count"] == frames
        }
    )


@pytest.fixture(scope="module")
def doc() -> sio.Document:
    return sio.read(FREEBVH)


@settings(max_examples=6, deadline=None)
@given(st.floats(0.02, 0.3), st.sampled_from([None, "meshopt"]))
def test_dense_storage_holds_the_bound_on_the_file_read_back(tmp_path_factory, tol_cm, comp):
    doc = sio.read(FREEBVH)
    tmp = tmp_path_factory.mktemp("dense")
    kw = {"compress": comp} if comp else {"quantize": "int16"}
    out = tmp / "d.glb"
    res = slerp.keyframes.simplify_clips_to(out, doc, f"{tol_cm}cm", **kw)
    sparse = slerp.keyframes.simplify_clips_to(tmp / "s.glb", doc, f"{tol_cm}cm", dense=False, **kw)
    assert _error_cm(doc, out) <= tol_cm * (1 + 1e-9)
    # never more bytes than sparse keys alone, within what the estimate leaves out (JSON)
    assert res.bytes_after <= sparse.bytes_after + 200
    frames = len(doc.tracks[0].times)
    j = _json(out)
    ins = _dense_inputs(j, frames)
    assert len(ins) <= 1  # one shared grid accessor at most
    if ins:  # a frame never moves: the grid's times are the frames' own, as float32
        want = (np.arange(frames) * float(doc.frame_time)).astype(np.float32)
        for t in sio.read(out).tracks:
            if len(t.times) == frames:
                np.testing.assert_array_equal(np.asarray(t.times, dtype=np.float32), want)


def test_tight_tolerance_stores_channels_densely_with_fewer_bytes(tmp_path, doc):
    """At 0.05 cm, meshopt: some channels dense at fewer than 16 bits, one time accessor for
    them, fewer bytes than sparse keys; valid; the bound held; dense keys on the frames."""
    out, sp = tmp_path / "d.glb", tmp_path / "s.glb"
    res = slerp.keyframes.simplify_clips_to(out, doc, "0.05cm", compress="meshopt")
    ref = slerp.keyframes.simplify_clips_to(sp, doc, "0.05cm", compress="meshopt", dense=False)
    assert_valid([out])
    assert res.bytes_after < ref.bytes_after
    assert _error_cm(doc, out) <= 0.05 * (1 + 1e-9)
    frames = len(doc.tracks[0].times)
    j = _json(out)
    assert len(_dense_inputs(j, frames)) == 1
    back = sio.read(out)
    dense = [t for t in back.tracks if len(t.times) == frames]
    assert dense
    # a frame never moves: each dense key time is its frame's time as float32
    want = (np.arange(frames) * float(doc.frame_time)).astype(np.float32)
    for t in dense:
        np.testing.assert_array_equal(np.asarray(t.times, dtype=np.float32), want)
    rows = [c for c in res.clips[0].channels if c.keys_after == frames and c.path == "rotation"]
    assert len(rows) == len(dense)


def test_choose_measures_the_dense_channels_on_the_whole_skeleton():
    """The dense channels chosen, alone (the others exact), keep every joint within share ×
    its tolerance; float32 storage never chooses dense samples."""
    sk = slerp.Skeleton(
        ["a", "b", "c"], [-1, 0, 1], translations=[[0, 0, 0], [0.3, 0, 0], [0.3, 0, 0]]
    )
    t = np.arange(600) / 120.0
    rng = np.random.default_rng(5)
    q = slerp.from_axis_angle([0, 0, 1], 0.8 * np.sin(3 * t) + 0.002 * rng.standard_normal(len(t)))
    clip = Clip(sk, rotations={n: Channel(t, q) for n in "abc"})
    new, res = simplify_clip(clip, "0.5mm", quantize="meshopt:16")
    tols = np.full(3, 0.0005)

    def measure(x):
        return measure_clip(clip, x, t)

    want = storage.choose(clip, new, t, tols, measure, compress="meshopt", bits=16, quantize=None)
    assert want  # noisy keys: dense samples pay
    parts = {n: Channel(t, storage._meshopt(q, int(o.split(":")[1]))[0]) for n, o in want.items()}
    alone = Clip(sk, rotations={n: parts.get(n, Channel(t, q)) for n in "abc"})
    assert measure(alone).max() <= 0.5 * 0.0005
    # and the simplifier keeps them at every frame, the bound held
    new2, res2 = simplify_clip(clip, "0.5mm", quantize="meshopt:16", dense_channels=want)
    assert res2.max_error <= 0.0005
    for n in want:
        assert len(new2.channel(n, "rotation").times) == len(t)
    assert storage.choose(clip, new, t, tols, measure, compress=None, bits=16, quantize=None) == {}
