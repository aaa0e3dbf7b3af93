"""slerp.keyframes: resample and simplify, measured by the tests themselves: resampled tracks
pass through the original keys at their times; simplified tracks stay within the tolerance at
every original frame (on real files and on an accelerating rotation), with fewer keys — unlike
a neighbour-only check in the style of gltf-transform's resample, which is shown here to
exceed its own tolerance many times over."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
import slerp.io as sio
from conftest import rot_angle
from slerp import keyframes as ops
from slerp.errors import InvalidArgumentError
from slerp.options import SIMPLIFY_METHODS

DATA = Path(__file__).resolve().parent / "data"
FOX = DATA / "gltf/khronos/Fox.glb"
CMU = DATA / "bvh/cmu/01_01.bvh"


def same_up_to_sign(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return np.all((a == b).all(axis=-1) | (a == -b).all(axis=-1))


# --- selection ---------------------------------------------------------------------------


def test_select_by_name_and_glob():
    doc = sio.read(FOX)
    assert len(ops.select(doc, ["Walk/*"])) == 20
    assert [t.name for t in ops.select(doc, ["Run/b_Tail02_013"])] == ["Run/b_Tail02_013"]
    with pytest.raises(slerp.SlerpError, match="no track matches 'nope'"):
        ops.select(doc, ["nope"])


# --- resample -----------------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["squad", "slerp", "bezier", None])
def test_resample_gltf_passes_through_every_key(tmp_path, method):
    doc = sio.read(FOX)
    new, report = ops.resample(doc, 60, method=method)
    assert len(report) == 60
    for a, b in zip(doc.tracks, new.tracks):
        assert b.method == "slerp"  # LINEAR samples
        # the original key times are samples, with the keys themselves as values
        idx = np.searchsorted(b.times, a.times)
        np.testing.assert_array_equal(b.times[idx], a.times)
        assert same_up_to_sign(b.rotations[idx], a.rotations)
        # and the samples in between are the chosen curve's
        want = slerp.Track(a.times, a.rotations, method or a.method, extrapolate="clamp")
        assert np.max(rot_angle(want(b.times), b.rotations)) < 1e-12
        assert np.all(np.diff(b.times) <= 1 / 60 + 1e-6)
    # written as glTF and read back: the keys survive (float32)
    sio.write(tmp_path / "r.glb", new)
    back = sio.read(tmp_path / "r.glb")
    for a, b in zip(doc.tracks, back.tracks):
        lin = slerp.Track(b.times, b.rotations, "slerp", extrapolate="clamp")
        assert np.max(rot_angle(lin(a.times), a.rotations)) < 1e-6


def test_resample_grid_only_and_by_angle():
    doc = sio.read(DATA / "gltf/khronos/SimpleSkin.gltf")
    (a,) = doc.tracks
    t = ops.resample_times(a, 10, keep_keys=False)
    np.testing.assert_allclose(t, np.arange(56) / 10, atol=1e-12)
    t2 = ops.resample_times(a, 10, by="angle", keep_keys=False)
    assert len(t2) == len(t) and t2[0] == a.times[0] and t2[-1] == a.times[-1]
    steps = rot_angle(a.to_track()(t2[:-1]), a.to_track()(t2[1:]))
    moving = steps[steps > 1e-9]
    # equal angles (the sampling is uniform in the angle between keys; at most the last
    # step of the track, cut short, differs)
    assert np.mean(np.abs(moving - np.median(moving)) < 1e-6 * np.median(moving)) > 0.9
    # a key between grid points: the end time is added so the duration is kept
    tr = sio.RotationTrack("x", [0, 0.33], slerp.from_axis_angle([0, 0, 1], [0, 1.0]))
    assert ops.resample_times(tr, 10, keep_keys=False)[-1] == 0.33


def test_resample_cubicspline_samples_the_hermite_curve():
    doc = sio.read(DATA / "gltf/blender_io_roundtrip/01_cs_rotate.gltf")
    new, _ = ops.resample(doc, 30)
    (a,), (b,) = doc.tracks, new.tracks
    np.testing.assert_array_equal(b.rotations, a.to_track()(b.times))
    assert b.method == "slerp" and b.in_tangents is None


def test_resample_bvh_hits_every_other_frame_exactly(tmp_path):
    doc = sio.read(CMU)
    new, report = ops.resample(doc, 60, method="squad")
    assert new.frame_time == doc.frame_time * 2
    for a, b in zip(doc.tracks, new.tracks):
        assert len(b) == 1376
        np.testing.assert_array_equal(b.times, a.times[: 2 * len(b) : 2])
        assert same_up_to_sign(b.rotations, slerp.Track(a.times, a.rotations).rotations[::2])
    np.testing.assert_array_equal(new.positions[0].values, doc.positions[0].values[::2])
    out = tmp_path / "c60.bvh"
    sio.write(out, new)
    back = sio.read(out)
    assert back.frame_time == pytest.approx(0.0166666, abs=1e-12)
    src_rows = doc.source.values
    # the text of the kept frames is the original's, value for value
    np.testing.assert_array_equal(back.source.values, src_rows[: 2 * 1376 : 2])


def test_resample_bvh_upsampled_and_named_tracks(tmp_path):
    doc = sio.read(DATA / "bvh/bvh_python_tests/test_freebvh.bvh")
    new, report = ops.resample(doc, 60, method="squad", names=["mixamorig:Spine*"])
    assert {r[0] for r in report} == {"mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2"}
    for a, b in zip(doc.tracks, new.tracks):
        assert len(b) == 2 * len(a) - 1
        assert same_up_to_sign(b.rotations[::2], slerp.Track(a.times, a.rotations).rotations)
        m = "squad" if a.name.startswith("mixamorig:Spine") else "slerp"
        want = slerp.Track(a.times, a.rotations, m)(b.times)
        assert np.max(rot_angle(want, b.rotations)) < 1e-12
    sio.write(tmp_path / "up.bvh", new)
    assert len(sio.read(tmp_path / "up.bvh").tracks[0]) == 137
    with pytest.raises(sio.FormatError, match="--by angle"):
        ops.resample(doc, 60, by="angle")


# --- simplify ----------------------------------------------------------------------------------


def accelerating(n=601, turns=0.5, power=2):
    t = np.linspace(0.0, 2.0, n)
    angle = 2 * np.pi * turns * (t / 2) ** power
    axis = np.stack([np.sin(0.3 * t), np.zeros_like(t), np.cos(0.3 * t)], axis=1)  # drifting
    return t, slerp.from_axis_angle(axis, angle)


def neighbour_check(times, q, tol):
    """gltf-transform's resample test: key i goes if the slerp from the last key kept to key
    i+1 passes within tol of it — nothing checks the keys dropped before."""
    keep = [0]
    for i in range(1, len(times) - 1):
        p = keep[-1]
        u = (times[i] - times[p]) / (times[i + 1] - times[p])
        if rot_angle(slerp.slerp(q[p], q[i + 1], u), q[i]) > tol:
            keep.append(i)
    keep.append(len(times) - 1)
    return np.array(keep)


def measured_error(times, q, kt, kq, method):
    """The test's own measure: the kept keys interpolated at every original frame."""
    return rot_angle(slerp.Track(kt, kq, method, extrapolate="clamp")(times), q)


