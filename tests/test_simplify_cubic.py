"""Object-space simplification with CUBICSPLINE output (issue 14, ``cubic=True``): fewer keys
than linear keys at the same bound, measured by the test's own glTF evaluation (its own
Hermite and slerp, written here from the specification) and its own forward kinematics, on
the glb written and read back; and a CUBICSPLINE *input* measured densely between its keys."""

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
from test_simplify_world import _quat_mat, _slerp_np

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
FREEBVH = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
CMU_UNIT = 0.05644
SHELL = 0.03


# --- the test's own evaluation of glTF channels -----------------------------------------------


def _eval(ch, ts):
    """A STEP / LINEAR / CUBICSPLINE glTF channel at ``ts`` (clamped), from the specification:
    CUBICSPLINE is ``(2u³−3u²+1) v_k + Δ(u³−2u²+u) b_k + (−2u³+3u²) v_{k+1} + Δ(u³−u²) a_{k+1}``,
    a rotation normalised after."""
    t = np.asarray(ch.times, dtype=np.float64)
    v = np.asarray(ch.values if isinstance(ch, slerp.Channel) else ch.rotations, np.float64)
    interp = ch.interpolation if isinstance(ch, slerp.Channel) else ch.method
    if len(t) == 1:
        return np.repeat(v[:1], len(ts), axis=0)
    tc = np.clip(ts, t[0], t[-1])
    k = np.clip(np.searchsorted(t, tc, side="right") - 1, 0, len(t) - 2)
    dt = t[k + 1] - t[k]
    u = (tc - t[k]) / dt
    if interp == "step":
        return np.where((u >= 1)[:, None], v[k + 1], v[k])
    if interp == "cubicspline":
        a, b = np.asarray(ch.in_tangents), np.asarray(ch.out_tangents)
        u2, u3 = u * u, u * u * u
        h = [2 * u3 - 3 * u2 + 1, dt * (u3 - 2 * u2 + u), 3 * u2 - 2 * u3, dt * (u3 - u2)]
        p = h[0][:, None] * v[k] + h[1][:, None] * b[k] + h[2][:, None] * v[k + 1]
        p = p + h[3][:, None] * a[k + 1]
        if v.shape[1] == 4:
            p = p / np.linalg.norm(p, axis=-1, keepdims=True)
        return p
    if v.shape[1] == 4:
        assert interp in (None, "slerp"), interp
        return _slerp_np(v[k], v[k + 1], u)
    assert interp in (None, "linear"), interp
    return (1 - u)[:, None] * v[k] + u[:, None] * v[k + 1]


def _vertices(clip, ts, own, unit=1.0):
    """(M, J, 4, 3) object-space joint and shell vertices (metres); ``own``: the channels
    evaluated here, else by the library (the original: its samples)."""
    sk = clip.skeleton
    m = len(ts)
    if own:
        rots = np.broadcast_to(sk.rotations, (m, len(sk), 4)).copy()
        trs = np.broadcast_to(sk.translations, (m, len(sk), 3)).copy()
        scs = np.broadcast_to(sk.scales, (m, len(sk), 3)).copy()
        for (jn, path), ch in clip.channels.items():
            j = sk.index(jn)
            {"rotation": rots, "translation": trs, "scale": scs}[path][:, j] = _eval(ch, ts)
    else:
        p = clip.sample(ts)
        rots, trs, scs = p.rotations, p.translations, p.scales
    world: list[np.ndarray] = []
    for j, par in enumerate(sk.parents):
        a = np.zeros((m, 4, 4))
        a[:, :3, :3] = _quat_mat(rots[:, j]) * scs[:, j, None, :]
        a[:, :3, 3] = trs[:, j]
        a[:, 3, 3] = 1
        world.append(a if par < 0 else world[par] @ a)
    w = np.stack(world, axis=1)
    w[..., :3, 3] *= unit
    pos = w[..., :3, 3]
    axes = np.swapaxes(w[..., :3, :3], -1, -2)
    return np.concatenate([pos[..., None, :], pos[..., None, :] + SHELL * axes], axis=-2)


def _error(original, simplified, ts, *, unit=1.0, unit_b=None):
    """The test's measurement (M, J), metres: the original through the library (its samples,
    played as the library plays them), the simplified clip evaluated here."""
    a = _vertices(original, ts, False, unit)
    b = _vertices(simplified, ts, True, unit if unit_b is None else unit_b)
    idx = [simplified.skeleton.index(n) for n in original.skeleton.names]
    return np.linalg.norm(a - b[:, idx], axis=-1).max(axis=-1)


