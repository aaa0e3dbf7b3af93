"""The format table (slerp.io.formats): the built-in rows and their views, what each row claims
checked against what its reader and writer do, registration, and a format added as one module
plus one row, read, written, listed by the command line and taken by folder runs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io as sio
from slerp import options
from slerp.io import formats

DATA = Path(__file__).parent / "data"
ALL = ("rotation", "translation", "scale")


def test_the_views_are_the_table():
    assert sio.FORMATS == formats.names() == options.FORMATS  # the built-in rows
    assert sio.TEXT_FORMATS == options.TEXT_FORMATS == ("csv", "json")
    assert sio.EXTENSIONS == {e: r.name for e, r in formats.owners().items()}
    assert list(sio.EXTENSIONS) == [".gltf", ".glb", ".bvh", ".csv", ".json", ".npz"]
    assert sio.many.READABLE == tuple(f"*{e}" for e in formats.readable_extensions())
    assert (
        sio.GLTF_METHODS == formats.get("gltf").interpolations == ("slerp", "step", "cubicspline")
    )
    for row in formats.rows():
        assert sio.extension_of(row.name) == row.extensions[0]
        assert sio.format_of(f"x{row.extensions[0]}") == formats.owners()[row.extensions[0]].name
    assert {"EXTENSIONS", "FORMATS", "TEXT_FORMATS"} <= set(dir(sio))


def test_lookups_and_their_errors():
    assert formats.get(".GLB") is formats.get("glb")
    assert formats.find("tracks") is None  # a document made in memory
    with pytest.raises(sio.FormatError, match=r"unknown format 'fbx'; the formats are gltf, glb"):
        formats.get("fbx")
    with pytest.raises(sio.FormatError, match=r"extension '\.fbx'; use one of \.gltf, \.glb"):
        formats.for_path("walk.fbx")
    assert formats.for_path("walk.fbx", "bvh").name == "bvh"
    assert formats.same_family("gltf", "glb") and not formats.same_family("csv", "csv-wide")
    assert formats.same_family("tracks", "tracks") and not formats.same_family("tracks", "csv")
    assert formats.holds("bvh", "translation") and not formats.holds("bvh", "scale")
    assert [r.name for r in formats.holding(ALL)] == ["gltf", "glb", "csv-wide", "json-clip", "npz"]


def test_sniffing_a_shared_extension():
    wide = b"time,hip.rotation.x,hip.rotation.y,hip.rotation.z,hip.rotation.w\n0,0,0,0,1\n"
    assert formats.sniffed("a.csv", wide).name == "csv-wide"
    assert formats.sniffed("a.csv", b"time,x,y,z,w\n0,0,0,0,1\n").name == "csv"
    assert formats.sniffed("a.json", b'{"layout": "slerp-clip"}').name == "json-clip"
    assert formats.sniffed("a.json", b'{"tracks": []}').name == "json"


# --- what a row claims, against what its reader and writer do ---------------------------------


def _clip_doc() -> sio.Document:
    """Two clips of a two-joint skeleton, every channel path moving, keys per channel."""
    sk = slerp.Skeleton(["hip", "knee"], [-1, 0], translations=[[0, 1, 0], [0, -0.5, 0]])
    t = np.array([0.0, 0.5, 1.0])
    q = slerp.from_axis_angle([0, 0, 1], t)
    tracks, vectors = [], []
    for clip in ("walk", "run"):
        for j in sk.names:
            tracks.append(sio.RotationTrack(f"{clip}/{j}", t, q, animation=clip, joint=j))
        vectors.append(
            sio.VectorTrack(
                f"{clip}/hip.translation",
                t,
                [[0, 1, 0], [0.1, 1, 0], [0.2, 1, 0]],
                "translation",
                animation=clip,
                joint="hip",
            )
        )
        vectors.append(
            sio.VectorTrack(
                f"{clip}/knee.scale",
                t,
                [[1, 1, 1], [1.5, 1, 1], [2, 1, 1]],
                "scale",
                animation=clip,
                joint="knee",
            )
        )
    return sio.Document(
        tracks, "json-clip", skeleton=sk, vectors=vectors, animations=["walk", "run"]
    )


def _write_quietly(path: Path, doc: sio.Document, **kw) -> list[Path]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        return sio.write(path, doc, **kw)


@pytest.mark.parametrize("row", formats.rows(), ids=lambda r: r.name)
def test_each_row_holds_what_it_says(row, tmp_path):
    """channels, clips and the file count: a two-clip document with every channel path
    moving, written as the row and read back."""
    doc = _clip_doc()
    if row.uniform_frames:  # keys on one frame grid from 0 (BVH)
        assert row.clips == "one"
    files = _write_quietly(tmp_path / f"out{row.extensions[0]}", doc, format=row.name)
    # a format of one clip writes one file per clip; one of several clips holds both
    assert len([p for p in files if p.suffix == row.extensions[0]]) == (
        2 if row.clips == "one" else 1
    )
    back = sio.read(files[0], format=row.name)
    assert back.format == row.name
    clips = back.clips
    paths = {
        p
        for c in clips
        for (_, p), ch in c.channels.items()
        if len(np.unique(ch.values, axis=0)) > 1
    }
    assert paths == {p for p in ALL if row.holds(p)}
    names = {c.name for c in clips}
    assert (names >= {"walk", "run"}) == (row.clips == "many")
    has_hierarchy = any(np.any(c.skeleton.parents >= 0) for c in clips)
    assert has_hierarchy == row.skeleton
    assert back.skeleton is not None or not row.skeleton


@pytest.mark.parametrize("row", formats.rows(), ids=lambda r: r.name)
def test_each_row_records_the_methods_it_says(row, tmp_path):
    t = np.array([0.0, 1.0, 2.0])
    q = slerp.from_axis_angle([0, 1, 0], [0.0, 0.4, 1.0])
    sk = slerp.Skeleton(["hip"], [-1])
    for method in ("slerp", "step", "squad"):
        doc = sio.Document(
            [sio.RotationTrack("hip", t, q, method, joint="hip")], "json-clip", skeleton=sk
        )
        declared = method in row.interpolations
        if row.uniform_frames:
            continue  # samples: no method is stored
        try:
            files = _write_quietly(tmp_path / f"m{row.extensions[0]}", doc, format=row.name)
        except sio.FormatError as e:
            assert not declared and row.method_recorded, (method, str(e))
            continue
        (tr,) = [x for x in sio.read(files[0], format=row.name).tracks]
        if row.method_recorded:
            assert declared and tr.method == method
        else:
            assert tr.method == row.interpolations[0]


@pytest.mark.parametrize("row", formats.rows(), ids=lambda r: r.name)
def test_each_row_holds_the_vector_interpolations_it_says(row, tmp_path):
    """vector_interpolations: a clip made in code with a translation of each interpolation is
    written with it (read back the same between keys) or refused, as the row says."""
    if not (row.holds("translation") and row.write is not None):
        return
    t = np.array([0.0, 0.5, 1.0])
    v = np.array([[0.0, 1, 0], [0.3, 1, 0], [0.2, 1.5, 0]])
    tan = np.array([[1.0, 0, 0], [0.5, 0.5, 0], [0, 1.0, 0]])
    sk = slerp.Skeleton(["hip", "knee"], [-1, 0], [[0, 1, 0], [0, -0.5, 0]])
    for interp in ("step", "linear", "cubicspline"):
        kw = {"in_tangents": tan, "out_tangents": -tan} if interp == "cubicspline" else {}
        clip = slerp.Clip(sk, translations={"hip": slerp.Channel(t, v, interp, **kw)}, name="c")
        out = tmp_path / f"{interp}{row.extensions[0]}"
        if interp not in row.vector_interpolations:
            with pytest.raises(sio.FormatError, match=f"cannot hold interpolation '{interp}'"):
                sio.write(out, sio.from_clips(clip), format=row.name, bvh_unit="m")
            continue
        (path, *_) = _write_quietly(out, sio.from_clips(clip), format=row.name, bvh_unit="m")
        back = next(c for c in sio.read(path, format=row.name).clips)
        ts = np.linspace(0, 1, 17)
        j = back.skeleton.index("hip")
        np.testing.assert_allclose(
            back.sample(ts).translations[:, j], clip.sample(ts).translations[:, 0], atol=1e-6
        )


@pytest.mark.parametrize("row", formats.rows(), ids=lambda r: r.name)
def test_text_rows_are_what_dumps_writes(row):
    t = sio.RotationTrack("hip", [0.0, 1.0], np.array([[0, 0, 0, 1.0]] * 2))
    if row.text:
        # (a file named after its one track: a CSV named otherwise adds a track column so that
        # the name survives reading back; a stream has no name to lose)
        assert sio.dumps([t], row.name) == sio.encode(f"hip{row.extensions[0]}", [t])[0][1]
    else:
        with pytest.raises(sio.FormatError, match="dumps writes csv or json"):
            sio.dumps([t], row.name)


def test_uniform_frames_and_shared_times_refuse_simplified_keys(tmp_path):
    from slerp import keyframes

    doc = sio.read(DATA / "gltf/khronos/BoxAnimated.glb")
    for row in formats.rows():
        out = tmp_path / f"s{row.extensions[0]}"
        if row.uniform_frames or row.shared_times:
            with pytest.raises(sio.FormatError, match="cannot hold simplified keys"):
                keyframes.simplify_to(out, doc, "1deg", format=row.name)


def test_a_bvh_is_read_on_its_frame_grid_and_in_its_own_unit():
    row = formats.get("bvh")
    doc = sio.read(DATA / "bvh/cmu/01_01.bvh")
    steps = np.diff(doc.tracks[0].times)
    assert row.uniform_frames and np.allclose(steps, doc.frame_time)
    assert not row.metres and all(r.metres for r in formats.rows() if r is not row)


# --- registration ---------------------------------------------------------------------------


def _row(**kw) -> formats.Format:
    base = dict(
        name="test-fmt",
        family="test",
        title="TEST",
        extensions=(".tst",),
        read=lambda p, d: sio.Document([], "test-fmt"),
        write=None,
        description="a test",
    )
    base.update(kw)
    return formats.Format(**base)


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"name": "csv"}, "registered already"),
        ({"name": "Test"}, "lower case"),
        ({"name": "tracks"}, "made in memory"),
        ({"extensions": ()}, "at least one extension"),
        ({"extensions": ("tst",)}, "start with a dot"),
        ({"extensions": (".csv",)}, "belongs to 'csv'.*needs a sniff"),
        ({"channels": frozenset({"translation"})}, "channels must hold 'rotation'"),
        ({"channels": frozenset({"rotation", "weights"})}, "channels must"),
        ({"clips": "two"}, "clips must be 'one' or 'many'"),
        ({"interpolations": ("slurp",)}, "interpolations must be among"),
        ({"vector_interpolations": ("slerp",)}, "vector_interpolations must be among"),
        ({"name": "clips"}, "made in memory"),
        ({"read": None}, "must be callables"),
    ],
)
def test_register_refuses_a_bad_row(kw, message):
    before = formats.names()
    with pytest.raises(slerp.InvalidArgumentError, match=message):
        formats.register(_row(**kw))
    assert formats.names() == before
    with pytest.raises(TypeError, match="takes a slerp.io.formats.Format"):
        formats.register("csv")  # type: ignore[arg-type]


def test_a_plugin_row_that_cannot_reach_worker_processes_is_refused_naming_it(tmp_path):
    # a lambda does not pickle: a folder run with jobs=2 refuses before any work, jobs=1 runs
    for name in ("a", "b"):
        (tmp_path / f"{name}.csv").write_text("time,x,y,z,w\n0,0,0,0,1\n")
    script = f"""
