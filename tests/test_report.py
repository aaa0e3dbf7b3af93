"""The HTML report (`slerp.report`): it builds, it is self-contained, and every number it
shows, read back from the page, equals what slerp computes when asked directly."""

from __future__ import annotations

import json
import re
import sys
import types
from pathlib import Path

import numpy as np
import pytest

import slerp as sl
from slerp import demo
from slerp.report import (
    DEFAULT_PATH,
    MAX_KEYS,
    build_report,
    builtin_keys,
    pick_track,
    report_from_file,
    resolve_methods,
)

# --- reading a page back -----------------------------------------------------------------


def page_metrics(text: str) -> dict:
    m = re.search(r'<script type="application/json" id="slerp-metrics">(.*?)</script>', text, re.S)
    assert m, "no metrics block"
    return json.loads(m.group(1))


def page_viewer(text: str) -> dict:
    m = re.search(r'<script type="application/json" id="viewer-data">(.*?)</script>', text, re.S)
    assert m, "no viewer data"
    return json.loads(m.group(1))


def page_cells(text: str) -> dict[str, str]:
    """Every element with a data-metric attribute: name -> the text shown."""
    cells = dict(re.findall(r'data-metric="([^"]+)">([^<]*)<', text))
    assert cells, "no data-metric cells"
    return cells


def shown_matches(shown: str, value) -> bool:
    """The displayed text is the value, to the digits it shows."""
    if value is None:
        return shown == "—"
    x = float(shown)
    if "e" in shown:
        return abs(x - value) <= 5e-3 * abs(value)
    digits = len(shown.split(".")[1]) if "." in shown else 0
    return abs(x - value) <= 0.5 * 10.0**-digits * (1 + 1e-9) + 1e-12


