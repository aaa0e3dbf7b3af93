"""Writing any clip (issue 25, its I/O part): clips made in code written to every format that
holds them (:func:`slerp.io.from_clips`), refusals naming clip, joint and channel, ``drop=``,
``with_clips(add=True)`` adding animations to an existing glTF byte for byte, the BVH
writer's frame grid (fitted over every key, sampled where there is none), ``--bvh-unit`` on
``slerp resample``.

Round trips are checked by the test's own evaluation: each channel's curve computed here
(slerp, step, glTF's cubic Hermite, linear) at the keys and between them, against the clip
read back from the file."""

from __future__ import annotations

import json
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import slerp
import slerp.io as sio
import slerp.keyframes
from slerp.io import formats

DATA = Path(__file__).resolve().parent / "data"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
CMU_UNIT = 0.05644

SK = slerp.Skeleton(
    ["hip", "knee", "foot"],
    [-1, 0, 1],
    [[0.0, 1.0, 0.0], [0.0, -0.5, 0.0], [0.0, -0.45, 0.1]],
    [[0, 0, 0, 1.0], [0, 0, 0.2588190451025208, 0.9659258262890683], [0, 0, 0, 1.0]],
)


# --- the test's own evaluation of a channel ---------------------------------------------------


def _slerp(a, b, u):
    if np.dot(a, b) < 0:
        b = -b
    om = np.arccos(np.clip(np.dot(a, b), -1, 1))
    if om < 1e-12:
        return a
    return (np.sin((1 - u) * om) * a + np.sin(u * om) * b) / np.sin(om)


def _eval(ch, t, path):
    """The channel's value at time ``t`` (clamped), computed here."""
    times = np.asarray(ch.times)
    vals = np.asarray(ch.values if isinstance(ch, slerp.Channel) else ch.rotations)
    interp = ch.interpolation if isinstance(ch, slerp.Channel) else ch.method
    interp = interp or ("slerp" if path == "rotation" else "linear")
    if t <= times[0]:
        return vals[0]
    if t >= times[-1]:
        return vals[-1]
    k = int(np.searchsorted(times, t, side="right")) - 1
    if t == times[k]:
        return vals[k]
    h = times[k + 1] - times[k]
    u = (t - times[k]) / h
    if interp == "step":
        return vals[k]
    if interp == "cubicspline":  # glTF's Hermite, then (rotations) normalised
        b, a = np.asarray(ch.out_tangents)[k], np.asarray(ch.in_tangents)[k + 1]
        v = (
            (2 * u**3 - 3 * u**2 + 1) * vals[k]
            + (u**3 - 2 * u**2 + u) * h * b
            + (-2 * u**3 + 3 * u**2) * vals[k + 1]
            + (u**3 - u**2) * h * a
        )
        return v / np.linalg.norm(v) if path == "rotation" else v
    if path == "rotation":
        return _slerp(vals[k], vals[k + 1], u)
    return (1 - u) * vals[k] + u * vals[k + 1]


def _probe_times(clip):
    keys = np.unique(np.concatenate([np.asarray(c.times) for c in clip.channels.values()]))
    mids = (keys[:-1] + keys[1:]) / 2
    thirds = keys[:-1] + (keys[1:] - keys[:-1]) / 3
    return np.unique(np.concatenate([keys, mids, thirds]))


def _check_against_own_evaluation(want, got, *, rot, vec, times=None):
    """``got`` (read back) equals ``want``'s channels evaluated here, at its keys and between
    them: rotations within ``rot`` (1 − |dot|), translations and scales within ``vec``."""
    ts = _probe_times(want) if times is None else times
    pose = got.sample(ts)
    worst_r = worst_v = 0.0
    for (joint, path), ch in want.channels.items():
        j = got.skeleton.index(joint)
        for i, t in enumerate(ts):
            mine = _eval(ch, float(t), path)
            if path == "rotation":
                worst_r = max(worst_r, 1 - abs(float(np.dot(mine, pose.rotations[i, j]))))
            else:
                arr = pose.translations if path == "translation" else pose.scales
                worst_v = max(worst_v, float(np.max(np.abs(mine - arr[i, j]))))
    assert worst_r <= rot, worst_r
    assert worst_v <= vec, worst_v


# --- clips made in code ---------------------------------------------------------------------


