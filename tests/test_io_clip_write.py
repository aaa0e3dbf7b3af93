"""Writing whole clips back into files: :func:`slerp.io.with_clips` and the glTF writer's
translation / scale channels (issue 13)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import slerp
import slerp.io as sio
from test_io_gltf import raw_accessor, raw_gltf

DATA = Path(__file__).resolve().parent / "data"
GLTF = DATA / "gltf"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
MOCAPBANK = DATA / "bvh" / "bvh_python_tests" / "test_mocapbank.bvh"
WITH_VECTORS = ["khronos/BoxAnimated.glb", "khronos/RiggedFigure.glb", "khronos/Fox.glb"]


def _remake(clip, channels):
    """A clip of ``clip``'s skeleton and name with the given {(joint, path): channel}."""
    by = {p: {} for p in ("rotation", "translation", "scale")}
    for (joint, path), ch in channels.items():
        by[path][joint] = ch
    return slerp.Clip(clip.skeleton, by["rotation"], by["translation"], by["scale"], name=clip.name)


def _f32(t):
    return np.float32(t).astype(np.float64)


def _assert_clips_equal(got, want, ts, *, rot_atol=1e-7, size=1.0):
    """The two clips sampled at ``ts``: the same poses up to float32 storage."""
    assert sorted(got.channels) == sorted(want.channels)
    a, b = got.sample(ts), want.sample(ts)
    # the joints by name (a file's skeleton is its animated nodes, their ancestors and skins)
    idx = [got.skeleton.index(n) for n in want.skeleton.names]
    a = slerp.Pose(a.rotations[:, idx], a.translations[:, idx], a.scales[:, idx])
    d = np.abs(np.sum(a.rotations * b.rotations, axis=-1))  # q and -q are one rotation
    assert np.all(1 - d <= rot_atol), float((1 - d).max())
    np.testing.assert_allclose(a.translations, b.translations, rtol=0, atol=1e-6 * size)
    np.testing.assert_allclose(a.scales, b.scales, rtol=0, atol=1e-6)


def _size(doc):
    """The skeleton's size: the extent of its world positions over its first clip."""
    clip = doc.clips[0]
    _, pos = slerp.forward_kinematics(doc.skeleton, clip.sample(np.linspace(0, clip.end, 50)))
    return max(float(np.ptp(pos.reshape(-1, 3), axis=0).max()), 1e-9)


def _sampler_accessors(j, ai):
    a = j["animations"][ai]
    return {(s["input"], s["output"]) for s in a["samplers"]}


# --- with_clips: round trips ----------------------------------------------------------------


@pytest.mark.parametrize("name", WITH_VECTORS)
def test_resampled_clips_round_trip(tmp_path, name):
    from gltf_validator import assert_valid

    doc = sio.read(GLTF / name)
    clips = [c.resample(fps=30) for c in doc.clips]
    new = sio.with_clips(doc, clips)
    assert new is not doc and doc.clips[0].channels.keys() == clips[0].channels.keys()
    out = tmp_path / Path(name).name
    sio.write(out, new)
    back = sio.read(out)
    assert [c.name for c in back.clips] == [c.name for c in clips]
    size = _size(doc)
    for got, want in zip(back.clips, clips):
        ts = _f32(want.channel(*next(iter(want.channels))).times)
        _assert_clips_equal(got, want, ts, size=size)
        # every key time of every channel (float32) is exactly the one resampled grid
        for ch in got.channels.values():
            np.testing.assert_array_equal(ch.times, ts)
    assert_valid([out])


@pytest.mark.parametrize("name", WITH_VECTORS)
def test_every_channel_of_a_resampled_clip_shares_one_time_accessor(tmp_path, name):
    doc = sio.read(GLTF / name)
    sio.write(tmp_path / "o.glb", sio.with_clips(doc, [c.resample(fps=24) for c in doc.clips]))
    j, bufs = raw_gltf(tmp_path / "o.glb")
    inputs = [{s["input"] for s in a["samplers"]} for a in j["animations"]]
    assert all(len(i) == 1 for i in inputs), inputs
    # clips of different durations keep different time accessors, equal grids share one
    grids = {raw_accessor(j, bufs, next(iter(i))).tobytes() for i in inputs}
    assert len(grids) == len({next(iter(i)) for i in inputs})


def test_the_same_clips_write_the_input_byte_for_byte(tmp_path):
    for name in [*WITH_VECTORS, "blender_io_roundtrip/03_skinned_cylinder.gltf"]:
        doc = sio.read(GLTF / name)
        new = sio.with_clips(doc, doc.clips)
        assert all(a is b for a, b in zip(new.tracks, doc.tracks))
        assert all(not v.changed for v in new.vectors)
        out = tmp_path / Path(name).name
        sio.write(out, new)
        assert out.read_bytes() == (GLTF / name).read_bytes(), name