import slerp.batch, slerp.io as sio
from slerp.io import formats
formats.register(formats.Format(name="lam", family="lam", title="LAM", extensions=(".lam",),
    read=lambda p, d: sio.Document([], "lam"), write=None, description="a lambda's row"))
try:
    slerp.batch.run("convert", [{str(tmp_path)!r}], {str(tmp_path / "o")!r}, jobs=2,
                    format="json")
except slerp.InvalidArgumentError as e:
    print("refused:", e)
res = slerp.batch.run("convert", [{str(tmp_path)!r}], {str(tmp_path / "o1")!r}, jobs=1,
                      format="json")
print([r.status for r in res])
"""
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert "refused: format 'lam', registered in this process, cannot reach the worker" in r.stdout
    assert "or run with jobs=1" in r.stdout
    assert not (tmp_path / "o").exists()
    assert "['ok', 'ok']" in r.stdout


def test_a_read_only_row_refuses_writes(tmp_path):
    script = f"""
import slerp.io as sio
from slerp.io import formats
formats.register(formats.Format(name="ro", family="ro", title="RO", extensions=(".ro",),
    read=lambda p, d: sio.Document([], "ro"), write=None, description="read only"))
try:
    sio.write({str(tmp_path / "x.ro")!r}, [])
except sio.FormatError as e:
    print(e)
