"""slerp.edit against three.js itself (issue 25): trim vs ``AnimationUtils.subclip`` when both
ends fall on keys (three's end frame is exclusive, and it moves the clip to start at 0), and
additive layers in three.js's convention vs ``AnimationUtils.makeClipAdditive`` played by an
``AnimationMixer`` on LINEAR clips (three.js stores float32: agreement to float32).

The same page and skip rules as tests/test_threejs_playback.py (its probe bundle, headless
Chromium through Playwright).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import slerp
from test_threejs_playback import probe  # noqa: F401  (the page fixture)

pytestmark = pytest.mark.xdist_group("browser")

FPS = 30.0


def _clip(seed: int, frames: int = 31) -> slerp.Clip:
    """Three joints, LINEAR rotation / translation / scale keys on a 30 fps grid (float32
    values, so three.js holds them exactly)."""
    rng = np.random.default_rng(seed)
    sk = slerp.Skeleton(["a", "b", "c"], [-1, 0, 1], translations=[[0, 0, 0], [0, 1, 0], [0, 1, 0]])
    t = np.arange(frames) / FPS
    rot = {}
    for n in "abc":
        rv = np.cumsum(rng.normal(size=(frames, 3)) * 0.15, axis=0)
        q = Rotation.from_rotvec(rv).as_quat().astype(np.float32).astype(np.float64)
        rot[n] = (t, q / np.linalg.norm(q, axis=1)[:, None])
    tr = {"a": (t, rng.normal(size=(frames, 3)).astype(np.float32).astype(np.float64))}
    sc = {"b": (t, rng.uniform(0.5, 1.5, (frames, 3)).astype(np.float32).astype(np.float64))}
    return slerp.Clip(sk, rotations=rot, translations=tr, scales=sc, name="c")


def _tracks(clip: slerp.Clip) -> list[dict]:
    kind = {
        "rotation": ("quaternion", "quaternion"),
        "translation": ("position", "vector"),
        "scale": ("scale", "vector"),
    }
    out = []
    for (joint, path), ch in clip.channels.items():
        prop, typ = kind[path]
        out.append(
            {
                "name": f"{joint}.{prop}",
                "type": typ,
                "times": [float(x) for x in ch.times],
                "values": [float(x) for x in np.asarray(ch.values).reshape(-1)],
                "joint": joint,
                "path": path,
            }
        )
    return out


@pytest.mark.parametrize(("first", "last"), [(0, 31), (5, 20), (12, 13)])
def test_trim_on_keys_equals_threejs_subclip(probe, first, last):  # noqa: F811
    page, problems = probe
    clip = _clip(1)
    tracks = _tracks(clip)
    sub = page.evaluate(
        "([tr, a, b, fps]) => slerpProbe.subclip(tr, a, b, fps)", [tracks, first, last, FPS]
    )
    assert problems == []
    # three keeps frames first .. last − 1 and starts the result at 0
    ours = clip.trim(first / FPS, (last - 1) / FPS, rebase=True) if last - 1 > first else None
    prop = {"quaternion": "rotation", "position": "translation", "scale": "scale"}
    for t3 in sub:
        joint, p = t3["name"].split(".")
        times = np.array(t3["times"])
        vals = np.array(t3["values"]).reshape(times.shape[0], -1)
        if ours is None:  # one frame: three keeps one key
            assert times.shape[0] == 1
            continue
        ch = ours.channel(joint, prop[p])
        np.testing.assert_allclose(times, ch.times, atol=1e-6)  # float32 times in three
        np.testing.assert_allclose(vals, ch.values, atol=1e-7)


@pytest.mark.parametrize("weight", [1.0, 0.4])
def test_additive_threejs_convention_equals_makeclipadditive_and_the_mixer(probe, weight):  # noqa: F811
    page, problems = probe
    clip = _clip(2)
    base_clip = _clip(3)
    base = base_clip.sample(0.2)
    ref_frame = 7
    objects = [
        {
            "name": n,
            "position": base.translations[j].tolist(),
            "quaternion": base.rotations[j].tolist(),
            "scale": base.scales[j].tolist(),
        }
        for j, n in enumerate(clip.skeleton.names)
    ]
    times = [0.0, 0.35, 1 / 3, 0.71, 1.0]
    three = page.evaluate(
        "([o, tr, r, fps, w, ts]) => slerpProbe.additive(o, tr, r, fps, w, ts)",
        [objects, _tracks(clip), ref_frame, FPS, weight, times],
    )
    assert problems == []
    add = clip.make_additive(ref_frame / FPS, convention="threejs")
    # as the mixer plays it: the delta interpolated, then applied
    pose = slerp.edit.sample_additive(base, add, np.array(times), weight)
    # the clip: the same at its keys (and everywhere at weight 1)
    keys = np.array([t for t in times if abs(t * FPS - round(t * FPS)) < 1e-9])
    at_keys = slerp.edit.apply_additive(base, add, weight).sample(keys)
    np.testing.assert_allclose(
        at_keys.rotations, slerp.edit.sample_additive(base, add, keys, weight).rotations, atol=1e-12
    )
    for k, frame in enumerate(three):
        for j, n in enumerate(clip.skeleton.names):
            got = frame[n]
            assert slerp.angle_between(pose.rotations[k, j], got["quaternion"]) <= 1e-6, (k, n)
            np.testing.assert_allclose(pose.translations[k, j], got["position"], atol=1e-6)
            np.testing.assert_allclose(pose.scales[k, j], got["scale"], atol=1e-6)