def test_one_changed_clip_keeps_the_other_clips_and_data_byte_equal(tmp_path):
    from gltf_validator import assert_valid

    src = GLTF / "khronos" / "Fox.glb"
    fox = sio.read(src)
    walk = fox.clips[1]
    assert walk.name == "Walk"
    out = tmp_path / "fox.glb"
    sio.write(out, sio.with_clips(fox, [walk.resample(fps=60)]))
    j0, b0 = raw_gltf(src)
    j1, b1 = raw_gltf(out)
    for key in ("nodes", "meshes", "skins", "materials", "scenes", "images", "textures"):
        assert j1.get(key) == j0.get(key), key
    for ai in (0, 2):  # Survey and Run: same JSON, same accessor bytes
        assert j1["animations"][ai] == j0["animations"][ai] or all(
            raw_accessor(j1, b1, s1[k]).tobytes() == raw_accessor(j0, b0, s0[k]).tobytes()
            for s0, s1 in zip(j0["animations"][ai]["samplers"], j1["animations"][ai]["samplers"])
            for k in ("input", "output")
        )
        for s0, s1 in zip(j0["animations"][ai]["samplers"], j1["animations"][ai]["samplers"]):
            for k in ("input", "output"):
                assert (
                    raw_accessor(j1, b1, s1[k]).tobytes() == raw_accessor(j0, b0, s0[k]).tobytes()
                )
    # the mesh's accessors (positions, joints, weights, indices) are the same bytes
    for p0, p1 in zip(j0["meshes"][0]["primitives"], j1["meshes"][0]["primitives"]):
        for k in p0["attributes"]:
            assert (
                raw_accessor(j1, b1, p1["attributes"][k]).tobytes()
                == raw_accessor(j0, b0, p0["attributes"][k]).tobytes()
            )
    ibm0 = raw_accessor(j0, b0, j0["skins"][0]["inverseBindMatrices"])
    np.testing.assert_array_equal(raw_accessor(j1, b1, j1["skins"][0]["inverseBindMatrices"]), ibm0)
    assert_valid([out])


def test_one_changed_channel_keeps_the_clips_other_channels(tmp_path):
    from gltf_validator import assert_valid

    src = GLTF / "khronos" / "RiggedFigure.glb"
    doc = sio.read(src)
    (clip,) = doc.clips
    chans = dict(clip.channels)
    key = next(k for k in chans if k[1] == "translation")
    old = chans[key]
    chans[key] = slerp.Channel(old.times, old.values + [0.0, 0.5, 0.0], "step")
    out = tmp_path / "o.glb"
    sio.write(out, sio.with_clips(doc, [_remake(clip, chans)]))
    j0, b0 = raw_gltf(src)
    j1, b1 = raw_gltf(out)
    a0, a1 = j0["animations"][0], j1["animations"][0]
    node = doc.source.joint_nodes[key[0]]
    for c0, c1 in zip(a0["channels"], a1["channels"]):
        assert c0["target"] == c1["target"]
        s0, s1 = a0["samplers"][c0["sampler"]], a1["samplers"][c1["sampler"]]
        if c0["target"] == {"node": node, "path": "translation"}:
            assert s1["interpolation"] == "STEP"
            v = raw_accessor(j1, b1, s1["output"])
            np.testing.assert_array_equal(v, np.float32(old.values + [0.0, 0.5, 0.0]))
            continue
        assert s0.get("interpolation") == s1.get("interpolation")
        for k in ("input", "output"):
            assert raw_accessor(j1, b1, s1[k]).tobytes() == raw_accessor(j0, b0, s0[k]).tobytes()
    back = sio.read(out).clips[0]
    _assert_clips_equal(back, _remake(clip, chans), np.linspace(0, clip.end, 23))
    assert_valid([out])