def _rot_keys(n, seed):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _all_channels_clip(name="walk", seed=1, n=5):
    """Rotation (slerp, step, cubicspline), translation (linear, cubicspline), scale (step):
    every path and glTF method, each on its own keys."""
    rng = np.random.default_rng(seed)
    # times a float32 holds exactly (glTF's time type: a STEP key moved by rounding would
    # jump a hair early or late, which is the time type's, not the writer's)
    t = np.unique(np.sort(rng.uniform(0.05, 2.0, n)).astype(np.float32).astype(np.float64))
    while t.size < n:
        t = np.unique(np.append(t, np.float32(t[-1] + 0.25)))
    t[0] = 0.0
    t2 = np.linspace(0.0, 1.5, n + 2).astype(np.float32).astype(np.float64)
    tan = rng.normal(scale=0.3, size=(n, 4))
    return slerp.Clip(
        SK,
        rotations={
            "hip": slerp.Channel(t, _rot_keys(n, seed), "slerp"),
            "knee": slerp.Channel(
                t2,
                _rot_keys(n + 2, seed + 1),
                "cubicspline",
                in_tangents=rng.normal(scale=0.3, size=(n + 2, 4)),
                out_tangents=rng.normal(scale=0.3, size=(n + 2, 4)),
            ),
            "foot": slerp.Channel(t, _rot_keys(n, seed + 2), "step"),
        },
        translations={
            "hip": slerp.Channel(t2, rng.normal(size=(n + 2, 3)), "linear"),
            "foot": slerp.Channel(
                t,
                rng.normal(size=(n, 3)),
                "cubicspline",
                in_tangents=tan[:, :3],
                out_tangents=-tan[:, 1:],
            ),
        },
        scales={"knee": slerp.Channel(t, rng.uniform(0.5, 1.5, size=(n, 3)), "step")},
        name=name,
    )


