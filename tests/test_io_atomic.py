"""All files or none (issue 10, item 4), modes as a plain write gives them (item 12), and a
kill test: SIGKILL in the middle of a multi-file write (.gltf + .bin) leaves, once the next
run has recovered, either all old or all new files and no temporary."""

from __future__ import annotations

import os
import random
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

import slerp.io as sio
from slerp.io import _atomic

DATA = Path(__file__).resolve().parent / "data"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"


def listing(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir())


def two_versions(tmp_path: Path):
    """The (.gltf, .bin) bytes of Fox as written (old) and with a track changed (new)."""
    doc = sio.read(FOX)
    old = dict((p.name, b) for p, b in sio.encode(tmp_path / "fox.gltf", doc))
    t = doc.tracks[0]
    doc.replace(t, t.with_keys(t.times, -t.rotations))
    new = dict((p.name, b) for p, b in sio.encode(tmp_path / "fox.gltf", doc))
    assert old.keys() == new.keys() == {"fox.gltf", "fox.bin"}
    assert old["fox.gltf"] != new["fox.gltf"] and old["fox.bin"] != new["fox.bin"]
    return doc, old, new


def state(d: Path) -> dict[str, bytes]:
    return {n: (d / n).read_bytes() for n in ("fox.gltf", "fox.bin") if (d / n).exists()}


def test_second_target_failing_leaves_the_first(tmp_path):
    doc, old, new = two_versions(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "fox.gltf").write_bytes(b"old gltf")
    (out / "fox.bin").mkdir()  # the .bin cannot be replaced: a directory is in the way
    with pytest.raises(OSError, match="fox.bin"):
        sio.write(out / "fox.gltf", doc)
    assert (out / "fox.gltf").read_bytes() == b"old gltf"
    assert listing(out) == ["fox.bin", "fox.gltf"]  # no temporary, no backup, no journal
    assert listing(out / "fox.bin") == []


def test_a_failed_rename_puts_every_old_file_back(tmp_path, monkeypatch):
    doc, old, new = two_versions(tmp_path)
    sio.write(tmp_path / "fox.gltf", doc)  # the current files: "new"
    before = state(tmp_path)
    calls = {"n": 0}
    real = os.replace

    def flaky(a, b):
        if str(a).endswith(".tmp") and not str(a).endswith("-tmp"):
            calls["n"] += 1
            if calls["n"] == 2:
                raise OSError(5, "Input/output error")
        return real(a, b)

    monkeypatch.setattr(_atomic.os, "replace", flaky)
    t = doc.tracks[1]
    doc.replace(t, t.with_keys(t.times, -t.rotations))
    with pytest.raises(OSError, match="Input/output error"):
        sio.write(tmp_path / "fox.gltf", doc)
    assert calls["n"] == 2
    assert state(tmp_path) == before
    assert listing(tmp_path) == ["fox.bin", "fox.gltf"]


def test_new_files_get_the_umask_mode_and_old_ones_keep_theirs(tmp_path):
    doc = sio.read(FOX)
    old = os.umask(0o022)
    try:
        written = sio.write(tmp_path / "a.gltf", doc)
        for p in written:
            assert stat.S_IMODE(p.stat().st_mode) == 0o644, p
        os.chmod(tmp_path / "a.gltf", 0o640)
        sio.write(tmp_path / "a.gltf", doc)
        assert stat.S_IMODE((tmp_path / "a.gltf").stat().st_mode) == 0o640
        os.umask(0o027)
        with pytest.warns(sio.FormatWarning, match="dropped the translation channels"):
            sio.write(tmp_path / "b.json", doc)
        assert stat.S_IMODE((tmp_path / "b.json").stat().st_mode) == 0o640
    finally:
        os.umask(old)


def test_reports_get_the_umask_mode(tmp_path):
    from slerp.report.build import _write_atomic

    old = os.umask(0o022)
    try:
        _write_atomic(tmp_path / "r" / "report.html", "<html></html>")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "r" / "report.html").stat().st_mode) == 0o644
    assert listing(tmp_path / "r") == ["report.html"]


# --- the kill test ----------------------------------------------------------------------------

