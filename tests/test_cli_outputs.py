"""Outputs that never collide, folder runs and plain messages (issue 23, the command-line and
batch part): every file a command will write — its output, ``--report``, the files per clip,
a ``.gltf``'s buffers — is planned and checked before anything is written, and a collision
with an input, another output or an existing file the command did not make is refused with
the paths named, nothing overwritten; folder runs resolve links, say once which
``--out-format`` to pass, show each file's largest error with its unit; no internal error on
an empty folder or an unchecked option; warnings name their file, ``-q`` silences them;
messages speak the command line; long one-file work shows progress on a terminal."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

import slerp.batch
import slerp.io as sio
from slerp.cli import main
from slerp.errors import InvalidArgumentError

DATA = Path(__file__).resolve().parent / "data"
FREE = DATA / "bvh/bvh_python_tests/test_freebvh.bvh"
BANK = DATA / "bvh/bvh_python_tests/test_mocapbank.bvh"
FOX = DATA / "gltf/khronos/Fox.glb"
BOX = DATA / "gltf/khronos/BoxAnimated.glb"
CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"


def run(*args: object, ok: bool = True, code: int | None = None):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    if ok and code is None:
        assert res.exit_code == 0, (res.stdout, res.stderr)
    if code is not None:
        assert res.exit_code == code, (res.stdout, res.stderr)
    return res


def digest(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def error_line(res) -> str:
    (line,) = [ln for ln in res.stderr.splitlines() if ln.startswith("slerp: error:")]
    return line


# --- one file: the output and --report are never the input, nor one file -----------------------


def test_report_over_its_input_is_refused(tmp_path):
    src = tmp_path / "box.glb"
    shutil.copy(BOX, src)
    before = digest(tmp_path)
    res = run("report", src, "-o", src, code=1)
    assert f"{src} is the input" in error_line(res)
    assert digest(tmp_path) == before


@pytest.mark.parametrize("which", ["input", "output"])
def test_simplify_report_over_the_input_or_the_output_is_refused(tmp_path, which):
    src = tmp_path / "box.glb"
    shutil.copy(BOX, src)
    out = tmp_path / "small.glb"
    report = src if which == "input" else out
    before = digest(tmp_path)
    res = run("simplify", src, "-o", out, "--tolerance", "1cm", "--report", report, code=1)
    line = error_line(res)
    assert f"--report {report}" in line
    assert ("is the input" if which == "input" else "is the output (-o) too") in line
    assert digest(tmp_path) == before  # nothing written, the input untouched


def test_a_report_over_a_buffer_of_the_input_is_refused(tmp_path):
    for name in (CUBE.name, CUBE.with_suffix(".bin").name):
        shutil.copy(CUBE.parent / name, tmp_path / name)
    src, buffer = tmp_path / CUBE.name, tmp_path / CUBE.with_suffix(".bin").name
    before = digest(tmp_path)
    res = run(
        "simplify", src, "-o", tmp_path / "o.glb", "--tolerance", "1cm", "--report", buffer, code=1
    )
    assert str(buffer) in error_line(res) and "refers to" in error_line(res)
    assert digest(tmp_path) == before


def test_the_report_is_written_with_the_output(tmp_path):
    src = tmp_path / "box.glb"
    shutil.copy(BOX, src)
    res = run(
        "simplify",
        src,
        "-o",
        tmp_path / "o.glb",
        "--tolerance",
        "1cm",
        "--report",
        tmp_path / "r.html",
        "--json",
    )
    summary = json.loads(res.stdout)
    assert summary["output"] == [str(tmp_path / "o.glb")] and summary["report"] == str(
        tmp_path / "r.html"
    )
    assert (tmp_path / "r.html").read_text().startswith("<!doctype html>")


# --- companions: a foreign x.bin is never replaced ----------------------------------------------


def test_a_foreign_bin_beside_a_new_gltf_is_refused(tmp_path):
    (tmp_path / "x.bin").write_bytes(b"someone else's buffer")
    before = digest(tmp_path)
    res = run("convert", FOX, "-o", tmp_path / "x.gltf", code=1)
    line = error_line(res)
    # refused by the glTF writer itself (slerp.io), before the runner's plan sees it
    assert str(tmp_path / "x.bin") in line and "is not a file of the x.gltf" in line
    assert digest(tmp_path) == before  # no x.gltf either


def test_an_unchanged_gltf_copy_does_not_write_over_a_foreign_file(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    foreign = out / CUBE.with_suffix(".bin").name  # the input's buffer name, someone else's file
    foreign.write_bytes(b"not the cube's buffer")
    res = run("convert", CUBE, "-o", out / "copy.gltf", ok=False)
    assert foreign.read_bytes() == b"not the cube's buffer"
    if res.exit_code:  # refused (or the buffer is named after the copy: both keep the file)
        assert str(foreign) in error_line(res)


def test_rewriting_an_output_replaces_its_own_buffer(tmp_path):
    out = tmp_path / "y.gltf"
    run("convert", FOX, "-o", out, "-q")
    first = digest(tmp_path)
    run("resample", FOX, "-o", out, "--fps", 5, "-q")  # y.bin is y.gltf's: replaced
    second = digest(tmp_path)
    assert sorted(first) == sorted(second) and first != second
    back = sio.read(out)
    assert sio.paths.input_files(back) == {p.resolve() for p in tmp_path.iterdir()}


# --- folders: per-clip outputs of one input never replace another's ---------------------------


@pytest.mark.parametrize("fmt, jobs", [("npz", "1"), ("csv-wide", "2")])
def test_per_clip_outputs_never_overwrite_another_inputs_output(tmp_path, fmt, jobs):
    d = tmp_path / "in"
    d.mkdir()
    shutil.copy(FOX, d / "Fox.glb")  # clips Survey, Walk, Run: Fox_Walk.<ext> among its files
    shutil.copy(BOX, d / "Fox_Walk.glb")  # one clip: its output is Fox_Walk.<ext>
    out = tmp_path / "out"
    res = run("convert", d, "-o", out, "--out-format", fmt, "-j", jobs, code=1)
    ext = sio.extension_of(fmt)
    line = error_line(res)
    assert str(d / "Fox.glb") in line and str(d / "Fox_Walk.glb") in line
    assert str(out / f"Fox_Walk{ext}") in line and "nothing was written" in line
    # the one-clip file's output is its own; none of Fox.glb's clips was written
    assert sorted(digest(out)) == [f"Fox_Walk{ext}"]
    alone = tmp_path / "alone"
    alone.mkdir()
    run("convert", d / "Fox_Walk.glb", "-o", alone / f"Fox_Walk{ext}", "--out-format", fmt, "-q")
    assert (out / f"Fox_Walk{ext}").read_bytes() == (alone / f"Fox_Walk{ext}").read_bytes()


def _glb_with_clip_names(src: Path, dst: Path, names: list[str]) -> None:
    data = src.read_bytes()
    n = struct.unpack_from("<I", data, 12)[0]
    j = json.loads(data[20 : 20 + n])
    for a, name in zip(j["animations"], names):
        a["name"] = name
    text = json.dumps(j).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + n :]
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    dst.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)


def test_a_clip_name_too_long_for_a_file_name_is_a_clear_error(tmp_path):
    src = tmp_path / "fox.glb"
    _glb_with_clip_names(FOX, src, ["A" * 300, "Walk", "Run"])
    res = run("convert", src, "-o", tmp_path / "fox.npz", code=1)
    line = error_line(res)
    assert "bytes long" in line and "at most" in line and "File name too long" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fox.glb"]
    d = tmp_path / "in"
    d.mkdir()
    shutil.move(src, d / "fox.glb")
    res = run("convert", d, "-o", tmp_path / "out", "--out-format", "npz", code=1)
    assert "bytes long" in error_line(res) and "internal" not in res.stderr


def test_an_output_folder_reached_through_a_link_is_not_read_again(tmp_path):
    d = tmp_path / "in"
    (d / "out").mkdir(parents=True)
    shutil.copy(FREE, d / "a.bvh")
    link = tmp_path / "link"
    link.symlink_to(d / "out")
    for _ in range(2):
        res = run("convert", d, "-o", link, "--out-format", "json", "-j", "1")
        assert "total: 1 files: 1 ok" in res.stdout
    assert sorted(digest(d / "out")) == ["a.json"]


@pytest.mark.parametrize(
    "tolerance, takes", [("1cm", "gltf, glb"), ("1deg", "gltf, glb, csv, json")]
)
def test_a_folder_simplify_of_bvh_files_says_once_which_out_format_to_pass(
    tmp_path, tolerance, takes
):
    d = tmp_path / "in"
    d.mkdir()
    for src in (FREE, BANK):
        shutil.copy(src, d / src.name)
    res = run("simplify", d, "-o", tmp_path / "out", "--tolerance", tolerance, code=1)
    line = error_line(res)  # one line for the run, before any file is read
    assert "and 1 other input(s) would be written as bvh" in line
    assert f"pass --out-format with one of {takes}" in line
    assert not (tmp_path / "out").exists() and res.stdout == ""


def test_the_length_mode_table_shows_each_files_largest_error(tmp_path):
    d = tmp_path / "in"
    d.mkdir()
    for src in (FREE, BANK):
        shutil.copy(src, d / src.name)
    out = tmp_path / "out"
    res = run("simplify", d, "-o", out, "--tolerance", "1cm", "--out-format", "glb", "-j", "1")
    rows = [ln for ln in res.stdout.splitlines() if ln.startswith("ok")]
    assert len(rows) == 2 and all(" cm  " in r for r in rows), rows
    doc = json.loads(
        run("simplify", d, "-o", out, "--tolerance", "1cm", "--out-format", "glb", "--json").stdout
    )
    errs = [f["max_error_m"] for f in doc["files"]]
    assert all(0 < e <= 0.01 for e in errs) and doc["totals"]["max_error_m"] == max(errs)


# --- no internal error on plain inputs ----------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [["inspect"], ["resample", "--fps", "10"], ["simplify", "--tolerance", "1deg"]],
    ids=lambda a: a[0],
)
def test_a_folder_with_no_readable_file_is_a_clear_error(tmp_path, args):
    d = tmp_path / "empty"
    d.mkdir()
    (d / "notes.txt").write_text("not an animation")
    out = [] if args[0] == "inspect" else ["-o", tmp_path / "out"]
    res = run(args[0], d, *out, *args[1:], code=1)
    line = error_line(res)
    assert "no input file" in line and str(d) in line and "--glob" in line
    assert "internal" not in res.stderr


@pytest.mark.parametrize(
    "operation, options, words",
    [
        ("simplify_world", {"tolerance": "abc"}, ["tolerance 'abc'", "not a number"]),
        ("simplify_world", {"tolerance": 5}, ["is an angle; a length is needed"]),
        ("simplify_world", {"tolerance": "1cm", "shell": "wide"}, ["shell 'wide'"]),
        ("simplify_world", {"tolerance": "1cm", "quantize": "int4"}, ["quantize must be one of"]),
        ("simplify_world", {"tolerance": "1cm", "refit": "yes"}, ["refit must be True or False"]),
        ("simplify_world", {"tolerance": "1cm", "joint_tolerances": {"Hips": "x"}}, ["Hips"]),
        ("simplify_world", {"tolerance": "1cm", "bvh_unit": "furlong"}, ["bvh_unit must be"]),
        ("simplify_world", {"tolerance": "1cm", "report": "r.html"}, ["for one input file"]),
        ("simplify", {"tolerance": "1cm"}, ["is a length; an angle is needed"]),
        ("simplify", {"tolerance": "1deg", "method": "cubic"}, ["method must be one of"]),
        ("resample", {"fps": "10"}, ["fps must be a positive number"]),
        ("resample", {}, ["fps is required"]),
        ("resample", {"fps": 10, "names": [3]}, ["names must be names"]),
        ("convert", {"format": "fbx"}, ["format must be one of"]),
        ("convert", {"degrees": 1}, ["degrees must be True or False"]),
        ("positions", {"format": "glb"}, ["format must be one of csv, json, npz"]),
        ("positions", {"in_place": True}, ["does not write over its input"]),
    ],
)
def test_batch_options_are_checked_before_any_file_is_read(
    tmp_path, monkeypatch, operation, options, words
):
    import slerp.batch.tasks

    def no_read(*a, **k):
        raise AssertionError("a file was read")

    monkeypatch.setattr(slerp.batch.tasks, "read", no_read)
    d = tmp_path / "in"
    d.mkdir()
    shutil.copy(FREE, d / "a.bvh")
    with pytest.raises(InvalidArgumentError) as e:
        slerp.batch.run(operation, [d], tmp_path / "out", jobs=1, **options)
    for w in words:
        assert w in str(e.value), str(e.value)
    assert "--" not in str(e.value)  # Python keywords, not flags
    assert not (tmp_path / "out").exists()


# --- messages: the command line's words, warnings naming their file -----------------------------


def test_messages_speak_the_command_line(tmp_path):
    src = tmp_path / "a.bvh"
    shutil.copy(FREE, src)
    line = error_line(run("convert", src, "-o", src, code=1))
    assert "pass --in-place to overwrite it" in line and "in_place" not in line
    line = error_line(run("resample", src, "--fps", 10, code=1))
    assert "give -o OUT, or --in-place" in line and "output=" not in line
    line = error_line(run("resample", tmp_path, "--fps", 10, code=1))
    assert "give -o OUTDIR, or --in-place" in line and "out_dir" not in line
    line = error_line(run("convert", tmp_path, "-o", tmp_path, code=1))
    assert "pass --in-place" in line and "in_place" not in line
    line = error_line(run("resample", src, "-o", tmp_path / "b.bvh", "--fps", -3, code=1))
    assert "--fps must be a positive number" in line
    # a buffer of the input, known once it is read: the library's own check, in CLI words
    for name in (CUBE.name, CUBE.with_suffix(".bin").name):
        shutil.copy(CUBE.parent / name, tmp_path / name)
    line = error_line(
        run("convert", tmp_path / CUBE.name, "-o", tmp_path / "03_animated_cube.bin", code=1)
    )
    assert "a file the input refers to" in line and "--in-place" in line and "in_place" not in line
    # the Python API says the Python names
    with pytest.raises(InvalidArgumentError, match=r"in_place=True"):
        slerp.batch.run_file("convert", src, src)


@pytest.mark.parametrize(
    "args, meant",
    [
        (["--tolerance", "1", "cm"], "--tolerance 1cm"),
        (["--tolerance", "0.5", "deg"], "--tolerance 0.5deg"),
        (["--tolerance", "1cm", "--shell", "3", "cm"], "--shell 3cm"),
        (["--tolerance", "1cm", "--joint", "Hips=5", "mm"], "--joint Hips=5mm"),
    ],
)
def test_a_unit_apart_from_its_number_is_pointed_out(tmp_path, args, meant):
    res = run("simplify", FREE, "-o", tmp_path / "o.glb", *args, code=1)
    line = error_line(res)
    assert f"did you mean {meant}?" in line and "several" not in line
    assert list(tmp_path.iterdir()) == []


def _bad_frames(path: Path) -> None:
    path.write_bytes(BANK.read_bytes().replace(b"Frames:\t455", b"Frames:\t456"))


def test_folder_warnings_name_their_file_and_quiet_silences_them(tmp_path):
    d = tmp_path / "in"
    d.mkdir()
    _bad_frames(d / "w.bvh")  # a reader's warning, which names its file and line itself
    shutil.copy(FOX, d / "fox.glb")  # a writer's warning (one file per clip), which does not
    res = run("convert", d, "-o", tmp_path / "out", "--out-format", "npz", "-j", "1")
    warned = [ln for ln in res.stderr.splitlines() if ln.startswith("slerp: warning:")]
    assert len(warned) == 2, res.stderr
    assert warned[0].startswith(f"slerp: warning: {d / 'fox.glb'}: an .npz holds one clip")
    assert warned[1].startswith(f"slerp: warning: {d / 'w.bvh'}:118: 'Frames: 456' but 455")
    res = run("convert", d, "-o", tmp_path / "out2", "--out-format", "npz", "-j", "2", "-q")
    assert res.stderr == "" and res.stdout == ""
    # one file: the warning as it was (its file is the command's), and -q silences it too
    assert "slerp: warning:" in run("inspect", d / "w.bvh").stderr
    assert run("inspect", d / "w.bvh", "-q").stderr == ""


def test_long_one_file_work_shows_progress_on_a_terminal(tmp_path):
    from test_batch import _on_a_terminal

    # the bar appears after Activity.DELAY seconds of work: none here, so it shows at once
    code = (
        "import sys; import slerp.cli.common as c; c.Activity.DELAY = 0.0; "
        "from slerp.cli import main; sys.argv[0] = 'slerp'; main()"
    )
    args = ["simplify", str(FREE), "-o", str(tmp_path / "o.glb"), "--tolerance", "1cm"]
    shown = _on_a_terminal(args, python=["-c", code])
    assert f"simplifying {FREE}" in shown and "total:" in shown
    plain = subprocess.run(
        [sys.executable, "-c", code, *args, "--json"], capture_output=True, text=True, check=True
    )
    assert "simplifying" not in plain.stderr and json.loads(plain.stdout)["mode"]
    assert os.path.getsize(tmp_path / "o.glb") > 0