def _linear_clip(name="lin", seed=3, fps=30.0, n=7, scale=True):
    """slerp rotations, linear translations (and scales), every channel on one frame grid: what
    a file of samples (BVH, npz, wide CSV) holds as it is."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fps
    rots = {j: slerp.Channel(t, _rot_keys(n, seed + k)) for k, j in enumerate(SK.names)}
    tr = {"hip": slerp.Channel(t, rng.normal(size=(n, 3)), "linear")}
    sc = {"foot": slerp.Channel(t, rng.uniform(0.5, 1.5, (n, 3)), "linear")} if scale else {}
    return slerp.Clip(SK, rots, tr, sc, name=name)


def _read_clip(path, name):
    return next(c for c in sio.read(path).clips if c.name == name)


def test_from_clips_makes_a_document_of_every_channel():
    walk, lin = _all_channels_clip(), _linear_clip()
    doc = sio.from_clips([walk, lin])
    assert doc.format == "clips" and formats.find("clips") is formats.CLIPS
    assert "clips" not in sio.FORMATS  # made in memory: no file is of it
    assert doc.skeleton is SK and doc.animations == ["walk", "lin"]
    for want, got in zip([walk, lin], doc.clips):
        assert got.name == want.name and sorted(got.channels) == sorted(want.channels)
        for key, ch in want.channels.items():
            g = got.channels[key]
            assert np.array_equal(g.times, ch.times) and np.array_equal(g.values, ch.values)
            assert g.interpolation == (ch.interpolation or g.interpolation)


@pytest.mark.parametrize("ext", ["glb", "gltf"])
def test_every_channel_and_method_round_trips_through_gltf_within_float32(tmp_path, ext):
    walk, lin = _all_channels_clip(), _linear_clip()
    (out, *_) = sio.write(tmp_path / f"walk.{ext}", sio.from_clips([walk, lin]))
    back = sio.read(out)
    assert back.animations == ["walk", "lin"]
    for want in (walk, lin):
        got = _read_clip(out, want.name)
        assert sorted(got.channels) == sorted(want.channels)
        for key, ch in want.channels.items():
            default = "slerp" if key[1] == "rotation" else "linear"
            assert got.channels[key].interpolation == (ch.interpolation or default)
        # float32 keys and times: 1 - |dot| within a few float32 ulps, lengths within 1e-6
        _check_against_own_evaluation(want, got, rot=1e-12, vec=2e-6)


def test_json_clip_round_trips_exactly(tmp_path):
    walk, lin = _all_channels_clip(), _linear_clip()
    (out,) = sio.write(tmp_path / "walk.json", sio.from_clips([walk, lin]), format="json-clip")
    for want in (walk, lin):
        got = _read_clip(out, want.name)
        for key, ch in want.channels.items():
            g = got.channels[key]
            assert np.array_equal(g.times, ch.times) and np.array_equal(g.values, ch.values)
            for a in ("in_tangents", "out_tangents"):
                assert np.array_equal(getattr(g, a), getattr(ch, a)) or getattr(ch, a) is None
        _check_against_own_evaluation(want, got, rot=1e-12, vec=1e-12)
    # and the skeleton, rest rotations included
    sk = sio.read(out).skeleton
    assert np.array_equal(sk.rotations, SK.rotations) and list(sk.parents) == [-1, 0, 1]


@pytest.mark.parametrize("fmt", ["npz", "csv-wide"])
def test_sampled_tables_round_trip_exactly(tmp_path, fmt):
    lin = _linear_clip()
    (out,) = sio.write(
        tmp_path / f"lin{formats.extension_of(fmt)}", sio.from_clips(lin), format=fmt
    )
    got = sio.read(out).clips[0]
    # at the frames bit for bit (shortest round-trip decimals / float64 arrays), between them
    # the same slerp / linear curve
    pose, ref = got.sample(_probe_times(lin)), lin.sample(_probe_times(lin))
    idx = [got.skeleton.index(n) for n in SK.names]
    keys = np.isin(_probe_times(lin), lin.channels[("hip", "rotation")].times)
    assert np.array_equal(pose.rotations[keys][:, idx], ref.rotations[keys])
    assert np.array_equal(pose.translations[keys][:, idx], ref.translations[keys])
    assert np.array_equal(pose.scales[keys][:, idx], ref.scales[keys])
    _check_against_own_evaluation(lin, got, rot=1e-12, vec=1e-12)


def test_bvh_round_trip_within_its_decimals(tmp_path):
    lin = _linear_clip(scale=False)
    (out,) = sio.write(tmp_path / "lin.bvh", sio.from_clips(lin), bvh_unit="m")
    doc = sio.read(out)
    assert doc.frame_time == pytest.approx(1 / 30, abs=1e-10)
    got = doc.clips[0]
    assert len(doc.tracks[0].times) == 7
    # 9 decimals of degrees (~2e-11 rad) and of metres; at every frame and between frames
    _check_against_own_evaluation(lin, got, rot=1e-15, vec=1e-8)
    ts = _probe_times(lin)
    _, a = slerp.forward_kinematics(SK, lin.sample(ts))
    _, b = slerp.forward_kinematics(got.skeleton, got.sample(ts))
    idx = [got.skeleton.index(n) for n in SK.names]
    assert np.max(np.abs(np.asarray(b)[:, idx] - np.asarray(a))) < 1e-8


def test_per_track_json_and_csv_hold_rotation_clips(tmp_path):
    walk = _all_channels_clip()
    rot_only = slerp.Clip(
        SK, {j: c for (j, p), c in walk.channels.items() if p == "rotation"}, name="walk"
    )
    (out,) = sio.write(tmp_path / "walk.json", sio.from_clips(rot_only))
    got = sio.read(out).clips[0]
    for (joint, _), ch in rot_only.channels.items():
        g = got.channel(joint, "rotation")
        assert np.array_equal(g.values, ch.values) and g.interpolation == ch.interpolation
    _check_against_own_evaluation(rot_only, got, rot=1e-12, vec=0)
    src = _linear_clip()
    lin = slerp.Clip(SK, {j: src.channels[(j, "rotation")] for j in ("hip", "knee")}, name="lin")
    (out,) = sio.write(tmp_path / "lin.csv", sio.from_clips(lin))
    _check_against_own_evaluation(lin, sio.read(out).clips[0], rot=1e-12, vec=0)


@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 9))
def test_random_clips_round_trip_through_glb_and_json_clip(tmp_path, seed, n):
    walk = _all_channels_clip(seed=seed, n=n)
    doc = sio.from_clips(walk)
    (g,) = sio.write(tmp_path / "r.glb", doc)
    (j,) = sio.write(tmp_path / "r.json", doc, format="json-clip")
    _check_against_own_evaluation(walk, sio.read(g).clips[0], rot=1e-6, vec=5e-6)
    _check_against_own_evaluation(walk, sio.read(j).clips[0], rot=1e-12, vec=1e-12)


# --- refusals --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fmt", "clip", "says"),
    [
        ("csv", "lin", "clip 'lin', joint 'hip', translation channel: csv holds rotation"),
        ("json", "lin", "clip 'lin', joint 'hip', translation channel: json holds rotation"),
        ("bvh", "lin", "clip 'lin', joint 'foot', scale channel: bvh holds rotation, "),
        (
            "npz",
            "walk",
            "clip 'walk', joint 'knee', rotation channel: npz cannot hold "
            "interpolation 'cubicspline'",
        ),
        ("csv-wide", "walk", "clip 'walk', joint 'knee', rotation channel: csv-wide cannot"),
        ("bvh", "walk", "clip 'walk', joint 'knee', rotation channel: bvh cannot hold"),
    ],
)
def test_what_a_format_cannot_hold_is_refused_by_clip_joint_and_channel(tmp_path, fmt, clip, says):
    c = _all_channels_clip() if clip == "walk" else _linear_clip()
    out = tmp_path / f"x{formats.extension_of(fmt)}"
    with pytest.raises(sio.FormatError, match="^" + says.replace("(", r"\(")):
        sio.write(out, sio.from_clips(c), format=fmt)
    assert not list(tmp_path.iterdir())  # nothing written


def test_a_gltf_method_glTF_lacks_is_refused_by_clip_joint_and_channel(tmp_path):
    t = np.array([0.0, 0.5, 1.0, 1.5])
    c = slerp.Clip(SK, {"knee": slerp.Track(t, _rot_keys(4, 0), "squad")}, name="sq")
    with pytest.raises(
        sio.FormatError,
        match="clip 'sq', joint 'knee', rotation channel: glb cannot hold interpolation 'squad'",
    ):
        sio.write(tmp_path / "x.glb", sio.from_clips(c))
    (out,) = sio.write(tmp_path / "x.json", sio.from_clips(c), format="json-clip")
    assert sio.read(out).clips[0].channel("knee", "rotation").interpolation == "squad"


def test_drop_leaves_out_a_path_with_a_true_warning(tmp_path):
    lin = _linear_clip()
    with pytest.warns(sio.FormatWarning, match=r"scales of joint\(s\) foot"):
        (out,) = sio.write(tmp_path / "x.bvh", sio.from_clips(lin), drop=["scale"], bvh_unit="m")
    got = sio.read(out).clips[0]
    assert "scale" not in {p for _, p in got.channels}
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        (out,) = sio.write(tmp_path / "x.csv", sio.from_clips(lin), drop=True)
    said = [str(w.message) for w in rec]
    assert any("dropped the translation channels of 1 joint(s) ('hip')" in m for m in said)
    assert any("dropped the scale channels of 1 joint(s) ('foot')" in m for m in said)
    assert sorted(j for j, _ in sio.read(out).clips[0].channels) == ["foot", "hip", "knee"]
    # a scale of 1 throughout is held by any format: no refusal, no warning
    ones = slerp.Clip(
        SK,
        {"hip": lin.channels[("hip", "rotation")]},
        scales={"foot": ([0.0, 1.0], np.ones((2, 3)))},
        name="ones",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sio.write(tmp_path / "ones.bvh", sio.from_clips(ones))
    with pytest.raises(
        sio.InvalidArgumentError
        if hasattr(sio, "InvalidArgumentError")
        else slerp.errors.InvalidArgumentError,
        match="unknown channel path",
    ):
        sio.write(tmp_path / "y.bvh", sio.from_clips(lin), drop=["weights"])
    with pytest.raises(sio.FormatError, match="drop= applies to a document of clips"):
        sio.write(tmp_path / "y.glb", sio.read(FOX), drop=True)


@pytest.mark.parametrize(
    "call",
    [
        lambda p, c: sio.write(p, c),
        lambda p, c: sio.write(p, [c]),
        lambda p, c: sio.encode(p, c),
        lambda p, c: sio.dumps([c]),
        lambda p, c: sio.with_clips(c, [c]),
        lambda p, c: slerp.keyframes.convert_to(p, c),
        lambda p, c: slerp.keyframes.resample_to(p, c, 30),
        lambda p, c: slerp.keyframes.positions_to(p.with_suffix(".npz"), c),
    ],
)
def test_a_clip_where_a_document_is_expected_names_the_call_to_use(tmp_path, call):
    with pytest.raises(TypeError, match=r"slerp\.io\.from_clips"):
        call(tmp_path / "x.glb", _linear_clip())


def test_from_clips_refuses_what_is_not_one_document():
    lin = _linear_clip()
    with pytest.raises(TypeError, match=r"clips\[1\] must be a slerp.Clip"):
        sio.from_clips([lin, "walk"])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="two clips are named 'lin'"):
        sio.from_clips([lin, lin])
    other = slerp.Skeleton(["hip"], [-1])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="another skeleton"):
        sio.from_clips([lin, slerp.Clip(other, name="b")])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="no clip"):
        sio.from_clips([])


def test_a_document_made_in_code_as_glb_keeps_its_translations(tmp_path):
    """The false "GLB holds rotations only": a Document made in code (format "glb", a
    skeleton, no file) given a clip with with_clips keeps every channel the format holds."""
    doc = sio.Document(tracks=[], format="glb", skeleton=SK)
    lin = _linear_clip(name="")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning at all
        new = sio.with_clips(doc, [lin])
        (out,) = sio.write(tmp_path / "x.glb", new)
    got = sio.read(out).clips[0]
    assert sorted(got.channels) == sorted(lin.channels)
    _check_against_own_evaluation(lin, got, rot=1e-6, vec=2e-6)
    # a format that does not hold them still says so, truly
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        sio.with_clips(sio.Document(tracks=[], format="csv", skeleton=SK), [lin])
    assert sorted(str(w.message) for w in rec) == [
        "clip '': CSV has no scale: the scale of joint 'foot' is dropped",
        "clip '': CSV holds rotation channels only: the translation of joint 'hip' is dropped",
    ]


# --- with_clips(add=True): a new animation in an existing file -------------------------------


def _glb_parts(data: bytes):
    n = struct.unpack_from("<I", data, 12)[0]
    j = json.loads(data[20 : 20 + n])
    off = 20 + n
    blen = struct.unpack_from("<I", data, off)[0]
    return j, data[off + 8 : off + 8 + blen]


def _view_bytes(j, binary, v):
    bv = j["bufferViews"][v]
    o = bv.get("byteOffset", 0)
    return binary[o : o + bv["byteLength"]]


def _fox_with_a_new_clip(tmp_path):
    doc = sio.read(FOX)
    run = next(c for c in doc.clips if c.name == "Run")
    walk = next(c for c in doc.clips if c.name == "Walk")
    # a clip made from the Fox's: Walk at half speed, every channel (rotations, translations)
    chans = {p: {} for p in ("rotation", "translation", "scale")}
    for (j, p), ch in walk.channels.items():
        chans[p][j] = slerp.Channel(ch.times * 2, ch.values, ch.interpolation)
    slow = slerp.Clip(
        walk.skeleton, chans["rotation"], chans["translation"], chans["scale"], name="walk_slow"
    )
    out = tmp_path / "fox_more.glb"
    sio.write(out, sio.with_clips(doc, [slow, run.resample(fps=30)], add=True))
    return doc, slow, out


def test_adding_an_animation_to_fox_keeps_every_other_byte(tmp_path):
    doc, slow, out = _fox_with_a_new_clip(tmp_path)
    j0, b0 = _glb_parts(FOX.read_bytes())
    j1, b1 = _glb_parts(out.read_bytes())
    # every JSON object but the animations / accessors / buffer views / buffer length: equal
    for key in set(j0) | set(j1):
        if key not in ("animations", "accessors", "bufferViews", "buffers"):
            assert j1.get(key) == j0.get(key), key
    for key in ("meshes", "skins", "materials", "textures", "images", "nodes"):
        assert j1[key] == j0[key], key
    # the file's own animations: byte for byte, then the added one (Run: resampled in place)
    assert j1["animations"][:2] == j0["animations"][:2]
    assert [a["name"] for a in j1["animations"]] == ["Survey", "Walk", "Run", "walk_slow"]
    # every old accessor and buffer view (mesh, skin, image and the old animations' data):
    # the same JSON and the same bytes; added ones after them
    run_acc = {x for s in j0["animations"][2]["samplers"] for x in (s["input"], s["output"])}
    run_views = {j0["accessors"][a]["bufferView"] for a in run_acc}
    keep_views = [v for v in range(len(j0["bufferViews"])) if v not in run_views]
    for v in keep_views:
        assert _view_bytes(j1, b1, v) == _view_bytes(j0, b0, v), v
    for a, acc in enumerate(j0["accessors"]):
        if a not in run_acc:
            assert j1["accessors"][a] == acc, a
    # the added clip reads back as given (float32 times and values)
    back = sio.read(out)
    assert back.animations == ["Survey", "Walk", "Run", "walk_slow"]
    got = next(c for c in back.clips if c.name == "walk_slow")
    _check_against_own_evaluation(slow, got, rot=1e-6, vec=1e-4)
    for c in doc.clips[:2]:  # the untouched clips are as they were
        g = next(x for x in back.clips if x.name == c.name)
        for key, ch in c.channels.items():
            assert np.array_equal(g.channels[key].values, ch.values)


def test_adding_only_keeps_the_whole_file_and_appends(tmp_path):
    doc = sio.read(FOX)
    walk = next(c for c in doc.clips if c.name == "Walk")
    copy = slerp.Clip(
        walk.skeleton,
        {j: c for (j, p), c in walk.channels.items() if p == "rotation"},
        name="walk_copy",
    )
    out = tmp_path / "fox_copy.glb"
    sio.write(out, sio.with_clips(doc, [copy], add=True))
    j0, b0 = _glb_parts(FOX.read_bytes())
    j1, b1 = _glb_parts(out.read_bytes())
    assert b1[: len(b0)] == b0  # the old buffer is a prefix of the new one
    assert j1["accessors"][: len(j0["accessors"])] == j0["accessors"]
    assert j1["bufferViews"][: len(j0["bufferViews"])] == j0["bufferViews"]
    assert j1["animations"][:3] == j0["animations"]


def test_fox_with_an_added_animation_validates(tmp_path):
    import gltf_validator

    _, _, out = _fox_with_a_new_clip(tmp_path)
    gltf_validator.assert_valid([out])


def test_with_clips_add_refusals(tmp_path):
    doc = sio.read(FOX)
    walk = next(c for c in doc.clips if c.name == "Walk")
    renamed = slerp.Clip(
        walk.skeleton,
        {j: c for (j, p), c in walk.channels.items() if p == "rotation"},
        name="Walk2",
    )
    with pytest.raises(slerp.errors.InvalidArgumentError, match=r"add=True adds it"):
        sio.with_clips(doc, [renamed])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="another skeleton"):
        sio.with_clips(doc, [_linear_clip(name="x")], add=True)
    bvh = sio.read(CMU)
    c = bvh.clips[0]
    extra = slerp.Clip(
        c.skeleton,
        dict(list({j: ch for (j, p), ch in c.channels.items() if p == "rotation"}.items())[:1]),
        name="more",
    )
    with pytest.raises(slerp.errors.InvalidArgumentError, match="a BVH document holds one clip"):
        sio.with_clips(bvh, [extra], add=True)
    with pytest.raises(slerp.errors.InvalidArgumentError, match="has no channels"):
        sio.with_clips(doc, [slerp.Clip(walk.skeleton, name="empty")], add=True)


def test_a_clip_added_to_a_document_of_clips_and_a_json_clip(tmp_path):
    walk, lin = _all_channels_clip(), _linear_clip()
    doc = sio.with_clips(sio.from_clips(walk), [lin], add=True)
    assert doc.animations == ["walk", "lin"]
    (out,) = sio.write(tmp_path / "x.json", doc, format="json-clip")
    (out2,) = sio.write(
        tmp_path / "y.json",
        sio.with_clips(
            sio.read(out),
            [slerp.Clip(SK, {"hip": lin.channels[("hip", "rotation")]}, name="third")],
            add=True,
        ),
    )
    assert [c.name for c in sio.read(out2).clips] == ["walk", "lin", "third"]
    _check_against_own_evaluation(lin, _read_clip(out2, "lin"), rot=1e-12, vec=1e-12)


# --- the BVH writer's frame grid ------------------------------------------------------------


def _joined(clip, k, ft):
    """``clip`` played ``k`` times end to end, one frame apart (built from its arrays)."""
    span = clip.duration + ft
    chans = {p: {} for p in ("rotation", "translation", "scale")}
    for (j, p), c in clip.channels.items():
        t = np.concatenate([c.times + i * span for i in range(k)])
        chans[p][j] = slerp.Channel(t, np.concatenate([c.values] * k), c.interpolation)
    return slerp.Clip(
        clip.skeleton, chans["rotation"], chans["translation"], chans["scale"], name=clip.name
    )


@pytest.mark.parametrize("times", [2, 4])
def test_long_cmu_take_through_glb_back_to_bvh_keeps_every_frame(tmp_path, times):
    """01_01 joined to itself (45.9 s, 91.7 s at 120 fps) → BVH → glb (float32 times) → BVH:
    the frame count, and every joint's world position at every frame within float32 storage
    (1e-5 of the skeleton's height)."""
    doc = sio.read(CMU)
    ft = float(doc.frame_time)
    long = _joined(doc.clips[0], times, ft)
    (bvh,) = sio.write(tmp_path / "long.bvh", sio.with_clips(doc, [long]))
    (glb,) = sio.write(tmp_path / "long.glb", sio.read(bvh), bvh_unit=CMU_UNIT)
    (back,) = sio.write(tmp_path / "back.bvh", sio.read(glb), bvh_unit=CMU_UNIT)
    a, b = sio.read(bvh), sio.read(back)
    n = len(a.tracks[0].times)
    assert n == len(long.channels[("Hips", "rotation")].times) == len(b.tracks[0].times)
    assert b.frame_time == pytest.approx(ft, rel=1e-6)
    ts = np.arange(n) * ft
    _, pa = slerp.forward_kinematics(a.skeleton, a.clips[0].sample(ts))
    _, pb = slerp.forward_kinematics(b.skeleton, b.clips[0].sample(np.arange(n) * b.frame_time))
    pa, pb = np.asarray(pa), np.asarray(pb)
    height = float(np.ptp(pa[0], axis=0).max())
    assert np.max(np.linalg.norm(pa - pb, axis=-1)) <= 1e-5 * height


@settings(max_examples=40, deadline=None)
@given(
    fps=st.sampled_from([24, 25, 30, 50, 60, 100, 120, 240]),
    n=st.integers(2, 30_000),
    f32=st.booleans(),
    gaps=st.integers(0, 3),
)
def test_frame_grid_fits_float32_times_of_any_length(fps, n, f32, gaps):
    from slerp.io._rig import frame_grid

    k = np.arange(n, dtype=np.float64)
    if gaps and n > 10:  # some frames missing (a STEP-like key set): still the grid
        k = np.delete(k, np.arange(1, min(n - 1, 1 + 3 * gaps), 3))
    ts = k / fps
    if f32:
        ts = ts.astype(np.float32).astype(np.float64)
    step, count = frame_grid(ts, "c", None)
    assert count == n
    assert step == pytest.approx(1 / fps, rel=1e-9)


def test_frame_grid_refuses_keys_on_no_grid():
    from slerp.io._rig import OffGridError, frame_grid

    with pytest.raises(OffGridError, match="do not lie on one evenly spaced frame grid"):
        frame_grid(np.array([0.0, 0.1, 0.25, 0.3, 0.47]), "c", None)


def test_fox_to_bvh_writes_every_clip_sampling_run_with_its_change_reported(tmp_path):
    doc = sio.read(FOX)
    with pytest.warns(sio.FormatWarning) as rec:
        files = sio.write(tmp_path / "fox.bvh", doc, bvh_unit="m")
    assert [p.name for p in files] == ["fox_Survey.bvh", "fox_Walk.bvh", "fox_Run.bvh"]
    notes = [str(w.message) for w in rec]
    (run_note,) = [m for m in notes if "no evenly spaced frame grid" in m]
    assert "clip 'Run'" in run_note and "sampled at 24 fps (its own rate)" in run_note
    reported = float(run_note.split("world position is ")[1].split(" m")[0])
    # the test's own measure: the Run as the file plays it vs its BVH, at the Run's keys and
    # between the BVH's frames
    run = next(c for c in doc.clips if c.name == "Run")
    b = sio.read(tmp_path / "fox_Run.bvh")
    assert b.frame_time == pytest.approx(1 / 24) and len(b.tracks[0].times) == 29
    keys = np.unique(np.concatenate([c.times for c in run.channels.values()]))
    grid = np.arange(29) / 24
    ts = np.unique(np.concatenate([keys, grid, (grid[:-1] + grid[1:]) / 2]))
    ts = ts[ts <= grid[-1]]
    _, pa = slerp.forward_kinematics(run.skeleton, run.sample(ts))
    bc = b.clips[0]
    _, pb = slerp.forward_kinematics(bc.skeleton, bc.sample(ts))
    idx = [bc.skeleton.index(n) for n in run.skeleton.names]
    mine = float(np.max(np.linalg.norm(np.asarray(pa) - np.asarray(pb)[:, idx], axis=-1)))
    assert mine > 0
    assert reported == pytest.approx(mine, rel=1e-3)  # 4 significant digits
    # the two clips on a grid are written as they are (no note)
    assert not [m for m in notes if "no evenly spaced" in m and "Run" not in m]


# --- --bvh-unit wherever BVH is read or written ---------------------------------------------


def test_read_takes_the_bvh_unit_that_its_conversions_then_use(tmp_path):
    plain, cmu = sio.read(CMU), sio.read(CMU, bvh_unit=CMU_UNIT)
    assert plain.bvh_unit is None and cmu.bvh_unit == CMU_UNIT
    # the lengths stay in the file's unit; the conversions use the document's unit
    assert np.array_equal(plain.skeleton.translations, cmu.skeleton.translations)
    (a,) = sio.write(tmp_path / "a.glb", cmu)
    (b,) = sio.write(tmp_path / "b.glb", plain, bvh_unit=CMU_UNIT)
    assert a.read_bytes() == b.read_bytes()
    clips, unit = sio.metric_clips(cmu)
    assert unit == sio.describe_bvh_unit(CMU_UNIT)
    j = cmu.skeleton.index("LeftUpLeg")
    np.testing.assert_allclose(
        clips[0].skeleton.translations[j], cmu.skeleton.translations[j] * CMU_UNIT
    )
    # an explicit unit wins over the document's; a bad one is refused before parsing
    (c,) = sio.write(tmp_path / "c.glb", cmu, bvh_unit="cm")
    assert c.read_bytes() != a.read_bytes()
    with pytest.raises(slerp.errors.InvalidArgumentError, match="bvh_unit"):
        sio.read(CMU, bvh_unit="furlong")
    # a glTF document's unit is that of a BVH written from it
    fox = sio.read(FOX, bvh_unit="m")
    (w,) = sio.write(tmp_path / "walk.bvh", fox, clip="Walk")
    (w2,) = sio.write(tmp_path / "walk2.bvh", sio.read(FOX), clip="Walk", bvh_unit="m")
    assert w.read_bytes() == w2.read_bytes()


@pytest.mark.parametrize(
    "args",
    [
        ["resample", "--fps", "30"],
        ["simplify", "--tolerance", "0.5deg"],
        ["simplify", "--tolerance", "1cm"],
        ["convert"],
    ],
    ids=["resample", "simplify-angle", "simplify-length", "convert"],
)
def test_every_command_writing_bvh_lengths_as_metres_takes_bvh_unit(tmp_path, args):
    from click.testing import CliRunner

    from slerp.cli import main

    out = tmp_path / "r.glb"
    cmd = [args[0], str(CMU), "-o", str(out), *args[1:], "--bvh-unit", str(CMU_UNIT), "-q"]
    r = CliRunner().invoke(main, cmd)
    assert r.exit_code == 0, r.output
    got, src = sio.read(out).skeleton, sio.read(CMU).skeleton
    for name in ("LeftUpLeg", "LowerBack", "RightFoot"):
        np.testing.assert_allclose(
            got.translations[got.index(name)],
            src.translations[src.index(name)] * CMU_UNIT,
            rtol=1e-6,
            atol=1e-9,
        )


def test_fps_sets_the_rate_of_a_clip_on_no_grid_only(tmp_path):
    doc = sio.read(FOX)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        files = sio.write(tmp_path / "fox.bvh", doc, fps=30, bvh_unit="m")
    said = " | ".join(str(w.message) for w in rec)
    assert "sampled at 30 fps (fps=), 36 frames" in said
    run, survey = sio.read(files[2]), sio.read(files[0])
    assert run.frame_time == pytest.approx(1 / 30) and len(run.tracks[0].times) == 36
    assert survey.frame_time == pytest.approx(1 / 24)  # on its grid: kept
    with pytest.raises(sio.FormatError, match="fps= is the frame rate of a bvh output"):
        sio.write(tmp_path / "x.glb", doc, fps=30)
    with pytest.raises(slerp.errors.InvalidArgumentError, match="fps must be a number > 0"):
        sio.write(tmp_path / "x.bvh", doc, fps=0)


@pytest.mark.parametrize("fmt", ["json-clip", "npz"])
def test_with_clips_keeps_translations_in_tables_that_hold_them(tmp_path, fmt):
    """The false "holds rotations only" of npz and JSON-clip documents: a changed clip's
    translations and scales are written back, without a warning."""
    lin = _linear_clip()
    (src,) = sio.write(tmp_path / f"a{formats.extension_of(fmt)}", sio.from_clips(lin), format=fmt)
    doc = sio.read(src)
    clip = doc.clips[0]
    chans = {p: {} for p in ("rotation", "translation", "scale")}
    for (j, p), ch in clip.channels.items():
        v = ch.values + (0.25 if p != "rotation" else 0.0)
        chans[p][j] = slerp.Channel(ch.times, v, ch.interpolation)
    moved = slerp.Clip(clip.skeleton, *chans.values(), name=clip.name)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = sio.with_clips(doc, [moved])
        (out,) = sio.write(tmp_path / f"b{formats.extension_of(fmt)}", new, format=fmt)
    got = sio.read(out).clips[0]
    for key, ch in moved.channels.items():
        np.testing.assert_array_equal(got.channels[key].values, ch.values)


def test_a_file_of_several_clips_writes_every_clip_it_can_as_bvh(tmp_path):
    lin = _linear_clip(name="ok", scale=False)
    early = _linear_clip(name="early", scale=False)
    shifted = {p: {} for p in ("rotation", "translation", "scale")}
    for (j, p), ch in early.channels.items():
        shifted[p][j] = slerp.Channel(ch.times - 1.0, ch.values)  # starts before 0 s
    early = slerp.Clip(SK, *shifted.values(), name="early")
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        files = sio.write(tmp_path / "x.bvh", sio.from_clips([early, lin]), bvh_unit="m")
    assert [p.name for p in files] == ["x_ok.bvh"]
    said = [str(w.message) for w in rec]
    assert "clip 'early' is not written: clip 'early' starts at -1 s, before 0 s" in said[-1]
    with pytest.raises(sio.FormatError, match="clip 'early'"):  # nothing it can write: an error
        sio.write(tmp_path / "y.bvh", sio.from_clips([early]), bvh_unit="m")


@pytest.mark.parametrize(
    "call",
    [
        lambda c: slerp.keyframes.resample(c, 30.0),
        lambda c: slerp.keyframes.positions(c),
        lambda c: slerp.keyframes.summarize_document(c),
        lambda c: slerp.keyframes.select(c, None),
        lambda c: slerp.keyframes.simplify(c, 1.0),
    ],
)
def test_keyframes_in_memory_calls_name_from_clips_for_a_clip(call):
    """A Clip where a keyframes call wants a document: a TypeError naming the call to use."""
    clip = sio.read(FOX).clips[0]
    with pytest.raises(TypeError, match=r"slerp\.keyframes\.\w+: .*from_clips"):
        call(clip)
