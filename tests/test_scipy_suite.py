"""scipy's own test suite for ``scipy.spatial.transform`` run against :mod:`slerp.scipy`.

scipy ships the tests of ``Rotation``, ``Slerp``, ``RotationSpline`` and ``RigidTransform``
inside every wheel (``scipy/spatial/transform/tests``). This test runs those four modules
twice in subprocesses, once as installed (the baseline: what scipy itself passes) and once
with ``tests/scipy_suite_plugin.py``, which substitutes slerp's classes; it prints the counts
and asserts that

* every test that runs against ``slerp.scipy`` passes (none fails or errors), except the known
  failures listed in :data:`KNOWN_FAILURES` with their reasons, which must still fail (so a
  fix is noticed);
* the tests skipped beyond scipy's own skips are exactly the plugin's ``SKIPS`` (tests of
  scipy's internals), each with its reason;
* at least 95 % of the tests scipy passes pass against ``slerp.scipy``.

The two runs take about 10 and 20 seconds on 2 cores.
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

scipy = pytest.importorskip("scipy")

from scipy_suite_plugin import SKIPS  # noqa: E402  (tests/ is on sys.path under pytest)

HERE = Path(__file__).parent
SUITE = Path(scipy.__file__).parent / "spatial" / "transform" / "tests"
MODULES = (
    "test_rotation.py",
    "test_rotation_spline.py",
    "test_rigid_transform.py",
    "test_rotation_groups.py",
)

#: Tests of behaviour that slerp.scipy does not meet, with the reason (kept failing on purpose).
KNOWN_FAILURES: dict[str, str] = {}


def _outcomes(xml: Path) -> dict[str, tuple[str, str]]:
    """``module::test[params]`` → (outcome, message) from a JUnit XML report."""
    out: dict[str, tuple[str, str]] = {}
    for case in ET.parse(xml).getroot().iter("testcase"):
        module = case.get("classname", "").split(".")[-1] + ".py"
        name = f"{module}::{case.get('name')}"
        kind, msg = "passed", ""
        for child in case:
            if child.tag in ("failure", "error", "skipped"):
                kind = "failed" if child.tag in ("failure", "error") else "skipped"
                msg = child.get("message", "")
                break
        out[name] = (kind, msg)
    return out


def _run(tmp: Path, with_slerp: bool) -> dict[str, tuple[str, str]]:
    xml = tmp / ("slerp.xml" if with_slerp else "scipy.xml")
    cmd = [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        "-c",
        os.devnull,
        "--rootdir",
        str(SUITE),
        "-W",
        "ignore::DeprecationWarning",
        "-W",
        "ignore::pytest.PytestRemovedIn10Warning",
        f"--junitxml={xml}",
        *(str(SUITE / m) for m in MODULES),
    ]
    if with_slerp:
        cmd[3:3] = ["-p", "scipy_suite_plugin"]
    env = {k: v for k, v in os.environ.items() if k != "SCIPY_ARRAY_API"}
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    r = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=1200)
    assert xml.exists(), (
        f"pytest did not run (exit {r.returncode}):\n{r.stdout[-3000:]}{r.stderr[-3000:]}"
    )
    return _outcomes(xml)


def _count(res: dict[str, tuple[str, str]], kind: str) -> set[str]:
    return {k for k, (o, _) in res.items() if o == kind}


def test_scipy_suite_against_slerp(tmp_path: Path) -> None:
    base = _run(tmp_path, with_slerp=False)
    ours = _run(tmp_path, with_slerp=True)
    assert set(base) == set(ours), "the two runs collected different tests"
    b_pass, o_pass = _count(base, "passed"), _count(ours, "passed")
    o_fail, o_skip, b_skip = (
        _count(ours, "failed"),
        _count(ours, "skipped"),
        _count(base, "skipped"),
    )
    listed = {k for k in ours if k.split("[")[0] in SKIPS}
    known = {k for k in ours if k.split("[")[0] in KNOWN_FAILURES}
    ratio = len(b_pass & o_pass) / len(b_pass)
    report = [
        f"scipy {scipy.__version__} suite, {len(base)} tests: scipy passes {len(b_pass)}, "
        f"skips {len(b_skip)}; slerp.scipy passes {len(o_pass)} ({ratio:.1%} of scipy's), "
        f"fails {len(o_fail)}, skips {len(o_skip)}",
        *(f"  skipped (scipy internals): {k}: {SKIPS[k.split('[')[0]]}" for k in sorted(listed)),
        *(f"  known failure: {k}: {KNOWN_FAILURES[k.split('[')[0]]}" for k in sorted(known)),
    ]
    print("\n".join(report))
    unexpected = sorted(o_fail - known)
    assert not unexpected, "failed against slerp.scipy:\n" + "\n".join(
        f"{k}: {ours[k][1][:300]}" for k in unexpected
    )
    assert known <= o_fail, f"known failures that now pass (remove them): {sorted(known - o_fail)}"
    assert o_skip - b_skip == listed, (
        f"skips beyond scipy's own that are not listed: {sorted(o_skip - b_skip - listed)}; "
        f"listed but not skipped: {sorted(listed - (o_skip - b_skip))}"
    )
    assert all(ours[k][1].startswith("slerp.scipy: ") for k in listed)
    assert ratio >= 0.95, "\n".join(report)
