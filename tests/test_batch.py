"""Folders of files (issue 16): slerp.batch.run, slerp.io.read_many and the file commands with
several inputs, a folder or ``-`` — every good file done exactly as the one-file command does
it, every bad one reported, the exit codes, the mirrored output tree, --resume, the progress
bar only on a terminal."""

from __future__ import annotations

import json
import os
import pty
import select
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp.batch
import slerp.io as sio
from slerp.batch import Operation, Outcome
from slerp.cli import main
from slerp.errors import InvalidArgumentError

DATA = Path(__file__).resolve().parent / "data"
BANK = DATA / "bvh/bvh_python_tests/test_mocapbank.bvh"
FREE = DATA / "bvh/bvh_python_tests/test_freebvh.bvh"
BOX = DATA / "gltf/khronos/BoxAnimated.glb"
CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"

GOOD = ["bank.bvh", "sub/free.bvh", "sub/deeper/box.glb", "cube/03_animated_cube.gltf", "hip.csv"]
BAD = ["sub/truncated.bvh", "sub/deeper/notes.json"]


def run(*args, ok=True, input=None):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False, input=input)
    if ok:
        assert res.exit_code == 0, (res.stdout, res.stderr)
    return res


@pytest.fixture
def folder(tmp_path):
    """good files, a truncated BVH, a JSON that is not an animation, a .txt (not looked at)
    and a glTF's .bin (part of the .gltf), in a tree."""
    d = tmp_path / "in"
    (d / "sub/deeper").mkdir(parents=True)
    (d / "cube").mkdir()
    shutil.copy(BANK, d / "bank.bvh")
    shutil.copy(FREE, d / "sub/free.bvh")
    shutil.copy(BOX, d / "sub/deeper/box.glb")
    shutil.copy(CUBE, d / "cube")
    shutil.copy(CUBE.with_suffix(".bin"), d / "cube")
    (d / "hip.csv").write_text("time,x,y,z,w\n0,0,0,0,1\n1,0,0,0.6,0.8\n2,0,0,1,0\n")
    (d / "sub/truncated.bvh").write_bytes(BANK.read_bytes()[:-3000])
    (d / "sub/deeper/notes.json").write_text('{"title": "not an animation"}')
    (d / "readme.txt").write_text("the glob leaves me out")
    return d


