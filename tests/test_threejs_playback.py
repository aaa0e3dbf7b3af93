"""Real clients: three.js's own GLTFLoader and AnimationMixer play what slerp writes as slerp
computes it.

In headless Chromium (the rules of tests/test_report_browser.py: Debian's chromium, driven by
Playwright; skipped loudly where missing, failing under ``CI``), the pinned three.js of
viewer/package-lock.json, bundled by viewer/build.sh into tests/assets/gltf_probe.bundle.js
(digest-checked like the report's viewer), loads a glTF given to the page as base64 (no network:
the page asks for nothing), plays an animation with an AnimationMixer to several times
(``mixer.setTime(t)``, then ``scene.updateMatrixWorld(true)``) and reads every node's world
position. Those must equal slerp's forward kinematics within 1e-5 of the skeleton's size:

* CMU 01_01.bvh converted to .glb by slerp (``bvh_unit`` 0.05644, CMU's ASF unit): against the
  FK of the BVH itself, in metres, at frame times; and between frames (where a BVH says nothing)
  against slerp's FK of the glb as slerp reads it (three's quaternion slerp vs slerp's). The
  same through an ``.npz`` clip table (metres) written as .glb: the hierarchy path of tables.
* Fox.glb and RiggedFigure.glb (Khronos samples) as read directly: three's FK vs slerp's FK of
  each of the file's clips — catches glTF convention mismatches (TRS order, quaternion order,
  parent composition, rest transforms of nodes the animations leave alone); and the Fox written
  to a JSON clip and from it to .glb (three clips, translation channels, on its hierarchy).
"""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io as sio
from slerp.report import viewer as vw
from test_report_browser import CHROMIUM_ARGS, _chromium, _missing  # the same skip rules

# one worker under pytest-xdist (`make test`), with the report's browser test: one Chromium
pytestmark = pytest.mark.xdist_group("browser")

ROOT = Path(__file__).resolve().parents[1]
PROBE = ROOT / "tests" / "assets" / "gltf_probe.bundle.js"
DATA = ROOT / "tests" / "data"
BVH = DATA / "bvh" / "cmu" / "01_01.bvh"
CMU_UNIT = 0.05644  # metres per BVH unit (CMU's ASF unit, 1/0.45 inch)
TOL = 1e-5  # relative to the skeleton's size


def test_probe_bundle_is_current_with_its_sources():
    """Built by viewer/build.sh from the same inputs as the viewer: rebuild if this fails."""
    text = PROBE.read_text(encoding="utf-8")
    assert vw.bundle_digest(text) == vw.sources_digest(ROOT / "viewer"), (
        f"{PROBE.relative_to(ROOT)} is stale: regenerate it with viewer/build.sh"
    )
    pkg = json.loads((ROOT / "viewer" / "package.json").read_text())
    assert f"three {pkg['dependencies']['three']}," in text.splitlines()[0]
    assert "GLTFLoader" in text and "slerpProbe" in text


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    """A page holding only the probe bundle, and a log of what went wrong in it."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("the Python package 'playwright' is not installed")
    exe = _chromium()
    if exe is None:
        _missing("Chromium is not installed (/usr/bin/chromium)")
    html = tmp_path_factory.mktemp("probe") / "probe.html"
    bundle = PROBE.read_text(encoding="utf-8").replace("</script", "<\\/script")
    html.write_text(
        f'<!DOCTYPE html><html><head><meta charset="utf-8"></head><body><script>{bundle}'
        "</script></body></html>",
        encoding="utf-8",
    )
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS, headless=True)
        page = b.new_page()
        problems: list[str] = []
        page.on(
            "console",
            lambda m: (
                problems.append(f"console {m.type}: {m.text}")
                if m.type in ("error", "warning")
                else None
            ),
        )
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        requests: list[str] = []
        page.on("request", lambda r: requests.append(r.url))
        page.goto(html.as_uri())
        page.wait_for_function("() => window.slerpProbe && window.slerpProbe.ready")
        yield page, problems
        # offline: the page asked for nothing but itself (the glTF bytes came as base64; an
        # embedded texture becomes a blob: URL, in memory)
        assert [u for u in requests if u != html.as_uri() and not u.startswith("blob:")] == []
        b.close()


def _gltf_json(data: bytes) -> dict:
    if data[:4] == b"glTF":
        n = struct.unpack_from("<I", data, 12)[0]
        return json.loads(data[20 : 20 + n])
    return json.loads(data)


def _three_positions(probe, data: bytes, animation: int, times) -> tuple[dict, list[dict]]:
    """three.js's world positions of every node at ``times``: ({nodes, animations}, per time
    {node index: xyz})."""
    page, problems = probe
    info = page.evaluate("b64 => slerpProbe.load(b64)", base64.b64encode(data).decode())
    poses = page.evaluate(
        "([a, ts]) => slerpProbe.pose(a, ts)", [animation, [float(t) for t in times]]
    )
    assert problems == []
    return info, [{int(k): np.array(v) for k, v in p.items()} for p in poses]


def _size(positions: np.ndarray) -> float:
    """The largest side of the bounding box of one frame's joints."""
    return float(np.max(positions.max(axis=0) - positions.min(axis=0)))


