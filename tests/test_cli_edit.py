"""``slerp edit`` (issue 25): what it writes is the library's edit, read back; its summary
names each edit; what a file cannot hold is refused naming the option."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from click.testing import CliRunner

import slerp.io as sio
from slerp.cli import main

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"


def run(*args: object, code: int = 0):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == code, (res.stdout, res.stderr)
    return res


def test_edit_writes_the_library_edit(tmp_path):
    out = tmp_path / "part.bvh"
    res = run("edit", CMU, "-o", out, "--trim", "1:3", "--speed", "2", "--json")
    info = json.loads(res.stdout)
    (c,) = info["clips"]
    assert c["edits"] == ["trim: exact", "retime: exact"] and c["max_change"] == 0.0
    back = sio.read(out).clips[0]
    clip = sio.read(CMU).clips[0]
    grid = clip.channel("Hips", "rotation").times
    a = grid[np.argmin(np.abs(grid - 1))]
    want = clip.trim(a, grid[np.argmin(np.abs(grid - 3))], rebase=True).retime(2.0)
    t = back.channel("Hips", "rotation").times
    assert t.shape == want.channel("Hips", "rotation").times.shape
    q = back.sample(t).rotations
    w = want.sample(t).rotations
    assert np.max(np.abs(np.abs(np.sum(q * w, axis=-1)) - 1)) <= 1e-9  # BVH's decimals


def test_edit_text_summary_and_refusals(tmp_path):
    res = run("edit", FOX, "-o", tmp_path / "f.glb", "--clip", "Walk", "--loop", "0.2")
    assert "clip Walk" in res.stdout and "close_loop" in res.stdout
    res = run("edit", CMU, "-o", tmp_path / "m.bvh", "--mirror", code=1)
    assert "mirror" in res.stderr and "rest offsets" in res.stderr
    res = run("edit", CMU, "-o", tmp_path / "m.bvh", "--speed", "-1", code=1)
    assert "--speed" in res.stderr
    res = run("edit", CMU, "-o", tmp_path / "m.bvh", "--trim", "5:1", code=1)
    assert "end" in res.stderr
    res = run("edit", FOX, "-o", tmp_path / "x.glb", "--clip", "Swim", code=1)
    assert "'Swim'" in res.stderr
    assert not (tmp_path / "m.bvh").exists()
