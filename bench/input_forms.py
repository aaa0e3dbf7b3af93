"""Issue 30's small-call rows: every input form against its contiguous twin, batch calls of
N <= 64 against numpy-quaternion, and one-pair calls against ``np.multiply(p, q)``.

Run by ``make bench`` (``python bench/input_forms.py [--markdown bench/INPUT_FORMS.md]``,
which writes the file). Every time is microseconds per call, the minimum over several loops
after a warm-up (bench/small_calls.py's ``per_call``), all rows of one table from one process,
so the ratios hold on a loaded machine even where the absolute times do not.

* Forms: ``form / contiguous`` for each input form; the issue's bound is 1.5x plus the copy a
  non-contiguous input needs (the ``copy`` column: ``np.ascontiguousarray`` of that input,
  which the call makes in C).
* Batches: slerp's call / numpy-quaternion's on its own ``quaternion`` arrays (built once) for
  the same operation at N = 1, 8, 64; the bound is 2x.
* Batched kernels at N = 10^6 on 1 and 2 threads against the best peer in the same process
  (``SLERP_SIMD=avx2 python bench/input_forms.py`` measures the AVX2 path on an AVX-512 CPU).
* One pair: each call / ``np.multiply(p, q)`` on the same (4,) arrays; the bound is 1.2x. PyGLM
  and numpy-quaternion scalar objects beside it.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
from collections.abc import Callable

import numpy as np
from small_calls import per_call

import slerp

Fn = Callable[[], object]
RNG = np.random.default_rng(30)


def _unit(n: int) -> np.ndarray:
    return slerp.normalize(RNG.normal(size=(n, 4)))


def _unaligned(a: np.ndarray) -> np.ndarray:
    buf = np.zeros(a.nbytes + 1, dtype=np.uint8)
    u = np.frombuffer(buf.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
    u[...] = a
    return u


def _strided(a: np.ndarray) -> np.ndarray:
    big = np.zeros(a.shape[:-1] + (2 * a.shape[-1],), dtype=a.dtype)
    big[..., ::2] = a
    return big[..., ::2]


def forms(n: int) -> list[tuple[str, str, float, float, float]]:
    """(call, form, µs, contiguous µs, copy µs) at batch size n."""
    q0, q1 = _unit(n), _unit(n)
    v = RNG.normal(size=(n, 3))
    e = RNG.uniform(-1, 1, (n, 3))
    t = RNG.uniform(0, 1, n)
    calls: dict[str, tuple[Callable[..., object], list[np.ndarray]]] = {
        "slerp": (lambda a, b, s: slerp.slerp(a, b, s), [q0, q1, t]),
        "multiply": (slerp.multiply, [q0, q1]),
        "rotate": (slerp.rotate, [q0, v]),
        "as_matrix": (slerp.as_matrix, [q0]),
        "from_euler": (lambda x: slerp.from_euler("ZYX", x), [e]),
        "conjugate": (slerp.conjugate, [q0]),
        "power (general path)": (slerp.power, [q0, t]),
    }
    rows = []
    for name, (f, args) in calls.items():
        base = per_call(lambda f=f, args=args: f(*args))
        a0 = args[0]
        variants: dict[str, tuple[list[object], np.ndarray | None]] = {
            "list": ([a0.tolist(), *args[1:]], None),
            "strided": ([_strided(a0), *args[1:]], _strided(a0)),
            "negative stride": ([a0[::-1].copy()[::-1], *args[1:]], a0[::-1].copy()[::-1]),
            "Fortran order": ([np.asfortranarray(a0), *args[1:]], np.asfortranarray(a0)),
            "misaligned": ([_unaligned(a0), *args[1:]], _unaligned(a0)),
            "float32 + float64": ([a0.astype(np.float32), *args[1:]], a0.astype(np.float32)),
        }
        if len(args) > 1:
            variants["broadcast (1, k) vs (N, k)"] = ([a0[:1], *args[1:]], None)
        if name == "slerp":
            tv = float(t[0])
            q0b, q1b = np.ascontiguousarray(q0), np.ascontiguousarray(q1)
            for label, tt in [
                ("t a Python float", tv),
                ("t np.float64", np.float64(tv)),
                ("t a 0-d array", np.array(tv)),
            ]:
                variants[label] = ([q0b, q1b, tt], None)
        for form, (fa, src) in variants.items():
            if n == 1 and form.startswith("broadcast"):
                continue
            if n == 1:
                fa = [x[0] if isinstance(x, np.ndarray) and x.ndim == 2 else x for x in fa]
                if isinstance(fa[0], list) and fa[0] and isinstance(fa[0][0], list):
                    fa[0] = fa[0][0]
                if src is not None:
                    src = src[0]
            us = per_call(lambda f=f, fa=fa: f(*fa))
            cp = (
                per_call(lambda src=src: np.ascontiguousarray(src, dtype=np.float64))
                if src is not None and not (src.flags.c_contiguous and src.flags.aligned)
                else 0.0
            )
            rows.append((name, form, us * 1e6, base * 1e6, cp * 1e6))
    return rows


def batches() -> list[tuple[str, int, float, float]]:
    """(operation, n, slerp µs, numpy-quaternion µs)."""
    import quaternion as npq

    rows = []
    for n in (1, 8, 64):
        q0, q1 = _unit(n), _unit(n)
        v = RNG.normal(size=(n, 3))
        t = RNG.uniform(0, 1, n)
        p0 = npq.from_float_array(slerp.as_wxyz(q0))
        p1 = npq.from_float_array(slerp.as_wxyz(q1))
        cases: list[tuple[str, Fn, Fn]] = [
            ("multiply", lambda: slerp.multiply(q0, q1), lambda: p0 * p1),
            ("conjugate", lambda: slerp.conjugate(q0), lambda: p0.conjugate()),
            ("inverse", lambda: slerp.inverse(q0), lambda: np.reciprocal(p0)),
            ("slerp", lambda: slerp.slerp(q0, q1, t), lambda: np.slerp_vectorized(p0, p1, t)),
            ("as_matrix", lambda: slerp.as_matrix(q0), lambda: npq.as_rotation_matrix(p0)),
            ("rotate", lambda: slerp.rotate(q0, v), lambda: npq.rotate_vectors(p0, v, axis=-1)),
            ("as_rotvec", lambda: slerp.as_rotvec(q0), lambda: npq.as_rotation_vector(p0)),
        ]
        for name, ours, theirs in cases:
            rows.append((name, n, per_call(ours) * 1e6, per_call(theirs) * 1e6))
    return rows


def one_pair() -> list[tuple[str, float, float, float | None, float | None]]:
    """(call, slerp µs, np.multiply µs, PyGLM µs, numpy-quaternion µs)."""
    import quaternion as npq
    from pyglm import glm

    p, q = _unit(1)[0], _unit(1)[0]
    v = RNG.normal(size=3)
    e = RNG.uniform(-1, 1, 3)
    gp, gq, gv = glm.quat(*slerp.as_wxyz(p)), glm.quat(*slerp.as_wxyz(q)), glm.vec3(*v)
    np_p, np_q = npq.from_float_array(slerp.as_wxyz(p)), npq.from_float_array(slerp.as_wxyz(q))
    ge = glm.vec3(*e[::-1])
    cases: list[tuple[str, Fn, Fn | None, Fn | None]] = [
        (
            "slerp",
            lambda: slerp.slerp(p, q, 0.3),
            lambda: glm.slerp(gp, gq, 0.3),
            lambda: npq.slerp_evaluate(np_p, np_q, 0.3),
        ),
        ("multiply", lambda: slerp.multiply(p, q), lambda: gp * gq, lambda: np_p * np_q),
        (
            "rotate",
            lambda: slerp.rotate(p, v),
            lambda: gp * gv,
            lambda: npq.rotate_vectors(np_p, v),
        ),
        (
            "as_matrix",
            lambda: slerp.as_matrix(p),
            lambda: glm.mat3_cast(gp),
            lambda: npq.as_rotation_matrix(np_p),
        ),
        ("from_euler", lambda: slerp.from_euler("ZYX", e), lambda: glm.quat(ge), None),
    ]
    rows = []
    for name, ours, g, nq in cases:
        floor = per_call(lambda: np.multiply(p, q))
        us = per_call(ours)
        floor = min(floor, per_call(lambda: np.multiply(p, q)))
        rows.append(
            (
                name,
                us * 1e6,
                floor * 1e6,
                per_call(g) * 1e6 if g else None,
                per_call(nq) * 1e6 if nq else None,
            )
        )
    return rows


def kernels() -> list[tuple[str, int, float, str, float]]:
    """(operation, threads, slerp ms, peer, peer ms) at N = 10^6, the best of 5 calls."""
    import timeit

    import quaternion as npq
    from scipy.spatial.transform import Rotation

    n = 1_000_000
    q0, q1 = _unit(n), _unit(n)
    a = npq.from_float_array(slerp.as_wxyz(q0))
    b = npq.from_float_array(slerp.as_wxyz(q1))
    r = Rotation.from_quat(q0)

    def ms(f: Fn) -> float:
        f()
        return min(timeit.repeat(f, number=1, repeat=5)) * 1e3

    cases: list[tuple[str, Fn, str, Fn]] = [
        ("multiply", lambda: slerp.multiply(q0, q1), "numpy-quaternion", lambda: a * b),
        ("conjugate", lambda: slerp.conjugate(q0), "numpy-quaternion", lambda: a.conjugate()),
        ("inverse", lambda: slerp.inverse(q0), "numpy-quaternion", lambda: np.reciprocal(a)),
        ("as_matrix", lambda: slerp.as_matrix(q0), "scipy", lambda: r.as_matrix()),
        ("mean", lambda: slerp.mean(q0), "scipy", lambda: r.mean()),
        ("magnitude", lambda: slerp.magnitude(q0), "scipy", lambda: r.magnitude()),
        (
            "from_rotvec",
            lambda: slerp.from_rotvec(q0[:, :3]),
            "scipy",
            lambda: Rotation.from_rotvec(q0[:, :3]),
        ),
    ]
    rows = []
    for th in (1, 2):
        slerp.set_threads(th)
        for name, ours, peer, theirs in cases:
            rows.append((name, th, ms(ours), peer, ms(theirs)))
    slerp.set_threads(None)
    return rows


def report() -> list[str]:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    out = [
        "# Input forms, small batches, one pair (issue 30)",
        "",
        f"`bench/input_forms.py`, {datetime.date.today()}, {platform.machine()}, "
        f"{os.cpu_count()} logical cores, load average {load:.1f} at the start (a shared, "
        f"loaded machine: the absolute times are inflated and noisy; compare the ratios, "
        f"each from one process), SIMD {slerp.simd_level()}, {slerp.get_threads()} threads, "
        f"numpy {np.__version__}.",
        "",
        "## Input forms against the contiguous call (bound: 1.5x plus the copy)",
        "",
        "| call | N | form | µs | contiguous µs | form / contiguous | copy µs | "
        "(form − copy) / contiguous |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for n in (1, 64):
        for name, form, us, base, cp in forms(n):
            net = (us - cp) / base
            out.append(
                f"| {name} | {n} | {form} | {us:.2f} | {base:.2f} | {us / base:.2f}x | "
                f"{cp:.2f} | {net:.2f}x |"
            )
    out += [
        "",
        "## Batches of N <= 64 against numpy-quaternion (bound: 2x its time)",
        "",
        "| operation | N | slerp µs | numpy-quaternion µs | slerp / numpy-quaternion |",
        "|---|---|---|---|---|",
    ]
    for name, n, ours, theirs in batches():
        out.append(f"| {name} | {n} | {ours:.2f} | {theirs:.2f} | {ours / theirs:.2f}x |")
    out += [
        "",
        f"## Batched kernels, N = 10^6, float64, SIMD {slerp.simd_level()} "
        "(best of 5; the peer in the same process)",
        "",
        "| operation | threads | slerp ms | peer | peer ms | peer / slerp |",
        "|---|---|---|---|---|---|",
    ]
    for name, th, ours, peer, theirs in kernels():
        out.append(f"| {name} | {th} | {ours:.1f} | {peer} | {theirs:.1f} | {theirs / ours:.2f}x |")
    out += [
        "",
        "## One pair against `np.multiply(p, q)` on (4,) arrays (bound: 1.2x)",
        "",
        "| call | slerp µs | np.multiply µs | slerp / np.multiply | PyGLM µs | "
        "numpy-quaternion µs |",
        "|---|---|---|---|---|---|",
    ]

    def fmt(x: float | None) -> str:
        return "-" if x is None else f"{x:.2f}"

    for name, us, floor, g, nq in one_pair():
        out.append(
            f"| {name} | {us:.2f} | {floor:.2f} | {us / floor:.2f}x | {fmt(g)} | {fmt(nq)} |"
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--markdown", help="write the tables to this Markdown file")
    args = ap.parse_args()
    text = "\n".join(report()) + "\n"
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
