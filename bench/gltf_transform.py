"""gltf-transform's ``resample`` beside ``slerp simplify`` (issue 14), used by bench/simplify.py.

gltf-transform (the npm package ``@gltf-transform/cli``, pinned in tools/gltf-transform's
package-lock.json, installed by ``make gltf-transform`` with ``npm ci``) drops a key of a
LINEAR rotation channel when every quaternion component of it is within ``--tolerance`` of the
slerp between the last kept key and the next original key (keyframe-resample's test, one key
at a time: the keys dropped before are not checked again, so errors add up along a run of
dropped keys). Its tolerance is per component of the quaternion, not an angle:
:func:`tolerance_for_angle` gives the setting "meant as" an angle.

The helpers here run it and pick, from its settings, the largest one whose true error stays
within a bound (:func:`largest_within`); bench/simplify.py does the measuring with
:func:`slerp.keyframes.measure_clip`, the metric of slerp's own rows.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TOOL = ROOT / "tools" / "gltf-transform"
BIN = TOOL / "node_modules" / ".bin" / "gltf-transform"
VERSION = "4.5.1"


def available() -> str | None:
    """None when the pinned gltf-transform can run, else why not (a sentence)."""
    if shutil.which("node") is None:
        return "node is not installed"
    if not BIN.exists():
        return f"gltf-transform is not installed (run: make gltf-transform, or cd {TOOL} && npm ci)"
    return None


def resample_command(src: Path | str, dst: Path | str, tolerance: float) -> list[str]:
    """The command line of one run, as bench/SIMPLIFY.md shows it (``gltf-transform`` being
    tools/gltf-transform/node_modules/.bin/gltf-transform)."""
    return ["gltf-transform", "resample", str(src), str(dst), "--tolerance", f"{tolerance:g}"]


def run(args: list[str]) -> float:
    """Run a command line ``["gltf-transform", ...]`` with the pinned binary; its wall time in
    seconds. A failure raises ``RuntimeError`` with its output."""
    if not args or args[0] != "gltf-transform":
        raise ValueError(f"not a gltf-transform command: {args!r}")
    t0 = time.perf_counter()
    r = subprocess.run(
        [str(BIN), *args[1:]],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed ({r.returncode}): {r.stderr or r.stdout}")
    return dt


def time_transform(src: Path | str, tolerance: float, repeats: int = 5) -> float:
    """The seconds of the resample transform alone (the best of ``repeats``, each on a fresh
    read of ``src``; tools/gltf-transform/time_resample.mjs): no node start, no file I/O."""
    r = subprocess.run(
        ["node", str(TOOL / "time_resample.mjs"), str(src), f"{tolerance:g}", str(repeats)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if r.returncode != 0:
        raise RuntimeError(f"time_resample.mjs failed ({r.returncode}): {r.stderr or r.stdout}")
    return float(json.loads(r.stdout.strip().splitlines()[-1])["seconds"])


def tolerance_for_angle(degrees: float) -> float:
    """gltf-transform's per-component ``--tolerance`` "meant as" a rotation of ``degrees``:
    ``sin(angle / 2)``, the change of the one component that a turn by ``angle`` about a
    coordinate axis makes to the identity quaternion (x, y, z, w) = (0, 0, 0, 1).

    A key within it on all four components may still be up to ``4 asin(tol)`` (about twice
    the angle) off by itself, and a run of dropped keys adds up further.

    >>> round(tolerance_for_angle(0.5), 7)
    0.0043633
    """
    return math.sin(math.radians(degrees) / 2)


def largest_within(
    error: Callable[[float], float],
    grid: Sequence[float],
    bound: float,
    refine: int = 4,
) -> float | None:
    """The largest setting ``x`` with ``error(x) <= bound``, for an ``error`` that grows with
    ``x``: the ascending ``grid`` is scanned up to its first setting over the bound, then the
    interval between the last setting within and that one is halved ``refine`` times in
    log scale (midpoints rounded to 3 significant digits, so that commands stay readable).
    None when ``grid[0]`` is already over; ``grid[-1]`` when nothing is over.
    ``error`` is called once per setting tried, in increasing order of the scan then bisection.

    >>> calls = []
    >>> def err(x):
    ...     calls.append(x)
    ...     return 10 * x
    >>> largest_within(err, [0.001, 0.01, 0.1], 0.5, refine=3)
    0.0421
    >>> calls
    [0.001, 0.01, 0.1, 0.0316, 0.0562, 0.0421]
    """
    if list(grid) != sorted(grid) or not grid:
        raise ValueError("grid must be a non-empty ascending sequence")
    lo: float | None = None
    hi: float | None = None
    for x in grid:
        if error(x) <= bound:
            lo = x
        else:
            hi = x
            break
    if lo is None or hi is None:
        return lo
    for _ in range(refine):
        mid = float(f"{math.sqrt(lo * hi):.3g}")
        if not lo < mid < hi:
            break
        if error(mid) <= bound:
            lo = mid
        else:
            hi = mid
    return lo


def kept_keys(times: np.ndarray, values: np.ndarray, tolerance: float) -> np.ndarray:
    """The indices of the keys that gltf-transform's resample keeps of one LINEAR rotation
    channel (``times`` (n,), ``values`` (n, 4) in (x, y, z, w)): keyframe-resample's test,
    written again here to check what it does. A key is kept when one of its components is
    more than ``tolerance`` from the slerp between the last kept key and the next original key
    at its time, or when the angles from the last kept key to it and from it to the next add
    up to pi or more; the first and last keys are kept.

    >>> import slerp
    >>> t = np.linspace(0, 1, 11)
    >>> kept_keys(t, slerp.from_axis_angle([0, 0, 1], t), 1e-6).tolist()   # one slerp arc
    [0, 10]
    """
    t = np.asarray(times, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    n = len(t)
    keep = [0] if n else []
    for i in range(1, n - 1):
        p = keep[-1]
        if t[i] == t[i + 1] or (i == 1 and t[i] == t[0]):
            continue
        u = (t[i] - t[p]) / (t[i + 1] - t[p])
        a, b = v[p], v[i + 1]
        c = float(a @ b)
        if c < 0:
            b, c = -b, -c
        if 1.0 - c > 1e-6:
            om = math.acos(c)
            s = (a * math.sin((1 - u) * om) + b * math.sin(u * om)) / math.sin(om)
        else:
            s = a * (1 - u) + b * u
        angle = _angle(v[p], v[i]) + _angle(v[i], v[i + 1])
        if np.any(np.abs(v[i] - s) > tolerance) or angle + 2.220446049250313e-16 >= math.pi:
            keep.append(i)
    if n > 1:
        keep.append(n - 1)
    return np.asarray(keep, dtype=np.int64)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """gl-matrix's quat.getAngle, as keyframe-resample calls it: the rotation angle between."""
    d = float(a @ b)
    return math.acos(min(1.0, max(-1.0, 2 * d * d - 1)))
