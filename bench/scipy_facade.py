"""``slerp.scipy`` beside slerp's functional API and scipy itself, in one process.

``python bench/scipy_facade.py [--n N] [--markdown FILE]`` times each call of the façade
(``slerp.scipy.Rotation`` / ``Slerp`` / ``RotationSpline`` / ``RigidTransform``), the
functional call doing the same work (the same semantics: e.g. a composition renormalised as
scipy's, ``from_matrix`` with its determinant check), and scipy's own call, on the same seeded
inputs, batched (N = 10⁶ by default) and on one rotation, and writes the table with two
ratios: façade / functional (the façade's overhead; the target is ≤ 1.5) and scipy / façade
(above 1: the façade is faster). The three calls of a row are timed alternately (façade,
functional, scipy, façade, ...), so that a change in the machine's load reaches all three, and
each keeps its fastest: batched rows the fastest of 15 runs (scipy's of 3), one-rotation
rows the fastest of 40 loops of ≥ 2 ms (per call). The order rotates from round to round, so
that no call always follows scipy's (which frees its large temporaries: the next call then
pays the page faults of fresh memory). On a loaded machine many short alternating loops find
the quiet moments that few long ones miss.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable

import numpy as np
import scipy
from scipy.spatial import transform as sst

import slerp
from slerp import scipy as ss

Fn = Callable[[], object]


def _loop(fn: Fn, n: int) -> float:
    """Seconds per call of ``n`` calls."""
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def alternating(fns: tuple[Fn, ...], one: bool) -> list[float]:
    """The fastest time per call of each of ``fns``, timed in turn (the order rotating):
    ``one`` (small calls): 40 rounds of a loop of ≥ 2 ms each; else 15 rounds of one call
    each, the last of ``fns`` (scipy's, up to 100× slower) in 3 of them."""
    counts = []
    for fn in fns:
        fn()
        n = 1
        while one and _loop(fn, n) * n < 0.002:
            n *= 2
        counts.append(n)
    best = [float("inf")] * len(fns)
    k = len(fns)
    for r in range(40 if one else 15):
        for i in [(r + j) % k for j in range(k)]:
            if one or i < k - 1 or r % 5 == 0:
                best[i] = min(best[i], _loop(fns[i], counts[i]))
    return best


def cases(n: int) -> list[tuple[str, Fn, Fn, Fn]]:
    """(call, façade, functional twin, scipy) on n items (n = 1: single objects)."""
    rng = np.random.default_rng(0)
    shape = () if n == 1 else (n,)
    q = rng.normal(size=shape + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    q2 = rng.normal(size=shape + (4,))
    q2 /= np.linalg.norm(q2, axis=-1, keepdims=True)
    v = rng.normal(size=shape + (3,))
    t = rng.normal(size=shape + (3,))
    m = slerp.as_matrix(q)
    e = slerp.as_euler(q, "xyz")
    rv = slerp.as_rotvec(q)
    r, r2 = ss.Rotation.from_quat(q), ss.Rotation.from_quat(q2)
    s, s2 = sst.Rotation.from_quat(q), sst.Rotation.from_quat(q2)
    tf = ss.RigidTransform.from_components(t, r)
    stf = sst.RigidTransform.from_components(t, s)
    dq = slerp.dq_from_rt(q, t)
    dq2 = slerp.dq_from_rt(q2, t[::-1] if n > 1 else t)
    tf2 = ss.RigidTransform.from_dual_quat(dq2)
    stf2 = sst.RigidTransform.from_dual_quat(dq2)
    k = slerp._core.f64  # the façade's own scipy-convention kernels, for the functional twins

    def compose() -> object:
        return slerp.normalize(slerp.multiply(q, q2))

    def from_matrix_checked() -> object:
        k.check_frames(np.reshape(m, (-1, 3, 3)))
        return slerp.from_matrix(m)

    rows: list[tuple[str, Fn, Fn, Fn]] = [
        (
            "from_quat",
            lambda: ss.Rotation.from_quat(q),
            lambda: slerp.normalize(q),
            lambda: sst.Rotation.from_quat(q),
        ),
        ("as_quat", lambda: r.as_quat(), lambda: np.array(q, copy=True), lambda: s.as_quat()),
        ("as_matrix", lambda: r.as_matrix(), lambda: slerp.as_matrix(q), lambda: s.as_matrix()),
        (
            "from_matrix",
            lambda: ss.Rotation.from_matrix(m),
            from_matrix_checked,
            lambda: sst.Rotation.from_matrix(m),
        ),
        (
            "from_euler xyz",
            lambda: ss.Rotation.from_euler("xyz", e),
            lambda: slerp.from_euler("xyz", e),
            lambda: sst.Rotation.from_euler("xyz", e),
        ),
        (
            "as_euler xyz",
            lambda: r.as_euler("xyz"),
            lambda: slerp.as_euler(q, "xyz"),
            lambda: s.as_euler("xyz"),
        ),
        (
            "from_rotvec",
            lambda: ss.Rotation.from_rotvec(rv),
            lambda: slerp.from_rotvec(rv),
            lambda: sst.Rotation.from_rotvec(rv),
        ),
        ("as_rotvec", lambda: r.as_rotvec(), lambda: slerp.as_rotvec(q), lambda: s.as_rotvec()),
        ("apply", lambda: r.apply(v), lambda: slerp.rotate(q, v), lambda: s.apply(v)),
        ("r1 * r2", lambda: r * r2, compose, lambda: s * s2),
        ("inv", lambda: r.inv(), lambda: slerp.conjugate(q), lambda: s.inv()),
        ("magnitude", lambda: r.magnitude(), lambda: slerp.magnitude(q), lambda: s.magnitude()),
        (
            "r ** 0.5",
            lambda: r**0.5,
            lambda: slerp.from_rotvec(0.5 * slerp.as_rotvec(q)),
            lambda: s**0.5,
        ),
        (
            "approx_equal",
            lambda: r.approx_equal(r2),
            lambda: slerp.angle_between(q, q2) < 1e-8,
            lambda: s.approx_equal(s2),
        ),
    ]
    if n > 1:
        rows.append(("mean", lambda: r.mean(), lambda: slerp.mean(q), lambda: s.mean()))
        kk = 1000
        times = np.arange(kk, dtype=float)
        keys = q[:kk]
        tq = np.linspace(0, kk - 1, n)
        sl, ssl = ss.Slerp(times, r[:kk]), sst.Slerp(times, s[:kk])
        tr = slerp.Track(times, keys, "slerp")
        rows.append(("Slerp(t), K = 1000", lambda: sl(tq), lambda: tr(tq), lambda: ssl(tq)))
        sp, ssp = ss.RotationSpline(times, r[:kk]), sst.RotationSpline(times, s[:kk])
        trs = slerp.Track(times, keys, "rotation_spline", extrapolate="extend")
        rows.append(("RotationSpline(t)", lambda: sp(tq), lambda: trs(tq), lambda: ssp(tq)))
    rows += [
        (
            "RigidTransform.apply",
            lambda: tf.apply(v),
            lambda: slerp.dq_transform(dq, v),
            lambda: stf.apply(v),
        ),
        (
            "RigidTransform a * b",
            lambda: tf * tf2,
            lambda: slerp.dq_multiply(dq, dq2),
            lambda: stf * stf2,
        ),
        (
            "as_dual_quat",
            lambda: tf.as_dual_quat(),
            lambda: slerp.dq_from_matrix(tf._matrix),
            lambda: stf.as_dual_quat(),
        ),
        (
            "as_exp_coords",
            lambda: tf.as_exp_coords(),
            # from the matrix the transform holds, as the as_dual_quat row (the same work)
            lambda: slerp.dq_as_exp_coords(slerp.dq_from_matrix(tf._matrix)),
            lambda: stf.as_exp_coords(),
        ),
    ]
    return rows


def fmt(sec: float, n: int) -> str:
    if n == 1:
        return f"{sec * 1e6:.2f} µs"
    return f"{sec * 1e3:.1f} ms"


def table(n: int) -> list[str]:
    what = (
        "one rotation (per call, fastest of 40 alternating loops)"
        if n == 1
        else (f"N = {n:,} (fastest of 15 alternating runs; scipy: of 3)")
    )
    lines = [
        f"### {what}",
        "",
        "| call | slerp.scipy | functional twin | scipy | façade / functional | scipy / façade |",
        "|---|---|---|---|---|---|",
    ]
    for name, fac, fun, sci in cases(n):
        a, b, c = alternating((fac, fun, sci), n == 1)
        lines.append(
            f"| {name} | {fmt(a, n)} | {fmt(b, n)} | {fmt(c, n)} | {a / b:.2f} | {c / a:.1f} |"
        )
    return lines + [""]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--markdown", default=None, help="write the tables to this file")
    a = ap.parse_args()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    out = [
        "# slerp.scipy beside slerp's functional API and scipy",
        "",
        f"`python bench/scipy_facade.py` — {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, load average {load:.1f} at the start, "
        f"{slerp.get_threads()} threads ({slerp.simd_level()}), numpy {np.__version__}, "
        f"scipy {scipy.__version__}, slerp {slerp.__version__}. The functional twin does the "
        "façade's work with slerp's array functions (composition renormalised, from_matrix "
        "with the determinant check, ...). The three calls of a row are timed alternately.",
        "",
        *table(a.n),
        *table(1),
    ]
    text = "\n".join(out)
    print(text)
    if a.markdown:
        with open(a.markdown, "w", encoding="utf-8") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