def test_cubicspline_and_step_channels_of_every_path(tmp_path):
    from gltf_validator import assert_valid

    doc = sio.read(GLTF / "khronos" / "BoxAnimated.glb")
    (clip,) = doc.clips
    chans = dict(clip.channels)
    rng = np.random.default_rng(5)
    t = np.array([0.0, 0.7, 1.5, 3.0])
    (rj,) = [j for j, p in chans if p == "rotation"]
    (tj,) = [j for j, p in chans if p == "translation"]
    q = slerp.from_axis_angle([0, 1, 0], [0.0, 1.0, 2.0, 3.0])
    chans[(rj, "rotation")] = slerp.Channel(
        t,
        q,
        "cubicspline",
        in_tangents=rng.normal(size=(4, 4)) * 0.1,
        out_tangents=rng.normal(size=(4, 4)) * 0.1,
    )
    chans[(tj, "translation")] = slerp.Channel(
        t,
        rng.normal(size=(4, 3)),
        "cubicspline",
        in_tangents=rng.normal(size=(4, 3)),
        out_tangents=rng.normal(size=(4, 3)),
    )
    chans[(tj, "scale")] = slerp.Channel(t[:3], 1 + rng.random((3, 3)), "step")  # added
    new = _remake(clip, chans)
    out = tmp_path / "box.gltf"
    sio.write(out, sio.with_clips(doc, [new]))
    back = sio.read(out)
    ts = np.linspace(0, 3.2, 41)
    _assert_clips_equal(back.clips[0], new, ts, rot_atol=1e-6, size=10.0)
    got = back.clips[0].channel(tj, "translation")
    assert got.interpolation == "cubicspline"
    np.testing.assert_allclose(got.in_tangents, chans[(tj, "translation")].in_tangents, atol=1e-6)
    assert back.clips[0].channel(tj, "scale").interpolation == "step"
    assert_valid([out])


def test_added_and_dropped_channels(tmp_path):
    from gltf_validator import assert_valid

    src = GLTF / "khronos" / "RiggedFigure.glb"
    doc = sio.read(src)
    (clip,) = doc.clips
    chans = dict(clip.channels)
    gone = [k for k in chans if k[1] == "scale"][:2] + [k for k in chans if k[1] == "rotation"][:1]
    for k in gone:
        del chans[k]
    turn = slerp.Channel([0.0, 1.0], slerp.from_axis_angle([1, 0, 0], [0, 1]))
    nodes = doc.source.json["nodes"]
    node_of = doc.source.joint_nodes
    free = [n for n in clip.skeleton.names if (n, "rotation") not in clip.channels]
    with_matrix = next(n for n in free if "matrix" in nodes[node_of[n]])
    with pytest.raises(slerp.InvalidArgumentError, match=f"{with_matrix}.*matrix"):
        sio.with_clips(doc, [_remake(clip, {**chans, (with_matrix, "rotation"): turn})])
    free = next(n for n in free if "matrix" not in nodes[node_of[n]])
    chans[(free, "rotation")] = turn
    new = _remake(clip, chans)
    out = tmp_path / "o.glb"
    edited = sio.with_clips(doc, [new])
    assert len(edited.dropped_channels) == 3
    sio.write(out, edited)
    back = sio.read(out)
    assert sorted(back.clips[0].channels) == sorted(chans)
    _assert_clips_equal(back.clips[0], new, np.linspace(0, clip.end, 17), size=_size(doc))
    j0, _ = raw_gltf(src)
    j1, _ = raw_gltf(out)
    assert len(j1["animations"][0]["channels"]) == len(j0["animations"][0]["channels"]) - 2
    assert len(j1["accessors"]) < len(j0["accessors"]) + 2  # dropped outputs are removed
    assert_valid([out])


def test_channels_of_a_csv_document(tmp_path):
    t = sio.RotationTrack("hip", [0.0, 1.0], slerp.from_axis_angle([0, 0, 1], [0, 1]))
    doc = sio.Document([t], format="csv")
    (clip,) = doc.clips
    chans = {("hip", "rotation"): clip.channel("hip", "rotation")}
    chans[("hip", "translation")] = slerp.Channel([0.0, 1.0], [[0, 0, 0], [1, 0, 0]])
    with pytest.warns(sio.FormatWarning, match="translation of joint 'hip' is dropped"):
        new = sio.with_clips(doc, [_remake(clip, chans).resample(fps=4)])
    assert len(new.tracks[0]) == 5 and new.tracks[0].name == "hip"
    assert sio.dumps(new, "csv").count(b"\n") == 6


# --- with_clips: quantize ---------------------------------------------------------------------