@pytest.mark.parametrize("method", ["slerp", "squad", "bezier", "nlerp", "step"])
def test_simplify_bound_on_an_accelerating_rotation(method):
    t, q = accelerating()
    tol = math.radians(0.1)
    keep, err = ops.simplify_keys(t, q, "0.1deg", method)
    assert keep[0] == 0 and keep[-1] == len(t) - 1
    e = measured_error(t, q, t[keep], q[keep], method)
    assert e.max() <= tol * (1 + 1e-12)
    np.testing.assert_allclose(err, e, atol=1e-12)
    # step holds each key, so it can drop a frame only where the motion is slow
    assert len(keep) < (len(t) / 4 if method != "step" else 0.95 * len(t))
    # it is (locally) minimal: removing any kept key breaks the bound somewhere
    for i in range(1, len(keep) - 1, max(1, len(keep) // 10)):
        k2 = np.delete(keep, i)
        assert measured_error(t, q, t[k2], q[k2], method).max() > tol


def test_neighbour_only_check_overshoots_where_ours_holds():
    t, q = accelerating(n=1201)
    tol = math.radians(0.1)
    nk = neighbour_check(t, q, tol)
    overshoot = measured_error(t, q, t[nk], q[nk], "slerp").max() / tol
    keep, _ = ops.simplify_keys(t, q, 0.1, "slerp")  # a bare number is degrees
    ours = measured_error(t, q, t[keep], q[keep], "slerp").max() / tol
    assert overshoot > 20  # the neighbour check ends up far beyond its own tolerance
    assert ours <= 1 + 1e-12


def test_simplify_keeps_all_keys_of_a_track_that_needs_them():
    rng = np.random.default_rng(3)
    q = slerp.unflip(slerp.normalize(rng.normal(size=(20, 4))))
    keep, _ = ops.simplify_keys(np.arange(20.0), q, "0.1°", "slerp")
    assert len(keep) == 20
    keep, _ = ops.simplify_keys(np.arange(20.0), np.tile([0, 0, 0, 1.0], (20, 1)), 0.0)
    assert keep.tolist() == [0, 19]


def test_simplify_keys_short_and_bad_inputs():
    for n in (0, 1, 2):
        keep, err = ops.simplify_keys(np.arange(float(n)), np.tile([0, 0, 0, 1.0], (n, 1)), 0.1)
        assert keep.tolist() == list(range(n)) and err.tolist() == [0.0] * n
    t = np.arange(4.0)
    q = np.tile([0, 0, 0, 1.0], (4, 1))
    with pytest.raises(InvalidArgumentError, match=r"shape \(4, 4\)"):
        ops.simplify_keys(t, q[:, :3], 0.1)
    with pytest.raises(InvalidArgumentError, match="max_rounds"):
        ops.simplify_keys(t, q, 0.1, max_rounds=0)
    with pytest.raises(InvalidArgumentError, match="held"):
        ops.simplify_keys(t, q, 0.1, "slerp", held=True)
    bad = q.copy()
    bad[2] = [0, 0, 0, 2.0]
    with pytest.raises(slerp.SlerpError, match=r"rotations\[2\]"):
        ops.simplify_keys(t, bad, 0.1)
    with pytest.raises(slerp.SlerpError, match="strictly increasing"):
        ops.simplify_keys(t[::-1], q, 0.1)


def test_simplify_keys_held_step_checks_before_each_key():
    # a held step holds each key up to the next: at the next kept key's time, just before it
    # jumps, it still shows the previous one, and that frame too stays within the bound
    t = np.linspace(0, 1, 41)
    q = slerp.from_axis_angle([0, 0, 1], np.radians(10 * t))
    tol = math.radians(0.5)
    keep, err = ops.simplify_keys(t, q, "0.5deg", "step", held=True)
    tr = slerp.Track(t[keep], q[keep], "step", extrapolate="clamp")
    before = rot_angle(tr(np.nextafter(t, -np.inf)), q)
    assert max(before.max(), rot_angle(tr(t), q).max()) <= tol
    np.testing.assert_array_equal(err, np.maximum(before, rot_angle(tr(t), q)))
    plain, _ = ops.simplify_keys(t, q, "0.5deg", "step")
    assert len(keep) > len(plain)


@pytest.mark.parametrize("method", ["slerp", "squad"])
def test_simplify_real_bvh_bound_at_every_frame(tmp_path, method):
    doc = sio.read(CMU)
    names = ["Hips", "LeftUpLeg", "RightArm", "Head", "LeftHand"]
    tol = math.radians(0.5)
    new, report = ops.simplify(doc, "0.5deg", method=method, names=names)
    out = tmp_path / "s.json"
    sio.write(out, new, tracks=[new.track(n) for n in names])
    back = sio.read(out)
    before = after = 0
    for n in names:
        a, b = doc.track(n), back.track(n)
        assert b.method == method
        e = measured_error(a.times, a.rotations, b.times, b.rotations, method)
        assert e.max() <= tol * (1 + 1e-9)
        before, after = before + len(a), after + len(b)
        assert b.times[0] == a.times[0] and b.times[-1] == a.times[-1]
    assert after < 0.5 * before
    for n, kb, ka, err in report:
        assert kb == 2752 and ka == len(back.track(n)) and err <= tol


def test_simplify_fox_glb_shrinks_the_file(tmp_path):
    doc = sio.read(FOX)
    tol = math.radians(0.1)
    new, report = ops.simplify(doc, f"{tol!r} rad")
    sio.write(tmp_path / "s.glb", new)
    back = sio.read(tmp_path / "s.glb")
    for a, b in zip(doc.tracks, back.tracks):
        e = measured_error(a.times, a.rotations, b.times, b.rotations, "slerp")
        assert e.max() <= tol + 1e-6  # + float32 storage
    assert sum(r[2] for r in report) < 0.8 * sum(r[1] for r in report)
    assert (tmp_path / "s.glb").stat().st_size < FOX.stat().st_size


# --- simplify a continuous curve (issue 10, item 10) ---------------------------------------------

CS = DATA / "gltf/blender_io_roundtrip/01_cs_rotate.gltf"


def hermite(track, t):
    """glTF's CUBICSPLINE, written here from the specification (Appendix C): Hermite on the
    components with the stored tangents (per second), then normalised."""
    tk, v, a, b = track.times, track.rotations, track.in_tangents, track.out_tangents
    k = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, len(tk) - 2)
    td = (tk[k + 1] - tk[k])[:, None]
    u = ((t - tk[k]) / td[:, 0])[:, None]
    p = (
        (2 * u**3 - 3 * u**2 + 1) * v[k]
        + td * (u**3 - 2 * u**2 + u) * b[k]
        + (-2 * u**3 + 3 * u**2) * v[k + 1]
        + td * (u**3 - u**2) * a[k + 1]
    )
    return p / np.linalg.norm(p, axis=1, keepdims=True)


@pytest.mark.parametrize("method, tol", [(m, t) for m in SIMPLIFY_METHODS for t in (0.5, 3.0)])
def test_simplify_a_cubic_spline_keeps_its_curve_between_keys(method, tol):
    doc = sio.read(CS)
    (a,) = doc.tracks
    t = np.linspace(a.times[0], a.times[-1], 20001)
    want = hermite(a, t)
    # the three keys alone, replayed with slerp, miss the curve by 9.4° at t = 0.25: an
    # error measured at the keys only (0°) would keep them and report nothing
    assert np.degrees(rot_angle(slerp.Track(a.times, a.rotations)(t), want).max()) > 9
    new, ((name, before, after, err),) = ops.simplify(doc, tol, method=method)
    (b,) = new.tracks
    assert b.method == method and b.in_tangents is None and before == 3
    got = slerp.Track(b.times, b.rotations, method, extrapolate="clamp")(t)
    e = rot_angle(got, want)
    if method == "step":  # and just before each key, where a step still holds the last one
        e = np.append(e, rot_angle(np.asarray(b.rotations[:-1]), hermite(a, b.times[1:])))
    # the bound holds on the curve (on a grid 40x finer than simplify's own check)
    assert np.degrees(e.max()) <= tol * (1 + 1e-3)
    assert math.radians(tol) >= err >= 0.97 * e.max()  # the error reported is measured
    # the first and last keys, and samples of the curve (at least one between keys)
    assert b.times[0] == a.times[0] and b.times[-1] == a.times[-1] and after == len(b) > 3
    assert rot_angle(b.rotations, hermite(a, b.times)).max() < 1e-12
    assert after < (60 if method != "step" else 600)


@settings(max_examples=30, deadline=None)
@given(
    st.integers(2, 6),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.05, 0.3, 1.0, 4.0]),
    st.sampled_from(["slerp", "squad", "bezier", "nlerp"]),
)
def test_simplify_random_cubic_splines_within_the_bound_on_the_curve(k, seed, tol, method):
    rng = np.random.default_rng(seed)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 1.5, k - 1))])
    q = slerp.unflip(slerp.normalize(rng.normal(size=(k, 4)) + [0, 0, 0, 2]))
    a, b = rng.normal(scale=0.5, size=(2, k, 4))
    tr = sio.RotationTrack("c", times, q, "cubicspline", in_tangents=a, out_tangents=b)
    new, ((_, _, after, err),) = ops.simplify(sio.Document([tr], format="json"), tol, method=method)
    (nb,) = new.tracks
    t = np.linspace(times[0], times[-1], 20001)
    e = rot_angle(
        slerp.Track(nb.times, nb.rotations, method, extrapolate="clamp")(t), hermite(tr, t)
    )
    assert np.degrees(e.max()) <= tol * (1 + 1e-4)
    assert err <= math.radians(tol) and after == len(nb)
