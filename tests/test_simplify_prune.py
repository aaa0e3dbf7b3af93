"""Key removal after the FK rounds (``prune``) and the glTF writer's pooled buffer views
(issue 14: fewer keys and fewer bytes). The bound is measured by the test's own FK
(:mod:`test_simplify_world`'s), independent of the library's."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

import slerp
import slerp.io as sio
from gltf_validator import assert_valid
from slerp.keyframes import simplify_clips_to
from test_simplify_world import CMU, CMU_UNIT, FOX, FREEBVH, _error, _frames


@pytest.fixture(scope="module")
def cmu():
    return sio.read(CMU).clips[0]


@pytest.fixture(scope="module")
def freebvh():
    return sio.read(FREEBVH).clips[0]


def _glb_json(path):
    b = path.read_bytes()
    n = struct.unpack("<I", b[12:16])[0]
    return json.loads(b[20 : 20 + n])


def _both(clip, tol, unit, **kw):
    out = {}
    for prune in (False, True):
        new, res = slerp.simplify_clip(clip, tol, metres_per_unit=unit, prune=prune, **kw)
        err = _error(clip, new, _frames(clip), unit=unit)
        assert err.max() <= tol + 1e-9, (prune, err.max(), tol)
        np.testing.assert_allclose(res.max_error, err.max(), rtol=1e-6, atol=1e-12)
        out[prune] = res
    return out


def test_prune_cmu_1cm_fewer_keys_within_the_bound(cmu):
    res = _both(cmu, 0.01, CMU_UNIT)
    before, plain = res[False].keys("rotation")
    _, pruned = res[True].keys("rotation")
    assert pruned < plain
    assert pruned <= 0.10 * before  # the target: <= 10% of the rotation keys
    assert res[True].keys_after < res[False].keys_after


@pytest.mark.parametrize("tol", [0.002, 0.01])
def test_prune_freebvh_with_translations(freebvh, tol):
    res = _both(freebvh, tol, 0.01, quantize="int16")
    assert res[True].keys_after < res[False].keys_after
    tb, ta = res[True].keys("translation")
    assert 0 < ta < tb  # translations reduced (and pruned) under the same bound


def test_prune_int16_glb_validates_and_reads_back(tmp_path, cmu):
    doc = sio.read(CMU)
    out = tmp_path / "cmu.glb"
    r = simplify_clips_to(out, doc, 0.01, quantize="int16", bvh_unit=CMU_UNIT)
    assert_valid([out])
    back = sio.read(out).clips[0]
    err = _error(cmu, back, _frames(cmu), unit=CMU_UNIT, unit_b=1.0, own=False)
    assert err.max() <= 0.01 + 1e-9
    # the library measures at the glTF's float32 key times, the test at the BVH's own (23 s
    # long: float32 times are 2 µs apart there): within a micrometre
    np.testing.assert_allclose(err.max(), r.max_error, atol=1e-6)
    assert r.bytes_after <= 110_000  # the target for this file
    # rotations as stored are their own storage's fixed points: int16, or int8 where the
    # channel's rounding allows (storage.choose_bits: each channel its own depth)
    kinds = set()
    for (joint, path), ch in back.channels.items():
        if path == "rotation":
            v = np.ascontiguousarray(ch.values, dtype=np.float64)
            kind = r.clips[0].channel_storage.get(joint, "int16")
            kinds.add(kind)
            np.testing.assert_allclose(slerp._core.quantize_rotations(v, kind), v, atol=1e-7)
    assert kinds <= {"int8", "int16"} and "int16" in kinds
    # every new key-time array in one buffer view, every new output in one
    j = _glb_json(out)
    assert len(j["bufferViews"]) == 2
    for a in j["accessors"]:
        size = {5120: 1, 5122: 2, 5126: 4}[a["componentType"]]
        assert a.get("byteOffset", 0) % 4 == 0 and a.get("byteOffset", 0) % size == 0


def test_pooled_views_keep_fox_untouched_data(tmp_path):
    doc = sio.read(FOX)
    out = tmp_path / "fox.glb"
    simplify_clips_to(out, doc, 0.02, quantize="int16")
    assert_valid([out])
    src, new = sio.read(FOX), sio.read(out)
    js, jn = _glb_json(FOX), _glb_json(out)
    assert js["meshes"] == jn["meshes"] and js["images"] == jn["images"]

    def data(doc_, j, i):
        a = j["accessors"][i]
        v = j["bufferViews"][a["bufferView"]]
        off = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        return doc_.source.buffer(v["buffer"])[off : off + v["byteLength"] - a.get("byteOffset", 0)]

    used = set()
    for m in js["meshes"]:
        for p in m["primitives"]:
            used.update(p["attributes"].values())
            if "indices" in p:
                used.add(p["indices"])
    for i in sorted(used):
        a = js["accessors"][i]
        size = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}[a["componentType"]]
        n = a["count"] * size * {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[a["type"]]
        assert data(src, js, i)[:n] == data(new, jn, i)[:n], i
    # images are kept byte for byte
    for k, im in enumerate(js["images"]):
        vs, vn = js["bufferViews"][im["bufferView"]], jn["bufferViews"][im["bufferView"]]
        bs = src.source.buffer(0)[vs.get("byteOffset", 0) :][: vs["byteLength"]]
        bn = new.source.buffer(0)[vn.get("byteOffset", 0) :][: vn["byteLength"]]
        assert bs == bn, k


def test_pooled_views_round_trip_a_second_edit(tmp_path, freebvh):
    # a file written with pooled views, edited again: the views lose some accessors and are
    # trimmed; what is read back is what was written
    doc = sio.read(FREEBVH)
    a = tmp_path / "a.glb"
    res = simplify_clips_to(a, doc, "1cm", bvh_unit="cm", quantize="int16")
    first = sio.read(a)
    clip = first.clips[0]
    b = tmp_path / "b.glb"
    edited = clip.resample(fps=10)
    sio.write(b, sio.with_clips(first, [edited]))
    assert_valid([a, b])
    back = sio.read(b).clips[0]
    ts = np.linspace(0.0, float(_frames(clip)[-1]), 50)
    # the file's storage is kept for the edited channels: within one step of each channel's
    # own (int16, or int8 where the simplifier chose it)
    got, want = back.sample(ts).rotations, edited.sample(ts).rotations
    step = np.array(
        [
            1 / 127 if res.clips[0].channel_storage.get(n) == "int8" else 1 / 32767
            for n in clip.skeleton.names
        ]
    )
    assert (np.abs(got - want) <= step[None, :, None] + 1e-12).all()