@pytest.mark.parametrize("quantize, ct, div", [("int16", 5122, 32767), ("int8", 5120, 127)])
def test_quantize_reads_back_within_its_rounding(tmp_path, quantize, ct, div):
    from gltf_validator import assert_valid

    doc = sio.read(GLTF / "khronos" / "Fox.glb")
    clips = [c.resample(fps=30) for c in doc.clips]
    out = tmp_path / "q.glb"
    sio.write(out, sio.with_clips(doc, clips, quantize=quantize))
    j, bufs = raw_gltf(out)
    back = sio.read(out)
    rot = [t for t in back.tracks]
    assert rot and all(t.storage.component_type == ct and t.storage.normalized for t in rot)
    for a in j["animations"]:
        for c in a["channels"]:
            acc = j["accessors"][a["samplers"][c["sampler"]]["output"]]
            if c["target"]["path"] == "rotation":
                assert (acc["componentType"], acc.get("normalized")) == (ct, True)
            else:
                assert acc["componentType"] == 5126
    # |decoded − given| ≤ 0.5/div per component, normalised on read: ≤ 1.5/div
    tol = 1.5 / div + 1e-12
    for got, want in zip(back.clips, clips):
        for (joint, path), ch in want.channels.items():
            g = got.channel(joint, path)
            if path == "rotation":
                assert np.abs(g.values - ch.values).max() <= tol
    assert_valid([out])
    # the file's own storage again: quantize=None keeps int16 for an unchanged re-write
    again = tmp_path / "again.glb"
    sio.write(again, sio.with_clips(back, back.clips))
    assert again.read_bytes() == out.read_bytes()


def test_quantize_names_come_from_options():
    assert slerp.options.QUANTIZE == ("int16", "int8")
    doc = sio.read(GLTF / "khronos" / "BoxAnimated.glb")
    with pytest.raises(slerp.InvalidArgumentError, match="quantize.*'int16', 'int8'"):
        sio.with_clips(doc, doc.clips, quantize="int12")


def test_quantize_warns_when_cubic_tangents_cannot_be_stored(tmp_path):
    doc = sio.read(GLTF / "khronos" / "BoxAnimated.glb")
    (clip,) = doc.clips
    chans = dict(clip.channels)
    (rj,) = [j for j, p in chans if p == "rotation"]
    q = slerp.from_axis_angle([0, 1, 0], [0.0, 1.0])
    big = np.full((2, 4), 3.0)
    chans[(rj, "rotation")] = slerp.Channel(
        [0.0, 1.0], q, "cubicspline", in_tangents=big, out_tangents=big
    )
    new = sio.with_clips(doc, [_remake(clip, chans)], quantize="int16")
    with pytest.warns(sio.FormatWarning, match="tangents leave.*written as FLOAT"):
        sio.write(tmp_path / "o.glb", new)
    assert sio.read(tmp_path / "o.glb").tracks[0].storage.component_type == 5126


# --- with_clips: errors -----------------------------------------------------------------------


def test_with_clips_refuses_what_it_cannot_do():
    fox = sio.read(GLTF / "khronos" / "Fox.glb")
    walk = fox.clips[1]
    other = slerp.Clip(walk.skeleton, name="Jump")
    with pytest.raises(slerp.InvalidArgumentError, match=r"no clip named 'Jump'.*'Survey'"):
        sio.with_clips(fox, [other])
    with pytest.raises(slerp.InvalidArgumentError, match="two clips are named 'Walk'"):
        sio.with_clips(fox, [walk, walk])
    with pytest.raises(TypeError, match=r"clips\[0\] must be a slerp.Clip"):
        sio.with_clips(fox, ["Walk"])
    with pytest.raises(TypeError, match="doc must be"):
        sio.with_clips(fox.tracks, [walk])
    sk = walk.skeleton
    moved = slerp.Skeleton(
        sk.names,
        sk.parents,
        translations=sk.translations * 2,
        rotations=sk.rotations,
        scales=sk.scales,
    )
    with pytest.raises(slerp.InvalidArgumentError, match="another skeleton"):
        sio.with_clips(fox, [slerp.Clip(moved, name="Walk")])
    # a clip that is one Clip, not a list, is fine
    assert sio.with_clips(fox, walk).tracks[0] is fox.tracks[0]


def test_an_animation_left_without_channels_is_refused(tmp_path):
    doc = sio.read(GLTF / "khronos" / "BoxAnimated.glb")
    empty = slerp.Clip(doc.clips[0].skeleton, name=doc.clips[0].name)
    with pytest.raises(sio.FormatError, match="no channel left"):
        sio.encode(tmp_path / "o.glb", sio.with_clips(doc, [empty]))


def test_input_document_is_not_changed():
    doc = sio.read(GLTF / "khronos" / "Fox.glb")
    before = [(t.times.copy(), t.rotations.copy(), t.storage, t.origin) for t in doc.tracks]
    sio.with_clips(doc, [c.resample(fps=10) for c in doc.clips], quantize="int8")
    for t, (tt, q, s, o) in zip(doc.tracks, before):
        np.testing.assert_array_equal(t.times, tt)
        np.testing.assert_array_equal(t.rotations, q)
        assert t.storage is s and t.origin is o and not t.changed


# --- BVH documents ----------------------------------------------------------------------------


