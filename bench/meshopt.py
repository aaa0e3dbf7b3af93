"""Meshopt-compressed glTF against ACL 2.1 at equal true error (issue 27): per clip and
tolerance, the bytes of slerp's plain int16 glb and of its meshopt glb (``--compress meshopt``,
16-bit quaternion filter), each whole and its animation part alone (the JSON of animations,
accessors and buffer views, plus the binary chunk), their true error, ACL's bytes at that
true error, and the time of the simplification to the file written.

Run: ``.venv/bin/python bench/meshopt.py [--quick]`` (writes bench/MESHOPT.md). 2 threads.

"True error": measured here on the glb written, read back, against the original BVH (metres):
the largest object-space distance of every joint and its 3 shell vertices (3 cm), at every
frame — ACL's measure in ``../shared/anchors/acl-cmu.md``. "ACL at equal error": the lower
envelope of that file's two curves (default and highest compression level), each piecewise
linear in log(true error) between its measured points (a true error outside a curve's range
has no value from it: "—").
"""

from __future__ import annotations

import json
import math
import re
import struct
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import slerp
import slerp.io as sio
from slerp.keyframes import measure_clip, simplify_clips_to
from slerp.keyframes.world import scale_clip

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
CLIPS = [
    ("01_01", DATA / "bvh" / "cmu" / "01_01.bvh", 0.05644, "01_01"),
    ("test_freebvh", DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh", 0.01, "test_freebvh"),
]
TOLERANCES_CM = [0.1, 0.25, 0.5, 1.0, 2.0]
REPEAT = 3


def anchors_file() -> Path | None:
    for base in (ROOT.parent / "shared", ROOT / "shared", Path("/work/shared")):
        p = base / "anchors" / "acl-cmu.md"
        if p.is_file():
            return p
    return None


def acl_curves(text: str, clip: str) -> list[list[tuple[float, float]]]:
    """The (true error cm, bytes) points of ACL's default and highest curves for ``clip``."""
    part = text.split(f"**ACL 2.1, {clip}**", 1)[1].split("**ACL", 1)[0]
    default: list[tuple[float, float]] = []
    highest: list[tuple[float, float]] = []
    for line in part.splitlines():
        cells = [c.strip().replace(",", "") for c in line.strip().strip("|").split("|")]
        if len(cells) < 7 or not re.fullmatch(r"[0-9.]+", cells[0]):
            continue
        default.append((float(cells[3]), float(cells[1])))
        highest.append((float(cells[6]), float(cells[5])))
    return [sorted(default), sorted(highest)]


def acl_at(curves: list[list[tuple[float, float]]], err_cm: float) -> float | None:
    """The lower envelope of the curves at ``err_cm``, each linear in log(error)."""
    best = None
    x = math.log(err_cm)
    for pts in curves:
        for (e0, b0), (e1, b1) in zip(pts, pts[1:]):
            if e0 <= err_cm <= e1 and e1 > e0:
                f = (x - math.log(e0)) / (math.log(e1) - math.log(e0))
                v = b0 + f * (b1 - b0)
                best = v if best is None else min(best, v)
    return best


def animation_part(data: bytes) -> int:
    """Bytes of the animation part of a GLB: JSON of animations, accessors, buffer views, and
    the BIN chunk."""
    n = struct.unpack_from("<I", data, 12)[0]
    j = json.loads(data[20 : 20 + n])
    part = sum(
        len(json.dumps(j.get(k, []), separators=(",", ":"))) for k in ("animations", "accessors")
    )
    part += len(json.dumps(j.get("bufferViews", []), separators=(",", ":")))
    rest = data[20 + n :]
    return part + (struct.unpack_from("<I", rest, 0)[0] if rest else 0)


def joined(tmp: Path) -> Path:
    """01_01 joined to itself (a BVH twice as long: the same settings on a longer take)."""
    doc = sio.read(CLIPS[0][1])
    c = doc.clips[0]
    out = tmp / "01_01x2.bvh"
    sio.write(out, sio.from_clips([c.join(c)]), bvh_unit="m")
    return out


def run(path: Path, unit: float, tol_cm: float, out: Path, compress: str | None, repeat: int):
    doc = sio.read(path)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        kw = {"compress": compress} if compress else {"quantize": "int16"}
        simplify_clips_to(out, doc, f"{tol_cm}cm", bvh_unit=unit, **kw)
        best = min(best, time.perf_counter() - t0)
    ref = scale_clip(doc.clips[0], unit)
    back = sio.read(out).clips[0]
    frames = np.arange(len(doc.tracks[0].times)) * float(doc.frame_time)
    err_cm = float(measure_clip(ref, back, frames).max()) * 100
    data = out.read_bytes()
    return len(data), animation_part(data), err_cm, best


def main() -> None:
    quick = "--quick" in sys.argv
    slerp.set_threads(2)
    anchors = anchors_file()
    text = anchors.read_text() if anchors else ""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        clips = [*CLIPS[:1], ("01_01 joined 2×", joined(Path(tmp)), 0.05644, "01_01"), *CLIPS[1:]]
        for name, path, unit, acl_name in clips:
            curves = acl_curves(text, acl_name) if text and "joined" not in name else []
            for tol in TOLERANCES_CM:
                cells = {}
                for label, comp in (("plain", None), ("meshopt", "meshopt")):
                    out = Path(tmp) / f"{name[:5]}_{len(rows)}_{tol}_{label}.glb"
                    cells[label] = run(path, unit, tol, out, comp, 1 if quick else REPEAT)
                    b, part, err, sec = cells[label]
                    print(f"{name} {tol} cm {label}: {b} B ({part}), {err:.4f} cm, {sec:.2f} s")
                rows.append((name, tol, cells, curves))

    def ratio(b: int, acl: float | None) -> str:
        return "—" if acl is None else f"{b / acl:.2f}×"

    lines = [
        "# Meshopt-compressed glTF against ACL 2.1 at equal true error",
        "",
        "Made by `bench/meshopt.py` (2 threads, this shared 2-core machine; times are the",
        f"fastest of {1 if quick else REPEAT} runs of `simplify_clips_to`, the read file to the",
        "glb written). plain: `--quantize int16` (int8 / int16 per channel); meshopt:",
        "`--compress meshopt` (quaternion filter at 8–16 bits per channel, translations through",
        "the exponential filter, vertex codec version 0). Both leave out channels that hold",
        "their node's value, fold a BVH's constant channels into its nodes and leave out the BVH",
        "node extras. True error in cm, measured here on the file",
        "read back at every frame (joints and 3 cm shell vertices). ACL: the lower envelope of",
        f"the default and highest curves of `{anchors.name if anchors else 'acl-cmu.md (missing)'}`"
        " at the row's true error (piecewise linear in log error); × = bytes / ACL's bytes.",
        "",
        "| clip | tolerance | plain glb (animation part) | its true error | ACL at it | plain/ACL "
        "| meshopt glb (animation part) | its true error | ACL at it | meshopt/ACL "
        "| time plain / meshopt |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, tol, cells, curves in rows:
        pb, pp, pe, pt = cells["plain"]
        mb, mp, me, mt = cells["meshopt"]
        pa, ma = acl_at(curves, pe) if curves else None, acl_at(curves, me) if curves else None
        fmt = lambda v: "—" if v is None else f"{v:,.0f}"  # noqa: E731
        lines.append(
            f"| {name} | {tol:g} cm | {pb:,} ({pp:,}) | {pe:.4f} | {fmt(pa)} | {ratio(pb, pa)} | "
            f"{mb:,} ({mp:,}) | {me:.4f} | {fmt(ma)} | {ratio(mb, ma)} "
            f"| {pt:.2f} s / {mt:.2f} s |"
        )
    lines += ["", NOTES.strip(), ""]
    (ROOT / "bench" / "MESHOPT.md").write_text("\n".join(lines))
    print("\n".join(lines))


NOTES = """
Run with `--quick` (one run each) on this shared, loaded 2-core machine: times vary by 2×
between runs. Since the last table (same settings for every clip and tolerance): each
LINEAR rotation channel stores its sparse keys at its own depth
(`slerp.keyframes.storage.choose_bits`: the fewest uniform depth whose rounding alone spends
a third of the tolerance, then one fewer where the chain's error allows; meshopt 10–16 bits,
plain int8 / int16), meshopt translations are rounded to the exponential filter's grid
within 1/16 of the tolerance, a BVH's constant channels go into its glTF nodes, and time
accessor bounds are the shortest float32 numbers. Targets (01_01, ACL at equal true error):
meshopt 0.99× at 0.1 cm (≤ 1.0×: met), 0.65× at 0.5 cm (≤ 0.75×: met), 0.58× at 1 cm
(≤ 0.6×: met); plain 0.94× at 1 cm (≤ 0.95×: met), 1.15× at 0.5 cm (≤ 1.15×: met, 124,148
against 124,477 B); test_freebvh's plain animation part 2.24× ACL at 1 cm (≤ 2×: not met;
its whole file 3.98×); time 1.8–3.0 s at 1 cm to meshopt (≤ 0.6 s: not met). Where the time
goes (cProfile, 01_01 1 cm meshopt, 2.25 s in all before `choose_bits` was cut from 0.56 s
to about 0.1 s): the core reduction 0.91 s, seven whole-clip measures 0.64 s (posing the
clips 0.46 s, the shell errors 0.17 s), the dense-storage choice 0.19 s, building clips
0.16 s, encoding and reading back the file 0.13 s. Not done: key times stay float32 of the
frames themselves (checked: every key of the 1 cm file is the float32 of frame × step; the
exponential filter would pack them 28–40 % smaller only by moving keys off the frames, by up
to 30–120 µs); time accessors are shared only where channels have equal times (the dense
grid; a greedy merge of overlapping key sets was tried and saved nothing on test_freebvh:
the added keys' int16 rounding cost a second attempt). 01_01 joined 2× at 2 cm: 63,040 B,
more than 16-bit keys give (60,292): at 10 bits the simplifier's first try is 2.8 cm off at
RFingers_end (the seam between the two copies) and its second try keeps more keys. The
01_01 joined 2× rows have no ACL figure (the anchor file has no such curve).
"""

if __name__ == "__main__":
    main()