"""
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert "slerp reads ro files but does not write them" in r.stdout


# --- a format added as one module plus one row ------------------------------------------------

TXTQ = '''
"""txt-quat: one rotation key per line, ``<track> <time> <x> <y> <z> <w>``."""
from pathlib import Path

import numpy as np

import slerp.io as sio
from slerp.io import formats


def read(path: Path, data: bytes) -> sio.Document:
    rows: dict[str, list[list[float]]] = {}
    for n, line in enumerate(data.decode("ascii").splitlines(), 1):
        parts = line.split()
        if len(parts) != 6:
            raise sio.FormatError(f"expected 6 fields, got {len(parts)}", path, n)
        rows.setdefault(parts[0], []).append([float(x) for x in parts[1:]])
    tracks = []
    for name, r in rows.items():
        a = np.array(r)
        t = sio.RotationTrack(name, a[:, 0], a[:, 1:] / np.linalg.norm(a[:, 1:], axis=1)[:, None])
        t._remember()
        tracks.append(t)
    return sio.Document(tracks, "txt-quat", path=path)


def write(doc: sio.Document, out: Path, o: formats.WriteOptions) -> list[tuple[Path, bytes]]:
    lines = [
        " ".join([t.name, repr(float(tt)), *(repr(float(x)) for x in q)])
        for t in (doc.tracks if o.tracks is None else o.tracks)
        for tt, q in zip(t.times, t.rotations)
    ]
    return [(out, ("\\n".join(lines) + "\\n").encode("ascii"))]


ROW = formats.register(formats.Format(
    name="txt-quat", family="txt-quat", title="txt-quat", extensions=(".txtq",),
    read=read, write=write, description="one rotation key per line",
    selects_tracks=True,
))
'''

SCRIPT = """
import json, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
import txtquat  # registers the row: before slerp.cli is imported
import numpy as np
import slerp.io as sio
import slerp.batch
from click.testing import CliRunner
from slerp.cli import main