@pytest.mark.parametrize("bvh", [CMU, MOCAPBANK])
def test_bvh_resampled_clip_writes_bvh_and_gltf(tmp_path, bvh):
    from gltf_validator import assert_valid

    doc = sio.read(bvh)
    clip = doc.clips[0].resample(fps=30)
    new = sio.with_clips(doc, [clip])
    assert new.frame_time == pytest.approx(1 / 30, rel=1e-12)
    sio.write(tmp_path / "o.bvh", new)
    sio.write(tmp_path / "o.glb", new)
    b = sio.read(tmp_path / "o.bvh")
    g = sio.read(tmp_path / "o.glb")
    assert b.frame_time == pytest.approx(1 / 30, rel=1e-9)
    ts = np.arange(len(b.tracks[0])) / 30.0
    assert len(ts) == len(clip.channel(*next(iter(clip.channels))).times)
    sk = doc.skeleton
    want = slerp.forward_kinematics(sk, clip.sample(ts))[1]
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    got_g = slerp.forward_kinematics(g.skeleton, g.clips[0].sample(_f32(ts)))[1] / 0.01
    np.testing.assert_allclose(got_g, want, rtol=0, atol=1e-6 * size)
    # the BVH writes new values with the file's own 4 decimals (of degrees: 1e-6 rad)
    assert b.source.decimals == 4
    got_b = slerp.forward_kinematics(b.skeleton, b.clips[0].sample(ts))[1]
    np.testing.assert_allclose(got_b, want, rtol=0, atol=1e-5 * size)
    assert_valid([tmp_path / "o.glb"])


def test_bvh_clip_must_keep_its_channels_and_warns_what_it_cannot_hold():
    doc = sio.read(CMU)
    (clip,) = doc.clips
    chans = dict(clip.channels)
    root = doc.skeleton.names[0]
    del chans[(root, "translation")]
    with pytest.raises(slerp.InvalidArgumentError, match="translation channel for joint 'Hips'"):
        sio.with_clips(doc, [_remake(clip, chans)])
    chans = dict(clip.channels)
    t = chans[(root, "translation")].times
    chans[("LeftUpLeg", "scale")] = slerp.Channel(t, np.full((len(t), 3), 2.0))
    chans[("LeftUpLeg", "translation")] = slerp.Channel(
        t,
        doc.skeleton.translations[doc.skeleton.index("LeftUpLeg")]
        + np.linspace(0, 1, len(t))[:, None],
    )
    with pytest.warns(sio.FormatWarning) as rec:
        new = sio.with_clips(doc, [_remake(clip, chans)])
    text = " | ".join(str(w.message) for w in rec)
    assert "BVH has no scale: the scale of joint 'LeftUpLeg' is dropped" in text
    assert "no position channels for axis x, y, z" in text and "'LeftUpLeg'" in text
    assert sio.encode("o.bvh", new)[0][1] == CMU.read_bytes()


def test_json_doc_of_with_clips(tmp_path):
    doc = sio.read(CMU)
    new = sio.with_clips(doc, [doc.clips[0].resample(fps=10)])
    with pytest.warns(sio.FormatWarning, match=r"position channels of 1 joint\(s\) \('Hips'\)"):
        sio.write(tmp_path / "o.json", new)
    back = json.loads((tmp_path / "o.json").read_text())
    assert [t["name"] for t in back["tracks"]] == [t.name for t in new.tracks]
    assert all(len(t["times"]) == len(new.tracks[0].times) for t in back["tracks"])


# --- glTF documents into BVH, by clips --------------------------------------------------------


@pytest.mark.parametrize("name", ["khronos/Fox.glb", "khronos/RiggedFigure.glb"])
def test_gltf_resampled_clips_write_bvh(tmp_path, name):
    doc = sio.read(GLTF / name)
    clips = [c.resample(fps=30) for c in doc.clips]
    new = sio.with_clips(doc, clips)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        files = sio.write(tmp_path / "o.bvh", new)
    text = " | ".join(str(w.message) for w in rec)
    assert len(files) == len(clips)
    if len(clips) > 1:
        assert "one per clip" in text
    sk = doc.skeleton
    size = _size(doc)
    for path, clip in zip(files, clips):
        b = sio.read(path)
        assert b.frame_time == pytest.approx(1 / 30, rel=1e-6)
        ts = np.arange(len(b.tracks[0])) * b.frame_time
        # the frames run through the clip's end (one past it when the end is off the grid)
        assert ts[-1] >= clip.end - 1e-6 and ts[-1] - clip.end < 1 / 30
        scaled = [
            n
            for j, n in enumerate(sk.names)
            if np.any(np.abs(clip.sample(ts).scales[:, j] - 1) > 1e-9)
        ]
        if scaled:
            assert "dropped the scales" in text and scaled[0] in text
        names = [n for n in sk.names if not _under(sk, n, scaled)]
        want = slerp.forward_kinematics(sk, clip.sample(ts))[1][:, [sk.index(n) for n in names]]
        got = slerp.forward_kinematics(b.skeleton, b.clips[0].sample(ts))[1]
        got = got[:, [b.skeleton.index(n) for n in names]] * 0.01
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * size)


