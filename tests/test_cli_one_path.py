"""One path per command (issue 24): every option of every file command, set once to a value
other than its default (one run per option, with what it needs to mean something), gives the
same bytes for a file done alone and in a folder of two — the option reaches both (``--bvh-unit``
in a folder included: it was once dropped there). Each command's options are those its
operation declares (slerp.batch.OPERATIONS[...].spec): a test checks every declared option has
a case here, so a new option comes with its test."""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner

import slerp.batch
from slerp.cli import main
from slerp.io import extension_of

DATA = Path(__file__).resolve().parent / "data"
BVH = [
    DATA / "bvh/bvh_python_tests/test_freebvh.bvh",
    DATA / "bvh/bvh_python_tests/test_mocapbank.bvh",
]
GLB = [DATA / "gltf/khronos/RiggedFigure.glb", DATA / "gltf/khronos/BoxAnimated.glb"]
FOX = [DATA / "gltf/khronos/Fox.glb"] * 2  # clips Survey, Walk, Run
BOX = [DATA / "gltf/khronos/BoxAnimated.glb"] * 2  # no side names: mirrors on its own rest
ROBOT = DATA / "gltf/cc0_characters/robot.glb"
FREE = [DATA / "bvh/bvh_python_tests/test_freebvh.bvh"] * 2
MAP = str(DATA / "retarget/test_freebvh-robot.json")


@dataclass(frozen=True)
class Case:
    command: str
    inputs: list[Path]
    args: tuple[str, ...]
    jobs: str = "1"

    @property
    def id(self) -> str:
        return f"{self.command}:{' '.join(self.args)}"


def c(command: str, inputs: list[Path], *args: str, jobs: str = "1") -> Case:
    return Case(command, inputs, tuple(args), jobs)


CASES = [
    # convert
    c("convert", BVH, "--out-format", "json", jobs="2"),
    c("convert", BVH, "--euler", "XYZ"),
    c("convert", BVH, "--out-format", "csv", "--euler", "ZYX", "--radians"),
    c("convert", BVH, "--out-format", "csv", "--euler", "ZYX", "--degrees"),
    c("convert", BVH, "--out-format", "glb", "--bvh-unit", "0.05644"),
    c("convert", FOX, "--out-format", "bvh", "--clip", "Survey"),
    c("convert", BVH, "--out-format", "glb", "--compress", "meshopt", "--compress-bits", "12"),
    c("convert", FOX, "--out-format", "bvh", "--fps", "30"),
    c("convert", BVH, "--out-format", "json", "--track", "*Hips"),
    c("convert", BVH, "--format", "bvh", "--out-format", "csv"),
    # resample
    c("resample", BVH, "--fps", "12"),
    c("resample", GLB, "--fps", "12", "--method", "squad", jobs="2"),
    c("resample", GLB, "--fps", "12", "--by", "angle"),
    c("resample", GLB, "--fps", "12", "--grid-only"),
    c("resample", BVH, "--fps", "12", "--out-format", "json", "--keep-keys"),
    c("resample", FOX, "--fps", "12", "--clip", "Walk"),
    c("resample", BVH, "--fps", "12", "--track", "*Hips"),
    c("resample", GLB, "--fps", "12", "--format", "glb"),
    c("resample", BVH, "--fps", "12", "--out-format", "glb"),
    c("resample", BVH, "--fps", "12", "--out-format", "glb", "--bvh-unit", "0.05644"),
    # simplify, angle mode
    c("simplify", BVH, "--tolerance", "1deg", "--out-format", "json"),
    c("simplify", BVH, "--tolerance", "1deg", "--out-format", "json", "--method", "squad"),
    c("simplify", BVH, "--tolerance", "1deg", "--out-format", "json", "--track", "*Hips"),
    c("simplify", BVH, "--tolerance", "1deg", "--out-format", "csv", "--format", "bvh"),
    c("simplify", BVH, "--tolerance", "1deg", "--out-format", "glb", "--bvh-unit", "0.05644"),
    # simplify, length mode
    c("simplify", GLB, "--tolerance", "2cm", jobs="2"),
    c("simplify", GLB, "--tolerance", "1cm", "--shell", "10cm"),
    c("simplify", FOX, "--tolerance", "2cm", "--joint", "b_Head_05=1mm"),
    c("simplify", BVH, "--tolerance", "1cm", "--out-format", "glb", "--bvh-unit", "0.05644"),
    c("simplify", GLB, "--tolerance", "1cm", "--quantize", "int16"),
    c("simplify", GLB, "--tolerance", "1cm", "--no-refit"),
    c("simplify", GLB, "--tolerance", "1cm", "--refit"),
    c("simplify", GLB, "--tolerance", "1cm", "--cubic"),
    c("simplify", BVH, "--tolerance", "1cm", "--out-format", "glb", "--compress", "meshopt"),
    c(
        "simplify",
        BVH,
        "--tolerance",
        "2cm",
        "--out-format",
        "glb",
        "--compress",
        "meshopt",
        "--compress-bits",
        "14",
    ),
    c("simplify", BVH, "--tolerance", "1cm", "--out-format", "glb", "--bvh-extras"),
    c("simplify", BVH, "--tolerance", "1cm", "--out-format", "glb", "--no-bvh-extras"),
    c("simplify", BVH, "--tolerance", "1cm", "--out-format", "glb", "--fold"),
    c("simplify", BVH, "--tolerance", "1cm", "--out-format", "glb", "--no-fold"),
    # positions
    c("positions", BVH, "--fps", "10"),
    c("positions", BVH, "--format", "bvh"),
    c("positions", BVH, "--joints", "*Hips,*Head"),
    c("positions", FOX, "--clip", "Run", "--out-format", "json"),
    c("positions", BVH, "--bvh-unit", "0.05644", "--out-format", "npz", jobs="2"),
    # edit
    c("edit", BVH, "--trim", "0.05:0.4", jobs="2"),
    c("edit", BVH, "--speed", "2", "--reverse"),
    c("edit", BVH, "--root-in-place", "--canonical", "--loop", "0.1"),
    c("edit", FOX, "--clip", "Walk", "--append", str(FOX[0]), "--crossfade", "0.2"),
    c("edit", FOX, "--clip", "Walk", "--reverse", "--into", str(FOX[0]), "--name", "Back"),
    c("edit", BOX, "--mirror", "--out-format", "gltf"),
    c("edit", BVH, "--format", "bvh", "--speed", "0.5"),
    # retarget (onto the robot; its own clips as a motion: names the file keeps)
    c("retarget", BVH, "--onto", str(ROBOT), "--out-format", "glb", jobs="2"),
    c("retarget", BVH, "--onto", str(ROBOT), "--out-format", "glb", "--name", "Mocap"),
    c("retarget", [ROBOT] * 2, "--onto", str(ROBOT), "--clip", "Robot_Wave", "--name", "W2"),
    c("retarget", FREE, "--onto", str(ROBOT), "--out-format", "glb", "--map", MAP),
    c("retarget", BVH, "--onto", str(ROBOT), "--out-format", "glb", "--source-up", "z"),
    c("retarget", BVH, "--onto", str(ROBOT), "--out-format", "glb", "--plant-feet"),
    c("retarget", BVH, "--onto", str(ROBOT), "--out-format", "glb", "--bvh-unit", "0.05644"),
    c("retarget", BVH, "--onto", str(ROBOT), "--out-format", "glb", "--format", "bvh"),
    # inspect (writes nothing: its per-file summary is compared)
    c("inspect", BVH, "--track", "*Hips"),
    c("inspect", BVH, "--format", "bvh"),
]

