"""The 3D viewer's bundle: checked in as package data, current with its sources, safe to
inline; its sources and lock file sit beside it in viewer/."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from slerp.report import viewer as vw

ROOT = Path(__file__).resolve().parents[1]
VIEWER = ROOT / "viewer"


def test_bundle_is_current_with_its_sources():
    """The bundle's header records the digest of the inputs viewer/build.sh hashed; if this
    fails, a source, package.json, the lock file or build.sh changed: run viewer/build.sh."""
    recorded = vw.bundle_digest()
    current = vw.sources_digest(VIEWER)
    assert recorded == current, (
        f"python/slerp/report/assets/{vw.BUNDLE} is stale (built from {recorded[:12]}, sources "
        f"are now {current[:12]}): regenerate it with viewer/build.sh"
    )


def test_digest_matches_sha256sum_listing():
    """sources_digest is exactly build.sh's `sha256sum FILES | sha256sum`."""
    if not shutil.which("sha256sum"):
        pytest.skip("sha256sum not available")
    src = sorted(
        (p.relative_to(VIEWER).as_posix() for p in (VIEWER / "src").rglob("*") if p.is_file()),
        key=str.encode,
    )
    listing = subprocess.run(
        ["sha256sum", *vw.FIXED_INPUTS, *src], cwd=VIEWER, capture_output=True, check=True
    ).stdout
    digest = subprocess.run(
        ["sha256sum"], input=listing, capture_output=True, check=True
    ).stdout.split()[0]
    assert digest.decode() == vw.sources_digest(VIEWER)


def test_pinned_versions_and_lock_file():
    pkg = json.loads((VIEWER / "package.json").read_text())
    lock = json.loads((VIEWER / "package-lock.json").read_text())
    deps = {**pkg["dependencies"], **pkg["devDependencies"]}
    assert set(deps) == {"three", "esbuild"}
    for name, version in deps.items():
        assert version[0].isdigit(), f"{name} must be pinned exactly, got {version}"
        assert lock["packages"][f"node_modules/{name}"]["version"] == version
    text = vw.bundle_text()
    assert f"three {deps['three']}, esbuild {deps['esbuild']}" in text.splitlines()[0]


def test_bundle_is_minified_and_safe_to_inline():
    text = vw.bundle_text()
    assert "</script" not in text.lower()  # inlined as is (the page escapes it anyway)
    assert len(text) < 1_500_000
    assert max(len(line) for line in text.splitlines()) > 10_000  # minified
    # it reads its data from the page, and exposes the hooks the browser test drives
    for needle in ("viewer-data", "slerp-viewer", "slerpViewer", "preserveDrawingBuffer"):
        assert needle in text
    assert "SPDX-License-Identifier: MIT" in text  # three.js's licence kept


def test_bundle_is_package_data():
    assert (Path(vw.__file__).parent / "assets" / vw.BUNDLE).is_file()
