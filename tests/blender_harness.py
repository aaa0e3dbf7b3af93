"""Blender's glTF importer from the tests: ``probe(path, animation, times)`` runs
tests/blender_probe.py in a background Blender (``blender -b --factory-startup``, one process
per call, with a timeout) and returns its JSON (see the probe's docstring for the fields).

Blender is Debian's package (``make test`` installs ``blender`` and ``python3-numpy`` as root
with apt-get, like Chromium). Without it, or without numpy for its Python, the callers skip
with a loud reason, and fail under ``CI`` (like the validator and browser tests).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pytest

PROBE = Path(__file__).resolve().parent / "blender_probe.py"
TIMEOUT = 120  # seconds per Blender process (an import of the robot takes about 2)


def _missing(why: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"Blender needed under CI: {why}")
    pytest.skip(f"!! Blender import tests SKIPPED: {why}")


def blender() -> str:
    """The Blender executable, or skip (fail under CI)."""
    exe = shutil.which("blender")
    if exe is None:
        _missing("blender is not installed (Debian: apt-get install blender python3-numpy)")
    assert exe is not None
    return exe


def probe(path: Path, animation: str | None = None, times: Iterable[float] = ()) -> dict:
    """Import ``path`` in Blender; with ``animation``, Blender's world positions (glTF's Y-up)
    of every bone head and object at ``times`` (seconds)."""
    cmd = [blender(), "-b", "--factory-startup", "--python-exit-code", "2",
           "--python", str(PROBE), "--", str(path)]  # fmt: skip
    if animation is not None:
        cmd += ["--animation", animation, "--times", ",".join(repr(float(t)) for t in times)]
    r = subprocess.run(
        cmd,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
        # Blender's own Python (the system's): none of the test venv's paths or user site
        env={
            **{k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")},
            "PYTHONNOUSERSITE": "1",
        },
    )
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    assert r.returncode == 0 and lines, (r.returncode, r.stdout[-3000:], r.stderr[-3000:])
    out = json.loads(lines[-1])
    if "tool_missing" in out:
        _missing(out["tool_missing"])
    return out


def bone_heads(result: dict, armature: str) -> dict[str, np.ndarray]:
    """Bone name -> (times, 3) world heads (glTF's Y-up) of one armature."""
    return {b: np.array(v) for b, v in result["positions"]["bones"][armature].items()}


def object_positions(result: dict) -> dict[str, np.ndarray]:
    """Object name -> (times, 3) world positions (glTF's Y-up)."""
    return {o: np.array(v) for o, v in result["positions"]["objects"].items()}


def action(result: dict, name: str) -> dict:
    """The action called ``name`` (the importer's ``ANIMATION_OBJECT``)."""
    found = [a for a in result["actions"] if a["name"] == name]
    assert len(found) == 1, (name, [a["name"] for a in result["actions"]])
    return found[0]


def channels_of(clip) -> dict[str, dict[str, list[int]]]:
    """A slerp clip's animated (joint, path) as the fcurves Blender's importer makes of them:
    joint -> {rotation_quaternion: [0..3], location: [0..2], scale: [0..2]}."""
    prop = {"rotation": ("rotation_quaternion", 4), "translation": ("location", 3),
            "scale": ("scale", 3)}  # fmt: skip
    out: dict[str, dict[str, list[int]]] = {}
    for j, p in clip.channels:
        name, n = prop[p]
        out.setdefault(j, {})[name] = list(range(n))
    return out
