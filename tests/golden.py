"""The golden cases: every file of tests/data through the file commands, their outputs hashed.

``tests/test_golden.py`` runs each case and compares the SHA-256 of every file it writes (and
its exit code) with ``tests/data/golden.json``, which was made by this module on the code
before the refactors it guards (issue 24: the format table, one path per command). Angle-mode
simplify is not hashed: its keys come from a search that may change; the test checks its bound
instead and that no file keeps more keys than the count recorded here.

A deliberate change of an output regenerates the file (and says why in its commit):

    .venv/bin/python tests/golden.py --write
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"
GOLDEN = DATA / "golden.json"

#: The inputs: every readable file of tests/data (the validator's negative files are not).
INPUTS = [
    "bvh/cmu/01_01.bvh",
    "bvh/bvh_python_tests/test_freebvh.bvh",
    "bvh/bvh_python_tests/test_mocapbank.bvh",
    "gltf/khronos/AnimatedTriangle.gltf",
    "gltf/khronos/BoxAnimated.glb",
    "gltf/khronos/Fox.glb",
    "gltf/khronos/RiggedFigure.glb",
    "gltf/khronos/SimpleSkin.gltf",
    "gltf/blender_io_roundtrip/01_cs_rotate.gltf",
    "gltf/blender_io_roundtrip/03_animated_cube.gltf",
    "gltf/blender_io_roundtrip/03_skinned_cylinder.gltf",
]

#: Output formats of ``convert`` (each with its extension).
CONVERT = {
    "glb": ".glb",
    "gltf": ".gltf",
    "bvh": ".bvh",
    "csv": ".csv",
    "json": ".json",
    "csv-wide": ".csv",
    "json-clip": ".json",
    "npz": ".npz",
}

#: The angle tolerance of the angle-mode cases (degrees) and the length of the length mode.
ANGLE_DEG = 0.5
LENGTH = "1cm"


@dataclass(frozen=True)
class Case:
    """One command on one input: ``args`` after the input, ``{out}`` the output path."""

    id: str
    input: str
    command: str
    args: tuple[str, ...]
    out_name: str
    hashed: bool = True  # angle-mode simplify: bound and key counts instead

    def argv(self, src: Path, out: Path) -> list[str]:
        return [self.command, str(src), "-o", str(out), *self.args]


def _stem(rel: str) -> str:
    return Path(rel).stem


def cases() -> list[Case]:
    out: list[Case] = []
    for rel in INPUTS:
        stem = _stem(rel)
        ext = Path(rel).suffix
        bvh = ext == ".bvh"
        unit = ("--bvh-unit", "0.05644") if "cmu" in rel else ()
        for fmt, e in CONVERT.items():
            out.append(
                Case(
                    f"{stem}:convert:{fmt}",
                    rel,
                    "convert",
                    ("--out-format", fmt, *unit),
                    f"{stem}_{fmt.replace('-', '_')}{e}",
                )
            )
        same = ".glb" if bvh else ext
        out.append(Case(f"{stem}:resample:30", rel, "resample", ("--fps", "30"), f"{stem}_r{ext}"))
        out.append(
            Case(
                f"{stem}:resample:squad",
                rel,
                "resample",
                ("--fps", "24", "--method", "squad", "--out-format", "glb"),
                f"{stem}_rs.glb",
            )
        )
        out.append(
            Case(
                f"{stem}:simplify:angle",
                rel,
                "simplify",
                ("--tolerance", f"{ANGLE_DEG}deg"),
                f"{stem}_sa{same}",
                hashed=False,
            )
        )
        out.append(
            Case(
                f"{stem}:simplify:length",
                rel,
                "simplify",
                ("--tolerance", LENGTH, *unit, "--quantize", "int16"),
                f"{stem}_sl.glb",
            )
        )
        out.append(
            Case(
                f"{stem}:positions:csv",
                rel,
                "positions",
                ("--fps", "30", *unit),
                f"{stem}_p.csv",
            )
        )
        out.append(Case(f"{stem}:positions:npz", rel, "positions", unit, f"{stem}_p.npz"))
    return out


def copy_input(rel: str, folder: Path) -> Path:
    """``rel`` copied into ``folder`` (with a .gltf's buffers), so outputs land beside it."""
    src = DATA / rel
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(src, folder / src.name)
    if src.suffix == ".gltf":
        for b in json.loads(src.read_text()).get("buffers", []):
            if "uri" in b and not b["uri"].startswith("data:"):
                shutil.copy(src.parent / b["uri"], folder / b["uri"])
    return folder / src.name


def run_case(case: Case, folder: Path) -> dict[str, object]:
    """Run ``case`` in ``folder``; its exit code, the hashes of the files it wrote and, for
    angle-mode simplify, the rotation keys of the output."""
    from click.testing import CliRunner

    from slerp.cli import main

    src = copy_input(case.input, folder / "in")
    outdir = folder / "out"
    outdir.mkdir(parents=True, exist_ok=True)
    res = CliRunner().invoke(main, case.argv(src, outdir / case.out_name), catch_exceptions=False)
    files = sorted(p for p in outdir.rglob("*") if p.is_file())
    rec: dict[str, object] = {"exit": res.exit_code}
    if case.hashed:
        rec["files"] = {
            str(p.relative_to(outdir)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files
        }
    elif res.exit_code == 0:
        import slerp.io

        rec["files"] = [str(p.relative_to(outdir)) for p in files]
        doc = slerp.io.read(outdir / case.out_name)
        rec["rotation_keys"] = int(sum(len(t) for t in doc.tracks))
    return rec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--write", action="store_true", help=f"write {GOLDEN}")
    ap.add_argument("-k", default=None, help="only cases whose id contains this")
    a = ap.parse_args(argv)
    got: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as d:
        for i, case in enumerate(cases()):
            if a.k and a.k not in case.id:
                continue
            got[case.id] = run_case(case, Path(d) / str(i))
            print(case.id, json.dumps(got[case.id])[:120], file=sys.stderr)
    if a.write:
        GOLDEN.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
