"""Folders of files: ``slerp.batch.run("resample", ...)`` over a folder of ~100 BVH files, here
(``jobs=1``), in 2 processes (``jobs=2``) and on a Dask LocalCluster (2 worker processes of
one thread, loopback), against a plain loop of :func:`slerp.io.read` +
:func:`slerp.keyframes.resample_to` calls (the work itself, no runner).

The folder is made first: tests/data's CMU clip (01_01, 120 fps, 2,752 frames) and the two
other sample BVH files, each resampled to 24, 30, 60 or 90 fps (or kept at its own rate) and
turned about the vertical axis (the root joint's rotation pre-multiplied) by a different
angle per copy: 102 files. Each run resamples every file to 30 fps into a fresh folder.

Rows: files per second and MB/s (input bytes); the wall-clock speed-up over ``jobs=1``; the
CPU seconds of all the processes of the run (this one, the pool's, the cluster's nannies and
workers — with the cluster's start-up, as each cluster row starts and closes its own); the
per-file CPU overhead, ``(CPU − CPU of the loop) / files``: what the runner costs per file
beyond the work itself (process start-up, imports in the workers, task transport). The CPU
overhead does not depend on what else the machine runs; the wall-clock speed-up does (the
load average is printed with the table): on free cores the parallel rate is about ``jobs``
files per (work + overhead per file).

``python bench/datasets.py [--files N] [--markdown FILE]`` (``make bench`` appends the table
to bench/RESULTS.md).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import slerp
import slerp.batch
import slerp.io
from slerp import keyframes

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "bvh"
SOURCES = [
    DATA / "cmu" / "01_01.bvh",
    DATA / "bvh_python_tests" / "test_freebvh.bvh",
    DATA / "bvh_python_tests" / "test_mocapbank.bvh",
]
RATES = [None, 24.0, 30.0, 60.0, 90.0]
TARGET_FPS = 30.0


def make_folder(folder: Path, count: int) -> list[Path]:
    """``count`` BVH files made from the sample clips: resampled, then turned about y."""
    folder.mkdir(parents=True, exist_ok=True)
    docs = [slerp.io.read(p) for p in SOURCES]
    out = []
    for k in range(count):
        src, doc = SOURCES[k % len(SOURCES)], docs[k % len(SOURCES)]
        fps = RATES[(k // len(SOURCES)) % len(RATES)]
        sub = folder / src.stem / (f"{fps:g}fps" if fps else "own")
        sub.mkdir(parents=True, exist_ok=True)
        path = sub / f"{k:03d}.bvh"
        scratch = path.with_suffix(".tmp.bvh")
        if fps:
            keyframes.resample_to(scratch, doc, fps)
            new = slerp.io.read(scratch)
            scratch.unlink()
        else:
            new = slerp.io.read(src)
        root = new.tracks[0]
        turn = slerp.from_axis_angle([0.0, 1.0, 0.0], np.radians(360.0 * k / count + 7.0))
        new.replace(root, root.with_keys(root.times, slerp.multiply(turn, root.rotations)))
        slerp.io.write(path, new)
        out.append(path)
    return out


def cpu() -> float:
    """CPU seconds of this process and of its children (and theirs) that have ended."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _loop(files: list[Path], out: Path) -> float:
    t0 = time.perf_counter()
    base = files[0].parents[2]
    for f in files:
        dst = out / f.relative_to(base)
        dst.parent.mkdir(parents=True, exist_ok=True)
        keyframes.resample_to(dst, slerp.io.read(f), TARGET_FPS)
    return time.perf_counter() - t0


def _runner(folder: Path, out: Path, **kw: object) -> float:
    t0 = time.perf_counter()
    res = slerp.batch.run("resample", [folder], out, fps=TARGET_FPS, **kw)  # type: ignore[arg-type]
    dt = time.perf_counter() - t0
    bad = [r.message for r in res if r.status != "ok"]
    if bad:
        raise SystemExit(f"the bench's files should all resample: {bad[:3]}")
    return dt


def measure(count: int) -> tuple[list[str], dict[str, float]]:
    tmp = Path(tempfile.mkdtemp(prefix="slerp-bench-"))
    try:
        folder = tmp / "in"
        files = make_folder(folder, count)
        mb = sum(f.stat().st_size for f in files) / 1e6
        n = len(files)
        rows: list[tuple[str, float, float]] = []  # label, wall, CPU seconds

        def timed(label: str, fn: Callable[[], float]) -> float:
            c0 = cpu()
            wall = fn()
            rows.append((label, wall, cpu() - c0))
            return wall

        loop = timed("plain loop (read + resample_to), no runner", lambda: _loop(files, tmp / "a"))
        t1 = timed("slerp.batch.run, jobs=1 (here)", lambda: _runner(folder, tmp / "b", jobs=1))
        t2 = timed(
            "slerp.batch.run, jobs=2 (processes)", lambda: _runner(folder, tmp / "c", jobs=2)
        )
        extra: dict[str, float] = {"mb": mb, "files": n}
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            print("dask is not installed (pip install 'slerp[dask]'): no cluster row")
        else:
            for send in ("paths", "bytes"):

                def on_cluster(send: str = send) -> float:
                    t0 = time.perf_counter()
                    cluster = LocalCluster(
                        n_workers=2,
                        threads_per_worker=1,
                        processes=True,
                        host="127.0.0.1",
                        dashboard_address=None,
                        silence_logs=50,
                    )
                    client = Client(cluster)
                    extra["cluster_start"] = time.perf_counter() - t0
                    try:
                        return _runner(folder, tmp / send, client=client, send=send)
                    finally:
                        client.close()
                        cluster.close()

                timed(f"slerp.batch.run, LocalCluster 2 workers, {send}", on_cluster)
        loop_cpu = rows[0][2]
        lines = [
            "| run | files | MB | seconds | files/s | MB/s | speed-up vs jobs=1 | CPU s (all "
            "processes) | CPU overhead per file |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for label, wall, used in rows:
            cost = "-" if label.startswith("plain") else f"{(used - loop_cpu) / n * 1e3:.1f} ms"
            lines.append(
                f"| {label} | {n} | {mb:.1f} | {wall:.2f} | {n / wall:.1f} | {mb / wall:.2f} | "
                f"{t1 / wall:.2f}x | {used:.1f} | {cost} |"
            )
        extra.update(loop=loop, jobs1=t1, jobs2=t2)
        return lines, extra
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--files", type=int, default=102, help="files in the folder (default 102)")
    ap.add_argument("--markdown", help="append the table to this Markdown file")
    args = ap.parse_args()
    lines, extra = measure(args.files)
    load = os.getloadavg()[0]
    cores = len(os.sched_getaffinity(0))
    note = (
        f"{int(extra['files'])} BVH files, {extra['mb']:.1f} MB, resampled to {TARGET_FPS:g} fps "
        f"({time.strftime('%Y-%m-%d')}, {cores} cores, load average {load:.1f}"
        + (
            f"; the LocalCluster took {extra['cluster_start']:.1f} s to start: not in its "
            "seconds, in its CPU"
            if "cluster_start" in extra
            else ""
        )
        + ")."
    )
    print("\n".join(lines))
    print(note)
    if args.markdown:
        with open(args.markdown, "a") as f:
            f.write(
                '\n## Folders of files\n\n`bench/datasets.py`: `slerp.batch.run("resample", '
                "...)` over a folder made from tests/data's BVH clips (resampled, turned); "
                f"{note}\n\n"
            )
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