def _compare(three: list[dict], slerp_pos: np.ndarray, node_of_joint: dict[int, int], size):
    """Largest distance, relative to ``size``, between three's and slerp's positions."""
    worst = 0.0
    for k, pose in enumerate(three):
        for j, node in node_of_joint.items():
            d = float(np.linalg.norm(pose[node] - slerp_pos[k, j]))
            worst = max(worst, d / size)
    return worst


@pytest.fixture(scope="module", params=["bvh", "npz"])
def cmu_glb(tmp_path_factory, request) -> tuple[sio.Document, Path]:
    """01_01.bvh converted by slerp (directly, or through a clip table in metres), and the
    BVH as slerp read it."""
    doc = sio.read(BVH)
    out = tmp_path_factory.mktemp("cmu") / "01_01.glb"
    if request.param == "bvh":
        sio.write(out, doc, bvh_unit=CMU_UNIT)
    else:
        (table,) = sio.write(out.with_suffix(".npz"), doc, bvh_unit=CMU_UNIT)
        sio.write(out, sio.read(table))
    return doc, out


def test_cmu_bvh_to_glb_plays_in_threejs_as_slerp_fk(probe, cmu_glb):
    doc, glb = cmu_glb
    data = glb.read_bytes()
    clip = doc.clips[0]
    sk = clip.skeleton
    nf = len(doc.tracks[0].times)
    ft = float(doc.frame_time)
    frames = [0, 1, 2, 250, 1000, nf // 2, nf - 2, nf - 1]
    times = np.array(frames) * ft
    _, pos = slerp.forward_kinematics(sk, clip.sample(times))
    pos = np.asarray(pos) * CMU_UNIT  # BVH units -> metres, as the glb holds them

    nodes = _gltf_json(data)["nodes"]
    names = [nd.get("name") for nd in nodes]
    assert sorted(names) == sorted(sk.names), "every glTF node is one BVH joint (End Sites too)"
    node_of_joint = {sk.index(nm): i for i, nm in enumerate(names)}
    info, three = _three_positions(probe, data, 0, times)
    assert set(info["nodes"]) == set(range(len(nodes)))
    assert info["animations"][0]["name"] == clip.name
    assert info["animations"][0]["duration"] == pytest.approx(clip.duration, abs=1e-5)
    size = _size(pos[0])
    assert size > 1.0  # a person, in metres (the T-pose's arm span)
    err = _compare(three, pos, node_of_joint, size)
    assert err < TOL, f"three.js vs slerp FK of the BVH: {err:.3g} of the skeleton's size"
    # the root moves: root motion is in the glb, not only rotations
    hips = node_of_joint[sk.index("Hips")]
    assert np.linalg.norm(three[-1][hips] - three[0][hips]) > 0.5


def test_cmu_glb_between_frames_matches_slerp_reading_the_glb(probe, cmu_glb):
    """Between BVH frames: three's interpolation (quaternion slerp, linear translations) vs
    slerp's sampling of the same glb."""
    doc, glb = cmu_glb
    data = glb.read_bytes()
    ft = float(doc.frame_time)
    times = np.array([0.37, 10.5, 100.25, 1377.5, 2700.9]) * ft
    g = sio.read(glb)
    clip = g.clips[0]
    _, pos = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
    node_of_joint = {clip.skeleton.index(n): i for n, i in g.source.joint_nodes.items()}
    _, three = _three_positions(probe, data, 0, times)
    err = _compare(three, np.asarray(pos), node_of_joint, _size(np.asarray(pos)[0]))
    assert err < TOL, f"three.js vs slerp between frames: {err:.3g} of the skeleton's size"


def _fox_with_added_clips(path: Path, out: Path) -> Path:
    """The Fox with two animations added by ``with_clips(add=True)``: its Walk at half speed
    (rotations and translations) and its Run resampled at 30 fps."""
    doc = sio.read(path)
    walk, run = (next(c for c in doc.clips if c.name == n) for n in ("Walk", "Run"))
    chans: dict[str, dict] = {p: {} for p in ("rotation", "translation", "scale")}
    for (j, p), ch in walk.channels.items():
        chans[p][j] = slerp.Channel(ch.times * 2, ch.values, ch.interpolation)
    slow = slerp.Clip(walk.skeleton, *chans.values(), name="walk_slow")
    run30 = run.resample(fps=30)
    run30 = slerp.Clip(
        run.skeleton,
        *({j: c for (j, p), c in run30.channels.items() if p == q} for q in chans),
        name="run_30",
    )
    (written,) = sio.write(out, sio.with_clips(doc, [slow, run30], add=True))
    return written


@pytest.mark.parametrize(
    "name",
    ["Fox.glb", "RiggedFigure.glb", "Fox.glb via json-clip", "Fox.glb with clips added"],
)
def test_khronos_sample_plays_in_threejs_as_slerp_fk(probe, name, tmp_path):
    path = DATA / "gltf" / "khronos" / name.split()[0]
    if name.endswith("json-clip"):  # converted: a glb written from a JSON clip of the Fox
        (table,) = sio.write(tmp_path / "fox.json", sio.read(path), format="json-clip")
        (path,) = sio.write(tmp_path / "fox.glb", sio.read(table))
    if name.endswith("added"):  # two animations added to the Fox's three (issue 25)
        path = _fox_with_added_clips(path, tmp_path / "fox_more.glb")
        assert [c.name for c in sio.read(path).clips][3:] == ["walk_slow", "run_30"]
    data = path.read_bytes()
    doc = sio.read(path)
    clips = doc.clips
    assert clips
    node_of_joint = {doc.skeleton.index(n): i for n, i in doc.source.joint_nodes.items()}
    named = [an.get("name") for an in _gltf_json(data)["animations"]]
    for a, clip in enumerate(clips):
        # key times, times between keys, and past the end (held, as glTF says)
        keys = np.unique(np.concatenate([c.times for c in clip.channels.values()]))
        mids = (keys[:-1] + keys[1:]) / 2
        pick = np.linspace(0, len(mids) - 1, 4).round().astype(int)
        # (not in order: each time is played afresh, also after the end was reached)
        times = np.concatenate([keys[[0, len(keys) // 3, -1]], mids[pick], [keys[-1] + 0.5]])
        _, pos = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
        pos = np.asarray(pos)
        info, three = _three_positions(probe, data, a, times)
        if named[a]:  # (an unnamed one: three says "animation_0", slerp "animation 0")
            assert info["animations"][a]["name"] == clip.name == named[a]
        assert set(node_of_joint.values()) <= set(info["nodes"])
        size = max(_size(p) for p in pos)
        err = _compare(three, pos, node_of_joint, size)
        assert err < TOL, f"{name} clip {clip.name!r}: three.js vs slerp FK {err:.3g} of size"
        # the clip moves something: the check compares poses, not one rest pose
        assert max(np.abs(pos[k] - pos[0]).max() for k in range(len(times))) > 1e-3 * size


@pytest.fixture(scope="module")
def cmu_meshopt(tmp_path_factory) -> tuple[sio.Document, Path]:
    """01_01.bvh simplified to 1 cm into a meshopt-compressed glb (``--compress meshopt``:
    EXT_meshopt_compression, quaternion filter on the LINEAR rotations)."""
    doc = sio.read(BVH)
    out = tmp_path_factory.mktemp("cmu_mo") / "01_01.glb"
    slerp.keyframes.simplify_clips_to(out, doc, "1cm", bvh_unit=CMU_UNIT, compress="meshopt")
    return doc, out


def test_cmu_meshopt_glb_plays_in_threejs_as_slerp_reads_it_within_the_bound(probe, cmu_meshopt):
    """three's MeshoptDecoder and mixer against slerp's read-back of the same file (float32
    agreement, plus the int16 keys' norm error, which three does not normalise away), and
    what three plays against the BVH itself: every joint within the 1 cm bound at every
    frame sampled (the bound measured on what three.js decodes)."""
    doc, glb = cmu_meshopt
    data = glb.read_bytes()
    assert "EXT_meshopt_compression" in _gltf_json(data)["extensionsRequired"]
    g = sio.read(glb)
    clip = g.clips[0]
    ft = float(doc.frame_time)
    nf = len(doc.tracks[0].times)
    frames = np.unique(np.concatenate([np.linspace(0, nf - 1, 60).round(), [1, 2, 1136]]))
    times = np.concatenate([frames * ft, np.array([0.37, 100.25, 1377.5]) * ft])
    _, pos = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
    pos = np.asarray(pos)
    node_of_joint = {clip.skeleton.index(n): i for n, i in g.source.joint_nodes.items()}
    _, three = _three_positions(probe, data, 0, times)
    err = _compare(three, pos, node_of_joint, _size(pos[0]))
    # three.js uses the decoded SHORT keys as they are (c / 32767), slerp normalises them:
    # three's rotation matrices are off by the keys' norm error |q|^2 - 1 (int16 rounding of
    # four components, ~3e-5), which is the whole gap beyond float32
    j = _gltf_json(data)
    eps = 0.0
    for a in j["animations"]:
        for c in a["channels"]:
            if c["target"]["path"] == "rotation":
                raw, _ = g.source.accessor_raw(a["samplers"][c["sampler"]]["output"], "test")
                q = raw.astype(np.float64) / 32767.0
                eps = max(eps, float(np.abs(np.einsum("ij,ij->i", q, q) - 1).max()))
    assert 0 < eps < 1e-4
    assert err < TOL + eps, f"three.js vs slerp on the meshopt glb: {err:.3g} of the size"
    # three's positions against the BVH's own FK, at the frames (metres)
    ref = doc.clips[0]
    _, bvh = slerp.forward_kinematics(ref.skeleton, ref.sample(frames * ft))
    bvh = np.asarray(bvh) * CMU_UNIT
    worst = 0.0
    for k in range(len(frames)):
        for j, name in enumerate(ref.skeleton.names):
            node = g.source.joint_nodes[name]
            worst = max(worst, float(np.linalg.norm(three[k][node] - bvh[k, j])))
    assert 1e-4 < worst <= 0.01 * (1 + 1e-5), f"three.js off the BVH by {worst:.4g} m"


def test_mixed_bit_meshopt_glb_plays_in_threejs_within_the_bound(probe, tmp_path):
    """test_freebvh at 1 cm to meshopt: dense channels at their own bits on one shared time
    accessor, the sparse ones at the clip's bits, translations through the exponential
    filter, constants folded into the nodes; three.js (MeshoptDecoder) plays what slerp
    reads back (float32 plus the keys' norm error), and within 1 cm of the BVH at every
    frame (the bound measured on what three.js decodes); valid."""
    from gltf_validator import assert_valid

    src = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
    doc = sio.read(src)
    glb = tmp_path / "free.glb"
    res = slerp.keyframes.simplify_clips_to(glb, doc, "1cm", compress="meshopt")
    st = res.clips[0].storage
    assert st is not None and st.dense, st
    sparse_bits = int(str(res.clips[0].quantize).split(":")[1])
    assert len({*st.bits(), f"meshopt:{sparse_bits}"}) >= 2  # mixed bit depths in one file
    assert_valid([glb])
    data = glb.read_bytes()
    j = _gltf_json(data)
    filters = {v["extensions"]["EXT_meshopt_compression"].get("filter") for v in j["bufferViews"]}
    assert {"QUATERNION", "EXPONENTIAL"} <= filters
    g = sio.read(glb)
    clip = g.clips[0]
    ft = float(doc.frame_time)
    nf = len(doc.tracks[0].times)
    times = np.concatenate([np.arange(nf) * ft, np.array([0.37, 10.5, 33.25]) * ft])
    _, pos = slerp.forward_kinematics(clip.skeleton, clip.sample(times))
    pos = np.asarray(pos)
    node_of_joint = {clip.skeleton.index(n): i for n, i in g.source.joint_nodes.items()}
    _, three = _three_positions(probe, data, 0, times)
    assert _compare(three, pos, node_of_joint, _size(pos[0])) < TOL + 1e-4
    ref = doc.clips[0]
    _, bvh = slerp.forward_kinematics(ref.skeleton, ref.sample(np.arange(nf) * ft))
    bvh = np.asarray(bvh) * 0.01
    worst = max(
        float(np.linalg.norm(three[k][g.source.joint_nodes[name]] - bvh[k, jj]))
        for k in range(nf)
        for jj, name in enumerate(ref.skeleton.names)
    )
    assert 1e-5 < worst <= 0.01 * (1 + 1e-5), f"three.js off the BVH by {worst:.4g} m"