#: Options that a folder run does not take: a file named once.
ONE_FILE_ONLY = {"--report"}


def run(*args: object, ok: bool = True):
    res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    if ok:
        assert res.exit_code == 0, (res.stdout, res.stderr)
    return res


def _suffix(case: Case, src: Path) -> str:
    a = list(case.args)
    if "--out-format" in a:
        return extension_of(a[a.index("--out-format") + 1])
    return ".csv" if case.command == "positions" else src.suffix


def _folder(tmp_path: Path, case: Case) -> list[Path]:
    d = tmp_path / "in"
    d.mkdir()
    files = []
    for k, src in enumerate(case.inputs):
        f = d / f"{'ab'[k]}{src.suffix}"
        shutil.copy(src, f)
        files.append(f)
    return files


def _tree(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


@pytest.mark.parametrize("case", CASES, ids=[x.id for x in CASES])
def test_one_file_and_a_folder_of_two_write_the_same_bytes(tmp_path, case):
    files = _folder(tmp_path, case)
    one, many = tmp_path / "one", tmp_path / "many"
    one.mkdir()
    if case.command == "inspect":
        alone = [json.loads(run("inspect", f, *case.args, "--json").stdout) for f in files]
        both = json.loads(run("inspect", files[0].parent, *case.args, "--json", "-j", "1").stdout)
        for a, b in zip(alone, both["files"]):
            a.pop("file")
            assert b["details"] == a
        return
    for f in files:
        run(case.command, f, "-o", one / (f.stem + _suffix(case, f)), *case.args, "-q")
    run(case.command, files[0].parent, "-o", many, *case.args, "-j", case.jobs, "-q")
    want, got = _tree(one), _tree(many)
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name] == want[name], name


def _flags(command: str) -> set[str]:
    ops = {"simplify": ["simplify", "simplify_world"]}.get(command, [command])
    flags = {"--format"}
    for op in ops:
        spec = slerp.batch.OPERATIONS[op].spec
        assert spec is not None
        for o in spec.options:
            flags.update(o.flag.split("/"))
    return flags - ONE_FILE_ONLY


@pytest.mark.parametrize(
    "command", ["convert", "resample", "simplify", "positions", "inspect", "edit", "retarget"]
)
def test_every_declared_option_has_a_case(command):
    used = {a for case in CASES if case.command == command for a in case.args if a.startswith("--")}
    assert _flags(command) <= used, sorted(_flags(command) - used)
