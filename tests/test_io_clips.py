"""Readers build clips (issues 12 and 13): ``slerp.io.read(path).clips`` against data read by
independent code — the glTF node tree and channels decoded here with the specification's
formulas and posed with 4×4 matrices in numpy; the BVH hierarchy from ``tests/bvh_skeleton``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import slerp
import slerp.io as sio
from bvh_skeleton import clip as bvh_clip
from bvh_skeleton import parse as bvh_parse
from test_io_gltf import raw_accessor, raw_gltf

DATA = Path(__file__).resolve().parent / "data"
GLTF = DATA / "gltf"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"


# --- an independent glTF evaluation -----------------------------------------------------------


def _mat(t, q, s) -> np.ndarray:
    """T · R · S as a 4×4 (column vectors); q is x y z w."""
    m = np.eye(4)
    m[:3, :3] = Rotation.from_quat(q).as_matrix() * np.asarray(s)[None, :]
    m[:3, 3] = t
    return m


def _rest(nd) -> tuple[np.ndarray, np.ndarray, np.ndarray] | np.ndarray:
    if "matrix" in nd:
        return np.array(nd["matrix"], dtype=np.float64).reshape(4, 4).T
    return (
        np.array(nd.get("translation", [0, 0, 0]), dtype=np.float64),
        np.array(nd.get("rotation", [0, 0, 0, 1]), dtype=np.float64),
        np.array(nd.get("scale", [1, 1, 1]), dtype=np.float64),
    )


def spec_sample(times, values, interp, t, path):
    """One channel at times ``t`` by glTF 2.0 Appendix C: STEP holds, LINEAR lerps (slerps
    rotations), CUBICSPLINE is Hermite on (in-tangent, value, out-tangent) triples, clamped
    outside the keys; rotations are normalised."""
    t = np.clip(np.asarray(t, dtype=np.float64), times[0], times[-1])
    if interp == "CUBICSPLINE":
        a, v, b = values[0::3], values[1::3], values[2::3]
    else:
        v = values
    if len(times) == 1:
        return np.repeat(v[:1], len(t), axis=0)
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    td = times[k + 1] - times[k]
    u = (t - times[k]) / td
    if interp == "STEP":
        out = np.where((t >= times[-1])[:, None], v[-1], v[k])
    elif interp == "LINEAR" and path == "rotation":
        out = np.array(
            [
                Slerp([0, 1], Rotation.from_quat([v[i], v[i + 1]]))(ui).as_quat()
                for i, ui in zip(k, u)
            ]
        )
    elif interp == "LINEAR":
        out = (1 - u)[:, None] * v[k] + u[:, None] * v[k + 1]
    else:
        u2, u3 = u * u, u * u * u
        out = (
            (2 * u3 - 3 * u2 + 1)[:, None] * v[k]
            + (td * (u3 - 2 * u2 + u))[:, None] * b[k]
            + (-2 * u3 + 3 * u2)[:, None] * v[k + 1]
            + (td * (u3 - u2))[:, None] * a[k + 1]
        )
    if path == "rotation":
        out = out / np.linalg.norm(out, axis=1, keepdims=True)
    return out


def channels_of(j, bufs, ai):
    """{(node, path): (times, values, interpolation)} of animation ai, values as floats."""
    out = {}
    anim = j["animations"][ai]
    for ch in anim["channels"]:
        path = ch["target"].get("path")
        if path not in ("rotation", "translation", "scale"):
            continue
        s = anim["samplers"][ch["sampler"]]
        t = raw_accessor(j, bufs, s["input"])[:, 0].astype(np.float64)
        v = raw_accessor(j, bufs, s["output"]).astype(np.float64)
        out[(ch["target"]["node"], path)] = (t, v, s.get("interpolation", "LINEAR"))
    return out


def world_positions(j, bufs, ai, times) -> dict[int, np.ndarray]:
    """Every node's world position at ``times`` (node → (M, 3)), composing 4×4 matrices from
    the scene roots down."""
    nodes = j["nodes"]
    chans = channels_of(j, bufs, ai)
    parent = {c: i for i, nd in enumerate(nodes) for c in nd.get("children", [])}
    out = {}
    for m, tm in enumerate(times):
        world: dict[int, np.ndarray] = {}

        def local(i, tm=tm):
            r = _rest(nodes[i])
            if isinstance(r, np.ndarray):
                return r
            trs = list(r)
            for k, path in enumerate(("translation", "rotation", "scale")):
                if (i, path) in chans:
                    t, v, interp = chans[(i, path)]
                    trs[k] = spec_sample(t, v, interp, [tm], path)[0]
            return _mat(*trs)

        def w(i, world=world):
            if i not in world:
                world[i] = local(i) if i not in parent else w(parent[i], world) @ local(i)
            return world[i]

        for i in range(len(nodes)):
            out.setdefault(i, np.zeros((len(times), 3)))[m] = w(i)[:3, 3]
    return out


def _node_of(j, sk):
    """skeleton joint index → node index, by name (the reader names joints after nodes)."""
    names = [nd.get("name") or f"node {i}" for i, nd in enumerate(j["nodes"])]
    return [names.index(n) for n in sk.names]


def _core_cubic_rotations() -> bool:
    """Whether this build's core samples CUBICSPLINE rotation channels (the core refactor
    that makes it a Track method); until then clips with one are refused, clearly."""
    sk = slerp.Skeleton(["a"], [-1])
    q = np.tile([0, 0, 0, 1.0], (2, 1))
    try:
        slerp.Clip(
            sk,
            {
                "a": slerp.Channel(
                    [0.0, 1.0], q, "cubicspline", in_tangents=0 * q, out_tangents=0 * q
                )
            },
        )
    except slerp.InvalidArgumentError:
        return False
    return True


CORE_CUBIC_ROTATIONS = _core_cubic_rotations()


def _grid(clip, n=23):
    return np.linspace(clip.start - 0.1, clip.end + 0.1, n)


# --- glTF -----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["khronos/Fox.glb", "khronos/RiggedFigure.glb"])
def test_gltf_fk_matches_independent_4x4(name):
    doc = sio.read(GLTF / name)
    j, bufs = raw_gltf(GLTF / name)
    assert [c.name for c in doc.clips] == [
        a.get("name") or f"animation {i}" for i, a in enumerate(j["animations"])
    ]
    sk = doc.skeleton
    nodes = _node_of(j, sk)
    for ai, clip in enumerate(doc.clips):
        assert clip.skeleton is sk
        ts = _grid(clip)
        _, pos = slerp.forward_kinematics(sk, clip.sample(ts))
        ref = world_positions(j, bufs, ai, ts)
        size = max(np.ptp(np.concatenate([ref[n] for n in nodes]), axis=0).max(), 1e-12)
        for k, n in enumerate(nodes):
            np.testing.assert_allclose(pos[:, k], ref[n], rtol=0, atol=1e-9 * size)


@pytest.mark.parametrize(
    "name",
    [
        "khronos/BoxAnimated.glb",
        "khronos/RiggedFigure.glb",
        "khronos/Fox.glb",
        "blender_io_roundtrip/03_skinned_cylinder.gltf",
        "blender_io_roundtrip/01_cs_rotate.gltf",
        "blender_io_roundtrip/03_animated_cube.gltf",
    ],
)
def test_gltf_channels_sample_to_the_spec(name):
    doc = sio.read(GLTF / name)
    if name.endswith("01_cs_rotate.gltf") and not CORE_CUBIC_ROTATIONS:
        with pytest.raises(sio.FormatError, match="CubeAction.*Cube.*cubicspline"):
            doc.clips  # noqa: B018 - a clear refusal until the core has the method
        return
    j, bufs = raw_gltf(GLTF / name)
    nodes = _node_of(j, doc.skeleton)
    seen = 0
    for ai, clip in enumerate(doc.clips):
        ts = _grid(clip, 41)
        pose = clip.sample(ts)
        for (node, path), (t, v, interp) in channels_of(j, bufs, ai).items():
            k = nodes.index(node)
            got = {"rotation": pose.rotations, "translation": pose.translations}.get(
                path, pose.scales
            )[:, k]
            want = spec_sample(t, v, interp, ts, path)
            if path == "rotation":  # q and -q are one rotation; keys were normalised on read
                got = got * np.sign(np.sum(got * want, axis=1))[:, None]
                np.testing.assert_allclose(got, want, atol=2e-4)
            else:
                np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
            seen += 1
    assert seen == sum(len(a["channels"]) for a in j["animations"])


def _cubic_translation_gltf(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """A small glTF with a CUBICSPLINE translation on a child node (no sample file has one)."""
    times = np.array([0.0, 0.5, 1.5], dtype=np.float32)
    rng = np.random.default_rng(7)
    vals = rng.normal(size=(9, 3)).astype(np.float32)  # (a, v, b) per key
    blob = times.tobytes() + vals.tobytes()
    j = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": "root", "children": [1], "translation": [0, 1, 0], "scale": [2, 2, 2]},
            {"name": "arm", "rotation": [0, 0, 0.7071067811865476, 0.7071067811865476]},
        ],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12},
            {"buffer": 0, "byteOffset": 12, "byteLength": 108},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 3,
                "type": "SCALAR",
                "min": [0.0],
                "max": [1.5],
            },
            {"bufferView": 1, "componentType": 5126, "count": 9, "type": "VEC3"},
        ],
        "animations": [
            {
                "name": "reach",
                "samplers": [{"input": 0, "output": 1, "interpolation": "CUBICSPLINE"}],
                "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
            }
        ],
    }
    import base64

    j["buffers"][0]["uri"] = (
        "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    )
    path.write_text(json.dumps(j))
    return times.astype(np.float64), vals.astype(np.float64)


def test_gltf_cubicspline_translation(tmp_path):
    p = tmp_path / "cubic.gltf"
    times, vals = _cubic_translation_gltf(p)
    doc = sio.read(p)
    (clip,) = doc.clips
    assert clip.name == "reach" and doc.skeleton.names == ("root", "arm")
    ch = clip.channel("arm", "translation")
    assert ch.interpolation == "cubicspline"
    ts = np.linspace(-0.2, 1.7, 57)
    pose = clip.sample(ts)
    want = spec_sample(times, vals, "CUBICSPLINE", ts, "translation")
    np.testing.assert_allclose(pose.translations[:, 1], want, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(pose.translations[:, 0], np.tile([0, 1, 0], (len(ts), 1)))
    _, pos = slerp.forward_kinematics(doc.skeleton, pose)
    np.testing.assert_allclose(pos[:, 1], [0, 1, 0] + 2 * want, atol=1e-12)
    j, bufs = raw_gltf(p)
    ref = world_positions(j, bufs, 0, ts)
    np.testing.assert_allclose(pos[:, 1], ref[1], atol=1e-12)


def test_gltf_skeleton_orders_children_before_parents(tmp_path):
    p = tmp_path / "cubic.gltf"
    _cubic_translation_gltf(p)
    j = json.loads(p.read_text())
    j["nodes"] = [j["nodes"][1], dict(j["nodes"][0], children=[0])]  # child listed first
    j["scenes"] = [{"nodes": [1]}]
    j["animations"][0]["channels"][0]["target"]["node"] = 0
    p.write_text(json.dumps(j))
    doc = sio.read(p)
    assert doc.skeleton.names == ("root", "arm") and doc.skeleton.parents.tolist() == [-1, 0]
    assert doc.clips[0].channel("arm", "translation") is not None


def test_gltf_tracks_are_the_clips_view(tmp_path):
    """One model: a rotation track replaced in doc.tracks is what the clip then samples."""
    doc = sio.read(GLTF / "khronos" / "BoxAnimated.glb")
    tr = doc.tracks[0]
    new = np.array([[0, 0, 0, 1.0], [0, 0, 0.6, 0.8]])
    flipped = tr.with_keys(tr.times, new)
    doc.replace(tr, flipped)
    (clip,) = doc.clips
    j = clip.skeleton.index(tr.joint)
    np.testing.assert_array_equal(clip.sample(tr.times).rotations[:, j], flipped.rotations)


def test_gltf_untouched_channels_are_not_clip_channels():
    doc = sio.read(GLTF / "khronos" / "Fox.glb")
    n = sum(len(c.channels) for c in doc.clips)
    assert n == len(doc.tracks) + len(doc.vectors) == 63


# --- BVH -------------------------------------------------------------------------------------


def test_bvh_skeleton_has_end_sites_and_one_clip():
    doc = sio.read(CMU)
    sk = doc.skeleton
    assert len(sk) == 38
    ends = [n for n in sk.names if n.endswith("_end")]
    assert len(ends) == 7
    for n in ends:
        parent = sk.names[sk.parents[sk.index(n)]]
        assert n == f"{parent}_end"
    (clip,) = doc.clips
    assert clip.name == "01_01"
    ref = bvh_parse(CMU)
    assert list(sk.names) == ref.names and sk.parents.tolist() == ref.parents
    np.testing.assert_array_equal(sk.translations, np.array(ref.offsets))
    assert clip.channel("Hips", "translation") is not None
    assert all(clip.channel(n, "rotation") is None for n in ends)


def test_bvh_clip_fk_matches_independent_reader():
    doc = sio.read(CMU)
    (clip,) = doc.clips
    ref = bvh_clip(bvh_parse(CMU))
    ts = np.arange(0, 2752, 37) / 120.0
    _, a = slerp.forward_kinematics(doc.skeleton, clip.sample(ts))
    _, b = slerp.forward_kinematics(ref.skeleton, ref.sample(ts))
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.ptp(b.reshape(-1, 3), axis=0).max())


def test_bvh_end_site_names_do_not_collide(tmp_path):
    text = """HIERARCHY