def _under(sk, name, scaled):
    """Whether joint ``name`` or an ancestor is scaled (BVH has no scale)."""
    j = sk.index(name)
    while j >= 0:
        if sk.names[j] in scaled:
            return True
        j = int(sk.parents[j])
    return False


# --- the command line: resample and convert on whole clips ------------------------------------


def _run(*args, ok=True):
    from click.testing import CliRunner

    from slerp.cli import main

    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    if ok:
        assert res.exit_code == 0, (res.output, res.stderr)
    return res


def _world(doc, clip, ts):
    return slerp.forward_kinematics(doc.skeleton, clip.sample(ts))[1]


def _by_names(doc, clip, ts, names):
    return _world(doc, clip, ts)[:, [doc.skeleton.index(n) for n in names]]


@pytest.mark.parametrize("name", WITH_VECTORS)
def test_cli_resample_keeps_translations_and_scales(tmp_path, name):
    from gltf_validator import assert_valid

    out = tmp_path / "o.glb"
    res = _run("resample", GLTF / name, "-o", out, "--fps", 30, "--json")
    s = json.loads(res.stdout)
    a, b = sio.read(GLTF / name), sio.read(out)
    assert [(v.name, v.path) for v in b.vectors] == [(v.name, v.path) for v in a.vectors]
    assert {(c["name"], c["path"]) for c in s["channels"]} == {(v.name, v.path) for v in a.vectors}
    assert [c["name"] for c in s["clips"]] == [c.name for c in a.clips]
    for c, clip in zip(s["clips"], a.clips):
        for path in ("rotation", "translation", "scale"):
            assert c[path] == sum(1 for _, p in clip.channels if p == path)
    size = _size(a)
    names = list(a.skeleton.names)
    for ca, cb in zip(a.clips, b.clips):
        # at every new key time of every channel: the original clip's FK
        ts = np.unique(np.concatenate([c.times for c in cb.channels.values()]))
        assert len(ts) > len(np.unique(np.concatenate([c.times for c in ca.channels.values()])))
        want = _by_names(a, ca, ts, names)
        got = _by_names(b, cb, ts, names)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * size)
        for (joint, path), ch in cb.channels.items():
            if path != "rotation":
                assert ch.interpolation == (
                    "step" if ca.channel(joint, path).interpolation == "step" else "linear"
                )
    assert_valid([out])


def test_cli_resample_clip_selects_one_clip(tmp_path):
    from gltf_validator import assert_valid

    fox = GLTF / "khronos" / "Fox.glb"
    out = tmp_path / "o.glb"
    s = json.loads(_run("resample", fox, "-o", out, "--fps", 60, "--clip", "Walk", "--json").stdout)
    assert [c["name"] for c in s["clips"]] == ["Walk"]
    assert s["clips"][0]["translation"] == 1 and s["clips"][0]["rotation"] == 20
    j0, b0 = raw_gltf(fox)
    j1, b1 = raw_gltf(out)
    for ai in (0, 2):
        for s0, s1 in zip(j0["animations"][ai]["samplers"], j1["animations"][ai]["samplers"]):
            for k in ("input", "output"):
                assert (
                    raw_accessor(j1, b1, s1[k]).tobytes() == raw_accessor(j0, b0, s0[k]).tobytes()
                )
    walk = sio.read(out).clips[1]
    assert all(len(c.times) > 40 for c in walk.channels.values())
    assert_valid([out])
    res = _run("resample", fox, "-o", out, "--fps", 60, "--clip", "Jump", ok=False)
    assert res.exit_code == 1 and "no clip named 'Jump'" in res.stderr and "'Walk'" in res.stderr


def test_cli_resample_track_selection_still_works(tmp_path):
    from gltf_validator import assert_valid

    fox = GLTF / "khronos" / "Fox.glb"
    out = tmp_path / "o.glb"
    _run("resample", fox, "-o", out, "--fps", 30, "--track", "Walk/b_Hip_01", "-q")
    assert_valid([out])
    a, b = sio.read(fox), sio.read(out)
    for ta, tb in zip([*a.tracks, *a.vectors], [*b.tracks, *b.vectors]):
        if ta.name == "Walk/b_Hip_01":  # its rotation and its translation
            assert len(tb) > len(ta)
        else:
            np.testing.assert_array_equal(ta.times, tb.times)
    res = _run("resample", fox, "-o", out, "--fps", 30, "--track", "nope", ok=False)
    assert res.exit_code == 1 and "no track matches 'nope'" in res.stderr


