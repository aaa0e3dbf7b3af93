"""The files a glTF write makes (issue 23, the writer's side): a .gltf's buffers are named after
it, no buffer or image replaces a file the write did not plan, and encode() returns every file
write() makes."""

from __future__ import annotations

import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io as sio

DATA = Path(__file__).parent / "data"
CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"


def _copy(src: Path, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(src, folder / src.name)
    for b in json.loads(src.read_text()).get("buffers", []):
        if "uri" in b and not b["uri"].startswith("data:"):
            shutil.copy(src.parent / b["uri"], folder / b["uri"])
    return folder / src.name


def _uris(gltf: Path) -> list[str]:
    return [b["uri"] for b in json.loads(gltf.read_text())["buffers"] if "uri" in b]


def test_an_unchanged_copy_names_its_buffer_after_itself(tmp_path):
    src = _copy(CUBE, tmp_path / "in")
    out = tmp_path / "out"
    out.mkdir()
    other = out / "03_animated_cube.bin"  # another glTF's buffer, of the input's name
    other.write_bytes(b"not mine")
    written = sio.write(out / "copy.gltf", sio.read(src))
    assert [p.name for p in written] == ["copy.gltf", "copy.bin"]
    assert _uris(out / "copy.gltf") == ["copy.bin"]
    assert (out / "copy.bin").read_bytes() == (src.parent / "03_animated_cube.bin").read_bytes()
    assert other.read_bytes() == b"not mine"
    back = sio.read(out / "copy.gltf")
    for a, b in zip(sio.read(src).tracks, back.tracks):
        np.testing.assert_array_equal(a.rotations, b.rotations)


def test_an_unrelated_buffer_of_the_output_name_is_refused(tmp_path):
    doc = sio.read(DATA / "gltf/khronos/BoxAnimated.glb")
    (tmp_path / "x.bin").write_bytes(b"another glTF's buffer")
    with pytest.raises(
        sio.FormatError, match=r"buffers\[0\] would be written to .*x\.bin, which exists"
    ):
        sio.write(tmp_path / "x.gltf", doc)
    assert (tmp_path / "x.bin").read_bytes() == b"another glTF's buffer"
    assert not (tmp_path / "x.gltf").exists()
    with pytest.raises(sio.FormatError, match="x.bin"):
        sio.encode(tmp_path / "x.gltf", doc)  # planned before anything is written


def test_its_own_old_buffer_and_identical_bytes_may_be_replaced(tmp_path):
    doc = sio.read(DATA / "gltf/khronos/BoxAnimated.glb")
    first = sio.write(tmp_path / "x.gltf", doc)
    assert [p.name for p in first] == ["x.gltf", "x.bin"]
    # again: x.gltf refers to x.bin, so the new x.gltf may replace both
    fast = slerp.io.with_clips(doc, [c.resample(fps=5) for c in doc.clips])
    assert [p.name for p in sio.write(tmp_path / "x.gltf", fast)] == ["x.gltf", "x.bin"]
    back = sio.read(tmp_path / "x.gltf").tracks[0].times
    np.testing.assert_array_equal(back, fast.tracks[0].times.astype(np.float32))
    # a file of the very bytes written is not lost either
    (tmp_path / "y.bin").write_bytes((tmp_path / "x.bin").read_bytes())
    (tmp_path / "x.gltf").rename(tmp_path / "z.gltf")
    assert [p.name for p in sio.write(tmp_path / "y.gltf", fast)] == ["y.gltf", "y.bin"]


def test_in_place_a_buffer_keeps_its_name(tmp_path):
    src = _copy(DATA / "gltf/blender_io_roundtrip/01_cs_rotate.gltf", tmp_path)
    src = src.rename(tmp_path / "renamed.gltf")
    doc = sio.read(src)
    fast = slerp.io.with_clips(doc, [c.resample(fps=5) for c in doc.clips])
    written = sio.write(src, fast)
    assert [p.name for p in written] == ["renamed.gltf", "01_cs_rotate.bin"]
    assert _uris(src) == ["01_cs_rotate.bin"]


def test_a_buffer_is_never_named_as_an_input(tmp_path):
    src = _copy(CUBE, tmp_path)
    doc = sio.read(src)
    # y.gltf beside an input buffer called y.bin? the input is kept: y-1.bin
    (tmp_path / "03_animated_cube.bin").rename(tmp_path / "y.bin")
    j = json.loads(src.read_text())
    j["buffers"][0]["uri"] = "y.bin"
    src.write_text(json.dumps(j))
    doc = sio.read(src)
    before = (tmp_path / "y.bin").read_bytes()
    written = sio.write(tmp_path / "y.gltf", doc)
    assert [p.name for p in written] == ["y.gltf", "y-1.bin"]
    assert (tmp_path / "y.bin").read_bytes() == before


def test_images_copied_beside_an_output_never_replace_a_stranger(tmp_path):
    src = _copy(CUBE, tmp_path / "in")
    j = json.loads(src.read_text())
    j["images"] = [{"uri": "tex.png"}]
    src.write_text(json.dumps(j))
    (src.parent / "tex.png").write_bytes(b"the input's texture")
    out = tmp_path / "out"
    out.mkdir()
    (out / "tex.png").write_bytes(b"someone else's texture")
    with pytest.raises(sio.FormatError, match=r"images\[0\] \(tex.png\) would be written"):
        sio.write(out / "c.gltf", sio.read(src))
    assert (out / "tex.png").read_bytes() == b"someone else's texture"
    (out / "tex.png").write_bytes(b"the input's texture")  # the same bytes: fine
    written = sio.write(out / "c.gltf", sio.read(src))
    assert sorted(p.name for p in written) == ["c.bin", "c.gltf", "tex.png"]


@pytest.mark.parametrize(
    "source, out",
    [
        ("gltf/khronos/Fox.glb", "fox.npz"),  # one npz per clip
        ("gltf/khronos/Fox.glb", "fox.gltf"),  # the .gltf and its buffer
        ("gltf/blender_io_roundtrip/03_animated_cube.gltf", "cube.glb"),
        ("bvh/cmu/01_01.bvh", "walk.gltf"),
        ("bvh/cmu/01_01.bvh", "walk.csv"),
    ],
)
def test_encode_returns_every_file_write_makes(source, out, tmp_path):
    doc = sio.read(DATA / source)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sio.FormatWarning)
        planned = sio.encode(tmp_path / out, doc)
        written = sio.write(tmp_path / out, doc)
    assert [p for p, _ in planned] == written
    made = sorted(p for p in tmp_path.rglob("*") if p.is_file())
    assert made == sorted(written)
    for p, data in planned:
        assert p.read_bytes() == data
