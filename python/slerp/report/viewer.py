"""The 3D viewer's data (rotations sampled by slerp) and its bundled script.

The viewer itself is ``viewer/src/viewer.js`` (three.js), bundled by ``viewer/build.sh`` into
``assets/viewer.bundle.js``, package data checked in beside this module. It plays the arrays
made here frame by frame: the quaternions are slerp's samples, never three.js's interpolation.
"""

from __future__ import annotations

import hashlib
import re
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from slerp.report.compute import Pair, Series

#: Viewer frames of the two-rotation clip (t from 0 to 1), played in PAIR_LOOP_S at 1×.
PAIR_FRAMES = 121
PAIR_LOOP_S = 2.0
#: Viewer frames per second of the series' own time, and the bounds on their number.
SERIES_FPS = 60
SERIES_FRAMES = (121, 901)

BUNDLE = "viewer.bundle.js"
#: The bundle's header: its inputs' digest (see :func:`sources_digest`).
HEADER_RE = re.compile(r"sources-sha256: ([0-9a-f]{64})")
#: The viewer's inputs, relative to ``viewer/``, besides every file under ``src/``.
FIXED_INPUTS = ("build.sh", "package-lock.json", "package.json")


def bundle_text() -> str:
    """The checked-in viewer bundle (minified JavaScript)."""
    return (
        resources.files("slerp.report")
        .joinpath("assets")
        .joinpath(BUNDLE)
        .read_text(encoding="utf-8")
    )


def bundle_digest(text: str | None = None) -> str:
    """The sources digest recorded in the bundle's first line."""
    m = HEADER_RE.search((text if text is not None else bundle_text())[:400])
    if not m:
        raise ValueError(f"{BUNDLE} has no 'sources-sha256:' header: rebuild it (viewer/build.sh)")
    return m.group(1)


def sources_digest(viewer_dir: str | Path) -> str:
    """sha256 of the ``sha256sum`` listing of the viewer's inputs, as ``viewer/build.sh``
    computes it: build.sh, package-lock.json, package.json, then the files under src/ sorted
    by path bytes."""
    root = Path(viewer_dir)
    src = sorted(
        (p.relative_to(root).as_posix() for p in (root / "src").rglob("*") if p.is_file()),
        key=lambda s: s.encode(),
    )
    lines = []
    for rel in (*FIXED_INPUTS, *src):
        h = hashlib.sha256((root / rel).read_bytes()).hexdigest()
        lines.append(f"{h}  {rel}\n")
    return hashlib.sha256("".join(lines).encode()).hexdigest()


def _flat(q: np.ndarray) -> list[float]:
    return [round(float(x), 6) for x in np.asarray(q, dtype=np.float64).reshape(-1)]


def pair_dataset(pair: Pair, labels: dict[str, str], colours: dict[str, str]) -> dict[str, Any]:
    """The two-rotation clip: each method's rotations at PAIR_FRAMES equal steps of t."""
    import slerp as sl
    from slerp.report.compute import pair_samples

    t = np.linspace(0.0, 1.0, PAIR_FRAMES)
    methods = []
    for name in pair.methods:
        q = sl.normalize(pair_samples(name, pair, t))  # Lerp is shown normalised
        methods.append(
            {"id": name, "label": labels[name], "color": colours[name], "q": _flat(sl.unflip(q))}
        )
    return {
        "id": "pair",
        "title": "Between two rotations",
        "unit": "t",
        "t0": 0.0,
        "t1": 1.0,
        "loop_seconds": PAIR_LOOP_S,
        "n": PAIR_FRAMES,
        "keys": [0.0, 1.0],
        "methods": methods,
    }


def series_frames(duration: float) -> int:
    lo, hi = SERIES_FRAMES
    return int(np.clip(round(SERIES_FPS * duration) + 1, lo, hi))


def series_dataset(series: Series, colours: dict[str, str]) -> dict[str, Any]:
    """The keyframe clip: each track sampled uniformly in time."""
    t0, t1 = float(series.times[0]), float(series.times[-1])
    n = series_frames(t1 - t0)
    methods = []
    for name, m in series.methods.items():
        _, q = m.track.sample(n)
        methods.append({"id": name, "label": m.label, "color": colours[name], "q": _flat(q)})
    return {
        "id": "series",
        "title": "Through the keys",
        "unit": "s",
        "t0": t0,
        "t1": t1,
        "loop_seconds": float(np.clip(t1 - t0, 1.0, 60.0)),  # 1× = real time, within bounds
        "n": n,
        "keys": [float(x) for x in series.times],
        "methods": methods,
    }
