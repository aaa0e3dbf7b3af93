"""Simplification at dataset scale (issue 30): int16 simplification of CMU 01_01 at 1 cm, the
clip joined to itself 2× and 4× (``slerp edit --append``, i.e. ``slerp.edit.join``), the cost
per frame of each against the 1× row, and the whole ``slerp simplify`` command broken down.

Run: ``.venv/bin/python bench/simplify_scale.py [--markdown FILE]`` (default
bench/SIMPLIFY_SCALE.md). 2 threads. Per size: the fastest of 3 runs of ``simplify_clips_to``
(``quantize="int16"``, the command's own call), its parts timed by wrapping the functions it
calls (``simplify_clip``: the simplification; ``_write_encoded``: the atomic write; the rest:
encoding, reading back and measuring the written file, the verify), and the whole command run
as a subprocess (start-up and imports included), with the start-up and import time of
``import slerp.cli`` alone and the read of the file (``slerp.io.read``).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import slerp
import slerp.io as sio
from slerp.keyframes import world

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "tests" / "data" / "bvh" / "cmu" / "01_01.bvh"
UNIT = "0.05644"
REPEAT = 3


class Timed:
    """Accumulated wall time of calls of a module function, while installed."""

    def __init__(self, module: object, name: str) -> None:
        self.module, self.name, self.total = module, name, 0.0
        self.orig = getattr(module, name)

    def __enter__(self) -> Timed:
        def wrapper(*a: object, **k: object) -> object:
            t0 = time.perf_counter()
            try:
                return self.orig(*a, **k)
            finally:
                self.total += time.perf_counter() - t0

        setattr(self.module, self.name, wrapper)
        return self

    def __exit__(self, *exc: object) -> None:
        setattr(self.module, self.name, self.orig)


def joined(tmp: Path) -> list[tuple[str, Path]]:
    """01_01 itself, joined to itself (2×) and that joined to itself (4×)."""
    cli = [sys.executable, "-m", "slerp", "edit"]
    two, four = tmp / "x2.bvh", tmp / "x4.bvh"
    subprocess.run(
        [*cli, str(SRC), "-o", str(two), "--append", str(SRC)], check=True, capture_output=True
    )
    subprocess.run(
        [*cli, str(two), "-o", str(four), "--append", str(two)], check=True, capture_output=True
    )
    return [("1×", SRC), ("2×", two), ("4×", four)]


def command(path: Path, out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "slerp",
            "simplify",
            str(path),
            "-o",
            str(out),
            "--tolerance",
            "1cm",
            "--bvh-unit",
            UNIT,
            "--quantize",
            "int16",
        ],
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--markdown", default=str(ROOT / "bench" / "SIMPLIFY_SCALE.md"))
    a = ap.parse_args()
    slerp.set_threads(2)
    tmp = Path(tempfile.mkdtemp())
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import slerp.cli"], check=True)
    imports = time.perf_counter() - t0
    rows = []
    for label, path in joined(tmp):
        best = None
        for _ in range(REPEAT):
            t0 = time.perf_counter()
            doc = sio.read(path)
            read = time.perf_counter() - t0
            frames = max(len(t) for t in doc.tracks) if doc.tracks else 0
            with Timed(world, "simplify_clip") as s, Timed(world, "_write_encoded") as w:
                t0 = time.perf_counter()
                r = world.simplify_clips_to(
                    tmp / "out.glb", doc, 0.01, bvh_unit=float(UNIT), quantize="int16"
                )
                total = time.perf_counter() - t0
            row = (total, read, s.total, w.total, total - s.total - w.total, frames, r.max_error)
            if best is None or row[0] < best[0]:
                best = row
        cmd = min(command(path, tmp / "cmd.glb") for _ in range(REPEAT))
        rows.append((label, *best, cmd))
    base = rows[0][3] / rows[0][6]
    lines = [
        "# Simplification at dataset scale (issue 30)",
        "",
        f"`python bench/simplify_scale.py` — {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end, "
        f"{slerp.get_threads()} threads ({slerp.simd_level()}). `slerp simplify 01_01.bvh -o "
        f"out.glb --tolerance 1cm --bvh-unit {UNIT} --quantize int16`; 2× and 4×: the clip "
        "joined to itself with `slerp edit --append` (`slerp.edit.join`). Fastest of 3 runs "
        "each. Start-up and imports (`python -c 'import slerp.cli'`, a fresh process): "
        f"{imports:.2f} s.",
        "",
        "| clip | frames | read s | simplify s | simplify µs / frame | vs 1× | write s | encode + "
        "verify s | simplify_clips_to s | whole command s | command − simplify s | error cm |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, total, read, simp, write, rest, frames, err, cmd in rows:
        per = simp / frames
        lines.append(
            f"| {label} | {frames:,} | {read:.3f} | {simp:.3f} | {per * 1e6:.1f} | "
            f"{per / base:.2f} | {write:.3f} | {rest:.3f} | {total:.3f} | {cmd:.2f} | "
            f"{cmd - simp:.2f} | {err * 100:.4f} |"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    Path(a.markdown).write_text(text)


if __name__ == "__main__":
    main()
