"""Planted-feet benchmark rows (issue 26), on CMU 01_01 (2,752 frames at 120 fps, 38 joints):

* ``find_contacts`` of both feet over the clip's frames;
* ``plant_feet`` of both legs (hip–knee–ankle, every contact, 0.1 s blends): the time per
  clip, the whole edit (sampling, FK, the IK, the feet, rebuilding the clip, the report);
* the two-bone IK alone on those 2 × 2,752 chains: ``slerp.two_bone_ik`` (the core kernel)
  against the same formulas in numpy, vectorised, in the same process (the ratio).

Run: ``.venv/bin/python bench/plant_feet.py [--threads 2] [--markdown FILE]``. Never part of
the tests; medians of several runs after a warm-up.
"""

from __future__ import annotations

import argparse
import os
import platform
from pathlib import Path

import numpy as np
import peers  # (bench/ is on sys.path when a bench script runs)

import slerp
import slerp.io as sio
from slerp import edit

ROOT = Path(__file__).resolve().parent.parent
CMU = ROOT / "tests" / "data" / "bvh" / "cmu" / "01_01.bvh"
LEGS = [
    edit.Leg("LeftUpLeg", "LeftLeg", end="LeftFoot"),
    edit.Leg("RightUpLeg", "RightLeg", end="RightFoot"),
]
FEET = ["LeftFoot", "RightFoot"]


def timeit(fn, repeat: int = 7, min_time: float = 0.2) -> float:
    """:func:`peers.timeit` with this bench's sampling (7 samples of at least 0.2 s)."""
    return peers.timeit(fn, repeat=repeat, min_time=min_time)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _arc(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Shortest rotations taking u to v (not antiparallel), as quaternions (x, y, z, w)."""
    u, v = _unit(u), _unit(v)
    q = np.concatenate([np.cross(u, v), 1.0 + np.sum(u * v, axis=-1, keepdims=True)], axis=-1)
    return _unit(q)


def _qmul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    pv, pw, qv, qw = p[..., :3], p[..., 3:], q[..., :3], q[..., 3:]
    return np.concatenate(
        [pw * qv + qw * pv + np.cross(pv, qv), pw * qw - np.sum(pv * qv, -1, keepdims=True)], -1
    )


def _qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    qv, qw = q[..., :3], q[..., 3:]
    t = 2.0 * np.cross(qv, v)
    return v + qw * t + np.cross(qv, t)


def numpy_ik(a, b, c, t, pole):
    """slerp_core::ik's formulas in numpy (the reachable, non-degenerate case only)."""
    l1 = np.linalg.norm(b - a, axis=-1, keepdims=True)
    l2 = np.linalg.norm(c - b, axis=-1, keepdims=True)
    d = _unit(t - a)
    dd = np.clip(np.linalg.norm(t - a, axis=-1, keepdims=True), np.abs(l1 - l2), l1 + l2)
    p = _unit(pole - np.sum(pole * d, -1, keepdims=True) * d)
    x = np.clip(((l1 - l2) * (l1 + l2) / dd + dd) * 0.5, -l1, l1)
    h = np.sqrt(np.maximum((l1 - x) * (l1 + x), 0.0))
    qu = _arc(b - a, x * d + h * p)
    s = _arc(_qrot(qu, c - b), (dd - x) * d - h * p)
    return qu, _qmul(s, qu)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--markdown", type=Path)
    args = ap.parse_args()
    slerp.set_threads(args.threads)
    clip = sio.read(CMU).clips[0]
    c = edit.find_contacts(clip, FEET)
    nt = c.times.shape[0]

    rows = []
    t_fc = timeit(lambda: edit.find_contacts(clip, FEET))
    rows.append((f"find_contacts, 2 feet × {nt:,} frames", t_fc * 1e3, "ms", "", None))
    t_pf = timeit(lambda: edit.plant_feet(clip, LEGS, c.mask, c.times), repeat=5)
    rows.append((f"plant_feet, 2 legs × {nt:,} frames (one clip)", t_pf * 1e3, "ms", "", None))

    # the IK alone: every frame's chain of both legs, the goal 2 % nearer the hip
    _, p = slerp.forward_kinematics(clip.skeleton, clip.sample(c.times))
    sk = clip.skeleton
    idx = [[sk.index(leg.upper), sk.index(leg.lower), sk.index(leg.end or "")] for leg in LEGS]
    a = np.concatenate([p[:, i[0]] for i in idx])
    b = np.concatenate([p[:, i[1]] for i in idx])
    e = np.concatenate([p[:, i[2]] for i in idx])
    tg = a + 0.98 * (e - a)
    pole = b - a
    qs = slerp.two_bone_ik(a, b, e, tg, pole)
    qn = numpy_ik(a, b, e, tg, pole)
    worst = max(float(np.max(slerp.angle_between(x, y))) for x, y in zip(qs, qn))
    t_ik = timeit(lambda: slerp.two_bone_ik(a, b, e, tg, pole))
    t_np = timeit(lambda: numpy_ik(a, b, e, tg, pole))
    n = a.shape[0]
    rows.append(
        (f"two_bone_ik, {n:,} chains", t_ik * 1e3, "ms", "numpy, same formulas", t_np * 1e3)
    )

    lines = [
        "| operation | slerp | unit | peer | peer time | slerp / peer |",
        "|---|---:|---|---|---:|---:|",
    ]
    for name, v, unit, peer, pv in rows:
        if pv is None:
            lines.append(f"| {name} | {v:.2f} | {unit} | | | |")
        else:
            lines.append(
                f"| {name} | {v:.2f} | {unit} | {peer} | {pv:.2f} | {pv / v:.1f}× faster |"
            )
    lines += [
        "",
        f"slerp and numpy IK agree to {worst:.1e} rad (largest angle between their rotations)",
        "",
        f"threads: {args.threads}, SIMD: {slerp.simd_level()}, CPUs: {os.cpu_count()}, load "
        f"average at the end: {os.getloadavg()[0]:.1f}, {platform.machine()}",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        args.markdown.write_text(text)


if __name__ == "__main__":
    main()
