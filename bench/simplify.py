"""Object-space simplification (issue 14): bytes, keys, true error and time per tolerance, for
CMU 01_01 (beside the Animation Compression Library's figures quoted in the issue),
test_freebvh.bvh and Fox.glb; and, at equal true error, the angle mode and gltf-transform's
``resample`` (the pinned npm package of tools/gltf-transform: ``make gltf-transform``; without
node or the package those cells say why, and a loud message is printed).

Run: ``.venv/bin/python bench/simplify.py [--quick]`` (writes bench/SIMPLIFY.md). 2 threads.
The "true error" is measured on the glb written, read back, against the original (metres):
the object-space distance of every joint and its 3 shell vertices (3 cm), at every frame.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import slerp
import slerp.io as sio
from slerp.keyframes import measure_clip, simplify, simplify_clips_to
from slerp.keyframes.world import _grids, scale_clip

sys.path.insert(0, str(Path(__file__).resolve().parent))
import gltf_transform as gt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
FILES = [
    ("CMU 01_01", DATA / "bvh" / "cmu" / "01_01.bvh", 0.05644),
    ("test_freebvh", DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh", "cm"),
    ("Fox", DATA / "gltf" / "khronos" / "Fox.glb", None),
]
TOLERANCES = [0.01, 0.001]
REPEAT = 3  # simplify runs per row, the fastest reported (1 with --quick)
# gltf-transform's --tolerance settings scanned (per quaternion component / translation unit),
# then bisected between the last within the bound and the first over (bench/gltf_transform.py)
GT_GRID = [1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1]
ANGLES = [0.001, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.3, 0.4]
ANGLES += [0.5, 0.7, 1.0, 1.5, 2.0]
ACL = {  # ACL 2.1, default settings, 3 cm shell, on CMU 01_01 (issue 14)
    0.01: "64,368 B (53:1), true error 1.33 cm, 0.15–0.17 s",
    0.001: "165,857 B (20.6:1), true error 0.176 cm, 0.15–0.17 s",
}


NOTES = """
Notes. Fox.glb holds a mesh and textures, so its bytes hardly change; its skeleton is about
100 units long, so 1 cm is a tight bound there, and int16 rotation steps (~0.003°) alone move
its paws by more than 1 mm: simplify says so instead of writing a file over the bound.
The issue's targets on 01_01: at 1 cm ≤ 10% of the rotation keys (6.04%; 10.4% before the
pruning pass) and an int16 glb ≤ 110 KB (81,256 B, 42:1 against the BVH's 3.41 MB of 40
bytes per bone and sample; ACL 64,368 B: 1.26 times ACL's binary codec); at 0.1 cm ≤ 45%
(33.2%); ≤ 1 s on 2 threads at 1 cm: the simplification of the read file to the glb
written (`simplify_clips_to`) 0.40 s int16, 0.47 s float (the time column, fastest of 3;
single runs about 0.5 s, up to 0.8 s on this shared machine), of which about 0.35 s in the
core: 60 ms of budgets and lever arms, six FK rounds of plain greedy keys (~115 ms; before,
fitted keys took 10 rounds as float and 20 as int16, 1.0–1.2 s in all), and the pruning pass
(~170 ms: disjoint subtrees, and blocks of 64 keys of a long channel, at once); the rest is
the measurements on the grid and on the file read back, and encoding. The whole command
(`time slerp simplify 01_01.bvh -o out.glb --tolerance 1cm --bvh-unit 0.05644 --quantize
int16`, a fresh process) took 0.83–1.02 s in six runs here: the rows time the simplification
(as ACL's 0.15 s does); the command adds the interpreter and imports (0.18 s) and reading
the BVH (0.07 s). `--cubic`
(CUBICSPLINE channels where they keep fewer keys) keeps 17% fewer rotation keys at 1 cm and
31% fewer at 0.1 cm as float, in a larger file: a cubic key holds three values.

**One reduction engine (issue 24).** The angle mode runs on the core's engine
(`reduce/engine.rs`) with the per-track angle metric (`reduce/angle.rs`) beside the shell
metric; bench/SIMPLIFY_ANGLE.md (`bench/simplify_angle.py`) has a row per tests/data file,
method and tolerance (0.1°, 0.5°), main and this code side by side: the same rotation keys on
all 96 rows that run (none more, none fewer; 14 fail the same way on both sides), 215.7 s of
rows before, 21.4 s after (CMU 01_01 slerp at 0.1°: 8.3 s → 0.22 s; squad 23.0 s → 2.6 s;
the rest of a row is the writer, JSON for nlerp / squad / bezier).

**The bound between frames (issue 23).** A step channel holds its key up to the next one, so
just before it switches its descendants see their reduced ancestors from the old side: a
pose no grid frame holds. The core now checks that left side of every switch as a frame of
its own (FK, budgets, lever arms, pruning: `reduce/shell.rs`), and the final measurement
adds the midpoint of every check interval and the left side of every step key. On 50 random
clips (hip → spine LINEAR, a STEP arm turning every 7 frames, hand LINEAR; 3 cm, the test's
clip of tests/test_simplify_between.py) measured by `slerp.forward_kinematics` at 0.5, 0.9
and 0.99 of every interval and just before every step key: 33 of 50 over the bound before
(worst 1.58 times it), 0 after (worst 0.998), keys 2832 → 2861 (+1%). CMU 01_01 (no step
channel) keeps its keys exactly (int16: 5157 rotation / 5460 keys, 0.9995 cm; float: 5154 /
5452, 0.9998 cm); the measurement at the midpoints costs about 0.08 s of CPU
(`simplify_clips_to`, int16, fastest of 8 in one process: 0.715 s CPU without them, 0.794 s
with; against main, interleaved runs on this loaded machine, load 7: 0.69 → 0.79 s CPU,
1.38 → 1.63 s wall), so about 0.44 s where the table above has 0.40 s.
"""


def angle_mode(doc, unit, tol):
    """The largest angle tolerance of ANGLES whose true object-space error stays within
    ``tol`` (metres): (angle °, rotation keys kept, error m), or None."""
    best = None
    originals = doc.clips
    for a in ANGLES:
        new, _ = simplify(doc, f"{a}deg")
        err = 0.0
        for o, c in zip(originals, new.clips):
            t = np.unique(np.concatenate([ch.times for ch in o.channels.values()]))
            err = max(err, float(measure_clip(o, c, t, metres_per_unit=unit).max()))
        if err > tol:
            break
        best = (a, sum(len(t) for t in new.tracks), err)
    return best


class GltfTransform:
    """gltf-transform's ``resample`` on one file: its dense glb (every frame a key: slerp's own
    converter for a BVH, the file itself for a glb), each setting run once and measured
    against the original (metres, the metric of slerp's rows, at the same check times)."""

    def __init__(self, path: Path, doc, bvh_unit, unit: float, tmp: Path) -> None:
        # a folder of its own: the slerp rows write their output at tmp/<stem>.glb
        self.tmp, self.stem = tmp / "gltf-transform", path.stem
        self.tmp.mkdir(exist_ok=True)
        if doc.format == "bvh":
            self.dense = self.tmp / f"{path.stem}.glb"
            sio.write(self.dense, doc, bvh_unit=bvh_unit)
            self.convert = f"`slerp convert {path.name} -o {self.dense.name} --bvh-unit {bvh_unit}`"
        else:
            self.dense, self.convert = path, f"the file itself ({path.name})"
        self.refs = [scale_clip(c, unit) if unit != 1.0 else c for c in doc.clips]
        self.times = [_grids(r)[1] for r in self.refs]
        dense = sio.read(self.dense).clips
        self.rot_before = sum(_keys(c, "rotation") for c in dense)
        self.keys_before = sum(_keys(c) for c in dense)
        self.bytes_before = self.dense.stat().st_size
        copy = ["gltf-transform", "copy", str(self.dense), str(self.tmp / "copy.glb")]
        self.copy_s = min(gt.run(copy) for _ in range(3))
        self.runs: dict[float, dict] = {}

    def error(self, x: float) -> float:
        """The true object-space error (m) of ``resample --tolerance x`` (run once per x)."""
        if x not in self.runs:
            out = self.tmp / f"{self.stem}_resampled_{x:g}.glb"
            cmd = gt.resample_command(self.dense, out, x)
            wall = gt.run(cmd)
            back = {c.name: c for c in sio.read(out).clips}
            err = 0.0
            angle = (0.0, "", 0)
            for ref, t in zip(self.refs, self.times):
                b = back[ref.name]
                err = max(err, float(measure_clip(ref, b, t).max()))
                a = _local_angles(ref, b, t)
                if a.size and a.max() > angle[0]:
                    f, j = np.unravel_index(int(np.argmax(a)), a.shape)
                    angle = (float(a.max()), ref.skeleton.names[j], int(f))
            self.runs[x] = {
                "err": err,
                "angle": angle,
                "rot": sum(_keys(c, "rotation") for c in back.values()),
                "keys": sum(_keys(c) for c in back.values()),
                "bytes": out.stat().st_size,
                "wall": wall,
                "cmd": " ".join(gt.resample_command(self.dense.name, "out.glb", x)),
                "out": out,
            }
            print(f"  gltf-transform {x:g}: {self.runs[x]}", flush=True)
        return self.runs[x]["err"]

    def same_keys(self, x: float) -> tuple[int, int]:
        """On how many of the rotation channels gltf-transform kept at setting ``x`` the keys
        that :func:`gltf_transform.kept_keys` (its test written again) keeps: (same, all)."""
        dense = {c.name: c for c in sio.read(self.dense).clips}
        back = {c.name: c for c in sio.read(self.runs[x]["out"]).clips}
        same = total = 0
        for name, c in dense.items():
            for (j, p), ch in c.channels.items():
                if p != "rotation":
                    continue
                total += 1
                k = gt.kept_keys(ch.times, ch.values, x)
                got = np.asarray(back[name].channels[(j, p)].times)
                same += len(k) == len(got) and np.array_equal(np.asarray(ch.times)[k], got)
        return same, total

    def cell(self, tol: float, refine: int) -> str:
        """The bench cell: the largest setting within ``tol`` (m), its keys, bytes, error, time."""
        x = gt.largest_within(self.error, GT_GRID, tol, refine=refine)
        if x is None:
            return f"none within (--tolerance {GT_GRID[0]:g} already over)"
        r = self.runs[x]
        again = gt.resample_command(self.dense, self.tmp / "again.glb", x)
        wall = min([r["wall"], *(gt.run(again) for _ in range(2))])  # the best of 3 runs
        return (
            f"`{r['cmd']}`: {r['rot']} rotation keys ({100 * r['rot'] / self.rot_before:.1f}%), "
            f"{r['keys']} / {self.keys_before} keys, {self.bytes_before:,} → {r['bytes']:,} B, "
            f"true error {r['err'] * 100:.4f} cm, {wall:.2f} s (copy: {self.copy_s:.2f} s; "
            f"the transform alone: {gt.time_transform(self.dense, x):.3f} s)"
        )


def _keys(clip, path: str | None = None) -> int:
    return sum(len(ch.times) for (_, p), ch in clip.channels.items() if path in (None, p))


def _local_angles(a, b, t) -> np.ndarray:
    """The local rotation angle (°) between two clips' poses, per time and joint."""
    qa, qb = a.sample(t).rotations, b.sample(t).rotations
    return np.degrees(2 * np.arccos(np.clip(np.abs(np.sum(qa * qb, axis=-1)), 0.0, 1.0)))


def main(quick: bool = False) -> None:
    slerp.set_threads(2)
    rows = []
    tmp = Path(tempfile.mkdtemp())
    why_not_gt = gt.available()
    if why_not_gt is not None:
        bar = "!" * 78
        print(
            f"{bar}\n!! gltf-transform NOT RUN: {why_not_gt}.\n!! Its column in "
            f"bench/SIMPLIFY.md says so instead of giving numbers.\n{bar}",
            file=sys.stderr,
        )
    overshoot = ""
    converts: list[tuple[str, str]] = []
    for label, path, bvh_unit in FILES:
        doc = sio.read(path)
        unit = sio.metres_per_bvh_unit(bvh_unit) if doc.format == "bvh" else 1.0
        rot_before = sum(len(t) for t in doc.tracks)
        gtr = GltfTransform(path, doc, bvh_unit, unit, tmp) if why_not_gt is None else None
        if gtr is not None:
            converts.append((label, gtr.convert))
        for tol in TOLERANCES:
            for q, cubic in ((None, False), ("int16", False), (None, True)):
                kw = {"bvh_unit": bvh_unit} if bvh_unit is not None else {}
                try:
                    # the fastest of REPEAT runs (wall and CPU time each)
                    dt = cpu = float("inf")
                    for _ in range(1 if quick else REPEAT):
                        t0, c0 = time.perf_counter(), time.process_time()
                        r = simplify_clips_to(
                            tmp / f"{path.stem}.glb", doc, tol, quantize=q, cubic=cubic, **kw
                        )
                        dt = min(dt, time.perf_counter() - t0)
                        cpu = min(cpu, time.process_time() - c0)
                except (slerp.InvalidArgumentError, sio.FormatError) as e:
                    rows.append({"file": label, "tol_cm": tol * 100, "quantize": q, "fail": str(e)})
                    print(rows[-1], flush=True)
                    continue
                ra = sum(c.keys("rotation")[1] for c in r.clips)
                rows.append(
                    {
                        "file": label,
                        "tol_cm": tol * 100,
                        "quantize": (q or "float") + (", --cubic" if cubic else ""),
                        "bytes_before": r.bytes_before,
                        "bytes": r.bytes_after,
                        "rot_keys": f"{ra} / {rot_before} ({100 * ra / rot_before:.1f}%)",
                        "keys": f"{sum(c.keys_after for c in r.clips)} / "
                        f"{sum(c.keys_before for c in r.clips)}",
                        "err_cm": r.max_error * 100,
                        "time_s": dt,
                        "cpu_s": cpu,
                    }
                )
                print(rows[-1], flush=True)
            # the comparisons go on the last linear row of this tolerance that holds (int16 may
            # not)
            linear = rows[-3:-1]
            last = next((r for r in reversed(linear) if "fail" not in r), linear[-1])
            if not quick and "fail" not in last:
                am = angle_mode(doc, unit, tol)
                last["angle"] = (
                    "none within"
                    if am is None
                    else f"{am[0]}°: {am[1]} rotation keys ({100 * am[1] / rot_before:.1f}%), "
                    f"true error {am[2] * 100:.3f} cm"
                )
                print(last["angle"], flush=True)
            if "fail" not in last:
                last["gltf_transform"] = (
                    f"not run: {why_not_gt}" if gtr is None else gtr.cell(tol, 1 if quick else 4)
                )
                print(last["gltf_transform"], flush=True)
        if gtr is not None and label == "CMU 01_01":
            x = gt.tolerance_for_angle(0.5)
            gtr.error(x)
            r = gtr.runs[x]
            same, total = gtr.same_keys(x)
            overshoot = (
                f"gltf-transform's --tolerance is per quaternion component: {x:.6g} = sin(0.5°/2) "
                f"is the setting meant as 0.5° (the component a 0.5° turn about an axis changes). "
                f"On 01_01 (`{r['cmd']}`) it leaves a largest local rotation error of "
                f"{r['angle'][0]:.2f}° (joint {r['angle'][1]}, frame {r['angle'][2]}; true "
                f"object-space error {r['err'] * 100:.2f} cm, {r['rot']} rotation keys): each "
                f"dropped key is tested against the slerp from the last kept key to the next "
                f"original one, the keys dropped before it are not tested again, so errors add "
                f"up along a run of dropped keys (that test written again in Python, "
                f"bench/gltf_transform.kept_keys, keeps the same keys on {same} of the {total} "
                f"rotation channels). `slerp simplify --tolerance 0.5deg` holds 0.5°."
            )
            print(overshoot, flush=True)
    out = ROOT / "bench" / "SIMPLIFY.md"
    lines = [
        "# Object-space simplification (issue 14)",
        "",
        "`.venv/bin/python bench/simplify.py` (2 threads; wall times, the fastest of 3 runs, are",
        "indicative on this shared 2-core machine, the process CPU time beside them).",
        "Tolerance = bound on the object-space distance of every joint and its 3 shell",
        "vertices (3 cm) at every frame;",
        "*true error* measured on the glb written, read back. Command of a row:",
        "`slerp simplify 01_01.bvh -o out.glb --tolerance 1cm --bvh-unit 0.05644 "
        "[--quantize int16] [--cubic]`",
        "(test_freebvh: `--bvh-unit cm`). Angle mode: `slerp simplify FILE --tolerance A`, the",
        "largest A of the list in the script whose true object-space error stays within the",
        "tolerance.",
        "",
        "| file | tolerance | storage | bytes in → glb | rotation keys kept | all keys "
        "| true error | wall / CPU time | ACL 2.1 (issue) | angle mode at ≤ equal true error "
        "| gltf-transform resample at ≤ equal true error |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "fail" in r:
            lines.append(
                f"| {r['file']} | {r['tol_cm']:g} cm | {r['quantize']} | — | — | — | "
                f"cannot hold: {r['fail'].split(':', 1)[-1].strip()} | | | | |"
            )
            continue
        acl = ACL.get(r["tol_cm"] / 100, "") if r["file"] == "CMU 01_01" else ""
        lines.append(
            f"| {r['file']} | {r['tol_cm']:g} cm | {r['quantize']} | {r['bytes_before']:,} → "
            f"{r['bytes']:,} | {r['rot_keys']} | {r['keys']} | {r['err_cm']:.4f} cm | "
            f"{r['time_s']:.2f} / {r['cpu_s']:.2f} s | {acl if r['quantize'] == 'int16' else ''} | "
            f"{r.get('angle', '')} | {r.get('gltf_transform', '')} |"
        )
    how = (
        f"gltf-transform {gt.VERSION} (tools/gltf-transform, `make gltf-transform`): the dense "
        "original as a glb, every frame a key ("
        + "; ".join(f"{label}: {c}" for label, c in converts)
        + "), then `gltf-transform resample IN out.glb --tolerance X` for X in "
        + ", ".join(f"{x:g}" for x in GT_GRID)
        + " up to the first over the bound, bisected 4 times in log scale between the last "
        "within and that one (1 time with --quick); the cell gives the largest X found whose "
        "true error (read back with slerp.io, measured as slerp's rows) stays within the "
        "tolerance, the command, its wall time (best of 3) and, beside it, that of "
        "`gltf-transform copy IN out.glb` (node's start, reading and writing: no resampling) "
        "and that of the resample transform alone "
        "(`node tools/gltf-transform/time_resample.mjs IN X`, best of 5)."
    )
    if why_not_gt is not None:
        how = f"gltf-transform was NOT RUN: {why_not_gt} (`make gltf-transform` installs it)."
    lines += ["", how]
    if overshoot:
        lines += ["", overshoot]
    out.write_text("\n".join(lines) + "\n" + NOTES)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