def test_cli_resample_gltf_clip_to_bvh_and_back(tmp_path):
    from gltf_validator import assert_valid

    fox = GLTF / "khronos" / "Fox.glb"
    _run("resample", fox, "-o", tmp_path / "walk.bvh", "--fps", 30, "--clip", "Walk", "-q")
    a = sio.read(fox)
    walk = a.clips[1]
    b = sio.read(tmp_path / "walk.bvh")
    assert b.frame_time == pytest.approx(1 / 30, rel=1e-6)
    ts = np.arange(len(b.tracks[0])) * b.frame_time
    names = list(a.skeleton.names)
    want = _by_names(a, walk, ts, names)
    size = _size(a)
    np.testing.assert_allclose(_by_names(b, b.clips[0], ts, names) * 0.01, want, atol=1e-6 * size)
    # glTF -> BVH -> glTF: every joint's world position at every frame
    _run("convert", tmp_path / "walk.bvh", "-o", tmp_path / "back.glb", "-q")
    g = sio.read(tmp_path / "back.glb")
    got = _by_names(g, g.clips[0], _f32(ts), names)
    np.testing.assert_allclose(got, _by_names(a, walk, _f32(ts), names), atol=1e-6 * size)
    assert_valid([tmp_path / "back.glb"])


def test_cli_bvh_to_gltf_to_bvh_resampled_keeps_world_positions(tmp_path):
    from gltf_validator import assert_valid

    _run("resample", CMU, "-o", tmp_path / "c.glb", "--fps", 30, "-q")
    _run("convert", tmp_path / "c.glb", "-o", tmp_path / "c.bvh", "-q")
    a = sio.read(CMU)
    g, b = sio.read(tmp_path / "c.glb"), sio.read(tmp_path / "c.bvh")
    ts = np.arange(len(b.tracks[0])) * b.frame_time
    # one frame past the end (22.925 s is off the 30 fps grid), which holds the end pose
    assert b.frame_time == pytest.approx(1 / 30, rel=1e-6)
    assert 0 < ts[-1] - a.clips[0].end < 1 / 30
    names = list(a.skeleton.names)
    want = _by_names(a, a.clips[0], ts, names)
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    got_g = _by_names(g, g.clips[0], _f32(ts), names) / 0.01
    np.testing.assert_allclose(got_g, want, rtol=0, atol=1e-6 * size)
    np.testing.assert_allclose(_by_names(b, b.clips[0], ts, names), want, rtol=0, atol=1e-6 * size)
    assert [j.channels for j in b.source.joints] == [j.channels for j in a.source.joints]
    assert_valid([tmp_path / "c.glb"])


def test_cli_what_a_format_cannot_hold_is_named(tmp_path):
    fox = GLTF / "khronos" / "Fox.glb"
    res = _run("resample", fox, "-o", tmp_path / "w.csv", "--fps", 30, "--clip", "Walk")
    assert "not written: Walk/b_Hip_01 translation" in res.stderr
    assert "Survey/" not in res.stderr
    assert {t.name.split("/")[0] for t in sio.read(tmp_path / "w.csv").tracks} == {"Walk"}
    res = _run("convert", CMU, "-o", tmp_path / "c.json", "--json")
    assert "position channels of 1 joint(s) ('Hips')" in res.stderr
    assert json.loads(res.stdout)["clips"] == [
        {"name": "01_01", "rotation": 31, "translation": 0, "scale": 0}
    ]
    res = _run("convert", MOCAPBANK, "-o", tmp_path / "m.glb", "--json")
    assert json.loads(res.stdout)["clips"][0]["translation"] == 1 and res.stderr == ""
    rig = GLTF / "khronos" / "RiggedFigure.glb"
    res = _run("convert", rig, "-o", tmp_path / "r.bvh")
    assert "dropped the scales of joint" in res.stderr


def test_cli_convert_clip(tmp_path):
    fox = GLTF / "khronos" / "Fox.glb"
    res = _run("convert", fox, "-o", tmp_path / "run.json", "--clip", "Run", "--json")
    s = json.loads(res.stdout)
    assert s["clips"] == [{"name": "Run", "rotation": 20, "translation": 0, "scale": 0}]
    assert {t.animation for t in sio.read(tmp_path / "run.json").tracks} == {"Run"}
    bad = _run("convert", fox, "-o", tmp_path / "x.glb", "--clip", "Run", ok=False)
    assert bad.exit_code == 1 and "--clip with GLB in and out" in bad.stderr
    bad = _run("convert", CMU, "-o", tmp_path / "x.glb", "--clip", "02_02", ok=False)
    assert bad.exit_code == 1 and "no clip named '02_02'; the clips are ['01_01']" in bad.stderr