d = Path(sys.argv[2])
out = {}
runner = CliRunner()
def cli(*args):
    r = runner.invoke(main, [str(a) for a in args], catch_exceptions=False)
    return r.exit_code, r.output

# read and write through slerp.io
src = sio.read(d / "in" / "hip.csv")
sio.write(d / "in" / "a.txtq", src)
(d / "in" / "sub").mkdir()
sio.write(d / "in" / "sub" / "b.txtq", src)
doc = sio.read(d / "in" / "a.txtq")
same = bool(np.array_equal(doc.tracks[0].rotations, src.tracks[0].rotations))
out["read"] = [doc.format, doc.names, same]
out["listed"] = ["txt-quat" in sio.FORMATS, sio.EXTENSIONS.get(".txtq"),
                 sio.extension_of("txt-quat")]
out["expand"] = sorted(p.name for p in sio.expand([d / "in"]))
# the command line: its choices, inspect, convert both ways, a folder
commands = ("convert", "inspect", "resample", "simplify")
out["help"] = {c: "txt-quat" in cli(c, "--help")[1] for c in commands}
out["inspect"] = cli("inspect", d / "in" / "a.txtq")
out["convert_to"] = cli("convert", d / "in" / "hip.csv", "-o", d / "c.txtq")
out["convert_from"] = cli("convert", d / "c.txtq", "-o", d / "c.json")
back = sio.read(d / "c.json")
out["convert_round_trip"] = bool(np.array_equal(back.tracks[0].rotations,
                                               src.tracks[0].rotations))