def _frames(clip):
    return np.unique(np.concatenate([np.asarray(c.times) for c in clip.channels.values()]))


def _cubic(clip):
    return [
        k for k, c in clip.channels.items() if getattr(c, "interpolation", None) == "cubicspline"
    ]


@pytest.fixture(scope="module")
def freebvh():
    return sio.read(FREEBVH).clips[0]


# --- the bound, on the file written ---------------------------------------------------------------


# int16 at 0.1 cm: at 1 cm the pruned linear keys are already so few that no int16 channel
# (tangents clamped to [-1, 1]) goes cubic
@pytest.mark.parametrize(("quantize", "tol"), [(None, 0.01), ("int16", 0.001)])
def test_cmu_glb_cubic(tmp_path, quantize, tol):
    doc = sio.read(CMU)
    orig = doc.clips[0]
    res = {}
    for cubic in (False, True):
        out = tmp_path / f"cmu_{cubic}.glb"
        res[cubic] = r = slerp.keyframes.simplify_clips_to(
            out, doc, tol, bvh_unit=CMU_UNIT, quantize=quantize, cubic=cubic
        )
        assert_valid([out])
    lin, cub = res[False].clips[0], res[True].clips[0]
    assert lin.cubic_channels == 0
    assert cub.keys_after < lin.keys_after
    back = sio.read(tmp_path / "cmu_True.glb").clips[0]
    went = _cubic(back)
    assert len(went) == cub.cubic_channels > 0
    # a cubic key counts once: the summary's keys are the file's key times
    assert cub.keys_after == sum(len(c.times) for c in back.channels.values())
    # the bound, measured here at every original frame (the BVH's frame times)
    frames = _frames(orig)
    err = _error(orig, back, frames, unit=CMU_UNIT, unit_b=1.0)
    assert err.max() <= tol + 1e-9, err.max()
    # the library measures at the glTF's float32 key times, the test at the BVH's own (a
    # float32 time is off by up to 6e-8 relative, ~1.4e-6 s at 01_01's 23 s; a vertex moving
    # at up to ~3 m/s moves by ~4e-6 m in that time)
    np.testing.assert_allclose(err.max(), r.clips[0].max_error, rtol=0, atol=5e-6)
    # between frames the file plays as written: the library's playback of the read-back clip
    # is the specification's Hermite (evaluated here), and the error there is reported
    mid = (frames[:-1] + frames[1:]) / 2
    ours = _vertices(back, mid, True)
    lib = _vertices(back, mid, False)
    assert np.abs(ours - lib).max() < 1e-6
    # and a cubic curve does not swing between the samples it meets: the core checks the
    # subtree halfway between frames too, against the input played linearly there (the BVH's
    # own playback); the file's float32 may move that by a few micrometres (not re-measured)
    mid_err = _error(orig, back, mid, unit=CMU_UNIT, unit_b=1.0)
    assert mid_err.max() <= tol + 1e-6, mid_err.max()
    if quantize is not None:
        acc = json.loads(_json_chunk(tmp_path / "cmu_True.glb"))
        # every CUBICSPLINE rotation output, its tangents included, stays normalised int16;
        # LINEAR ones take their own storage, int16 or int8 (storage.choose_bits)
        samplers = acc["animations"][0]["samplers"]
        rot = {
            c["sampler"]
            for c in acc["animations"][0]["channels"]
            if c["target"]["path"] == "rotation"
        }

        def types(interp):
            return {
                acc["accessors"][samplers[s]["output"]]["componentType"]
                for s in rot
                if samplers[s].get("interpolation", "LINEAR") == interp
            }

        assert types("CUBICSPLINE") == {5122}
        assert types("LINEAR") <= {5120, 5122}


def _json_chunk(path):
    b = Path(path).read_bytes()
    n = int.from_bytes(b[12:16], "little")
    return b[20 : 20 + n]


@pytest.mark.parametrize("tol", [0.002, 0.01])
def test_freebvh_cubic(freebvh, tol):
    lin, rl = slerp.simplify_clip(freebvh, tol, metres_per_unit=0.01)
    new, res = slerp.simplify_clip(freebvh, tol, metres_per_unit=0.01, cubic=True)
    assert res.keys_after < rl.keys_after
    assert res.cubic_channels == len(_cubic(new)) > 0
    err = _error(freebvh, new, _frames(freebvh), unit=0.01)
    assert err.max() <= tol + 1e-9
    np.testing.assert_allclose(res.max_error, err.max(), rtol=1e-6, atol=1e-12)
    # cubic=False is what the default gives
    assert rl.cubic_channels == 0 and not _cubic(lin)


