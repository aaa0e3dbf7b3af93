"""End to end: the report opened from disk in headless Chromium (Debian's ``chromium``, driven
by Playwright's Python client; no browser download). The page loads with no console error and
no network request, the viewer draws non-blank frames, playing changes them, pausing stops
them, the scrubber moves the objects. The stick figure of a file's clip (CMU 01_01.bvh) renders
non-blank and moves when played. Screenshots are saved in artifacts/.

`make test` installs Chromium (the Makefile's ``browser`` target). Where it is missing the test
skips with a loud reason, except under ``CI`` where it fails."""

from __future__ import annotations

import base64
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from slerp.report import build_report, report_from_file

# one worker under pytest-xdist (`make test`): one Chromium at a time, launched once per module
pytestmark = pytest.mark.xdist_group("browser")

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "artifacts"
CHROMIUM_ARGS = [
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-gpu-sandbox",
]


def _chromium() -> str | None:
    for name in ("/usr/bin/chromium", "chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def _missing(why: str):
    msg = (
        "\n" + "!" * 78 + f"\n!! BROWSER TEST NOT RUN: {why}\n!! install it with `make browser` "
        "(Debian: apt-get install chromium) and `pip install -r requirements/dev.lock`\n" + "!" * 78
    )
    if os.environ.get("CI"):
        pytest.fail(msg)
    pytest.skip(msg)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("the Python package 'playwright' is not installed")
    exe = _chromium()
    if exe is None:
        _missing("Chromium is not installed (/usr/bin/chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    return build_report(tmp_path_factory.mktemp("browser") / "report.html").path


# the canvas, read back: a digest of its pixels and how varied they are
PIXELS_JS = """(sel) => {
  const c = document.querySelector(sel || '#slerp-viewer canvas');
  const w = c.width, h = c.height;
  const o = document.createElement('canvas'); o.width = w; o.height = h;
  const g = o.getContext('2d'); g.drawImage(c, 0, 0);
  const d = g.getImageData(0, 0, w, h).data;
  let hash = 2166136261, s = 0, s2 = 0; const colours = new Set();
  for (let i = 0; i < d.length; i += 4) {
    const l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
    s += l; s2 += l * l;
    if (i % 64 === 0) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    hash = Math.imul(hash ^ d[i] ^ (d[i + 1] << 8) ^ (d[i + 2] << 16), 16777619) >>> 0;
  }
  const n = d.length / 4, mean = s / n;
  return {hash, mean, variance: s2 / n - mean * mean, colours: colours.size, w, h};
}"""


def _state(page) -> dict:
    return page.evaluate(
        "() => ({t: slerpViewer.time(), frame: slerpViewer.frameIndex(), "
        "playing: slerpViewer.isPlaying(), rendered: slerpViewer.renderedFrames(), "
        "shown: slerpViewer.shown(), dataset: slerpViewer.dataset()})"
    )


def _settle(page) -> None:
    """Wait until the viewer has drawn its current state (two animation frames)."""
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def test_report_in_headless_chromium(browser, report, capsys):
    t_start = time.perf_counter()
    page = browser.new_page(viewport={"width": 1400, "height": 900})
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
    page.goto(report.as_uri())
    page.wait_for_function("() => window.slerpViewer && window.slerpViewer.ready", timeout=20_000)
    page.locator("#slerp-viewer").scroll_into_view_if_needed()
    _settle(page)

    # offline: the page asks for nothing but itself
    assert [u for u in requests if u != report.as_uri() and not u.startswith("data:")] == []

    # non-blank: the canvas holds the objects, not one flat colour
    first = page.evaluate(PIXELS_JS)
    assert first["w"] >= 1000 and first["h"] >= 250
    assert first["variance"] > 50 and first["colours"] > 40, first
    s0 = _state(page)
    assert s0["dataset"] == "pair" and s0["frame"] == 0 and not s0["playing"]
    assert len(s0["shown"]) == 5

    # the objects show slerp's samples at the current frame
    data = page.evaluate("() => JSON.parse(document.getElementById('viewer-data').textContent)")
    pair = data["datasets"][0]

    def expected(ds, frame):
        return np.array([np.array(m["q"]).reshape(-1, 4)[frame] for m in ds["methods"]])

    np.testing.assert_allclose(s0["shown"], expected(pair, 0), atol=1e-6)

    # play (the button): frames change
    page.get_by_role("button", name="Play").click()
    page.wait_for_function("() => slerpViewer.time() > 0.15", timeout=15_000)
    a = page.evaluate(PIXELS_JS)
    page.wait_for_function(f"() => slerpViewer.renderedFrames() > {_state(page)['rendered'] + 2}")
    b = page.evaluate(PIXELS_JS)
    s1 = _state(page)
    assert s1["playing"] and s1["frame"] > 0
    assert a["hash"] != first["hash"] and b["hash"] != a["hash"]

    # pause (the same button): frames stop
    page.get_by_role("button", name="Pause").click()
    _settle(page)
    p1, sp1 = page.evaluate(PIXELS_JS), _state(page)
    page.wait_for_timeout(600)
    p2, sp2 = page.evaluate(PIXELS_JS), _state(page)
    assert not sp1["playing"] and sp1["t"] == sp2["t"] and p1["hash"] == p2["hash"]
    assert sp2["rendered"] == sp1["rendered"]  # nothing redrawn while paused

    # the scrubber (a click at 3/4 of its length) moves the objects to that time
    box = page.locator(".sv-scrub").bounding_box()
    page.mouse.click(box["x"] + 0.75 * box["width"], box["y"] + box["height"] / 2)
    _settle(page)
    s2 = _state(page)
    assert abs(s2["t"] - 0.75) < 0.03 and not s2["playing"]
    np.testing.assert_allclose(s2["shown"], expected(pair, s2["frame"]), atol=1e-6)
    after = page.evaluate(PIXELS_JS)
    assert after["hash"] != p2["hash"] and after["variance"] > 50
    # the objects did turn: the shown rotations differ from the paused ones
    assert np.abs(np.array(s2["shown"]) - np.array(sp2["shown"])).max() > 1e-3

    # the speed control: 2× runs the clock twice as fast as 1×
    page.select_option(".sv-speed", "2")
    assert page.evaluate("() => slerpViewer.viewer.speed") == 2

    # screenshots for a person: the whole page, and the viewer on the series of keys
    ARTIFACTS.mkdir(exist_ok=True)
    full = ARTIFACTS / "report-browser.png"
    page.screenshot(path=str(full), full_page=True)
    page.get_by_role("button", name="Through the keys").click()
    _settle(page)
    s3 = _state(page)
    assert s3["dataset"] == "series" and len(s3["shown"]) == 4
    series = data["datasets"][1]
    np.testing.assert_allclose(s3["shown"], expected(series, s3["frame"]), atol=1e-6)
    assert page.evaluate(PIXELS_JS)["variance"] > 50
    viewer_png = ARTIFACTS / "report-viewer.png"
    page.locator("#slerp-viewer").screenshot(path=str(viewer_png))

    assert problems == []
    page.close()
    elapsed = time.perf_counter() - t_start
    with capsys.disabled():
        print(f"\nreport browser test: screenshots {full} and {viewer_png} ({elapsed:.1f} s)")


BVH = ROOT / "tests" / "data" / "bvh" / "cmu" / "01_01.bvh"
MOTION_CANVAS = "#slerp-motion canvas"


@pytest.fixture(scope="module")
def bvh_report(tmp_path_factory):
    return report_from_file(
        BVH, tmp_path_factory.mktemp("browser") / "bvh.html", bvh_unit=None
    ).path  # the BVH's own unit


def _motion(page) -> dict:
    return page.evaluate(
        "() => ({t: slerpMotion.time(), frame: slerpMotion.frameIndex(), "
        "playing: slerpMotion.isPlaying(), rendered: slerpMotion.renderedFrames(), "
        "shown: slerpMotion.shown(), dataset: slerpMotion.dataset()})"
    )


def test_stick_figure_in_headless_chromium(browser, bvh_report, capsys):
    """The report of a BVH file plays its skeleton: joints and bones drawn (non-blank), the
    original and the three resampled versions side by side, showing slerp's FK of the frame
    on the clock; playing moves them (pixels and positions change, the root travels)."""
    page = browser.new_page(viewport={"width": 1400, "height": 900})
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
    page.goto(bvh_report.as_uri())
    page.wait_for_function("() => window.slerpMotion && window.slerpMotion.ready", timeout=30_000)
    page.locator("#slerp-motion").scroll_into_view_if_needed()
    _settle(page)
    assert [u for u in requests if u != bvh_report.as_uri() and not u.startswith("data:")] == []
    # the per-joint error figure sits in the page, as an inline SVG
    assert page.locator("#fig-motion-error svg").count() == 1

    data = page.evaluate("() => JSON.parse(document.getElementById('motion-data').textContent)")
    ds = data["datasets"][0]
    assert ds["kind"] == "skeleton" and [m["id"] for m in ds["methods"]] == [
        "original",
        "slerp",
        "squad",
        "bezier",
    ]
    nj = ds["joints"]

    def positions(method: dict, frame: int) -> np.ndarray:
        p = np.frombuffer(base64.b64decode(method["p64"]), dtype="<f4").reshape(ds["n"], nj, 3)
        return p[frame]

    def expected(frame: int) -> np.ndarray:
        return np.array([positions(m, frame).reshape(-1) for m in ds["methods"]])

    # non-blank: the stick figures, the floor and the trails, not one flat colour
    first = page.evaluate(PIXELS_JS, MOTION_CANVAS)
    assert first["w"] >= 1000 and first["h"] >= 300
    assert first["variance"] > 20 and first["colours"] > 20, first
    s0 = _motion(page)
    assert s0["dataset"] == "motion" and s0["frame"] == 0 and not s0["playing"]
    np.testing.assert_allclose(s0["shown"], expected(0), rtol=0, atol=1e-6)
    # the labels say the error of each resampled version now
    labels = page.locator("#slerp-motion .sv-status").all_inner_texts()
    assert labels[0] == "as the file plays it"
    assert all("largest error now" in t and "BVH units" in t for t in labels[1:]), labels

    # play (the stick figure's own button): the figures move
    motion = page.locator("#slerp-motion")
    motion.get_by_role("button", name="Play").click()
    page.wait_for_function("() => slerpMotion.time() > 1.0", timeout=30_000)
    page.wait_for_function(f"() => slerpMotion.renderedFrames() > {_motion(page)['rendered'] + 2}")
    motion.get_by_role("button", name="Pause").click()
    _settle(page)
    s1 = _motion(page)
    moved = page.evaluate(PIXELS_JS, MOTION_CANVAS)
    assert not s1["playing"] and s1["frame"] > 0
    assert moved["hash"] != first["hash"] and moved["variance"] > 20
    np.testing.assert_allclose(s1["shown"], expected(s1["frame"]), rtol=0, atol=1e-6)
    assert np.abs(np.array(s1["shown"]) - np.array(s0["shown"])).max() > 0.1

    # two clock times far apart: different pictures, and the root has travelled
    page.evaluate(f"() => slerpMotion.setTime({ds['t1']})")
    _settle(page)
    s2 = _motion(page)
    end = page.evaluate(PIXELS_JS, MOTION_CANVAS)
    assert s2["frame"] == ds["n"] - 1 and end["hash"] != moved["hash"]
    root = ds["parents"].index(-1)
    travel = np.linalg.norm(
        positions(ds["methods"][0], ds["n"] - 1)[root] - positions(ds["methods"][0], 0)[root]
    )
    assert travel > 0.5 * ds["size"]  # root motion: 01_01 jumps forward across the floor

    ARTIFACTS.mkdir(exist_ok=True)
    png = ARTIFACTS / "report-skeleton.png"
    page.evaluate("() => slerpMotion.setTime(5.0)")
    _settle(page)
    motion.screenshot(path=str(png))
    assert problems == []
    page.close()
    with capsys.disabled():
        print(f"\nstick figure browser test: screenshot {png}")
