"""Simplify by object-space error (issue 14): the bound on the joint and shell vertices of every
joint, measured here by the test's own sampling of the result and its own forward kinematics
(numpy 4×4 matrices), independent of the library's."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp
import slerp.io as sio
from gltf_validator import assert_valid
from slerp.cli import main

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
FREEBVH = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"
CMU_UNIT = 0.05644
SHELL = 0.03


# --- the test's own evaluation ------------------------------------------------------------


def _slerp_np(q0, q1, u):
    d = np.sum(q0 * q1, axis=-1)
    q1 = np.where(d[:, None] < 0, -q1, q1)
    d = np.abs(d)
    om = np.arccos(np.clip(d, -1.0, 1.0))
    so = np.sin(om)
    small = so < 1e-9
    a = np.where(small, 1 - u, np.sin((1 - u) * om) / np.where(small, 1, so))
    b = np.where(small, u, np.sin(u * om) / np.where(small, 1, so))
    q = a[:, None] * q0 + b[:, None] * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _eval(ch, ts):
    """A slerp / linear / step channel (what simplify writes) at ``ts``, written here."""
    t = np.asarray(ch.times, dtype=np.float64)
    v = np.asarray(ch.values if isinstance(ch, slerp.Channel) else ch.rotations, np.float64)
    interp = ch.interpolation if isinstance(ch, slerp.Channel) else ch.method
    if len(t) == 1:
        return np.repeat(v[:1], len(ts), axis=0)
    tc = np.clip(ts, t[0], t[-1])
    k = np.clip(np.searchsorted(t, tc, side="right") - 1, 0, len(t) - 2)
    u = (tc - t[k]) / (t[k + 1] - t[k])
    if interp == "step":
        return np.where((u >= 1)[:, None], v[k + 1], v[k])
    if v.shape[1] == 4:
        assert interp in (None, "slerp"), interp
        return _slerp_np(v[k], v[k + 1], u)
    assert interp in (None, "linear"), interp
    return (1 - u)[:, None] * v[k] + u[:, None] * v[k + 1]


def _quat_mat(q):
    x, y, z, w = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def _local(clip, ts, own):
    """Per joint the local (M, 4, 4) matrices; ``own``: evaluate the channels here (the
    simplified clip), else through the library (the original's keys are its samples)."""
    sk = clip.skeleton
    if not own:
        p = clip.sample(ts)
        rots, trs, scs = p.rotations, p.translations, p.scales
    else:
        m = len(ts)
        rots = np.broadcast_to(sk.rotations, (m, len(sk), 4)).copy()
        trs = np.broadcast_to(sk.translations, (m, len(sk), 3)).copy()
        scs = np.broadcast_to(sk.scales, (m, len(sk), 3)).copy()
        for (jn, path), ch in clip.channels.items():
            j = sk.index(jn)
            {"rotation": rots, "translation": trs, "scale": scs}[path][:, j] = _eval(ch, ts)
    out = []
    for j in range(len(sk)):
        a = np.zeros((len(ts), 4, 4))
        a[:, :3, :3] = _quat_mat(rots[:, j]) * scs[:, j, None, :]
        a[:, :3, 3] = trs[:, j]
        a[:, 3, 3] = 1
        out.append(a)
    return out


def _vertices(clip, ts, own, unit=1.0, shell=SHELL):
    """(M, J, 4, 3) object-space joint and shell vertices, metres."""
    sk = clip.skeleton
    loc = _local(clip, ts, own)
    world: list[np.ndarray] = []
    for j, p in enumerate(sk.parents):
        world.append(loc[j] if p < 0 else world[p] @ loc[j])
    w = np.stack(world, axis=1)
    w[..., :3, 3] *= unit
    pos = w[..., :3, 3]
    axes = np.swapaxes(w[..., :3, :3], -1, -2)  # rows: the local x, y, z axes in world
    return np.concatenate([pos[..., None, :], pos[..., None, :] + shell * axes], axis=-2)


def _error(original, simplified, ts, *, unit=1.0, unit_b=None, own=True, shell=SHELL):
    """The test's measurement: (M, J) largest vertex distance, metres."""
    a = _vertices(original, ts, False, unit, shell)
    b = _vertices(simplified, ts, own, unit if unit_b is None else unit_b, shell)
    idx = [simplified.skeleton.index(n) for n in original.skeleton.names]
    return np.linalg.norm(a - b[:, idx], axis=-1).max(axis=-1)


def _frames(clip):
    return np.unique(np.concatenate([np.asarray(c.times) for c in clip.channels.values()]))


def _slice(clip, t_end):
    """The clip's channels up to ``t_end`` (a shorter clip for the slower cases)."""
    by = {p: {} for p in ("rotation", "translation", "scale")}
    for (jn, path), c in clip.channels.items():
        t = np.asarray(c.times)
        k = t <= t_end
        v = np.asarray(c.values if isinstance(c, slerp.Channel) else c.rotations)
        by[path][jn] = slerp.Channel(t[k], v[k], getattr(c, "interpolation", None))
    return slerp.Clip(clip.skeleton, by["rotation"], by["translation"], by["scale"], name=clip.name)


@pytest.fixture(scope="module")
def cmu():
    return sio.read(CMU).clips[0]


@pytest.fixture(scope="module")
def fox():
    return sio.read(FOX).clips


@pytest.fixture(scope="module")
def freebvh():
    return sio.read(FREEBVH).clips[0]


def _check(clip, tol, unit=1.0, **kw):
    new, res = slerp.simplify_clip(clip, tol, metres_per_unit=unit, **kw)
    ts = _frames(clip)
    err = _error(clip, new, ts, unit=unit)
    assert err.max() <= tol + 1e-9, (err.max(), tol)
    # the library's own report agrees with the test's measurement
    np.testing.assert_allclose(res.max_error, err.max(), rtol=1e-6, atol=1e-12)
    assert res.keys_after < res.keys_before
    return new, res, err


# --- the bound --------------------------------------------------------------------------------


def test_cmu_full_clip_1cm(cmu):
    new, res, err = _check(cmu, 0.01, CMU_UNIT)
    rb, ra = res.keys("rotation")
    assert ra < 0.2 * rb
    # the root translation is reduced too, under the same bound
    tb, ta = res.keys("translation")
    assert 0 < ta < tb
    f, j = np.unravel_index(int(np.argmax(err)), err.shape)
    assert res.joint == cmu.skeleton.names[j]


@pytest.mark.parametrize("tol", [0.001, 0.003])
def test_cmu_slice_tighter(cmu, tol):
    _check(_slice(cmu, 4.0), tol, CMU_UNIT)


@pytest.mark.parametrize("tol", [0.002, 0.01, 0.03])
def test_freebvh(freebvh, tol):
    _check(freebvh, tol, 0.01)


@pytest.mark.parametrize("tol", [0.001, 0.01])
def test_fox_every_clip(fox, tol):
    for clip in fox:
        _check(clip, tol)


def test_no_refit_and_quantized(fox, freebvh):
    for kw in ({"refit": False}, {"quantize": "int16"}):
        _check(fox[1], 0.01, **kw)
    _check(freebvh, 0.1, 0.01, quantize="int8")
    # int8 steps of ~0.5° at every joint of a 100-unit fox cannot hold 1 cm: said, not hidden
    with pytest.raises(slerp.InvalidArgumentError, match="int8 rotations cannot hold"):
        slerp.simplify_clip(fox[1], "1cm", quantize="int8")


def _moved_keys(clip, new):
    """Per reduced channel of ``new``: how many of its keys differ from ``clip``'s sample at
    the same time (a rotation up to its sign), and how many keys it has."""
    moved = total = 0
    for key, ch in new.channels.items():
        orig = clip.channels[key]
        t = np.asarray(ch.times)
        if len(t) < 2:
            continue
        ot = np.asarray(orig.times)
        idx = np.searchsorted(ot, t)
        assert np.array_equal(ot[idx], t), key  # keys at the original's frames
        v = np.asarray(ch.values if isinstance(ch, slerp.Channel) else ch.rotations)
        o = np.asarray(orig.values if isinstance(orig, slerp.Channel) else orig.rotations)[idx]
        d = np.abs(v - o).max(-1)
        if v.shape[1] == 4:
            d = np.minimum(d, np.abs(v + o).max(-1))
        moved += int((d > 1e-12).sum())
        total += len(t)
    return moved, total


def test_no_refit_keeps_samples_and_refit_moves_keys(freebvh):
    """``refit=False``: every key is the original's sample at its time; the default refits
    (keys move off the samples) and keeps fewer keys under the same bound."""
    plain, rp = slerp.simplify_clip(freebvh, "1cm", metres_per_unit=0.01, refit=False)
    fitted, rf = slerp.simplify_clip(freebvh, "1cm", metres_per_unit=0.01)
    moved, total = _moved_keys(freebvh, plain)
    assert moved == 0 and total > 0
    moved, total = _moved_keys(freebvh, fitted)
    assert moved > 0.2 * total, (moved, total)
    assert rf.keys("rotation")[1] < rp.keys("rotation")[1]
    assert max(rp.max_error, rf.max_error) <= 0.01


def test_scales_in_play(freebvh):
    """A joint whose scale moves (uniform and not) is reduced under the same bound."""
    sk = freebvh.skeleton
    spine = next(n for n in sk.names if n.endswith("Spine1"))
    arm = next(n for n in sk.names if n.endswith("LeftForeArm"))
    t = _frames(freebvh)
    ch = dict(freebvh.channels)
    s = 1 + 0.1 * np.sin(3 * t)
    ch[(spine, "scale")] = slerp.Channel(t, np.stack([s, s, s], -1))
    ch[(arm, "scale")] = slerp.Channel(t, np.stack([s, 1 + 0 * s, 2 - s], -1))
    by = {p: {} for p in ("rotation", "translation", "scale")}
    for (jn, path), c in ch.items():
        by[path][jn] = c
    clip = slerp.Clip(sk, by["rotation"], by["translation"], by["scale"], name="scaled")
    new, res, _ = _check(clip, 0.005, 0.01)
    sb, sa = res.keys("scale")
    assert sb == 2 * len(t) and sa < sb


def test_cubicspline_measured_between_frames(fox):
    """A CUBICSPLINE input: the bound holds densely between its keys, not only at them."""
    walk = fox[1]
    by = {p: {} for p in ("rotation", "translation", "scale")}
    for (jn, path), c in walk.channels.items():
        t, v = np.asarray(c.times), np.asarray(c.values)
        if len(t) < 3:
            by[path][jn] = c
            continue
        d = np.gradient(v, t, axis=0)
        by[path][jn] = slerp.Channel(t, v, "cubicspline", in_tangents=d, out_tangents=d)
    clip = slerp.Clip(walk.skeleton, by["rotation"], by["translation"], by["scale"], name="cs")
    # the fox is about 100 units long: 5 cm is a few parts in 10^4 of it
    new, res = slerp.simplify_clip(clip, 0.05)
    keys = _frames(clip)
    dense = np.unique(np.concatenate([np.linspace(a, b, 13) for a, b in zip(keys, keys[1:])]))
    err = _error(clip, new, dense)
    assert err.max() <= 0.05 + 1e-9
    assert res.max_error >= err.max() - 1e-6  # the library measured at least as densely
    # (the output is slerp / linear: a sparse cubic input gets more, linear, keys)
    assert all(
        getattr(c, "interpolation", None) in ("slerp", "linear") for c in new.channels.values()
    )
    # between its keys the curve is far from its chords: the keys alone would not have held it
    chord = slerp.Clip(
        clip.skeleton,
        {
            j: slerp.Channel(c.times, c.values)
            for (j, p), c in clip.channels.items()
            if p == "rotation"
        },
        {
            j: slerp.Channel(c.times, c.values)
            for (j, p), c in clip.channels.items()
            if p == "translation"
        },
        name="chords",
    )
    assert _error(clip, chord, dense, own=True).max() > 0.05


def test_joint_override_honoured(fox):
    survey = fox[0]
    head = "b_Head_05"
    j = survey.skeleton.index(head)
    _, _, plain = _check(survey, 0.01)
    assert plain[:, j].max() > 0.001  # the override has something to do
    new, res = slerp.simplify_clip(survey, "1cm", joint_tolerances={head: "1mm"})
    err = _error(survey, new, _frames(survey))
    assert err[:, j].max() <= 0.001 + 1e-12
    assert err.max() <= 0.01 + 1e-12
    assert res.tolerances[head] == pytest.approx(0.001)


# --- files ------------------------------------------------------------------------------------


def test_glb_written_and_read_back(tmp_path, fox):
    doc = sio.read(FOX)
    # int16 steps (~0.003°) move the 100-unit fox's paws by a few mm: 2 cm with int16
    for q, tol in ((None, 0.005), ("int16", 0.02)):
        out = tmp_path / f"fox_{q}.glb"
        r = slerp.keyframes.simplify_clips_to(out, doc, tol, quantize=q)
        back = sio.read(out).clips
        for orig, res in zip(fox, r.clips):
            b = next(c for c in back if c.name == orig.name)
            err = _error(orig, b, res.times, own=False)
            assert err.max() <= tol + 1e-9
            np.testing.assert_allclose(err.max(), res.max_error, rtol=1e-6)
        assert r.bytes_after < r.bytes_before
        assert_valid([out])


def test_bvh_to_glb_int16(tmp_path, freebvh):
    doc = sio.read(FREEBVH)
    out = tmp_path / "free.glb"
    r = slerp.keyframes.simplify_clips_to(out, doc, "1cm", bvh_unit="cm", quantize="int16")
    b = sio.read(out).clips[0]
    err = _error(freebvh, b, _frames(freebvh), unit=0.01, unit_b=1.0, own=False)
    assert err.max() <= 0.01 + 1e-9
    # the library measures at the glTF's float32 key times, the test at the BVH's own
    np.testing.assert_allclose(err.max(), r.clips[0].max_error, rtol=1e-5)
    assert_valid([out])


def test_cli_length_mode(tmp_path):
    out = tmp_path / "free.glb"
    res = CliRunner().invoke(
        main,
        [
            "simplify",
            str(FREEBVH),
            "-o",
            str(out),
            "--tolerance",
            "1cm",
            "--quantize",
            "int16",
            "--joint",
            "mixamorig:Head=2mm",
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    s = json.loads(res.output)
    assert s["mode"] == "object-space" and s["tolerance_m"] == pytest.approx(0.01)
    c = s["clips"][0]
    assert c["keys_after"] < c["keys_before"] and c["max_error_m"] <= 0.01
    assert s["bytes_after"] < s["bytes_before"] and out.exists()
    text = CliRunner().invoke(
        main, ["simplify", str(FREEBVH), "-o", str(tmp_path / "b.glb"), "--tolerance", "2cm"]
    )
    assert text.exit_code == 0 and "largest error" in text.output and "frame" in text.output


@pytest.mark.parametrize(
    ("args", "msg"),
    [
        (["--tolerance", "0.5deg", "--quantize", "int16"], "--quantize applies to a length"),
        (["--tolerance", "1cm", "--method", "squad"], "--method applies to an angle"),
        (["--tolerance", "1cm", "--joint", "nope"], "NAME=LENGTH"),
        (["--tolerance", "1cm", "--joint", "Hips=1deg"], "length is needed"),
    ],
)
def test_cli_option_errors(tmp_path, args, msg):
    res = CliRunner().invoke(main, ["simplify", str(FREEBVH), "-o", str(tmp_path / "x.glb"), *args])
    assert res.exit_code == 1 and msg in res.output, res.output


def test_errors(tmp_path, fox):
    with pytest.raises(slerp.InvalidArgumentError, match="length"):
        slerp.simplify_clip(fox[0], "1deg")
    with pytest.raises(slerp.InvalidArgumentError, match="not in the skeleton"):
        slerp.simplify_clip(fox[0], "1cm", joint_tolerances={"nope": "1mm"})
    with pytest.raises(slerp.InvalidArgumentError, match="quantize"):
        slerp.simplify_clip(fox[0], "1cm", quantize="int12")
    with pytest.raises(sio.FormatError, match="BVH stores one frame"):
        slerp.keyframes.simplify_clips_to(tmp_path / "x.bvh", sio.read(FREEBVH), "1cm")
    with pytest.raises(sio.FormatError, match="rotation tracks only"):
        slerp.keyframes.simplify_clips_to(tmp_path / "x.json", sio.read(FREEBVH), "1cm")


def test_zero_tolerance_keeps_the_clip_exactly(freebvh):
    clip = _slice(freebvh, 0.5)
    new, res = slerp.simplify_clip(clip, 0.0, metres_per_unit=0.01)
    assert res.max_error == 0.0  # the library's measurement: the same numbers, exactly
    assert _error(clip, new, _frames(clip), unit=0.01).max() <= 1e-12


def test_cli_report(tmp_path):
    pytest.importorskip("matplotlib")
    page = tmp_path / "r.html"
    res = CliRunner().invoke(
        main,
        [
            "simplify",
            str(FREEBVH),
            "-o",
            str(tmp_path / "f.glb"),
            "--tolerance",
            "1cm",
            "--report",
            str(page),
        ],
    )
    assert res.exit_code == 0, res.output
    text = page.read_text()
    assert text.count("<svg") == 1 and "kept keys" in text and "http" not in text.split("<svg")[0]
    data = json.loads(text.split("id='simplify-data'>")[1].split("</script>")[0])
    assert data[0]["max_error_m"] <= 0.01 and data[0]["keys_after"] < data[0]["keys_before"]


def test_cli_folder(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    (src / "a.bvh").write_bytes(FREEBVH.read_bytes())
    (src / "b.bvh").write_bytes(FREEBVH.read_bytes())
    res = CliRunner().invoke(
        main,
        [
            "simplify",
            str(src),
            "-o",
            str(tmp_path / "out"),
            "--tolerance",
            "2cm",
            "--out-format",
            "glb",
            "--jobs",
            "1",
            "--json",
        ],
    )
    assert res.exit_code == 0, res.output
    rows = json.loads(res.output)
    files = rows["files"] if isinstance(rows, dict) else rows
    assert len(files) == 2 and all(f["status"] == "ok" for f in files)
    assert all(f["keys_after"] < f["keys_before"] for f in files)
    for name in ("a.glb", "b.glb"):
        b = sio.read(tmp_path / "out" / name).clips[0]
        err = _error(sio.read(FREEBVH).clips[0], b, _frames(b), unit=0.01, unit_b=1.0, own=False)
        assert err.max() <= 0.02 + 1e-6