def tree(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def one_file(tmp_path: Path, cmd: str, src: Path, name: str, *args) -> bytes:
    """The output of the one-file command for ``src`` (written elsewhere)."""
    dst = tmp_path / "single" / name
    dst.parent.mkdir(parents=True, exist_ok=True)
    run(cmd, src, "-o", dst, *args, "-q")
    return dst.read_bytes()


@pytest.mark.parametrize(
    "cmd, args, ext, jobs",
    [
        ("convert", ["--out-format", "json"], ".json", "2"),
        ("resample", ["--fps", "12"], None, "1"),
    ],
)
def test_a_folder_every_good_file_done_as_one_file_bad_ones_reported(
    tmp_path, folder, cmd, args, ext, jobs
):
    out = tmp_path / "out"
    res = run(cmd, folder, "-o", out, *args, "--jobs", jobs, ok=False)
    assert res.exit_code == 1, (res.stdout, res.stderr)
    # each bad file reported on stderr, with its message, and in the table
    errs = [ln for ln in res.stderr.splitlines() if ln.startswith("slerp: error:")]
    assert len(errs) == 2
    assert any("truncated.bvh" in e and "truncated" in e.split("truncated.bvh", 1)[1] for e in errs)
    assert any("notes.json" in e and "tracks" in e for e in errs)
    rows = res.stdout.splitlines()
    assert (
        sum(r.startswith("bad input") for r in rows) == 2 and "total: 7 files: 5 ok" in res.stdout
    )
    # the tree mirrors the input's; nothing for the bad files, no temporary files
    names = {g if ext is None else str(Path(g).with_suffix(ext)) for g in GOOD}
    written = tree(out)
    assert names <= written
    assert {p for p in written if not p.endswith(".bin")} == names
    # byte for byte what the one-file command writes
    for g in GOOD:
        name = Path(g).name if ext is None else Path(g).with_suffix(ext).name
        expect = one_file(tmp_path, cmd, folder / g, name, *args)
        got = out / (g if ext is None else Path(g).with_suffix(ext))
        assert got.read_bytes() == expect, g


def test_paths_on_stdin_and_several_files(tmp_path, folder):
    listing = f"{folder / 'bank.bvh'}\n\n{folder / 'sub/free.bvh'}\n"
    res = run("convert", "-", "-o", tmp_path / "o", "--out-format", "csv", "-j", "1", input=listing)
    assert tree(tmp_path / "o") == {"bank.csv", "sub/free.csv"}  # below their common folder
    assert "total: 2 files: 2 ok" in res.stdout
    # several files given: the same
    run("convert", folder / "bank.bvh", folder / "hip.csv", "-o", tmp_path / "p", "-j", "1")
    assert tree(tmp_path / "p") == {"bank.bvh", "hip.csv"}
    assert (tmp_path / "p/bank.bvh").read_bytes() == BANK.read_bytes()  # lossless round trip


def test_inspect_a_folder_json_and_text(folder):
    res = run("inspect", folder, "--json", "-j", "1", ok=False)
    assert res.exit_code == 1
    doc = json.loads(res.stdout)
    assert doc["totals"]["files"] == 7 and doc["totals"]["bad_input"] == 2
    rows = {Path(r["input"]).name: r for r in doc["files"]}
    assert rows["bank.bvh"]["details"]["format"] == "bvh" and rows["bank.bvh"]["status"] == "ok"
    assert rows["truncated.bvh"]["status"] == "bad input"
    assert rows["bank.bvh"]["keys_before"] == sum(
        t["keys"] for t in rows["bank.bvh"]["details"]["tracks"]
    )
    text = run("inspect", folder, "-j", "1", ok=False).stdout
    single = run("inspect", folder / "bank.bvh").stdout
    assert single.replace(str(folder / "bank.bvh"), "") in text.replace(
        str(folder / "bank.bvh"), ""
    )
    assert "status" in text and "total: 7 files" in text


def test_resume_skips_what_is_up_to_date(tmp_path, folder):
    out = tmp_path / "out"
    run("resample", folder, "-o", out, "--fps", 10, "-j", "1", ok=False)
    before = {p: (out / p).stat().st_mtime_ns for p in tree(out)}
    later = (folder / "hip.csv").stat().st_mtime_ns + 10**9  # hip.csv changed since
    os.utime(folder / "hip.csv", ns=(later, later))
    res = run("resample", folder, "-o", out, "--fps", 10, "-j", "1", "--resume", ok=False)
    assert res.exit_code == 1  # the bad files are tried again, and still bad
    assert "4 skipped" in res.stdout and "total: 7 files: 1 ok" in res.stdout
    after = {p: (out / p).stat().st_mtime_ns for p in tree(out)}
    assert [p for p in before if after[p] != before[p]] == ["hip.csv"]


def test_python_runner_results_in_input_order_and_totals(tmp_path, folder):
    results = slerp.batch.run(
        "simplify", [folder], tmp_path / "o", jobs=1, tolerance="0.5deg", format="json"
    )
    order = [r.input for r in results]
    assert order == sio.expand([folder])
    t = slerp.batch.totals(results)
    assert (t.files, t.ok, t.bad_input, t.internal_error) == (7, 5, 2, 0)
    ok = [r for r in results if r.status == "ok"]
    assert all(r.keys_after <= r.keys_before and r.max_error <= np.radians(0.5) for r in ok)
    assert t.max_error == max(r.max_error for r in ok)
    for r in ok:
        back = sio.read(r.output)
        assert sum(len(x) for x in back.tracks) == r.keys_after
    assert slerp.batch.exit_code(results) == 1


def _explode(doc, out, *, in_place=False):
    if doc.path.name == "hip.csv":
        raise RuntimeError("a bug")
    return Outcome([], 1, 1)


def test_an_internal_error_on_one_file_is_exit_2_and_the_others_go_on(tmp_path, folder):
    op = Operation("explode", _explode)
    results = slerp.batch.run(op, [folder], tmp_path / "o", jobs=1)
    by = {r.input.name: r for r in results}
    assert by["hip.csv"].status == "internal error"
    assert "internal error: RuntimeError: a bug" in by["hip.csv"].message
    assert str(folder / "hip.csv") in by["hip.csv"].message
    assert by["bank.bvh"].status == "ok" and by["truncated.bvh"].status == "bad input"
    assert slerp.batch.exit_code(results) == 2


def _die(doc, out, *, in_place=False):
    if doc.path.name == "hip.csv":
        os._exit(3)  # a worker process killed (a signal, out of memory)
    return Outcome([], 1, 1)


def test_a_dying_worker_process_is_an_internal_error_never_a_hang(tmp_path, folder):
    results = slerp.batch.run(Operation("die", _die), [folder], tmp_path / "o", jobs=2)
    assert [r.input for r in results] == sio.expand([folder])
    by = {r.input.name: r for r in results}
    assert by["hip.csv"].status == "internal error"
    assert "a worker process died" in by["hip.csv"].message
    assert {r.status for r in results} <= {"ok", "bad input", "internal error"}
    assert slerp.batch.exit_code(results) == 2


def test_bad_requests_are_refused_before_any_file(tmp_path, folder):
    with pytest.raises(InvalidArgumentError, match="fps"):
        slerp.batch.run("resample", [folder], tmp_path / "o", jobs=1, fps=-1)
    with pytest.raises(InvalidArgumentError, match="unexpected keyword argument 'fsp'"):
        slerp.batch.run("resample", [folder], tmp_path / "o", jobs=1, fps=1, fsp=2)
    with pytest.raises(InvalidArgumentError, match="no output folder"):
        slerp.batch.run("resample", [folder], None, jobs=1, fps=1)
    with pytest.raises(InvalidArgumentError, match="over its input"):
        slerp.batch.run("convert", [folder], folder, jobs=1)
    shutil.copy(folder / "hip.csv", folder / "sub/hip.csv")
    (folder / "hip.json").write_text('{"tracks": []}')
    with pytest.raises(InvalidArgumentError, match="would both be written"):
        slerp.batch.run("convert", [folder], tmp_path / "o", jobs=1, format="bvh", glob="hip*")
    with pytest.raises(InvalidArgumentError, match="operation must be one of"):
        slerp.batch.run("positionz", [folder], tmp_path / "o")
    with pytest.raises(FileNotFoundError):
        slerp.batch.run("inspect", [folder / "missing"], jobs=1)
    assert not (tmp_path / "o").exists()
    res = run("resample", folder, "--fps", 10, ok=False)
    assert res.exit_code == 1 and "-o OUTDIR" in res.stderr
    res = run(
        "convert", folder / "bank.bvh", folder / "hip.csv", "-o", tmp_path / "x.json", ok=False
    )
    assert res.exit_code == 1 and "looks like a file name" in res.stderr
    assert not (tmp_path / "x.json").exists()
    res = run("inspect", folder, tmp_path / "missing.bvh", ok=False)
    assert res.exit_code == 1 and "missing.bvh: No such file" in res.stderr


def test_an_output_folder_inside_the_input_is_not_an_input(folder):
    out = folder / "out"
    run("convert", folder, "-o", out, "--glob", "*.csv", "-j", "1")
    run("convert", folder, "-o", out, "--glob", "*.csv", "-j", "1")  # not out/hip.csv again
    assert tree(out) == {"hip.csv"}


def test_in_place_over_a_folder(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    for k in range(2):
        (d / f"{k}.csv").write_text("time,x,y,z,w\n0,0,0,0,1\n1,0,0,1,0\n")
    run("resample", d, "--fps", 4, "--in-place", "-q", "-j", "1")
    assert [len(sio.read(d / f"{k}.csv").tracks[0]) for k in range(2)] == [5, 5]


def test_read_many_in_processes(folder):
    got = dict(sio.read_many([folder], jobs=2))
    assert sorted(got) == sio.expand([folder])
    assert isinstance(got[folder / "sub/truncated.bvh"], sio.FormatError)
    assert "truncated" in str(got[folder / "sub/truncated.bvh"])
    doc, ref = got[folder / "bank.bvh"], sio.read(folder / "bank.bvh")
    assert doc.names == ref.names
    assert all(np.array_equal(a.rotations, b.rotations) for a, b in zip(doc.tracks, ref.tracks))


def test_import_slerp_does_not_load_dask():
    code = (
        "import sys, slerp, slerp.io, slerp.batch; print(sorted(m for m in sys.modules "
        "if m.split('.')[0] in ('dask', 'distributed')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def _on_a_terminal(args: list[str], python: Sequence[str] = ("-m", "slerp.cli")) -> str:
    """Run ``slerp ARGS`` (``python ... ARGS``) with stdout and stderr on a pseudo-terminal;
    all it printed."""
    leader, follower = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, *python, *args],
        stdout=follower,
        stderr=follower,
        stdin=subprocess.DEVNULL,
        env={**os.environ, "COLUMNS": "120", "TERM": "xterm"},
    )
    os.close(follower)
    chunks = []
    while True:
        r, _, _ = select.select([leader], [], [], 60)
        if not r:
            proc.kill()
            raise AssertionError("no output for 60 s")
        try:
            data = os.read(leader, 65536)
        except OSError:  # the terminal closed: the process is done
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=60)
    os.close(leader)
    return b"".join(chunks).decode("utf-8", "replace")