out["out_format"] = cli("convert", d / "in" / "hip.csv", "-o", d / "f.any",
                        "--out-format", "txt-quat")
# --jobs 2: the worker processes get the row registered here (its functions by name)
out["folder"] = cli("convert", d / "in", "-o", d / "out", "--jobs", "2")
out["folder_files"] = sorted(str(p.relative_to(d / "out"))
                             for p in (d / "out").rglob("*") if p.is_file())
res = slerp.batch.run("convert", [d / "in"], d / "out2", jobs=2, format="txt-quat")
out["batch"] = [(r.input.name, r.status, r.output.name if r.output else None) for r in res]
out["batch_equal"] = (d / "out2" / "a.txtq").read_bytes() == (d / "in" / "a.txtq").read_bytes()
res = slerp.batch.run("resample", [d / "in"], d / "out3", jobs=1, fps=4, glob="*.txtq")
out["resample"] = [(r.input.name, r.status) for r in res]
out["resampled_keys"] = len(sio.read(d / "out3" / "a.txtq").tracks[0])
print(json.dumps(out))
"""


def test_a_format_added_as_one_module_and_one_row(tmp_path):
    mod = tmp_path / "plugin"
    mod.mkdir()
    (mod / "txtquat.py").write_text(textwrap.dedent(TXTQ))
    (tmp_path / "in").mkdir()
    rows = ["time,x,y,z,w", "0,0,0,0,1", "1,0,0,0.7071067811865476,0.7071067811865476"]
    (tmp_path / "in" / "hip.csv").write_text("\n".join(rows) + "\n")
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    r = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(mod), str(tmp_path)],
        capture_output=True,
        text=True,
        env={**env, "COLUMNS": "200"},
    )
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.splitlines()[-1])
    assert got["read"] == ["txt-quat", ["hip"], True]
    assert got["listed"] == [True, "txt-quat", ".txtq"]
    assert got["expand"] == ["a.txtq", "b.txtq", "hip.csv"]
    assert got["help"] == {"convert": True, "inspect": True, "resample": True, "simplify": True}
    code, text = got["inspect"]
    assert code == 0 and "a.txtq: txt-quat, 1 rotation track(s)" in text
    assert got["convert_to"][0] == 0 and got["convert_from"][0] == 0
    assert got["convert_round_trip"] is True
    assert got["out_format"][0] == 0
    assert got["folder"][0] == 0, got["folder"]
    assert got["folder_files"] == ["a.txtq", "hip.csv", "sub/b.txtq"]
    assert got["batch"] == [
        ["a.txtq", "ok", "a.txtq"],
        ["hip.csv", "ok", "hip.txtq"],
        ["b.txtq", "ok", "b.txtq"],
    ]
    assert got["batch_equal"] is True
    assert got["resample"] == [["a.txtq", "ok"], ["b.txtq", "ok"]]
    assert got["resampled_keys"] == 5  # 0 to 1 s at 4 fps