@pytest.fixture(scope="module")
def builtin(tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "r.html"
    res = build_report(path)
    return res, path.read_text(encoding="utf-8")


def pair_keys():
    q0 = sl.from_euler(demo.SEQ, demo.E0, degrees=True)
    q1 = sl.from_euler(demo.SEQ, demo.E1, degrees=True)
    return q0, q1


# --- the page ------------------------------------------------------------------------------


def test_builtin_report_is_one_self_contained_file(builtin):
    res, text = builtin
    assert res.path.exists() and res.bytes == len(text.encode())
    assert res.bytes < 3_000_000
    assert text.startswith("<!DOCTYPE html>")
    # nothing is fetched: no external script, stylesheet, image, font or frame
    assert not re.search(r"<(script|link|img|iframe|object|embed)\b[^>]*\b(src|href)=", text)
    refs = re.findall(r'\b(?:src|href)="([^"]*)"', text.split("<script>")[0])
    assert refs and all(r.startswith("#") for r in refs), refs  # in-page links only
    assert "@import" not in text and not re.search(r"url\((?!#)", text.split("<script>")[0])
    # the five sections, an inline SVG per figure, a caption under each
    for sid in ("s1", "s2", "s3", "s4", "s5"):
        assert f'id="{sid}"' in text
    assert text.count("<svg") == 8
    assert text.count("<figcaption>") == 8
    assert '<div id="slerp-viewer">' in text


def test_every_shown_number_is_the_embedded_number(builtin):
    res, text = builtin
    metrics = page_metrics(text)
    assert metrics == res.metrics
    cells = page_cells(text)
    missing = set(cells) - set(metrics)
    assert not missing
    for k, shown in cells.items():
        assert shown_matches(shown, metrics[k]), (k, shown, metrics[k])
    # every headline family is shown
    for prefix in ("quarters.", "paths.", "speed.", "series.", "frames."):
        assert any(k.startswith(prefix) for k in cells), prefix


def test_pair_numbers_equal_the_library(builtin):
    _, text = builtin
    m = page_metrics(text)
    q0, q1 = pair_keys()
    assert m["pair.angle_deg"] == pytest.approx(np.degrees(sl.angle_between(q0, q1)), 1e-12)
    # the lecture's LERP/SLERP figure: chord in equal parts, angle in equal angles
    t = np.linspace(0, 1, 5)
    lq, sq = sl.lerp(q0, q1, t), sl.slerp(q0, q1, t)
    lu = sl.normalize(lq)
    for k in range(4):
        assert m[f"quarters.slerp.part_deg.{k + 1}"] == pytest.approx(
            np.degrees(sl.angle_between(sq[k], sq[k + 1])), 1e-12
        )
        assert m[f"quarters.lerp.part_deg.{k + 1}"] == pytest.approx(
            np.degrees(sl.angle_between(lu[k], lu[k + 1])), 1e-12
        )
        assert m[f"quarters.lerp.chord.{k + 1}"] == pytest.approx(
            np.linalg.norm(lq[k + 1] - lq[k]), 1e-12
        )
    assert m["quarters.slerp.max_over_min_part"] == pytest.approx(1.0, abs=1e-12)
    assert m["quarters.lerp.max_over_min_part"] > 1.2
    # the paths: 101 equal steps of t
    t = np.linspace(0, 1, 101)
    e0, e1 = demo.E0, demo.E1
    samples = {
        "lin_euler": sl.from_euler("ZYX", sl.lin_euler(e0, e1, t, "ZYX", degrees=True), True),
        "lin_mat": sl.from_matrix(sl.lin_mat(sl.as_matrix(q0), sl.as_matrix(q1), t)),
        "lerp": sl.normalize(sl.lerp(q0, q1, t)),
        "nlerp": sl.nlerp(q0, q1, t),
        "slerp": sl.slerp(q0, q1, t),
    }
    for name, q in samples.items():
        steps = sl.angle_between(q[:-1], q[1:])
        assert m[f"paths.{name}.max_over_min_step"] == pytest.approx(
            steps.max() / steps.min(), 1e-12
        ), name
        v = sl.local_speed(q)
        assert m[f"speed.{name}.v_max_over_min"] == pytest.approx(v.max() / v.min(), 1e-12)
    assert m["paths.lerp.max_off_sphere"] == pytest.approx(
        1 - np.linalg.norm(sl.lerp(q0, q1, 0.5)), 1e-12
    )
    # geodesic or not, checked by brute force against a dense slerp (not by the report's
    # projection): every method but LinEuler stays on the arc
    dense = sl.slerp(q0, q1, np.linspace(0, 1, 20001))
    for name, q in samples.items():
        d = np.degrees(sl.angle_between(q[:, None, :], dense[None, ::20, :]).min(axis=1))
        brute = float(d.max())
        got = m[f"paths.{name}.max_arc_distance_deg"]
        if name == "lin_euler":
            assert brute > 1 and got == pytest.approx(brute, abs=0.2)
        else:
            assert got < 1e-6 and brute < 0.2
    # angular speed: the exact derivative of each method's track, on 401 points
    ts = np.linspace(0, 1, 401)
    tracks = {
        "lin_euler": sl.Track.from_euler([0, 1], "ZYX", [e0, e1], True, "lin_euler"),
        "lin_mat": sl.Track([0, 1], [q0, q1], "lin_mat"),
        "nlerp": sl.Track([0, 1], [q0, q1], "nlerp"),
        "slerp": sl.Track([0, 1], [q0, q1], "slerp"),
    }
    for name, tr in tracks.items():
        w = np.linalg.norm(tr.angular_velocity(ts), axis=-1)
        assert m[f"speed.{name}.omega_max_over_min"] == pytest.approx(w.max() / w.min(), 1e-12)
        assert m[f"speed.{name}.omega_max_dps"] == pytest.approx(np.degrees(w.max()), 1e-12)
    assert m["speed.slerp.omega_max_over_min"] == pytest.approx(1.0, abs=1e-9)
    assert m["paths.lin_mat.min_det_blend"] == pytest.approx(
        np.linalg.det(sl.lin_mat(sl.as_matrix(q0), sl.as_matrix(q1), t, project=False)).min(),
        1e-12,
    )


def test_series_numbers_equal_the_library(builtin):
    _, text = builtin
    m = page_metrics(text)
    times, keys = builtin_keys()
    np.testing.assert_array_equal(times, demo.SERIES_TIMES)
    for name, method, placement in (
        ("slerp", "slerp", None),
        ("squad", "squad", None),
        ("bezier", "bezier", "third"),
        ("bezier_literal", "bezier", "literal"),
    ):
        tr = sl.Track(times, keys, method, placement=placement)
        for j, t in enumerate(times[1:-1]):
            jump = np.linalg.norm(
                tr.angular_velocity(t) - tr.angular_velocity(np.nextafter(t, -np.inf))
            )
            assert m[f"series.{name}.jump_dps.{j + 1}"] == pytest.approx(
                np.degrees(jump), rel=1e-9, abs=1e-9
            )
    # the lecture's claim: piecewise slerp jumps at keys, squad and Bézier do not
    assert m["series.slerp.max_jump_dps"] > 10
    for name in ("squad", "bezier", "bezier_literal"):
        assert m[f"series.{name}.max_jump_dps"] < 1e-6
    frames = sl.allocate_frames(keys, 60)
    assert m["frames.total"] == 60
    for i, f in enumerate(frames):
        assert m[f"frames.by_angle.{i + 1}"] == f
        assert m[f"frames.interval_deg.{i + 1}"] == pytest.approx(
            np.degrees(sl.angle_between(keys[i], keys[i + 1])), 1e-12
        )


def test_viewer_plays_slerps_own_samples(builtin):
    _, text = builtin
    data = page_viewer(text)
    ds = {d["id"]: d for d in data["datasets"]}
    assert set(ds) == {"pair", "series"}
    q0, q1 = pair_keys()
    pair = ds["pair"]
    t = np.linspace(0, 1, pair["n"])
    expect = {
        "slerp": sl.slerp(q0, q1, t),
        "nlerp": sl.nlerp(q0, q1, t),
        "lerp": sl.nlerp(q0, q1, t),  # Lerp shown normalised
    }
    by = {m["id"]: np.array(m["q"]).reshape(-1, 4) for m in pair["methods"]}
    assert list(by) == ["lin_euler", "lin_mat", "lerp", "nlerp", "slerp"]
    for name, q in expect.items():
        assert by[name].shape == (pair["n"], 4)
        assert np.all(sl.angle_between(sl.normalize(by[name]), q) < 1e-5), name
    series = ds["series"]
    times, keys = builtin_keys()
    assert series["keys"] == list(times)
    tr = sl.Track(times, keys, "squad")
    _, q = tr.sample(series["n"])
    got = {m["id"]: np.array(m["q"]).reshape(-1, 4) for m in series["methods"]}
    assert np.abs(got["squad"] - q).max() <= 5e-7 + 1e-12
    # sign-continuous, so the viewer never sees a flip
    for arr in [*by.values(), *got.values()]:
        assert np.all(np.sum(arr[1:] * arr[:-1], axis=-1) > 0)


def test_tcb_figure_and_numbers(builtin, tmp_path):
    res, text = builtin
    assert 'id="fig-tcb"' in text and 'id="s4-tcb"' in text
    m = res.metrics
    # tension shortens the tangents (slower at the key), continuity makes ω jump there,
    # bias leans the tangents without a jump; (0, 0, 0) is C1
    assert m["tcb.tension.0.8.speed_out_dps"] < 0.5 * m["tcb.tension.0.speed_out_dps"]
    assert m["tcb.tension.-0.6.speed_out_dps"] > m["tcb.tension.0.speed_out_dps"]
    for param in ("tension", "continuity", "bias"):
        assert m[f"tcb.{param}.0.jump_dps"] < 1e-9
    assert m["tcb.continuity.0.8.jump_dps"] > 10 and m["tcb.continuity.-0.8.jump_dps"] > 10
    assert m["tcb.bias.0.8.jump_dps"] < 1e-9 and m["tcb.tension.0.8.jump_dps"] < 1e-9
    assert 'data-metric="tcb.continuity.0.8.jump_dps"' in text
    # only with a method that takes Kochanek-Bartels keys
    res = build_report(tmp_path / "r.html", methods=["slerp"])
    assert "fig-tcb" not in res.path.read_text(encoding="utf-8")
    assert not any(k.startswith("tcb.") for k in res.metrics)


def test_write_is_atomic_and_creates_folders(tmp_path):
    out = tmp_path / "a" / "b" / "report.html"
    res = build_report(out, methods=["slerp"])
    assert res.path == out and out.exists()
    assert [p.name for p in out.parent.iterdir()] == ["report.html"]  # no temporary left
    before = out.read_bytes()
    with pytest.raises(sl.SlerpError):
        build_report(out, keys=[[0, 0, 0, 1.0], [0, 0, 0, 2.0]])
    assert out.read_bytes() == before  # a failed build leaves the old file alone


def test_default_path_and_builtin_keys():
    assert DEFAULT_PATH == Path("artifacts/slerp-report.html")
    times, keys = builtin_keys()
    assert keys.shape == (len(times), 4)
    np.testing.assert_allclose(np.linalg.norm(keys, axis=-1), 1, atol=1e-15)


def test_methods_selection(tmp_path):
    assert resolve_methods(None)[0] == ["lin_euler", "lin_mat", "lerp", "nlerp", "slerp"]
    assert resolve_methods("LinEuler, Slerp squad") == (["lin_euler", "slerp"], ["slerp", "squad"])
    assert resolve_methods(["Bezier (literal)", "bezier"]) == ([], ["bezier", "bezier_literal"])
    with pytest.raises(ValueError, match="unknown method 'cubic'.*lin_euler"):
        resolve_methods(["cubic"])
    res = build_report(tmp_path / "r.html", methods=["nlerp", "squad"])
    text = res.path.read_text()
    viewer = page_viewer(text)
    assert [[m["id"] for m in d["methods"]] for d in viewer["datasets"]] == [["nlerp"], ["squad"]]
    assert "paths.nlerp.max_over_min_step" in res.metrics
    assert not any(k.startswith("paths.slerp") for k in res.metrics)
    assert "series.squad.max_jump_dps" in res.metrics
    # the lecture's LERP/SLERP figure is always there
    assert "quarters.slerp.part_deg.1" in res.metrics


def test_given_keys_pair_and_thinning(tmp_path):
    rng = np.random.default_rng(7)
    k = 40
    angles = np.cumsum(rng.uniform(0.05, 0.4, size=k))
    keys = sl.from_axis_angle(sl.normalize(rng.normal(size=(k, 4)))[:, :3], angles)
    times = np.cumsum(rng.uniform(0.1, 0.5, size=k))
    res = build_report(tmp_path / "r.html", keys=keys, times=times, title="forty keys")
    assert res.keys_total == k and len(res.keys_shown) == MAX_KEYS
    assert res.keys_shown[0] == 0 and res.keys_shown[-1] == k - 1
    shown = keys[res.keys_shown]
    # the pair: the first shown key and the shown key farthest from it
    i, j = res.pair
    assert i == 0 and j == res.keys_shown[int(np.argmax(sl.angle_between(shown[0], shown)))]
    m = res.metrics
    assert m["pair.angle_deg"] == pytest.approx(np.degrees(sl.angle_between(keys[i], keys[j])))
    assert m["series.keys"] == MAX_KEYS
    tr = sl.Track(times[res.keys_shown], shown, "slerp")
    t1 = times[res.keys_shown][1]
    jump = np.linalg.norm(tr.angular_velocity(t1) - tr.angular_velocity(np.nextafter(t1, 0)))
    assert m["series.slerp.jump_dps.1"] == pytest.approx(np.degrees(jump), rel=1e-9)
    text = res.path.read_text()
    assert "<title>forty keys</title>" in text
    assert f"{MAX_KEYS} of the {k} keys are shown" in text


def test_extra_tracks_and_180_degree_keys(tmp_path):
    # keys 180° apart: LinMat has no unique rotation half-way, and says so
    keys = sl.from_axis_angle([0, 1, 0], [0.0, np.pi])
    res = build_report(tmp_path / "r.html", keys=keys, times=[0.0, 2.0])
    assert "lin_mat" in res.skipped
    assert res.metrics["pair.angle_deg"] == pytest.approx(180)
    assert "LinMat is not shown" in res.path.read_text()
    keys3 = sl.from_axis_angle([0, 0, 1], [0.0, 1.0, 2.5])
    extra = {"nlerp (mine)": sl.Track([0, 1, 2], keys3, "nlerp")}
    res = build_report(tmp_path / "r2.html", tracks=extra, methods=["slerp"])
    assert "series.track_nlerp_mine.max_jump_dps" in res.metrics
    assert res.metrics["series.keys"] == 3


def test_bad_keys_raise_slerp_errors(tmp_path):
    out = tmp_path / "r.html"
    with pytest.raises(sl.SlerpError, match="at least 2"):
        build_report(out, keys=[[0, 0, 0, 1.0]])
    with pytest.raises(sl.SlerpError, match="one rotation"):
        build_report(out, keys=[[0, 0, 0, 1.0], [0, 0, 0, -1.0]])
    with pytest.raises(sl.TimesError):
        build_report(out, keys=[[0, 0, 0, 1.0], [1.0, 0, 0, 0]], times=[1.0, 0.0])
    with pytest.raises(TypeError):
        build_report(out, tracks=[object()])
    assert not out.exists()


# --- report_from_file, against the slerp.io contract (a stand-in module) ---------------------


class FakeTrack:
    def __init__(self, name, times, rotations, method="slerp", target=""):
        self.name, self.times, self.rotations = name, np.asarray(times), np.asarray(rotations)
        self.method, self.target = method, target


@pytest.fixture
def fake_io(monkeypatch):
    """A stand-in for slerp.io.read returning a Document-like object with these tracks."""
    from slerp.io import formats  # the real format table: the report asks it what a format holds

    docs = {}
    mod = types.ModuleType("slerp.io")
    mod.formats = formats  # type: ignore[attr-defined]
    mod.metric_clips = lambda doc, unit: (doc.clips, None)  # type: ignore[attr-defined]

    def read(path, *, format=None):
        return types.SimpleNamespace(tracks=docs[str(path)], clips=[], format="json")

    mod.read = read
    monkeypatch.setitem(sys.modules, "slerp.io", mod)
    monkeypatch.setattr(sl, "io", mod, raising=False)
    return docs


def test_report_from_file_picks_the_most_rotating_track(tmp_path, fake_io):
    small = sl.from_axis_angle([1, 0, 0], np.radians([0, 5, 10]))
    big = sl.from_axis_angle([0, 1, 0], np.radians([0, 60, 150, 200]))
    off = big * (1 + 1e-4)  # files store keys rounded: they are normalised first
    fake_io["anim.glb"] = [
        FakeTrack("a", [0, 1, 2], small),
        FakeTrack("b", [0, 1, 2, 3], off, "slerp", "node 3"),
        FakeTrack("one", [0.0], big[:1]),
    ]
    res = report_from_file("anim.glb", tmp_path / "r.html")
    assert res.metrics["series.keys"] == 4
    text = res.path.read_text()
    assert "track &#x27;b&#x27; (target node 3) of anim.glb" in text
    res = report_from_file("anim.glb", tmp_path / "r.html", track="a", methods="slerp")
    assert res.metrics["series.keys"] == 3
    assert res.metrics["pair.angle_deg"] == pytest.approx(10)
    with pytest.raises(ValueError, match="no track named 'zz'.*'a', 'b', 'one'"):
        report_from_file("anim.glb", tmp_path / "r.html", track="zz")
    with pytest.raises(ValueError, match="1 key"):
        report_from_file("anim.glb", tmp_path / "r.html", track="one")
    fake_io["empty.bvh"] = []
    with pytest.raises(ValueError, match="no rotation tracks"):
        report_from_file("empty.bvh", tmp_path / "r.html")


def test_pick_track_by_name_case_insensitive():
    q = sl.from_axis_angle([1, 0, 0], [0.0, 1.0])
    tracks = [FakeTrack("Hips", [0, 1], q), FakeTrack("hips", [0, 1], q)]
    assert pick_track(tracks, "hips") is tracks[1]
    assert pick_track(tracks, "HIPS") is tracks[0]


def test_repeated_keys_and_coaxial_keys(tmp_path):
    # a held key (zero-angle interval) and rotations about one axis: LinEuler in ZYX is then
    # the same great arc at constant speed, and the page says the lecture's claim does not hold
    keys = sl.from_axis_angle([0, 0, 1], np.radians([0, 0, 90, 90, 200]))
    res = build_report(tmp_path / "r.html", keys=keys, times=[0, 1, 2, 3, 5.5])
    m = res.metrics
    assert all(v is not None for v in m.values())
    assert m["frames.by_angle.1"] == 0 and m["frames.by_angle.3"] == 0
    assert m["paths.lin_euler.max_arc_distance_deg"] < 1e-6
    assert m["paths.lin_euler.max_over_min_step"] == pytest.approx(1.0, abs=1e-9)
    text = res.path.read_text()
    assert text.count("✗ not here") == 1