def test_progress_only_on_a_terminal_never_in_json_or_a_pipe(tmp_path, folder):
    args = ["resample", str(folder), "-o", str(tmp_path / "o"), "--fps", "10", "-j", "1"]
    shown = _on_a_terminal(args)
    assert "files/s" in shown and "frames/s" in shown and "7/7 files" in shown
    assert "total: 7 files" in shown
    as_json = _on_a_terminal([*args, "--json"])
    assert "frames/s" not in as_json and '"totals"' in as_json
    piped = subprocess.run(
        [sys.executable, "-m", "slerp.cli", *args], capture_output=True, text=True
    )
    assert piped.returncode == 1
    assert "frames/s" not in piped.stdout + piped.stderr and "total: 7 files" in piped.stdout


def test_sigkill_of_a_jobs_2_run_changes_no_input_and_leaves_no_partial_output(tmp_path):
    """The runner writes each input's files in one transaction, here: a run killed at any
    moment (its workers too) leaves every input as it was and every output complete (the
    bytes of an unkilled run) or absent; the next run recovers what was left and finishes."""
    import random
    import signal
    import time

    d = tmp_path / "in"
    d.mkdir()
    for k in range(6):
        shutil.copy(BANK if k % 2 else FREE, d / f"clip{k}.bvh")
    shutil.copy(CUBE, d)
    shutil.copy(CUBE.with_suffix(".bin"), d)
    inputs = {p.name: p.read_bytes() for p in d.iterdir()}
    args = ["convert", str(d), "--out-format", "gltf", "-q"]
    ref = tmp_path / "ref"
    run(*args, "-o", ref, "-j", "1")
    want = {p.relative_to(ref).as_posix(): p.read_bytes() for p in ref.rglob("*") if p.is_file()}
    rng = random.Random(7)
    for trial in range(6):
        out = tmp_path / f"out{trial}"
        proc = subprocess.Popen(
            [sys.executable, "-m", "slerp.cli", *args, "-o", str(out), "-j", "2"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        time.sleep(rng.uniform(0.5, 4.0))
        os.killpg(proc.pid, signal.SIGKILL)  # the runner and its worker processes
        proc.wait(timeout=60)
        assert {p.name: p.read_bytes() for p in d.iterdir()} == inputs
        got = {p.relative_to(out).as_posix(): p for p in out.rglob("*") if p.is_file()}
        for name, p in got.items():
            if not p.name.startswith("."):  # a killed transaction's journal or temporary
                assert p.read_bytes() == want[name], (trial, name)
        run(*args, "-o", out, "-j", "1")  # the next run recovers and finishes
        done = {
            p.relative_to(out).as_posix(): p.read_bytes() for p in out.rglob("*") if p.is_file()
        }
        assert done == want, trial
