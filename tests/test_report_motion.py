"""The report's stick figure (slerp.report.motion): the viewer's positions are slerp's FK of the
clip, the resampled versions are Clip.resample with each method, the errors and the page's
numbers are the distances between them; `slerp report FILE` adds the section for files with a
skeleton only; page size stays bounded. The browser side is in tests/test_report_browser.py."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp as sl
import slerp.io as sio
from slerp.cli import main
from slerp.errors import InvalidArgumentError
from slerp.report import build_report, report_from_file
from slerp.report import motion as mo

DATA = Path(__file__).resolve().parent / "data"
BVH = DATA / "bvh" / "cmu" / "01_01.bvh"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"


def _block(text: str, block_id: str):
    m = re.search(rf'<script type="application/json" id="{block_id}">(.*?)</script>', text, re.S)
    return json.loads(m.group(1)) if m else None


def _arm_clip() -> sl.Clip:
    """Two bones; the root turns a half turn in 2 s and walks 3 m along x."""
    sk = sl.Skeleton(
        ["root", "elbow", "hand"], [-1, 0, 1], translations=[[0, 1, 0], [1, 0, 0], [1, 0, 0]]
    )
    t = np.linspace(0.0, 2.0, 9)
    turn = sl.from_axis_angle([0, 1, 0], np.linspace(0, np.pi, 9))
    bend = sl.from_axis_angle([0, 0, 1], np.sin(np.linspace(0, 2 * np.pi, 9)))
    walk = np.stack([np.linspace(0, 3, 9), np.ones(9), np.zeros(9)], axis=1)
    return sl.Clip(
        sk,
        rotations={"root": (t, turn), "elbow": (t, bend)},
        translations={"root": (t, walk)},
        name="arm",
    )


def test_frame_times_bounds():
    t = mo.frame_times(0.0, 10.0)
    assert t[0] == 0.0 and t[-1] == 10.0 and t.size == 301
    assert np.allclose(np.diff(t), 1 / mo.MOTION_FPS)
    assert mo.frame_times(0.0, 1e4).size == mo.MOTION_FRAMES
    assert mo.frame_times(2.0, 2.0).tolist() == [2.0]  # one pose


def test_positions_are_slerp_fk_and_errors_are_distances():
    clip = _arm_clip()
    m = mo.analyse_motion(clip, "m", resample_fps=2.0)
    _, pos = sl.forward_kinematics(clip.skeleton, clip.sample(m.times))
    np.testing.assert_array_equal(m.original, pos)
    for name in mo.RESAMPLE_METHODS:
        r = clip.resample(fps=2.0, method=name)
        _, rp = sl.forward_kinematics(r.skeleton, r.sample(m.times))
        np.testing.assert_array_equal(m.resampled[name], rp)
        np.testing.assert_allclose(m.errors[name], np.linalg.norm(rp - pos, axis=-1))
        assert m.errors[name].max() > 1e-3  # 2 keys/s cannot follow 4 keys/s
        # at the resampled keys (t = 0, 0.5, ...) the version passes through the original
        at_keys = np.isclose(m.times * 2.0, np.round(m.times * 2.0))
        assert at_keys.sum() == 5 and m.errors[name][at_keys].max() < 1e-12
    assert m.size == pytest.approx(2.0)  # root to hand at t = 0
    metrics = mo.motion_metrics(m)
    assert metrics["motion.squad.max_error"] == m.errors["squad"].max()
    assert metrics["motion.slerp.max_error_rel"] == pytest.approx(m.errors["slerp"].max() / 2.0)
    assert metrics["motion.joints"] == 3 and metrics["motion.frames"] == 61
    joint, at = mo.worst(m, "slerp")
    assert joint in clip.skeleton.names and 0.0 <= at <= 2.0


def test_resampled_at_the_clip_s_own_keys_is_the_clip_for_slerp():
    """Resampling a slerp clip at its own key times changes nothing (a test that can fail:
    squad and Bézier do change it)."""
    clip = _arm_clip()
    m = mo.analyse_motion(clip, "m", resample_fps=4.0)
    assert m.errors["slerp"].max() < 1e-12
    assert m.errors["squad"].max() > 1e-4


def test_dataset_round_trips_float32_positions():
    clip = _arm_clip()
    m = mo.analyse_motion(clip, "m", methods=["slerp"], resample_fps=2.0)
    ds = mo.motion_dataset(m, {"slerp": "piecewise slerp"}, {"slerp": "#1f77b4"})
    assert ds["kind"] == "skeleton" and ds["parents"] == [-1, 0, 1] and ds["joints"] == 3
    assert ds["n"] == m.times.size
    # the floor: the lowest joint of any version at any frame (the hand, bent down by 1 rad)
    lowest = min(m.original[..., 1].min(), m.resampled["slerp"][..., 1].min())
    assert ds["floor"] == lowest and lowest == pytest.approx(1 - np.sin(1.0), abs=1e-3)
    for entry, want in zip(ds["methods"], [m.original, m.resampled["slerp"]]):
        p = np.frombuffer(base64.b64decode(entry["p64"]), dtype="<f4").reshape(ds["n"], 3, 3)
        np.testing.assert_array_equal(p, want.astype(np.float32))
    err = ds["methods"][1]["err"]
    np.testing.assert_allclose(err, m.errors["slerp"].max(axis=1), rtol=1e-3)
    assert "err" not in ds["methods"][0]


def test_bad_arguments():
    clip = _arm_clip()
    with pytest.raises(InvalidArgumentError, match="resample_fps"):
        mo.analyse_motion(clip, "m", resample_fps=0.0)
    with pytest.raises(InvalidArgumentError, match="no clip named 'run'.*'arm'"):
        mo.pick_clip([clip], "run", "x.glb")
    assert mo.pick_clip([clip], "ARM") is clip
    with pytest.raises(InvalidArgumentError, match="has no clips"):
        mo.pick_clip([], None)
    with pytest.raises(TypeError, match="clip must be a slerp.Clip"):
        build_report("unused.html", clip="arm")  # type: ignore[arg-type]


def test_build_report_with_a_clip(tmp_path):
    r = build_report(tmp_path / "arm.html", clip=_arm_clip(), clip_unit="m", resample_fps=2.0)
    text = r.path.read_text(encoding="utf-8")
    data = _block(text, "motion-data")
    assert data["datasets"][0]["title"] == "Clip 'arm'"
    assert 'id="slerp-motion"' in text and 'id="fig-motion-error"' in text
    assert r.metrics["motion.bezier.max_error"] > 0
    # the numbers in the section are the metrics block's
    metrics = _block(text, "slerp-metrics")
    assert metrics["motion.frames"] == 61 and metrics["motion.resample_fps"] == 2.0


def test_builtin_report_has_no_stick_figure(tmp_path):
    text = build_report(tmp_path / "r.html").path.read_text(encoding="utf-8")
    assert _block(text, "motion-data") is None and 'id="slerp-motion"' not in text


def test_csv_tracks_have_no_skeleton_to_draw(tmp_path):
    src = tmp_path / "t.csv"
    q = sl.from_axis_angle([0, 0, 1], np.linspace(0, 2, 5))
    sio.write(src, [sio.RotationTrack("hip", np.arange(5.0), q)])
    text = report_from_file(src, tmp_path / "r.html").path.read_text(encoding="utf-8")
    assert _block(text, "motion-data") is None


def test_glb_file_report_plays_its_clip(tmp_path):
    r = report_from_file(FOX, tmp_path / "fox.html", clip="walk", resample_fps=5.0)
    text = r.path.read_text(encoding="utf-8")
    ds = _block(text, "motion-data")["datasets"][0]
    clip = mo.pick_clip(sio.read(FOX).clips, "Walk")
    assert ds["title"] == "Clip 'Walk'" and ds["length_unit"] == "m"
    assert ds["t1"] == pytest.approx(clip.end) and ds["joints"] == len(clip.skeleton)
    assert r.metrics["motion.resample_fps"] == 5.0
    with pytest.raises(InvalidArgumentError, match="no clip named 'Jump'"):
        report_from_file(FOX, tmp_path / "x.html", clip="Jump")


def test_bvh_file_report_size_and_unit(tmp_path):
    """CMU 01_01 (38 joints with End Sites, 22.9 s at 120 fps): at most MOTION_FRAMES frames,
    the page stays under 4 MB, lengths are said to be the BVH's own unit (``bvh_unit=None``),
    else metres through the unit (default centimetres)."""
    r = report_from_file(BVH, tmp_path / "cmu.html", bvh_unit=None)
    text = r.path.read_text(encoding="utf-8")
    ds = _block(text, "motion-data")["datasets"][0]
    assert ds["n"] == mo.MOTION_FRAMES and ds["joints"] == 38
    assert ds["length_unit"] == "BVH units" and "does not state its length unit" in text
    assert r.bytes < 4_000_000
    # the original at the viewer's first frame is slerp's FK of the BVH's first frame
    clip = sio.read(BVH).clips[0]
    _, pos = sl.forward_kinematics(clip.skeleton, clip.sample(np.array([0.0])))
    p = np.frombuffer(base64.b64decode(ds["methods"][0]["p64"]), dtype="<f4")
    np.testing.assert_allclose(p[: 38 * 3].reshape(38, 3), pos[0], rtol=1e-6, atol=1e-5)


def test_cli_clip_and_resample_fps(tmp_path):
    out = tmp_path / "fox.html"
    r = CliRunner().invoke(
        main, ["report", str(FOX), "-o", str(out), "--clip", "Run", "--resample-fps", "4"]
    )
    assert r.exit_code == 0, r.output
    text = out.read_text(encoding="utf-8")
    assert _block(text, "motion-data")["datasets"][0]["title"] == "Clip 'Run'"
    assert _block(text, "slerp-metrics")["motion.resample_fps"] == 4.0
    r = CliRunner().invoke(main, ["report", "-o", str(out), "--clip", "Run"])
    assert r.exit_code != 0 and "--clip need a FILE" in r.output.replace("--track and ", "")


def test_methods_option_selects_the_resampled_versions(tmp_path):
    r = build_report(tmp_path / "sq.html", clip=_arm_clip(), methods="squad", resample_fps=2.0)
    ds = _block(r.path.read_text(encoding="utf-8"), "motion-data")["datasets"][0]
    assert [m["id"] for m in ds["methods"]] == ["original", "squad"]
    assert "motion.squad.max_error" in r.metrics and "motion.slerp.max_error" not in r.metrics
    # no keyframe method among the chosen ones (only two-rotation methods): all three shown
    r = build_report(tmp_path / "l.html", clip=_arm_clip(), methods="lerp", resample_fps=2.0)
    ds = _block(r.path.read_text(encoding="utf-8"), "motion-data")["datasets"][0]
    assert [m["id"] for m in ds["methods"]] == ["original", *mo.RESAMPLE_METHODS]


def test_a_clip_without_channels_is_its_rest_pose(tmp_path):
    sk = sl.Skeleton(["a", "b"], [-1, 0], translations=[[0, 0, 0], [0, 1, 0]])
    m = mo.analyse_motion(sl.Clip(sk, name="still"), "m")
    assert m.times.tolist() == [0.0] and m.original[0, 1].tolist() == [0.0, 1.0, 0.0]
    assert all(e.max() == 0.0 for e in m.errors.values())


def test_bvh_file_report_in_metres_through_its_unit(tmp_path):
    """``bvh_unit`` (as ``slerp report --bvh-unit``): the stick figure's lengths in metres, the
    BVH's offsets multiplied by the unit."""
    native = report_from_file(BVH, tmp_path / "a.html", bvh_unit=None)
    cm = report_from_file(BVH, tmp_path / "b.html")  # the default: centimetres
    cmu = report_from_file(BVH, tmp_path / "c.html", bvh_unit=0.05644)
    sizes = []
    for r in (native, cm, cmu):
        ds = _block(r.path.read_text(encoding="utf-8"), "motion-data")["datasets"][0]
        sizes.append(ds)
    assert [d["length_unit"] for d in sizes] == ["BVH units", "m", "m"]
    p = [np.frombuffer(base64.b64decode(d["methods"][0]["p64"]), dtype="<f4") for d in sizes]
    np.testing.assert_allclose(p[1], p[0] * 0.01, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(p[2], p[0] * 0.05644, rtol=1e-6, atol=1e-5)
    with pytest.raises(InvalidArgumentError):
        report_from_file(BVH, tmp_path / "d.html", bvh_unit="furlong")