ROOT a
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT a_end
  {
    OFFSET 1 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 1 0
    }
  }
  End Site
  {
    OFFSET 0 0 1
  }
}
MOTION
Frames: 1
Frame Time: 0.1
1 2 3 0 0 0 0 0 0
"""
    p = tmp_path / "c.bvh"
    p.write_text(text)
    doc = sio.read(p)
    assert doc.skeleton.names == ("a", "a_end", "a_end_end", "a_end_2")
    assert doc.skeleton.parents.tolist() == [-1, 0, 1, 0]
    pose = doc.clips[0].sample(0.0)
    np.testing.assert_array_equal(pose.translations[0], [1, 2, 3])


def test_bvh_partial_position_channels_keep_offset(tmp_path):
    text = """HIERARCHY
ROOT a
{
  OFFSET 5 6 7
  CHANNELS 4 Yposition Zrotation Xrotation Yrotation
  End Site
  {
    OFFSET 0 0 1
  }
}
MOTION
Frames: 2
Frame Time: 0.5
1 0 0 0
2 0 0 0
"""
    p = tmp_path / "p.bvh"
    p.write_text(text)
    (clip,) = sio.read(p).clips
    np.testing.assert_array_equal(
        clip.sample([0.0, 0.5]).translations[:, 0], [[5, 1, 7], [5, 2, 7]]
    )


def test_csv_tracks_make_a_flat_clip(tmp_path):
    p = tmp_path / "hip.csv"
    p.write_text("time,x,y,z,w\n0,0,0,0,1\n1,0,0,0.7071067811865476,0.7071067811865476\n")
    doc = sio.read(p)
    (clip,) = doc.clips
    assert clip.skeleton.names == ("hip",) and clip.skeleton.parents.tolist() == [-1]
    np.testing.assert_array_equal(clip.sample(1.0).rotations[0], doc.tracks[0].rotations[1])


# --- writers: BVH -> glTF ---------------------------------------------------------------------


def _world(doc, clip, ts):
    return slerp.forward_kinematics(doc.skeleton, clip.sample(ts))[1]


@pytest.mark.parametrize("unit, metres", [("cm", 0.01), (0.05644, 0.05644), ("m", 1.0)])
def test_bvh_to_gltf_keeps_every_joint_world_position(tmp_path, unit, metres):
    from gltf_validator import assert_valid

    bvh = sio.read(CMU)
    out = tmp_path / "walk.glb"
    sio.write(out, bvh, bvh_unit=unit)
    g = sio.read(out)
    assert g.skeleton.names == bvh.skeleton.names
    assert g.skeleton.parents.tolist() == bvh.skeleton.parents.tolist()
    assert [c.name for c in g.clips] == ["01_01"]
    ts = np.arange(0, 2752, 11) / 120.0
    ts = np.float32(ts).astype(np.float64)  # the glTF stores float32 times
    want = _world(bvh, bvh.clips[0], ts) * metres
    got = _world(g, g.clips[0], ts)
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * size)
    j, _ = raw_gltf(out)
    assert j["asset"]["extras"]["slerp"]["bvh_unit"].endswith(f"({metres:g} m per BVH unit)")
    hips = next(n for n in j["nodes"] if n["name"] == "Hips")
    assert hips["extras"]["bvh"]["channels"][:3] == ["Xposition", "Yposition", "Zposition"]
    assert sum(1 for n in j["nodes"] if n["extras"]["bvh"].get("end_site")) == 7
    assert_valid([out])


def test_bvh_unit_is_checked():
    with pytest.raises(slerp.InvalidArgumentError, match="bvh_unit"):
        sio.encode("x.glb", sio.read(CMU), bvh_unit="furlong")
    with pytest.raises(slerp.InvalidArgumentError, match="bvh_unit"):
        sio.encode("x.glb", sio.read(CMU), bvh_unit=-1.0)


# --- writers: glTF -> BVH -> glTF, BVH -> glTF -> BVH -----------------------------------------


def _bvh_frames(path):
    b = sio.read(path)
    return b, np.arange(len(b.tracks[0])) * b.frame_time


def _by_name(doc, clip, ts, names):
    _, pos = slerp.forward_kinematics(doc.skeleton, clip.sample(ts))
    return pos[:, [doc.skeleton.index(n) for n in names]]


@pytest.mark.parametrize(
    "name", ["khronos/RiggedFigure.glb", "blender_io_roundtrip/03_skinned_cylinder.gltf"]
)
def test_gltf_to_bvh_to_gltf_keeps_world_positions(tmp_path, name):
    from gltf_validator import assert_valid

    g = sio.read(GLTF / name)
    (clip,) = g.clips
    scaled = [
        n
        for j, n in enumerate(g.skeleton.names)
        if np.any(
            np.abs(clip.sample(np.linspace(clip.start, clip.end, 50)).scales[:, j] - 1) > 1e-9
        )
    ]
    out = tmp_path / "o.bvh"
    if scaled:
        with pytest.warns(sio.FormatWarning, match="dropped the scales of joint") as rec:
            sio.write(out, g)
        assert any(scaled[0] in str(w.message) for w in rec)
    else:
        sio.write(out, g)
    b, ts = _bvh_frames(out)
    back = tmp_path / "back.glb"
    sio.write(back, b)
    assert_valid([back])
    g2 = sio.read(back)
    assert [c.name for c in g2.clips] == ["o"]
    names = [n for n in g.skeleton.names if n in set(b.skeleton.names)]
    assert set(g.skeleton.names) <= set(b.skeleton.names)
    # scale excluded: compare the joints with no scaled ancestor (or self)
    sk = g.skeleton

    def free(n):
        j = sk.index(n)
        while j >= 0:
            if sk.names[j] in scaled:
                return False
            j = int(sk.parents[j])
        return True

    names = [n for n in names if free(n)]
    assert names
    ts32 = np.float32(ts).astype(np.float64)
    want = _by_name(g, clip, ts32, names)
    got_bvh = _by_name(b, b.clips[0], ts, names) * 0.01
    got_gltf = _by_name(g2, g2.clips[0], ts32, names)
    size = max(np.ptp(want.reshape(-1, 3), axis=0).max(), 1e-9)
    np.testing.assert_allclose(got_bvh, want, rtol=0, atol=1e-6 * size)
    np.testing.assert_allclose(got_gltf, want, rtol=0, atol=1e-6 * size)


def test_gltf_with_several_clips_writes_one_bvh_per_clip(tmp_path):
    fox = sio.read(GLTF / "khronos" / "Fox.glb")
    # Run's keys skip 4.8 frames once: no even frame grid, so its BVH is sampled on one (its
    # own 24 fps), the change reported; the other clips are written as they are (issue 25)
    with pytest.warns(sio.FormatWarning) as rec:
        files = sio.encode(tmp_path / "fox.bvh", fox)
    assert [p.name for p, _ in files] == ["fox_Survey.bvh", "fox_Walk.bvh", "fox_Run.bvh"]
    said = " | ".join(str(w.message) for w in rec)
    assert "clip 'Run': its key times lie on no evenly spaced frame grid" in said
    assert "sampled at 24 fps (its own rate)" in said
    with pytest.raises(sio.FormatError, match="no clip named 'Jump'"):
        sio.encode(tmp_path / "x.bvh", fox, clip="Jump")
    only = sio.write(tmp_path / "walk.bvh", fox, clip="Walk")
    assert [p.name for p in only] == ["walk.bvh"]
    b, ts = _bvh_frames(tmp_path / "walk.bvh")
    assert b.frame_time == pytest.approx(1 / 24, rel=1e-9)
    names = list(fox.skeleton.names)
    want = _by_name(fox, fox.clips[1], ts, names)
    got = _by_name(b, b.clips[0], ts, names) * 0.01
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * size)
    fox.tracks = [t for t in fox.tracks if t.animation != "Run"]
    fox.vectors = [t for t in fox.vectors if t.animation != "Run"]
    fox.animations = ["Survey", "Walk"]
    with pytest.warns(sio.FormatWarning, match="one per clip"):
        written = sio.write(tmp_path / "fox.bvh", fox)
    assert [p.name for p in written] == ["fox_Survey.bvh", "fox_Walk.bvh"]
    assert (tmp_path / "fox_Walk.bvh").read_bytes() == (tmp_path / "walk.bvh").read_bytes()


@pytest.mark.parametrize("bvh", [CMU, DATA / "bvh" / "bvh_python_tests" / "test_mocapbank.bvh"])
def test_bvh_to_gltf_to_bvh_restores_channel_orders(tmp_path, bvh):
    a = sio.read(bvh)
    sio.write(tmp_path / "a.gltf", a)
    sio.write(tmp_path / "b.bvh", sio.read(tmp_path / "a.gltf"))
    b = sio.read(tmp_path / "b.bvh")
    assert b.skeleton.names == a.skeleton.names
    ja, jb = a.source.joints, b.source.joints
    assert [j.channels for j in ja] == [j.channels for j in jb]
    ts = np.arange(len(b.tracks[0])) * b.frame_time
    assert len(ts) == len(a.tracks[0])
    want = _world(a, a.clips[0], ts)
    got = _world(b, b.clips[0], ts)
    size = np.ptp(want.reshape(-1, 3), axis=0).max()
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * size)


# --- the command line: --bvh-unit and --clip -------------------------------------------------


def _cli(*args, ok=True):
    from click.testing import CliRunner

    from slerp.cli import main

    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    if ok:
        assert res.exit_code == 0, (res.output, res.stderr)
    return res


def test_cli_convert_bvh_unit_and_clip(tmp_path):
    res = _cli("convert", CMU, "-o", tmp_path / "w.glb", "--bvh-unit", "0.05644", "--json")
    summary = json.loads(res.stdout)
    assert summary["bvh_unit"] == "0.05644 m (0.05644 m per BVH unit)"
    g = sio.read(tmp_path / "w.glb")
    hip = g.skeleton.index("LHipJoint")
    b = sio.read(CMU)
    np.testing.assert_allclose(
        g.skeleton.translations[hip], b.skeleton.translations[hip] * 0.05644, rtol=1e-15
    )
    _cli("convert", GLTF / "khronos" / "Fox.glb", "-o", tmp_path / "walk.bvh", "--clip", "Walk")
    assert sio.read(tmp_path / "walk.bvh").clips[0].name == "walk"
    bad = _cli("convert", CMU, "-o", tmp_path / "x.glb", "--bvh-unit", "furlong", ok=False)
    assert bad.exit_code == 1 and "--bvh-unit" in bad.stderr