CHILD = r"""
import os, sys, time
from pathlib import Path
import slerp.io as sio
from slerp.io import _atomic

out, stage, flip = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
doc = sio.read(sys.argv[4])
if flip:
    t = doc.tracks[0]
    doc.replace(t, t.with_keys(t.times, -t.rotations))
marker = out.parent / "marker"
real_replace, real_write = _atomic.os.replace, _atomic._write_file

def pause():
    marker.write_text("x")
    time.sleep(60)

def replace(a, b):
    r = real_replace(a, b)
    if stage == "rename" and str(a).endswith(".tmp") and not str(a).endswith("-tmp"):
        pause()  # after the first file is in place, before the second
    return r

def write_file(p, data, mode):
    real_write(p, data, mode)
    if stage == "prepare" and str(p).endswith(".tmp"):
        pause()  # after the first temporary, before the commit point

_atomic.os.replace = replace
_atomic._write_file = write_file
if stage == "loop":
    k = 0
    while True:
        if k == 1:
            marker.write_text("x")
        t = doc.tracks[0]
        doc.replace(t, t.with_keys(t.times, -t.rotations))
        sio.write(out, doc)
        k += 1
sio.write(out, doc)
"""


def run_child(tmp_path: Path, stage: str, flip: int, kill_after: float | None = None):
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    marker = tmp_path / "marker"
    marker.unlink(missing_ok=True)
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    p = subprocess.Popen(
        [sys.executable, str(script), str(tmp_path / "fox.gltf"), stage, str(flip), str(FOX)],
        env=env,
    )
    try:
        deadline = time.monotonic() + 120
        while not marker.exists():
            assert p.poll() is None, "the writer ended before the point of the kill"
            assert time.monotonic() < deadline, "the writer never reached the point of the kill"
            time.sleep(0.01)
        if kill_after:
            time.sleep(kill_after)
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    marker.unlink(missing_ok=True)
    script.unlink()


def next_write(d: Path) -> None:
    """Any write into ``d`` recovers its folder first (reads never do)."""
    _atomic.write_atomic(d / "note.txt", b"x")
    (d / "note.txt").unlink()


@pytest.mark.parametrize(("stage", "expect"), [("prepare", "old"), ("rename", "new")])
def test_sigkill_during_a_multi_file_write(tmp_path, stage, expect):
    doc, old, new = two_versions(tmp_path)
    sio.write(tmp_path / "fox.gltf", sio.read(FOX))
    assert state(tmp_path) == old
    run_child(tmp_path, stage, 1)
    left = listing(tmp_path)
    assert any(".slerp-" in n for n in left), left  # the killed write left its traces
    before = {n: (tmp_path / n).read_bytes() for n in left}
    if stage == "rename":
        assert state(tmp_path) not in (old, new)  # killed between the two renames: mixed
        # a read refuses the mixed pair and names the way out; it changes nothing
        with pytest.raises(sio.FormatError, match="interrupted slerp write .* next slerp write"):
            sio.read(tmp_path / "fox.gltf")
    else:  # killed before the commit point: the targets are the old ones, a read reads them
        sio.read(tmp_path / "fox.gltf")
    assert {n: (tmp_path / n).read_bytes() for n in listing(tmp_path)} == before
    next_write(tmp_path)  # the next write recovers first
    assert state(tmp_path) == (old if expect == "old" else new)
    assert listing(tmp_path) == ["fox.bin", "fox.gltf"]


def test_sigkill_at_random_moments(tmp_path, monkeypatch):
    # an owner file killed before its record is an orphan once old (10 s); here at once
    monkeypatch.setattr(_atomic, "_ORPHAN_AGE", 0.0)
    doc, old, new = two_versions(tmp_path)
    sio.write(tmp_path / "fox.gltf", sio.read(FOX))
    rng = random.Random(10)
    for _ in range(6):
        run_child(tmp_path, "loop", 0, kill_after=rng.uniform(0, 0.3))
        next_write(tmp_path)
        assert state(tmp_path) in (old, new)
        assert listing(tmp_path) == ["fox.bin", "fox.gltf"]
        sio.read(tmp_path / "fox.gltf")


def test_a_live_writers_files_are_left_alone(tmp_path):
    # a journal of a running process (this one) is not "recovered" by another transaction
    tx = _atomic.Transaction()
    tx.add(tmp_path / "a.json", b"{}")
    names = listing(tmp_path)
    assert any(n.endswith(".prepare") for n in names) and any(n.endswith(".tmp") for n in names)
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == names
    tx.commit()
    assert listing(tmp_path) == ["a.json"]
