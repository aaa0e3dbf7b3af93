"""Retarget benchmark rows (issue 26): CMU 01_01 (2,752 frames) and Mixamo's test_freebvh onto
Quaternius' robot.glb (43 joints, IK-controller feet), in the library and as the whole
``slerp retarget`` command, with ``slerp convert`` of the same motion (the simplest file
command: read, write) in the same run as the ratio's peer; with and without planted feet.

Run: ``.venv/bin/python bench/retarget.py [--threads 2] [--markdown FILE]``. Never part of the
tests; medians of several runs after a warm-up.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import slerp
import slerp.io as sio
from slerp.retarget import retarget

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
ROBOT = DATA / "gltf" / "cc0_characters" / "robot.glb"
MOTIONS = {
    "CMU 01_01": DATA / "bvh" / "cmu" / "01_01.bvh",
    "test_freebvh": DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh",
}
SLERP = str(Path(sys.executable).with_name("slerp"))


def median_time(fn, repeat: int = 5) -> float:
    fn()
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--markdown", type=Path)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    slerp.set_threads(a.threads)
    env = {**os.environ, "SLERP_THREADS": str(a.threads)}
    robot = sio.read(ROBOT)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, path in MOTIONS.items():
            clip = sio.read(path).clips[0]
            frames = len(clip.channel(clip.skeleton.names[0], "rotation").times)
            for plant in (False, True):
                t = median_time(lambda: retarget(clip, robot.skeleton, plant_feet=plant), a.repeat)
                q = retarget(clip, robot.skeleton, plant_feet=plant).edits[-1].quality
                flag = ["--plant-feet"] if plant else []

                def command(flag=flag, path=path):
                    subprocess.run(
                        [SLERP, "retarget", str(path), "-o", f"{tmp}/r.glb", "--onto", str(ROBOT),
                         "-q", *flag],
                        check=True, env=env,
                    )  # fmt: skip

                def convert(path=path):
                    subprocess.run(
                        [SLERP, "convert", str(path), "-o", f"{tmp}/c.glb", "-q"],
                        check=True, env=env,
                    )  # fmt: skip

                tc = median_time(command, a.repeat)
                cpu = []
                for _ in range(a.repeat):
                    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    command()
                    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
                    cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
                tcpu = statistics.median(cpu)
                tv = median_time(convert, a.repeat)
                rows.append(
                    (
                        f"{label} ({frames} frames){' planted' if plant else ''}",
                        t,
                        tc,
                        tcpu,
                        tv,
                        float(q.limb_max * 180 / 3.141592653589793),
                        float(q.max_error * 180 / 3.141592653589793),
                    )
                )
    lines = [
        "| motion onto robot.glb | retarget() | slerp retarget (whole command, wall) | its CPU "
        "time | slerp convert (same motion, wall) | command / convert | arms+legs max error | "
        "every bone max error |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for label, t, tc, tcpu, tv, limb, worst in rows:
        lines.append(
            f"| {label} | {t * 1e3:.0f} ms | {tc * 1e3:.0f} ms | {tcpu * 1e3:.0f} ms | "
            f"{tv * 1e3:.0f} ms | {tc / tv:.2f}× | {limb:.2g}° | {worst:.2g}° |"
        )
    lines.append("")
    lines.append(
        f"threads: {a.threads}, CPUs: {os.cpu_count()}, load average at the end: "
        f"{os.getloadavg()[0]:.1f}, {platform.machine()}"
    )
    text = "\n".join(lines) + "\n"
    print(text)
    if a.markdown:
        a.markdown.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
