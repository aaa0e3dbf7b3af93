"""slerp.io.paths: the files a document came from, and the refusal to overwrite them."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import slerp
import slerp.io as sio
from slerp.io import paths

DATA = Path(__file__).resolve().parent / "data"
CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"


@pytest.fixture
def cube(tmp_path):
    for name in ("03_animated_cube.gltf", "03_animated_cube.bin"):
        shutil.copy(CUBE.parent / name, tmp_path / name)
    return tmp_path / CUBE.name


def test_input_files_are_the_file_and_its_buffers(cube):
    doc = sio.read(cube)
    assert paths.input_files(doc) == {cube.resolve(), cube.with_suffix(".bin").resolve()}
    assert paths.input_files(sio.Document([], format="json")) == set()


@pytest.mark.parametrize("how", ["same", "dotdot", "symlink", "buffer", "buffer-symlink"])
def test_check_output_refuses_every_name_of_an_input(cube, how):
    doc = sio.read(cube)
    d = cube.parent
    (d / "sub").mkdir()
    out = {
        "same": cube,
        "dotdot": d / "sub" / ".." / cube.name,
        "symlink": d / "link.gltf",
        "buffer": d / "03_animated_cube.bin",
        "buffer-symlink": d / "link.bin",
    }[how]
    if how == "symlink":
        out.symlink_to(cube)
    if how == "buffer-symlink":
        out.symlink_to(d / "03_animated_cube.bin")
    with pytest.raises(slerp.InvalidArgumentError, match="pass in_place=True") as e:
        paths.check_output(out, doc)
    assert ("a buffer" in str(e.value)) == how.startswith("buffer")
    with paths.spelled("cli"), pytest.raises(slerp.InvalidArgumentError) as e:
        paths.check_output(out, doc)  # as the command line says it
    assert "pass --in-place to overwrite it" in str(e.value) and "in_place" not in str(e.value)
    assert paths.check_output(out, doc, in_place=True) == out


def test_same_file_and_resolve(tmp_path):
    (tmp_path / "a").write_text("x")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    assert paths.same_file(tmp_path / "b", tmp_path / "a")
    assert not paths.same_file(tmp_path / "a", tmp_path / "c")
    assert paths.resolve(tmp_path / "x" / ".." / "a") == (tmp_path / "a").resolve()
    with pytest.raises(TypeError, match="path must be a str or os.PathLike"):
        paths.resolve(3)