# --- properties -------------------------------------------------------------------------------


@st.composite
def _channel_edit(draw):
    """Random times, interpolations, keys and tangents for BoxAnimated's two channels."""
    n = draw(st.integers(1, 6))
    steps = draw(st.lists(st.floats(0.05, 2.0), min_size=n, max_size=n))
    t = np.float32(np.cumsum(steps) - steps[0] + draw(st.floats(0.0, 1.0))).astype(np.float64)
    seed = draw(st.integers(0, 2**32 - 1))
    rot = draw(st.sampled_from(["slerp", "step"] + (["cubicspline"] if n > 1 else [])))
    vec = draw(st.sampled_from(["linear", "step"] + (["cubicspline"] if n > 1 else [])))
    return t, seed, rot, vec


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(edit=_channel_edit())
def test_random_channels_round_trip(tmp_path, edit):
    t, seed, rot, vec = edit
    rng = np.random.default_rng(seed)
    src = GLTF / "khronos" / "BoxAnimated.glb"
    doc = sio.read(src)
    (clip,) = doc.clips
    (rj,) = [j for j, p in clip.channels if p == "rotation"]
    (tj,) = [j for j, p in clip.channels if p == "translation"]
    n = len(t)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    tan = {"in_tangents": rng.uniform(-1, 1, (n, 4)), "out_tangents": rng.uniform(-1, 1, (n, 4))}
    vtan = {"in_tangents": rng.normal(size=(n, 3)), "out_tangents": rng.normal(size=(n, 3))}
    chans = {
        (rj, "rotation"): slerp.Channel(t, q, rot, **(tan if rot == "cubicspline" else {})),
        (tj, "translation"): slerp.Channel(
            t, rng.normal(size=(n, 3)) * 3, vec, **(vtan if vec == "cubicspline" else {})
        ),
    }
    out = tmp_path / "o.glb"
    sio.write(out, sio.with_clips(doc, [_remake(clip, chans)]))
    back = sio.read(out).clips[0]
    for key, want in chans.items():
        got = back.channel(*key)
        np.testing.assert_array_equal(got.times, np.float32(want.times))
        assert (got.interpolation or "slerp") == want.interpolation
        np.testing.assert_allclose(got.values, want.values, rtol=0, atol=4e-7 * 3 * 4)
        if want.interpolation == "cubicspline":
            np.testing.assert_allclose(got.in_tangents, want.in_tangents, atol=1e-6)
            np.testing.assert_allclose(got.out_tangents, want.out_tangents, atol=1e-6)
    j0, b0 = raw_gltf(src)
    j1, b1 = raw_gltf(out)
    assert j1["meshes"] == j0["meshes"] and j1["nodes"] == j0["nodes"]
    for k, acc in j0["meshes"][0]["primitives"][0]["attributes"].items():
        a1 = j1["meshes"][0]["primitives"][0]["attributes"][k]
        assert raw_accessor(j1, b1, a1).tobytes() == raw_accessor(j0, b0, acc).tobytes()


def test_bezier_placement_that_a_file_cannot_declare_is_refused():
    doc = sio.read(GLTF / "khronos" / "BoxAnimated.glb")
    (clip,) = doc.clips
    (rj,) = [j for j, p in clip.channels if p == "rotation"]
    q = slerp.from_axis_angle([0, 1, 0], [0.0, 1.0, 2.0])
    tr = slerp.Track([0.0, 1.0, 2.0], q, "bezier", placement="literal")
    with pytest.raises(slerp.InvalidArgumentError, match="placement 'literal'"):
        sio.with_clips(doc, [_remake(clip, {**clip.channels, (rj, "rotation"): tr})])


def test_bvh_quantized_into_gltf(tmp_path):
    from gltf_validator import assert_valid

    doc = sio.read(MOCAPBANK)
    sio.write(tmp_path / "q.glb", sio.with_clips(doc, doc.clips, quantize="int16"))
    g = sio.read(tmp_path / "q.glb")
    assert {t.storage.component_type for t in g.tracks} == {5122}
    ts = np.arange(len(doc.tracks[0])) * doc.frame_time
    want = _world(doc, doc.clips[0], ts) * 0.01
    got = _world(g, g.clips[0], _f32(ts))
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    # int16 keys: at most 1.5/32767 per component (~1e-4 rad per joint, summed down the
    # chain); the file's own 2-decimal degrees are 1e-4 rad too. Measured: 4.5e-5 of the size
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-4 * size)
    assert_valid([tmp_path / "q.glb"])