def test_freebvh_glb_int8(tmp_path, freebvh):
    """int8 tangents hold ±1 in steps of 1/127: clamped and rounded inside the fit, so the
    file keeps int8 (no FLOAT fallback, no warning: pytest turns warnings into errors)."""
    doc = sio.read(FREEBVH)
    out = tmp_path / "free8.glb"
    r = slerp.keyframes.simplify_clips_to(
        out, doc, "10cm", bvh_unit="cm", quantize="int8", cubic=True
    )
    back = sio.read(out).clips[0]
    err = _error(freebvh, back, _frames(freebvh), unit=0.01, unit_b=1.0)
    assert err.max() <= 0.1 + 1e-9
    np.testing.assert_allclose(err.max(), r.clips[0].max_error, rtol=1e-5)
    assert_valid([out])


# --- a CUBICSPLINE input ------------------------------------------------------------------------


def test_cubicspline_input_measured_densely(tmp_path, freebvh):
    """A glb with CUBICSPLINE channels (made by with_clips): simplified with and without cubic
    output, the bound holds densely between its keys (12 points an interval), not only at them."""
    sk = freebvh.skeleton
    src = tmp_path / "src.glb"
    sio.write(src, sio.read(FREEBVH), bvh_unit="cm")
    doc = sio.read(src)
    base = doc.clips[0]
    by = {p: {} for p in ("rotation", "translation", "scale")}
    for (jn, path), c in base.channels.items():
        t, v = np.asarray(c.times)[::4], np.asarray(c.values)[::4]
        if len(t) < 3:
            by[path][jn] = c
            continue
        d = np.gradient(v, t, axis=0)
        by[path][jn] = slerp.Channel(t, v, "cubicspline", in_tangents=d, out_tangents=d)
    clip = slerp.Clip(base.skeleton, by["rotation"], by["translation"], by["scale"], name=base.name)
    cs = tmp_path / "cs.glb"
    sio.write(cs, sio.with_clips(doc, [clip]))
    assert_valid([cs])
    cdoc = sio.read(cs)
    orig = cdoc.clips[0]
    assert len(_cubic(orig)) > 0
    keys = _frames(orig)
    dense = np.unique(np.concatenate([np.linspace(a, b, 13) for a, b in zip(keys, keys[1:])]))
    tol = 0.005
    kept = {}
    for cubic in (False, True):
        out = tmp_path / f"cs_{cubic}.glb"
        r = slerp.keyframes.simplify_clips_to(out, cdoc, tol, cubic=cubic)
        back = sio.read(out).clips[0]
        err = _error(orig, back, dense)
        assert err.max() <= tol + 1e-9, (cubic, err.max())
        assert r.max_error >= err.max() - 1e-6  # the library measured at least as densely
        kept[cubic] = r.clips[0].keys_after
        assert (len(_cubic(back)) > 0) == cubic
        assert_valid([out])
    assert kept[True] < kept[False]
    assert sk.names == orig.skeleton.names


# --- the CLI ------------------------------------------------------------------------------------


def test_cli_cubic(tmp_path):
    out = tmp_path / "o.glb"
    r = CliRunner().invoke(
        main,
        ["simplify", str(FREEBVH), "-o", str(out), "--tolerance", "1cm", "--cubic", "--json"],
    )
    assert r.exit_code == 0, r.output
    s = json.loads(r.output)
    assert s["cubic"] is True
    c = s["clips"][0]
    assert c["cubic_channels"] == len(_cubic(sio.read(out).clips[0])) > 0
    assert s["max_error_m"] <= 0.01
    r = CliRunner().invoke(
        main, ["simplify", str(FREEBVH), "-o", str(out), "--tolerance", "1cm", "--cubic"]
    )
    assert r.exit_code == 0 and "channels CUBICSPLINE" in r.output, r.output
    r = CliRunner().invoke(
        main,
        [
            "simplify",
            str(FREEBVH),
            "-o",
            str(tmp_path / "a.json"),
            "--tolerance",
            "0.5deg",
            "--cubic",
        ],
    )
    assert r.exit_code != 0 and "--cubic applies to a length tolerance" in r.output, r.output
